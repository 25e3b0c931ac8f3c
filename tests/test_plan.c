/* test_plan.c - station planning in libmdq (lib/plan.c, docs/lib/plan.md "Station planning"). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>
#include "mdq.h"

#define NP MDQ_PLAN_NP

static uint64_t rs = 12345;
static double urand(void)
{
    uint64_t z = (rs += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    z ^= z >> 31;
    return (double)(z >> 11) / 9007199254740992.0;
}

static void rpose(double ang, double tr, double x[8])
{
    double ax[3] = {urand() - 0.5, urand() - 0.5, urand() - 0.5}, q[4], t[3];
    mdq_q_from_axis_angle(ax, ang, q);
    for (int k = 0; k < 3; k++) t[k] = (2 * urand() - 1) * tr;
    mdq_dq_from_qt(q, t, x);
}

/* right perturbation of a pose: R <- R Exp(phi), t <- t + R rho */
static void perturb(const double x[8], const double phi[3], const double rho[3], double out[8])
{
    double q[4], t[3], dq[4], R[9], d[3];
    mdq_dq_rotation(x, q);
    mdq_dq_translation(x, t);
    double th = sqrt(phi[0] * phi[0] + phi[1] * phi[1] + phi[2] * phi[2]);
    double ax[3] = {1, 0, 0};
    if (th > 0) for (int k = 0; k < 3; k++) ax[k] = phi[k] / th;
    mdq_q_from_axis_angle(ax, th, dq);
    mdq_q_to_matrix(q, R);
    for (int r = 0; r < 3; r++) d[r] = R[3 * r] * rho[0] + R[3 * r + 1] * rho[1] + R[3 * r + 2] * rho[2];
    mdq_q_mul(q, dq, q);
    for (int k = 0; k < 3; k++) t[k] += d[k];
    mdq_dq_from_qt(q, t, out);
}

/* the refinement's residual, eye-to-hand: D = Y^-1 E^-1 X C, r = (Log R_D, t_D) */
static void residual(const double X[8], const double Y[8], const double E[8], const double C[8],
                     double r[6])
{
    double Yi[8], Ei[8], a[8], b[8], D[8], q[4], ax[3], ang;
    mdq_dq_conj(Y, Yi);
    mdq_dq_conj(E, Ei);
    mdq_dq_mul(Yi, Ei, a);
    mdq_dq_mul(a, X, b);
    mdq_dq_mul(b, C, D);
    mdq_dq_rotation(D, q);
    if (q[0] < 0) for (int k = 0; k < 4; k++) q[k] = -q[k];
    mdq_q_axis_angle(q, ax, &ang);
    for (int k = 0; k < 3; k++) r[k] = ax[k] * ang;
    double t[3], R[9];
    mdq_dq_translation(D, t);
    (void)R;
    for (int k = 0; k < 3; k++) r[3 + k] = t[k];
}

/* mdq_plan_info_add equals J^T W J of the refinement's residual, J by central differences */
static void test_info_matches_numeric_jacobian(void **state)
{
    (void)state;
    for (int trial = 0; trial < 5; trial++) {
        double X[8], Y[8], C[8], E[8], Xi[8], Yi[8], t1[8];
        rpose(2.0, 500, X);
        rpose(1.0, 100, Y);
        rpose(0.8, 600, C);
        /* E = X C Y^-1 so that the residual is zero at (X, Y) */
        mdq_dq_conj(Y, Yi);
        mdq_dq_mul(X, C, t1);
        mdq_dq_mul(t1, Yi, E);
        (void)Xi;
        double J[6][NP], h = 1e-6;
        for (int p = 0; p < NP; p++) {
            double d[NP] = {0}, rp[6], rm[6], Xp[8], Yp[8];
            for (int sgn = 1; sgn >= -1; sgn -= 2) {
                memset(d, 0, sizeof d);
                d[p] = sgn * h;
                perturb(X, d, d + 3, Xp);
                perturb(Y, d + 6, d + 9, Yp);
                residual(Xp, Yp, E, C, sgn > 0 ? rp : rm);
            }
            for (int k = 0; k < 6; k++) J[k][p] = (rp[k] - rm[k]) / (2 * h);
        }
        double sr = 0.01, st = 2.0, I[NP * NP] = {0};
        assert_int_equal(mdq_plan_info_add(C, sr, st, I), MDQ_OK);
        double maxabs = 0, maxerr = 0;
        for (int a = 0; a < NP; a++)
            for (int b = 0; b < NP; b++) {
                double v = 0;
                for (int k = 0; k < 6; k++) v += J[k][a] * J[k][b] / (k < 3 ? sr * sr : st * st);
                maxabs = fmax(maxabs, fabs(v));
                maxerr = fmax(maxerr, fabs(v - I[NP * a + b]));
            }
        assert_true(maxerr < 1e-5 * maxabs);
    }
}

