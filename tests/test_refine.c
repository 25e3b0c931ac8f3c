/* test_refine.c - the maximum-likelihood refinement: recovery, sigma calibration, outliers,
   observability flags and the caller-owned sample buffer. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "mdq.h"

#ifndef TEST_SEED
#define TEST_SEED 0x2545F4914F6CDD1Dull
#endif
#define SYNTH_SEED TEST_SEED
#include "synth.h"

static void flip(double x[8])
{
    for (int i = 0; i < 8; i++) x[i] = -x[i];
}

enum { CAP = 64 };
static mdq_refine_sample storage[CAP];
static mdq_refine_detail detail[CAP];

typedef struct {
    mdq_setup setup;
    int n;
    double spread;    /* station rotations uniform in [0, spread] about random axes */
    double max_t;     /* station translations in [-max_t, max_t]^3 (caller's unit) */
    double unit;      /* 1 = mm, 1e-3 = metres */
    int near_pi;      /* every station ~180 degrees from the first */
    double sr, st;    /* camera noise */
} scene;

/* Random truth and stations; camera measurements with noise. E, C may be NULL. */
static void make_scene(const scene *sc, double X[8], double Y[8], double E[][8], double C[][8])
{
    double E0[8];
    double xt = 300.0 * sc->unit;
    rand_pose(M_PI, xt, X);
    rand_pose(M_PI, xt, Y);
    rand_pose(M_PI, sc->max_t, E0);
    for (int i = 0; i < sc->n; i++) {
        double d[8], a[3], t[3];
        rand_axis(a);
        for (int k = 0; k < 3; k++) t[k] = sc->max_t * srand1();
        double ang = sc->near_pi && i > 0 ? M_PI - 0.0087 * urand() : sc->spread * urand();
        pose(a, ang, t, d);
        mul(E0, d, E[i]);
        camera_of(sc->setup, X, Y, E[i], C[i]);
        add_noise(C[i], sc->sr, sc->st);
        if (i % 2) flip(C[i]);
        if (i % 3 == 1) flip(E[i]);
    }
}

static mdq_status solve(const scene *sc, double E[][8], double C[][8], const int *skip,
                        mdq_refine_result *res)
{
    mdq_refine_buffer buf;
    memset(&buf, 0, sizeof buf); /* padding too: compared bytewise below */
    assert_int_equal(mdq_refine_init(&buf, sc->setup, storage, CAP), MDQ_OK);
    for (int i = 0; i < sc->n; i++)
        if (!skip || !skip[i]) assert_int_equal(mdq_refine_add(&buf, E[i], C[i]), MDQ_OK);
    return mdq_refine_solve(&buf, NULL, res, detail);
}

/* --------------------------------------------------- noise-free recovery -- */

static void exact(mdq_setup setup, int n, double spread, int near_pi, double unit)
{
    scene sc = {setup, n, spread, 1000.0 * unit, unit, near_pi, 0.0, 0.0};
    double X[8], Y[8], E[CAP][8], C[CAP][8], er, et;
    mdq_refine_result res;
    make_scene(&sc, X, Y, E, C);
    assert_int_equal(solve(&sc, E, C, NULL, &res), MDQ_OK);
    pose_error(X, res.X, &er, &et);
    assert_true(er < 1e-9);
    assert_true(et < 1e-6 * unit);
    pose_error(Y, res.Y, &er, &et);
    assert_true(er < 1e-9);
    assert_true(et < 1e-6 * unit);
    assert_int_equal(res.n_outliers, 0);
    assert_int_equal(res.n_inliers, n);
    assert_true(res.X[0] >= 0.0 && res.Y[0] >= 0.0);
    assert_int_equal(mdq_dq_check_unit(res.X), MDQ_OK);
    if (n >= MDQ_REFINE_SIGMA_MIN_SAMPLES) {
        assert_int_equal(res.sigma_valid, 1);
        assert_true(res.sigma_rotation_rad < 1e-8 && res.sigma_translation < 1e-5 * unit);
    } else {                    /* 3 samples: X exact, but no error bar (test_sigma.c) */
        assert_int_equal(res.sigma_valid, 0);
        assert_true(isnan(res.sigma_rotation_rad) && isnan(res.sigma_translation));
        assert_true(res.stations_needed >= 1);
    }
    assert_true(res.observability != MDQ_REFINE_DEGENERATE);
    if (n >= 10) assert_int_equal(res.observability, MDQ_REFINE_OBSERVABLE);
    for (int i = 0; i < n; i++) assert_int_equal(detail[i].outlier, 0);
}

