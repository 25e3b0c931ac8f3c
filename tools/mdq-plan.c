/*
 * mdq-plan - plan hand-eye calibration stations and write them as an FS100 INFORM job (issue 13).
 *
 * From a rough X (and Y), the home pose, a box and a tilt limit: M candidate robot poses are
 * sampled around home, the infeasible ones dropped (board outside the image with the margin,
 * viewing angle above --max-tilt, distance outside the detector's good range), and N of them
 * chosen to maximise log det of X's marginal Fisher information under the refinement's model
 * (lib/mdq.h "Station planning"), then ordered for a short path. Outputs: a stations CSV, an
 * INFORM job (.JBI), a JSON summary. docs/plan.md has the method, the job format and how to
 * load and prove the job on the robot.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "mdq.h"
#include "plan_cell.h"

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)
#define MAX_STATIONS 200
#define MAX_CANDIDATES 20000
#define RANDOM_DRAWS 21
#define MM_PER_RAD 300.0   /* path cost: 1 rad of flange rotation weighs like 300 mm */

static const char usage[] =
    "usage: mdq-plan --setup eye-to-hand|eye-in-hand --board BOARD.yaml --intrinsics CAM.yaml\n"
    "                --guess-x \"x y z qw qx qy qz\" | --guess-x-json RESULT.json\n"
    "                --guess-y \"x y z qw qx qy qz\" (eye-to-hand T_ee_target, eye-in-hand\n"
    "                  T_robot_target; may come from --guess-x-json's Y_dual_quaternion)\n"
    "                --home \"X Y Z Rx Ry Rz\" (mm, deg, FS100 base frame, R = Rz Ry Rx)\n"
    "                --box \"xmin xmax ymin ymax zmin zmax\" (mm, base frame) --max-tilt DEG\n"
    "                --stations N [--candidates M (2000)] [--seed S (1)]\n"
    "                [--noise \"rot_rad trans_mm\" (0.0005 0.05: per axis at 0.5 m)]\n"
    "                [--out-csv FILE] [--out-job FILE.JBI] [--job-name NAME (MDQCALIB)]\n"
    "                [--speed PCT (10)] [--settle-ms MS (1000)] [--tool N (0)] [--group 1|2]\n"
    "                [--json FILE] [--max-roll DEG (60)] [--margin-px PX (20)]\n"
    "                [--min-tags FRACTION (1)] [--distance \"min_mm max_mm\"]\n"
    "                [--linear-speed MM_S (0: MOVJ)] [--rconf \"0,0,0,0,0,0,0,0\"]\n"
    "                [--passes K (10)] [--criterion d-optimal|a-optimal] [--relative-job]\n";

static int fail(const char *msg)
{
    fprintf(stderr, "mdq-plan: %s\n", msg);
    return 2;
}

static int nums(const char *s, double *v, int n)
{
    const char *p = s;
    char *e;
    for (int k = 0; k < n; k++) {
        v[k] = strtod(p, &e);
        if (e == p || !isfinite(v[k])) return -1;
        p = e;
        while (*p == ' ' || *p == ',' || *p == '\t') p++;
    }
    return *p ? -1 : 0;
}

static int valid_name(const char *s)
{
    size_t n = strlen(s);
    if (n < 1 || n > 32) return 0;
    for (size_t i = 0; i < n; i++)
        if (!((s[i] >= 'A' && s[i] <= 'Z') || (s[i] >= '0' && s[i] <= '9') || s[i] == '_' ||
              s[i] == '-'))
            return 0;
    return 1;
}

