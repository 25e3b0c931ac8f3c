/* test_handeye.c - the accumulator, the solve, Algorithm 1 and the dual-arm relations. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mdq.h"

#include "synth.h"

/* ------------------------------------------------------------ fixtures -- */

/* The accumulator's counts through the accessor (its fields are private, mdq.h). */
static mdq_he_counts counts(const mdq_he_state *st)
{
    mdq_he_counts c;
    assert_int_equal(mdq_he_get_counts(st, &c), MDQ_OK);
    return c;
}

static void scale_translation(double x[8], double s)
{
    for (int i = 4; i < 8; i++) x[i] *= s;
}

static void flip(double x[8])
{
    for (int i = 0; i < 8; i++) x[i] = -x[i];
}

/* Station i (E, C) into st: an absolute sample, or with use_motions the motion from the
   previous station (kept in Ep, Cp), A negated on every flip_every-th one (0: never). */
static void add_station(mdq_he_state *st, mdq_setup setup, int use_motions, int flip_every, int i,
                        const double E[8], const double C[8], double Ep[8], double Cp[8])
{
    if (!use_motions) {
        assert_int_equal(mdq_he_add_sample(st, E, C), MDQ_OK);
        return;
    }
    if (i > 0) {
        double A[8], B[8];
        assert_int_equal(mdq_he_motion_from_samples(setup, Ep, Cp, E, C, A, B), MDQ_OK);
        if (flip_every && i % flip_every == 0) flip(A);
        assert_int_equal(mdq_he_add_motion(st, A, B), MDQ_OK);
    }
    memcpy(Ep, E, 8 * sizeof *Ep);
    memcpy(Cp, C, 8 * sizeof *Cp);
}

/* Ten stations turning about ax only (step rad apart), random translations; with noisy the
   camera poses carry 0.005 rad / 0.5 mm noise. Both setups, each must be degenerate. */
static void one_axis_degenerate(const double ax[3], double step, int noisy, const char *message)
{
    double X[8], Y[8];
    rand_pose(M_PI, 500.0, X);
    rand_pose(M_PI, 500.0, Y);
    for (int setup = 0; setup < 2; setup++) {
        mdq_he_state st;
        mdq_he_init(&st, (mdq_setup)setup);
        for (int i = 0; i < 10; i++) {
            double E[8], C[8], n[8], Cn[8], w[3] = {0, 0, 0}, t[3], tn[3];
            if (noisy)
                for (int k = 0; k < 3; k++) w[k] = gauss();
            for (int k = 0; k < 3; k++) t[k] = 100.0 * srand1();
            if (noisy)
                for (int k = 0; k < 3; k++) tn[k] = 0.5 * gauss();
            pose(ax, step * i, t, E);
            camera_of((mdq_setup)setup, X, Y, E, C);
            if (noisy) {
                pose(w, 0.005, tn, n);
                mul(C, n, Cn);
                memcpy(C, Cn, sizeof C);
            }
            assert_int_equal(mdq_he_add_sample(&st, E, C), MDQ_OK);
        }
        mdq_he_result res;
        assert_int_equal(mdq_he_solve(&st, NULL, &res), MDQ_E_DEGENERATE);
        assert_int_equal(res.observability, MDQ_REFINE_DEGENERATE);
        assert_non_null(res.message);
        if (message) assert_string_equal(res.message, message);
        double an = sqrt(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2]);
        double c = (res.suggested_axis[0] * ax[0] + res.suggested_axis[1] * ax[1] +
                    res.suggested_axis[2] * ax[2]) / an;
        if (!noisy) {
            assert_true(fabs(c) < 1e-6);          /* any direction but the one used */
            assert_true(fabs(sqrt(res.suggested_axis[0] * res.suggested_axis[0] +
                                  res.suggested_axis[1] * res.suggested_axis[1] +
                                  res.suggested_axis[2] * res.suggested_axis[2]) - 1.0) < 1e-9);
        }
    }
}

/* T_a * T_b == T_ab for 4x4 matrices (translations in mm: 1e-9 relative to 1 m) */
static void assert_product(const double Ta[16], const double Tb[16], const double Tab[16])
{
    for (int r = 0; r < 4; r++)
        for (int c = 0; c < 4; c++) {
            double v = 0.0;
            for (int k = 0; k < 4; k++) v += Ta[4 * r + k] * Tb[4 * k + c];
            assert_true(fabs(v - Tab[4 * r + c]) < 1e-9 * (c == 3 ? 1000.0 : 1.0));
        }
}

/* ------------------------------------------- O(1) state vs explicit sums -- */

/* K11 from the paper's relative motions over all pairs i < j, and the full 8x8 from the
   explicit absolute-pair rows (M_i - M_j), against the accumulated normal matrix. */
