/* test_scale_4dof.c - the camera scale s on four-axis robots (mdq_refine_scale_4dof,
 * mdq_refine_solve_scale_4dof: the four-axis fit's gauge row in the normal equations).
 *   - before: mdq_refine_scale on a four-axis fit read the 12x12 normal equations without
 *     the gauge row (singular: a sigma of 1e-11, or nothing), and mdq_refine_solve_scale
 *     ran the six-axis solve (MDQ_E_DEGENERATE); mdq-calibrate --scale estimate failed;
 *   - SCARA and delta cells, both setups, the axis along z and tilted 12 degrees, a board
 *     printed at 98.5 %: the estimate recovers s within its sigma (Monte-Carlo RMS((s - P) /
 *     sigma_s) in 0.7-1.4) and X's sigma stays honest with s free;
 *   - the check's rule (|s - 1| > 3 sigma_s and > 0.3 %) fires on every 98.5 % print and on
 *     at most 1 % of correct ones;
 *   - what fixes s: with 3 mm of x/y travel across the axis the z travel alone does (sigma
 *     grows); with neither, s is not observable (sigma_s > 1 %, or MDQ_E_DEGENERATE);
 *   - bad input. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "mdq.h"

#define SYNTH_SEED 0x9E3779B97F4A7C15ull
#include "synth.h"

enum { CAP = 64, SEEDS = 40 };
static mdq_refine_sample storage[CAP];
static mdq_refine_detail detail[CAP];

#include "fourdof_cell.h"

/* The cell of fourdof_cell.h printed at P, xy, zf: factors on the x/y and z travel, camera
   noise 1e-3 rad / 0.2 mm per axis. */
static void make_cell(cell *c, mdq_setup setup, robot_kind kind, int n, double tilt, double P,
                      double xy, double zf)
{
    make_cell_opts(c, setup, kind, n, tilt, (cell_opts){1e-3, 0.2, P, xy, zf});
}