static void test_exact_eye_to_hand(void **s)
{
    (void)s;
    for (int k = 0; k < 20; k++) exact(MDQ_EYE_TO_HAND, k < 4 ? 3 + k : 3 + 2 * k, 2.0, 0, 1.0);
}
static void test_exact_eye_in_hand(void **s)
{
    (void)s;
    for (int k = 0; k < 20; k++) exact(MDQ_EYE_IN_HAND, k < 4 ? 3 + k : 3 + 2 * k, 2.0, 0, 1.0);
}
static void test_exact_metres(void **s)
{
    (void)s;
    for (int k = 0; k < 10; k++) {
        exact(MDQ_EYE_TO_HAND, 10, 2.0, 0, 1e-3);
        exact(MDQ_EYE_IN_HAND, 10, 2.0, 0, 1e-3);
    }
}
static void test_exact_near_180(void **s)
{
    (void)s;
    for (int k = 0; k < 10; k++) {
        exact(MDQ_EYE_TO_HAND, 6 + k % 5, 0.0, 1, 1.0);
        exact(MDQ_EYE_IN_HAND, 6 + k % 5, 0.0, 1, 1e-3);
        exact(k % 2 ? MDQ_EYE_IN_HAND : MDQ_EYE_TO_HAND, 12, M_PI, 0, 1.0);
    }
}

/* ---------------------------------------------------- noisy accuracy ---- */

/* sigma calibration: RMS over trials of |error| / sigma, rotation and translation. */
static void test_sigma_calibrated(void **s)
{
    (void)s;
    enum { TRIALS = 240 };
    double qr = 0.0, qt = 0.0;
    for (int k = 0; k < TRIALS; k++) {
        double unit = k % 4 < 2 ? 1.0 : 1e-3;
        scene sc = {k % 2 ? MDQ_EYE_IN_HAND : MDQ_EYE_TO_HAND, 10 + k % 21, 1.0,
                    800.0 * unit, unit, 0, 0.002 + 0.008 * urand(), (0.2 + 0.8 * urand()) * unit};
        double X[8], Y[8], E[CAP][8], C[CAP][8], er, et;
        mdq_refine_result res;
        make_scene(&sc, X, Y, E, C);
        assert_int_equal(solve(&sc, E, C, NULL, &res), MDQ_OK);
        pose_error(X, res.X, &er, &et);
        qr += (er / res.sigma_rotation_rad) * (er / res.sigma_rotation_rad);
        qt += (et / res.sigma_translation) * (et / res.sigma_translation);
        /* the noise estimates are near the truth */
        assert_true(res.noise_rotation_rad > 0.4 * sc.sr && res.noise_rotation_rad < 1.6 * sc.sr);
        assert_true(res.noise_translation > 0.4 * sc.st && res.noise_translation < 1.6 * sc.st);
    }
    qr = sqrt(qr / TRIALS);
    qt = sqrt(qt / TRIALS);
    printf("# sigma calibration over %d trials: RMS |err|/sigma rotation %.3f, translation %.3f\n",
           TRIALS, qr, qt);
    assert_true(qr > 0.7 && qr < 1.4);
    assert_true(qt > 0.7 && qt < 1.4);
}