static void check_against_explicit(mdq_setup setup)
{
    enum { N = 12 };
    double X[8], Y[8], E[N][8], C[N][8], M[N][64], xs[8];
    rand_pose(M_PI, 800.0, X);
    rand_pose(M_PI, 800.0, Y);
    mdq_he_state st;
    assert_int_equal(mdq_he_init(&st, setup), MDQ_OK);
    for (int i = 0; i < N; i++) {
        rand_pose(2.5, 1500.0, E[i]);
        camera_of(setup, X, Y, E[i], C[i]);
        if (i % 3 == 1) flip(C[i]);          /* the accumulator must fix signs */
        if (i % 4 == 2) flip(E[i]);
        assert_int_equal(mdq_he_add_sample(&st, E[i], C[i]), MDQ_OK);
        assert_int_equal(mdq_he_sample_matrix(setup, E[i], C[i], M[i]), MDQ_OK);
        /* independently: M_i = H+8(e*) H-8(c) (eye-to-hand) or H+8(e) H-8(c), from dq.c */
        double el[8], hp[64], hm[64];
        if (setup == MDQ_EYE_TO_HAND) mdq_dq_conj(E[i], el);
        else memcpy(el, E[i], sizeof el);
        mdq_dq_hamiplus8(el, hp);
        mdq_dq_haminus8(C[i], hm);
        for (int r = 0; r < 8; r++)
            for (int c = 0; c < 8; c++) {
                double v = 0.0;
                for (int k = 0; k < 8; k++) v += hp[8 * r + k] * hm[8 * k + c];
                assert_true(fabs(v - M[i][8 * r + c]) < 1e-9 * (1.0 + fabs(v)));
            }
    }
    assert_int_equal(counts(&st).n_pending, 0);
    /* explicit sign consistency from the truth: M_i x = +y */
    memcpy(xs, X, sizeof xs);
    double y0[8];
    for (int r = 0; r < 8; r++) {
        y0[r] = 0.0;
        for (int k = 0; k < 8; k++) y0[r] += M[0][8 * r + k] * xs[k];
    }
    for (int i = 1; i < N; i++) {
        double dot = 0.0;
        for (int r = 0; r < 4; r++) {
            double yr = 0.0;
            for (int k = 0; k < 8; k++) yr += M[i][8 * r + k] * xs[k];
            dot += yr * y0[r];
        }
        if (dot < 0.0)
            for (int k = 0; k < 64; k++) M[i][k] = -M[i][k];
    }
    double ref[64] = {0}, k11[16] = {0};
    for (int i = 0; i < N; i++)
        for (int j = i + 1; j < N; j++) {
            double D[64], A[8], B[8], Q[64];
            for (int k = 0; k < 64; k++) D[k] = M[i][k] - M[j][k];
            for (int r = 0; r < 8; r++)
                for (int c = 0; c < 8; c++)
                    for (int k = 0; k < 8; k++) ref[8 * r + c] += D[8 * k + r] * D[8 * k + c];
            assert_int_equal(mdq_he_motion_from_samples(setup, E[i], C[i], E[j], C[j], A, B),
                             MDQ_OK);
            if (A[0] * B[0] < 0.0) flip(B);
            assert_int_equal(mdq_he_motion_matrix(A, B, Q), MDQ_OK);
            for (int r = 0; r < 4; r++)
                for (int c = 0; c < 4; c++)
                    for (int k = 0; k < 4; k++) k11[4 * r + c] += Q[8 * k + r] * Q[8 * k + c];
            /* Q_AB x = 0 for the truth: the paper's equation itself */
            for (int r = 0; r < 8; r++) {
                double s = 0.0;
                for (int k = 0; k < 8; k++) s += Q[8 * r + k] * xs[k];
                assert_true(fabs(s) < 1e-9 * (1.0 + fabs(xs[4]) + fabs(xs[5])));
            }
        }
    double ntn[64], big = 0.0;
    int64_t nb;
    assert_int_equal(mdq_he_normal(&st, ntn, &nb), MDQ_OK);
    assert_int_equal(nb, N * (N - 1) / 2);
    for (int k = 0; k < 64; k++) big = fmax(big, fabs(ref[k]));
    for (int k = 0; k < 64; k++) assert_true(fabs(ntn[k] - ref[k]) <= 1e-12 * big);
    double big11 = 0.0;
    for (int k = 0; k < 16; k++) big11 = fmax(big11, fabs(k11[k]));
    for (int r = 0; r < 4; r++)
        for (int c = 0; c < 4; c++)
            assert_true(fabs(ntn[8 * (r + 4) + c + 4] - k11[4 * r + c]) <= 1e-12 * big11);
    /* the identity T11'T11 = N^2 I - S^T S */
    double S[16] = {0};
    for (int i = 0; i < N; i++)
        for (int r = 0; r < 4; r++)
            for (int c = 0; c < 4; c++) S[4 * r + c] += M[i][8 * r + c];
    for (int r = 0; r < 4; r++)
        for (int c = 0; c < 4; c++) {
            double v = (r == c ? (double)N * N : 0.0);
            for (int k = 0; k < 4; k++) v -= S[4 * k + r] * S[4 * k + c];
            assert_true(fabs(ntn[8 * (r + 4) + c + 4] - v) <= 1e-11 * N * N);
        }
}

static void test_accumulator_matches_explicit_eye_to_hand(void **s)
{
    (void)s;
    check_against_explicit(MDQ_EYE_TO_HAND);
}
static void test_accumulator_matches_explicit_eye_in_hand(void **s)
{
    (void)s;
    check_against_explicit(MDQ_EYE_IN_HAND);
}

/* The paper's stacked relative-motion system solved by SVD gives the same X. */
static void test_stacked_svd_agrees(void **s)
{
    (void)s;
    enum { N = 8, ROWS = 4 * (N - 1) };
    double X[8], Y[8], E[N][8], C[N][8], T11[ROWS * 4], work[ROWS * 4], sv[4], V[16];
    rand_pose(M_PI, 300.0, X);
    rand_pose(M_PI, 300.0, Y);
    mdq_he_state st;
    mdq_he_init(&st, MDQ_EYE_TO_HAND);
    for (int i = 0; i < N; i++) {
        rand_pose(3.0, 1000.0, E[i]);
        camera_of(MDQ_EYE_TO_HAND, X, Y, E[i], C[i]);
        assert_int_equal(mdq_he_add_sample(&st, E[i], C[i]), MDQ_OK);
    }
    for (int i = 0; i + 1 < N; i++) {   /* consecutive motions, as a user would stack them */
        double A[8], B[8], Q[64];
        mdq_he_motion_from_samples(MDQ_EYE_TO_HAND, E[i], C[i], E[i + 1], C[i + 1], A, B);
        if (A[0] * B[0] < 0.0) flip(B);
        mdq_he_motion_matrix(A, B, Q);
        for (int r = 0; r < 4; r++)
            for (int c = 0; c < 4; c++) T11[4 * (4 * i + r) + c] = Q[8 * r + c];
    }
    assert_int_equal(mdq_svd(T11, ROWS, 4, sv, V, work), MDQ_OK);
    mdq_he_result res;
    assert_int_equal(mdq_he_solve(&st, NULL, &res), MDQ_OK);
    double dot = 0.0;
    for (int i = 0; i < 4; i++) dot += V[4 * i + 3] * res.dq[i];
    assert_true(fabs(fabs(dot) - 1.0) < 1e-12);
    assert_true(sv[3] < 1e-12 * sv[0]);
}

