/* judge_json.c - a judged result as JSON members (contract: judge_json.h). */
#include "judge_json.h"

#include <math.h>
#include <string.h>

#include "json.h"
#include "judge_scale.h"
#include "judge_4dof.h"

typedef struct {
    FILE *f;
    const char *indent;
    int n;             /* members written so far */
    const long *lines; /* sample labels (nullable) */
    const int64_t *utimes;
    const mdq_refine_holdout_sample *ho; /* per-sample held-out errors (nullable) */
} writer;

static void key(writer *w, const char *name)
{
    fprintf(w->f, "%s%s", w->n++ ? ",\n" : "", w->indent);
    res_json_string(w->f, name);
    fputs(": ", w->f);
}

static void k_str(writer *w, const char *name, const char *v)
{
    key(w, name);
    res_json_string(w->f, v);
}

static void k_num(writer *w, const char *name, double v, int valid)
{
    key(w, name);
    if (valid) res_json_number(w->f, v);
    else fputs("null", w->f);
}

static void k_arr(writer *w, const char *name, const double *v, int n, int valid)
{
    key(w, name);
    if (valid) res_json_array(w->f, v, n);
    else fputs("null", w->f);
}

static void k_int(writer *w, const char *name, long long v)
{
    key(w, name);
    fprintf(w->f, "%lld", v);
}

static void k_bool(writer *w, const char *name, int v)
{
    key(w, name);
    fputs(v ? "true" : "false", w->f);
}

/* Stored sample i's label: its input line, else its utime, else i. */
static void sample_label(const writer *w, int32_t i)
{
    if (w->lines) fprintf(w->f, "%ld", w->lines[i]);
    else if (w->utimes) fprintf(w->f, "%lld", (long long)w->utimes[i]);
    else fprintf(w->f, "%ld", (long)i);
}

/* What was solved, from what, and the verdict. */
static void w_verdict(writer *w, const res_judge_options *o, const res_judgement *j)
{
    int units_same = strcmp(o->robot_units, o->cam_units) == 0;
    k_str(w, "setup", mdq_setup_name(o->setup));
    k_str(w, "transform", res_judge_transform_name(o->setup));
    k_str(w, "Y_transform", res_judge_y_name(o->setup));
    k_str(w, "method", o->method ? o->method : o->refined ? "refined" : "mdq");
    k_str(w, "units_in", units_same ? o->robot_units : "mixed");
    k_str(w, "robot_units", o->robot_units);
    k_str(w, "cam_units", o->cam_units);
    k_bool(w, "invert_robot", o->invert_robot);
    k_bool(w, "invert_cam", o->invert_cam);
    k_int(w, "samples", (long long)j->samples);
    k_str(w, "status", res_judge_status_name(j->status));
    k_str(w, "message", j->message);
}

/* X as a dual quaternion, its rotation, translation and 4x4 matrix; Y when refined. */
static void w_pose(writer *w, const res_judgement *j)
{
    int x = j->have_x;
    double t[3] = {0, 0, 0}, T[16] = {0};
    if (x) {
        mdq_dq_translation(j->X, t);
        mdq_dq_to_matrix4(j->X, T);
    }
    k_arr(w, "dual_quaternion", j->X, 8, x);
    k_arr(w, "rotation_quaternion", j->X, 4, x);
    k_arr(w, "translation_mm", t, 3, x);
    key(w, "matrix");
    if (x) {
        fputs("[\n", w->f);
        for (int r = 0; r < 4; r++) {
            fprintf(w->f, "%s  ", w->indent);
            res_json_array(w->f, T + 4 * r, 4);
            fputs(r < 3 ? ",\n" : "\n", w->f);
        }
        fprintf(w->f, "%s]", w->indent);
    } else {
        fputs("null", w->f);
    }
    if (j->have_refined) k_arr(w, "Y_dual_quaternion", j->Y, 8, 1);
}

