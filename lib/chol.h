/* chol.h - the Cholesky factorisation shared by refine.c and plan.c. Internal to lib/ (not
   installed, not part of the API in mdq.h): static functions, one copy of the code. Matrices
   n x n, row-major. */
#ifndef MDQ_CHOL_H
#define MDQ_CHOL_H

#include <math.h>

/* A = L L^T in place (L in the lower triangle), 0 when A is not positive definite. */
static int mdq_chol(double *A, int n)
{
    for (int j = 0; j < n; j++) {
        double d = A[n * j + j];
        for (int k = 0; k < j; k++) d -= A[n * j + k] * A[n * j + k];
        if (!(d > 0.0)) return 0;
        d = sqrt(d);
        A[n * j + j] = d;
        for (int i = j + 1; i < n; i++) {
            double s = A[n * i + j];
            for (int k = 0; k < j; k++) s -= A[n * i + k] * A[n * j + k];
            A[n * i + j] = s / d;
        }
    }
    return 1;
}

/* b <- (L L^T)^-1 b, L from mdq_chol. */
static void mdq_chol_solve(const double *L, int n, double *b)
{
    for (int i = 0; i < n; i++) {
        for (int k = 0; k < i; k++) b[i] -= L[n * i + k] * b[k];
        b[i] /= L[n * i + i];
    }
    for (int i = n - 1; i >= 0; i--) {
        for (int k = i + 1; k < n; k++) b[i] -= L[n * k + i] * b[k];
        b[i] /= L[n * i + i];
    }
}

#endif