/* --------------------------------------------------- noise-free recovery -- */

static void recover(mdq_setup setup, int n, double spread, double max_t, int near_pi,
                    double unit, int use_motions)
{
    double X[8], Y[8], E0[8];
    rand_pose(M_PI, max_t, X);
    rand_pose(M_PI, max_t, Y);
    scale_translation(X, unit);
    scale_translation(Y, unit);
    rand_pose(M_PI, max_t * unit, E0);
    mdq_he_state st;
    mdq_he_init(&st, setup);
    double Ep[8] = {0}, Cp[8] = {0};
    for (int i = 0; i < n; i++) {
        double E[8], C[8], d[8], a[3], t[3];
        rand_axis(a);
        for (int k = 0; k < 3; k++) t[k] = max_t * unit * srand1();
        /* near_pi: every station ~180 degrees (+- 0.5 deg) away from the first one */
        double ang = near_pi && i > 0 ? M_PI - 0.0087 * urand() : spread * urand();
        pose(a, ang, t, d);
        mul(E0, d, E);
        camera_of(setup, X, Y, E, C);
        if (i % 2) flip(C);
        add_station(&st, setup, use_motions, 3, i, E, C, Ep, Cp);
    }
    mdq_he_result res;
    mdq_status status = mdq_he_solve(&st, NULL, &res);
    assert_int_equal(status, MDQ_OK);
    double er, et;
    pose_error(X, res.dq, &er, &et);
    assert_true(er < 1e-9);
    assert_true(et < 1e-6 * unit);
    assert_true(mdq_dq_check_unit(res.dq) == MDQ_OK);
    assert_true(res.dq[0] >= 0.0);
    assert_true(res.residual_rotation_rad < 1e-6);
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
    assert_true(res.residual_rotation == res.residual_rotation_rad);   /* deprecated alias */
#pragma GCC diagnostic pop
    assert_true(res.condition >= 1.0 && isfinite(res.condition));
    mdq_he_counts c = counts(&st);
    assert_int_equal(c.setup, setup);
    assert_int_equal(c.n_samples + c.n_side + c.n_motions + c.n_pending,
                     use_motions ? n - 1 : n);
    assert_int_equal(use_motions ? c.n_samples : c.n_motions, 0);
    assert_int_equal(mdq_he_get_counts(NULL, &c), MDQ_E_NULL);
    assert_int_equal(mdq_he_get_counts(&st, NULL), MDQ_E_NULL);
}

static void test_exact_eye_to_hand(void **s)
{
    (void)s;
    for (int k = 0; k < 20; k++) recover(MDQ_EYE_TO_HAND, 3 + k, 2.0, 2000.0, 0, 1.0, 0);
}
static void test_exact_eye_in_hand(void **s)
{
    (void)s;
    for (int k = 0; k < 20; k++) recover(MDQ_EYE_IN_HAND, 3 + k, 2.0, 2000.0, 0, 1.0, 0);
}
static void test_exact_metres(void **s)
{
    (void)s;
    for (int k = 0; k < 10; k++) {
        recover(MDQ_EYE_TO_HAND, 10, 2.0, 2000.0, 0, 1e-3, 0);
        recover(MDQ_EYE_IN_HAND, 10, 2.0, 2000.0, 0, 1e-3, 0);
    }
}
static void test_exact_near_180(void **s)
{
    (void)s;
    for (int k = 0; k < 20; k++) {
        recover(MDQ_EYE_TO_HAND, 6 + k % 5, 0.0, 1000.0, 1, 1.0, 0);
        recover(MDQ_EYE_IN_HAND, 6 + k % 5, 0.0, 1000.0, 1, 1.0, 0);
    }
}
static void test_exact_full_range(void **s)
{
    (void)s;   /* relative rotations anywhere in [0, 180] degrees */
    for (int k = 0; k < 20; k++) recover(k % 2 ? MDQ_EYE_IN_HAND : MDQ_EYE_TO_HAND,
                                         8, M_PI, 2000.0, 0, 1.0, 0);
}
static void test_exact_motions(void **s)
{
    (void)s;
    for (int k = 0; k < 10; k++) {
        recover(MDQ_EYE_TO_HAND, 8, 2.5, 1000.0, 0, 1.0, 1);
        recover(MDQ_EYE_IN_HAND, 8, 2.5, 1000.0, 0, 1.0, 1);
    }
}
static void test_exact_many_samples(void **s)
{
    (void)s;   /* the Welford state stays exact over many samples */
    recover(MDQ_EYE_TO_HAND, 20000, 2.0, 2000.0, 0, 1.0, 0);
}

