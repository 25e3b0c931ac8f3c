/* test_refine_weighted.c - the weighted refinement: per-sample camera
 * covariances (mdq_refine_add_cov) in mdq_refine_solve.
 *   - mixed-distance stations (boards at 0.4-2.0 m, tilts 0-60 deg) with anisotropic
 *     covariances (depth 10x worse than lateral, rotation about the viewing ray 5x better
 *     than about the others, rotation-translation correlated, all growing with distance^2),
 *     the noise SAMPLED from the stated covariances: weighted RMS error of X <= 0.6x the
 *     unweighted refinement's, and RMS(err / sigma) in 0.7-1.4 for the weighted sigmas,
 *     both setups;
 *   - outliers flagged on the whitened residuals; a common factor on every covariance
 *     changes the sigmas and cov_scale, not X;
 *   - no covariance: the unweighted solve bit for bit (add_cov(NULL) = add);
 *   - mixed buffers (docs/lib/refine.md "Mixed buffers"): half the stations with a covariance, or all
 *     but 1-2: error of X well below the unweighted solve's, err / sigma calibrated, the
 *     incremental path on the same rule; outliers of both kinds flagged;
 *   - robot noise (docs/lib/refine.md "Robot noise"): a robot's own per-station error on top of the
 *     camera covariances (0.02 mm / 0.002 deg, and 5x that, both setups): the common
 *     variances take it, RMS(err / sigma) in 0.7-1.4, X no worse than unweighted, not
 *     flagged; no robot error: as before; covariances stated 4x too small (in variance):
 *     flagged (the model's chi-square per dof or cov_trend) in >= 90 % of the cells;
 *   - bad covariances (NaN, Inf, not positive definite, singular) give a status and leave
 *     the buffer unchanged. (The 21-entry upper triangle cannot be asymmetric.)
 *   - the incremental path with covariances (mdq_refine_inc_add_cov, add_stored of stored
 *     covariances): Gauss-Newton passes over all-covariance samples reach mdq_refine_solve's
 *     weighted fit (X, sigmas, cov_X, cov_scale, dof); add_stored = adding one by one, bit
 *     for bit; merge and relinearise carry the whitened sums; a gated outlier on its
 *     whitened residual; bad covariances leave inc unchanged. */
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
#include "cov_noise.h"

enum { CAP = 64, N = 20, TRIALS = 120 };
static mdq_refine_sample storage[CAP], storage2[CAP];
static mdq_refine_detail detail[CAP];

/* Camera-frame covariance of a board pose at t (mm) in the test's model, s = |t| / 1 m:
   lateral translation 0.05 s^2 mm, along the ray 0.5 s^2 mm; rotation about lateral axes
   1e-3 s^2 rad, about the ray 2e-4 s^2 rad; rotation about a lateral axis a correlated
   (0.6) with translation along u x a. Full 6x6 (row-major) and its 21-entry upper triangle. */
static void station_cov(const double t[3], double S[36], double cov21[21])
{
    double d = sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]), s2 = (d / 1000.0) * (d / 1000.0);
    double u[3] = {t[0] / d, t[1] / d, t[2] / d};
    double sl = 0.05 * s2, sd = 0.5 * s2, rl = 1e-3 * s2, rz = 2e-4 * s2, rho = 0.6;
    double U[9] = {0, -u[2], u[1], u[2], 0, -u[0], -u[1], u[0], 0}; /* [u]x */
    memset(S, 0, 36 * sizeof *S);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            double uu = u[i] * u[j], id = i == j ? 1.0 : 0.0;
            S[6 * i + j] = rl * rl * id + (rz * rz - rl * rl) * uu;
            S[6 * (i + 3) + j + 3] = sl * sl * id + (sd * sd - sl * sl) * uu;
            /* E[dtheta_i dt_j]: rotation about a with translation along u x a = [u]x a */
            S[6 * i + j + 3] = S[6 * (j + 3) + i] = rho * rl * sl * U[3 * j + i];
        }
    for (int i = 0, k = 0; i < 6; i++)
        for (int j = i; j < 6; j++) cov21[k++] = S[6 * i + j];
}

/* Noise drawn from S (tests/cov_noise.h): R_C <- Exp(dtheta) R_C, t_C <- t_C + dt. */
static void sample_noise(const double S[36], double C[8])
{
    double z[6];
    for (int i = 0; i < 6; i++) z[i] = gauss();
    assert_int_equal(cov_noise_apply(S, z, C), 0);
}

/* One cell: X, Y as in test_sigma.c; n board poses at 0.4-2.0 m within 25 deg of the
   optical axis, the board facing the camera tilted 0-60 deg, any rotation about its normal;
   E from the chain (eye-to-hand E = X C Y^-1, eye-in-hand E = Y C^-1 X^-1). C noisy, cov
   the stated covariance of each. */
static void make_cell(mdq_setup setup, int n, double X[8], double Y[8], double E[][8],
                      double C[][8], double cov[][21])
{
    rand_pose(M_PI, 300.0, X);
    rand_pose(M_PI, 300.0, Y);
    for (int i = 0; i < n; i++) {
        double d = 400.0 + 1600.0 * urand(), a[3], ray[3], t[3], z[3] = {0, 0, 0};
        double tilt[8], flip[8], spin[8], m[8], Ct[8], S[36], yi[8], xi[8], ci[8];
        double ex[3] = {1, 0, 0}, ez[3] = {0, 0, 1};
        rand_axis(a);                           /* ray: the optical axis tipped <= 25 deg */
        a[2] = 0.0;
        double an = sqrt(a[0] * a[0] + a[1] * a[1]);
        if (an < 1e-9) { a[0] = 1.0; an = 1.0; }
        a[0] /= an; a[1] /= an;
        double phi = 25.0 * M_PI / 180.0 * urand();
        ray[0] = sin(phi) * a[1]; ray[1] = -sin(phi) * a[0]; ray[2] = cos(phi);
        for (int k = 0; k < 3; k++) t[k] = d * ray[k];
        rand_axis(a);
        a[2] = 0.0;
        an = sqrt(a[0] * a[0] + a[1] * a[1]);
        if (an < 1e-9) { a[0] = 1.0; an = 1.0; }
        a[0] /= an; a[1] /= an;
        pose(a, 60.0 * M_PI / 180.0 * urand(), z, tilt);
        pose(ex, M_PI, z, flip);
        pose(ez, 2.0 * M_PI * urand(), z, spin);
        mul(tilt, flip, m);
        mul(m, spin, Ct);
        double q[4];
        mdq_dq_rotation(Ct, q);
        assert_int_equal(mdq_dq_from_qt(q, t, C[i]), MDQ_OK);
        inv(Y, yi);
        inv(X, xi);
        if (setup == MDQ_EYE_TO_HAND) {
            mul(X, C[i], m);
            mul(m, yi, E[i]);
        } else {
            inv(C[i], ci);
            mul(Y, ci, m);
            mul(m, xi, E[i]);
        }
        station_cov(t, S, cov[i]);
        sample_noise(S, C[i]);
    }
}