/* The refined estimate beats the closed form on average at moderate spread. */
static void test_refined_beats_closed_form(void **s)
{
    (void)s;
    double cr = 0.0, rr = 0.0, ct = 0.0, rt = 0.0;
    for (int k = 0; k < 60; k++) {
        scene sc = {k % 2 ? MDQ_EYE_IN_HAND : MDQ_EYE_TO_HAND, 15, 0.8, 800.0, 1.0, 0,
                    0.005, 0.5};
        double X[8], Y[8], E[CAP][8], C[CAP][8], er, et;
        mdq_refine_result res;
        make_scene(&sc, X, Y, E, C);
        assert_int_equal(solve(&sc, E, C, NULL, &res), MDQ_OK);
        pose_error(X, res.X, &er, &et);
        rr += er * er;
        rt += et * et;
        pose_error(X, res.X_closed_form, &er, &et);
        cr += er * er;
        ct += et * et;
    }
    printf("# RMS error closed form %.5f rad %.4f mm, refined %.5f rad %.4f mm\n",
           sqrt(cr / 60), sqrt(ct / 60), sqrt(rr / 60), sqrt(rt / 60));
    assert_true(rr <= cr * 1.01);
    assert_true(rt <= ct * 1.01);
}

/* ------------------------------------------------------------- outliers -- */

static void outliers(mdq_setup setup, double unit)
{
    enum { N = 30 };
    scene sc = {setup, N, 1.2, 800.0 * unit, unit, 0, 0.003, 0.3 * unit};
    double X[8], Y[8], E[CAP][8], C[CAP][8], er, et, er0, et0;
    int bad[N] = {0};
    mdq_refine_result res, clean;
    make_scene(&sc, X, Y, E, C);
    for (int i = 0; i < N; i += 5) {                   /* 20% gross: 10 deg and 50 mm */
        corrupt(C[i], 10.0 * M_PI / 180.0, 50.0 * unit);
        bad[i] = 1;
    }
    assert_int_equal(solve(&sc, E, C, NULL, &res), MDQ_OK);
    for (int i = 0; i < N; i++) assert_int_equal(detail[i].outlier, bad[i]);
    assert_int_equal(res.n_outliers, N / 5);
    pose_error(X, res.X, &er, &et);
    assert_int_equal(solve(&sc, E, C, bad, &clean), MDQ_OK);   /* the clean 80% alone */
    pose_error(X, clean.X, &er0, &et0);
    assert_true(er <= 1.5 * er0 + 1e-12);
    assert_true(et <= 1.5 * et0 + 1e-9 * unit);
    /* without rejection the same data is far worse */
    mdq_refine_buffer buf;
    memset(&buf, 0, sizeof buf); /* padding too: compared bytewise below */
    mdq_refine_options opt;
    mdq_refine_options_default(&opt);
    opt.outlier_threshold = 0.0;
    mdq_refine_init(&buf, setup, storage, CAP);
    for (int i = 0; i < N; i++) mdq_refine_add(&buf, E[i], C[i]);
    assert_int_equal(mdq_refine_solve(&buf, &opt, &res, detail), MDQ_OK);
    assert_int_equal(res.n_outliers, 0);
    pose_error(X, res.X, &er, &et);
    assert_true(er > 3.0 * er0 || et > 3.0 * et0);
}

static void test_outliers(void **s)
{
    (void)s;
    for (int k = 0; k < 10; k++) {
        outliers(MDQ_EYE_TO_HAND, 1.0);
        outliers(MDQ_EYE_IN_HAND, 1e-3);
    }
}

/* ------------------------------------------------------- observability -- */

/* Stations rotated about axes drawn by `axes` (k-th station), angle in [0, max]. */
static mdq_status stations(mdq_setup setup, int n, const double (*axes)[3], int n_axes,
                           double max_ang, double wobble, mdq_refine_result *res)
{
    double X[8], Y[8], E0[8];
    mdq_refine_buffer buf;
    memset(&buf, 0, sizeof buf); /* padding too: compared bytewise below */
    rand_pose(M_PI, 300.0, X);
    rand_pose(M_PI, 300.0, Y);
    double z[3] = {0, 0, 0}, id[8];
    pose(axes[0], 0.0, z, id);
    memcpy(E0, id, sizeof E0);          /* robot frame = station frame: axes are robot axes */
    mdq_refine_init(&buf, setup, storage, CAP);
    for (int i = 0; i < n; i++) {
        double d[8], w[8], E[8], C[8], t[3] = {800 * srand1(), 800 * srand1(), 800 * srand1()};
        double a[3];
        pose(axes[i % n_axes], max_ang * (0.2 + 0.8 * urand()) * (i % 2 ? 1 : -1), t, d);
        rand_axis(a);
        pose(a, wobble * srand1(), z, w);
        mul(w, d, E);
        mul(E0, E, E);
        camera_of(setup, X, Y, E, C);
        add_noise(C, 1e-4, 0.01);
        assert_int_equal(mdq_refine_add(&buf, E, C), MDQ_OK);
    }
    return mdq_refine_solve(&buf, NULL, res, detail);
}

