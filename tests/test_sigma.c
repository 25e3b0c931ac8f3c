/* test_sigma.c - are the refinement's error bars honest?
 *   - sigma calibration: RMS over trials of |err| / sigma per N = 3..10, both setups,
 *     camera noise 0.001-0.02 rad with 100 mm of translation noise per rad;
 *   - N = 3 cannot carry an error bar: sigma_valid = 0, NaN sigmas, stations_needed;
 *   - outliers must not mask each other (20 % corrupted stations);
 *   - outlier_threshold = 0 is a plain maximum-likelihood solve over every sample. */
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

enum { CAP = 64 };
static mdq_refine_sample storage[CAP];
static mdq_refine_detail detail[CAP];

/* Gross corruption of a camera pose: rotation vector and translation offset uniform per
   axis in [-ang, ang] (rad) and [-dist, dist]. */
static void corrupt_uniform(double C[8], double ang, double dist)
{
    double w[3] = {ang * srand1(), ang * srand1(), ang * srand1()}, z[3] = {0, 0, 0};
    double n[8], y[8], q[4], t[3], th = sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    pose(w, th, z, n);
    mul(C, n, y);
    mdq_dq_rotation(y, q);
    mdq_dq_translation(y, t);
    for (int k = 0; k < 3; k++) t[k] += dist * srand1();
    assert_int_equal(mdq_dq_from_qt(q, t, C), MDQ_OK);
}

/* A cell as in the benchmark (bench/bench.cpp): X, Y random rotations with translations
   U[-300, 300] mm per axis, stations = a random base pose times rotations of U[0, spread]
   about random axes and translations U[-400, 400] mm (|t_C| ~ 500 mm). Camera noise sr rad
   and st mm per axis. */
static void make_cell(mdq_setup setup, int n, double spread, double sr, double st, double X[8],
                      double Y[8], double E[][8], double C[][8])
{
    double E0[8];
    rand_pose(M_PI, 300.0, X);
    rand_pose(M_PI, 300.0, Y);
    rand_pose(M_PI, 500.0, E0);
    for (int i = 0; i < n; i++) {
        double d[8];
        rand_pose(spread, 400.0, d);
        mul(E0, d, E[i]);
        camera_of(setup, X, Y, E[i], C[i]);
        add_noise(C[i], sr, st);
    }
}

static mdq_status solve(mdq_setup setup, int n, double E[][8], double C[][8], const int *skip,
                        const mdq_refine_options *opt, mdq_refine_result *res)
{
    mdq_refine_buffer buf;
    assert_int_equal(mdq_refine_init(&buf, setup, storage, CAP), MDQ_OK);
    for (int i = 0; i < n; i++)
        if (!skip || !skip[i]) assert_int_equal(mdq_refine_add(&buf, E[i], C[i]), MDQ_OK);
    return mdq_refine_solve(&buf, opt, res, detail);
}

/* camera noise of a trial: log-uniform in [0.001, 0.02] rad, 100 mm per rad */
static double draw_noise(void) { return 0.001 * exp(log(20.0) * urand()); }

/* ------------------------------------------------------ sigma calibration -- */

enum { TRIALS = 300, NMIN = 3, NMAX = 10 };

typedef struct {
    double qr, qt;      /* RMS |err| / sigma, rotation and translation, over valid trials */
    int valid, trials;  /* trials with sigma_valid = 1 */
    int flagged;        /* trials with any sample flagged as an outlier (clean data) */
    double dof_r, dof_t; /* mean effective dof */
} calib;

static calib calibrate(mdq_setup setup, int n)
{
    calib c = {0, 0, 0, 0, 0, 0, 0};
    for (int k = 0; k < TRIALS; k++) {
        double X[8], Y[8], E[CAP][8], C[CAP][8], er, et, sr = draw_noise();
        mdq_refine_result res;
        make_cell(setup, n, 0.8 + 0.7 * urand(), sr, 100.0 * sr, X, Y, E, C);
        assert_int_equal(solve(setup, n, E, C, NULL, NULL, &res), MDQ_OK);
        c.trials++;
        c.flagged += res.n_outliers > 0;
        c.dof_r += res.dof_rotation / TRIALS;
        c.dof_t += res.dof_translation / TRIALS;
        if (!res.sigma_valid) continue;
        c.valid++;
        pose_error(X, res.X, &er, &et);
        c.qr += (er / res.sigma_rotation_rad) * (er / res.sigma_rotation_rad);
        c.qt += (et / res.sigma_translation) * (et / res.sigma_translation);
    }
    c.qr = c.valid ? sqrt(c.qr / c.valid) : NAN;
    c.qt = c.valid ? sqrt(c.qt / c.valid) : NAN;
    return c;
}

