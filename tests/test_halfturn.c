/* test_halfturn.c - sign resolution when every relative rotation is (about) a half turn.
 * With stations {I, Rx(pi), Ry(pi), Rz(pi)} R0 several sign choices fit
 * the rotation rows exactly; only the translation rows tell them apart. The solve must pick
 * the right one, or say `ambiguous` when the data cannot tell - never a wrong X as "ok". */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "mdq.h"

#include "synth.h"

#define DEG (M_PI / 180.0)

static void flip(double x[8])
{
    for (int i = 0; i < 8; i++) x[i] = -x[i];
}

/* The half-turn set: H[0] = I, H[1..3] = half turns about x, y, z (quaternions). */
static const double H[4][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};

/* Robot pose of a station: rotation Exp(delta) H[k] R0 (delta: random axis, angle `off`),
   translation uniform in +-spread (mm). */
static void station(int k, const double q0[4], double off, double spread, double E[8])
{
    double a[3], d[4] = {1, 0, 0, 0}, hq[4], q[4], t[3];
    rand_axis(a);
    if (off > 0.0) assert_int_equal(mdq_q_from_axis_angle(a, off, d), MDQ_OK);
    mdq_q_mul(H[k], q0, hq);
    mdq_q_mul(d, hq, q);
    for (int i = 0; i < 3; i++) t[i] = spread * srand1();
    assert_int_equal(mdq_dq_from_qt(q, t, E), MDQ_OK);
}

/* Camera noise in the camera pose's own frame: rotation sr rad, translation st per axis. */
static void add_body_noise(double C[8], double sr, double st)
{
    if (!(sr > 0.0)) return;
    double w[3] = {sr * gauss(), sr * gauss(), sr * gauss()}, t[3], n[8], out[8];
    for (int i = 0; i < 3; i++) t[i] = st * gauss();
    double ang = sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    if (ang > 0.0)
        pose(w, ang, t, n);
    else {
        double z[3] = {1, 0, 0};
        pose(z, 0.0, t, n);
    }
    mul(C, n, out);
    memcpy(C, out, sizeof out);
}

/* Random order of the four half-turn orientations. */
static void shuffle4(int order[4])
{
    for (int i = 0; i < 4; i++) order[i] = i;
    for (int i = 3; i > 0; i--) {
        int j = (int)(urand() * (i + 1));
        int t = order[i];
        order[i] = order[j];
        order[j] = t;
    }
}

typedef struct {
    int wrong;            /* grossly wrong and not flagged ambiguous */
    int ambiguous, ambiguous_gross, alternative_right;
    int right;            /* within the bound, not ambiguous */
    int failed;           /* mdq_he_solve did not return MDQ_OK */
    double min_ratio;     /* smallest sign_fit_ratio among the right answers (> 0) */
} tally;

typedef struct {
    mdq_setup setup;
    int motions;          /* 1: motions from station 0 to each other station */
    const char *stations; /* orientation of each station: indices into H, e.g. "0123" */
    double spread;        /* station translations uniform in +-spread (mm) */
    double off_lo, off_hi; /* rotation away from the half turns (rad), 0 = exact */
    double noise;         /* camera rotation noise (rad, per axis); translation 100 mm/rad */
    double max_rot, max_trans; /* gross error bound */
} config;

/* One trial; `random_order` shuffles the four orientations (stations "0123"...). */
static void trial(const config *c, int random_order, tally *t)
{
    enum { NMAX = 12 };
    double X[8], Y[8], q0[4], R0[8], E[NMAX][8], C[NMAX][8];
    int order[4], n = (int)strlen(c->stations);
    assert_true(n <= NMAX);
    rand_pose(M_PI, 500.0, X);
    rand_pose(M_PI, 500.0, Y);
    rand_pose(M_PI, 0.0, R0);
    memcpy(q0, R0, sizeof q0);
    if (random_order)
        shuffle4(order);
    else
        for (int i = 0; i < 4; i++) order[i] = i;
    mdq_he_state s;
    mdq_he_init(&s, c->setup);
    for (int i = 0; i < n; i++) {
        double off = c->off_lo + (c->off_hi - c->off_lo) * urand();
        station(order[c->stations[i] - '0'], q0, off, c->spread, E[i]);
        camera_of(c->setup, X, Y, E[i], C[i]);
        add_body_noise(C[i], c->noise, 100.0 * c->noise);
        if (urand() < 0.5) flip(C[i]);
        if (!c->motions) assert_int_equal(mdq_he_add_sample(&s, E[i], C[i]), MDQ_OK);
    }
    if (c->motions)
        for (int i = 1; i < n; i++) {
            double A[8], B[8];
            assert_int_equal(mdq_he_motion_from_samples(c->setup, E[0], C[0], E[i], C[i], A, B),
                             MDQ_OK);
            if (urand() < 0.5) flip(B);
            assert_int_equal(mdq_he_add_motion(&s, A, B), MDQ_OK);
        }
    mdq_he_result res;
    mdq_status status = mdq_he_solve(&s, NULL, &res);
    if (status != MDQ_OK) {
        t->failed++;
        return;
    }
    double er, et;
    pose_error(X, res.dq, &er, &et);
    int gross = er > c->max_rot || et > c->max_trans;
    if (res.ambiguous) {
        t->ambiguous++;
        assert_true(res.sign_fit_ratio >= 1.0 && res.sign_fit_ratio < MDQ_HE_AMBIGUOUS_RATIO);
        assert_int_equal(mdq_dq_check_unit(res.dq_alternative), MDQ_OK);
        if (gross) {
            t->ambiguous_gross++;
            pose_error(X, res.dq_alternative, &er, &et);
            if (er <= c->max_rot && et <= c->max_trans) t->alternative_right++;
        }
    } else if (gross) {
        t->wrong++;
    } else {
        t->right++;
        if (res.sign_fit_ratio > 0.0 && res.sign_fit_ratio < t->min_ratio)
            t->min_ratio = res.sign_fit_ratio;
    }
}

