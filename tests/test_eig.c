/* test_eig.c - mdq_eig_sym (cyclic Jacobi) and mdq_svd (one-sided Jacobi). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <math.h>
#include <cmocka.h>

#include "mdq.h"

static double urand(uint64_t *s)
{
    *s ^= *s >> 12; *s ^= *s << 25; *s ^= *s >> 27;
    return (double)((*s * 2685821657736338717ULL) >> 11) / 9007199254740992.0;
}
static double srand1(uint64_t *s) { return 2.0 * urand(s) - 1.0; }

static void check_(int ok, const char *what, double got, double lim, const char *file, int line)
{
    if (!ok) {
        print_error("%s:%d: %s: %.3g (limit %.3g)\n", file, line, what, got, lim);
        _fail(file, line);
    }
}
#define LE(v, lim, what) do { double v_ = (v), l_ = (lim); \
        check_(v_ <= l_, (what), v_, l_, __FILE__, __LINE__); } while (0)

static double fro(const double *A, int m, int n)
{
    double s = 0;
    int i;
    for (i = 0; i < m * n; ++i) s += A[i] * A[i];
    return sqrt(s);
}

/* All properties of a symmetric eigendecomposition; A full symmetric n x n. */
static void check_eig(const double *A, int n, const double *w, const double *V)
{
    double nrm = fro(A, n, n), tol = 1e-12 * (nrm > 0 ? nrm : 1);
    int i, j, k;
    for (k = 0; k + 1 < n; ++k) LE(w[k] - w[k + 1], 0, "ascending");
    for (k = 0; k < n; ++k) {
        int big = 0;
        for (i = 0; i < n; ++i) {               /* (A v - w v)_i */
            double r = -w[k] * V[i * n + k];
            for (j = 0; j < n; ++j) r += A[i * n + j] * V[j * n + k];
            LE(fabs(r), tol, "A V = V diag(w)");
            if (fabs(V[i * n + k]) > fabs(V[big * n + k])) big = i;
        }
        LE(-V[big * n + k], 0, "largest component positive");
        for (j = 0; j < n; ++j) {               /* V^T V = I */
            double g = 0;
            for (i = 0; i < n; ++i) g += V[i * n + k] * V[i * n + j];
            LE(fabs(g - (j == k)), 1e-14, "V orthonormal");
        }
    }
}

static void run_eig(const double *A, int n, double *w, double *V)
{
    assert_int_equal(mdq_eig_sym(A, n, w, V), MDQ_OK);
    check_eig(A, n, w, V);
}