/* A station exactly 180 degrees from the only accepted one is held, then resolved. */
static void test_pending_exact_half_turn(void **s)
{
    (void)s;
    double X[8], Y[8], E[8], C[8], a[3] = {0, 0, 1}, b[3] = {1, 0, 0}, c[3] = {0, 1, 1};
    double t0[3] = {0, 0, 0}, t1[3] = {100, -50, 20}, t2[3] = {-30, 80, 10};
    rand_pose(M_PI, 500.0, X);
    rand_pose(M_PI, 500.0, Y);
    mdq_he_state st;
    mdq_he_init(&st, MDQ_EYE_TO_HAND);
    pose(a, 0.0, t0, E);
    camera_of(MDQ_EYE_TO_HAND, X, Y, E, C);
    assert_int_equal(mdq_he_add_sample(&st, E, C), MDQ_OK);
    pose(a, M_PI, t1, E);          /* exactly 180 degrees away: sign undecidable */
    camera_of(MDQ_EYE_TO_HAND, X, Y, E, C);
    flip(C);
    assert_int_equal(mdq_he_add_sample(&st, E, C), MDQ_OK);
    assert_int_equal(counts(&st).n_side, 1);       /* undecidable against main: its own group */
    assert_int_equal(counts(&st).n_samples, 1);
    pose(c, 2.0, t2, E);          /* decisive against both groups */
    camera_of(MDQ_EYE_TO_HAND, X, Y, E, C);
    assert_int_equal(mdq_he_add_sample(&st, E, C), MDQ_OK);
    assert_int_equal(counts(&st).n_side, 0);       /* the new sample tied both groups: merged */
    assert_int_equal(counts(&st).n_samples, 3);
    pose(b, 1.0, t1, E);
    camera_of(MDQ_EYE_TO_HAND, X, Y, E, C);
    assert_int_equal(mdq_he_add_sample(&st, E, C), MDQ_OK);
    mdq_he_result res;
    assert_int_equal(mdq_he_solve(&st, NULL, &res), MDQ_OK);
    double er, et;
    pose_error(X, res.dq, &er, &et);
    assert_true(er < 1e-9 && et < 1e-6);
}

/* Motions at exactly 180 degrees are held until the decided motions fix the rotation
   (then their sign is voted by it), or decided at solve time by fit. */
static void test_pending_motion_half_turns(void **s)
{
    (void)s;
    for (int late = 0; late < 2; late++) {
        double X[8], Y[8], E0[8], C0[8];
        rand_pose(M_PI, 500.0, X);
        rand_pose(M_PI, 500.0, Y);
        rand_pose(M_PI, 500.0, E0);
        camera_of(MDQ_EYE_IN_HAND, X, Y, E0, C0);
        mdq_he_state st;
        mdq_he_init(&st, MDQ_EYE_IN_HAND);
        /* late = 0: two ordinary motions last, so the held ones are voted on add;
           late = 1: only one ordinary motion, so they are decided at solve time */
        int n = late ? 4 : 5;
        for (int i = 0; i < n; i++) {
            double a[3], t[3] = {100.0 * i, 20, -40}, d[8], E[8], C[8], A[8], B[8];
            rand_axis(a);
            pose(a, i < 3 ? M_PI : 1.0 + 0.3 * i, t, d);
            mul(E0, d, E);
            camera_of(MDQ_EYE_IN_HAND, X, Y, E, C);
            mdq_he_motion_from_samples(MDQ_EYE_IN_HAND, E0, C0, E, C, A, B);
            if (i == 1) flip(B);
            assert_int_equal(mdq_he_add_motion(&st, A, B), MDQ_OK);
            if (i == 2) assert_int_equal(counts(&st).n_pending, 3);
        }
        assert_int_equal(counts(&st).n_pending, late ? 3 : 0);
        assert_int_equal(counts(&st).n_motions, late ? 1 : 5);
        mdq_he_result res;
        assert_int_equal(mdq_he_solve(&st, NULL, &res), MDQ_OK);
        assert_int_equal(res.n_pending, late ? 3 : 0);
        assert_int_equal(res.n_motions, n);
        double er, et;
        pose_error(X, res.dq, &er, &et);
        assert_true(er < 1e-9 && et < 1e-6);
    }
}

static void test_pending_buffer_full(void **s)
{
    (void)s;
    double a[3] = {0, 0, 1}, b[3] = {1, 0, 0}, t[3] = {0, 0, 0}, E[8], C[8];
    mdq_he_state st;
    mdq_he_init(&st, MDQ_EYE_TO_HAND);
    pose(a, 0.0, t, E);
    assert_int_equal(mdq_he_add_sample(&st, E, E), MDQ_OK);   /* main */
    pose(a, M_PI, t, E);
    assert_int_equal(mdq_he_add_sample(&st, E, E), MDQ_OK);   /* side */
    assert_int_equal(counts(&st).n_side, 1);
    pose(b, M_PI, t, E);          /* 180 degrees from both groups: held */
    memcpy(C, E, sizeof C);
    for (int i = 0; i < MDQ_HE_PENDING_MAX; i++)
        assert_int_equal(mdq_he_add_sample(&st, E, C), MDQ_OK);
    assert_int_equal(counts(&st).n_pending, MDQ_HE_PENDING_MAX);
    mdq_he_state before = st;
    assert_int_equal(mdq_he_add_sample(&st, E, C), MDQ_E_SIGN_AMBIGUOUS);
    assert_memory_equal(&before, &st, sizeof st);
}

/* ------------------------------------------------- errors and degeneracy -- */

static void test_degenerate_parallel_axes(void **s)
{
    (void)s;
    const double ax[3] = {0.3, -0.2, 0.9};
    one_axis_degenerate(ax, 0.2, 0, NULL);
}

/* The robot turns about one axis exactly, the camera poses are noisy: the closed form's own
   gap test may pass on the noise, but the robot's rotations make X unobservable. */
static void test_degenerate_noisy_camera(void **s)
{
    (void)s;
    const double ax[3] = {-0.5, 0.2, 0.4};
    one_axis_degenerate(ax, 0.3, 1, "degenerate: every rotation is about one axis; "
                                    "rotate about suggested_axis");
}