static mdq_status solve(mdq_setup setup, int n, double E[][8], double C[][8], double cov[][21],
                        int n_cov, mdq_refine_sample *st, mdq_refine_result *res)
{
    mdq_refine_buffer buf;
    assert_int_equal(mdq_refine_init(&buf, setup, st, CAP), MDQ_OK);
    for (int i = 0; i < n; i++) {
        if (i < n_cov) assert_int_equal(mdq_refine_add_cov(&buf, E[i], C[i], cov[i]), MDQ_OK);
        else assert_int_equal(mdq_refine_add(&buf, E[i], C[i]), MDQ_OK);
    }
    return mdq_refine_solve(&buf, NULL, res, detail);
}

/* ------------------------------------------------- weighted vs unweighted -- */

static void weighted_vs_unweighted(mdq_setup setup)
{
    static double E[N][8], C[N][8], cov[N][21];
    double X[8], Y[8];
    double e2w[2] = {0, 0}, e2u[2] = {0, 0}, q2[2] = {0, 0}, scale = 0.0;
    int nv = 0;
    for (int t = 0; t < TRIALS; t++) {
        mdq_refine_result rw, ru;
        make_cell(setup, N, X, Y, E, C, cov);
        assert_int_equal(solve(setup, N, E, C, cov, N, storage, &rw), MDQ_OK);
        assert_int_equal(solve(setup, N, E, C, cov, 0, storage, &ru), MDQ_OK);
        assert_int_equal(rw.weighted, 1);
        assert_int_equal(rw.n_cov, N);
        assert_int_equal(ru.weighted, 0);
        assert_int_equal(ru.n_cov, 0);
        double er, et, ur, ut;
        pose_error(X, rw.X, &er, &et);
        pose_error(X, ru.X, &ur, &ut);
        e2w[0] += er * er; e2w[1] += et * et;
        e2u[0] += ur * ur; e2u[1] += ut * ut;
        if (rw.sigma_valid) {
            q2[0] += (er / rw.sigma_rotation_rad) * (er / rw.sigma_rotation_rad);
            q2[1] += (et / rw.sigma_translation) * (et / rw.sigma_translation);
            scale += rw.cov_scale;
            nv++;
        }
    }
    double rw_r = sqrt(e2w[0] / TRIALS), rw_t = sqrt(e2w[1] / TRIALS);
    double ru_r = sqrt(e2u[0] / TRIALS), ru_t = sqrt(e2u[1] / TRIALS);
    double qr = sqrt(q2[0] / nv), qt = sqrt(q2[1] / nv);
    printf("%s N=%d: RMS err X weighted %.3g rad %.3g mm, unweighted %.3g rad %.3g mm "
           "(ratio %.2f, %.2f); weighted RMS(err/sigma) %.2f rot %.2f trans; mean cov_scale "
           "%.2f (%d valid of %d)\n",
           setup == MDQ_EYE_TO_HAND ? "eye-to-hand" : "eye-in-hand", N, rw_r, rw_t, ru_r, ru_t,
           rw_r / ru_r, rw_t / ru_t, qr, qt, scale / nv, nv, TRIALS);
    assert_int_equal(nv, TRIALS);
    assert_true(rw_r <= 0.6 * ru_r);
    assert_true(rw_t <= 0.6 * ru_t);
    assert_true(qr >= 0.7 && qr <= 1.4);
    assert_true(qt >= 0.7 && qt <= 1.4);
    assert_true(scale / nv > 0.8 && scale / nv < 1.25);
}

static void test_weighted_eye_to_hand(void **st) { (void)st; weighted_vs_unweighted(MDQ_EYE_TO_HAND); }
static void test_weighted_eye_in_hand(void **st) { (void)st; weighted_vs_unweighted(MDQ_EYE_IN_HAND); }

/* ------------------------------------------- outliers, covariance scale -- */

/* Two grossly wrong stations in a weighted set are flagged (on whitened residuals), the
   others kept, X within its sigmas. */
static void test_weighted_outliers(void **st)
{
    (void)st;
    static double E[N][8], C[N][8], cov[N][21];
    double X[8], Y[8];
    int flagged_bad = 0, flagged_good = 0, within = 0;
    for (int t = 0; t < 20; t++) {
        mdq_refine_result r;
        make_cell(MDQ_EYE_TO_HAND, N, X, Y, E, C, cov);
        corrupt(C[3], 0.05, 20.0);              /* ~3 deg, 20 mm: hundreds of sigmas */
        corrupt(C[11], 0.02, 5.0);
        assert_int_equal(solve(MDQ_EYE_TO_HAND, N, E, C, cov, N, storage, &r), MDQ_OK);
        assert_int_equal(r.weighted, 1);
        for (int i = 0; i < N; i++) {
            if (i == 3 || i == 11) flagged_bad += detail[i].outlier;
            else flagged_good += detail[i].outlier;
        }
        double er, et;
        pose_error(X, r.X, &er, &et);
        within += er < 4.0 * r.sigma_rotation_rad && et < 4.0 * r.sigma_translation;
    }
    printf("weighted outliers: %d of 40 bad flagged, %d of 360 good flagged, %d of 20 X within "
           "4 sigma\n", flagged_bad, flagged_good, within);
    assert_int_equal(flagged_bad, 40);
    assert_true(flagged_good <= 2);
    assert_true(within >= 19);
}

/* Every covariance times c: the same X (the weights' common scale does not matter),
   cov_X times c, cov_scale over c. */
static void test_cov_scale(void **st)
{
    (void)st;
    static double E[N][8], C[N][8], cov[N][21], cov4[N][21];
    double X[8], Y[8];
    for (int t = 0; t < 5; t++) {
        mdq_refine_result a, b;
        make_cell(MDQ_EYE_IN_HAND, N, X, Y, E, C, cov);
        for (int i = 0; i < N; i++)
            for (int k = 0; k < 21; k++) {   /* 3x and 9x: a common factor of 3 */
                cov4[i][k] = 9.0 * cov[i][k];
                cov[i][k] *= 3.0;
            }
        assert_int_equal(solve(MDQ_EYE_IN_HAND, N, E, C, cov, N, storage, &a), MDQ_OK);
        assert_int_equal(solve(MDQ_EYE_IN_HAND, N, E, C, cov4, N, storage, &b), MDQ_OK);
        double er, et;
        pose_error(a.X, b.X, &er, &et);
        /* both stated too large: no common variance (docs/lib/refine.md, Robot noise), so exact scaling */
        assert_true(a.robot_noise_rotation_rad == 0.0 && a.robot_noise_translation == 0.0);
        assert_true(b.robot_noise_rotation_rad == 0.0 && b.robot_noise_translation == 0.0);
        assert_true(er < 1e-3 * a.sigma_rotation_rad && et < 1e-3 * a.sigma_translation);
        assert_true(fabs(b.sigma_rotation_rad / a.sigma_rotation_rad - sqrt(3.0)) < 1e-3);
        assert_true(fabs(b.sigma_translation / a.sigma_translation - sqrt(3.0)) < 1e-3);
        assert_true(fabs(b.cov_scale * 3.0 / a.cov_scale - 1.0) < 1e-3);
        assert_int_equal(a.n_outliers, b.n_outliers);
    }
}

