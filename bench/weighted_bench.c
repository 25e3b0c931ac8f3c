/*
 * weighted_bench - weighted vs unweighted refinement on synthetic
 * mixed-distance stations, and the CSV generator of tests/test_calibrate_weighted.sh.
 *
 * Model (the same as tests/test_refine_weighted.c): boards at 0.4-2.0 m (uniform) within
 * 25 deg of the optical axis, facing the camera tilted 0-60 deg, any rotation about their
 * normal; camera-frame covariance per station, s = distance / 1 m: lateral translation
 * 0.05 s^2 mm, along the ray 0.5 s^2 mm, rotation about lateral axes 1e-3 s^2 rad, about the
 * ray 2e-4 s^2 rad, rotation about a lateral axis a correlated (0.6) with translation along
 * ray x a. The noise is DRAWN from that covariance (R = Exp(dtheta) R_hat, t = t_hat + dt,
 * camera frame: the cov_00..cov_55 contract). X, Y: random rotations, translations
 * U[-300, 300] mm per axis; robot poses from the chain.
 *
 * usage: weighted_bench [--trials T] [--out FILE.md]       the sweep (Markdown section)
 *        weighted_bench --csv FILE [--n N] [--seed S] [--setup eye-to-hand|eye-in-hand]
 *                       [--units m] [--no-cov] [--empty-cov K] [--bad-cov nan|notpd]
 *                       [--cov-factor F] [--robot-csv FILE]  test input
 *   --csv writes a pairs CSV (robot_x..qz, cam_x..qz, cov_00..cov_55, stamp_us) with the
 *   true X as a comment "# X qw qx qy qz x y z (mm)"; --units m writes translations in m
 *   (and the covariance's translation block in m); --empty-cov K leaves the cov fields of
 *   the first K rows empty; --bad-cov breaks row 2's covariance; --cov-factor F writes every
 *   covariance times F (the noise still drawn from the true one); --robot-csv FILE writes the
 *   robot poses there instead (stamp_us, robot_*: --csv then holds the camera stream only,
 *   for mdq-calibrate --robot/--camera; each station's robot pose is written 10 ms before
 *   and after its camera row, the arm at rest).
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "mdq.h"
#include "cov_noise.h" /* tests/: the noise the test draws too */

#define PI 3.14159265358979323846

static uint64_t rng = 0x243F6A8885A308D3ull;
static double urand(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (double)(rng >> 11) / 9007199254740992.0;
}
static double gauss(void)
{
    double u = urand() + 1e-300, v = urand();
    return sqrt(-2.0 * log(u)) * cos(2.0 * PI * v);
}

static void pose(const double axis[3], double angle, const double t[3], double x[8])
{
    double q[4];
    mdq_q_from_axis_angle(axis, angle, q);
    mdq_dq_from_qt(q, t, x);
}

static void rand_unit(double a[3])
{
    double n;
    do {
        for (int k = 0; k < 3; k++) a[k] = 2.0 * urand() - 1.0;
        n = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    } while (n < 0.1 || n > 1.0);
    for (int k = 0; k < 3; k++) a[k] /= n;
}

static void rand_pose(double max_angle, double max_t, double x[8])
{
    double a[3], t[3];
    for (int k = 0; k < 3; k++) t[k] = max_t * (2.0 * urand() - 1.0);
    rand_unit(a);
    pose(a, max_angle * urand(), t, x);
}

static void lateral(double a[3]) /* random unit vector in the x-y plane */
{
    double ph = 2.0 * PI * urand();
    a[0] = cos(ph); a[1] = sin(ph); a[2] = 0.0;
}

static double g_pow = 2.0; /* the covariance's sigmas grow with distance^g_pow */
/* the robot's own per-station error (mdq-sim's model: reported T_robot_ee = true * err, a
   rotation of N(0, deg) about a random axis, N(0, mm) per translation axis); 0: none (no
   random numbers drawn, so the cells are those without it) */
static double g_robot_mm = 0.0, g_robot_deg = 0.0;

static void station_cov(const double t[3], double S[36])
{
    double d = sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]), s2 = pow(d / 1000.0, g_pow);
    double u[3] = {t[0] / d, t[1] / d, t[2] / d};
    double sl = 0.05 * s2, sd = 0.5 * s2, rl = 1e-3 * s2, rz = 2e-4 * s2, rho = 0.6;
    double U[9] = {0, -u[2], u[1], u[2], 0, -u[0], -u[1], u[0], 0};
    memset(S, 0, 36 * sizeof *S);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            double uu = u[i] * u[j], id = i == j ? 1.0 : 0.0;
            S[6 * i + j] = rl * rl * id + (rz * rz - rl * rl) * uu;
            S[6 * (i + 3) + j + 3] = sl * sl * id + (sd * sd - sl * sl) * uu;
            S[6 * i + j + 3] = S[6 * (j + 3) + i] = rho * rl * sl * U[3 * j + i];
        }
}