static void test_degenerate_no_rotation(void **s)
{
    (void)s;
    double a[3] = {1, 0, 0};
    mdq_he_state st;
    mdq_he_init(&st, MDQ_EYE_TO_HAND);
    for (int i = 0; i < 6; i++) {
        double E[8], t[3] = {10.0 * i, 5.0 * i * i, -3.0 * i};
        pose(a, 0.4, t, E);
        assert_int_equal(mdq_he_add_sample(&st, E, E), MDQ_OK);
    }
    mdq_he_result res;
    assert_int_equal(mdq_he_solve(&st, NULL, &res), MDQ_E_DEGENERATE);
    assert_int_equal(res.observability, MDQ_REFINE_DEGENERATE);
    assert_string_equal(res.message, "degenerate: the robot never rotates; rotate about two "
                                     "different axes");
}

static void test_too_few(void **s)
{
    (void)s;
    double E[8], C[8];
    mdq_he_state st;
    mdq_he_result res;
    mdq_he_init(&st, MDQ_EYE_TO_HAND);
    assert_int_equal(mdq_he_solve(&st, NULL, &res), MDQ_E_TOO_FEW);
    for (int i = 0; i < 2; i++) {
        rand_pose(2.0, 100.0, E);
        rand_pose(2.0, 100.0, C);
        mdq_he_add_sample(&st, E, C);
        assert_int_equal(mdq_he_solve(&st, NULL, &res), MDQ_E_TOO_FEW);
    }
}

static void test_invalid_inputs_leave_state(void **s)
{
    (void)s;
    double E[8], C[8], bad[8];
    mdq_he_state st;
    mdq_he_init(&st, MDQ_EYE_TO_HAND);
    rand_pose(2.0, 100.0, E);
    rand_pose(2.0, 100.0, C);
    assert_int_equal(mdq_he_add_sample(&st, E, C), MDQ_OK);
    mdq_he_state before = st;
    memcpy(bad, E, sizeof bad);
    bad[2] = NAN;
    assert_int_equal(mdq_he_add_sample(&st, bad, C), MDQ_E_NONFINITE);
    bad[2] = INFINITY;
    assert_int_equal(mdq_he_add_sample(&st, C, bad), MDQ_E_NONFINITE);
    memset(bad, 0, sizeof bad);
    assert_int_equal(mdq_he_add_sample(&st, bad, C), MDQ_E_NOT_UNIT);
    memcpy(bad, E, sizeof bad);
    for (int i = 0; i < 4; i++) bad[i] *= 1.1;
    assert_int_equal(mdq_he_add_sample(&st, bad, C), MDQ_E_NOT_UNIT);
    assert_int_equal(mdq_he_add_motion(&st, bad, C), MDQ_E_NOT_UNIT);
    assert_int_equal(mdq_he_add_sample(NULL, E, C), MDQ_E_NULL);
    assert_int_equal(mdq_he_add_sample(&st, NULL, C), MDQ_E_NULL);
    assert_memory_equal(&before, &st, sizeof st);
    assert_int_equal(mdq_he_init(&st, (mdq_setup)7), MDQ_E_RANGE);
    mdq_he_options opt = {-1, 1e-12};
    mdq_he_result res;
    assert_int_equal(mdq_he_solve(&before, &opt, &res), MDQ_E_RANGE);
    assert_int_equal(mdq_he_solve(&before, NULL, NULL), MDQ_E_NULL);
}

/* ------------------------------------------------------- Algorithm 1 ---- */

/* With noise, the iterations never increase the weighted objective they minimise and
   the estimate is close to the truth; with max_iterations = 0 it is the two-stage answer. */
static void test_algorithm1_noisy(void **s)
{
    (void)s;
    double er_sum[2] = {0, 0}, et_sum[2] = {0, 0};
    for (int trial = 0; trial < 30; trial++) {
        double X[8], Y[8];
        rand_pose(M_PI, 400.0, X);
        rand_pose(M_PI, 200.0, Y);
        mdq_he_state st;
        mdq_he_init(&st, MDQ_EYE_TO_HAND);
        for (int i = 0; i < 20; i++) {
            double E[8], C[8], n[8], a[3], t[3];
            rand_pose(1.5, 600.0, E);
            camera_of(MDQ_EYE_TO_HAND, X, Y, E, C);
            rand_axis(a);
            for (int k = 0; k < 3; k++) t[k] = 0.5 * gauss();
            pose(a, 0.002 * gauss(), t, n);
            double Cn[8];
            mul(C, n, Cn);
            assert_int_equal(mdq_he_add_sample(&st, E, Cn), MDQ_OK);
        }
        mdq_he_options iter = {20, 1e-12};
        mdq_he_result r0, r1;
        assert_int_equal(mdq_he_solve(&st, NULL, &r0), MDQ_OK);   /* default: two-stage */
        assert_int_equal(mdq_he_solve(&st, &iter, &r1), MDQ_OK);
        assert_int_equal(r0.iterations, 0);
        assert_true(r1.iterations <= 20);
        double er, et;
        pose_error(X, r0.dq, &er, &et);
        er_sum[0] += er * er; et_sum[0] += et * et;
        pose_error(X, r1.dq, &er, &et);
        er_sum[1] += er * er; et_sum[1] += et * et;
        assert_true(er < 0.01 && et < 10.0);
        /* never a worse fit in both row families at once */
        assert_true(r1.residual_rotation_rad <= r0.residual_rotation_rad * (1 + 1e-9) ||
                    r1.residual_translation <= r0.residual_translation * (1 + 1e-9));
    }
    print_message("rms rotation error two-stage %.3g rad, algorithm 1 %.3g rad\n",
                  sqrt(er_sum[0] / 30), sqrt(er_sum[1] / 30));
    print_message("rms translation error two-stage %.3g mm, algorithm 1 %.3g mm\n",
                  sqrt(et_sum[0] / 30), sqrt(et_sum[1] / 30));
    /* joint use of translation rows must not make the estimate worse on average */
    assert_true(sqrt(et_sum[1]) <= 1.05 * sqrt(et_sum[0]));
}

