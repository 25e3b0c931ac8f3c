/* mdqpy.c - the Python package's C entry point (contract: mdqpy.h). */
#include "mdqpy.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "judge.h"
#include "judge_4dof.h"
#include "judge_json.h"
#include "mdq.h"

static void say(char *err, size_t err_len, const char *fmt, const char *a, long i)
{
    if (!err || err_len == 0) return;
    if (i >= 0) snprintf(err, err_len, fmt, i, a);
    else snprintf(err, err_len, fmt, a);
}

/* "mm" -> 1, "m" -> 1000 (mdq-calibrate --units); 0 for anything else. */
static double unit_scale(const char *v)
{
    return !v ? 0.0 : strcmp(v, "mm") == 0 ? 1.0 : strcmp(v, "m") == 0 ? 1000.0 : 0.0;
}

const char *mdqpy_version(void) { return MDQ_VERSION; }

void mdqpy_free(char *p) { free(p); }

/* One sample as mdq-calibrate's read_row builds it: t scaled to mm, then the dual
   quaternion, then the optional inversion. NULL or the reason. */
static const char *pose(const double q[4], const double t_in[3], double scale, int invert,
                        double dest[8])
{
    double t[3] = {t_in[0] * scale, t_in[1] * scale, t_in[2] * scale};
    mdq_status s = mdq_dq_from_qt(q, t, dest);
    if (s != MDQ_OK) return mdq_status_str(s);
    if (invert) mdq_dq_conj(dest, dest);
    return NULL;
}

/* The options, checked as mdq-calibrate's parse_args checks them, into jo and the unit
   scales; 0 or -2 (err set). */
static int parse_options(const char *setup, const char *method, int iterations,
                         const char *outliers, double outlier_threshold,
                         const char *robot_units, const char *cam_units, int invert_robot,
                         int invert_cam, res_judge_options *jo, double scale[2], char *err,
                         size_t err_len)
{
    res_judge_options_default(jo);
    if (!setup || mdq_setup_parse(setup, &jo->setup) != MDQ_OK) {
        say(err, err_len, "unknown setup '%s' (eye-to-hand or eye-in-hand)", setup ? setup : "",
            -1);
        return -2;
    }
    if (method && strcmp(method, "refined") == 0) jo->refined = 1;
    else if (method && strcmp(method, "mdq") == 0) jo->refined = 0;
    else {
        say(err, err_len, "unknown method '%s' (refined or mdq)", method ? method : "", -1);
        return -2;
    }
    if (iterations < 0 || iterations > 1000) {
        say(err, err_len, "%s", "bad iterations (0 to 1000)", -1);
        return -2;
    }
    jo->iterations = iterations;
    if (outliers && strcmp(outliers, "auto") == 0) jo->outliers = 1;
    else if (outliers && strcmp(outliers, "off") == 0) jo->outliers = 0;
    else {
        say(err, err_len, "unknown outliers '%s' (auto or off)", outliers ? outliers : "", -1);
        return -2;
    }
    if (!(outlier_threshold >= 1.0 && outlier_threshold <= 1000.0)) {
        say(err, err_len, "%s", "bad outlier_threshold (1 to 1000 robust sigmas)", -1);
        return -2;
    }
    jo->outlier_threshold = outlier_threshold;
    scale[0] = unit_scale(robot_units);
    scale[1] = unit_scale(cam_units);
    if (scale[0] == 0.0 || scale[1] == 0.0) {
        const char *bad = scale[0] == 0.0 ? robot_units : cam_units;
        say(err, err_len, "unknown units '%s' (mm or m)", bad ? bad : "", -1);
        return -2;
    }
    jo->robot_units = scale[0] == 1.0 ? "mm" : "m";
    jo->cam_units = scale[1] == 1.0 ? "mm" : "m";
    jo->invert_robot = invert_robot != 0;
    jo->invert_cam = invert_cam != 0;
    return 0;
}

/* The four-axis options into jo->dof and jo->gauge, checked as mdq-calibrate's
   check_4dof_options checks --dof, --fix-axis, --touch and their sigmas (judge_4dof.c
   parses the values); 0 or -2 (err set). */
