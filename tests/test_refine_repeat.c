/* test_refine_repeat.c - samples that share one robot pose (docs/lib/refine.md "Repeated robot
 * poses"): a robot that stops at a station while the camera keeps streaming gives many
 * samples with the same robot reading, hence the same robot error; they are not independent
 * and error bars that count them as such are too small (mdqd --pairing interpolate on
 * mdq-sim's log, 9 stations, ~60 samples each: 0.113 mm error at sigma 0.049 mm, 3.5 sigma
 * in rotation, status ok).
 *   1. 10 stations x 30 samples, the robot's per-station error (0.05 mm / 0.005 deg) above
 *      the camera's per-sample noise (0.02 mm / 0.002 deg): RMS err / sigma of X in 0.7-1.4
 *      over the cells, unweighted and weighted (stated camera covariances);
 *   2. the same with no robot error: repeated samples then average the camera noise, the
 *      sigmas stay calibrated (not inflated as if every station were one sample);
 *   3. every robot pose distinct: n_stations = n, factors 1 (the rule returns before it
 *      touches cov_X);
 *   4. too few distinct stations (3 x 20 samples): no error bars, stations_needed > 0. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "mdq.h"

#ifndef TEST_SEED
#define TEST_SEED 0x9E3779B97F4A7C15ull
#endif
#define SYNTH_SEED TEST_SEED
#include "synth.h"

enum { CAP = 512, CELLS = 80 };
static mdq_refine_sample storage[CAP];
static mdq_refine_detail detail[CAP];

/* One cell: g stations of m samples each (consecutive in the buffer), the reported robot
   pose of a station = true * robot error (mm, deg), each sample's camera pose with its own
   noise (sr rad, st mm per axis); weighted: stated covariance diag(sr^2, st^2). */
static void cell(mdq_setup setup, int g, int m, double mm, double deg, double sr, double st,
                 int weighted, double X[8], mdq_refine_result *res)
{
    double Y[8];
    mdq_refine_buffer buf;
    rand_pose(M_PI, 300.0, X);
    rand_pose(M_PI, 300.0, Y);
    assert_int_equal(mdq_refine_init(&buf, setup, storage, CAP), MDQ_OK);
    double cov[21] = {0};
    for (int i = 0, k = 0; i < 6; i++)
        for (int j = i; j < 6; j++, k++)
            if (i == j) cov[k] = i < 3 ? sr * sr : st * st;
    for (int s = 0; s < g; s++) {
        double E[8], Er[8], e[8], a[3], C0[8];
        double t[3] = {mm * gauss(), mm * gauss(), mm * gauss()};
        rand_pose(1.2, 400.0, E);
        camera_of(setup, X, Y, E, C0);
        rand_axis(a);
        pose(a, gauss() * deg * M_PI / 180.0, t, e);
        mul(E, e, Er);
        for (int k = 0; k < m; k++) {
            double C[8];
            memcpy(C, C0, sizeof C);
            add_noise(C, sr, st);
            assert_int_equal(mdq_refine_add_cov(&buf, Er, C, weighted ? cov : NULL), MDQ_OK);
        }
    }
    assert_int_equal(mdq_refine_solve(&buf, NULL, res, detail), MDQ_OK);
}

typedef struct {
    double q[2];    /* RMS err / sigma */
    double d[2];    /* mean repeat factors */
    int valid, stations_ok;
} stats;

static stats run(mdq_setup setup, int g, int m, double mm, double deg, int weighted)
{
    stats o;
    memset(&o, 0, sizeof o);
    double q2[2] = {0, 0};
    for (int c = 0; c < CELLS; c++) {
        double X[8], er, et;
        mdq_refine_result r;
        cell(setup, g, m, mm, deg, 0.002 * M_PI / 180.0, 0.02, weighted, X, &r);
        o.stations_ok += r.n_stations == g;
        if (!r.sigma_valid) continue;
        pose_error(X, r.X, &er, &et);
        q2[0] += er * er / (r.sigma_rotation_rad * r.sigma_rotation_rad);
        q2[1] += et * et / (r.sigma_translation * r.sigma_translation);
        o.d[0] += r.repeat_factor_rotation;
        o.d[1] += r.repeat_factor_translation;
        o.valid++;
    }
    if (o.valid) {
        o.q[0] = sqrt(q2[0] / o.valid);
        o.q[1] = sqrt(q2[1] / o.valid);
        o.d[0] /= o.valid;
        o.d[1] /= o.valid;
    }
    printf("%s %s, %d stations x %d samples, robot error %.3g mm %.3g deg: RMS err/sigma "
           "%.2f rot %.2f trans, mean repeat factor %.1f rot %.1f trans, %d of %d with sigmas, "
           "n_stations right in %d\n", setup == MDQ_EYE_TO_HAND ? "eye-to-hand" : "eye-in-hand",
           weighted ? "weighted" : "unweighted", g, m, mm, deg, o.q[0], o.q[1], o.d[0], o.d[1],
           o.valid, CELLS, o.stations_ok);
    return o;
}

static void calibrated(stats o)
{
    assert_int_equal(o.valid, CELLS);
    assert_int_equal(o.stations_ok, CELLS);
    assert_true(o.q[0] >= 0.7 && o.q[0] <= 1.4);
    assert_true(o.q[1] >= 0.7 && o.q[1] <= 1.4);
}

/* 1. the robot's per-station error dominates: the samples of a station share it */
static void test_shared_robot_error(void **st)
{
    (void)st;
    stats u = run(MDQ_EYE_TO_HAND, 10, 30, 0.05, 0.005, 0);
    calibrated(u);
    assert_true(u.d[0] > 5.0 && u.d[1] > 5.0);   /* ~1 + 29 rho: far from 1 */
    calibrated(run(MDQ_EYE_TO_HAND, 10, 30, 0.05, 0.005, 1));
    calibrated(run(MDQ_EYE_IN_HAND, 10, 30, 0.05, 0.005, 0));
}

/* 2. no robot error: the samples of a station are independent draws of the camera noise */
static void test_camera_noise_only(void **st)
{
    (void)st;
    stats u = run(MDQ_EYE_TO_HAND, 10, 30, 0.0, 0.0, 0);
    calibrated(u);
    assert_true(u.d[0] < 2.0 && u.d[1] < 2.0);
    calibrated(run(MDQ_EYE_TO_HAND, 10, 30, 0.0, 0.0, 1));
}

/* 3, 4. g stations of m samples: n_stations = g; distinct poses (m = 1) leave the factors at
   1 and the error bars valid; three stations, however many samples, give none */
static void stations(int g, int m, mdq_refine_result *r)
{
    double X[8];
    cell(MDQ_EYE_TO_HAND, g, m, 0.05, 0.005, 0.002 * M_PI / 180.0, 0.02, 0, X, r);
    assert_int_equal(r->n_stations, g);
}
static void test_station_count(void **st)
{
    (void)st;
    mdq_refine_result r;
    stations(20, 1, &r);
    assert_true(r.repeat_factor_rotation == 1.0 && r.repeat_factor_translation == 1.0);
    assert_int_equal(r.sigma_valid, 1);
    stations(3, 20, &r);
    assert_int_equal(r.sigma_valid, 0);
    assert_true(r.stations_needed > 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_shared_robot_error),
        cmocka_unit_test(test_camera_noise_only),
        cmocka_unit_test(test_station_count),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
