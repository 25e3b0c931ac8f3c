/*
 * plan_bench - planned stations vs random feasible stations vs a moveit-style pattern.
 * Random simulated eye-to-hand cells; for each cell and N in {6, 8, 12, 20}:
 *   planned  = mdq_plan_select over the feasible candidates (what mdq-plan does);
 *   random   = N random feasible candidates;
 *   moveit   = moveit_calibration-style: the home pose rotated by +-theta about each flange
 *              axis (x, y, z), then translated +-d along each base axis, then the rotations at
 *              theta/2 combined with translations ..., in that order, keeping the feasible ones
 *              (theta = the cell's max tilt, d = a third of the box's half size);
 * each set measured in TRIALS noisy trials (camera noise from the board-pose accuracy at each
 * station's distance, mdq_plan_vision_noise_scale; robot repeatability 0.02 mm / 0.002 deg) and
 * solved with mdq_refine_solve (defaults); RMS error of X against the truth and the predicted
 * sigma (known-noise marginal, mdq_plan_x_sigma). Writes a markdown section (--out FILE).
 *   usage: mdq-plan-bench --board B.yaml --intrinsics K.yaml [--cells 50] [--trials 10]
 *                         [--candidates 800] [--out FILE.md]
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "mdq.h"
#include "plan_cell.h"

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)
#define MAXC 4000
#define NN 4
#define METHODS 3
static const int Ns[NN] = {6, 8, 12, 20};
static const char *const mname[METHODS] = {"planned", "random", "moveit-style"};

typedef struct {
    double se_rot, se_tr, sp_rot, sp_tr; /* sums of squared errors / predicted sigma^2 */
    long n, sets, fails;
} acc;

static acc A[METHODS][NN];

static void rand_pose(mdq_plan_rng *r, double ang, double tr, double x[8])
{
    double ax[3] = {mdq_plan_nrand(r), mdq_plan_nrand(r), mdq_plan_nrand(r)}, q[4], t[3];
    mdq_q_from_axis_angle(ax, ang, q);
    for (int k = 0; k < 3; k++) t[k] = (2 * mdq_plan_urand(r) - 1) * tr;
    mdq_dq_from_qt(q, t, x);
}

/* camera pose noise: C Exp(n_r), t + R n_t (the refinement's model) */
static void noisy(mdq_plan_rng *r, const double C[8], double sr, double st, double out[8])
{
    double w[3] = {sr * mdq_plan_nrand(r), sr * mdq_plan_nrand(r), sr * mdq_plan_nrand(r)};
    double th = sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]), q[4], t[3] = {0, 0, 0}, d[8];
    if (th < 1e-15) { w[0] = 1; th = 0; }
    mdq_q_from_axis_angle(w, th, q);
    for (int k = 0; k < 3; k++) t[k] = st * mdq_plan_nrand(r);
    mdq_dq_from_qt(q, t, d);
    mdq_dq_mul(C, d, out);
}

static void run_set(const mdq_plan_cell *c, const mdq_plan_station *s, const int *idx, int n,
                    const double *info0, int trials, mdq_plan_rng *r, acc *a)
{
    mdq_plan_sigma ps;
    a->sets++;
    if (mdq_plan_set_sigma(s, idx, n, info0, &ps) != 0) {
        a->fails += trials;
        return;
    }
    static mdq_refine_sample store[64];
    static mdq_refine_detail det[64];
    for (int t = 0; t < trials; t++) {
        mdq_refine_buffer b;
        mdq_refine_init(&b, c->setup, store, 64);
        for (int k = 0; k < n; k++) {
            const mdq_plan_station *st = &s[idx[k]];
            double Cm[8], e[8], Er[8];
            noisy(r, st->T_cam_target, st->sigma_rotation_rad, st->sigma_translation_mm, Cm);
            rand_pose(r, 0.002 * DEG * mdq_plan_nrand(r), 0.02, e);
            mdq_dq_mul(st->T_robot_ee, e, Er);
            mdq_refine_add(&b, Er, Cm);
        }
        mdq_refine_result res;
        if (mdq_refine_solve(&b, NULL, &res, det) != MDQ_OK) {
            a->fails++;
            continue;
        }
        double rot = 0, tr = 0;
        mdq_pair_pose_distance(res.X, c->X, &tr, &rot);
        a->se_rot += rot * rot;
        a->se_tr += tr * tr;
        a->sp_rot += ps.sigma_rotation_rad * ps.sigma_rotation_rad;
        a->sp_tr += ps.sigma_translation * ps.sigma_translation;
        a->n++;
    }
}

