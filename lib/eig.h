/* eig.h - symmetric eigen-decomposition and thin SVD of small matrices (n <= 8), cyclic /
 * one-sided Jacobi, no heap. Row-major. See docs/lib/eig.md. */
#ifndef MDQ_EIG_H
#define MDQ_EIG_H

#include "status.h"

#ifdef __cplusplus
extern "C" {
#endif

#define MDQ_EIG_MAX 8          /* largest n accepted by mdq_eig_sym and mdq_svd */
#define MDQ_EIG_MAX_SWEEPS 50  /* cyclic Jacobi sweep cap */

/* Eigen-decomposition of a symmetric n x n A (1 <= n <= MDQ_EIG_MAX; only the upper
   triangle is read; A not modified). Out: w[n] ASCENDING (w[0] <= ... <= w[n-1], like
   Eigen's SelfAdjointEigenSolver); V[n*n] the eigenvector of w[k] in COLUMN k (V[i*n + k]),
   orthonormal, each with its largest-magnitude component positive.
   Aliasing: w and V must not alias A or each other (MDQ_E_RANGE). Stack: one 8x8 copy.
   MDQ_E_NO_CONVERGENCE after MDQ_EIG_MAX_SWEEPS sweeps. */
mdq_status mdq_eig_sym(const double *A, int n, double *w, double *V); /* stack: 1136 B */

/* Thin SVD A = U diag(s) V^T of an m x n A (m >= 1, 1 <= n <= MDQ_EIG_MAX). Out: s[n]
   DESCENDING (s[0] >= ... >= s[n-1] >= 0, like Eigen's JacobiSVD); V[n*n] the right
   singular vector of s[k] in COLUMN k, largest-magnitude component positive; U is not
   returned. work: caller scratch of m*n doubles; must not alias A or V (MDQ_E_RANGE). */
mdq_status mdq_svd(const double *A, int m, int n, double *s, double *V, double *work);
    /* stack: 464 B */

#ifdef __cplusplus
}
#endif
#endif /* MDQ_EIG_H */
