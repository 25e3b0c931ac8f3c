/* eig.c - small symmetric eigensolver (cyclic Jacobi) and one-sided Jacobi SVD. */
#include "mdq.h"

#include <float.h>
#include <math.h>

#define N8 MDQ_EIG_MAX /* row stride of the local work matrix a */

/* Stack: the eigenvectors are rotated in the caller's V (row stride n) and the
   eigenvalues kept in w, so only the 8x8 work copy of A is local (docs/embedded.md). */

/* Sort (val, column of v) by val, ascending (dir > 0) or descending (dir < 0); v is n x n. */
static void sort_cols(double *val, double *v, int n, int dir)
{
    int i, j, k, r;
    for (i = 0; i < n - 1; ++i) {
        k = i;
        for (j = i + 1; j < n; ++j)
            if (dir > 0 ? val[j] < val[k] : val[j] > val[k]) k = j;
        if (k != i) {
            double t = val[i];
            val[i] = val[k];
            val[k] = t;
            for (r = 0; r < n; ++r) {
                t = v[r * n + i];
                v[r * n + i] = v[r * n + k];
                v[r * n + k] = t;
            }
        }
    }
}

/* Make each column's largest-magnitude component positive, in place (n x n). */
static mdq_status sign_out(double *v, int n)
{
    int r, c, big;
    for (c = 0; c < n; ++c) {
        double s;
        big = 0;
        for (r = 1; r < n; ++r)
            if (fabs(v[r * n + c]) > fabs(v[big * n + c])) big = r;
        s = v[big * n + c] < 0 ? -1.0 : 1.0;
        for (r = 0; r < n; ++r) {
            v[r * n + c] = s * v[r * n + c];
            if (!isfinite(v[r * n + c])) return MDQ_E_NONFINITE;
        }
    }
    return MDQ_OK;
}

/* Rotate the pair (x, y) by (c, s): x' = c x - s y, y' = s x + c y. */
static void rot(double *x, double *y, double c, double s)
{
    double a = *x, b = *y;
    *x = c * a - s * b;
    *y = s * a + c * b;
}

/* Cyclic Jacobi: A' = J^T A J zeroing a_pq, t = tan(phi) from theta = (a_qq-a_pp)/(2a_pq). */
mdq_status mdq_eig_sym(const double *A, int n, double *w, double *V)
{
    double a[N8 * N8], b[N8], z[N8], *v = V, *d = w;
    int i, j, p, q, sweep;
    if (!A || !w || !V) return MDQ_E_NULL;
    if (n < 1 || n > MDQ_EIG_MAX) return MDQ_E_RANGE;
    if (w == A || V == A || w == V) return MDQ_E_RANGE;
    for (i = 0; i < n; ++i)
        for (j = i; j < n; ++j) {
            if (!isfinite(A[i * n + j])) return MDQ_E_NONFINITE;
            a[i * N8 + j] = A[i * n + j]; /* upper triangle only */
        }
    for (i = 0; i < n; ++i) {
        for (j = 0; j < n; ++j) v[i * n + j] = (i == j);
        d[i] = b[i] = a[i * N8 + i];
        z[i] = 0;
    }
    for (sweep = 0; sweep < MDQ_EIG_MAX_SWEEPS; ++sweep) {
        double off = 0, thresh;
        for (p = 0; p < n; ++p)
            for (q = p + 1; q < n; ++q) off += fabs(a[p * N8 + q]);
        if (off == 0) {
            sort_cols(d, v, n, 1);
            for (i = 0; i < n; ++i)
                if (!isfinite(w[i])) return MDQ_E_NONFINITE;
            return sign_out(v, n);
        }
        /* threshold pivoting: early sweeps only rotate the large elements */
        thresh = sweep < 3 ? 0.2 * off / ((double)n * n) : 0.0;
        for (p = 0; p < n; ++p)
            for (q = p + 1; q < n; ++q) {
                double apq = a[p * N8 + q], g = 100.0 * fabs(apq), h, t, c, s;
                if (sweep > 3 && fabs(d[p]) + g == fabs(d[p]) && fabs(d[q]) + g == fabs(d[q])) {
                    a[p * N8 + q] = 0; /* negligible: drop it */
                    continue;
                }
                if (fabs(apq) <= thresh) continue;
                h = d[q] - d[p];
                if (fabs(h) + g == fabs(h)) {
                    t = apq / h; /* t ~ 1/(2 theta) for huge theta */
                } else {
                    double theta = 0.5 * h / apq;
                    t = 1.0 / (fabs(theta) + sqrt(1.0 + theta * theta));
                    if (theta < 0) t = -t;
                }
                c = 1.0 / sqrt(1.0 + t * t);
                s = t * c;
                h = t * apq; /* d_p -= t a_pq, d_q += t a_pq */
                z[p] -= h;
                z[q] += h;
                d[p] -= h;
                d[q] += h;
                a[p * N8 + q] = 0;
                for (j = 0; j < p; ++j) rot(&a[j * N8 + p], &a[j * N8 + q], c, s);
                for (j = p + 1; j < q; ++j) rot(&a[p * N8 + j], &a[j * N8 + q], c, s);
                for (j = q + 1; j < n; ++j) rot(&a[p * N8 + j], &a[q * N8 + j], c, s);
                for (j = 0; j < n; ++j) rot(&v[j * n + p], &v[j * n + q], c, s);
            }
        for (i = 0; i < n; ++i) { /* refresh d from the sweep's sum */
            b[i] += z[i];
            d[i] = b[i];
            z[i] = 0;
        }
    }
    return MDQ_E_NO_CONVERGENCE;
}