int main(int argc, char **argv)
{
    const char *bp = NULL, *kp = NULL, *out = NULL;
    int cells = 50, trials = 10, M = 800;
    mdq_plan_select_options so;
    mdq_plan_select_options_default(&so);
    for (int i = 1; i + 1 < argc; i += 2) {
        if (!strcmp(argv[i], "--board")) bp = argv[i + 1];
        else if (!strcmp(argv[i], "--intrinsics")) kp = argv[i + 1];
        else if (!strcmp(argv[i], "--out")) out = argv[i + 1];
        else if (!strcmp(argv[i], "--cells")) cells = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--trials")) trials = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--candidates")) M = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--criterion")) so.criterion = !strcmp(argv[i + 1], "a") ? MDQ_PLAN_A_OPTIMAL : MDQ_PLAN_D_OPTIMAL;
        else if (!strcmp(argv[i], "--passes")) so.max_passes = atoi(argv[i + 1]);
        else {
            fprintf(stderr, "mdq-plan-bench: %s: unknown option\n", argv[i]);
            return 2;
        }
    }
    if (!bp || !kp || cells < 1 || trials < 1 || M < 50 || M > MAXC) {
        fprintf(stderr, "mdq-plan-bench: --board and --intrinsics are required (cells, trials >= 1, 50 <= candidates <= %d)\n", MAXC);
        return 2;
    }
    static mdq_plan_cell c;
    char err[256];
    if (mdq_board_load(bp, &c.board, err, sizeof err) != MDQ_BOARD_OK ||
        mdq_board_intrinsics_load(kp, &c.K, err, sizeof err) != MDQ_BOARD_OK) {
        fprintf(stderr, "mdq-plan-bench: %s\n", err);
        return 2;
    }
    double t0 = (double)clock() / CLOCKS_PER_SEC;
    mdq_plan_rng r;
    mdq_plan_rng_seed(&r, 2026);
    static mdq_plan_station cand[MAXC], mv[64];
    static double Tc[MAXC][8], sr[MAXC], stt[MAXC];
    int used_cells = 0, skipped = 0, plan_better_rand[NN] = {0};
    double sum_feasible = 0, board_w = c.board.cols * c.board.tag_size * (1 + c.board.tag_spacing) -
                                       c.board.tag_spacing * c.board.tag_size;
    while (used_cells < cells && skipped < 10 * cells) {
        mdq_plan_cell_defaults(&c);
        c.setup = MDQ_EYE_TO_HAND;
        /* random camera looking at a random workspace point, random board mount */
        double P[3] = {600 + 300 * mdq_plan_urand(&r), -300 + 600 * mdq_plan_urand(&r), 300 + 400 * mdq_plan_urand(&r)};
        double dir[3] = {mdq_plan_nrand(&r), mdq_plan_nrand(&r), mdq_plan_nrand(&r) * 0.5};
        double nd = sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
        double dist = 600 + 400 * mdq_plan_urand(&r);
        double Cc[3] = {P[0] + dir[0] / nd * dist, P[1] + dir[1] / nd * dist, P[2] + dir[2] / nd * dist};
        mdq_plan_look_at(Cc, P, (2 * mdq_plan_urand(&r) - 1) * PI, c.X);
        rand_pose(&r, 40 * DEG * mdq_plan_urand(&r), 100, c.Y);
        /* home: the board centre at P facing the camera, tilted up to 15 deg */
        double Cb[8], tq[4], h[3] = {-board_w * 500, -board_w * 500, dist}, ax[3] = {mdq_plan_nrand(&r), mdq_plan_nrand(&r), 0};
        if (fabs(ax[0]) + fabs(ax[1]) < 1e-6) ax[0] = 1;
        mdq_q_from_axis_angle(ax, 15 * DEG * mdq_plan_urand(&r), tq);
        double hc[3], cb[3] = {board_w * 500, board_w * 500, 0};
        mdq_q_rotate(tq, cb, hc);
        h[0] = -hc[0]; h[1] = -hc[1]; h[2] = dist - hc[2];
        mdq_dq_from_qt(tq, h, Cb);
        double tmp[8], Yi[8], home[8];
        mdq_dq_conj(c.Y, Yi);
        mdq_dq_mul(c.X, Cb, tmp);
        mdq_dq_mul(tmp, Yi, home);
        mdq_plan_quantise(home, c.home);
        double hp[3];
        mdq_dq_translation(c.home, hp);
        double half = 100 + 200 * mdq_plan_urand(&r);
        for (int k = 0; k < 3; k++) {
            c.box[2 * k] = hp[k] - half * (0.5 + mdq_plan_urand(&r));
            c.box[2 * k + 1] = hp[k] + half * (0.5 + mdq_plan_urand(&r));
        }
        c.max_tilt_deg = 25 + 15 * mdq_plan_urand(&r);
        /* candidates */
        int nf = 0;
        for (int k = 0; k < M; k++) {
            double E[8];
            mdq_plan_sample(&c, &r, E);
            if (mdq_plan_evaluate(&c, E, &cand[nf], NULL, 0)) {
                memcpy(Tc[nf], cand[nf].T_cam_target, sizeof Tc[nf]);
                sr[nf] = cand[nf].sigma_rotation_rad;
                stt[nf] = cand[nf].sigma_translation_mm;
                nf++;
            }
        }
        /* moveit-style pattern */
        int nm = 0;
        double th = c.max_tilt_deg * DEG, d = half / 3;
        for (int lvl = 0; lvl < 4 && nm < 64; lvl++)
            for (int ax3 = 0; ax3 < 3 && nm < 64; ax3++)
                for (int sg = -1; sg <= 1 && nm < 64; sg += 2) {
                    double a[3] = {0, 0, 0}, q[4], qh[4], t[3], E[8], Eq[8];
                    a[ax3] = 1;
                    mdq_dq_rotation(c.home, qh);
                    mdq_dq_translation(c.home, t);
                    double ang = (lvl == 0 || lvl == 2) ? sg * th : (lvl == 3 ? sg * th / 2 : 0);
                    mdq_q_from_axis_angle(a, ang == 0 ? 1e-300 : ang, q);
                    mdq_q_mul(qh, q, q);    /* about the flange axis */
                    if (lvl >= 1) t[(ax3 + lvl) % 3] += sg * d;
                    mdq_dq_from_qt(q, t, E);
                    mdq_plan_quantise(E, Eq);
                    if (mdq_plan_evaluate(&c, Eq, &mv[nm], NULL, 0)) nm++;
                }
        if (nf < 60 || nm < Ns[NN - 1]) {
            skipped++;
            continue;
        }
        used_cells++;
        sum_feasible += nf;
        double info0[MDQ_PLAN_NP * MDQ_PLAN_NP] = {0};
        for (int p = 0; p < MDQ_PLAN_NP; p++)
            info0[MDQ_PLAN_NP * p + p] = 1e-6 / ((p % 6) < 3 ? c.noise_rotation_rad * c.noise_rotation_rad
                                                              : c.noise_translation_mm * c.noise_translation_mm);
        for (int ni = 0; ni < NN; ni++) {
            int n = Ns[ni], chosen[64], ridx[64], midx[64];
            static int perm[MAXC];
            so.scale_rotation_rad = c.noise_rotation_rad;
            so.scale_translation = c.noise_translation_mm;
            mdq_plan_select((const double(*)[8])Tc, sr, stt, nf, n, info0, &so, chosen, NULL);
            for (int k = 0; k < nf; k++) perm[k] = k;
            for (int k = 0; k < n; k++) {
                int j = k + (int)(mdq_plan_urand(&r) * (nf - k)), t = perm[k];
                perm[k] = perm[j];
                perm[j] = t;
                ridx[k] = perm[k];
            }
            for (int k = 0; k < n; k++) midx[k] = k;
            acc before[2] = {A[0][ni], A[1][ni]};
            run_set(&c, cand, chosen, n, info0, trials, &r, &A[0][ni]);
            run_set(&c, cand, ridx, n, info0, trials, &r, &A[1][ni]);
            run_set(&c, mv, midx, n, info0, trials, &r, &A[2][ni]);
            double pe = A[0][ni].se_rot - before[0].se_rot, re = A[1][ni].se_rot - before[1].se_rot;
            plan_better_rand[ni] += pe < re;
        }
        fprintf(stderr, "cell %d: %d feasible of %d, %d moveit-style poses\n", used_cells, nf, M, nm);
    }
    double secs = (double)clock() / CLOCKS_PER_SEC - t0;
    FILE *f = out ? fopen(out, "w") : stdout;
    if (!f) {
        fprintf(stderr, "mdq-plan-bench: %s: cannot write\n", out);
        return 1;
    }
    double rms[METHODS][NN][2], pred[METHODS][NN][2];
    for (int m = 0; m < METHODS; m++)
        for (int ni = 0; ni < NN; ni++) {
            acc *a = &A[m][ni];
            double k = a->n ? (double)a->n : NAN;
            rms[m][ni][0] = sqrt(a->se_rot / k);
            rms[m][ni][1] = sqrt(a->se_tr / k);
            pred[m][ni][0] = sqrt(a->sp_rot / k);
            pred[m][ni][1] = sqrt(a->sp_tr / k);
        }
    fprintf(f, "\n## Station planning: planned vs random vs moveit-style\n\n");
    fprintf(f, "Generated by `make bench` (`bench/plan_bench.c`, `build/bin/mdq-plan-bench --cells %d "
               "--trials %d --candidates %d`), %.0f s CPU. %d random eye-to-hand cells, D-optimal unless `--criterion a` (%d skipped: "
               "fewer than 60 feasible candidates or %d feasible moveit-style poses), %.0f feasible "
               "candidates per cell on average. Cell: camera 600-1000 mm from a random workspace "
               "point, random roll; board (examples/sim_board.yaml, through "
               "examples/sim_camera.yaml) on the flange at a random Y (up to 40 deg, 100 mm); home "
               "= the board at that point facing the camera within 15 deg; box = home +- 50-450 mm "
               "per side; max tilt 25-40 deg. Noise: camera 0.0005 rad / 0.05 mm per axis at 0.5 m "
               "scaled by `mdq_plan_vision_noise_scale` (docs/vision.md's curve), in the "
               "refinement's model (the planner's own model: so the sigma check tests the "
               "linearisation and the estimated variances, not a model mismatch), plus robot "
               "repeatability 0.02 mm / 0.002 deg the planner does not model. Solver: "
               "`mdq_refine_solve` with defaults. RMS over all cells and trials.\n\n",
            cells, trials, M, secs, used_cells, skipped, Ns[NN - 1], sum_feasible / (used_cells ? used_cells : 1));
    /* goals */
    int g1 = rms[0][1][0] <= rms[1][3][0] && rms[0][1][1] <= rms[1][3][1];
    double worst_r = 1e300, worst_m = 1e300, lo = 1e300, hi = 0;
    for (int ni = 0; ni < NN; ni++)
        for (int k = 0; k < 2; k++) {
            worst_r = fmin(worst_r, rms[1][ni][k] / rms[0][ni][k]);
            worst_m = fmin(worst_m, rms[2][ni][k] / rms[0][ni][k]);
            double q = rms[0][ni][k] / pred[0][ni][k];
            lo = fmin(lo, q);
            hi = fmax(hi, q);
        }
    fprintf(f, "| goal | measured | status |\n|---|---|---|\n");
    fprintf(f, "| N = 8 planned no worse than N = 20 random | planned(8) %.4f deg / %.4f mm vs random(20) %.4f deg / %.4f mm | **%s** |\n",
            rms[0][1][0] / DEG, rms[0][1][1], rms[1][3][0] / DEG, rms[1][3][1], g1 ? "met" : "NOT met");
    fprintf(f, "| planned >= 1.5x better than random at equal N | worst ratio random / planned %.2f (rotation or translation, N = 6..20) | **%s** |\n",
            worst_r, worst_r >= 1.5 ? "met" : "NOT met");
    fprintf(f, "| planned >= 1.5x better than moveit-style at equal N | worst ratio moveit / planned %.2f | **%s** |\n",
            worst_m, worst_m >= 1.5 ? "met" : "NOT met");
    fprintf(f, "| predicted sigma within 0.7-1.4 of the measured RMS (planned) | measured / predicted %.2f .. %.2f | **%s** |\n\n",
            lo, hi, lo >= 0.7 && hi <= 1.4 ? "met" : "NOT met");
    fprintf(f, "| N | method | RMS rot deg | RMS trans mm | predicted deg | predicted mm | measured / predicted rot, trans | failed solves |\n|---|---|---|---|---|---|---|---|\n");
    for (int ni = 0; ni < NN; ni++)
        for (int m = 0; m < METHODS; m++)
            fprintf(f, "| %d | %s | %.5f | %.4f | %.5f | %.4f | %.2f, %.2f | %ld |\n", Ns[ni], mname[m],
                    rms[m][ni][0] / DEG, rms[m][ni][1], pred[m][ni][0] / DEG, pred[m][ni][1],
                    rms[m][ni][0] / pred[m][ni][0], rms[m][ni][1] / pred[m][ni][1], A[m][ni].fails);
    fprintf(f, "\nCells where the planned set's rotation error was below the random set's: ");
    for (int ni = 0; ni < NN; ni++)
        fprintf(f, "N = %d: %d of %d%s", Ns[ni], plan_better_rand[ni], used_cells, ni < NN - 1 ? "; " : ".\n");
    if (out) fclose(f);
    fprintf(stderr, "mdq-plan-bench: %d cells in %.0f s%s%s\n", used_cells, secs, out ? " -> " : "", out ? out : "");
    return 0;
}