static void test_eig_known(void **state)
{
    double w[8], V[64];
    (void)state;
    {   /* n = 1 */
        double A[1] = {-3.5};
        run_eig(A, 1, w, V);
        assert_true(w[0] == -3.5 && V[0] == 1.0);
    }
    {   /* diagonal: sorted values, permutation vectors */
        double A[9] = {3, 0, 0, 0, -1, 0, 0, 0, 2};
        run_eig(A, 3, w, V);
        assert_true(w[0] == -1 && w[1] == 2 && w[2] == 3);
        assert_true(V[1 * 3 + 0] == 1 && V[2 * 3 + 1] == 1 && V[0 * 3 + 2] == 1);
    }
    {   /* 2x2 analytic: [[a, b], [b, c]] */
        double a = 2, b = 1, c = -1, A[4], m = (a + c) / 2, r = sqrt((a - c) * (a - c) / 4 + b * b);
        double th;
        A[0] = a; A[1] = b; A[2] = b; A[3] = c;
        run_eig(A, 2, w, V);
        LE(fabs(w[0] - (m - r)), 1e-15, "2x2 l0");
        LE(fabs(w[1] - (m + r)), 1e-15, "2x2 l1");
        /* eigenvector of the larger eigenvalue: (cos th, sin th), tan 2th = 2b/(a-c) */
        th = 0.5 * atan2(2 * b, a - c);
        LE(fabs(fabs(V[0 * 2 + 1]) - fabs(cos(th))), 1e-15, "2x2 v1 x");
        LE(fabs(fabs(V[1 * 2 + 1]) - fabs(sin(th))), 1e-15, "2x2 v1 y");
    }
    {   /* repeated eigenvalues: Q diag(1,1,1,5) Q^T via a Householder Q */
        double u[4] = {1, 2, -1, 0.5}, uu = 0, Q[16], A[16], d[4] = {1, 1, 1, 5};
        int i, j, k;
        for (i = 0; i < 4; ++i) uu += u[i] * u[i];
        for (i = 0; i < 4; ++i)
            for (j = 0; j < 4; ++j) Q[4 * i + j] = (i == j) - 2 * u[i] * u[j] / uu;
        for (i = 0; i < 4; ++i)
            for (j = 0; j < 4; ++j) {
                A[4 * i + j] = 0;
                for (k = 0; k < 4; ++k) A[4 * i + j] += Q[4 * i + k] * d[k] * Q[4 * j + k];
            }
        run_eig(A, 4, w, V);
        for (i = 0; i < 4; ++i) LE(fabs(w[i] - d[i]), 1e-14, "repeated eigenvalues");
    }
    {   /* all equal: 2 I */
        double A[9] = {2, 0, 0, 0, 2, 0, 0, 0, 2};
        run_eig(A, 3, w, V);
        assert_true(w[0] == 2 && w[1] == 2 && w[2] == 2);
    }
    {   /* zero matrix */
        double A[16] = {0};
        run_eig(A, 4, w, V);
        assert_true(w[0] == 0 && w[3] == 0);
    }
    {   /* n = 8: tridiagonal (2, -1): l_k = 2 - 2 cos(k pi / 9) */
        double A[64] = {0};
        int i;
        for (i = 0; i < 8; ++i) {
            A[9 * i] = 2;
            if (i + 1 < 8) A[8 * i + i + 1] = A[8 * (i + 1) + i] = -1;
        }
        run_eig(A, 8, w, V);
        for (i = 0; i < 8; ++i)
            LE(fabs(w[i] - (2 - 2 * cos((i + 1) * 3.14159265358979323846 / 9))), 1e-14, "n=8 l_k");
    }
}

static void test_eig_upper_only(void **state)
{
    /* lower triangle is garbage: result must match the symmetric matrix */
    double A[9] = {4, 1, 2, 1e9, 3, -1, NAN, -7, 5}, S[9] = {4, 1, 2, 1, 3, -1, 2, -1, 5};
    double w[3], V[9];
    (void)state;
    assert_int_equal(mdq_eig_sym(A, 3, w, V), MDQ_OK);
    check_eig(S, 3, w, V);
    assert_true(A[3] == 1e9);   /* A untouched */
}

static void test_eig_random(void **state)
{
    uint64_t s = 0xe16e5ULL;
    int it;
    (void)state;
    for (it = 0; it < 400; ++it) {
        int n = 1 + it % 8, i, j;
        double A[64], w[8], V[64], sc = pow(10.0, 6 * srand1(&s));
        for (i = 0; i < n; ++i)
            for (j = i; j < n; ++j) A[i * n + j] = A[j * n + i] = sc * srand1(&s);
        if (it % 5 == 0)            /* graded / near-singular: a rank-1 part dominates */
            for (i = 0; i < n; ++i)
                for (j = 0; j < n; ++j) A[i * n + j] += 1e3 * sc * (i + 1) * (j + 1);
        run_eig(A, n, w, V);
    }
}

static void test_eig_errors(void **state)
{
    double A[4] = {1, 0, 0, 1}, w[2], V[4];
    (void)state;
    assert_int_equal(mdq_eig_sym(NULL, 2, w, V), MDQ_E_NULL);
    assert_int_equal(mdq_eig_sym(A, 2, NULL, V), MDQ_E_NULL);
    assert_int_equal(mdq_eig_sym(A, 2, w, NULL), MDQ_E_NULL);
    assert_int_equal(mdq_eig_sym(A, 0, w, V), MDQ_E_RANGE);
    assert_int_equal(mdq_eig_sym(A, -1, w, V), MDQ_E_RANGE);
    assert_int_equal(mdq_eig_sym(A, 9, w, V), MDQ_E_RANGE);
    assert_int_equal(mdq_eig_sym(A, 2, V, V), MDQ_E_RANGE);   /* V is worked in place */
    A[1] = NAN;
    assert_int_equal(mdq_eig_sym(A, 2, w, V), MDQ_E_NONFINITE);
    A[1] = INFINITY;
    assert_int_equal(mdq_eig_sym(A, 2, w, V), MDQ_E_NONFINITE);
}