static void sample_noise(const double S[36], double C[8])
{
    double z[6];
    for (int i = 0; i < 6; i++) z[i] = gauss();
    if (cov_noise_apply(S, z, C) != 0) {
        fprintf(stderr, "mdq-weighted-bench: a station covariance is not positive definite\n");
        exit(1);
    }
}

static void make_cell(mdq_setup setup, int n, double X[8], double Y[8], double E[][8],
                      double C[][8], double S[][36])
{
    double ex[3] = {1, 0, 0}, ez[3] = {0, 0, 1}, zt[3] = {0, 0, 0}, xi[8], yi[8];
    rand_pose(PI, 300.0, X);
    rand_pose(PI, 300.0, Y);
    mdq_dq_inv(X, xi);
    mdq_dq_inv(Y, yi);
    for (int i = 0; i < n; i++) {
        double a[3], t[3], tilt[8], flip[8], spin[8], m[8], Ct[8], q[4], ci[8];
        double d = 400.0 + 1600.0 * urand(), phi = 25.0 * PI / 180.0 * urand();
        lateral(a);
        t[0] = d * sin(phi) * a[1]; t[1] = -d * sin(phi) * a[0]; t[2] = d * cos(phi);
        lateral(a);
        pose(a, 60.0 * PI / 180.0 * urand(), zt, tilt);
        pose(ex, PI, zt, flip);
        pose(ez, 2.0 * PI * urand(), zt, spin);
        mdq_dq_mul(tilt, flip, m);
        mdq_dq_mul(m, spin, Ct);
        mdq_dq_rotation(Ct, q);
        mdq_dq_from_qt(q, t, C[i]);
        if (setup == MDQ_EYE_TO_HAND) {         /* E Y = X C */
            mdq_dq_mul(X, C[i], m);
            mdq_dq_mul(m, yi, E[i]);
        } else {                                /* E X C = Y */
            mdq_dq_inv(C[i], ci);
            mdq_dq_mul(Y, ci, m);
            mdq_dq_mul(m, xi, E[i]);
        }
        station_cov(t, S[i]);
        sample_noise(S[i], C[i]);
        if (g_robot_mm > 0.0 || g_robot_deg > 0.0) {
            double ax[3], tr[3] = {g_robot_mm * gauss(), g_robot_mm * gauss(), g_robot_mm * gauss()};
            double err[8];
            rand_unit(ax);
            pose(ax, gauss() * g_robot_deg * PI / 180.0, tr, err);
            mdq_dq_mul(E[i], err, m);
            memcpy(E[i], m, sizeof m);
        }
    }
}

static void upper(const double S[36], double c[21])
{
    for (int i = 0, k = 0; i < 6; i++)
        for (int j = i; j < 6; j++) c[k++] = S[6 * i + j];
}

static void pose_error(const double a[8], const double b[8], double *rot, double *trans)
{
    double ai[8], d[8], ta[3], tb[3];
    mdq_dq_inv(a, ai);
    mdq_dq_mul(ai, b, d);
    mdq_dq_rotation_angle(d, rot);
    mdq_dq_translation(a, ta);
    mdq_dq_translation(b, tb);
    *trans = sqrt((ta[0] - tb[0]) * (ta[0] - tb[0]) + (ta[1] - tb[1]) * (ta[1] - tb[1]) +
                  (ta[2] - tb[2]) * (ta[2] - tb[2]));
}

enum { NMAX = 64 };
static mdq_refine_sample store[NMAX];
static mdq_refine_detail det[NMAX];

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* weighted: 1 every station with its covariance, 0 none, 2 every other one (mixed, the
   stations without one at odd indices; the stations are in random order). */
static int fill(mdq_refine_buffer *b, mdq_setup setup, int n, double E[][8], double C[][8],
                double S[][36], int weighted)
{
    mdq_refine_init(b, setup, store, NMAX);
    for (int i = 0; i < n; i++) {
        double c[21];
        upper(S[i], c);
        int with = weighted == 1 || (weighted == 2 && i % 2 == 0);
        if (mdq_refine_add_cov(b, E[i], C[i], with ? c : NULL) != MDQ_OK) return -1;
    }
    return 0;
}

