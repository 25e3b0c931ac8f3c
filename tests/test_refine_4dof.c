/* test_refine_4dof.c - four-axis robots (SCARA, delta): every robot rotation about one axis.
 *   - the quoted failure: 20 stations about base z gave MDQ_E_DEGENERATE and no X; now
 *     mdq_refine_solve detects dof 4 and the axis, mdq_refine_solve_4dof gives X;
 *   - with the unobservable length fixed at the truth (X's or Y's component): X within a few
 *     sigma, Monte-Carlo RMS(err / sigma) in 0.7-1.4 (SCARA and delta, axis along z and
 *     tilted 12 degrees, both setups);
 *   - FIX_NONE: the observable part right, Y's component 0; FIX_TOUCH at 0.3 mm: X's
 *     along-axis error at the touch's level, the disagreement of a wrong touch;
 *   - bad gauges; the detection line (a weak but real second axis stays dof 6); a joint that
 *     is not fixed (the two halves' axes 5 degrees apart). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "mdq.h"

#define SYNTH_SEED 0x2545F4914F6CDD1Dull
#include "synth.h"

enum { CAP = 64 };
static mdq_refine_sample storage[CAP];
static mdq_refine_detail detail[CAP];

#include "fourdof_cell.h"

/* The cell of fourdof_cell.h, a correct print, camera noise sr rad, st mm per axis. */
static void make_cell(cell *c, mdq_setup setup, robot_kind kind, int n, double tilt, double sr,
                      double st)
{
    make_cell_opts(c, setup, kind, n, tilt, (cell_opts){sr, st, 1.0, 1.0, 1.0});
}

static void fill(mdq_refine_buffer *buf, mdq_setup setup, const cell *c, int n)
{
    assert_int_equal(mdq_refine_init(buf, setup, storage, CAP), MDQ_OK);
    for (int i = 0; i < n; i++) assert_int_equal(mdq_refine_add(buf, c->E[i], c->C[i]), MDQ_OK);
}

