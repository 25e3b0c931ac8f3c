/*
 * mdq-calibrate - hand-eye calibration of a recorded CSV of paired poses -> JSON.
 *
 * Each row is one station: T_robot_ee (robot_x..z + robot_qw..qz, or the FS100 angles
 * robot_rx_deg..rz_deg with R = Rz*Ry*Rx) and T_cam_target (cam_x..z + cam_qw..qz).
 * Rows stream into one mdq_he_state (the O(1) closed form, --method mdq) and, for the
 * default --method refined, also into a sample buffer for the maximum-likelihood
 * refinement (mdq_refine_*: sigmas, per-sample residuals, outliers, observability).
 * X is T_robot_cam (eye-to-hand) or T_ee_cam (eye-in-hand), see mdq.h. Output lengths
 * are always millimetres.
 * Exit: 0 ok, 1 bad data or solve failure (one line on stderr, nothing on stdout),
 * 2 usage error.
 */
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "csv.h"
#include "json.h"
#include "mdq.h"

#define PROG "mdq-calibrate"

static void usage(FILE *f)
{
    fputs("usage: " PROG " [options]\n"
          "  --setup eye-to-hand|eye-in-hand  X = T_robot_cam | T_ee_cam (default eye-to-hand)\n"
          "  --method refined|mdq             refined: maximum likelihood with sigmas, outliers\n"
          "                                   and observability (default); mdq: the paper's\n"
          "                                   closed form, O(1) memory\n"
          "  --iterations N                   mdq: Algorithm 1 iteration cap (default 0)\n"
          "  --max-samples N                  refined: sample buffer capacity (default 100000)\n"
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
    int refined;                  /* --method refined (default) or mdq */
    int iterations;               /* --iterations: Algorithm 1 cap for mdq */
    long max_samples;             /* --max-samples: refined buffer capacity */
    const char *input, *output;   /* NULL = stdin / stdout */
    const char *units;            /* "mm" or "m" */
    double scale;                 /* input length unit -> mm */
} options;

/* 0 = run, 1 = help printed (exit 0), 2 = usage error printed. */
static int parse_args(int argc, char **argv, options *o)
{
    o->setup = MDQ_EYE_TO_HAND;
    o->refined = 1;
    o->iterations = 0;
    o->max_samples = 100000;
    o->input = o->output = NULL;
    o->units = "mm";
    o->scale = 1.0;
    for (int i = 1; i < argc; i++) {
        const char *arg = argv[i], *val = NULL;
        if (strcmp(arg, "--help") == 0 || strcmp(arg, "-h") == 0) {
            usage(stdout);
            return 1;
        }
        static const char *const with_value[] = {"--setup",  "--method",     "--input",
                                                 "--output", "--units",      "--iterations",
                                                 "--max-samples"};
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
            if (strcmp(val, "mdq") == 0) o->refined = 0;
            else if (strcmp(val, "refined") == 0) o->refined = 1;
            else return usage_error("unknown --method '%s' (refined or mdq)", val);
        } else if (strcmp(name, "--iterations") == 0 || strcmp(name, "--max-samples") == 0) {
            char *end;
            errno = 0;
            long v = strtol(val, &end, 10);
            int its = strcmp(name, "--iterations") == 0;
            if (errno || end == val || *end || v < (its ? 0 : 3) || v > (its ? 1000 : 100000000))
                return usage_error(its ? "bad --iterations '%s' (0 to 1000)"
                                       : "bad --max-samples '%s' (3 to 100000000)", val);
            if (its) o->iterations = (int)v;
            else o->max_samples = v;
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

/* The refined method's sample store: caller-owned (here heap) storage for mdq_refine_*,
   grown by doubling up to --max-samples, with each sample's CSV line. */
typedef struct {
    mdq_refine_buffer buf;
    mdq_refine_sample *storage;
    long *lines;
    long cap;
} store;

static int store_add(store *st, const options *o, const double E[8], const double C[8],
                     long line, char *why, size_t n)
{
    if (st->buf.n == st->cap) {
        if (st->cap >= o->max_samples) {
            snprintf(why, n, "more than %ld samples for --method refined (raise --max-samples "
                     "or use --method mdq, whose memory does not grow)", o->max_samples);
            return -1;
        }
        long cap = st->cap ? 2 * st->cap : 1024;
        if (cap > o->max_samples) cap = o->max_samples;
        mdq_refine_sample *s = realloc(st->storage, (size_t)cap * sizeof *s);
        long *l = s ? realloc(st->lines, (size_t)cap * sizeof *l) : NULL;
        if (!s || !l) {
            if (s) st->storage = s;
            snprintf(why, n, "out of memory for %ld samples", cap);
            return -1;
        }
        int32_t kept = st->buf.n;
        st->storage = s;
        st->lines = l;
        st->cap = cap;
        /* rebind the view over the moved storage; the stored samples are unchanged */
        mdq_refine_init(&st->buf, o->setup, s, (int32_t)cap);
        st->buf.n = kept;
    }
    mdq_status ms = mdq_refine_add(&st->buf, E, C);
    if (ms != MDQ_OK) {
        snprintf(why, n, "sample rejected: %s", mdq_status_str(ms));
        return -1;
    }
    st->lines[st->buf.n - 1] = line;
    return 0;
}

static void key(FILE *f, const char *name)
{
    fputs(",\n  ", f);
    mdq_json_string(f, name);
    fputs(": ", f);
}

/* res: the closed form's result, NULL when it judged the data degenerate (refined went on:
   residual and condition are then null); eig: its eigenvalues either way. */
static void write_result(FILE *f, const options *o, long samples, const mdq_he_result *res,
                         const double eig[4], const mdq_refine_result *rr,
                         const mdq_refine_detail *detail, const long *lines, const double X[8])
{
    double t_mm[3], T[16];
    mdq_dq_translation(X, t_mm);
    mdq_dq_to_matrix4(X, T);
    fputs("{\n  \"setup\": ", f);
    mdq_json_string(f, mdq_setup_name(o->setup));
    key(f, "method");
    mdq_json_string(f, rr ? "refined" : "mdq");
    key(f, "units_in");
    mdq_json_string(f, o->units);
    key(f, "samples");
    fprintf(f, "%ld", samples);
    key(f, "status");
    mdq_json_string(f, rr && rr->observability == MDQ_REFINE_WEAK ? "weak"
                                                                   : mdq_status_name(MDQ_OK));
    key(f, "dual_quaternion");
    mdq_json_array(f, X, 8);
    key(f, "rotation_quaternion");
    mdq_json_array(f, X, 4);
    key(f, "translation_mm");
    mdq_json_array(f, t_mm, 3);
    fputs(",\n  \"matrix\": [\n", f);
    for (int r = 0; r < 4; r++) {
        fputs("    ", f);
        mdq_json_array(f, T + 4 * r, 4);
        fputs(r < 3 ? ",\n" : "\n", f);
    }
    fputs("  ]", f);
    key(f, "residual");                  /* the closed form's |Q_AB x| RMS */
    if (res) mdq_json_number(f, res->residual);
    else fputs("null", f);
    key(f, "residual_rotation_rad");     /* refined: RMS absolute-pose residual, inliers */
    mdq_json_number(f, rr ? rr->rms_rotation_rad : res->residual_rotation);
    key(f, "residual_translation_mm");
    mdq_json_number(f, rr ? rr->rms_translation : res->residual_translation);
    key(f, "condition");
    if (res) mdq_json_number(f, res->condition);
    else fputs("null", f);
    key(f, "eigenvalues");
    mdq_json_array(f, eig, 4);
    key(f, "iterations");
    fprintf(f, "%d", rr ? rr->iterations : res->iterations);
    if (rr) {
        static const char *const obs[] = {"observable", "weak", "degenerate"};
        key(f, "sigma_rotation_rad");
        mdq_json_number(f, rr->sigma_rotation_rad);
        key(f, "sigma_translation_mm");
        mdq_json_number(f, rr->sigma_translation);
        key(f, "noise_rotation_rad");
        mdq_json_number(f, rr->noise_rotation_rad);
        key(f, "noise_translation_mm");
        mdq_json_number(f, rr->noise_translation);
        key(f, "outliers");
        fprintf(f, "%d", (int)rr->n_outliers);
        key(f, "observability");
        mdq_json_string(f, obs[rr->observability]);
        key(f, "observability_message");
        mdq_json_string(f, rr->message);
        key(f, "suggested_axis");
        mdq_json_array(f, rr->suggested_axis, 3);
        key(f, "max_relative_rotation_rad");
        mdq_json_number(f, rr->max_relative_rotation_rad);
        key(f, "closed_form_dual_quaternion");
        mdq_json_array(f, rr->X_closed_form, 8);
        fputs(",\n  \"samples_detail\": [", f);
        for (int32_t i = 0; i < rr->n_samples; i++) {
            fprintf(f, "%s\n    {\"line\": %ld, \"rotation_rad\": ", i ? "," : "", lines[i]);
            mdq_json_number(f, detail[i].rotation_rad);
            fputs(", \"translation_mm\": ", f);
            mdq_json_number(f, detail[i].translation);
            fprintf(f, ", \"outlier\": %s}", detail[i].outlier ? "true" : "false");
        }
        fputs("\n  ]", f);
    }
    fputs("\n}\n", f);
}

static int finite_all(const double *v, int n) { return mdq_json_all_finite(v, n); }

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
    store sto = {{MDQ_EYE_TO_HAND, NULL, 0, 0}, NULL, NULL, 0};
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
        if (o.refined &&
            store_add(&sto, &o, T_robot_ee, T_cam_target, err_line, why, sizeof why) != 0) {
            err = why;
            break;
        }
        samples++;
    }
    int code = 0;
    mdq_refine_detail *detail = NULL;
    mdq_refine_result rr;
    if (err) {
        code = fail(file, err_line, "%s", err);
        goto done;
    }
    mdq_he_options opt;
    mdq_he_options_default(&opt);
    opt.max_iterations = o.iterations;
    mdq_status s = mdq_he_solve(&st, &opt, &res);
    if (s == MDQ_E_TOO_FEW) {
        code = fail(file, 0, "too few samples: %ld rows, at least 3 are needed", samples);
        goto done;
    }
    /* refined judges observability itself (it may still start from the two-stage answer
       and flag the data weak); the closed form alone stops here */
    if (s == MDQ_E_DEGENERATE && !o.refined) {
        code = fail(file, 0, "degenerate motion (%s): %s", mdq_status_name(s), mdq_status_str(s));
        goto done;
    }
    if (s != MDQ_OK && s != MDQ_E_DEGENERATE) {
        code = fail(file, 0, "solve failed (%s): %s", mdq_status_name(s), mdq_status_str(s));
        goto done;
    }
    int cf_ok = s == MDQ_OK;   /* else residual and condition are written as null */
    const double *X = res.dq;
    if (o.refined) {
        detail = malloc((size_t)(sto.buf.n > 0 ? sto.buf.n : 1) * sizeof *detail);
        if (!detail) {
            code = fail(file, 0, "out of memory");
            goto done;
        }
        s = mdq_refine_solve(&sto.buf, NULL, &rr, detail);
        if (s == MDQ_E_DEGENERATE) {
            code = fail(file, 0, "degenerate motion (%s): %s; rotate about robot axis "
                        "[%.3f %.3f %.3f]", mdq_status_name(s), rr.message,
                        rr.suggested_axis[0], rr.suggested_axis[1], rr.suggested_axis[2]);
            goto done;
        }
        if (s != MDQ_OK) {
            code = fail(file, 0, "refinement failed (%s): %s", mdq_status_name(s),
                        mdq_status_str(s));
            goto done;
        }
        X = rr.X;
        if (!finite_all(&rr.sigma_rotation_rad, 1) || !finite_all(&rr.sigma_translation, 1) ||
            !finite_all(&rr.rms_rotation_rad, 1) || !finite_all(&rr.rms_translation, 1)) {
            code = fail(file, 0, "refinement produced a non-finite value");
            goto done;
        }
    }
    double T[16];
    if ((s = mdq_dq_to_matrix4(X, T)) != MDQ_OK) {
        code = fail(file, 0, "result conversion failed: %s", mdq_status_str(s));
        goto done;
    }
    if (!finite_all(X, 8) || !finite_all(T, 16) || !finite_all(res.eigenvalues, 4) ||
        (cf_ok && (!finite_all(&res.residual, 1) || !finite_all(&res.condition, 1) ||
                   !finite_all(&res.residual_rotation, 1) ||
                   !finite_all(&res.residual_translation, 1)))) {
        code = fail(file, 0, "solve produced a non-finite value");
        goto done;
    }
    {
        const char *outname = o.output ? o.output : "<stdout>";
        FILE *out = o.output ? fopen(o.output, "w") : stdout;
        if (!out) {
            code = fail(outname, 0, "cannot open for writing: %s", strerror(errno));
            goto done;
        }
        write_result(out, &o, samples, cf_ok ? &res : NULL, res.eigenvalues,
                     o.refined ? &rr : NULL, detail, sto.lines, X);
        int bad = ferror(out);
        if ((out == stdout ? fflush(out) : fclose(out)) != 0) bad = 1;
        if (bad) code = fail(outname, 0, "write error");
    }
done:
    mdq_csv_close(&r);
    if (in != stdin) fclose(in);
    free(detail);
    free(sto.storage);
    free(sto.lines);
    return code;
}