/* Noisy stations over the full rotation range (many pairs near 180 degrees, where OpenCV
   4.6's Tsai and Daniilidis fail): absolute samples and all-pairs motions both stay close. */
static void test_noisy_full_range(void **s)
{
    (void)s;
    enum { N = 25 };
    for (int trial = 0; trial < 10; trial++) {
        double X[8], Y[8], E[N][8], C[N][8];
        rand_pose(M_PI, 500.0, X);
        rand_pose(M_PI, 300.0, Y);
        mdq_he_state abs_st, mot_st;
        mdq_he_init(&abs_st, MDQ_EYE_TO_HAND);
        mdq_he_init(&mot_st, MDQ_EYE_TO_HAND);
        for (int i = 0; i < N; i++) {
            double n[8], a[3], t[3], Ct[8];
            rand_pose(M_PI, 800.0, E[i]);
            camera_of(MDQ_EYE_TO_HAND, X, Y, E[i], Ct);
            rand_axis(a);
            for (int k = 0; k < 3; k++) t[k] = 2.0 * gauss();
            pose(a, 0.05 * gauss(), t, n);     /* ~3 degrees, like the real jhu tags */
            mul(Ct, n, C[i]);
            if (i % 2) flip(C[i]);
            assert_int_equal(mdq_he_add_sample(&abs_st, E[i], C[i]), MDQ_OK);
        }
        for (int i = 0; i < N; i++)
            for (int j = i + 1; j < N; j++) {
                double A[8], B[8];
                mdq_he_motion_from_samples(MDQ_EYE_TO_HAND, E[i], C[i], E[j], C[j], A, B);
                assert_int_equal(mdq_he_add_motion(&mot_st, A, B), MDQ_OK);
            }
        mdq_he_result ra, rm;
        assert_int_equal(mdq_he_solve(&abs_st, NULL, &ra), MDQ_OK);
        assert_int_equal(mdq_he_solve(&mot_st, NULL, &rm), MDQ_OK);
        double er, et;
        pose_error(X, ra.dq, &er, &et);
        assert_true(er < 0.04 && et < 30.0);
        pose_error(X, rm.dq, &er, &et);
        assert_true(er < 0.04 && et < 30.0);
    }
}

/* ------------------------------------------------ motion checks (weak) -- */

/* Camera noise in the camera pose's own frame: sr rad per axis, st per axis. */
static void camera_noise(double C[8], double sr, double st)
{
    double w[3] = {gauss(), gauss(), gauss()}, t[3] = {st * gauss(), st * gauss(), st * gauss()};
    double n[8], out[8];
    pose(w, sr * sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]), t, n);
    mul(C, n, out);
    memcpy(C, out, sizeof out);
}