/* Residuals, conditioning and the error bars. */
static void w_fit(writer *w, const res_judgement *j)
{
    int rf = j->have_refined, cf = j->he_status == MDQ_OK;
    k_num(w, "residual", j->he.residual, cf);
    k_num(w, "residual_rotation_rad", rf ? j->rr.rms_rotation_rad : j->he.residual_rotation_rad,
          rf || cf);
    k_num(w, "residual_translation_mm", rf ? j->rr.rms_translation : j->he.residual_translation,
          rf || cf);
    k_num(w, "condition", j->he.condition, cf);
    k_arr(w, "eigenvalues", j->he.eigenvalues, 4, res_json_all_finite(j->he.eigenvalues, 4));
    k_int(w, "iterations", rf ? j->rr.iterations : j->he.iterations);
    int sig = rf && j->rr.sigma_valid && res_json_all_finite(&j->rr.sigma_rotation_rad, 1) &&
              res_json_all_finite(&j->rr.sigma_translation, 1);
    k_num(w, "sigma_rotation_rad", j->rr.sigma_rotation_rad, sig);
    k_num(w, "sigma_translation_mm", j->rr.sigma_translation, sig);
}

/* Refined only: the in-sample prediction errors' maxima, the held-out error and the change
   point (judge_holdout.h). */
static void w_holdout(writer *w, const res_judgement *j, const mdq_refine_detail *detail)
{
    const res_holdout *h = &j->holdout;
    const mdq_refine_holdout_result *ho = &h->ho;
    double mr = 0.0, mt = 0.0, d = 180.0 / 3.14159265358979323846;
    for (int32_t i = 0; i < j->rr.n_samples; i++)
        if (!detail[i].outlier) {
            mr = fmax(mr, detail[i].rotation_rad);
            mt = fmax(mt, detail[i].translation);
        }
    k_num(w, "residual_max_rotation_deg", mr * d, j->rr.n_inliers > 0);
    k_num(w, "residual_max_translation_mm", mt, j->rr.n_inliers > 0);
    k_int(w, "holdout_stations", h->valid ? ho->n_stations : 0);
    k_num(w, "holdout_rms_mm", ho->rms_translation, h->valid);
    k_num(w, "holdout_rms_deg", ho->rms_rotation_rad * d, h->valid);
    k_num(w, "holdout_max_mm", ho->max_translation, h->valid);
    k_num(w, "holdout_max_deg", ho->max_rotation_rad * d, h->valid);
    k_num(w, "holdout_predicted_rms_mm", ho->predicted_rms_translation, h->valid);
    k_num(w, "holdout_predicted_rms_deg", ho->predicted_rms_rotation_rad * d, h->valid);
    k_num(w, "holdout_limit", h->limit, h->valid);
    key(w, "change_point");
    if (!h->change_valid || !h->cp.found) {
        fputs("null", w->f);
        return;
    }
    fprintf(w->f, "{\"%s\": ", w->lines ? "line" : w->utimes ? "utime" : "index");
    sample_label(w, h->cp.index);
    fputs(", \"rotation_deg\": ", w->f);
    res_json_number(w->f, h->cp.rotation_rad * d);
    fputs(", \"translation_mm\": ", w->f);
    res_json_number(w->f, h->cp.translation);
    fprintf(w->f, ", \"transform\": \"%s\", \"statistic\": ", h->cp.which ? "Y" : "X");
    res_json_number(w->f, h->cp.statistic);
    fputs(", \"threshold\": ", w->f);
    res_json_number(w->f, h->cp.threshold);
    fputs(", \"share\": ", w->f);
    res_json_number(w->f, h->cp.share);
    fputc('}', w->f);
}