static int solve_opt(mdq_setup setup, int n, double E[][8], double C[][8], double S[][36],
                     int weighted, const mdq_refine_options *o, mdq_refine_result *res,
                     double *secs)
{
    mdq_refine_buffer b;
    if (fill(&b, setup, n, E, C, S, weighted)) return -1;
    double t0 = now_s();
    mdq_status s = mdq_refine_solve(&b, o, res, det);
    *secs += now_s() - t0;
    return s == MDQ_OK ? 0 : -1;
}

static int solve(mdq_setup setup, int n, double E[][8], double C[][8], double S[][36],
                 int weighted, mdq_refine_result *res, double *secs)
{
    return solve_opt(setup, n, E, C, S, weighted, NULL, res, secs);
}

/* Robot noise (docs/lib/refine.md "Robot noise"): camera covariances plus a robot's per-station error;
   the last row states the covariances 4x too small (in variance). Returns 1 when the goals
   hold (err/sigma 0.7-1.4, error <= unweighted, flagged <= 2 %; 4x too small: flagged >= 90 %
   or err/sigma 0.7-1.4), 0 when not, -1 on a failed solve. */
static int robot_rows(FILE *out, int trials)
{
    static double E[NMAX][8], C[NMAX][8], S[NMAX][36];
    const int ns[] = {8, 12, 20, 30};
    int ok = 1;
    g_pow = 2.0;
    for (int run = 0; run < 3; run++) {
        mdq_setup setup = run == 1 ? MDQ_EYE_IN_HAND : MDQ_EYE_TO_HAND;
        double stated = run == 2 ? 0.25 : 1.0;
        fprintf(out, "### %s, sigmas ~ distance^2, robot error 0.02 mm / 0.002 deg%s\n\n"
                "| N | unweighted rot (deg) | unweighted trans (mm) | weighted rot (deg) | "
                "weighted trans (mm) | ratio rot | ratio trans | err/sigma rot | err/sigma trans "
                "| cov_scale | cov_scale_model | robot_noise rot (deg) | robot_noise trans (mm) | "
                "v > 0 | cov_factor (mean) | k > 1 | flagged | solve (ms) weighted |\n"
                "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
                run == 1 ? "eye-in-hand" : "eye-to-hand",
                run == 2 ? ", covariances stated 4x too small" : "");
        for (size_t k = 0; k < sizeof ns / sizeof ns[0]; k++) {
            int n = ns[k], nv = 0, withv = 0, withk = 0, flagged = 0;
            double ew[2] = {0, 0}, eu[2] = {0, 0}, q[2] = {0, 0}, sc = 0.0, sm = 0.0, tw = 0.0;
            double tu = 0.0, rn[2] = {0, 0}, kf = 0.0;
            for (int t = 0; t < trials; t++) {
                double X[8], Y[8], er, et, ur, ut;
                mdq_refine_result rw, ru;
                g_robot_mm = 0.02;
                g_robot_deg = 0.002;
                make_cell(setup, n, X, Y, E, C, S);
                g_robot_mm = g_robot_deg = 0.0;
                for (int i = 0; i < n; i++)
                    for (int j = 0; j < 36; j++) S[i][j] *= stated;
                if (solve(setup, n, E, C, S, 1, &rw, &tw) || solve(setup, n, E, C, S, 0, &ru, &tu))
                    return -1;
                pose_error(X, rw.X, &er, &et);
                pose_error(X, ru.X, &ur, &ut);
                ew[0] += er * er; ew[1] += et * et;
                eu[0] += ur * ur; eu[1] += ut * ut;
                withv += rw.robot_noise_rotation_rad > 0.0 || rw.robot_noise_translation > 0.0;
                rn[0] += rw.robot_noise_rotation_rad;
                rn[1] += rw.robot_noise_translation;
                kf += rw.cov_factor;
                withk += rw.cov_factor > 1.0;
                /* drivers/result/judge.c's rule: the model's chi-square per dof beyond 4 of its
                   sd above 1, or cov_trend */
                flagged += rw.cov_trend > MDQ_REFINE_COV_TREND_MAX ||
                           rw.cov_scale_model - 1.0 > 4.0 * sqrt(2.0 / (6.0 * rw.n_inliers - 12.0));
                if (rw.sigma_valid) {
                    q[0] += er * er / (rw.sigma_rotation_rad * rw.sigma_rotation_rad);
                    q[1] += et * et / (rw.sigma_translation * rw.sigma_translation);
                    sc += rw.cov_scale;
                    sm += rw.cov_scale_model;
                    nv++;
                }
            }
            double a = sqrt(ew[0] / trials), b = sqrt(ew[1] / trials);
            double c = sqrt(eu[0] / trials), d = sqrt(eu[1] / trials);
            double qr = nv ? sqrt(q[0] / nv) : NAN, qt = nv ? sqrt(q[1] / nv) : NAN;
            double fl = (double)flagged / trials;
            fprintf(out, "| %d | %.4f | %.3f | %.4f | %.3f | %.2f | %.2f | %.2f | %.2f | %.2f | "
                    "%.2f | %.5f | %.4f | %.0f%% | %.2f | %.0f%% | %.0f%% | %.3f |\n", n,
                    c * 180.0 / PI, d, a * 180.0 / PI, b, a / c, b / d, qr, qt,
                    nv ? sc / nv : NAN, nv ? sm / nv : NAN, rn[0] / trials * 180.0 / PI,
                    rn[1] / trials, 100.0 * withv / trials, kf / trials,
                    100.0 * withk / trials, 100.0 * fl, 1e3 * tw / trials);
            int cal = qr >= 0.7 && qr <= 1.4 && qt >= 0.7 && qt <= 1.4;
            ok &= cal && a <= c && b <= d && fl <= 0.02;
        }
        fputc('\n', out);
    }
    return ok;
}