static int parse_4dof(int dof, const char *fix_axis, double fix_sigma, const char *touch,
                      double touch_sigma, res_judge_options *jo, char *err, size_t err_len)
{
    char why[400];
    if (dof != 0 && dof != 4 && dof != 6) {
        say(err, err_len, "%s", "bad dof (4, 6, or None: detected from the data)", -1);
        return -2;
    }
    jo->dof = dof;
    if (fix_axis && touch) {
        say(err, err_len, "%s", "fix_axis or touch: one measurement, not both", -1);
        return -2;
    }
    if ((fix_axis && res_4dof_parse_fix(fix_axis, &jo->gauge, why, sizeof why) != 0) ||
        (touch && res_4dof_parse_touch(touch, &jo->gauge, why, sizeof why) != 0)) {
        say(err, err_len, fix_axis ? "bad fix_axis: %s" : "bad touch: %s", why, -1);
        return -2;
    }
    const char *bad = NULL;
    if (!isnan(fix_sigma) && !(fix_sigma >= 0 && fix_sigma <= 1000))
        bad = "bad fix_axis_sigma_mm (0 to 1000 mm)";
    else if (!isnan(touch_sigma) && !(touch_sigma >= 0 && touch_sigma <= 1000))
        bad = "bad touch_sigma_mm (0 to 1000 mm)";
    else if (!isnan(fix_sigma) && !fix_axis) bad = "fix_axis_sigma_mm goes with fix_axis";
    else if (!isnan(touch_sigma) && !touch) bad = "touch_sigma_mm goes with touch";
    else if (touch && jo->setup != MDQ_EYE_IN_HAND)
        bad = "touch is for eye-in-hand (the board fixed in the cell, its origin touched with "
              "the tool); eye-to-hand, measure a length: fix_axis=(\"X\", mm) or (\"Y\", mm)";
    else if (dof == 6 && (fix_axis || touch))
        bad = "fix_axis and touch are for four-axis data: not with dof=6";
    else if ((dof == 4 || fix_axis || touch) && !jo->refined)
        bad = "dof=4, fix_axis and touch need method=\"refined\" (the four-axis model; the "
              "closed form has none)";
    if (bad) {
        say(err, err_len, "%s", bad, -1);
        return -2;
    }
    jo->gauge.sigma = touch ? (isnan(touch_sigma) ? 0.5 : touch_sigma)
                            : (isnan(fix_sigma) ? 0.0 : fix_sigma);
    return 0;
}

/* The judge over n checked samples into *json (malloc'd); the judge's exit code, or -1. */
static int judge_samples(res_judge_options *jo, const double scale[2], long n,
                         const double *q_robot_ee, const double *t_robot_ee,
                         const double *q_cam_target, const double *t_cam_target,
                         const long *lines, char **json, char *err, size_t err_len)
{
    /* the samples: the closed form's accumulator and the refinement's buffer, as in
       mdq-calibrate (--method mdq stores the first MDQPY_DIAG_CAP for the diagnosis) */
    long cap = jo->refined ? n : (n < MDQPY_DIAG_CAP ? n : MDQPY_DIAG_CAP);
    mdq_he_state *st = malloc(sizeof *st);
    mdq_refine_sample *storage = cap > 0 ? malloc((size_t)cap * sizeof *storage) : NULL;
    mdq_refine_detail *detail = malloc((size_t)(cap > 0 ? cap : 1) * sizeof *detail);
    res_judgement *j = malloc(sizeof *j);
    mdq_refine_holdout_sample *hod = malloc((size_t)(cap > 0 ? cap : 1) * sizeof *hod);
    long *labels = lines && cap > 0 ? malloc((size_t)cap * sizeof *labels) : NULL;
    char *text = NULL;
    size_t text_len = 0;
    FILE *out = NULL;
    int rc = -1;
    mdq_refine_buffer buf;
    if (!st || (cap > 0 && !storage) || !detail || !j || !hod ||
        (lines && cap > 0 && !labels)) {
        say(err, err_len, "%s", "out of memory", -1);
        goto done;
    }
    mdq_he_init(st, jo->setup);
    if (cap > 0) mdq_refine_init(&buf, jo->setup, storage, (int32_t)cap);
    for (long i = 0; i < n; i++) {
        double E[8], C[8];
        const char *why;
        if ((why = pose(q_robot_ee + 4 * i, t_robot_ee + 3 * i, scale[0], jo->invert_robot,
                        E))) {
            say(err, err_len, "sample %ld: robot pose: %s", why, i);
            goto done;
        }
        if ((why = pose(q_cam_target + 4 * i, t_cam_target + 3 * i, scale[1], jo->invert_cam,
                        C))) {
            say(err, err_len, "sample %ld: camera pose: %s", why, i);
            goto done;
        }
        mdq_status s = mdq_he_add_sample(st, E, C);
        if (s == MDQ_OK && i < cap) s = mdq_refine_add(&buf, E, C);
        if (s != MDQ_OK) {
            say(err, err_len, "sample %ld: sample rejected: %s", mdq_status_str(s), i);
            goto done;
        }
        if (labels && i < cap) labels[i] = lines[i];
    }
    jo->lines = labels; /* the change point's message names the line, as mdq-calibrate */
    jo->holdout_detail = hod;
    res_judge_run(jo, st, cap > 0 ? &buf : NULL, detail, j);

    out = open_memstream(&text, &text_len);
    if (!out) {
        say(err, err_len, "%s", "out of memory", -1);
        goto done;
    }
    fputs("{\n", out);
    res_json_write_judgement(out, "  ", jo, j, detail, labels, NULL);
    fputs("\n}\n", out);
    int bad = ferror(out);
    if (fclose(out) != 0 || bad || !text) {
        say(err, err_len, "%s", "out of memory writing the result", -1);
        free(text);
        text = NULL;
        goto done;
    }
    *json = text;
    rc = res_judge_exit_code(j->status);
    if (rc != 0 && err && err_len) snprintf(err, err_len, "%s", j->message);
done:
    free(hod);
    free(labels);
    free(j);
    free(detail);
    free(storage);
    free(st);
    return rc;
}