/* ------------------------------------------------------------------------ SVD ---- */

/* Checks A^T A = V diag(s^2) V^T, A V columns orthogonal with norms s, order, signs. */
static void check_svd(const double *A, int m, int n, const double *s, const double *V)
{
    double AV[30 * 8], nrm = fro(A, m, n), tol = 1e-12 * (nrm > 0 ? nrm : 1);
    int i, j, k;
    for (k = 0; k + 1 < n; ++k) LE(s[k + 1] - s[k], 0, "descending");
    for (k = 0; k < n; ++k) {
        int big = 0;
        LE(-s[k], 0, "s >= 0");
        for (i = 1; i < n; ++i) if (fabs(V[i * n + k]) > fabs(V[big * n + k])) big = i;
        LE(-V[big * n + k], 0, "V largest component positive");
        for (j = 0; j < n; ++j) {
            double g = 0;
            for (i = 0; i < n; ++i) g += V[i * n + k] * V[i * n + j];
            LE(fabs(g - (j == k)), 1e-14, "V orthonormal");
        }
    }
    for (i = 0; i < m; ++i)
        for (k = 0; k < n; ++k) {
            AV[i * n + k] = 0;
            for (j = 0; j < n; ++j) AV[i * n + k] += A[i * n + j] * V[j * n + k];
        }
    for (k = 0; k < n; ++k)
        for (j = k; j < n; ++j) {
            double g = 0;
            for (i = 0; i < m; ++i) g += AV[i * n + k] * AV[i * n + j];
            if (j == k) LE(fabs(sqrt(g) - s[k]), tol, "|A v_k| = s_k");
            else LE(fabs(g), tol * nrm, "A V columns orthogonal");
        }
    for (i = 0; i < n; ++i)           /* A^T A = V diag(s^2) V^T */
        for (j = 0; j < n; ++j) {
            double ata = 0, vsv = 0;
            for (k = 0; k < m; ++k) ata += A[k * n + i] * A[k * n + j];
            for (k = 0; k < n; ++k) vsv += V[i * n + k] * s[k] * s[k] * V[j * n + k];
            LE(fabs(ata - vsv), tol * nrm, "A^T A = V S^2 V^T");
        }
}

static void test_svd_random(void **state)
{
    uint64_t r = 0x5fdULL;
    int it;
    (void)state;
    for (it = 0; it < 400; ++it) {
        int n = 1 + it % 8, m = 1 + (int)(urand(&r) * 30), i;
        double A[30 * 8], A0[30 * 8], s[8], V[64], W[30 * 8], sc = pow(10.0, 4 * srand1(&r));
        for (i = 0; i < m * n; ++i) A0[i] = A[i] = sc * srand1(&r);
        assert_int_equal(mdq_svd(A, m, n, s, V, W), MDQ_OK);
        for (i = 0; i < m * n; ++i) assert_true(A[i] == A0[i]);   /* A untouched */
        check_svd(A, m, n, s, V);
    }
}