static void test_sigma_table(void **s)
{
    (void)s;
    int bad = 0;
    printf("# RMS(|err| / sigma) over %d trials per row (noise 0.001-0.02 rad, 100 mm/rad)\n",
           TRIALS);
    printf("# %-11s %3s %9s %9s %7s %7s %7s %7s\n", "setup", "N", "rotation", "transl.",
           "valid", "flagged", "dof_r", "dof_t");
    for (int setup = 0; setup < 2; setup++)
        for (int n = NMIN; n <= NMAX; n++) {
            calib c = calibrate((mdq_setup)setup, n);
            /* N >= 4: the band, error bars in >= 97 % of the trials (a rare false rejection
               at N = 4 leaves 3), false rejections on clean data in <= 1 % */
            int ok = n == 3 ? c.valid == 0
                            : c.valid >= 0.97 * c.trials && c.qr >= 0.7 && c.qr <= 1.4 &&
                                  c.qt >= 0.7 && c.qt <= 1.4;
            ok = ok && c.flagged <= 0.01 * c.trials;
            printf("# %-11s %3d %9.3f %9.3f %7d %7d %7.2f %7.2f%s\n",
                   mdq_setup_name((mdq_setup)setup), n, c.qr, c.qt, c.valid, c.flagged,
                   c.dof_r, c.dof_t, ok ? "" : "   <-- FAIL");
            bad += !ok;
        }
    assert_int_equal(bad, 0);
}

/* N = 3: X is found, but no error bar: NaN sigmas and cov_X, and how many to add. */
static void test_three_stations_no_sigma(void **s)
{
    (void)s;
    for (int k = 0; k < 20; k++) {
        mdq_setup setup = (mdq_setup)(k % 2);
        double X[8], Y[8], E[CAP][8], C[CAP][8], sr = draw_noise();
        mdq_refine_result res;
        make_cell(setup, 3, 1.2, sr, 100.0 * sr, X, Y, E, C);
        assert_int_equal(solve(setup, 3, E, C, NULL, NULL, &res), MDQ_OK);
        assert_int_equal(res.sigma_valid, 0);
        assert_true(isnan(res.sigma_rotation_rad) && isnan(res.sigma_translation));
        for (int i = 0; i < 36; i++) assert_true(isnan(res.cov_X[i]));
        assert_true(res.stations_needed >= 1 && res.stations_needed <= 3);
        assert_int_equal(mdq_dq_check_unit(res.X), MDQ_OK);  /* X itself is still given */
        /* adding stations_needed more stations gives a valid error bar */
        int m = 3 + res.stations_needed;
        make_cell(setup, m, 1.2, sr, 100.0 * sr, X, Y, E, C);
        assert_int_equal(solve(setup, m, E, C, NULL, NULL, &res), MDQ_OK);
        assert_int_equal(res.sigma_valid, 1);
        assert_true(isfinite(res.sigma_rotation_rad) && isfinite(res.sigma_translation));
    }
}

/* ------------------------------------------------------------- masking -- */

/* n stations, `bad` of them (random) corrupted: camera rotation vector +-0.17 rad and
   translation +-50 mm uniform per axis. Over the trials the RMS error of X (each trial's
   error over its noise level) must be within 1.5x of a solve on the clean stations alone. */
static void mask_trials(int n, int nbad, int trials)
{
    double qr = 0, qt = 0, cr = 0, ct = 0;
    int wrong_flags = 0, missed = 0;
    for (int k = 0; k < trials; k++) {
        mdq_setup setup = (mdq_setup)(k % 2);
        double X[8], Y[8], E[CAP][8], C[CAP][8], er, et, sr = draw_noise(), st = 100.0 * sr;
        int bad[CAP] = {0};
        mdq_refine_result res;
        make_cell(setup, n, 0.8 + 0.7 * urand(), sr, st, X, Y, E, C);
        for (int m = 0; m < nbad;) {
            int i = (int)(n * urand());
            if (bad[i]) continue;
            bad[i] = 1;
            corrupt_uniform(C[i], 0.17, 50.0);
            m++;
        }
        assert_int_equal(solve(setup, n, E, C, NULL, NULL, &res), MDQ_OK);
        for (int i = 0; i < n; i++) {
            wrong_flags += detail[i].outlier && !bad[i];
            missed += !detail[i].outlier && bad[i];
        }
        pose_error(X, res.X, &er, &et);
        qr += (er / sr) * (er / sr);
        qt += (et / st) * (et / st);
        assert_int_equal(solve(setup, n, E, C, bad, NULL, &res), MDQ_OK);   /* clean ones */
        pose_error(X, res.X, &er, &et);
        cr += (er / sr) * (er / sr);
        ct += (et / st) * (et / st);
    }
    double ratio_r = sqrt(qr / cr), ratio_t = sqrt(qt / ct);
    printf("# masking, %d trials of %d stations with %d corrupted: RMS error / clean-only "
           "error: rotation %.3f, translation %.3f; good stations flagged %d, corrupted kept "
           "%d\n", trials, n, nbad, ratio_r, ratio_t, wrong_flags, missed);
    assert_true(ratio_r <= 1.5);
    assert_true(ratio_t <= 1.5);
}