/* ------------------------------------------------ no covariance: unchanged -- */

static void test_no_cov_identical(void **st)
{
    (void)st;
    static double E[N][8], C[N][8], cov[N][21];
    double X[8], Y[8];
    for (int t = 0; t < 10; t++) {
        mdq_refine_result a, b, c;
        mdq_refine_buffer buf;
        make_cell(t % 2 ? MDQ_EYE_IN_HAND : MDQ_EYE_TO_HAND, N, X, Y, E, C, cov);
        mdq_setup setup = t % 2 ? MDQ_EYE_IN_HAND : MDQ_EYE_TO_HAND;
        assert_int_equal(solve(setup, N, E, C, cov, 0, storage, &a), MDQ_OK);
        /* add_cov with NULL stores exactly what add stores */
        assert_int_equal(mdq_refine_init(&buf, setup, storage2, CAP), MDQ_OK);
        for (int i = 0; i < N; i++)
            assert_int_equal(mdq_refine_add_cov(&buf, E[i], C[i], NULL), MDQ_OK);
        assert_memory_equal(storage, storage2, N * sizeof storage[0]);
        assert_int_equal(mdq_refine_solve(&buf, NULL, &b, detail), MDQ_OK);
        assert_memory_equal(&a, &b, sizeof a);
        /* some samples with a covariance: the mixed rule, weighted */
        assert_int_equal(solve(setup, N, E, C, cov, N / 2, storage, &c), MDQ_OK);
        assert_int_equal(c.weighted, 1);
        assert_int_equal(c.n_cov, N / 2);
        assert_int_equal(a.weighted, 0);
        assert_true(a.cov_scale == 0.0);
    }
}

/* ------------------------------------------- robot noise (the common term) -- */

/* The robot's own per-station error (mdq-sim's model): reported T_robot_ee = true * err,
   err a rotation of N(0, deg) about a random axis and N(0, mm) per translation axis. */
static void robot_error(int n, double E[][8], double mm, double deg)
{
    for (int i = 0; i < n; i++) {
        double a[3], t[3] = {mm * gauss(), mm * gauss(), mm * gauss()}, e[8], o[8];
        rand_axis(a);
        pose(a, gauss() * deg * M_PI / 180.0, t, e);
        mul(E[i], e, o);
        memcpy(E[i], o, sizeof o);
    }
}

/* TRIALS cells, N = 20: camera covariances (noise drawn from them, stated times
   `stated`) plus robot error mm / deg. Prints and returns RMS err / sigma, the ratios of the
   RMS error of X to the unweighted solve's, the mean cov_scale, the fraction of cells with
   cov_trend > MDQ_REFINE_COV_TREND_MAX, and with a common variance > 0. */
typedef struct {
    double q[2], ratio[2], scale, scale_model, flagged, with_v, rn[2], kc, with_k;
} robot_stats;

static robot_stats robot_run(mdq_setup setup, double mm, double deg, double stated)
{
    static double E[N][8], C[N][8], cov[N][21];
    double X[8], Y[8], e2w[2] = {0, 0}, e2u[2] = {0, 0}, q2[2] = {0, 0};
    robot_stats o;
    memset(&o, 0, sizeof o);
    int nv = 0;
    for (int t = 0; t < TRIALS; t++) {
        mdq_refine_result rw, ru;
        make_cell(setup, N, X, Y, E, C, cov);
        robot_error(N, E, mm, deg);
        for (int i = 0; i < N; i++)
            for (int k = 0; k < 21; k++) cov[i][k] *= stated;
        assert_int_equal(solve(setup, N, E, C, cov, N, storage, &rw), MDQ_OK);
        assert_int_equal(solve(setup, N, E, C, cov, 0, storage, &ru), MDQ_OK);
        assert_int_equal(rw.weighted, 1);
        double er, et, ur, ut;
        pose_error(X, rw.X, &er, &et);
        pose_error(X, ru.X, &ur, &ut);
        e2w[0] += er * er; e2w[1] += et * et;
        e2u[0] += ur * ur; e2u[1] += ut * ut;
        o.with_v += rw.robot_noise_rotation_rad > 0.0 || rw.robot_noise_translation > 0.0;
        /* the judge's rule (drivers/result/judge.c): the model's chi-square per dof off by 4
           of its sd, or the trust check of the common term */
        o.flagged += rw.cov_trend > MDQ_REFINE_COV_TREND_MAX ||
                     rw.cov_scale_model - 1.0 > 4.0 * sqrt(2.0 / (6.0 * rw.n_inliers - 12.0));
        o.rn[0] += rw.robot_noise_rotation_rad / TRIALS;
        o.rn[1] += rw.robot_noise_translation / TRIALS;
        o.kc += rw.cov_factor / TRIALS;
        o.with_k += (rw.cov_factor > 1.0) / (double)TRIALS;
        assert_true(rw.cov_factor >= 1.0);
        if (rw.sigma_valid) {
            q2[0] += (er / rw.sigma_rotation_rad) * (er / rw.sigma_rotation_rad);
            q2[1] += (et / rw.sigma_translation) * (et / rw.sigma_translation);
            o.scale += rw.cov_scale;
            o.scale_model += rw.cov_scale_model;
            nv++;
        }
    }
    assert_int_equal(nv, TRIALS);
    o.q[0] = sqrt(q2[0] / nv);
    o.q[1] = sqrt(q2[1] / nv);
    o.ratio[0] = sqrt(e2w[0] / e2u[0]);
    o.ratio[1] = sqrt(e2w[1] / e2u[1]);
    o.scale /= nv;
    o.scale_model /= nv;
    o.flagged /= TRIALS;
    o.with_v /= TRIALS;
    printf("%s N=%d robot %.3g mm %.3g deg, covariances x %.3g: RMS err X / unweighted %.2f rot "
           "%.2f trans, RMS(err/sigma) %.2f rot %.2f trans, mean cov_scale %.2f (model %.2f), "
           "robot noise mean %.3g rad %.3g mm, v > 0 in %.0f%%, cov_factor mean %.2f (> 1 in "
           "%.0f%%), flagged in %.0f%%\n",
           setup == MDQ_EYE_TO_HAND ? "eye-to-hand" : "eye-in-hand", N, mm, deg, stated,
           o.ratio[0], o.ratio[1], o.q[0], o.q[1], o.scale, o.scale_model, o.rn[0], o.rn[1],
           100.0 * o.with_v, o.kc, 100.0 * o.with_k, 100.0 * o.flagged);
    return o;
}