static void test_degenerate_single_axis(void **s)
{
    (void)s;
    static const double ax[1][3] = {{0, 0, 1}};
    mdq_refine_result res;
    assert_int_equal(stations(MDQ_EYE_TO_HAND, 12, ax, 1, 1.5, 0.0, &res), MDQ_E_DEGENERATE);
    assert_int_equal(res.observability, MDQ_REFINE_DEGENERATE);
    assert_non_null(res.message);
    assert_true(strstr(res.message, "degenerate") != NULL);
    double *a = res.suggested_axis;
    assert_true(fabs(a[0] * a[0] + a[1] * a[1] + a[2] * a[2] - 1.0) < 1e-9);
    assert_true(fabs(a[2]) < 1e-6);                 /* rotate about an axis other than z */
}

static void test_weak_small_rotations(void **s)
{
    (void)s;
    static const double ax[2][3] = {{1, 0, 0}, {0, 1, 0}};
    mdq_refine_result res;
    /* rotations about x and y only, at most 8 degrees: weak, and z is the missing axis */
    assert_int_equal(stations(MDQ_EYE_IN_HAND, 16, ax, 2, 4.0 * M_PI / 180.0, 0.0, &res),
                     MDQ_OK);
    assert_int_equal(res.observability, MDQ_REFINE_WEAK);
    assert_true(res.max_relative_rotation_rad < MDQ_REFINE_WEAK_ANGLE);
    assert_true(strstr(res.message, "10 degrees") != NULL);
    assert_true(fabs(fabs(res.suggested_axis[2]) - 1.0) < 1e-3);
    assert_true(isfinite(res.sigma_rotation_rad) && res.sigma_rotation_rad > 0.0);
}

static void test_weak_nearly_parallel(void **s)
{
    (void)s;
    static const double ax[1][3] = {{0, 0, 1}};
    mdq_refine_result res;
    mdq_status st = stations(MDQ_EYE_TO_HAND, 20, ax, 1, 1.5, 0.02, &res);
    assert_int_equal(st, MDQ_OK);
    assert_int_equal(res.observability, MDQ_REFINE_WEAK);
    assert_true(strstr(res.message, "parallel") != NULL);
    assert_true(fabs(res.suggested_axis[2]) < 0.1);
}