static int valid_rconf(const char *s)
{
    int digits = 0;
    for (const char *p = s; *p; p++) {
        if (*p >= '0' && *p <= '9') digits++;
        else if (*p != ',') return 0;
    }
    return digits >= 1 && strlen(s) < 80;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* write a file through PATH.tmp + rename, so nothing half-written is left */
static FILE *open_tmp(const char *path, char *tmp, size_t n)
{
    snprintf(tmp, n, "%s.tmp", path);
    return fopen(tmp, "wb");
}

static int close_tmp(FILE *f, const char *tmp, const char *path, int ok)
{
    int bad = fclose(f) != 0 || !ok;
    if (bad || rename(tmp, path) != 0) {
        remove(tmp);
        return -1;
    }
    return 0;
}

int main(int argc, char **argv)
{
    const char *setup_s = NULL, *board_p = NULL, *intr_p = NULL, *gx = NULL, *gxj = NULL,
               *gy = NULL, *home_s = NULL, *box_s = NULL, *out_csv = NULL, *out_job = NULL,
               *json_p = NULL, *job_name = "MDQCALIB", *rconf = "0,0,0,0,0,0,0,0",
               *noise_s = NULL, *dist_s = NULL;
    double max_tilt = NAN, speed = 10, max_roll = 60, margin = 20, min_tags = 1, lin = 0;
    long stations = 0, candidates = 2000, settle = 1000, tool = 0, group = 1, passes = 10;
    unsigned long long seed = 1;
    int crit_a = 0, relative = 0;
    char msg[1200];
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            fputs(usage, stdout);
            return 0;
        }
        if (!strcmp(a, "--relative-job")) {
            relative = 1;
            continue;
        }
        if (i + 1 >= argc) {
            snprintf(msg, sizeof msg, "%s needs a value (see --help)", a);
            return fail(msg);
        }
        const char *s = argv[++i];
        double v = 0;
        int isnum = nums(s, &v, 1) == 0;
#define NUMOPT(name, var, lo, hi)                                                        \
    else if (!strcmp(a, name)) {                                                        \
        if (!isnum || !(v >= (lo) && v <= (hi))) {                                      \
            snprintf(msg, sizeof msg, "%s %s: expected a number in [%g, %g]", a, s,     \
                     (double)(lo), (double)(hi));                                       \
            return fail(msg);                                                           \
        }                                                                               \
        var = v;                                                                        \
    }
        if (!strcmp(a, "--setup")) setup_s = s;
        else if (!strcmp(a, "--board")) board_p = s;
        else if (!strcmp(a, "--intrinsics")) intr_p = s;
        else if (!strcmp(a, "--guess-x")) gx = s;
        else if (!strcmp(a, "--guess-x-json")) gxj = s;
        else if (!strcmp(a, "--guess-y")) gy = s;
        else if (!strcmp(a, "--home")) home_s = s;
        else if (!strcmp(a, "--box")) box_s = s;
        else if (!strcmp(a, "--out-csv")) out_csv = s;
        else if (!strcmp(a, "--out-job")) out_job = s;
        else if (!strcmp(a, "--json")) json_p = s;
        else if (!strcmp(a, "--job-name")) job_name = s;
        else if (!strcmp(a, "--rconf")) rconf = s;
        else if (!strcmp(a, "--noise")) noise_s = s;
        else if (!strcmp(a, "--distance")) dist_s = s;
        else if (!strcmp(a, "--criterion")) {
            if (strcmp(s, "d-optimal") && strcmp(s, "a-optimal"))
                return fail("--criterion d-optimal|a-optimal");
            crit_a = !strcmp(s, "a-optimal");
        }
        NUMOPT("--max-tilt", max_tilt, 0, 89)
        NUMOPT("--stations", stations, 1, 1e9)
        NUMOPT("--candidates", candidates, 1, MAX_CANDIDATES)
        NUMOPT("--seed", seed, 0, 1e15)
        NUMOPT("--speed", speed, 0.01, 100)
        NUMOPT("--settle-ms", settle, 10, 655350)
        NUMOPT("--tool", tool, 0, 63)
        NUMOPT("--group", group, 1, 2)
        NUMOPT("--max-roll", max_roll, 0, 180)
        NUMOPT("--margin-px", margin, 0, 1000)
        NUMOPT("--min-tags", min_tags, 0.01, 1)
        NUMOPT("--linear-speed", lin, 0, 1500)
        NUMOPT("--passes", passes, 0, 100)
        else {
            snprintf(msg, sizeof msg, "%s: unknown option (see --help)", a);
            return fail(msg);
        }
#undef NUMOPT
    }
    mdq_plan_cell c;
    memset(&c, 0, sizeof c);
    if (!setup_s || mdq_setup_parse(setup_s, &c.setup) != MDQ_OK)
        return fail("--setup eye-to-hand|eye-in-hand is required");
    if (!board_p || !intr_p) return fail("--board and --intrinsics are required");
    if (!gx == !gxj) return fail("give one of --guess-x and --guess-x-json");
    if (!home_s || !box_s) return fail("--home and --box are required");
    if (isnan(max_tilt)) return fail("--max-tilt DEG is required");
    if (stations < 1) return fail("--stations N is required");
    if (max_tilt < MDQ_PLAN_MIN_TILT_DEG) {
        snprintf(msg, sizeof msg,
                 "--max-tilt %g: under %g deg the stations cannot rotate enough to make X "
                 "observable; allow at least %g deg",
                 max_tilt, MDQ_PLAN_MIN_TILT_DEG, MDQ_PLAN_MIN_TILT_DEG);
        return fail(msg);
    }
    if (stations < 4 || stations > MAX_STATIONS) {
        snprintf(msg, sizeof msg, "--stations %ld: between 4 (error bars need 4) and %d", stations,
                 MAX_STATIONS);
        return fail(msg);
    }
    if (!valid_name(job_name)) return fail("--job-name: 1-32 of A-Z 0-9 _ -");
    if (!valid_rconf(rconf)) return fail("--rconf: digits and commas, e.g. 0,0,0,0,0,0,0,0");
    char err[512];
    if (mdq_board_load(board_p, &c.board, err, sizeof err) != MDQ_BOARD_OK ||
        mdq_board_intrinsics_load(intr_p, &c.K, err, sizeof err) != MDQ_BOARD_OK)
        return fail(err);
    mdq_plan_cell_defaults(&c);
    c.max_tilt_deg = max_tilt;
    c.max_roll_deg = max_roll;
    c.margin_px = margin;
    c.min_tag_fraction = min_tags;
    if (noise_s) {
        double nv[2];
        if (nums(noise_s, nv, 2) != 0 || !(nv[0] > 0 && nv[0] < 1) || !(nv[1] > 0 && nv[1] < 1000))
            return fail("--noise \"rot_rad trans_mm\": two positive numbers (rad < 1, mm < 1000)");
        c.noise_rotation_rad = nv[0];
        c.noise_translation_mm = nv[1];
    }
    if (dist_s) {
        double dv[2];
        if (nums(dist_s, dv, 2) != 0 || !(dv[0] > 0 && dv[1] > dv[0]))
            return fail("--distance \"min_mm max_mm\": 0 < min < max");
        c.min_dist_mm = dv[0];
        c.max_dist_mm = dv[1];
    }
    int have_y = 0;
    if (gxj) {
        if (mdq_plan_read_result_json(gxj, c.X, c.Y, &have_y, err, sizeof err) != 0) return fail(err);
    } else if (mdq_plan_parse_pose7(gx, c.X) != 0) {
        return fail("--guess-x: expected \"x y z qw qx qy qz\" (mm, unit quaternion)");
    }
    if (gy) {
        if (mdq_plan_parse_pose7(gy, c.Y) != 0)
            return fail("--guess-y: expected \"x y z qw qx qy qz\" (mm, unit quaternion)");
        have_y = 1;
    }
    if (!have_y) return fail("--guess-y is required (the JSON has no Y_dual_quaternion)");
    double hv[6], q[4];
    if (nums(home_s, hv, 6) != 0 || mdq_fs100_euler_deg_to_q(hv[3], hv[4], hv[5], q) != MDQ_OK)
        return fail("--home: expected \"X Y Z Rx Ry Rz\" (mm, deg)");
    double home[8];
    mdq_dq_from_qt(q, hv, home);
    if (mdq_plan_quantise(home, c.home) != 0) return fail("--home: out of the FS100's range");
    if (nums(box_s, c.box, 6) != 0 || !(c.box[0] < c.box[1] && c.box[2] < c.box[3] && c.box[4] < c.box[5]))
        return fail("--box: expected \"xmin xmax ymin ymax zmin zmax\" with each min < max (mm)");
    static const char axn[3] = {'x', 'y', 'z'};
    for (int k = 0; k < 3; k++)
        if (!(hv[k] >= c.box[2 * k] && hv[k] <= c.box[2 * k + 1])) {
            snprintf(msg, sizeof msg,
                     "--home %c = %g mm is outside --box %c %g..%g: the stations are sampled "
                     "around home inside the box; include home",
                     axn[k], hv[k], axn[k], c.box[2 * k], c.box[2 * k + 1]);
            return fail(msg);
        }
    mdq_plan_station hs;
    char why[128] = "";
    int home_ok = mdq_plan_evaluate(&c, c.home, &hs, why, sizeof why);
    {
        double t[3];
        mdq_dq_translation(hs.T_cam_target, t);
        if (t[2] <= 0 || !strcmp(why, "board behind the camera") || !strcmp(why, "board seen from behind")) {
            snprintf(msg, sizeof msg,
                     "at --home the guesses put the board %s (board at z = %.0f mm in the "
                     "camera): check --guess-x (%s) and --guess-y (%s) and --setup",
                     t[2] <= 0 ? "behind the camera" : "facing away from the camera", t[2],
                     mdq_setup_name(c.setup) && c.setup == MDQ_EYE_TO_HAND ? "T_robot_cam" : "T_ee_cam",
                     c.setup == MDQ_EYE_TO_HAND ? "T_ee_target" : "T_robot_target");
            return fail(msg);
        }
    }
    if (!home_ok)
        fprintf(stderr, "mdq-plan: note: home itself is not a feasible station (%s; %.0f mm, "
                        "%.1f deg, %d tags in view)\n", why, hs.distance_mm, hs.view_deg,
                hs.tags_in_view);

    /* candidates */
    static mdq_plan_station cand[MAX_CANDIDATES];
    static double Tc[MAX_CANDIDATES][8], sr[MAX_CANDIDATES], stt[MAX_CANDIDATES];
    mdq_plan_rng rng;
    mdq_plan_rng_seed(&rng, seed);
    int nf = 0, rej[5] = {0, 0, 0, 0, 0};
    static const char *const rej_name[5] = {"outside the image", "viewing angle",
                                            "distance", "behind / from behind", "other"};
    for (long k = 0; k < candidates; k++) {
        double E[8];
        mdq_plan_sample(&c, &rng, E);
        if (mdq_plan_evaluate(&c, E, &cand[nf], why, sizeof why)) {
            memcpy(Tc[nf], cand[nf].T_cam_target, sizeof Tc[nf]);
            sr[nf] = cand[nf].sigma_rotation_rad;
            stt[nf] = cand[nf].sigma_translation_mm;
            nf++;
        } else {
            rej[strstr(why, "image") ? 0 : strstr(why, "angle") ? 1 : strstr(why, "distance") ? 2
                : strstr(why, "behind") ? 3 : 4]++;
        }
    }
    if (nf < stations) {
        snprintf(msg, sizeof msg,
                 "only %d of %ld candidates are feasible (rejected: %d outside the image, %d "
                 "viewing angle, %d distance), fewer than --stations %ld: widen --box or "
                 "--max-tilt, raise --candidates, or plan fewer stations",
                 nf, candidates, rej[0], rej[1], rej[2], stations);
        return fail(msg);
    }
    (void)rej_name;
    double info0[MDQ_PLAN_NP * MDQ_PLAN_NP];
    memset(info0, 0, sizeof info0);
    for (int p = 0; p < MDQ_PLAN_NP; p++)   /* a tiny prior: 1e-6 of one station's weight */
        info0[MDQ_PLAN_NP * p + p] = 1e-6 / ((p % 6) < 3 ? c.noise_rotation_rad * c.noise_rotation_rad
                                                          : c.noise_translation_mm * c.noise_translation_mm);
    int n = (int)stations, chosen[MAX_STATIONS], order[MAX_STATIONS];
    double logdet;
    mdq_plan_select_options so;
    mdq_plan_select_options_default(&so);
    so.max_passes = (int)passes;
    so.criterion = crit_a ? MDQ_PLAN_A_OPTIMAL : MDQ_PLAN_D_OPTIMAL;
    so.scale_rotation_rad = c.noise_rotation_rad;
    so.scale_translation = c.noise_translation_mm;
    if (mdq_plan_select((const double(*)[8])Tc, sr, stt, nf, n, info0, &so, chosen, &logdet) !=
        MDQ_OK)
        return fail("no set of feasible candidates makes X observable: widen --box / --max-tilt");
    mdq_plan_sigma ps;
    if (mdq_plan_set_sigma(cand, chosen, n, info0, &ps) != 0)
        return fail("the plan does not make X observable: widen --box / --max-tilt");
    /* random feasible sets of the same size, median over RANDOM_DRAWS draws */
    double rr[RANDOM_DRAWS], rt[RANDOM_DRAWS];
    int ridx[MAX_STATIONS], nr = 0;
    static int perm[MAX_CANDIDATES];
    for (int d = 0; d < RANDOM_DRAWS; d++) {
        for (int k = 0; k < nf; k++) perm[k] = k;
        for (int k = 0; k < n; k++) {
            int j = k + (int)(mdq_plan_urand(&rng) * (nf - k));
            int t = perm[k];
            perm[k] = perm[j];
            perm[j] = t;
            ridx[k] = perm[k];
        }
        mdq_plan_sigma rs;
        if (mdq_plan_set_sigma(cand, ridx, n, info0, &rs) == 0) {
            rr[nr] = rs.sigma_rotation_rad;
            rt[nr] = rs.sigma_translation;
            nr++;
        }
    }
    qsort(rr, (size_t)nr, sizeof *rr, cmp_double);
    qsort(rt, (size_t)nr, sizeof *rt, cmp_double);
    double rand_rot = nr ? rr[nr / 2] : INFINITY, rand_tr = nr ? rt[nr / 2] : INFINITY;
    /* order */
    static double Ep[MAX_STATIONS][8], Eo[MAX_STATIONS][8];
    for (int k = 0; k < n; k++) memcpy(Ep[k], cand[chosen[k]].T_robot_ee, sizeof Ep[k]);
    double len_greedy = 0, len = 0;
    mdq_plan_path_length(c.home, (const double(*)[8])Ep, NULL, n, MM_PER_RAD, &len_greedy);
    mdq_plan_order(c.home, (const double(*)[8])Ep, n, MM_PER_RAD, order);
    mdq_plan_path_length(c.home, (const double(*)[8])Ep, order, n, MM_PER_RAD, &len);
    for (int k = 0; k < n; k++) memcpy(Eo[k], Ep[order[k]], sizeof Eo[k]);

    /* outputs: each written whole or not at all */
    char tmp[4200];
    if (out_job) {
        char date[32];
        time_t now = time(NULL);
        const char *sde = getenv("SOURCE_DATE_EPOCH");
        if (sde) now = (time_t)strtoll(sde, NULL, 10);
        struct tm tmv;
        gmtime_r(&now, &tmv);
        strftime(date, sizeof date, "%Y/%m/%d %H:%M", &tmv);
        mdq_plan_job job = {job_name, (int)tool, (int)group, speed, lin, (int)settle, rconf, date,
                            relative};
        FILE *f = open_tmp(out_job, tmp, sizeof tmp);
        if (!f) {
            snprintf(msg, sizeof msg, "%s: cannot write", out_job);
            return fail(msg);
        }
        int ok = mdq_plan_write_jbi(f, &job, c.home, (const double(*)[8])Eo, n, c.box, err,
                                    sizeof err) == 0;
        if (close_tmp(f, tmp, out_job, ok) != 0) {
            snprintf(msg, sizeof msg, "%s: %s", out_job, ok ? "write failed" : err);
            return fail(msg);
        }
    }
    if (out_csv) {
        FILE *f = open_tmp(out_csv, tmp, sizeof tmp);
        if (!f) {
            snprintf(msg, sizeof msg, "%s: cannot write", out_csv);
            return fail(msg);
        }
        int ok = mdq_plan_write_csv(f, (const double(*)[8])Eo, n) == 0;
        if (close_tmp(f, tmp, out_csv, ok) != 0) {
            snprintf(msg, sizeof msg, "%s: write failed", out_csv);
            return fail(msg);
        }
    }
    fprintf(stderr, "mdq-plan: %s, %d of %ld candidates feasible (rejected: %d outside the "
                    "image, %d viewing angle, %d distance, %d behind)\n",
            mdq_setup_name(c.setup), nf, candidates, rej[0], rej[1], rej[2], rej[3]);
    fprintf(stderr, "mdq-plan: %d planned stations (D-optimal): predicted sigma of X %.5f deg "
                    "(%.3g rad), %.4f mm\n",
            n, ps.sigma_rotation_rad / DEG, ps.sigma_rotation_rad, ps.sigma_translation);
    fprintf(stderr, "mdq-plan: %d random feasible stations (median of %d draws): %.5f deg "
                    "(%.3g rad), %.4f mm (planned is %.2fx / %.2fx better)\n",
            n, nr, rand_rot / DEG, rand_rot, rand_tr, rand_rot / ps.sigma_rotation_rad,
            rand_tr / ps.sigma_translation);
    fprintf(stderr, "mdq-plan: path from home %.0f mm-equivalent (%.0f mm per rad), %.0f before "
                    "ordering\n", len, MM_PER_RAD, len_greedy);
    for (int k = 0; k < n; k++) {
        double x[3], r[3];
        mdq_plan_pendant(Eo[k], x, r);
        mdq_plan_station s;
        mdq_plan_evaluate(&c, Eo[k], &s, NULL, 0);
        fprintf(stderr, "  station %2d: %9.3f %9.3f %9.3f mm %9.4f %9.4f %9.4f deg  board %4.0f mm, "
                        "view %4.1f deg, %d tags\n",
                k + 1, x[0], x[1], x[2], r[0], r[1], r[2], s.distance_mm, s.view_deg, s.tags_in_view);
    }
    if (json_p) {
        FILE *f = open_tmp(json_p, tmp, sizeof tmp);
        if (!f) {
            snprintf(msg, sizeof msg, "%s: cannot write", json_p);
            return fail(msg);
        }
        fprintf(f, "{\n  \"generator\": \"mdq-plan %s\",\n  \"setup\": \"%s\",\n  \"criterion\": "
                   "\"D-optimal (log det of X's marginal information)\",\n",
                MDQ_VERSION, mdq_setup_name(c.setup));
        fprintf(f, "  \"stations\": %d,\n  \"candidates\": %ld,\n  \"feasible_candidates\": %d,\n"
                   "  \"seed\": %llu,\n", n, candidates, nf, seed);
        fprintf(f, "  \"noise_rotation_rad\": %.9g,\n  \"noise_translation_mm\": %.9g,\n",
                c.noise_rotation_rad, c.noise_translation_mm);
        fprintf(f, "  \"predicted_sigma_rotation_rad\": %.9g,\n  \"predicted_sigma_translation_mm\": "
                   "%.9g,\n", ps.sigma_rotation_rad, ps.sigma_translation);
        fprintf(f, "  \"random_sigma_rotation_rad\": %.9g,\n  \"random_sigma_translation_mm\": %.9g,\n"
                   "  \"random_draws\": %d,\n", rand_rot, rand_tr, nr);
        fprintf(f, "  \"path_cost_mm\": %.6g,\n  \"path_mm_per_rad\": %g\n}\n", len, MM_PER_RAD);
        if (close_tmp(f, tmp, json_p, !ferror(f)) != 0) {
            snprintf(msg, sizeof msg, "%s: write failed", json_p);
            return fail(msg);
        }
    }
    return 0;
}