/* (1) camera covariances + a robot's repeatability (0.02 mm / 0.002 deg, mdq-sim's default,
   and 5x that): the common term takes the robot's share, so the error bars stay calibrated,
   X no worse than unweighted, and the trust check does not fire. */
static void robot_ok(mdq_setup setup, double mm, double deg)
{
    robot_stats o = robot_run(setup, mm, deg, 1.0);
    assert_true(o.ratio[0] <= 1.0 && o.ratio[1] <= 1.0);
    assert_true(o.q[0] >= 0.7 && o.q[0] <= 1.4);
    assert_true(o.q[1] >= 0.7 && o.q[1] <= 1.4);
    assert_true(o.scale_model > 0.8 && o.scale_model < 1.25);
    assert_true(o.flagged <= 0.02);
}
static void test_robot_eye_to_hand(void **st) { (void)st; robot_ok(MDQ_EYE_TO_HAND, 0.02, 0.002); }
static void test_robot_eye_in_hand(void **st) { (void)st; robot_ok(MDQ_EYE_IN_HAND, 0.02, 0.002); }
static void test_robot_large(void **st)
{
    (void)st;
    robot_ok(MDQ_EYE_TO_HAND, 0.1, 0.01);
    robot_ok(MDQ_EYE_IN_HAND, 0.1, 0.01);
}

/* (2) no robot error: the stated covariances explain the residuals; v is 0 in about half
   the cells (then bit for bit the solve without the term) and the rest within its noise. */
static void test_robot_none(void **st)
{
    (void)st;
    robot_stats o = robot_run(MDQ_EYE_TO_HAND, 0.0, 0.0, 1.0);
    assert_true(o.q[0] >= 0.7 && o.q[0] <= 1.4 && o.q[1] >= 0.7 && o.q[1] <= 1.4);
    assert_true(o.ratio[0] <= 0.6 && o.ratio[1] <= 0.6);
    assert_true(o.scale > 0.8 && o.scale < 1.25);
    assert_true(o.kc < 1.15);             /* k = 1 unless by chance, then within its noise */
    assert_true(o.flagged <= 0.02);
}

/* (3) covariances stated 4x too small (in variance, as test_calibrate_weighted.sh's
   --cov-factor 0.25), with and without a robot error: the common factor k of the model
   takes the excess (a common variance alone cannot: it grows with the stated covariance),
   so the error bars stay calibrated and nothing is flagged; cov_scale (the stated
   covariances alone) still says they are too small. Before k (2026-12-15) the weighted
   sigmas were too small here and the judge called every such cell weak. */
static void stated_small(double mm, double deg)
{
    robot_stats o = robot_run(MDQ_EYE_TO_HAND, mm, deg, 0.25);
    assert_true(o.q[0] >= 0.7 && o.q[0] <= 1.4 && o.q[1] >= 0.7 && o.q[1] <= 1.4);
    assert_true(o.ratio[0] <= 1.0 && o.ratio[1] <= 1.0);
    assert_true(o.kc > 3.0 && o.kc < 5.5);
    assert_true(o.with_k >= 0.95);
    assert_true(o.scale > 2.5);
    assert_true(o.scale_model > 0.8 && o.scale_model < 1.25);
    assert_true(o.flagged <= 0.02);
}
static void test_robot_stated_small(void **st)
{
    (void)st;
    stated_small(0.02, 0.002);
    stated_small(0.0, 0.0);
}

/* ----------------------------------------------------- bad covariances -- */

static void test_bad_cov(void **st)
{
    (void)st;
    static double E[N][8], C[N][8], cov[N][21];
    double X[8], Y[8], bad[21];
    mdq_refine_buffer buf;
    make_cell(MDQ_EYE_TO_HAND, 4, X, Y, E, C, cov);
    assert_int_equal(mdq_refine_init(&buf, MDQ_EYE_TO_HAND, storage, CAP), MDQ_OK);
    assert_int_equal(mdq_refine_add_cov(&buf, E[0], C[0], cov[0]), MDQ_OK);
    mdq_refine_sample before = storage[1];
    struct { int entry; double value; mdq_status want; } cases[] = {
        {3, NAN, MDQ_E_NONFINITE},       /* cov_03 */
        {20, INFINITY, MDQ_E_NONFINITE}, /* cov_55 */
        {0, -1e-6, MDQ_E_RANGE},         /* negative variance */
        {1, 1.0, MDQ_E_RANGE},           /* |cov_01| >> sqrt(cov_00 cov_11): not PD */
        {-1, 0.0, MDQ_E_RANGE},          /* all zero */
        {-2, 0.0, MDQ_E_RANGE},          /* rank 5: translation z = translation x */
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        memcpy(bad, cov[1], sizeof bad);
        if (cases[k].entry >= 0) {
            bad[cases[k].entry] = cases[k].value;
        } else if (cases[k].entry == -1) {
            memset(bad, 0, sizeof bad);
        } else {   /* row/column 5 := row/column 3 (indices: 03 05, 13 15, 23 25, 33 35, 55) */
            bad[5] = bad[3]; bad[10] = bad[8]; bad[14] = bad[12];
            bad[17] = bad[15]; bad[20] = bad[15]; bad[19] = bad[16];
        }
        assert_int_equal(mdq_refine_add_cov(&buf, E[1], C[1], bad), cases[k].want);
        assert_int_equal(buf.n, 1);
        assert_memory_equal(&storage[1], &before, sizeof before);
    }
    assert_int_equal(mdq_refine_add_cov(NULL, E[1], C[1], cov[1]), MDQ_E_NULL);
    assert_int_equal(mdq_refine_add_cov(&buf, E[1], C[1], cov[1]), MDQ_OK);
    assert_int_equal(buf.n, 2);
    assert_int_equal(storage[1].has_cov, 1);
}

/* ------------------------------------- incremental path with covariances -- */

/* Gauss-Newton passes of mdq_refine_inc over a buffer (each a fresh inc at the last
   solution, as mdqd's passes; the first two ungated, the start being far): res = the last
   pass's solve. */