/* Mixed buffers: every other station with its covariance (docs/lib/refine.md, Mixed buffers) against
   the unweighted solve and the all-weighted one, same cells. */
static int mixed_rows(FILE *out, int trials)
{
    static double E[NMAX][8], C[NMAX][8], S[NMAX][36];
    const int ns[] = {8, 12, 20, 30};
    int ok = 1;
    g_pow = 2.0;
    for (int su = 0; su < 2; su++) {
        mdq_setup setup = su ? MDQ_EYE_IN_HAND : MDQ_EYE_TO_HAND;
        fprintf(out, "### %s, sigmas ~ distance^2, every other station with a covariance\n\n"
                "| N | unweighted rot (deg) | unweighted trans (mm) | mixed rot (deg) | mixed "
                "trans (mm) | all weighted rot (deg) | all weighted trans (mm) | ratio rot | "
                "ratio trans | err/sigma rot | err/sigma trans | cov_scale | solve (ms) mixed |\n"
                "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
                su ? "eye-in-hand" : "eye-to-hand");
        for (size_t k = 0; k < sizeof ns / sizeof ns[0]; k++) {
            int n = ns[k], nv = 0;
            double em[2] = {0, 0}, eu[2] = {0, 0}, ew[2] = {0, 0}, q[2] = {0, 0}, sc = 0.0;
            double tm = 0.0, tx = 0.0;
            for (int t = 0; t < trials; t++) {
                double X[8], Y[8], er, et, ur, ut, wr, wt;
                mdq_refine_result rm, ru, rw;
                make_cell(setup, n, X, Y, E, C, S);
                if (solve(setup, n, E, C, S, 2, &rm, &tm) || solve(setup, n, E, C, S, 0, &ru, &tx) ||
                    solve(setup, n, E, C, S, 1, &rw, &tx)) {
                    fprintf(stderr, "weighted_bench: a mixed solve failed (N = %d)\n", n);
                    return -1;
                }
                pose_error(X, rm.X, &er, &et);
                pose_error(X, ru.X, &ur, &ut);
                pose_error(X, rw.X, &wr, &wt);
                em[0] += er * er; em[1] += et * et;
                eu[0] += ur * ur; eu[1] += ut * ut;
                ew[0] += wr * wr; ew[1] += wt * wt;
                if (rm.sigma_valid) {
                    q[0] += er * er / (rm.sigma_rotation_rad * rm.sigma_rotation_rad);
                    q[1] += et * et / (rm.sigma_translation * rm.sigma_translation);
                    sc += rm.cov_scale;
                    nv++;
                }
            }
            double a = sqrt(em[0] / trials), b = sqrt(em[1] / trials);
            double c = sqrt(eu[0] / trials), d = sqrt(eu[1] / trials);
            double qr = nv ? sqrt(q[0] / nv) : NAN, qt = nv ? sqrt(q[1] / nv) : NAN;
            fprintf(out, "| %d | %.4f | %.3f | %.4f | %.3f | %.4f | %.3f | %.2f | %.2f | %.2f | "
                    "%.2f | %.2f | %.3f |\n", n, c * 180.0 / PI, d, a * 180.0 / PI, b,
                    sqrt(ew[0] / trials) * 180.0 / PI, sqrt(ew[1] / trials), a / c, b / d, qr,
                    qt, nv ? sc / nv : NAN, 1e3 * tm / trials);
            ok &= qr >= 0.7 && qr <= 1.4 && qt >= 0.7 && qt <= 1.4 && a < c && b < d;
        }
        fputc('\n', out);
    }
    return ok;
}