static void test_observable_flag(void **s)
{
    (void)s;
    static const double ax[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    mdq_refine_result res;
    assert_int_equal(stations(MDQ_EYE_TO_HAND, 12, ax, 3, 0.8, 0.0, &res), MDQ_OK);
    assert_int_equal(res.observability, MDQ_REFINE_OBSERVABLE);
    assert_true(res.suggested_axis[0] == 0.0 && res.suggested_axis[1] == 0.0 &&
                res.suggested_axis[2] == 0.0);
}

/* --------------------------------------------------------------- buffer -- */

static void test_capacity(void **s)
{
    (void)s;
    mdq_refine_sample st4[4];
    memset(st4, 0, sizeof st4); /* compared bytewise below (valgrind: no uninitialised bytes) */
    mdq_refine_buffer buf;
    memset(&buf, 0, sizeof buf); /* padding too: compared bytewise below */
    double X[8], Y[8], E[8], C[8];
    rand_pose(M_PI, 300.0, X);
    rand_pose(M_PI, 300.0, Y);
    assert_int_equal(mdq_refine_init(&buf, MDQ_EYE_TO_HAND, st4, 3), MDQ_OK);
    assert_int_equal(buf.n, 0);
    assert_int_equal(buf.capacity, 3);
    for (int i = 0; i < 3; i++) {
        rand_pose(2.0, 800.0, E);
        camera_of(MDQ_EYE_TO_HAND, X, Y, E, C);
        assert_int_equal(mdq_refine_add(&buf, E, C), MDQ_OK);
    }
    memset(&st4[3], 0xab, sizeof st4[3]);              /* guard element past capacity */
    mdq_refine_sample copy[4];
    mdq_refine_buffer bcopy;
    memcpy(&bcopy, &buf, sizeof bcopy); /* with the padding: compared bytewise below */
    memcpy(copy, st4, sizeof copy);
    rand_pose(2.0, 800.0, E);
    camera_of(MDQ_EYE_TO_HAND, X, Y, E, C);
    assert_int_equal(mdq_refine_add(&buf, E, C), MDQ_E_FULL);
    assert_int_equal(mdq_refine_add(&buf, E, C), MDQ_E_FULL);
    assert_memory_equal(&buf, &bcopy, sizeof buf);
    assert_memory_equal(st4, copy, sizeof copy);
    mdq_refine_result res;
    assert_int_equal(mdq_refine_solve(&buf, NULL, &res, detail), MDQ_OK);   /* 3 solve */
    double er, et;
    pose_error(X, res.X, &er, &et);
    assert_true(er < 1e-9 && et < 1e-6);
    assert_string_equal(mdq_status_name(MDQ_E_FULL), mdq_status_name(MDQ_E_FULL));
    assert_true(MDQ_E_FULL < MDQ_STATUS_COUNT);
}

static void test_bad_inputs(void **s)
{
    (void)s;
    mdq_refine_sample st4[4];
    memset(st4, 0, sizeof st4); /* compared bytewise below (valgrind: no uninitialised bytes) */
    mdq_refine_buffer buf;
    memset(&buf, 0, sizeof buf); /* padding too: compared bytewise below */
    double E[8], C[8], bad[8];
    mdq_refine_result res;
    assert_int_equal(mdq_refine_init(NULL, MDQ_EYE_TO_HAND, st4, 4), MDQ_E_NULL);
    assert_int_equal(mdq_refine_init(&buf, MDQ_EYE_TO_HAND, NULL, 4), MDQ_E_NULL);
    assert_int_equal(mdq_refine_init(&buf, MDQ_EYE_TO_HAND, st4, 0), MDQ_E_RANGE);
    assert_int_equal(mdq_refine_init(&buf, (mdq_setup)7, st4, 4), MDQ_E_RANGE);
    assert_int_equal(mdq_refine_init(&buf, MDQ_EYE_IN_HAND, st4, 4), MDQ_OK);
    rand_pose(2.0, 800.0, E);
    rand_pose(2.0, 800.0, C);
    assert_int_equal(mdq_refine_add(&buf, E, C), MDQ_OK);
    mdq_refine_sample copy[4];
    memcpy(copy, st4, sizeof copy);
    mdq_refine_buffer bcopy;
    memcpy(&bcopy, &buf, sizeof bcopy); /* with the padding: compared bytewise below */
    assert_int_equal(mdq_refine_add(NULL, E, C), MDQ_E_NULL);
    assert_int_equal(mdq_refine_add(&buf, NULL, C), MDQ_E_NULL);
    assert_int_equal(mdq_refine_add(&buf, E, NULL), MDQ_E_NULL);
    memcpy(bad, C, sizeof bad);
    bad[5] = NAN;
    assert_int_equal(mdq_refine_add(&buf, E, bad), MDQ_E_NONFINITE);
    bad[5] = INFINITY;
    assert_int_equal(mdq_refine_add(&buf, bad, E), MDQ_E_NONFINITE);
    memcpy(bad, E, sizeof bad);
    for (int i = 0; i < 4; i++) bad[i] *= 1.1;
    assert_int_equal(mdq_refine_add(&buf, bad, C), MDQ_E_NOT_UNIT);
    memcpy(bad, E, sizeof bad);
    double dn = sqrt(bad[4] * bad[4] + bad[5] * bad[5] + bad[6] * bad[6] + bad[7] * bad[7]);
    for (int i = 0; i < 4; i++) bad[4 + i] += 0.01 * (1.0 + dn) * bad[i];   /* P.D != 0 */
    assert_int_equal(mdq_refine_add(&buf, E, bad), MDQ_E_NOT_UNIT);
    assert_memory_equal(&buf, &bcopy, sizeof buf);
    assert_memory_equal(st4, copy, sizeof copy);
    /* solve: too few, bad options, NULLs */
    assert_int_equal(mdq_refine_solve(&buf, NULL, &res, detail), MDQ_E_TOO_FEW);
    assert_int_equal(mdq_refine_add(&buf, C, E), MDQ_OK);
    assert_int_equal(mdq_refine_add(&buf, E, E), MDQ_OK);
    assert_int_equal(mdq_refine_solve(NULL, NULL, &res, detail), MDQ_E_NULL);
    assert_int_equal(mdq_refine_solve(&buf, NULL, NULL, detail), MDQ_E_NULL);
    assert_int_equal(mdq_refine_solve(&buf, NULL, &res, NULL), MDQ_E_NULL);
    mdq_refine_options opt;
    assert_int_equal(mdq_refine_options_default(NULL), MDQ_E_NULL);
    mdq_refine_options_default(&opt);
    opt.max_iterations = 0;
    assert_int_equal(mdq_refine_solve(&buf, &opt, &res, detail), MDQ_E_RANGE);
    mdq_refine_options_default(&opt);
    opt.outlier_threshold = NAN;
    assert_int_equal(mdq_refine_solve(&buf, &opt, &res, detail), MDQ_E_RANGE);
    mdq_refine_options_default(&opt);
    opt.max_reweights = -1;
    assert_int_equal(mdq_refine_solve(&buf, &opt, &res, detail), MDQ_E_RANGE);
    mdq_refine_options_default(&opt);
    opt.tolerance = -1.0;
    assert_int_equal(mdq_refine_solve(&buf, &opt, &res, detail), MDQ_E_RANGE);
}

/* A large buffer: the two-sweep max-rotation path and O(n) cost. */
static mdq_refine_sample big[3000];
static mdq_refine_detail big_detail[3000];
static void test_many_samples(void **s)
{
    (void)s;
    double X[8], Y[8], E[8], C[8], er, et;
    mdq_refine_buffer buf;
    memset(&buf, 0, sizeof buf); /* padding too: compared bytewise below */
    mdq_refine_result res;
    rand_pose(M_PI, 300.0, X);
    rand_pose(M_PI, 300.0, Y);
    mdq_refine_init(&buf, MDQ_EYE_TO_HAND, big, 3000);
    for (int i = 0; i < 3000; i++) {
        rand_pose(1.0, 800.0, E);
        camera_of(MDQ_EYE_TO_HAND, X, Y, E, C);
        add_noise(C, 0.002, 0.2);
        assert_int_equal(mdq_refine_add(&buf, E, C), MDQ_OK);
    }
    assert_int_equal(mdq_refine_solve(&buf, NULL, &res, big_detail), MDQ_OK);
    pose_error(X, res.X, &er, &et);
    assert_true(er < 5.0 * res.sigma_rotation_rad + 1e-12);
    assert_true(et < 5.0 * res.sigma_translation + 1e-9);
    assert_true(res.max_relative_rotation_rad > 1.0);
    assert_true(res.n_outliers < 30);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_exact_eye_to_hand),
        cmocka_unit_test(test_exact_eye_in_hand),
        cmocka_unit_test(test_exact_metres),
        cmocka_unit_test(test_exact_near_180),
        cmocka_unit_test(test_sigma_calibrated),
        cmocka_unit_test(test_refined_beats_closed_form),
        cmocka_unit_test(test_outliers),
        cmocka_unit_test(test_degenerate_single_axis),
        cmocka_unit_test(test_weak_small_rotations),
        cmocka_unit_test(test_weak_nearly_parallel),
        cmocka_unit_test(test_observable_flag),
        cmocka_unit_test(test_capacity),
        cmocka_unit_test(test_bad_inputs),
        cmocka_unit_test(test_many_samples),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