/* Refined only: noise, outliers, the pose covariances' fit, stations. */
static void w_refined(writer *w, const res_judge_options *o, const res_judgement *j,
                      const mdq_refine_detail *detail)
{
    const mdq_refine_result *rr = &j->rr;
    int wt = rr->weighted;
    k_num(w, "noise_rotation_rad", rr->noise_rotation_rad, 1);
    k_num(w, "noise_translation_mm", rr->noise_translation, 1);
    k_num(w, "dof_rotation", rr->dof_rotation, 1);
    k_num(w, "dof_translation", rr->dof_translation, 1);
    k_int(w, "outliers", rr->n_outliers);
    key(w, "rejected_lines");
    fputc('[', w->f);
    for (int32_t i = 0, k = 0; i < rr->n_samples; i++)
        if (detail[i].outlier) {
            if (k++) fputs(", ", w->f);
            sample_label(w, i);
        }
    fputc(']', w->f);
    /* per-sample covariances (mdq_refine_add_cov) used or not */
    k_bool(w, "weighted", wt);
    k_int(w, "samples_with_covariance", rr->n_cov);
    k_num(w, "covariance_scale", rr->cov_scale, wt && res_json_all_finite(&rr->cov_scale, 1));
    /* docs/lib/refine.md "Robot noise": the common per-station variances the fit estimated */
    k_num(w, "robot_noise_rotation_rad", rr->robot_noise_rotation_rad,
          wt && res_json_all_finite(&rr->robot_noise_rotation_rad, 1));
    k_num(w, "robot_noise_translation_mm", rr->robot_noise_translation,
          wt && res_json_all_finite(&rr->robot_noise_translation, 1));
    k_num(w, "covariance_scale_model", rr->cov_scale_model,
          wt && res_json_all_finite(&rr->cov_scale_model, 1));
    k_num(w, "covariance_trend", rr->cov_trend, wt && res_json_all_finite(&rr->cov_trend, 1));
    /* docs/lib/refine.md "Repeated robot poses": distinct robot poses, the sigmas' widening */
    k_int(w, "stations", rr->n_stations);
    k_num(w, "repeat_factor_rotation", rr->repeat_factor_rotation,
          res_json_all_finite(&rr->repeat_factor_rotation, 1) && rr->n_stations > 0);
    k_num(w, "repeat_factor_translation", rr->repeat_factor_translation,
          res_json_all_finite(&rr->repeat_factor_translation, 1) && rr->n_stations > 0);
    /* the common factor on the stated covariances (docs/lib/refine.md "Robot noise", k) */
    k_num(w, "covariance_factor", rr->cov_factor, wt && res_json_all_finite(&rr->cov_factor, 1));
    /* the camera scale (judge_scale.h): its mode, the s estimated or used, how far X moves */
    k_str(w, "scale_mode", res_judge_scale_name(o->scale));
    k_num(w, "camera_scale", j->camera_scale, j->have_scale);
    k_num(w, "camera_scale_sigma", j->camera_scale_sigma, j->have_scale);
    k_num(w, "scale_shift_mm", j->scale_shift_mm, j->have_scale);
    w_holdout(w, j, detail);
}

/* Observability (the refinement's when it ran, else the closed form's) and the half-turn
   sign ambiguity. */
static void w_observability(writer *w, const res_judge_options *o, const res_judgement *j)
{
    static const char *const obs_names[] = {"observable", "weak", "degenerate"};
    int rf = j->have_refined;
    int use_rr = o->refined && (rf || j->refine_status == MDQ_E_DEGENERATE);
    mdq_refine_observability obs = use_rr ? j->rr.observability : j->he.observability;
    const char *msg = use_rr ? j->rr.message : j->he.message;
    const double *ax = use_rr ? j->rr.suggested_axis : j->he.suggested_axis;
    double mx = o->refined && rf ? j->rr.max_relative_rotation_rad
                                 : j->he.max_relative_rotation_rad;
    int have_obs = msg != NULL;
    k_str(w, "observability", have_obs ? obs_names[obs] : "unknown");
    k_str(w, "observability_message", have_obs ? msg : "");
    k_arr(w, "suggested_axis", ax, 3, have_obs);
    k_num(w, "max_relative_rotation_rad", mx, have_obs && res_json_all_finite(&mx, 1));
    if (rf) k_arr(w, "closed_form_dual_quaternion", j->rr.X_closed_form, 8, 1);
    int amb = rf ? j->rr.ambiguous : j->he.ambiguous;
    const double *alt = rf ? j->rr.X_alternative : j->he.dq_alternative;
    double ratio = rf ? j->rr.sign_fit_ratio : j->he.sign_fit_ratio;
    k_num(w, "sign_fit_ratio", ratio, ratio > 0.0 && res_json_all_finite(&ratio, 1));
    k_arr(w, "alternative_dual_quaternion", alt, 8, amb && res_json_all_finite(alt, 8));
    if (rf)
        k_num(w, "alternative_cost_gap", j->rr.alternative_cost_gap,
              amb && res_json_all_finite(&j->rr.alternative_cost_gap, 1));
}