static void test_outliers_do_not_mask(void **s)
{
    (void)s;
    mask_trials(25, 5, 240);    /* 20 % corrupted, many stations */
    mask_trials(10, 2, 240);    /* few stations: one outlier drags every residual */
}

/* ------------------------------------------------ outlier_threshold = 0 -- */

/* Absolute-pose residual sums of squares over all n samples, written here from the model
   in mdq.h (D = predicted^-1 measured; r_rot = Log R_D, r_trans = t_D). */
static void sums(mdq_setup setup, int n, double E[][8], double C[][8], const double X[8],
                 const double Y[8], double *ssr, double *sst)
{
    *ssr = *sst = 0.0;
    for (int i = 0; i < n; i++) {
        double P[8], Pi[8], D[8], ang, t[3];
        camera_of(setup, X, Y, E[i], P);
        inv(P, Pi);
        mul(Pi, C[i], D);
        assert_int_equal(mdq_dq_rotation_angle(D, &ang), MDQ_OK);
        mdq_dq_translation(D, t);
        *ssr += ang * ang;
        *sst += t[0] * t[0] + t[1] * t[1] + t[2] * t[2];
    }
}

/* x <- x (Exp(phi), 0) for k < 3, x <- x (I, rho) for k >= 3: a step h along axis k. */
static void nudge(const double x[8], int k, double h, double out[8])
{
    double a[3] = {0, 0, 0}, z[3] = {0, 0, 0}, one[4] = {1, 0, 0, 0}, d[8];
    a[k % 3] = 1.0;
    if (k < 3) {
        pose(a, h, z, d);
    } else {
        a[k % 3] = h;
        assert_int_equal(mdq_dq_from_qt(one, a, d), MDQ_OK);
    }
    mul(x, d, out);
}

/* outlier_threshold = 0 keeps every sample and is the plain joint maximum likelihood over
   all of them: (X, Y) minimise the profile cost 3n/2 (log SS_rot + log SS_trans) (the
   variances at their ML values SS / 3n), checked against our own residuals by stepping
   X and Y along each of their 12 axes; no robust downweighting. On clean data it is the
   default solve's optimum (which flags nothing there). */
