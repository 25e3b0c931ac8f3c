/*
 * mdq-calibrate - hand-eye calibration of a recorded CSV of paired poses -> JSON.
 *
 * Each row is one station: T_robot_ee (robot_x..z + robot_qw..qz, or the FS100 angles
 * robot_rx_deg..rz_deg with R = Rz*Ry*Rx) and T_cam_target (cam_x..z + cam_qw..qz).
 * Rows stream into one mdq_he_state; X is T_robot_cam (eye-to-hand) or T_ee_cam
 * (eye-in-hand), see mdq.h. Output lengths are always millimetres.
 * Exit: 0 ok, 1 bad data or solve failure (one line on stderr, nothing on stdout),
 * 2 usage error.
 */
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "csv.h"
#include "json.h"
#include "mdq.h"

#define PROG "mdq-calibrate"

static void usage(FILE *f)
{
    fputs("usage: " PROG " [options]\n"
          "  --setup eye-to-hand|eye-in-hand  X = T_robot_cam | T_ee_cam (default eye-to-hand)\n"
          "  --method mdq                     solver (only mdq for now)\n"
          "  --input FILE                     CSV of paired poses (default stdin)\n"
          "  --output FILE                    JSON result (default stdout)\n"
          "  --units mm|m                     input translations (default mm; output is mm)\n"
          "  --help                           this text\n"
          "CSV header columns (any order, others ignored):\n"
          "  robot_x,robot_y,robot_z and robot_qw,robot_qx,robot_qy,robot_qz  (T_robot_ee)\n"
          "    or robot_rx_deg,robot_ry_deg,robot_rz_deg instead of the quaternion\n"
          "  cam_x,cam_y,cam_z,cam_qw,cam_qx,cam_qy,cam_qz                     (T_cam_target)\n"
          "  stamp_us (optional integer)\n", f);
}

/* One error line "mdq-calibrate: <file>[:<line>]: <reason>"; returns exit code 1. */
static int fail(const char *file, long line, const char *fmt, ...)
{
    va_list ap;
    if (line > 0) fprintf(stderr, PROG ": %s:%ld: ", file, line);
    else fprintf(stderr, PROG ": %s: ", file);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
    return 1;
}

static int usage_error(const char *fmt, const char *arg)
{
    fprintf(stderr, PROG ": ");
    fprintf(stderr, fmt, arg);
    fprintf(stderr, " (see " PROG " --help)\n");
    return 2;
}

typedef struct {
    mdq_setup setup;
    const char *input, *output;   /* NULL = stdin / stdout */
    const char *units;            /* "mm" or "m" */
    double scale;                 /* input length unit -> mm */
} options;

/* 0 = run, 1 = help printed (exit 0), 2 = usage error printed. */
static int parse_args(int argc, char **argv, options *o)
{
    o->setup = MDQ_EYE_TO_HAND;
    o->input = o->output = NULL;
    o->units = "mm";
    o->scale = 1.0;
    for (int i = 1; i < argc; i++) {
        const char *arg = argv[i], *val = NULL;
        if (strcmp(arg, "--help") == 0 || strcmp(arg, "-h") == 0) {
            usage(stdout);
            return 1;
        }
        static const char *const with_value[] = {"--setup", "--method", "--input", "--output",
                                                 "--units"};
        const char *name = NULL;
        for (size_t k = 0; k < sizeof with_value / sizeof *with_value; k++) {
            size_t n = strlen(with_value[k]);
            if (strncmp(arg, with_value[k], n) == 0 && (arg[n] == 0 || arg[n] == '=')) {
                name = with_value[k];
                if (arg[n] == '=') val = arg + n + 1;
                else if (i + 1 < argc) val = argv[++i];
                else return usage_error("option %s needs a value", name);
            }
        }
        if (!name) return usage_error(arg[0] == '-' ? "unknown option '%s'"
                                                    : "unexpected argument '%s'", arg);
        if (strcmp(name, "--setup") == 0) {
            if (mdq_setup_parse(val, &o->setup) != MDQ_OK)
                return usage_error("unknown --setup '%s' (eye-to-hand or eye-in-hand)", val);
        } else if (strcmp(name, "--method") == 0) {
            if (strcmp(val, "mdq") != 0)
                return usage_error("unknown --method '%s' (only 'mdq' is available)", val);
        } else if (strcmp(name, "--units") == 0) {
            if (strcmp(val, "mm") == 0) o->scale = 1.0;
            else if (strcmp(val, "m") == 0) o->scale = 1000.0;
            else return usage_error("unknown --units '%s' (mm or m)", val);
            o->units = strcmp(val, "m") == 0 ? "m" : "mm";
        } else if (strcmp(name, "--input") == 0) {
            o->input = strcmp(val, "-") == 0 ? NULL : val;
        } else {
            o->output = strcmp(val, "-") == 0 ? NULL : val;
        }
    }
    return 0;
}