/* One-sided Jacobi (Hestenes): rotate column pairs of W = A V until W^T W is diagonal;
   s_k = |W_k|, zeta = (|W_q|^2 - |W_p|^2) / (2 W_p.W_q). */
mdq_status mdq_svd(const double *A, int m, int n, double *s, double *V, double *work)
{
    double *v = V, tol, fro2 = 0, tiny;
    int i, j, p, q, sweep;
    long k, mn;
    if (!A || !s || !V || !work) return MDQ_E_NULL;
    if (m < 1 || n < 1 || n > MDQ_EIG_MAX) return MDQ_E_RANGE;
    if (work == A || V == work) return MDQ_E_RANGE;
    mn = (long)m * n;
    for (k = 0; k < mn; ++k) {
        if (!isfinite(A[k])) return MDQ_E_NONFINITE;
        work[k] = A[k];
        fro2 += A[k] * A[k];
    }
    for (i = 0; i < n; ++i)
        for (j = 0; j < n; ++j) v[i * n + j] = (i == j);
    if (!isfinite(fro2)) return MDQ_E_NONFINITE; /* |A|^2 overflows */
    tol = 2.0 * DBL_EPSILON * sqrt((double)m);
    tiny = 16.0 * DBL_EPSILON * DBL_EPSILON * fro2; /* |column|^2 at rounding-noise level */
    for (sweep = 0; sweep < MDQ_EIG_MAX_SWEEPS; ++sweep) {
        int rotated = 0;
        for (p = 0; p < n; ++p)
            for (q = p + 1; q < n; ++q) {
                double al = 0, be = 0, ga = 0, zeta, t, c, sn;
                for (i = 0; i < m; ++i) {
                    double x = work[(long)i * n + p], y = work[(long)i * n + q];
                    al += x * x;
                    be += y * y;
                    ga += x * y;
                }
                if (ga == 0 || al <= tiny || be <= tiny || fabs(ga) <= tol * sqrt(al) * sqrt(be))
                    continue;
                zeta = (be - al) / (2.0 * ga);
                if (fabs(zeta) > 1e100) t = 0.5 / zeta;
                else t = (zeta < 0 ? -1.0 : 1.0) / (fabs(zeta) + sqrt(1.0 + zeta * zeta));
                c = 1.0 / sqrt(1.0 + t * t);
                sn = c * t;
                for (i = 0; i < m; ++i) rot(&work[(long)i * n + p], &work[(long)i * n + q], c, sn);
                for (i = 0; i < n; ++i) rot(&v[i * n + p], &v[i * n + q], c, sn);
                rotated = 1;
            }
        if (!rotated) {
            for (j = 0; j < n; ++j) {
                double ss = 0;
                for (i = 0; i < m; ++i) ss += work[(long)i * n + j] * work[(long)i * n + j];
                s[j] = sqrt(ss);
            }
            sort_cols(s, v, n, -1);
            for (j = 0; j < n; ++j)
                if (!isfinite(s[j])) return MDQ_E_NONFINITE;
            return sign_out(v, n);
        }
    }
    return MDQ_E_NO_CONVERGENCE;
}