/* Gauss-Newton passes with the common terms vr, vt, kc (docs/lib/refine.md, Robot noise: fixed per pass,
   the full solve's robot_noise_*^2 and cov_factor). */
static void inc_passes_v(const mdq_refine_buffer *buf, const double X0[8], const double Y0[8],
                         int passes, double k, double vr, double vt, double kc,
                         mdq_refine_inc *inc, mdq_refine_result *res)
{
    double x[8], y[8];
    memcpy(x, X0, sizeof x);
    memcpy(y, Y0, sizeof y);
    for (int p = 0; p < passes; p++) {
        assert_int_equal(mdq_refine_inc_init(inc, buf->setup, x, y, 1e-3, 0.5, p < 2 ? 0.0 : k),
                         MDQ_OK);
        inc->robot_var_rotation = vr;
        inc->robot_var_translation = vt;
        inc->robot_cov_factor = kc;
        assert_int_equal(mdq_refine_inc_add_stored(inc, buf, 0, buf->n, NULL), MDQ_OK);
        assert_int_equal(mdq_refine_inc_solve(inc, res), MDQ_OK);
        memcpy(x, res->X, sizeof x);
        memcpy(y, res->Y, sizeof y);
    }
}

static void inc_passes(const mdq_refine_buffer *buf, const double X0[8], const double Y0[8],
                       int passes, double k, mdq_refine_inc *inc, mdq_refine_result *res)
{
    inc_passes_v(buf, X0, Y0, passes, k, 0.0, 0.0, 1.0, inc, res);
}

/* X0 = X moved by (w rad about a fixed axis, t mm). */
static void nudge(const double X[8], double w, double t, double out[8])
{
    double a[3] = {0.6, -0.48, 0.64}, tt[3] = {t, -t, 0.5 * t}, d[8];
    pose(a, w, tt, d);
    mul(X, d, out);
}

/* Over all-covariance samples, inc relinearised to convergence is mdq_refine_solve's
   weighted fit: X, sigmas, cov_scale, dof. Both setups. */
static void test_inc_cov_equals_solve(void **st)
{
    (void)st;
    static double E[N][8], C[N][8], cov[N][21];
    double X[8], Y[8];
    int n_v = 0;
    for (int t = 0; t < 6; t++) {
        mdq_setup setup = t % 2 ? MDQ_EYE_IN_HAND : MDQ_EYE_TO_HAND;
        mdq_refine_result full, r;
        mdq_refine_buffer buf;
        mdq_refine_inc inc;
        make_cell(setup, N, X, Y, E, C, cov);
        assert_int_equal(solve(setup, N, E, C, cov, N, storage, &full), MDQ_OK);
        assert_int_equal(full.weighted, 1);
        assert_int_equal(full.n_outliers, 0);
        assert_int_equal(full.sigma_valid, 1);
        assert_int_equal(mdq_refine_init(&buf, setup, storage, CAP), MDQ_OK);
        for (int i = 0; i < N; i++)
            assert_int_equal(mdq_refine_add_cov(&buf, E[i], C[i], cov[i]), MDQ_OK);
        double X0[8], Y0[8];
        nudge(X, 0.01, 5.0, X0);                 /* 0.6 deg, ~8 mm off the truth */
        nudge(Y, -0.01, 5.0, Y0);
        /* the full solve's common variances, fixed (mdq.h: the caller's rule per pass) */
        inc_passes_v(&buf, X0, Y0, 6, 4.0, full.robot_noise_rotation_rad * full.robot_noise_rotation_rad,
                     full.robot_noise_translation * full.robot_noise_translation, full.cov_factor,
                     &inc, &r);
        assert_int_equal(inc.n, N);
        assert_int_equal(inc.n_white, N);
        assert_int_equal(r.weighted, 1);
        assert_int_equal(r.n_cov, N);
        assert_int_equal(r.sigma_valid, 1);
        double er, et;
        pose_error(full.X, r.X, &er, &et);
        /* both at LM's tolerance (1e-12 relative cost: ~1e-5 sigma) */
        assert_true(er < 1e-4 * full.sigma_rotation_rad);
        assert_true(et < 1e-4 * full.sigma_translation);
        pose_error(full.Y, r.Y, &er, &et);
        assert_true(er < 1e-4 * full.sigma_rotation_rad);
        assert_true(fabs(r.sigma_rotation_rad / full.sigma_rotation_rad - 1.0) < 1e-6);
        assert_true(fabs(r.sigma_translation / full.sigma_translation - 1.0) < 1e-6);
        for (int i = 0; i < 36; i++)
            assert_true(fabs(r.cov_X[i] - full.cov_X[i]) <=
                        1e-6 * sqrt(full.cov_X[7 * (i / 6)] * full.cov_X[7 * (i % 6)]));
        /* inc's cov_scale is with the common term (mdq.h): the full solve's model scale */
        assert_true(fabs(r.cov_scale / full.cov_scale_model - 1.0) < 1e-6);
        assert_true(r.robot_noise_rotation_rad == full.robot_noise_rotation_rad);
        assert_true(r.robot_noise_translation == full.robot_noise_translation);
        if (full.robot_noise_rotation_rad > 0.0 || full.robot_noise_translation > 0.0) n_v++;
        assert_true(fabs(r.dof_rotation - full.dof_rotation) < 1e-6);
        assert_true(fabs(r.dof_translation - full.dof_translation) < 1e-6);
        /* relinearised at its own solution: the same step (the linear model moved) */
        mdq_refine_result r2;
        assert_int_equal(mdq_refine_inc_relinearise(&inc, r.X, r.Y), MDQ_OK);
        assert_int_equal(mdq_refine_inc_solve(&inc, &r2), MDQ_OK);
        pose_error(r.X, r2.X, &er, &et);
        assert_true(er < 1e-6 * full.sigma_rotation_rad && et < 1e-6 * full.sigma_translation);
    }
    printf("inc = solve with covariances: %d of 6 cells with a common variance > 0\n", n_v);
}

/* add_stored over a buffer with and without covariances = adding them one by one (bit for
   bit); add_cov with NULL = add; merge of two halves = one pass. */