static void test_keep_every_sample_is_plain_ml(void **s)
{
    (void)s;
    enum { N = 25 };
    mdq_refine_options keep;
    mdq_refine_options_default(&keep);
    keep.outlier_threshold = 0.0;
    for (int k = 0; k < 40; k++) {
        mdq_setup setup = (mdq_setup)(k % 2);
        double X[8], Y[8], E[CAP][8], C[CAP][8], sr = draw_noise(), st = 100.0 * sr;
        mdq_refine_result res, dflt;
        make_cell(setup, N, 0.8 + 0.7 * urand(), sr, st, X, Y, E, C);
        if (k % 4 < 2) {                        /* clean: identical to the default solve */
            assert_int_equal(solve(setup, N, E, C, NULL, NULL, &dflt), MDQ_OK);
            assert_int_equal(dflt.n_outliers, 0);
            assert_int_equal(solve(setup, N, E, C, NULL, &keep, &res), MDQ_OK);
            double dr, dt;                      /* the same optimum (paths differ) */
            pose_error(res.X, dflt.X, &dr, &dt);
            assert_true(dr < 1e-3 * res.sigma_rotation_rad && dt < 1e-3 * res.sigma_translation);
            assert_true(fabs(res.sigma_translation / dflt.sigma_translation - 1.0) < 1e-3);
            assert_true(fabs(res.noise_translation / dflt.noise_translation - 1.0) < 1e-3);
        } else {                                /* 5 corrupted: the default rejects them */
            for (int i = 0; i < N; i += 5) corrupt_uniform(C[i], 0.17, 50.0);
            assert_int_equal(solve(setup, N, E, C, NULL, NULL, &dflt), MDQ_OK);
            assert_true(dflt.n_outliers >= 3);
            assert_int_equal(solve(setup, N, E, C, NULL, &keep, &res), MDQ_OK);
        }
        assert_int_equal(res.n_outliers, 0);
        assert_int_equal(res.n_inliers, N);
        for (int i = 0; i < N; i++) assert_int_equal(detail[i].outlier, 0);
        double ssr, sst;
        sums(setup, N, E, C, res.X, res.Y, &ssr, &sst);
        /* variances from all samples: the RMS fields and the noise estimates agree with
           our sums (unbiased noise: SS / (3n - h) with h in [0, 12], 5 % slack) */
        assert_true(fabs(res.rms_rotation_rad - sqrt(ssr / N)) < 1e-6 * res.rms_rotation_rad);
        assert_true(fabs(res.rms_translation - sqrt(sst / N)) < 1e-6 * res.rms_translation);
        double vr = res.noise_rotation_rad * res.noise_rotation_rad;
        double vt = res.noise_translation * res.noise_translation;
        assert_true(vr > 0.95 * ssr / (3 * N) && vr < 1.05 * ssr / (3 * N - 12));
        assert_true(vt > 0.95 * sst / (3 * N) && vt < 1.05 * sst / (3 * N - 12));
        assert_true(fabs(res.dof_rotation + res.dof_translation - (6 * N - 12)) < 1e-6);
        /* a minimum of the profile cost over all samples */
        double f0 = log(ssr) + log(sst);
        for (int a = 0; a < 12; a++)
            for (int sg = -1; sg <= 1; sg += 2) {
                double Xn[8], Yn[8], h = 0.5 * sqrt(res.cov_X[7 * (a % 6)]) * sg, s1, s2;
                memcpy(Xn, res.X, sizeof Xn);
                memcpy(Yn, res.Y, sizeof Yn);
                nudge(a < 6 ? res.X : res.Y, a % 6, h, a < 6 ? Xn : Yn);
                sums(setup, N, E, C, Xn, Yn, &s1, &s2);
                assert_true(log(s1) + log(s2) >= f0 - 1e-12);
            }
    }
}

/* ----------------------------------------------------------- half turns -- */

/* Robot rotations {I, Rx(pi), Ry(pi), Rz(pi)} R0 (the first n), each turned by `wobble`
   rad about a random axis; translations U[-400, 400] mm; camera noise sr rad, 100 sr mm. */