/* Column indices of the header. */
typedef struct {
    int robot_t[3], robot_q[4], robot_euler[3], cam_t[3], cam_q[4], stamp;
    int use_euler;
} columns;

/* Looks the n names up; returns the first missing one, or NULL when all are present. */
static const char *find_all(const mdq_csv_reader *r, const char *const *names, int n, int *idx)
{
    const char *missing = NULL;
    for (int k = 0; k < n; k++) {
        idx[k] = mdq_csv_column(r, names[k]);
        if (idx[k] < 0 && !missing) missing = names[k];
    }
    return missing;
}

/* NULL when the header is usable, else the reason. */
static const char *find_columns(const mdq_csv_reader *r, columns *c, char *why, size_t n)
{
    static const char *const robot_t[] = {"robot_x", "robot_y", "robot_z"};
    static const char *const robot_q[] = {"robot_qw", "robot_qx", "robot_qy", "robot_qz"};
    static const char *const robot_e[] = {"robot_rx_deg", "robot_ry_deg", "robot_rz_deg"};
    static const char *const cam_t[] = {"cam_x", "cam_y", "cam_z"};
    static const char *const cam_q[] = {"cam_qw", "cam_qx", "cam_qy", "cam_qz"};
    const char *miss;
    if ((miss = find_all(r, robot_t, 3, c->robot_t)) || (miss = find_all(r, cam_t, 3, c->cam_t)) ||
        (miss = find_all(r, cam_q, 4, c->cam_q))) {
        snprintf(why, n, "header has no column '%s'", miss);
        return why;
    }
    const char *miss_q = find_all(r, robot_q, 4, c->robot_q);
    const char *miss_e = find_all(r, robot_e, 3, c->robot_euler);
    if (!miss_q && !miss_e) {
        snprintf(why, n, "header has both robot_q* and robot_r*_deg columns; give one");
        return why;
    }
    if (miss_q && miss_e) {
        /* name what is missing from the family the header started on */
        int started_e = c->robot_euler[0] >= 0 || c->robot_euler[1] >= 0 || c->robot_euler[2] >= 0;
        snprintf(why, n, "header has no column '%s' (robot rotation: robot_qw..qz or "
                 "robot_rx_deg..rz_deg)", started_e ? miss_e : miss_q);
        return why;
    }
    c->use_euler = miss_q != NULL;
    c->stamp = mdq_csv_column(r, "stamp_us");
    return NULL;
}

/* Parses the current row into T_robot_ee and T_cam_target (mm); NULL or the reason. */
static const char *read_row(mdq_csv_reader *r, const columns *c, double scale,
                            double T_robot_ee[8], double T_cam_target[8], char *why, size_t n)
{
    double rt[3], rq[4], re[3], ct[3], cq[4];
    int64_t stamp_us;
    int bad = 0;
    for (int k = 0; k < 3 && !bad; k++)
        bad = mdq_csv_double(r, c->robot_t[k], &rt[k]) || mdq_csv_double(r, c->cam_t[k], &ct[k]);
    for (int k = 0; k < 4 && !bad; k++) {
        bad = mdq_csv_double(r, c->cam_q[k], &cq[k]);
        if (!bad && !c->use_euler) bad = mdq_csv_double(r, c->robot_q[k], &rq[k]);
        if (!bad && c->use_euler && k < 3) bad = mdq_csv_double(r, c->robot_euler[k], &re[k]);
    }
    if (!bad && c->stamp >= 0) bad = mdq_csv_int64(r, c->stamp, &stamp_us);
    if (bad) return mdq_csv_error(r);

    for (int k = 0; k < 3; k++) {
        rt[k] *= scale;
        ct[k] *= scale;
    }
    mdq_status s;
    if (c->use_euler && (s = mdq_fs100_euler_deg_to_q(re[0], re[1], re[2], rq)) != MDQ_OK) {
        snprintf(why, n, "robot angles: %s", mdq_status_str(s));
        return why;
    }
    if ((s = mdq_dq_from_qt(rq, rt, T_robot_ee)) != MDQ_OK) {
        snprintf(why, n, "robot pose: %s", mdq_status_str(s));
        return why;
    }
    if ((s = mdq_dq_from_qt(cq, ct, T_cam_target)) != MDQ_OK) {
        snprintf(why, n, "camera pose: %s", mdq_status_str(s));
        return why;
    }
    return NULL;
}