static void test_sigma_scales_and_degenerates(void **state)
{
    (void)state;
    double I[NP * NP] = {0}, C[8];
    mdq_plan_sigma s;
    /* two stations cannot fix X and Y (12 parameters, 12 residuals, but a rank defect) */
    for (int k = 0; k < 2; k++) {
        rpose(0.8, 600, C);
        assert_int_equal(mdq_plan_info_add(C, 0.001, 0.1, I), MDQ_OK);
    }
    mdq_status s2st = mdq_plan_x_sigma(I, &s);
    /* eight stations: finite; doubling the noise doubles both sigmas */
    double I1[NP * NP] = {0}, I2[NP * NP] = {0};
    mdq_plan_sigma s1, s2;
    for (int k = 0; k < 8; k++) {
        rpose(0.8, 600, C);
        assert_int_equal(mdq_plan_info_add(C, 0.001, 0.1, I1), MDQ_OK);
        assert_int_equal(mdq_plan_info_add(C, 0.002, 0.2, I2), MDQ_OK);
    }
    assert_int_equal(mdq_plan_x_sigma(I1, &s1), MDQ_OK);
    assert_int_equal(mdq_plan_x_sigma(I2, &s2), MDQ_OK);
    assert_true(s2st == MDQ_E_DEGENERATE || s.sigma_rotation_rad > 1e3 * s1.sigma_rotation_rad);
    assert_true(fabs(s2.sigma_rotation_rad / s1.sigma_rotation_rad - 2) < 1e-9);
    assert_true(fabs(s2.sigma_translation / s1.sigma_translation - 2) < 1e-9);
    /* every station rotated about one axis only: X is not observable */
    double J[NP * NP] = {0}, z[3] = {0, 0, 1}, q[4], t[3];
    for (int k = 0; k < 8; k++) {
        mdq_q_from_axis_angle(z, 0.3 * k, q);
        t[0] = 10 * k; t[1] = -5 * k; t[2] = 700;
        mdq_dq_from_qt(q, t, C);
        mdq_plan_info_add(C, 0.001, 0.1, J);
    }
    mdq_plan_sigma sd;
    mdq_status st = mdq_plan_x_sigma(J, &sd);
    assert_true(st == MDQ_E_DEGENERATE || sd.sigma_translation > 1e3 * s1.sigma_translation);
    /* bad arguments */
    assert_int_equal(mdq_plan_info_add(C, 0.0, 0.1, I), MDQ_E_RANGE);
    assert_int_equal(mdq_plan_info_add(C, NAN, 0.1, I), MDQ_E_NONFINITE);
    assert_int_equal(mdq_plan_info_add(NULL, 0.1, 0.1, I), MDQ_E_NULL);
    double bad[8] = {2, 0, 0, 0, 0, 0, 0, 0};
    assert_int_equal(mdq_plan_info_add(bad, 0.1, 0.1, I), MDQ_E_NOT_UNIT);
}

/* the selection beats random subsets of the same size on its own criterion, both criteria */
static void test_select_beats_random(void **state)
{
    (void)state;
    enum { M = 300, N = 8 };
    static double C[M][8], sr[M], st[M];
    for (int j = 0; j < M; j++) {
        rpose(0.6 * urand(), 150, C[j]);
        double t[3], q[4];
        mdq_dq_rotation(C[j], q);
        mdq_dq_translation(C[j], t);
        t[2] += 700;
        mdq_dq_from_qt(q, t, C[j]);
        sr[j] = 0.001;
        st[j] = 0.1;
    }
    double info0[NP * NP] = {0};
    for (int p = 0; p < NP; p++) info0[NP * p + p] = 1e-6 / ((p % 6) < 3 ? 1e-6 : 1e-2);
    for (int crit = 0; crit < 2; crit++) {
        mdq_plan_select_options o;
        mdq_plan_select_options_default(&o);
        o.criterion = crit ? MDQ_PLAN_A_OPTIMAL : MDQ_PLAN_D_OPTIMAL;
        o.scale_rotation_rad = 1e-3;
        o.scale_translation = 0.1;
        int chosen[N];
        double score;
        assert_int_equal(mdq_plan_select((const double(*)[8])C, sr, st, M, N, info0, &o, chosen, &score), MDQ_OK);
        for (int a = 0; a < N; a++)
            for (int b = a + 1; b < N; b++) assert_true(chosen[a] != chosen[b]);
        double I[NP * NP];
        memcpy(I, info0, sizeof I);
        for (int k = 0; k < N; k++) mdq_plan_info_add(C[chosen[k]], sr[chosen[k]], st[chosen[k]], I);
        mdq_plan_sigma ps;
        assert_int_equal(mdq_plan_x_sigma(I, &ps), MDQ_OK);
        int worse = 0;
        for (int d = 0; d < 50; d++) {
            memcpy(I, info0, sizeof I);
            for (int k = 0; k < N; k++) {
                int j = (int)(urand() * M);
                mdq_plan_info_add(C[j], sr[j], st[j], I);
            }
            mdq_plan_sigma rsg;
            if (mdq_plan_x_sigma(I, &rsg) != MDQ_OK) continue;
            if (crit == 0) worse += rsg.logdet_info_X > ps.logdet_info_X;
            else worse += rsg.sigma_rotation_rad * rsg.sigma_rotation_rad / 1e-6 +
                              rsg.sigma_translation * rsg.sigma_translation / 1e-2 <
                          -score;
        }
        assert_int_equal(worse, 0);
    }
    int chosen[N];
    assert_int_equal(mdq_plan_select((const double(*)[8])C, sr, st, M, M + 1, info0, NULL, chosen, NULL), MDQ_E_RANGE);
    assert_int_equal(mdq_plan_select(NULL, sr, st, M, N, info0, NULL, chosen, NULL), MDQ_E_NULL);
}