static void half_turns(mdq_setup setup, int n, double wobble, double sr, double X[8],
                       double Y[8], double E[][8], double C[][8])
{
    static const double ax[4][3] = {{1, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    double R0[8], z[3] = {0, 0, 0};
    rand_pose(M_PI, 300.0, X);
    rand_pose(M_PI, 300.0, Y);
    rand_pose(M_PI, 0.0, R0);
    for (int i = 0; i < n; i++) {
        double K[8], W[8], KW[8], T[8], a[3], t[3] = {400 * srand1(), 400 * srand1(), 400 * srand1()};
        double one[4] = {1, 0, 0, 0};
        pose(ax[i % 4], i % 4 ? M_PI : 0.0, z, K);
        rand_axis(a);
        pose(a, wobble * urand(), z, W);
        mul(K, W, KW);
        mul(KW, R0, T);
        double q[4];
        mdq_dq_rotation(T, q);
        assert_int_equal(mdq_dq_from_qt(q, t, E[i]), MDQ_OK);
        (void)one;
        camera_of(setup, X, Y, E[i], C[i]);
        if (sr > 0.0) add_noise(C[i], sr, 100.0 * sr);
    }
}

/* Half turns (test_halfturn.c) seen from the refinement: on half-turn sets the refined X
   is right, or the result says ambiguous (and then X or X_alternative is right). Gross =
   beyond 5 sigma and beyond 1 deg / 10 mm when sigma is valid; without sigma beyond
   1 deg / 10 mm on exact sets, 5 deg / 50 mm on noisy ones. */
static void test_half_turns(void **s)
{
    (void)s;
    int gross = 0, amb = 0, amb_wrong = 0, trials = 0;
    for (int k = 0; k < 400; k++) {
        mdq_setup setup = (mdq_setup)(k % 2);
        int n = 3 + (k / 2) % 2, exact = k % 8 < 2;
        double X[8], Y[8], E[CAP][8], C[CAP][8], er, et;
        double wobble = exact ? 0.0 : 0.02 + 0.08 * urand(), sr = exact ? 0.0 : 0.01;
        mdq_refine_result res;
        half_turns(setup, n, wobble, sr, X, Y, E, C);
        mdq_status st = solve(setup, n, E, C, NULL, NULL, &res);
        if (st != MDQ_OK) continue;          /* refused (e.g. sign ambiguous): not wrong */
        trials++;
        pose_error(X, res.X, &er, &et);
        double lr = exact ? 1.0 * M_PI / 180 : 5.0 * M_PI / 180, lt = exact ? 10.0 : 50.0;
        int bad = res.sigma_valid ? (er > 5 * res.sigma_rotation_rad && er > M_PI / 180) ||
                                        (et > 5 * res.sigma_translation && et > 10.0)
                                  : er > lr || et > lt;
        if (res.ambiguous) {
            double ea, eb;
            amb++;
            pose_error(X, res.X_alternative, &ea, &eb);
            amb_wrong += bad && (ea > lr || eb > lt);
        } else {
            gross += bad;
        }
    }
    printf("# half turns: %d solved, %d gross errors not flagged, %d ambiguous (%d with "
           "neither X right)\n", trials, gross, amb, amb_wrong);
    assert_true(trials >= 300);
    assert_int_equal(gross, 0);
    assert_int_equal(amb_wrong, 0);
}

/* When the closed form's sign choice is ambiguous (MDQ_HE_AMBIGUOUS_RATIO) the refinement
   also starts from the runner-up: X is the fit of lower cost, X_alternative the other;
   ambiguous = 1 iff they are distinct and the other is not clearly worse (cost gap under
   MDQ_REFINE_AMBIGUOUS_DCOST with valid error bars). Very noisy half-turn sets (the
   closed form cannot tell the signs apart) exercise it; the costs are our own sums. */
static void test_ambiguous_runner_up(void **s)
{
    (void)s;
    int runner_up = 0, amb = 0;
    for (int k = 0; k < 600; k++) {
        mdq_setup setup = (mdq_setup)(k % 2);
        int n = 3 + (k / 2) % 2;
        double X[8], Y[8], E[CAP][8], C[CAP][8], z[8] = {0};
        mdq_refine_result res;
        half_turns(setup, n, 0.0, 0.05 + 0.05 * urand(), X, Y, E, C);
        if (solve(setup, n, E, C, NULL, NULL, &res) != MDQ_OK) continue;
        if (memcmp(res.X_alternative, z, sizeof z) == 0) {   /* no runner-up refined */
            assert_int_equal(res.ambiguous, 0);
            continue;
        }
        runner_up++;
        amb += res.ambiguous;
        assert_int_equal(mdq_dq_check_unit(res.X_alternative), MDQ_OK);
        double er, et;
        pose_error(res.X, res.X_alternative, &er, &et);
        double sc = 0.0, tc[3];
        for (int i = 0; i < n; i++) {
            mdq_dq_translation(C[i], tc);
            sc += (tc[0] * tc[0] + tc[1] * tc[1] + tc[2] * tc[2]) / n;
        }
        int distinct = er > MDQ_REFINE_DISTINCT_ROT || et > MDQ_REFINE_DISTINCT_REL * sqrt(sc);
        assert_true(res.alternative_cost_gap >= 0.0);   /* the lower cost is kept */
        assert_int_equal(res.ambiguous, distinct && (!res.sigma_valid ||
                                        res.alternative_cost_gap < MDQ_REFINE_AMBIGUOUS_DCOST));
        if (res.n_outliers) continue;           /* our sums below are over every sample */
        double vr = res.noise_rotation_rad * res.noise_rotation_rad;
        double vt = res.noise_translation * res.noise_translation, r1, t1, r2, t2;
        sums(setup, n, E, C, res.X, res.Y, &r1, &t1);
        sums(setup, n, E, C, res.X_alternative, res.Y_alternative, &r2, &t2);
        double gap = (r2 - r1) / vr + (t2 - t1) / vt;
        gap = fmax(gap, 0.0);                   /* 0: the costings disagree (mdq.h) */
        assert_true(fabs(gap - res.alternative_cost_gap) < 1e-6 * (1.0 + fabs(gap)) + 1e-3);
    }
    printf("# runner-up refined in %d trials, %d reported ambiguous\n", runner_up, amb);
    assert_true(runner_up >= 1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sigma_table),
        cmocka_unit_test(test_three_stations_no_sigma),
        cmocka_unit_test(test_outliers_do_not_mask),
        cmocka_unit_test(test_keep_every_sample_is_plain_ml),
        cmocka_unit_test(test_half_turns),
        cmocka_unit_test(test_ambiguous_runner_up),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