static void write_result(FILE *f, const options *o, long samples, const mdq_he_result *res,
                         const double t_mm[3], const double T[16])
{
    fputs("{\n  \"setup\": ", f);
    mdq_json_string(f, mdq_setup_name(o->setup));
    fputs(",\n  \"method\": \"mdq\",\n  \"units_in\": ", f);
    mdq_json_string(f, o->units);
    fprintf(f, ",\n  \"samples\": %ld,\n  \"status\": ", samples);
    mdq_json_string(f, mdq_status_name(MDQ_OK));
    fputs(",\n  \"dual_quaternion\": ", f);
    mdq_json_array(f, res->dq, 8);
    fputs(",\n  \"rotation_quaternion\": ", f);
    mdq_json_array(f, res->dq, 4);
    fputs(",\n  \"translation_mm\": ", f);
    mdq_json_array(f, t_mm, 3);
    fputs(",\n  \"matrix\": [\n", f);
    for (int r = 0; r < 4; r++) {
        fputs("    ", f);
        mdq_json_array(f, T + 4 * r, 4);
        fputs(r < 3 ? ",\n" : "\n", f);
    }
    fputs("  ],\n  \"residual\": ", f);
    mdq_json_number(f, res->residual);
    fputs(",\n  \"residual_rotation_rad\": ", f);
    mdq_json_number(f, res->residual_rotation);
    fputs(",\n  \"residual_translation_mm\": ", f);
    mdq_json_number(f, res->residual_translation);
    fputs(",\n  \"condition\": ", f);
    mdq_json_number(f, res->condition);
    fputs(",\n  \"eigenvalues\": ", f);
    mdq_json_array(f, res->eigenvalues, 4);
    fprintf(f, ",\n  \"iterations\": %d\n}\n", res->iterations);
}

int main(int argc, char **argv)
{
    options o;
    int rc = parse_args(argc, argv, &o);
    if (rc) return rc == 1 ? 0 : 2;

    const char *file = o.input ? o.input : "<stdin>";
    FILE *in = o.input ? fopen(o.input, "r") : stdin;
    if (!in) return fail(file, 0, "cannot open: %s", strerror(errno));

    mdq_csv_reader r;
    mdq_he_state st;
    mdq_he_result res;
    columns c;
    char why[256];
    const char *err = NULL;
    long samples = 0, err_line = 0;
    mdq_he_init(&st, o.setup);

    if (mdq_csv_open(&r, in) != 0) err = mdq_csv_error(&r);
    else err = find_columns(&r, &c, why, sizeof why);
    if (err) err_line = mdq_csv_line(&r);
    while (!err) {
        double T_robot_ee[8], T_cam_target[8];
        int got = mdq_csv_next(&r);
        if (got == 0) break;
        err_line = mdq_csv_line(&r);
        if (got < 0) err = mdq_csv_error(&r);
        else err = read_row(&r, &c, o.scale, T_robot_ee, T_cam_target, why, sizeof why);
        if (err) break;
        mdq_status s = mdq_he_add_sample(&st, T_robot_ee, T_cam_target);
        if (s != MDQ_OK) {
            snprintf(why, sizeof why, "sample rejected: %s", mdq_status_str(s));
            err = why;
            break;
        }
        samples++;
    }
    if (err) {
        fail(file, err_line, "%s", err);
        mdq_csv_close(&r);
        if (in != stdin) fclose(in);
        return 1;
    }
    mdq_csv_close(&r);
    if (in != stdin) fclose(in);

    mdq_status s = mdq_he_solve(&st, NULL, &res);
    if (s == MDQ_E_TOO_FEW)
        return fail(file, 0, "too few samples: %ld rows, at least 3 are needed", samples);
    if (s == MDQ_E_DEGENERATE)
        return fail(file, 0, "degenerate motion (%s): %s", mdq_status_name(s), mdq_status_str(s));
    if (s != MDQ_OK)
        return fail(file, 0, "solve failed (%s): %s", mdq_status_name(s), mdq_status_str(s));

    double t_mm[3], T[16];
    if ((s = mdq_dq_translation(res.dq, t_mm)) != MDQ_OK ||
        (s = mdq_dq_to_matrix4(res.dq, T)) != MDQ_OK)
        return fail(file, 0, "result conversion failed: %s", mdq_status_str(s));
    if (!mdq_json_all_finite(res.dq, 8) || !mdq_json_all_finite(T, 16) ||
        !mdq_json_all_finite(&res.residual, 1) || !mdq_json_all_finite(&res.condition, 1) ||
        !mdq_json_all_finite(&res.residual_rotation, 1) ||
        !mdq_json_all_finite(&res.residual_translation, 1) ||
        !mdq_json_all_finite(res.eigenvalues, 4))
        return fail(file, 0, "solve produced a non-finite value");

    const char *outname = o.output ? o.output : "<stdout>";
    FILE *out = o.output ? fopen(o.output, "w") : stdout;
    if (!out) return fail(outname, 0, "cannot open for writing: %s", strerror(errno));
    write_result(out, &o, samples, &res, t_mm, T);
    int bad = ferror(out);
    if ((out == stdout ? fflush(out) : fclose(out)) != 0) bad = 1;
    if (bad) return fail(outname, 0, "write error");
    return 0;
}