static void test_order(void **state)
{
    (void)state;
    /* poses on a line, shuffled: the order visits them monotonically from the start */
    enum { N = 9 };
    double P[N][8], start[8], q[4] = {1, 0, 0, 0};
    static const int xs[N] = {50, 10, 90, 30, 70, 20, 80, 40, 60};
    for (int i = 0; i < N; i++) {
        double t[3] = {xs[i], 0, 0};
        mdq_dq_from_qt(q, t, P[i]);
    }
    double t0[3] = {0, 0, 0};
    mdq_dq_from_qt(q, t0, start);
    int order[N];
    assert_int_equal(mdq_plan_order(start, (const double(*)[8])P, N, 300, order), MDQ_OK);
    for (int k = 0; k < N; k++) {
        double t[3];
        mdq_dq_translation(P[order[k]], t);
        assert_true(fabs(t[0] - 10 * (k + 1)) < 1e-9);
    }
    double c, c0;
    mdq_plan_path_length(start, (const double(*)[8])P, order, N, 300, &c);
    mdq_plan_path_length(start, (const double(*)[8])P, NULL, N, 300, &c0);
    assert_true(fabs(c - 90) < 1e-9);
    assert_true(c0 > c);
    /* random poses: 2-opt is no longer than the input order */
    enum { R = 25 };
    double Q[R][8];
    for (int i = 0; i < R; i++) rpose(1.0, 300, Q[i]);
    int o2[R];
    assert_int_equal(mdq_plan_order(start, (const double(*)[8])Q, R, 300, o2), MDQ_OK);
    mdq_plan_path_length(start, (const double(*)[8])Q, o2, R, 300, &c);
    mdq_plan_path_length(start, (const double(*)[8])Q, NULL, R, 300, &c0);
    assert_true(c <= c0);
    int seen[R] = {0};
    for (int i = 0; i < R; i++) seen[o2[i]]++;
    for (int i = 0; i < R; i++) assert_int_equal(seen[i], 1);
}

static void test_vision_noise_scale(void **state)
{
    (void)state;
    double a, b, prev_a = 0, prev_b = 0;
    assert_int_equal(mdq_plan_vision_noise_scale(500, 40, 900, &a, &b), MDQ_OK);
    assert_true(fabs(a - 1) < 1e-12 && fabs(b - 1) < 1e-12);
    for (double d = 300; d <= 2000; d += 100) {
        assert_int_equal(mdq_plan_vision_noise_scale(d, 40, 900, &a, &b), MDQ_OK);
        assert_true(a >= prev_a - 1e-12 && b >= prev_b - 1e-12);
        prev_a = a;
        prev_b = b;
    }
    /* twice the tag size at twice the distance: the same pixels, the same factor */
    double a2, b2;
    mdq_plan_vision_noise_scale(1000, 40, 900, &a, &b);
    mdq_plan_vision_noise_scale(2000, 80, 900, &a2, &b2);
    assert_true(fabs(a - a2) < 1e-12 && fabs(b - b2) < 1e-12);
    assert_int_equal(mdq_plan_vision_noise_scale(-1, 40, 900, &a, &b), MDQ_E_RANGE);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_info_matches_numeric_jacobian),
        cmocka_unit_test(test_sigma_scales_and_degenerates),
        cmocka_unit_test(test_select_beats_random),
        cmocka_unit_test(test_order),
        cmocka_unit_test(test_vision_noise_scale),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