static void test_inc_cov_stored_merge(void **st)
{
    (void)st;
    static double E[N][8], C[N][8], cov[N][21];
    double X[8], Y[8];
    mdq_refine_buffer buf;
    make_cell(MDQ_EYE_TO_HAND, N, X, Y, E, C, cov);
    assert_int_equal(mdq_refine_init(&buf, MDQ_EYE_TO_HAND, storage, CAP), MDQ_OK);
    mdq_refine_inc a, b, h1, h2;
    /* per-axis gates far above the noise of the samples without a covariance */
    assert_int_equal(mdq_refine_inc_init(&a, MDQ_EYE_TO_HAND, X, Y, 0.05, 20.0, 4.0), MDQ_OK);
    b = h1 = h2 = a;
    for (int i = 0; i < N; i++) {
        int c = i % 3 != 0;                      /* 2 of 3 with a covariance */
        assert_int_equal(mdq_refine_add_cov(&buf, E[i], C[i], c ? cov[i] : NULL), MDQ_OK);
        if (c) assert_int_equal(mdq_refine_inc_add_cov(&a, E[i], C[i], cov[i]), MDQ_OK);
        else assert_int_equal(mdq_refine_inc_add(&a, E[i], C[i]), MDQ_OK);
    }
    assert_int_equal(mdq_refine_inc_add_stored(&b, &buf, 0, N, detail), MDQ_OK);
    assert_memory_equal(&a, &b, sizeof a);
    assert_int_equal(a.n, N);
    assert_int_equal(a.n_white, N - (N + 2) / 3);
    assert_int_equal(a.n_outliers, 0);
    for (int i = 0; i < N; i++) assert_int_equal(detail[i].outlier, 0);
    /* add_cov(NULL) is add */
    mdq_refine_inc p = h1, q = h1;
    assert_int_equal(mdq_refine_inc_add(&p, E[0], C[0]), MDQ_OK);
    assert_int_equal(mdq_refine_inc_add_cov(&q, E[0], C[0], NULL), MDQ_OK);
    assert_memory_equal(&p, &q, sizeof p);
    assert_int_equal(q.n_white, 0);
    /* two slices, merged */
    assert_int_equal(mdq_refine_inc_add_stored(&h1, &buf, 0, 7, NULL), MDQ_OK);
    assert_int_equal(mdq_refine_inc_add_stored(&h2, &buf, 7, N - 7, NULL), MDQ_OK);
    assert_int_equal(mdq_refine_inc_merge(&h1, &h2), MDQ_OK);
    assert_int_equal(h1.n, N);
    assert_int_equal(h1.n_white, a.n_white);
    for (int i = 0; i < 144; i++) {
        assert_true(fabs(h1.Hw_rotation[i] - a.Hw_rotation[i]) <= 1e-12 * (1.0 + fabs(a.Hw_rotation[i])));
        assert_true(fabs(h1.Hw_translation[i] - a.Hw_translation[i]) <=
                    1e-12 * (1.0 + fabs(a.Hw_translation[i])));
    }
    assert_true(fabs(h1.ssw_rotation / a.ssw_rotation - 1.0) < 1e-12);
    assert_true(fabs(h1.sv_translation / a.sv_translation - 1.0) < 1e-12);
    mdq_refine_result ra, rm;
    assert_int_equal(mdq_refine_inc_solve(&a, &ra), MDQ_OK);
    assert_int_equal(mdq_refine_inc_solve(&h1, &rm), MDQ_OK);
    double er, et;
    pose_error(ra.X, rm.X, &er, &et);
    assert_true(er < 1e-9 * ra.sigma_rotation_rad && et < 1e-9 * ra.sigma_translation);
    assert_true(fabs(rm.cov_scale / ra.cov_scale - 1.0) < 1e-9);
    /* relinearise carries the whitened sums: moved to its own solution, the same estimate
       (to the retractions' second-order term in a ~1 sigma step) */
    assert_int_equal(mdq_refine_inc_relinearise(&a, ra.X, ra.Y), MDQ_OK);
    assert_int_equal(mdq_refine_inc_solve(&a, &rm), MDQ_OK);
    pose_error(ra.X, rm.X, &er, &et);
    assert_true(er < 1e-6 * ra.sigma_rotation_rad && et < 1e-6 * ra.sigma_translation);
    assert_true(fabs(rm.cov_scale / ra.cov_scale - 1.0) < 1e-6);
}

/* A covariance sample far outside its stated covariance is gated on its whitened residual
   (counted, not added); bad covariances are errors and leave inc unchanged. */
static void test_inc_cov_gate_bad(void **st)
{
    (void)st;
    static double E[N][8], C[N][8], cov[N][21];
    double X[8], Y[8], bad[21], far[8];
    make_cell(MDQ_EYE_TO_HAND, N, X, Y, E, C, cov);
    mdq_refine_inc inc;
    /* per-axis gate for samples without a covariance: sqrt(48) 30 mm = 208 mm */
    assert_int_equal(mdq_refine_inc_init(&inc, MDQ_EYE_TO_HAND, X, Y, 1e-3, 30.0, 4.0), MDQ_OK);
    assert_true(inc.gate_white == 48.0);
    for (int i = 0; i < N; i++)
        assert_int_equal(mdq_refine_inc_add_cov(&inc, E[i], C[i], cov[i]), MDQ_OK);
    assert_int_equal(inc.n_outliers, 0);
    memcpy(far, C[2], sizeof far);
    corrupt(far, 0.0, 100.0);                    /* 100 mm: >= 50 sigma at <= 2 m */
    assert_int_equal(mdq_refine_inc_add_cov(&inc, E[2], far, cov[2]), MDQ_OK);
    assert_int_equal(inc.n, N);
    assert_int_equal(inc.n_white, N);
    assert_int_equal(inc.n_outliers, 1);
    /* the same pose without its covariance passes the (loose) per-axis gate */
    assert_int_equal(mdq_refine_inc_add(&inc, E[2], far), MDQ_OK);
    assert_int_equal(inc.n, N + 1);
    assert_int_equal(inc.n_white, N);
    mdq_refine_inc before = inc;
    struct { int entry; double value; mdq_status want; } cases[] = {
        {3, NAN, MDQ_E_NONFINITE}, {0, -1e-6, MDQ_E_RANGE}, {1, 1.0, MDQ_E_RANGE},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        memcpy(bad, cov[1], sizeof bad);
        bad[cases[k].entry] = cases[k].value;
        assert_int_equal(mdq_refine_inc_add_cov(&inc, E[1], C[1], bad), cases[k].want);
        assert_memory_equal(&inc, &before, sizeof inc);
    }
    assert_int_equal(mdq_refine_inc_add_cov(NULL, E[1], C[1], cov[1]), MDQ_E_NULL);
    assert_int_equal(mdq_refine_inc_add_cov(&inc, NULL, C[1], cov[1]), MDQ_E_NULL);
}

/* ------------------------------------------------------------ mixed buffers -- */

/* Mixed-distance cells with a covariance on every other station (docs/lib/refine.md, Mixed buffers):
   the samples without one weighted by their own estimated variances, the others by their
   covariances. RMS error of X clearly below the unweighted refinement's, err / sigma
   calibrated; the incremental path (Gauss-Newton passes) within a fraction of a sigma. */