static tally run(const config *c, int trials, int random_order)
{
    tally t = {0, 0, 0, 0, 0, 0, HUGE_VAL};
    for (int k = 0; k < trials; k++) trial(c, random_order, &t);
    print_message("%s %-8s %-11s %-7s +-%3.0f mm: wrong %3d  ambiguous %3d (gross %2d, "
                  "alternative right %2d)  right %3d  failed %d  min ratio(right) %.3g\n",
                  mdq_setup_name(c->setup), c->motions ? "motions" : "samples", c->stations,
                  c->off_hi > 0.0 ? "perturb" : "exact", c->spread, t.wrong, t.ambiguous,
                  t.ambiguous_gross, t.alternative_right, t.right, t.failed, t.min_ratio);
    return t;
}

/* Exact half-turn sets {I, Rx(pi), Ry(pi), Rz(pi)} R0 (N = 3: three of them): the true X to
   1e-9, status ok, never ambiguous. Before the fix (signs chosen greedily by the rotation
   rows' fit): 117 of these 160 trials were off by pi, reported ok. */
static void test_exact_halfturn_sets(void **s)
{
    (void)s;
    int bad = 0;
    for (int setup = 0; setup < 2; setup++)
        for (int motions = 0; motions < 2; motions++)
            for (int n = 3; n <= 4; n++) {
                config c = {(mdq_setup)setup, motions, n == 3 ? "012" : "0123", 500.0,
                            0.0, 0.0, 0.0, 1e-9, 1e-6};
                tally t = run(&c, 20, 1);    /* 20 draws of R0, X, Y, translations */
                bad += t.wrong + t.ambiguous + t.failed;
            }
    assert_int_equal(bad, 0);
}

/* Perturbed: rotations 0.02-0.1 rad off the half turns, N = 3 and 4, camera noise
   0.001-0.01 rad (and 100 mm per rad), 250 trials per configuration. Zero grossly wrong
   answers (5 deg / 50 mm) without ambiguous = 1. Stations +-500 mm apart and +-20 mm apart
   (little translation to tell the choices apart: truly ambiguous data occur and must be
   flagged). */
static void test_perturbed_halfturn_sets(void **s)
{
    (void)s;
    int wrong = 0, ambiguous_wide = 0, trials_wide = 0;
    for (int wide = 1; wide >= 0; wide--)
        for (int setup = 0; setup < 2; setup++)
            for (int motions = 0; motions < 2; motions++)
                for (int n = 3; n <= 4; n++) {
                    config c = {(mdq_setup)setup, motions, n == 3 ? "012" : "0123",
                                wide ? 500.0 : 20.0, 0.02, 0.1, 0.0, 5.0 * DEG, 50.0};
                    tally t = {0, 0, 0, 0, 0, 0, HUGE_VAL};
                    for (int k = 0; k < 250; k++) {
                        c.noise = 0.001 + 0.009 * urand();
                        trial(&c, 1, &t);
                    }
                    print_message("%s %-8s N=%d +-%3.0f mm: wrong %3d  ambiguous %3d (gross %2d, "
                                  "alternative right %2d)  right %3d  failed %d  "
                                  "min ratio(right) %.3g\n",
                                  mdq_setup_name(c.setup), motions ? "motions" : "samples", n,
                                  c.spread, t.wrong, t.ambiguous, t.ambiguous_gross,
                                  t.alternative_right, t.right, t.failed, t.min_ratio);
                    wrong += t.wrong + t.failed;
                    if (wide) {
                        ambiguous_wide += t.ambiguous;
                        trials_wide += 250;
                    }
                }
    assert_int_equal(wrong, 0);
    /* the flag is not a blanket: stations spread over a metre are nearly always decided */
    assert_true(ambiguous_wide <= trials_wide / 50);
}

/* Repeated orientations: a few stations close together (0.005-0.03 rad apart) fix the
   rotation only roughly, and the accumulator's provisional vote must not decide the
   half-turn stations wrongly. Before the fix 88 of these 4000 trials were off by pi with
   nothing flagged; with the solve-time choice fixed but the vote still trusted whenever
   the solve's own gap test passed (l1 > 4 l0), 7 of 4000. */
static void test_accumulator_votes(void **s)
{
    (void)s;
    static const char *sets[4] = {"000123", "00012", "0000123", "000112233"};
    int wrong = 0;
    for (int k = 0; k < 4; k++)
        for (int setup = 0; setup < 2; setup++) {
            config c = {(mdq_setup)setup, 0, sets[k], 100.0, 0.005, 0.03, 0.0, 5.0 * DEG, 50.0};
            tally t = {0, 0, 0, 0, 0, 0, HUGE_VAL};
            for (int i = 0; i < 500; i++) {
                c.noise = 0.001 + 0.009 * urand();
                trial(&c, 1, &t);
            }
            print_message("%s %-10s: wrong %3d  ambiguous %3d  right %3d  failed %d\n",
                          mdq_setup_name(c.setup), sets[k], t.wrong, t.ambiguous, t.right,
                          t.failed);
            wrong += t.wrong + t.failed;
        }
    assert_int_equal(wrong, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_exact_halfturn_sets),
        cmocka_unit_test(test_perturbed_halfturn_sets),
        cmocka_unit_test(test_accumulator_votes),
    };
    return cmocka_run_group_tests_name("halfturn", tests, NULL, NULL);
}