static double dot(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/* The buffer of c and the gauge fixing Y's component at the truth. */
static void fill(mdq_refine_buffer *buf, mdq_setup setup, const cell *c, int n,
                 mdq_refine_gauge *g)
{
    double ty[3];
    assert_int_equal(mdq_refine_init(buf, setup, storage, CAP), MDQ_OK);
    for (int i = 0; i < n; i++) assert_int_equal(mdq_refine_add(buf, c->E[i], c->C[i]), MDQ_OK);
    mdq_dq_translation(c->Y, ty);
    *g = (mdq_refine_gauge){MDQ_REFINE_FIX_Y_AXIS, 0.0, {0, 0, 0}, 0.0};
    g->value = dot(setup == MDQ_EYE_TO_HAND ? c->tool : c->a, ty);
}

/* The check's rule of drivers/result/judge_scale.h on a one-step estimate. */
static int flags(const mdq_refine_scale_result *sc)
{
    double d = fabs(sc->camera_scale - 1.0);
    return d > 3.0 * sc->camera_scale_sigma && d > 0.003;
}

/* The state before: the six-axis functions on four-axis data. */
static void test_before(void **s)
{
    (void)s;
    cell c;
    mdq_refine_buffer buf;
    mdq_refine_gauge g;
    mdq_refine_result res, r6;
    mdq_refine_scale_result sc;
    make_cell(&c, MDQ_EYE_TO_HAND, SCARA, 20, 0.0, 0.985, 1.0, 1.0);
    fill(&buf, MDQ_EYE_TO_HAND, &c, 20, &g);
    assert_int_equal(mdq_refine_solve_scale(&buf, NULL, &r6, detail, NULL), MDQ_E_DEGENERATE);
    assert_int_equal(mdq_refine_solve_4dof(&buf, NULL, &g, &res, detail), MDQ_OK);
    mdq_status st = mdq_refine_scale(&buf, NULL, &res, detail, &sc);
    /* without the gauge row the sigma is not the scale's: far below the 4dof one */
    mdq_refine_scale_result s4;
    assert_int_equal(mdq_refine_scale_4dof(&buf, NULL, &g, &res, detail, &s4), MDQ_OK);
    printf("before: mdq_refine_scale %s sigma %.3g; with the gauge row sigma %.3g\n",
           mdq_status_name(st), st == MDQ_OK ? sc.camera_scale_sigma : 0.0,
           s4.camera_scale_sigma);
    assert_true(st != MDQ_OK || sc.camera_scale_sigma < 0.1 * s4.camera_scale_sigma);
    assert_true(s4.camera_scale_sigma > 1e-5 && s4.camera_scale_sigma < 3e-3);
}

/* One estimate: (s - P) / sigma_s and X's err / sigma into the sums. */
static void trial(mdq_setup setup, robot_kind kind, double tilt, int n, double P, double *zs,
                  double *zx, int *flagged)
{
    cell c;
    mdq_refine_buffer buf;
    mdq_refine_gauge g;
    mdq_refine_result res;
    mdq_refine_scale_result sc, one;
    make_cell(&c, setup, kind, n, tilt, P, 1.0, 1.0);
    fill(&buf, setup, &c, n, &g);
    assert_int_equal(mdq_refine_solve_4dof(&buf, NULL, &g, &res, detail), MDQ_OK);
    assert_int_equal(mdq_refine_scale_4dof(&buf, NULL, &g, &res, detail, &one), MDQ_OK);
    *flagged += flags(&one);
    assert_int_equal(mdq_refine_solve_scale_4dof(&buf, NULL, &g, &res, detail, &sc), MDQ_OK);
    assert_int_equal(res.dof, 4);
    assert_true(res.camera_scale_sigma > 0.0);
    assert_true(fabs(res.camera_scale - sc.camera_scale) < 1e-15);
    double z = (res.camera_scale - P) / res.camera_scale_sigma, er, et;
    pose_error(c.X, res.X, &er, &et);
    *zs += z * z;
    *zx += (et / res.sigma_translation) * (et / res.sigma_translation);
}

static void test_estimate_and_check(void **s)
{
    (void)s;
    for (int k = 0; k < 4; k++) {
        mdq_setup setup = k & 1 ? MDQ_EYE_IN_HAND : MDQ_EYE_TO_HAND;
        double tilt = k & 2 ? 12.0 * M_PI / 180.0 : 0.0;
        for (int p = 0; p < 2; p++) {
            double P = p ? 1.0 : 0.985, zs = 0.0, zx = 0.0;
            int flagged = 0;
            for (int i = 0; i < SEEDS; i++)
                trial(setup, i & 1 ? DELTA : SCARA, tilt, 15 + (i % 16), P, &zs, &zx, &flagged);
            zs = sqrt(zs / SEEDS);
            zx = sqrt(zx / SEEDS);
            printf("setup %d %s print %.3f: RMS (s - P)/sigma %.3f, X err/sigma %.3f, check "
                   "weak %d/%d\n",
                   (int)setup, tilt > 0 ? "tilted" : "axis z", P, zs, zx, flagged, SEEDS);
            assert_true(zs > 0.7 && zs < 1.4);
            assert_true(zx > 0.7 && zx < 1.4);
            if (P < 1.0) assert_int_equal(flagged, SEEDS);
            else assert_true(flagged == 0);
        }
    }
}

/* What fixes s: x/y travel across the axis (wide), z travel along it alone (no x/y), none. */
static void test_observable(void **s)
{
    (void)s;
    const double xy[3] = {1.0, 0.01, 0.01}, zf[3] = {1.0, 1.0, 0.0}; /* 3 mm: x/y barely */
    double sig[3];
    for (int k = 0; k < 3; k++) {
        cell c;
        mdq_refine_buffer buf;
        mdq_refine_gauge g;
        mdq_refine_result res;
        mdq_refine_scale_result sc;
        make_cell(&c, MDQ_EYE_TO_HAND, SCARA, 20, 0.0, 1.0, xy[k], zf[k]);
        fill(&buf, MDQ_EYE_TO_HAND, &c, 20, &g);
        assert_int_equal(mdq_refine_solve_4dof(&buf, NULL, &g, &res, detail), MDQ_OK);
        mdq_status st = mdq_refine_scale_4dof(&buf, NULL, &g, &res, detail, &sc);
        sig[k] = st == MDQ_OK ? sc.camera_scale_sigma : INFINITY;
        printf("x/y %.2f, z %.0f: %s sigma_s %.3g\n", xy[k], zf[k], mdq_status_name(st), sig[k]);
    }
    assert_true(sig[0] < 1e-3);
    assert_true(sig[1] > sig[0] && sig[1] < 5e-3);
    assert_true(sig[2] > 0.01); /* RES_SCALE_OBSERVABLE_SIGMA: not observable */
}

static void test_bad_input(void **s)
{
    (void)s;
    cell c;
    mdq_refine_buffer buf;
    mdq_refine_gauge g;
    mdq_refine_result res;
    mdq_refine_scale_result sc;
    make_cell(&c, MDQ_EYE_TO_HAND, SCARA, 20, 0.0, 1.0, 1.0, 1.0);
    fill(&buf, MDQ_EYE_TO_HAND, &c, 20, &g);
    assert_int_equal(mdq_refine_solve_4dof(&buf, NULL, &g, &res, detail), MDQ_OK);
    assert_int_equal(mdq_refine_scale_4dof(NULL, NULL, &g, &res, detail, &sc), MDQ_E_NULL);
    assert_int_equal(mdq_refine_scale_4dof(&buf, NULL, &g, &res, detail, NULL), MDQ_E_NULL);
    assert_int_equal(mdq_refine_solve_scale_4dof(&buf, NULL, &g, NULL, detail, &sc), MDQ_E_NULL);
    mdq_refine_result six = res;
    six.dof = 6;
    assert_int_equal(mdq_refine_scale_4dof(&buf, NULL, &g, &six, detail, &sc), MDQ_E_RANGE);
    mdq_refine_gauge bad = g;
    bad.sigma = -1.0;
    assert_int_equal(mdq_refine_scale_4dof(&buf, NULL, &bad, &res, detail, &sc), MDQ_E_RANGE);
    mdq_refine_options o;
    mdq_refine_options_default(&o);
    o.camera_scale = 0.0;
    assert_int_equal(mdq_refine_scale_4dof(&buf, &o, &g, &res, detail, &sc), MDQ_E_RANGE);
    /* a gauge with the measurement's sigma: the scale's sigma is the fit's, not widened */
    mdq_refine_scale_result s0, s1;
    mdq_refine_gauge gs = g;
    gs.sigma = 2.0;
    mdq_refine_result rs;
    assert_int_equal(mdq_refine_scale_4dof(&buf, NULL, &g, &res, detail, &s0), MDQ_OK);
    assert_int_equal(mdq_refine_solve_4dof(&buf, NULL, &gs, &rs, detail), MDQ_OK);
    assert_int_equal(mdq_refine_scale_4dof(&buf, NULL, &gs, &rs, detail, &s1), MDQ_OK);
    assert_true(fabs(s1.camera_scale_sigma / s0.camera_scale_sigma - 1.0) < 1e-6);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_before),
        cmocka_unit_test(test_estimate_and_check),
        cmocka_unit_test(test_observable),
        cmocka_unit_test(test_bad_input),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