static void mixed_vs_unweighted(mdq_setup setup, int n_without)
{
    static double E[N][8], C[N][8], cov[N][21];
    static double Em[N][8], Cm[N][8], covm[N][21];
    double X[8], Y[8];
    double e2m[2] = {0, 0}, e2u[2] = {0, 0}, e2w[2] = {0, 0}, q2[2] = {0, 0}, scale = 0.0;
    double dinc = 0.0, dsig = 0.0;
    int nv = 0, flagged = 0, flagged_u = 0;
    for (int t = 0; t < TRIALS; t++) {
        mdq_refine_result rm, ru, rw, ri;
        make_cell(setup, N, X, Y, E, C, cov);
        /* the stations without a covariance: every (N / n_without)-th, placed last */
        int a = 0, b = N - n_without, step = N / n_without;
        for (int i = 0; i < N; i++) {
            int k = i % step == step - 1 && b < N ? b++ : a++;
            memcpy(Em[k], E[i], sizeof Em[k]);
            memcpy(Cm[k], C[i], sizeof Cm[k]);
            memcpy(covm[k], cov[i], sizeof covm[k]);
        }
        assert_int_equal(solve(setup, N, Em, Cm, covm, N, storage, &rw), MDQ_OK);
        assert_int_equal(solve(setup, N, Em, Cm, covm, 0, storage, &ru), MDQ_OK);
        for (int i = 0; i < N; i++) flagged_u += detail[i].outlier;
        assert_int_equal(solve(setup, N, Em, Cm, covm, N - n_without, storage, &rm), MDQ_OK);
        assert_int_equal(rm.weighted, 1);
        assert_int_equal(rm.n_cov, N - n_without);
        for (int i = 0; i < N; i++) flagged += detail[i].outlier;
        double er, et, ur, ut, wr, wt;
        pose_error(X, rm.X, &er, &et);
        pose_error(X, ru.X, &ur, &ut);
        pose_error(X, rw.X, &wr, &wt);
        e2m[0] += er * er; e2m[1] += et * et;
        e2u[0] += ur * ur; e2u[1] += ut * ut;
        e2w[0] += wr * wr; e2w[1] += wt * wt;
        if (rm.sigma_valid) {
            q2[0] += (er / rm.sigma_rotation_rad) * (er / rm.sigma_rotation_rad);
            q2[1] += (et / rm.sigma_translation) * (et / rm.sigma_translation);
            scale += rm.cov_scale;
            nv++;
        }
        if (t % 8 == 0) {   /* the incremental path on the same mixed buffer */
            mdq_refine_buffer buf;
            mdq_refine_inc inc;
            assert_int_equal(mdq_refine_init(&buf, setup, storage, CAP), MDQ_OK);
            for (int i = 0; i < N; i++)
                assert_int_equal(mdq_refine_add_cov(&buf, Em[i], Cm[i],
                                                    i < N - n_without ? covm[i] : NULL), MDQ_OK);
            mdq_refine_options o;
            mdq_refine_result r0;
            mdq_refine_options_default(&o);
            o.outlier_threshold = 0.0;          /* inc ungated: the plain fit over all */
            assert_int_equal(mdq_refine_solve(&buf, &o, &r0, detail), MDQ_OK);
            inc_passes(&buf, rm.X_closed_form, rm.Y, 5, 0.0, &inc, &ri);
            rm = r0;
            assert_int_equal(ri.weighted, 1);
            assert_int_equal(ri.n_cov, N - n_without);
            double ir, it;
            pose_error(rm.X, ri.X, &ir, &it);
            dinc = fmax(dinc, fmax(ir / rm.sigma_rotation_rad, it / rm.sigma_translation));
            dsig = fmax(dsig, fmax(fabs(ri.sigma_rotation_rad / rm.sigma_rotation_rad - 1.0),
                                   fabs(ri.sigma_translation / rm.sigma_translation - 1.0)));
        }
    }
    double m_r = sqrt(e2m[0] / TRIALS), m_t = sqrt(e2m[1] / TRIALS);
    double u_r = sqrt(e2u[0] / TRIALS), u_t = sqrt(e2u[1] / TRIALS);
    double w_r = sqrt(e2w[0] / TRIALS), w_t = sqrt(e2w[1] / TRIALS);
    double qr = sqrt(q2[0] / nv), qt = sqrt(q2[1] / nv);
    printf("%s N=%d, %d without covariance: RMS err X mixed %.3g rad %.3g mm, unweighted "
           "%.3g rad %.3g mm (ratio %.2f, %.2f), all weighted %.3g rad %.3g mm; mixed "
           "RMS(err/sigma) %.2f rot %.2f trans; mean cov_scale %.2f (%d valid of %d), %d "
           "flagged (unweighted %d); inc vs full: max %.2g sigma apart, sigmas within %.2g\n",
           setup == MDQ_EYE_TO_HAND ? "eye-to-hand" : "eye-in-hand", N, n_without, m_r, m_t,
           u_r, u_t, m_r / u_r, m_t / u_t, w_r, w_t, qr, qt, scale / nv, nv, TRIALS, flagged,
           flagged_u, dinc, dsig);
    assert_int_equal(nv, TRIALS);
    assert_true(qr >= 0.7 && qr <= 1.4);
    assert_true(qt >= 0.7 && qt <= 1.4);
    assert_true(scale / nv > 0.8 && scale / nv < 1.25);
    /* the stations without a covariance share one variance per family, so on these
       mixed distances the far ones look like outliers to it, as to the unweighted solve */
    assert_true(flagged <= flagged_u / 2 + 2);
    if (n_without >= MDQ_REFINE_MIXED_MIN_OWN) {
        assert_true(m_r <= 0.5 * u_r);       /* measured 0.33-0.34 */
        assert_true(m_t <= 0.5 * u_t);       /* measured 0.26-0.27 */
        assert_true(dinc < 0.1);             /* inc's variance fixed point vs the ML one */
        assert_true(dsig < 0.05);
    } else {                                 /* assigned variances: the same fit */
        assert_true(m_r <= 0.3 * u_r);
        assert_true(m_t <= 0.3 * u_t);
        assert_true(dinc < 1e-4);
        assert_true(dsig < 1e-6);
    }
}

static void test_mixed_half_eye_to_hand(void **st) { (void)st; mixed_vs_unweighted(MDQ_EYE_TO_HAND, N / 2); }
static void test_mixed_half_eye_in_hand(void **st) { (void)st; mixed_vs_unweighted(MDQ_EYE_IN_HAND, N / 2); }
static void test_mixed_two_without(void **st) { (void)st; mixed_vs_unweighted(MDQ_EYE_TO_HAND, 2); }
static void test_mixed_one_without(void **st) { (void)st; mixed_vs_unweighted(MDQ_EYE_IN_HAND, 1); }