static double dot(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/* X's and Y's axes: eye-to-hand a and the tool axis, eye-in-hand the tool axis and a. */
static const double *x_axis(mdq_setup s, const cell *c) { return s == MDQ_EYE_TO_HAND ? c->a : c->tool; }
static const double *y_axis(mdq_setup s, const cell *c) { return s == MDQ_EYE_TO_HAND ? c->tool : c->a; }

static double angle_between(const double a[3], const double b[3])
{
    double x[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
    return atan2(sqrt(dot(x, x)), dot(a, b));
}

/* ------------------------------------------------------ the quoted failure -- */

static void test_detect(void **s)
{
    (void)s;
    for (int k = 0; k < 4; k++) {
        mdq_setup setup = k & 1 ? MDQ_EYE_IN_HAND : MDQ_EYE_TO_HAND;
        double tilt = k & 2 ? 12.0 * M_PI / 180.0 : 0.0;
        cell c;
        mdq_refine_buffer buf;
        mdq_refine_result res;
        make_cell(&c, setup, SCARA, 20, tilt, 1e-3, 0.2);
        fill(&buf, setup, &c, 20);
        assert_int_equal(mdq_refine_solve(&buf, NULL, &res, detail), MDQ_E_DEGENERATE);
        assert_int_equal(res.dof, 4);
        double err = angle_between(res.rotation_axis, c.a);
        printf("detect setup %d tilt %.0f: axis error %.2e rad, sigma %.2e, halves %.2e\n",
               (int)setup, tilt * 180 / M_PI, err, res.rotation_axis_sigma_rad, res.axis_halves_rad);
        assert_true(err <= 3.0 * res.rotation_axis_sigma_rad + 1e-9);
        assert_true(res.axis_halves_rad <= 3.0 * res.axis_halves_sigma_rad + 1e-9);
        assert_non_null(strstr(res.message, "one axis"));
        assert_null(strstr(res.message, "rotate about")); /* the tools add that once */
        /* and the four-axis solve now gives an X */
        mdq_refine_gauge g = {MDQ_REFINE_FIX_X_AXIS, 0.0, {0, 0, 0}, 0.0};
        double tx[3];
        mdq_dq_translation(c.X, tx);
        g.value = dot(x_axis(setup, &c), tx);
        assert_int_equal(mdq_refine_solve_4dof(&buf, NULL, &g, &res, detail), MDQ_OK);
        assert_int_equal(res.dof, 4);
        assert_true(res.sigma_valid);
    }
}

/* ------------------------------------------------------------ Monte Carlo -- */

typedef struct {
    double qr, qt, rms_t, rms_r; /* RMS err/sigma (rotation, translation), RMS errors */
    double max_zt;               /* largest |err_t| / sigma_t */
    int trials;
} mc_stats;

/* One trial with the length fixed at the truth by `fix` (X_AXIS / Y_AXIS), or a touch with
   noise touch_sd (TOUCH); accumulates err / sigma. along: X's along-axis error. */
static void trial(mdq_setup setup, robot_kind kind, double tilt, int n, mdq_refine_fix fix,
                  double touch_sd, mc_stats *m, double *along, mdq_refine_result *out)
{
    cell c;
    mdq_refine_buffer buf;
    mdq_refine_result res;
    make_cell(&c, setup, kind, n, tilt, 1e-3, 0.2);
    fill(&buf, setup, &c, n);
    double tx[3], ty[3], er, et;
    mdq_dq_translation(c.X, tx);
    mdq_dq_translation(c.Y, ty);
    mdq_refine_gauge g = {fix, 0.0, {0, 0, 0}, 0.0};
    if (fix == MDQ_REFINE_FIX_X_AXIS) g.value = dot(x_axis(setup, &c), tx);
    if (fix == MDQ_REFINE_FIX_Y_AXIS) g.value = dot(y_axis(setup, &c), ty);
    if (fix == MDQ_REFINE_FIX_TOUCH) {
        for (int k = 0; k < 3; k++) g.touch[k] = ty[k] + touch_sd * gauss();
        g.sigma = touch_sd;
    }
    assert_int_equal(mdq_refine_solve_4dof(&buf, NULL, &g, &res, detail), MDQ_OK);
    assert_true(res.sigma_valid);
    assert_int_equal(res.fixed_by, fix);
    pose_error(c.X, res.X, &er, &et);
    double rx[3];
    mdq_dq_translation(res.X, rx);
    *along = dot(x_axis(setup, &c), rx) - dot(x_axis(setup, &c), tx);
    m->qr += (er / res.sigma_rotation_rad) * (er / res.sigma_rotation_rad);
    m->qt += (et / res.sigma_translation) * (et / res.sigma_translation);
    m->rms_r += er * er;
    m->rms_t += et * et;
    m->max_zt = fmax(m->max_zt, et / res.sigma_translation);
    m->trials++;
    if (out) *out = res;
}

static void finish(mc_stats *m, const char *what)
{
    m->qr = sqrt(m->qr / m->trials);
    m->qt = sqrt(m->qt / m->trials);
    m->rms_r = sqrt(m->rms_r / m->trials);
    m->rms_t = sqrt(m->rms_t / m->trials);
    printf("%s: %d trials, RMS err/sigma rotation %.3f translation %.3f; RMS error %.2e rad "
           "%.3f mm; max err/sigma %.2f\n",
           what, m->trials, m->qr, m->qt, m->rms_r, m->rms_t, m->max_zt);
}

enum { SEEDS = 60 };

static void test_fixed_sigma(void **s)
{
    (void)s;
    for (int fx = 0; fx < 2; fx++)
        for (int k = 0; k < 4; k++) {
            mdq_setup setup = k & 1 ? MDQ_EYE_IN_HAND : MDQ_EYE_TO_HAND;
            mdq_refine_fix fix = fx ? MDQ_REFINE_FIX_Y_AXIS : MDQ_REFINE_FIX_X_AXIS;
            mc_stats m = {0};
            for (int i = 0; i < SEEDS; i++) {
                double along;
                robot_kind kind = i & 1 ? DELTA : SCARA;
                double tilt = k & 2 ? 12.0 * M_PI / 180.0 : 0.0;
                trial(setup, kind, tilt, 10 + (i % 21), fix, 0.0, &m, &along, NULL);
                if (fix == MDQ_REFINE_FIX_X_AXIS) assert_true(fabs(along) < 1e-6);
            }
            char what[96];
            snprintf(what, sizeof what, "%s setup %d %s", fx ? "fix-Y" : "fix-X", (int)setup,
                     k & 2 ? "tilted 12 deg" : "axis z");
            finish(&m, what);
            assert_true(m.qr > 0.7 && m.qr < 1.4);
            assert_true(m.qt > 0.7 && m.qt < 1.4);
            assert_true(m.max_zt < 5.0);
        }
}

/* FIX_NONE: Y's component 0; X's rotation and its translation perpendicular to its axis
   right; X's along-axis component = the truth's minus Y's true component (the null
   direction: X's along beta and Y's along gamma move together). */
static void test_fix_none(void **s)
{
    (void)s;
    for (int k = 0; k < 4; k++) {
        mdq_setup setup = k & 1 ? MDQ_EYE_IN_HAND : MDQ_EYE_TO_HAND;
        cell c;
        mdq_refine_buffer buf;
        mdq_refine_result res;
        make_cell(&c, setup, k & 2 ? DELTA : SCARA, 20, k & 2 ? 0.2 : 0.0, 1e-3, 0.2);
        fill(&buf, setup, &c, 20);
        assert_int_equal(mdq_refine_solve_4dof(&buf, NULL, NULL, &res, detail), MDQ_OK);
        assert_int_equal(res.fixed_by, MDQ_REFINE_FIX_NONE);
        assert_true(fabs(res.y_axis_component) < 1e-6);
        assert_true(res.fixed_value == 0.0);
        double tx[3], ty[3], rx[3], er, et, d[3];
        mdq_dq_translation(c.X, tx);
        mdq_dq_translation(c.Y, ty);
        mdq_dq_translation(res.X, rx);
        pose_error(c.X, res.X, &er, &et);
        const double *b = x_axis(setup, &c);
        double shift = dot(b, rx) - dot(b, tx) + dot(y_axis(setup, &c), ty);
        for (int j = 0; j < 3; j++) d[j] = rx[j] - tx[j];
        double da = dot(d, b);
        for (int j = 0; j < 3; j++) d[j] -= da * b[j];
        printf("fix-none setup %d: rot err %.2e (sigma %.2e), perp err %.3f mm (sigma %.3f), "
               "along shift residual %.3f mm\n",
               (int)setup, er, res.sigma_rotation_rad, sqrt(dot(d, d)), res.sigma_translation,
               shift);
        assert_true(er < 4.0 * res.sigma_rotation_rad);
        assert_true(sqrt(dot(d, d)) < 4.0 * res.sigma_translation);
        assert_true(fabs(shift) < 4.0 * res.sigma_translation);
        assert_true(fabs(res.x_axis_component - dot(b, rx)) < 1e-9);
    }
}

static void test_touch(void **s)
{
    (void)s;
    mc_stats m = {0};
    double sa = 0.0, zd = 0.0;
    int over = 0;
    for (int i = 0; i < SEEDS; i++) {
        double along;
        mdq_refine_result res;
        trial(MDQ_EYE_IN_HAND, i & 1 ? DELTA : SCARA, i & 2 ? 12.0 * M_PI / 180.0 : 0.0,
              10 + (i % 21), MDQ_REFINE_FIX_TOUCH, 0.3, &m, &along, &res);
        sa += along * along;
        double z = res.touch_disagreement / res.touch_disagreement_sigma;
        zd += z * z;
        over += z > 3.0;
    }
    finish(&m, "touch 0.3 mm eye-in-hand");
    sa = sqrt(sa / SEEDS);
    zd = sqrt(zd / SEEDS);
    printf("touch: RMS along-axis error %.3f mm (touch sigma 0.3), RMS disagreement/sigma %.3f, "
           "%d over 3 sigma\n",
           sa, zd, over);
    assert_true(sa > 0.15 && sa < 0.5);
    assert_true(m.qt > 0.7 && m.qt < 1.4);
    assert_true(zd > 0.7 && zd < 1.4);
    assert_true(over <= 2);

    /* a wrong touch: 10 mm off perpendicular to the axis */
    cell c;
    mdq_refine_buffer buf;
    mdq_refine_result res;
    make_cell(&c, MDQ_EYE_IN_HAND, SCARA, 20, 0.0, 1e-3, 0.2);
    fill(&buf, MDQ_EYE_IN_HAND, &c, 20);
    mdq_refine_gauge g = {MDQ_REFINE_FIX_TOUCH, 0.0, {0, 0, 0}, 0.3};
    mdq_dq_translation(c.Y, g.touch);
    g.touch[0] += 10.0;
    assert_int_equal(mdq_refine_solve_4dof(&buf, NULL, &g, &res, detail), MDQ_OK);
    printf("wrong touch: disagreement %.3f mm, sigma %.3f\n", res.touch_disagreement,
           res.touch_disagreement_sigma);
    assert_true(fabs(res.touch_disagreement - 10.0) < 1.0);
    assert_true(res.touch_disagreement > 3.0 * res.touch_disagreement_sigma);
}

static void test_bad_gauge(void **s)
{
    (void)s;
    cell c;
    mdq_refine_buffer buf;
    mdq_refine_result res;
    make_cell(&c, MDQ_EYE_TO_HAND, SCARA, 12, 0.0, 1e-3, 0.2);
    fill(&buf, MDQ_EYE_TO_HAND, &c, 12);
    mdq_refine_gauge g = {MDQ_REFINE_FIX_TOUCH, 0.0, {1, 2, 3}, 0.3};
    assert_int_equal(mdq_refine_solve_4dof(&buf, NULL, &g, &res, detail), MDQ_E_RANGE);
    g.fix = MDQ_REFINE_FIX_X_AXIS;
    assert_int_equal(mdq_refine_solve_4dof(&buf, NULL, &g, &res, detail), MDQ_OK);
    g.sigma = -1.0;
    assert_int_equal(mdq_refine_solve_4dof(&buf, NULL, &g, &res, detail), MDQ_E_RANGE);
    g.sigma = NAN;
    assert_int_equal(mdq_refine_solve_4dof(&buf, NULL, &g, &res, detail), MDQ_E_RANGE);
    g.sigma = 0.0;
    g.value = NAN;
    assert_int_equal(mdq_refine_solve_4dof(&buf, NULL, &g, &res, detail), MDQ_E_RANGE);
    g.value = INFINITY;
    assert_int_equal(mdq_refine_solve_4dof(&buf, NULL, &g, &res, detail), MDQ_E_RANGE);
    g.value = 0.0;
    g.fix = (mdq_refine_fix)7;
    assert_int_equal(mdq_refine_solve_4dof(&buf, NULL, &g, &res, detail), MDQ_E_RANGE);
    /* eye-in-hand: a NaN touch */
    make_cell(&c, MDQ_EYE_IN_HAND, SCARA, 12, 0.0, 1e-3, 0.2);
    fill(&buf, MDQ_EYE_IN_HAND, &c, 12);
    mdq_refine_gauge t = {MDQ_REFINE_FIX_TOUCH, 0.0, {1, NAN, 3}, 0.3};
    assert_int_equal(mdq_refine_solve_4dof(&buf, NULL, &t, &res, detail), MDQ_E_RANGE);
    assert_int_equal(mdq_refine_solve_4dof(NULL, NULL, &t, &res, detail), MDQ_E_NULL);
    /* a robot that does not rotate */
    for (int i = 0; i < 12; i++) {
        double q[4], tt[3];
        mdq_dq_rotation(c.E[0], q);
        mdq_dq_translation(c.E[i], tt);
        assert_int_equal(mdq_dq_from_qt(q, tt, c.E[i]), MDQ_OK);
        camera_of(MDQ_EYE_IN_HAND, c.X, c.Y, c.E[i], c.C[i]);
    }
    fill(&buf, MDQ_EYE_IN_HAND, &c, 12);
    assert_int_equal(mdq_refine_solve_4dof(&buf, NULL, NULL, &res, detail), MDQ_E_DEGENERATE);
}

/* The detection line: a second axis of RMS spread 0.5 degree (weak but real, 150 times the
   line) stays dof 6 and is solved; 3e-5 rad (a third of the line) is dof 4. */
static void second_axis(double spread, mdq_refine_result *res, mdq_status *st)
{
    cell c;
    mdq_refine_buffer buf;
    const double ex[3] = {1, 0, 0}, z[3] = {0, 0, 0};
    make_cell(&c, MDQ_EYE_TO_HAND, SCARA, 20, 0.0, 1e-3, 0.2);
    for (int i = 0; i < 20; i++) {
        double w[8], e[8];
        pose(ex, spread * 1.4142135623730951 * (i & 1 ? 1.0 : -1.0), z, w);
        mul(c.E[i], w, e);
        memcpy(c.E[i], e, sizeof e);
        camera_of(MDQ_EYE_TO_HAND, c.X, c.Y, c.E[i], c.C[i]);
        add_noise(c.C[i], 1e-3, 0.2);
    }
    fill(&buf, MDQ_EYE_TO_HAND, &c, 20);
    *st = mdq_refine_solve(&buf, NULL, res, detail);
}

static void test_detection_line(void **s)
{
    (void)s;
    mdq_refine_result res;
    mdq_status st;
    second_axis(0.5 * M_PI / 180.0, &res, &st);
    printf("second axis 0.5 deg: status %d dof %d spread %.2e\n", (int)st, res.dof,
           res.rotation_spread_rad[1]);
    assert_int_equal(st, MDQ_OK);
    assert_int_equal(res.dof, 6);
    assert_true(res.rotation_axis[0] == 0.0 && res.rotation_axis[2] == 0.0);
    second_axis(3e-5, &res, &st);
    printf("second axis 3e-5 rad: status %d dof %d spread %.2e\n", (int)st, res.dof,
           res.rotation_spread_rad[1]);
    assert_int_equal(st, MDQ_E_DEGENERATE);
    assert_int_equal(res.dof, 4);
}

/* A joint that is not fixed: the second half of the stations turns about an axis 5 degrees
   from the first half's. */
static void test_axis_halves(void **s)
{
    (void)s;
    cell c, d;
    mdq_refine_buffer buf;
    mdq_refine_result res;
    make_cell(&c, MDQ_EYE_IN_HAND, SCARA, 20, 0.0, 1e-3, 0.2);
    rng_state = 77;
    make_cell(&d, MDQ_EYE_IN_HAND, SCARA, 20, 5.0 * M_PI / 180.0, 1e-3, 0.2);
    for (int i = 10; i < 20; i++) {
        memcpy(c.E[i], d.E[i], sizeof c.E[i]);
        camera_of(MDQ_EYE_IN_HAND, c.X, c.Y, c.E[i], c.C[i]);
        add_noise(c.C[i], 1e-3, 0.2);
    }
    fill(&buf, MDQ_EYE_IN_HAND, &c, 20);
    assert_int_equal(mdq_refine_solve(&buf, NULL, &res, detail), MDQ_OK);
    assert_int_equal(res.dof, 6); /* two axes: not four-axis data */
    mdq_refine_solve_4dof(&buf, NULL, NULL, &res, detail);
    printf("halves: %.3f deg, sigma %.2e deg\n", res.axis_halves_rad * 180 / M_PI,
           res.axis_halves_sigma_rad * 180 / M_PI);
    assert_true(fabs(res.axis_halves_rad * 180 / M_PI - 5.0) < 0.5);
    assert_true(res.axis_halves_rad > 10.0 * res.axis_halves_sigma_rad);
}

/* Camera covariances (the weighted fit) and one gross outlier: the same machinery as
   mdq_refine_solve, with the gauge row. */
static void test_weighted_outlier(void **s)
{
    (void)s;
    mc_stats m = {0};
    for (int i = 0; i < SEEDS; i++) {
        cell c;
        mdq_refine_buffer buf;
        mdq_refine_result res;
        mdq_setup setup = i & 1 ? MDQ_EYE_IN_HAND : MDQ_EYE_TO_HAND;
        double sr = 1e-3, st = 0.2, cov[21] = {0}, tx[3], er, et;
        make_cell(&c, setup, SCARA, 20, i & 2 ? 0.2 : 0.0, sr, st);
        for (int r = 0, k = 0; r < 6; r++)
            for (int q = r; q < 6; q++, k++) cov[k] = r == q ? (r < 3 ? sr * sr : st * st) : 0.0;
        corrupt(c.C[7], 0.2, 50.0);
        assert_int_equal(mdq_refine_init(&buf, setup, storage, CAP), MDQ_OK);
        for (int j = 0; j < 20; j++)
            assert_int_equal(mdq_refine_add_cov(&buf, c.E[j], c.C[j], cov), MDQ_OK);
        mdq_dq_translation(c.X, tx);
        mdq_refine_gauge g = {MDQ_REFINE_FIX_X_AXIS, dot(x_axis(setup, &c), tx), {0, 0, 0}, 0.0};
        assert_int_equal(mdq_refine_solve_4dof(&buf, NULL, &g, &res, detail), MDQ_OK);
        assert_true(res.weighted);
        assert_int_equal(res.n_outliers, 1);
        assert_true(detail[7].outlier);
        pose_error(c.X, res.X, &er, &et);
        m.qr += (er / res.sigma_rotation_rad) * (er / res.sigma_rotation_rad);
        m.qt += (et / res.sigma_translation) * (et / res.sigma_translation);
        m.rms_r += er * er;
        m.rms_t += et * et;
        m.max_zt = fmax(m.max_zt, et / res.sigma_translation);
        m.trials++;
    }
    finish(&m, "weighted, one outlier, fix-X");
    assert_true(m.qr > 0.7 && m.qr < 1.4);
    assert_true(m.qt > 0.7 && m.qt < 1.4);
}

/* The measurement's sigma enters cov_X: X's along-axis variance grows by sigma^2. */
static void test_fix_sigma(void **s)
{
    (void)s;
    cell c;
    mdq_refine_buffer buf;
    mdq_refine_result r0, r1;
    make_cell(&c, MDQ_EYE_TO_HAND, DELTA, 15, 0.0, 1e-3, 0.2);
    fill(&buf, MDQ_EYE_TO_HAND, &c, 15);
    mdq_refine_gauge g = {MDQ_REFINE_FIX_Y_AXIS, 12.5, {0, 0, 0}, 0.0};
    assert_int_equal(mdq_refine_solve_4dof(&buf, NULL, &g, &r0, detail), MDQ_OK);
    g.sigma = 2.0;
    assert_int_equal(mdq_refine_solve_4dof(&buf, NULL, &g, &r1, detail), MDQ_OK);
    assert_true(fabs(r0.y_axis_component - 12.5) < 1e-6 && fabs(r0.fixed_value - 12.5) < 1e-12);
    double d = r1.sigma_translation * r1.sigma_translation -
               r0.sigma_translation * r0.sigma_translation;
    printf("fix sigma 2 mm: sigma_translation %.3f -> %.3f mm\n", r0.sigma_translation,
           r1.sigma_translation);
    assert_true(fabs(d - 4.0) < 1e-6);
}

/* Robot rotations with noise about other axes (1e-6 rad, controller rounding): still dof 4,
   the axis within 3 sigma of the truth, sigma > 0. */
static void test_axis_sigma(void **s)
{
    (void)s;
    int within = 0;
    for (int i = 0; i < 40; i++) {
        cell c;
        mdq_refine_buffer buf;
        mdq_refine_result res;
        make_cell(&c, MDQ_EYE_TO_HAND, SCARA, 20, 12.0 * M_PI / 180.0, 1e-3, 0.2);
        for (int j = 0; j < 20; j++) {
            double w[3] = {1e-6 * gauss(), 1e-6 * gauss(), 1e-6 * gauss()}, z[3] = {0, 0, 0};
            double th = sqrt(dot(w, w)), n[8], e[8];
            pose(w, th, z, n);
            mul(n, c.E[j], e);
            memcpy(c.E[j], e, sizeof e);
        }
        fill(&buf, MDQ_EYE_TO_HAND, &c, 20);
        assert_int_equal(mdq_refine_solve(&buf, NULL, &res, detail), MDQ_E_DEGENERATE);
        assert_int_equal(res.dof, 4);
        assert_true(res.rotation_axis_sigma_rad > 0.0);
        within += angle_between(res.rotation_axis, c.a) <= 3.0 * res.rotation_axis_sigma_rad;
    }
    printf("axis within 3 sigma: %d of 40\n", within);
    assert_true(within >= 36);
}

/* The robot turns in place (one translation): the rotation about the axis is not determined
   by the translations: MDQ_E_DEGENERATE with a reason. */
static void test_no_translation(void **s)
{
    (void)s;
    cell c;
    mdq_refine_buffer buf;
    mdq_refine_result res;
    make_cell(&c, MDQ_EYE_IN_HAND, SCARA, 12, 0.0, 0.0, 0.0);
    for (int i = 0; i < 12; i++) {
        double q[4], t[3];
        mdq_dq_rotation(c.E[i], q);
        mdq_dq_translation(c.E[0], t);
        assert_int_equal(mdq_dq_from_qt(q, t, c.E[i]), MDQ_OK);
        camera_of(MDQ_EYE_IN_HAND, c.X, c.Y, c.E[i], c.C[i]);
    }
    fill(&buf, MDQ_EYE_IN_HAND, &c, 12);
    assert_int_equal(mdq_refine_solve_4dof(&buf, NULL, NULL, &res, detail), MDQ_E_DEGENERATE);
    assert_non_null(strstr(res.message, "do not determine"));
}

/* Six-axis data in the four-axis solve: the gauge is a constraint the data see. At the true
   value the fit is as good as mdq_refine_solve's; 50 mm off, the residuals show it. */
static void test_six_axis_constraint(void **s)
{
    (void)s;
    cell c;
    mdq_refine_buffer buf;
    mdq_refine_result r6, r4, rw;
    make_cell(&c, MDQ_EYE_TO_HAND, SCARA, 20, 0.0, 1e-3, 0.2);
    for (int i = 0; i < 20; i++) { /* tilt every station by up to 20 degrees */
        double ax[3], w[8], e[8], z[3] = {0, 0, 0};
        rand_axis(ax);
        pose(ax, 0.35 * urand(), z, w);
        mul(c.E[i], w, e);
        memcpy(c.E[i], e, sizeof e);
        camera_of(MDQ_EYE_TO_HAND, c.X, c.Y, c.E[i], c.C[i]);
        add_noise(c.C[i], 1e-3, 0.2);
    }
    fill(&buf, MDQ_EYE_TO_HAND, &c, 20);
    assert_int_equal(mdq_refine_solve(&buf, NULL, &r6, detail), MDQ_OK);
    assert_int_equal(r6.dof, 6);
    double tx[3], er, et;
    mdq_dq_translation(r6.X, tx);
    mdq_refine_gauge g = {MDQ_REFINE_FIX_NONE, 0.0, {0, 0, 0}, 0.0};
    assert_int_equal(mdq_refine_solve_4dof(&buf, NULL, &g, &r4, detail), MDQ_OK);
    assert_int_equal(r4.dof, 4);
    g.fix = MDQ_REFINE_FIX_X_AXIS;
    g.value = dot(r4.rotation_axis, tx); /* mdq_refine_solve's own value: the same fit */
    assert_int_equal(mdq_refine_solve_4dof(&buf, NULL, &g, &r4, detail), MDQ_OK);
    pose_error(r6.X, r4.X, &er, &et);
    printf("six-axis, constrained at its own value: |dX| %.2e rad %.2e mm, rms %.3f vs %.3f\n",
           er, et, r4.rms_translation, r6.rms_translation);
    assert_true(et < 1e-3 && er < 1e-6);
    g.value += 50.0;
    assert_int_equal(mdq_refine_solve_4dof(&buf, NULL, &g, &rw, detail), MDQ_OK);
    printf("six-axis, 50 mm off: rms_translation %.3f mm\n", rw.rms_translation);
    assert_true(fabs(rw.x_axis_component - g.value) < 0.01);
    assert_true(rw.rms_translation > 5.0 * r6.rms_translation);
}

/* The held-out error and the change point on four-axis fits: both read the fit's normal
   equations, singular along the unobservable length without the fit's gauge row (before:
   MDQ_E_DEGENERATE with the axis exactly along base z, a number only by rounding when
   tilted). Every station predicted, the held-out RMS at the predicted level over trials, no
   change point on a cell that did not change. */
static void test_holdout_4dof(void **s)
{
    (void)s;
    static const mdq_refine_fix fixes[3] = {MDQ_REFINE_FIX_NONE, MDQ_REFINE_FIX_X_AXIS,
                                            MDQ_REFINE_FIX_Y_AXIS};
    for (int k = 0; k < 4; k++)
        for (int f = 0; f < 3; f++) {
            mdq_setup setup = k & 1 ? MDQ_EYE_IN_HAND : MDQ_EYE_TO_HAND;
            double tilt = k & 2 ? 12.0 * M_PI / 180.0 : 0.0, ratio = 0.0;
            int trials = 8, changes = 0;
            for (int t = 0; t < trials; t++) {
                cell c;
                mdq_refine_buffer buf;
                mdq_refine_result res;
                mdq_refine_holdout_result ho;
                mdq_refine_change cp;
                make_cell(&c, setup, t & 1 ? DELTA : SCARA, 20, tilt, 1e-3, 0.2);
                fill(&buf, setup, &c, 20);
                double tx[3], ty[3];
                mdq_dq_translation(c.X, tx);
                mdq_dq_translation(c.Y, ty);
                mdq_refine_gauge g = {fixes[f], 0.0, {0, 0, 0}, 0.0};
                if (fixes[f] == MDQ_REFINE_FIX_X_AXIS) g.value = dot(x_axis(setup, &c), tx);
                if (fixes[f] == MDQ_REFINE_FIX_Y_AXIS) g.value = dot(y_axis(setup, &c), ty);
                assert_int_equal(mdq_refine_solve_4dof(&buf, NULL, &g, &res, detail), MDQ_OK);
                assert_int_equal(mdq_refine_holdout(&buf, &res, detail, &ho, NULL), MDQ_OK);
                assert_int_equal(ho.n_stations, 20);
                assert_int_equal(ho.n_unpredictable, 0);
                assert_true(ho.predicted_rms_translation > 0.0);
                ratio += ho.rms_translation / ho.predicted_rms_translation / trials;
                assert_int_equal(mdq_refine_change_point(&buf, &res, detail, &cp), MDQ_OK);
                changes += cp.found;
            }
            printf("holdout 4dof setup %d tilt %.0f fix %d: held-out / predicted RMS %.3f, "
                   "change points %d of %d\n",
                   (int)setup, tilt * 180.0 / M_PI, (int)fixes[f], ratio, changes, trials);
            assert_true(ratio > 0.8 && ratio < 1.25);
            assert_true(changes <= 1);
        }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_detect),         cmocka_unit_test(test_fixed_sigma),
        cmocka_unit_test(test_fix_none),       cmocka_unit_test(test_touch),
        cmocka_unit_test(test_bad_gauge),      cmocka_unit_test(test_detection_line),
        cmocka_unit_test(test_axis_halves),    cmocka_unit_test(test_weighted_outlier),
        cmocka_unit_test(test_fix_sigma),      cmocka_unit_test(test_axis_sigma),
        cmocka_unit_test(test_no_translation), cmocka_unit_test(test_six_axis_constraint),
        cmocka_unit_test(test_holdout_4dof),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