/* The incremental path with covariances (mdq_refine_inc_*) against mdq_refine_solve on the
   same samples: P Gauss-Newton passes (mdq_refine_inc_add_stored, each from the last
   solution, ungated, the first from the closed-form X and the plain fit's Y) vs the
   plain fit (outlier_threshold 0, what an ungated inc computes). */
static int inc_rows(FILE *out, int trials)
{
    static double E[NMAX][8], C[NMAX][8], S[NMAX][36];
    const int ns[] = {20, 64};
    const char *kind[] = {"", "all with a covariance", "every other with a covariance"};
    mdq_refine_options o;
    mdq_refine_options_default(&o);
    o.outlier_threshold = 0.0;
    g_pow = 2.0;
    fprintf(out, "### Incremental path with covariances vs the full solve (eye-to-hand, "
            "sigmas ~ distance^2)\n\n"
            "| samples | N | passes | max |X_inc - X_full| / sigma | RMS of it | max "
            "|sigma_inc / sigma_full - 1| | max |cov_scale_inc / cov_scale_model_full - 1| | add "
            "(us / sample) | inc solve (us) | full solve (ms) |\n"
            "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for (int w = 1; w <= 2; w++)
        for (size_t k = 0; k < sizeof ns / sizeof ns[0]; k++)
            for (int passes = 1; passes <= 3; passes += 2) {
                int n = ns[k];
                double dmax = 0.0, d2 = 0.0, smax = 0.0, cmax = 0.0, ta = 0.0, ts = 0.0;
                double tf = 0.0;
                for (int t = 0; t < trials; t++) {
                    double X[8], Y[8], x[8], y[8], er, et;
                    mdq_refine_result rf, ri;
                    mdq_refine_buffer b;
                    mdq_refine_inc inc;
                    make_cell(MDQ_EYE_TO_HAND, n, X, Y, E, C, S);
                    if (solve_opt(MDQ_EYE_TO_HAND, n, E, C, S, w, &o, &rf, &tf) ||
                        fill(&b, MDQ_EYE_TO_HAND, n, E, C, S, w))
                        return -1;
                    memcpy(x, rf.X_closed_form, sizeof x);
                    memcpy(y, rf.Y, sizeof y);  /* Y: the closed form has none; the fit's */
                    for (int p = 0; p < passes; p++) {
                        double t0 = now_s();
                        if (mdq_refine_inc_init(&inc, MDQ_EYE_TO_HAND, x, y, 1e-3, 1.0, 0.0))
                            return -1;
                        /* the full fit's common variances, fixed (docs/lib/refine.md, Robot noise) */
                        inc.robot_var_rotation = rf.robot_noise_rotation_rad * rf.robot_noise_rotation_rad;
                        inc.robot_var_translation = rf.robot_noise_translation * rf.robot_noise_translation;
                        if (mdq_refine_inc_add_stored(&inc, &b, 0, n, NULL)) return -1;
                        double t1 = now_s();
                        if (mdq_refine_inc_solve(&inc, &ri) != MDQ_OK) return -1;
                        ta += t1 - t0;
                        ts += now_s() - t1;
                        memcpy(x, ri.X, sizeof x);
                        memcpy(y, ri.Y, sizeof y);
                    }
                    pose_error(rf.X, ri.X, &er, &et);
                    double z = fmax(er / rf.sigma_rotation_rad, et / rf.sigma_translation);
                    dmax = fmax(dmax, z);
                    d2 += z * z;
                    smax = fmax(smax, fmax(fabs(ri.sigma_rotation_rad / rf.sigma_rotation_rad - 1),
                                           fabs(ri.sigma_translation / rf.sigma_translation - 1)));
                    /* inc's cov_scale is with the common term: the full fit's model scale */
                    cmax = fmax(cmax, fabs(ri.cov_scale / rf.cov_scale_model - 1.0));
                }
                fprintf(out, "| %s | %d | %d | %.2g | %.2g | %.2g | %.2g | %.2f | %.1f | %.3f |\n",
                        kind[w], n, passes, dmax, sqrt(d2 / trials), smax, cmax,
                        1e6 * ta / ((double)trials * passes * n), 1e6 * ts / ((double)trials * passes),
                        1e3 * tf / trials);
            }
    fputc('\n', out);
    return 0;
}

static int sweep(int trials, FILE *out)
{
    char stamp[32] = "?", load[64] = "?";
    time_t now = time(NULL);
    strftime(stamp, sizeof stamp, "%Y-%m-%d %H:%M", gmtime(&now));
    FILE *la = fopen("/proc/loadavg", "r");
    if (la) {
        if (fscanf(la, "%63[^\n]", load) != 1) strcpy(load, "?");
        fclose(la);
        char *sp = load;       /* the first three fields */
        for (int k = 0; k < 3 && sp; k++) sp = strchr(sp + 1, ' ');
        if (sp) *sp = 0;
    }
    long ncpu = sysconf(_SC_NPROCESSORS_ONLN);
    static double E[NMAX][8], C[NMAX][8], S[NMAX][36];
    const int ns[] = {8, 12, 20, 30};
    fprintf(out, "\n## Weighted refinement: per-sample covariances, mixed distances\n\n"
            "Run: %s UTC, %ld CPUs, load average %s.\n\n", stamp, ncpu, load);
    fprintf(out,
            "Synthetic (bench/weighted_bench.c, `make bench`): boards at 0.4-2.0 m, tilts "
            "0-60 deg; each station's camera covariance grows with distance^2 (lateral "
            "translation 0.05 s^2 mm, depth 0.5 s^2 mm, rotation 1e-3 s^2 rad about lateral "
            "axes and 2e-4 s^2 rad about the viewing ray, rotation-translation correlated 0.6; "
            "s = distance in m), and the noise is drawn from it. `unweighted` = "
            "`mdq_refine_solve` on `mdq_refine_add` samples (today's estimated common "
            "variances), `weighted` = the same samples through `mdq_refine_add_cov`. RMS over "
            "%d cells per row; err/sigma = RMS(|err| / sigma) of the weighted fit "
            "(goal 0.7-1.4); ratio = weighted / unweighted RMS error (goal <= 0.6). The goal "
            "on rendered images needs mdq-detect's covariances (its `cov_*` columns). "
            "A second pair of "
            "tables grows the same sigmas with distance^1 instead (a 5x spread of sigma "
            "over the set instead of 25x): the gain then comes mostly from the anisotropy.\n\n",
            trials);
    int ok = 1;
    for (int run = 0; run < 4; run++) {
        int su = run % 2;
        mdq_setup setup = su ? MDQ_EYE_IN_HAND : MDQ_EYE_TO_HAND;
        g_pow = run < 2 ? 2.0 : 1.0;
        fprintf(out, "### %s, sigmas ~ distance^%d%s\n\n| N | unweighted rot (deg) | unweighted trans (mm) | weighted rot "
                "(deg) | weighted trans (mm) | ratio rot | ratio trans | err/sigma rot | "
                "err/sigma trans | cov_scale | solve (ms) weighted / unweighted |\n"
                "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
                su ? "eye-in-hand" : "eye-to-hand", run < 2 ? 2 : 1, run < 2 ? " (goals)" : "");
        for (size_t k = 0; k < sizeof ns / sizeof ns[0]; k++) {
            int n = ns[k], nv = 0;
            double ew[2] = {0, 0}, eu[2] = {0, 0}, q[2] = {0, 0}, sc = 0.0, tw = 0.0, tu = 0.0;
            for (int t = 0; t < trials; t++) {
                double X[8], Y[8], er, et, ur, ut;
                mdq_refine_result rw, ru;
                make_cell(setup, n, X, Y, E, C, S);
                if (solve(setup, n, E, C, S, 1, &rw, &tw) || solve(setup, n, E, C, S, 0, &ru, &tu)) {
                    fprintf(stderr, "weighted_bench: a solve failed (N = %d)\n", n);
                    return 1;
                }
                pose_error(X, rw.X, &er, &et);
                pose_error(X, ru.X, &ur, &ut);
                ew[0] += er * er; ew[1] += et * et;
                eu[0] += ur * ur; eu[1] += ut * ut;
                if (rw.sigma_valid) {
                    q[0] += er * er / (rw.sigma_rotation_rad * rw.sigma_rotation_rad);
                    q[1] += et * et / (rw.sigma_translation * rw.sigma_translation);
                    sc += rw.cov_scale;
                    nv++;
                }
            }
            double a = sqrt(ew[0] / trials), b = sqrt(ew[1] / trials);
            double c = sqrt(eu[0] / trials), d = sqrt(eu[1] / trials);
            double qr = nv ? sqrt(q[0] / nv) : NAN, qt = nv ? sqrt(q[1] / nv) : NAN;
            fprintf(out, "| %d | %.4f | %.3f | %.4f | %.3f | %.2f | %.2f | %.2f | %.2f | %.2f | "
                    "%.3f / %.3f |\n", n, c * 180.0 / PI, d, a * 180.0 / PI, b, a / c, b / d, qr,
                    qt, nv ? sc / nv : NAN, 1e3 * tw / trials, 1e3 * tu / trials);
            if (run < 2) ok &= a <= 0.6 * c && b <= 0.6 * d && qr >= 0.7 && qr <= 1.4 && qt >= 0.7 &&
                  qt <= 1.4;
        }
        fputc('\n', out);
    }
    fprintf(out, "Goals (ratio <= 0.6, err/sigma 0.7-1.4 in every row of the distance^2 "
            "tables): **%s**\n\n", ok ? "met" : "NOT met");
    fprintf(out, "Robot noise (docs/lib/refine.md, \"Robot noise\"): the same cells plus a robot's own "
            "per-station error (reported T_robot_ee = true * err, 0.02 mm per axis, 0.002 deg "
            "about a random axis: mdq-sim's default), which the camera covariances do not hold; "
            "the fit estimates the common per-axis variances (robot_noise_*: their sqrt, mean "
            "over the cells) and the common factor k on the stated covariances (cov_factor, "
            ">= 1). cov_scale = chi-square per dof of the stated covariances alone, "
            "cov_scale_model with the common terms; v > 0 = cells with a common variance, "
            "k > 1 = cells with a factor; flagged = cells the judge calls weak for the "
            "covariances (cov_scale_model beyond 4 sqrt(2 / dof) above 1, or cov_trend > %.0f). "
            "Goals: err/sigma 0.7-1.4, error <= unweighted, flagged <= 2 %%, in every table, "
            "also with the covariances stated 4x too small (k takes it; before k that table "
            "was flagged in 94-96 %% of the cells).\n\n",
            MDQ_REFINE_COV_TREND_MAX);
    int rk = robot_rows(out, trials);
    if (rk < 0) {
        fprintf(stderr, "weighted_bench: a solve failed (robot rows)\n");
        return 1;
    }
    fprintf(out, "Robot noise goals: **%s**\n\n", rk ? "met" : "NOT met");
    fprintf(out, "Mixed buffers (docs/lib/refine.md, \"Mixed buffers\"): the same cells with a "
            "covariance on every other station only; the stations without one are weighted "
            "by per-axis variances estimated from their own residuals (>= %d of them), the "
            "others by their covariances. ratio = mixed / unweighted RMS error; err/sigma and "
            "cov_scale of the mixed fit (cov_scale over the covariance stations).\n\n",
            MDQ_REFINE_MIXED_MIN_OWN);
    int mk = mixed_rows(out, trials);
    if (mk < 0) return 1;
    fprintf(out, "Mixed: err/sigma 0.7-1.4 and error below the unweighted one in every row: "
            "**%s**\n\n", mk ? "met" : "NOT met");
    fprintf(out, "Incremental (mdq_refine_inc_*, covariance samples in separate whitened "
            "sums): each pass is mdq_refine_inc_init at the last solution + "
            "mdq_refine_inc_add_stored over the stations + mdq_refine_inc_solve, the first "
            "from the closed-form X (and the fit's Y), ungated; compared with the plain full "
            "fit (mdq_refine_solve, outlier_threshold 0, the same samples). The mixed rows' "
            "difference is the rule's variance step (inc: the fixed point v = ss / (3 n_u - "
            "h); full: ML rounds), not the linearisation. inc's robot_var_* = the full fit's "
            "robot_noise_*^2 (lib/mdq.h: fixed per pass). %d cells per row.\n\n", trials / 3);
    if (inc_rows(out, trials / 3) < 0) {
        fprintf(stderr, "weighted_bench: an incremental solve failed\n");
        return 1;
    }
    return 0;
}

static int write_csv(const char *path, const char *robot_path, int n, mdq_setup setup,
                     double k, int no_cov, int empty_cov, const char *bad, double factor)
{
    static double E[NMAX][8], C[NMAX][8], S[NMAX][36];
    double X[8], Y[8], q[4], t[3];
    make_cell(setup, n, X, Y, E, C, S);
    FILE *f = fopen(path, "w"), *fr = robot_path ? fopen(robot_path, "w") : NULL;
    if (!f || (robot_path && !fr)) {
        fprintf(stderr, "weighted_bench: cannot write %s\n", path);
        return 1;
    }
    mdq_dq_rotation(X, q);
    mdq_dq_translation(X, t);
    fprintf(f, "# X %.12g %.12g %.12g %.12g %.12g %.12g %.12g\n", q[0], q[1], q[2], q[3], t[0],
            t[1], t[2]);
    if (fr) fputs("stamp_us,robot_x,robot_y,robot_z,robot_qw,robot_qx,robot_qy,robot_qz\n", fr);
    else fputs("robot_x,robot_y,robot_z,robot_qw,robot_qx,robot_qy,robot_qz,", f);
    fputs("stamp_us,cam_x,cam_y,cam_z,cam_qw,cam_qx,cam_qy,cam_qz", f);
    for (int i = 0; i < 6 && !no_cov; i++)
        for (int j = i; j < 6; j++) fprintf(f, ",cov_%d%d", i, j);
    fputc('\n', f);
    for (int r = 0; r < n; r++) {
        long long st = 1000000LL + 2000000LL * r;
        mdq_dq_rotation(E[r], q);
        mdq_dq_translation(E[r], t);
        if (fr)
            for (int h = -1; h <= 1; h += 2)
                fprintf(fr, "%lld,%.9f,%.9f,%.9f,%.12f,%.12f,%.12f,%.12f\n", st + 10000LL * h,
                        t[0] * k, t[1] * k, t[2] * k, q[0], q[1], q[2], q[3]);
        else
            fprintf(f, "%.9f,%.9f,%.9f,%.12f,%.12f,%.12f,%.12f,", t[0] * k, t[1] * k, t[2] * k,
                    q[0], q[1], q[2], q[3]);
        mdq_dq_rotation(C[r], q);
        mdq_dq_translation(C[r], t);
        fprintf(f, "%lld,%.9f,%.9f,%.9f,%.12f,%.12f,%.12f,%.12f", st, t[0] * k, t[1] * k,
                t[2] * k, q[0], q[1], q[2], q[3]);
        for (int i = 0; i < 6 && !no_cov; i++)
            for (int j = i; j < 6; j++) {
                double v = factor * S[r][6 * i + j] * (i >= 3 ? k : 1.0) * (j >= 3 ? k : 1.0);
                if (r < empty_cov) fputc(',', f);
                else if (r == 2 && bad && strcmp(bad, "nan") == 0 && i == 0 && j == 3)
                    fputs(",nan", f);
                else if (r == 2 && bad && strcmp(bad, "notpd") == 0 && i == 0 && j == 0)
                    fprintf(f, ",%.9g", -v);
                else fprintf(f, ",%.9g", v);
            }
        fputc('\n', f);
    }
    int bad_io = fclose(f) != 0;
    if (fr) bad_io |= fclose(fr) != 0;
    return bad_io;
}

int main(int argc, char **argv)
{
    int trials = 300, n = 30, no_cov = 0, empty_cov = 0;
    const char *out = NULL, *csv = NULL, *robot = NULL, *bad = NULL;
    double k = 1.0, factor = 1.0;
    mdq_setup setup = MDQ_EYE_TO_HAND;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (strcmp(a, "--no-cov") == 0) { no_cov = 1; continue; }
        if (!v) { fprintf(stderr, "weighted_bench: %s needs a value\n", a); return 2; }
        i++;
        if (strcmp(a, "--trials") == 0) trials = atoi(v);
        else if (strcmp(a, "--out") == 0) out = v;
        else if (strcmp(a, "--csv") == 0) csv = v;
        else if (strcmp(a, "--robot-csv") == 0) robot = v;
        else if (strcmp(a, "--n") == 0) n = atoi(v);
        else if (strcmp(a, "--seed") == 0) rng = (strtoull(v, NULL, 0) + 1u) * 0x9E3779B97F4A7C15ull | 1u;
        else if (strcmp(a, "--units") == 0) k = strcmp(v, "m") == 0 ? 1e-3 : 1.0;
        else if (strcmp(a, "--empty-cov") == 0) empty_cov = atoi(v);
        else if (strcmp(a, "--bad-cov") == 0) bad = v;
        else if (strcmp(a, "--cov-factor") == 0) factor = atof(v);
        else if (strcmp(a, "--robot-error-mm") == 0) g_robot_mm = atof(v);
        else if (strcmp(a, "--robot-error-deg") == 0) g_robot_deg = atof(v);
        else if (strcmp(a, "--setup") == 0) setup = strcmp(v, "eye-in-hand") == 0
                                                      ? MDQ_EYE_IN_HAND : MDQ_EYE_TO_HAND;
        else { fprintf(stderr, "weighted_bench: unknown option %s\n", a); return 2; }
    }
    if (n < 3 || n > NMAX || trials < 1 || !(g_robot_mm >= 0.0 && g_robot_mm <= 10.0) ||
        !(g_robot_deg >= 0.0 && g_robot_deg <= 1.0)) {
        fprintf(stderr, "weighted_bench: --n 3..%d, --trials >= 1, --robot-error-mm 0..10, "
                "--robot-error-deg 0..1\n", NMAX);
        return 2;
    }
    if (csv) return write_csv(csv, robot, n, setup, k, no_cov, empty_cov, bad, factor);
    FILE *f = out ? fopen(out, "w") : stdout;
    if (!f) { fprintf(stderr, "weighted_bench: cannot write %s\n", out); return 1; }
    int rc = sweep(trials, f);
    if (out && fclose(f) != 0) rc = 1;
    return rc;
}