int mdqpy_calibrate_4dof(const char *setup, const char *method, int iterations,
                         const char *outliers, double outlier_threshold,
                         const char *robot_units, const char *cam_units, int invert_robot,
                         int invert_cam, long n, const double *q_robot_ee,
                         const double *t_robot_ee, const double *q_cam_target,
                         const double *t_cam_target, const long *lines, int dof,
                         const char *fix_axis, double fix_axis_sigma_mm, const char *touch,
                         double touch_sigma_mm, char **json, char *err, size_t err_len)
{
    if (err && err_len) err[0] = 0;
    if (!json) {
        say(err, err_len, "%s", "json output pointer is NULL", -1);
        return -2;
    }
    *json = NULL;
    res_judge_options jo;
    double scale[2];
    if (parse_options(setup, method, iterations, outliers, outlier_threshold, robot_units,
                      cam_units, invert_robot, invert_cam, &jo, scale, err, err_len) != 0 ||
        parse_4dof(dof, fix_axis, fix_axis_sigma_mm, touch, touch_sigma_mm, &jo, err,
                   err_len) != 0)
        return -2;
    if (n < 0 || n > MDQPY_MAX_SAMPLES) {
        say(err, err_len, "%s", "bad number of samples (0 to 100000000)", -1);
        return -2;
    }
    if (n > 0 && (!q_robot_ee || !t_robot_ee || !q_cam_target || !t_cam_target)) {
        say(err, err_len, "%s", "a sample array is NULL", -1);
        return -2;
    }
    return judge_samples(&jo, scale, n, q_robot_ee, t_robot_ee, q_cam_target, t_cam_target,
                         lines, json, err, err_len);
}

int mdqpy_calibrate(const char *setup, const char *method, int iterations, const char *outliers,
                    double outlier_threshold, const char *robot_units, const char *cam_units,
                    int invert_robot, int invert_cam, long n, const double *q_robot_ee,
                    const double *t_robot_ee, const double *q_cam_target,
                    const double *t_cam_target, const long *lines, char **json, char *err,
                    size_t err_len)
{
    return mdqpy_calibrate_4dof(setup, method, iterations, outliers, outlier_threshold,
                                robot_units, cam_units, invert_robot, invert_cam, n, q_robot_ee,
                                t_robot_ee, q_cam_target, t_cam_target, lines, 0, NULL, NAN,
                                NULL, NAN, json, err, err_len);
}