/* The convention check as one object on one line. */
static void w_diagnosis(writer *w, const res_judgement *j)
{
    char dmsg[420];
    const mdq_diagnosis *d = &j->diag;
    FILE *f = w->f;
    if (!j->have_diag) snprintf(dmsg, sizeof dmsg, "not checked (fewer than 3 stored samples)");
    else if (j->status == RES_JUDGE_INCONSISTENT) snprintf(dmsg, sizeof dmsg, "%s", j->message);
    else
        snprintf(dmsg, sizeof dmsg,
                 "the given convention fits best (the alternatives "
                 "fit %.0fx worse)",
                 d->fit_ratio > 0.0 ? 1.0 / d->fit_ratio : 0.0);
    key(w, "diagnosis");
    fprintf(f, "{\"convention\": ");
    res_json_string(f, j->convention ? j->convention : "given");
    fputs(", \"fit_ratio\": ", f);
    if (j->have_diag) res_json_number(f, d->fit_ratio);
    else fputs("null", f);
    fputs(", \"scale\": ", f);
    if (j->have_diag) res_json_number(f, d->scale);
    else fputs("null", f);
    fputs(", \"best\": ", f);
    res_json_string(f, j->have_diag ? mdq_diag_convention_name(d->best) : "unknown");
    fputs(", \"message\": ", f);
    res_json_string(f, dmsg);
    fputc('}', f);
}

/* Refined only: each stored sample's residual and outlier flag. */
static void w_samples_detail(writer *w, const res_judgement *j, const mdq_refine_detail *detail)
{
    FILE *f = w->f;
    const char *label = w->lines ? "line" : w->utimes ? "utime" : "index";
    key(w, "samples_detail");
    fputc('[', f);
    for (int32_t i = 0; i < j->rr.n_samples; i++) {
        fprintf(f, "%s\n%s  {\"%s\": ", i ? "," : "", w->indent, label);
        sample_label(w, i);
        fputs(", \"rotation_rad\": ", f);
        res_json_number(f, detail[i].rotation_rad);
        fputs(", \"translation_mm\": ", f);
        res_json_number(f, detail[i].translation);
        fprintf(f, ", \"outlier\": %s", detail[i].outlier ? "true" : "false");
        if (w->ho) { /* the held-out error of the sample (its station left out), deg, mm;
                        null when no held-out error was computed */
            int v = j->holdout.valid;
            fputs(", \"holdout_rotation_deg\": ", f);
            res_json_number(f, v ? w->ho[i].rotation_rad * 57.29577951308232 : NAN);
            fputs(", \"holdout_translation_mm\": ", f);
            res_json_number(f, v ? w->ho[i].translation : NAN);
            fputs(", \"holdout_predicted_mm\": ", f);
            res_json_number(f, v ? w->ho[i].predicted_translation : NAN);
        }
        fputc('}', f);
    }
    fprintf(f, "\n%s]", w->indent);
}

int res_json_write_judgement(FILE *f, const char *indent, const res_judge_options *o,
                             const res_judgement *j, const mdq_refine_detail *detail,
                             const long *lines, const int64_t *utimes)
{
    writer w = {f, indent, 0, lines, utimes, o->holdout_detail};
    w_verdict(&w, o, j);
    w_pose(&w, j);
    w_fit(&w, j);
    if (j->have_refined) w_refined(&w, o, j, detail);
    w_observability(&w, o, j);
    if (res_4dof_json_wanted(o, j)) res_4dof_write_json(f, indent, o, j); /* four-axis */
    w_diagnosis(&w, j);
    if (j->have_refined) w_samples_detail(&w, j, detail);
    return ferror(f) ? -1 : 0;
}