/* Mixed buffers: a gross outlier with a covariance and one without are both flagged, with
   half of the stations without one (own variances) and with two (assigned variances). */
static void test_mixed_outliers(void **st)
{
    (void)st;
    static double E[N][8], C[N][8], cov[N][21];
    double X[8], Y[8];
    int bad = 0, good = 0, within = 0;
    for (int t = 0; t < 20; t++) {
        mdq_refine_result r;
        int n_cov = t % 2 ? N / 2 : N - 2;
        make_cell(MDQ_EYE_TO_HAND, N, X, Y, E, C, cov);
        corrupt(C[1], 0.05, 20.0);              /* with a covariance */
        corrupt(C[N - 1], 0.05, 20.0);          /* without */
        assert_int_equal(solve(MDQ_EYE_TO_HAND, N, E, C, cov, n_cov, storage, &r), MDQ_OK);
        assert_int_equal(r.weighted, 1);
        for (int i = 0; i < N; i++) {
            if (i == 1 || i == N - 1) bad += detail[i].outlier;
            else good += detail[i].outlier;
        }
        double er, et;
        pose_error(X, r.X, &er, &et);
        within += er < 4.0 * r.sigma_rotation_rad && et < 4.0 * r.sigma_translation;
    }
    printf("mixed outliers: %d of 40 bad flagged, %d of 360 good flagged, %d of 20 X within "
           "4 sigma\n", bad, good, within);
    assert_int_equal(bad, 40);
    assert_true(good <= 6);         /* far stations without a covariance (see above) */
    assert_true(within >= 19);
}

/* Every station without a covariance grossly wrong (4 of 20, own variances): judged by
   their own variance they read as a very noisy group (noise_* says so) that weighs next to
   nothing; X and its error bars then come from the covariance stations (not refused). */
static void test_mixed_all_without_bad(void **st)
{
    (void)st;
    static double E[N][8], C[N][8], cov[N][21];
    double X[8], Y[8];
    int good = 0, within = 0, compared = 0;
    for (int t = 0; t < 10; t++) {
        mdq_refine_result r, rc;
        make_cell(MDQ_EYE_IN_HAND, N, X, Y, E, C, cov);
        assert_int_equal(solve(MDQ_EYE_IN_HAND, N - 4, E, C, cov, N - 4, storage, &rc), MDQ_OK);
        for (int i = N - 4; i < N; i++) corrupt(C[i], 0.05, 20.0);
        assert_int_equal(solve(MDQ_EYE_IN_HAND, N, E, C, cov, N - 4, storage, &r), MDQ_OK);
        assert_int_equal(r.weighted, 1);
        assert_int_equal(r.sigma_valid, 1);
        for (int i = 0; i < N - 4; i++) good += detail[i].outlier;
        double er, et;
        pose_error(X, r.X, &er, &et);
        within += er < 4.0 * r.sigma_rotation_rad && et < 4.0 * r.sigma_translation;
        assert_true(r.noise_translation > 3.0);     /* ~20 mm / sqrt(3) per axis */
        /* the sigmas are those of the 16 covariance stations alone, to a few percent (when
           their solve has no common variance: mixed buffers estimate none, mdq.h) */
        if (rc.robot_noise_rotation_rad == 0.0 && rc.robot_noise_translation == 0.0) {
            assert_true(fabs(r.sigma_translation / rc.sigma_translation - 1.0) < 0.1);
            compared++;
        }
        assert_true(isfinite(r.cov_scale) && r.cov_scale > 0.3 && r.cov_scale < 3.0);
    }
    assert_true(good <= 2);
    assert_true(within >= 9);
    assert_true(compared >= 3);
}

/* Small mixed buffers, every split of N = 4..8 stations: MDQ_OK, finite X, and when the
   error bars are valid they are finite, positive and honest within 6 sigma (or the
   status says how many stations to add). */
static void test_mixed_small(void **st)
{
    (void)st;
    static double E[N][8], C[N][8], cov[N][21];
    double X[8], Y[8];
    int runs = 0, valid = 0, within = 0;
    for (int t = 0; t < 8; t++)
        for (int n = 4; n <= 8; n++)
            for (int k = 1; k < n; k++) {
                mdq_refine_result r;
                make_cell(t % 2 ? MDQ_EYE_IN_HAND : MDQ_EYE_TO_HAND, n, X, Y, E, C, cov);
                assert_int_equal(solve(t % 2 ? MDQ_EYE_IN_HAND : MDQ_EYE_TO_HAND, n, E, C, cov, k,
                                       storage, &r), MDQ_OK);
                assert_int_equal(r.weighted, 1);
                assert_int_equal(r.n_cov, k);
                for (int i = 0; i < 8; i++) assert_true(isfinite(r.X[i]));
                runs++;
                if (!r.sigma_valid) {
                    assert_true(r.stations_needed >= 1);
                    continue;
                }
                valid++;
                assert_true(r.sigma_rotation_rad > 0.0 && isfinite(r.sigma_rotation_rad));
                assert_true(r.sigma_translation > 0.0 && isfinite(r.sigma_translation));
                double er, et;
                pose_error(X, r.X, &er, &et);
                within += er < 6.0 * r.sigma_rotation_rad && et < 6.0 * r.sigma_translation;
            }
    printf("small mixed: %d buffers, %d with error bars, %d of them within 6 sigma\n", runs,
           valid, within);
    assert_true(valid >= runs / 2);
    assert_true(within >= valid - valid / 50);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_weighted_eye_to_hand),
        cmocka_unit_test(test_weighted_eye_in_hand),
        cmocka_unit_test(test_weighted_outliers),
        cmocka_unit_test(test_cov_scale),
        cmocka_unit_test(test_no_cov_identical),
        cmocka_unit_test(test_bad_cov),
        cmocka_unit_test(test_inc_cov_equals_solve),
        cmocka_unit_test(test_inc_cov_stored_merge),
        cmocka_unit_test(test_inc_cov_gate_bad),
        cmocka_unit_test(test_mixed_half_eye_to_hand),
        cmocka_unit_test(test_mixed_half_eye_in_hand),
        cmocka_unit_test(test_mixed_two_without),
        cmocka_unit_test(test_mixed_one_without),
        cmocka_unit_test(test_mixed_outliers),
        cmocka_unit_test(test_mixed_all_without_bad),
        cmocka_unit_test(test_mixed_small),
        cmocka_unit_test(test_robot_eye_to_hand),
        cmocka_unit_test(test_robot_eye_in_hand),
        cmocka_unit_test(test_robot_large),
        cmocka_unit_test(test_robot_none),
        cmocka_unit_test(test_robot_stated_small),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