static void test_svd_known(void **state)
{
    double s[8], V[64], W[64];
    (void)state;
    {   /* diag(1, 3, 2) as 3x3: s = 3, 2, 1 */
        double A[9] = {1, 0, 0, 0, 3, 0, 0, 0, 2};
        assert_int_equal(mdq_svd(A, 3, 3, s, V, W), MDQ_OK);
        assert_true(s[0] == 3 && s[1] == 2 && s[2] == 1);
        assert_true(V[1 * 3 + 0] == 1 && V[2 * 3 + 1] == 1 && V[0 * 3 + 2] == 1);
    }
    {   /* 1 x 1 negative */
        double A[1] = {-4};
        assert_int_equal(mdq_svd(A, 1, 1, s, V, W), MDQ_OK);
        assert_true(s[0] == 4 && V[0] == 1);
    }
    {   /* m < n: 1 x 3 row (3, 0, 4): s = 5, 0, 0; v0 = (0.6, 0, 0.8) */
        double A[3] = {3, 0, 4};
        assert_int_equal(mdq_svd(A, 1, 3, s, V, W), MDQ_OK);
        check_svd(A, 1, 3, s, V);
        LE(fabs(s[0] - 5), 1e-15, "s0"); LE(s[1], 1e-15, "s1"); LE(s[2], 1e-15, "s2");
        LE(fabs(V[0] - 0.6) + fabs(V[3]) + fabs(V[6] - 0.8), 1e-15, "v0");
    }
}

static void test_svd_rank_deficient(void **state)
{
    uint64_t r = 0xdefULL;
    int it;
    (void)state;
    for (it = 0; it < 100; ++it) {
        int n = 2 + it % 7, m = n + (int)(urand(&r) * (30 - n)), i, j;
        double A[30 * 8], s[8], V[64], W[30 * 8], nrm;
        /* last column = combination of the others -> rank n-1 */
        for (i = 0; i < m; ++i) {
            A[i * n + n - 1] = 0;
            for (j = 0; j < n - 1; ++j) {
                A[i * n + j] = srand1(&r);
                A[i * n + n - 1] += (j + 1) * 0.5 * A[i * n + j];
            }
        }
        assert_int_equal(mdq_svd(A, m, n, s, V, W), MDQ_OK);
        check_svd(A, m, n, s, V);
        nrm = fro(A, m, n);
        LE(s[n - 1], 1e-13 * nrm, "s[n-1] ~ 0");
        LE(-(s[n - 2] - 1e-3 * nrm), 0, "s[n-2] clearly non-zero");
        for (i = 0; i < m; ++i) {   /* A v_{n-1} ~ 0 */
            double r0 = 0;
            for (j = 0; j < n; ++j) r0 += A[i * n + j] * V[j * n + n - 1];
            LE(fabs(r0), 1e-13 * nrm, "null vector");
        }
    }
    {   /* zero matrix */
        double A[6] = {0}, s[2], V[4], W[6];
        assert_int_equal(mdq_svd(A, 3, 2, s, V, W), MDQ_OK);
        assert_true(s[0] == 0 && s[1] == 0);
    }
}

static void test_svd_errors(void **state)
{
    double A[4] = {1, 2, 3, 4}, s[2], V[4], W[4];
    (void)state;
    assert_int_equal(mdq_svd(NULL, 2, 2, s, V, W), MDQ_E_NULL);
    assert_int_equal(mdq_svd(A, 2, 2, NULL, V, W), MDQ_E_NULL);
    assert_int_equal(mdq_svd(A, 2, 2, s, NULL, W), MDQ_E_NULL);
    assert_int_equal(mdq_svd(A, 2, 2, s, V, NULL), MDQ_E_NULL);
    assert_int_equal(mdq_svd(A, 2, 0, s, V, W), MDQ_E_RANGE);
    assert_int_equal(mdq_svd(A, 2, 9, s, V, W), MDQ_E_RANGE);
    assert_int_equal(mdq_svd(A, 0, 2, s, V, W), MDQ_E_RANGE);
    assert_int_equal(mdq_svd(A, 2, 2, s, W, W), MDQ_E_RANGE);   /* V is worked in place */
    A[2] = NAN;
    assert_int_equal(mdq_svd(A, 2, 2, s, V, W), MDQ_E_NONFINITE);
    A[2] = -INFINITY;
    assert_int_equal(mdq_svd(A, 2, 2, s, V, W), MDQ_E_NONFINITE);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_eig_known),
        cmocka_unit_test(test_eig_upper_only),
        cmocka_unit_test(test_eig_random),
        cmocka_unit_test(test_eig_errors),
        cmocka_unit_test(test_svd_known),
        cmocka_unit_test(test_svd_random),
        cmocka_unit_test(test_svd_rank_deficient),
        cmocka_unit_test(test_svd_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