static double norm3(const double v[3])
{
    return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

/* 3-degree motions with noise: the closed form used to say "ok" (condition ~1.1) with an
   error of several degrees and tens of mm; now weak, with the un-excited axis suggested.
   The robot rotates about axes in its x-y plane only, so the axis to add is z. Samples and
   motions (A = the robot motion) both. */
static void test_weak_small_motions(void **s)
{
    (void)s;
    for (int use_motions = 0; use_motions < 2; use_motions++)
        for (int trial = 0; trial < 10; trial++) {
            double X[8], Y[8], R0[8], Ep[8] = {0}, Cp[8] = {0};
            rand_pose(M_PI, 500.0, X);
            rand_pose(M_PI, 300.0, Y);
            rand_pose(M_PI, 0.0, R0);
            mdq_he_state st;
            mdq_he_init(&st, MDQ_EYE_TO_HAND);
            for (int i = 0; i < 12; i++) {
                double phi = 2.0 * M_PI * urand(), w[3] = {cos(phi), sin(phi), 0.05 * gauss()};
                double q[4], qe[4], t[3] = {300 * srand1(), 300 * srand1(), 300 * srand1()};
                double E[8], C[8];
                assert_int_equal(mdq_q_from_axis_angle(w, 0.026 * srand1() + 1e-9, q), MDQ_OK);
                mdq_q_mul(q, R0, qe);    /* Exp(w) R0: robot-frame rotations, +-1.5 deg */
                mdq_dq_from_qt(qe, t, E);
                camera_of(MDQ_EYE_TO_HAND, X, Y, E, C);
                camera_noise(C, 0.002, 0.2);
                add_station(&st, MDQ_EYE_TO_HAND, use_motions, 0, i, E, C, Ep, Cp);
            }
            mdq_he_result res;
            mdq_status status = mdq_he_solve(&st, NULL, &res);
            assert_true(status == MDQ_OK || status == MDQ_E_DEGENERATE);
            if (status == MDQ_E_DEGENERATE) {
                assert_int_equal(res.observability, MDQ_REFINE_DEGENERATE);
            } else {
                assert_int_equal(res.observability, MDQ_REFINE_WEAK);
                assert_string_equal(res.message, "weak: every relative rotation is under 10 "
                                                 "degrees; rotate further, e.g. about "
                                                 "suggested_axis");
            }
            assert_true(res.max_relative_rotation_rad > 0.0 &&
                        res.max_relative_rotation_rad < MDQ_REFINE_WEAK_ANGLE);
            assert_true(fabs(norm3(res.suggested_axis) - 1.0) < 1e-9);
            assert_true(fabs(res.suggested_axis[2]) > 0.9);   /* the un-excited z */
            assert_true(res.rotation_spread_rad[0] <= res.rotation_spread_rad[1] &&
                        res.rotation_spread_rad[1] <= res.rotation_spread_rad[2]);
            assert_true(res.rotation_spread_rad[0] < 0.5 * res.rotation_spread_rad[1]);
            if (trial == 0) {
                double er = 0.0, et = 0.0;
                if (status == MDQ_OK) pose_error(X, res.dq, &er, &et);
                print_message("3-degree %s: %s, %s, condition %.3g, error %.3g rad %.3g mm, "
                              "axis %.2f %.2f %.2f\n", use_motions ? "motions" : "samples",
                              mdq_status_name(status), res.message, res.condition, er, et,
                              res.suggested_axis[0], res.suggested_axis[1],
                              res.suggested_axis[2]);
            }
        }
}

/* Large rotations about nearly one axis (0.6 deg wobble): weak, "nearly parallel", and the
   suggested axis is perpendicular to the one the robot used. */
static void test_weak_parallel_axes(void **s)
{
    (void)s;
    double X[8], Y[8], R0[8], ax[3] = {0.3, -0.2, 0.9};
    double an = norm3(ax);
    rand_pose(M_PI, 500.0, X);
    rand_pose(M_PI, 300.0, Y);
    rand_pose(M_PI, 0.0, R0);
    mdq_he_state st;
    mdq_he_init(&st, MDQ_EYE_TO_HAND);
    for (int i = 0; i < 10; i++) {
        double w[3] = {gauss(), gauss(), gauss()}, q[4], q1[4], q2[4], E[8], C[8];
        double t[3] = {300 * srand1(), 300 * srand1(), 300 * srand1()};
        mdq_q_from_axis_angle(ax, 1.6 * srand1(), q);
        mdq_q_from_axis_angle(w, 0.01, q1);
        mdq_q_mul(q1, q, q2);
        mdq_q_mul(q2, R0, q);
        mdq_dq_from_qt(q, t, E);
        camera_of(MDQ_EYE_TO_HAND, X, Y, E, C);
        assert_int_equal(mdq_he_add_sample(&st, E, C), MDQ_OK);
    }
    mdq_he_result res;
    assert_int_equal(mdq_he_solve(&st, NULL, &res), MDQ_OK);
    assert_int_equal(res.observability, MDQ_REFINE_WEAK);
    assert_string_equal(res.message,
                        "weak: rotation axes are nearly parallel; rotate about suggested_axis");
    assert_true(res.max_relative_rotation_rad > 1.0);
    assert_true(res.rotation_spread_rad[1] < MDQ_REFINE_WEAK_SPREAD);
    assert_true(fabs(norm3(res.suggested_axis) - 1.0) < 1e-9);
    double c = (res.suggested_axis[0] * ax[0] + res.suggested_axis[1] * ax[1] +
                res.suggested_axis[2] * ax[2]) / an;
    assert_true(fabs(c) < 0.1);
}

/* Well-spread stations: observable, no axis suggested; the spreads and the largest relative
   rotation agree with the refinement's exact ones (the closed form's max is a lower bound
   within 2x, its spreads equal the refinement's to first order for small spreads). */
static void test_observable_good_data(void **s)
{
    (void)s;
    enum { N = 15 };
    static mdq_refine_sample store[N];
    mdq_refine_detail det[N];
    for (int spread = 0; spread < 2; spread++) {
        double X[8], Y[8], R0[8];
        rand_pose(M_PI, 500.0, X);
        rand_pose(M_PI, 300.0, Y);
        rand_pose(M_PI, 0.0, R0);
        mdq_he_state st;
        mdq_refine_buffer buf;
        mdq_he_init(&st, MDQ_EYE_IN_HAND);
        mdq_refine_init(&buf, MDQ_EYE_IN_HAND, store, N);
        for (int i = 0; i < N; i++) {
            double E[8], C[8], w[3], q[4], qe[4], t[3] = {400 * srand1(), 400 * srand1(),
                                                           400 * srand1()};
            rand_axis(w);
            mdq_q_from_axis_angle(w, (spread ? 0.35 : M_PI) * urand() + 1e-9, q);
            mdq_q_mul(q, R0, qe);
            mdq_dq_from_qt(qe, t, E);
            camera_of(MDQ_EYE_IN_HAND, X, Y, E, C);
            camera_noise(C, 0.001, 0.1);
            assert_int_equal(mdq_he_add_sample(&st, E, C), MDQ_OK);
            assert_int_equal(mdq_refine_add(&buf, E, C), MDQ_OK);
        }
        mdq_he_result res;
        mdq_refine_result rr;
        assert_int_equal(mdq_he_solve(&st, NULL, &res), MDQ_OK);
        assert_int_equal(mdq_refine_solve(&buf, NULL, &rr, det), MDQ_OK);
        assert_int_equal(res.observability, MDQ_REFINE_OBSERVABLE);
        assert_int_equal(rr.observability, MDQ_REFINE_OBSERVABLE);
        assert_string_equal(res.message, "observable");
        assert_true(res.suggested_axis[0] == 0.0 && res.suggested_axis[1] == 0.0 &&
                    res.suggested_axis[2] == 0.0);
        assert_true(res.max_relative_rotation_rad <= rr.max_relative_rotation_rad + 1e-9);
        assert_true(res.max_relative_rotation_rad >= 0.5 * rr.max_relative_rotation_rad);
        for (int k = 0; k < 3; k++)
            if (spread)   /* up to 20 degrees: first-order agreement */
                assert_true(fabs(res.rotation_spread_rad[k] - rr.rotation_spread_rad[k]) <
                            0.05 * rr.rotation_spread_rad[k]);
        print_message("%s: spread %.3f %.3f %.3f (refine %.3f %.3f %.3f), max rotation %.3f "
                      "(refine %.3f)\n", spread ? "20 deg" : "full range",
                      res.rotation_spread_rad[0], res.rotation_spread_rad[1],
                      res.rotation_spread_rad[2], rr.rotation_spread_rad[0],
                      rr.rotation_spread_rad[1], rr.rotation_spread_rad[2],
                      res.max_relative_rotation_rad, rr.max_relative_rotation_rad);
    }
}

/* The 42 real pairs shipped in examples/jhu_pairs.csv (eye-to-hand, metres -> mm). */
static void test_observable_jhu(void **s)
{
    (void)s;
    FILE *f = fopen(MDQ_SOURCE_DIR "/examples/jhu_pairs.csv", "r");
    assert_non_null(f);
    char line[1024];
    int n = 0;
    mdq_he_state st;
    mdq_he_init(&st, MDQ_EYE_TO_HAND);
    while (fgets(line, sizeof line, f)) {
        if (line[0] == '#' || line[0] == 'i') continue;   /* comments, header */
        double v[15];
        char *p = line;
        for (int k = 0; k < 15; k++) {
            char *end;
            v[k] = strtod(p, &end);
            assert_true(end != p);
            p = *end == ',' ? end + 1 : end;
        }
        double qr[4] = {v[4], v[5], v[6], v[7]}, tr[3] = {1e3 * v[1], 1e3 * v[2], 1e3 * v[3]};
        double qc[4] = {v[11], v[12], v[13], v[14]};
        double tc[3] = {1e3 * v[8], 1e3 * v[9], 1e3 * v[10]}, E[8], C[8];
        assert_int_equal(mdq_dq_from_qt(qr, tr, E), MDQ_OK);
        assert_int_equal(mdq_dq_from_qt(qc, tc, C), MDQ_OK);
        assert_int_equal(mdq_he_add_sample(&st, E, C), MDQ_OK);
        n++;
    }
    fclose(f);
    assert_int_equal(n, 42);
    mdq_he_result res;
    assert_int_equal(mdq_he_solve(&st, NULL, &res), MDQ_OK);
    assert_int_equal(res.observability, MDQ_REFINE_OBSERVABLE);
    assert_string_equal(res.message, "observable");
    assert_true(res.max_relative_rotation_rad > 3.0);   /* a pair ~179 degrees apart */
    assert_true(res.rotation_spread_rad[1] > MDQ_REFINE_WEAK_SPREAD);
    assert_int_equal(res.ambiguous, 0);
    print_message("jhu: %s, max relative rotation %.3f rad, spread %.3f %.3f %.3f, "
                  "condition %.3g\n", res.message, res.max_relative_rotation_rad,
                  res.rotation_spread_rad[0], res.rotation_spread_rad[1],
                  res.rotation_spread_rad[2], res.condition);
}

/* ------------------------------------------------------------- dual arm -- */

static void test_dual_arm_relations(void **s)
{
    (void)s;
    double Tca1[8], Tca2[8], Te1[8], Te2[8], got[8], M1[16], M2[16], Me[16], out[16];
    rand_pose(M_PI, 1000.0, Tca1);  /* T_robot_ca1 */
    rand_pose(M_PI, 1000.0, Tca2);  /* T_robot_ca2 */
    rand_pose(M_PI, 1000.0, Te1);
    rand_pose(M_PI, 1000.0, Te2);
    /* eq. (1) against 4x4 matrices: T_ca1_ca2 = T_robot_ca1^-1 T_robot_ca2 */
    assert_int_equal(mdq_he_cam_to_cam(Tca1, Tca2, got), MDQ_OK);
    mdq_dq_to_matrix4(Tca1, M1);
    mdq_dq_to_matrix4(Tca2, M2);
    mdq_dq_to_matrix4(got, out);
    assert_product(M1, out, M2);   /* T_robot_ca1 * got == T_robot_ca2 */
    /* eqs. (15), (16): T_e2_ca1 with T_robot_e2 * T_e2_ca1 == T_robot_ca1 */
    assert_int_equal(mdq_he_cam_to_flange(Te2, Tca1, got), MDQ_OK);
    mdq_dq_to_matrix4(Te2, Me);
    mdq_dq_to_matrix4(got, out);
    assert_product(Me, out, M1);
    assert_int_equal(mdq_he_cam_to_flange(Te1, Tca2, got), MDQ_OK);
    assert_true(got[0] >= 0.0);
    double bad[8] = {0};
    assert_int_equal(mdq_he_cam_to_cam(bad, Tca2, got), MDQ_E_NOT_UNIT);
    assert_int_equal(mdq_he_cam_to_flange(NULL, Tca2, got), MDQ_E_NULL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_accumulator_matches_explicit_eye_to_hand),
        cmocka_unit_test(test_accumulator_matches_explicit_eye_in_hand),
        cmocka_unit_test(test_stacked_svd_agrees),
        cmocka_unit_test(test_exact_eye_to_hand),
        cmocka_unit_test(test_exact_eye_in_hand),
        cmocka_unit_test(test_exact_metres),
        cmocka_unit_test(test_exact_near_180),
        cmocka_unit_test(test_exact_full_range),
        cmocka_unit_test(test_exact_motions),
        cmocka_unit_test(test_exact_many_samples),
        cmocka_unit_test(test_pending_exact_half_turn),
        cmocka_unit_test(test_pending_motion_half_turns),
        cmocka_unit_test(test_pending_buffer_full),
        cmocka_unit_test(test_degenerate_parallel_axes),
        cmocka_unit_test(test_degenerate_noisy_camera),
        cmocka_unit_test(test_degenerate_no_rotation),
        cmocka_unit_test(test_too_few),
        cmocka_unit_test(test_invalid_inputs_leave_state),
        cmocka_unit_test(test_algorithm1_noisy),
        cmocka_unit_test(test_noisy_full_range),
        cmocka_unit_test(test_weak_small_motions),
        cmocka_unit_test(test_weak_parallel_axes),
        cmocka_unit_test(test_observable_good_data),
        cmocka_unit_test(test_observable_jhu),
        cmocka_unit_test(test_dual_arm_relations),
    };
    return cmocka_run_group_tests_name("handeye", tests, NULL, NULL);
}
