/* judge.c - solve and judge (contract: judge.h; the JSON of a judgement: judge_json.c). */
#include "judge.h"
#include "judge_scale.h"

#include "judge_4dof.h"

#include <math.h>
#include <stdarg.h>
#include <string.h>

/* Unit plausibility (millimetres): a robot's flange is tens of mm or more from its base
   and a board is more than 10 mm from the camera; nothing in a cell is 100 m away. */
#define UNITS_SMALL_MM 10.0
#define UNITS_LARGE_MM 1e5

const char *res_judge_status_name(res_judge_status s)
{
    switch (s) {
    case RES_JUDGE_OK: return "ok";
    case RES_JUDGE_WEAK: return "weak";
    case RES_JUDGE_AMBIGUOUS: return "ambiguous";
    case RES_JUDGE_INCONSISTENT: return "inconsistent";
    case RES_JUDGE_TOO_FEW: return "too-few";
    case RES_JUDGE_DEGENERATE: return "degenerate";
    case RES_JUDGE_PARTIAL: return "partial";
    default: return "failed";
    }
}

int res_judge_exit_code(res_judge_status s)
{
    if (s == RES_JUDGE_OK || s == RES_JUDGE_WEAK) return 0;
    if (s == RES_JUDGE_AMBIGUOUS || s == RES_JUDGE_INCONSISTENT || s == RES_JUDGE_PARTIAL) return 3;
    return 1;
}

int res_judge_usable(res_judge_status s)
{
    return s == RES_JUDGE_OK || s == RES_JUDGE_WEAK;
}

const char *res_judge_transform_name(mdq_setup setup)
{
    return setup == MDQ_EYE_IN_HAND ? "T_ee_cam" : "T_robot_cam";
}

const char *res_judge_y_name(mdq_setup setup)
{
    return setup == MDQ_EYE_IN_HAND ? "T_robot_target" : "T_ee_target";
}

void res_judge_options_default(res_judge_options *o)
{
    memset(o, 0, sizeof *o);
    o->setup = MDQ_EYE_TO_HAND;
    o->refined = 1;
    o->outliers = 1;
    o->outlier_threshold = 4.0;
    o->robot_units = o->cam_units = "mm";
}

static int finite8(const double v[8])
{
    for (int i = 0; i < 8; i++)
        if (!isfinite(v[i])) return 0;
    return 1;
}

static void say(res_judgement *j, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(j->message, sizeof j->message, fmt, ap);
    va_end(ap);
}

static const char *other_setup(mdq_setup s)
{
    return mdq_setup_name(s == MDQ_EYE_TO_HAND ? MDQ_EYE_IN_HAND : MDQ_EYE_TO_HAND);
}

/* The diagnosis as a verdict; 1 when inconsistent (status and message set). */
static int convention_verdict(const res_judge_options *o, res_judgement *j)
{
    const mdq_diagnosis *d = &j->diag;
    const char *given = mdq_setup_name(o->setup), *other = other_setup(o->setup);
    j->convention = "given";
    if (!j->have_diag) return 0;
    if (d->inconsistent && d->best != MDQ_DIAG_GIVEN) {
        /* inverting the robot side (= the other setup) and inverting the camera side are
           one model with X and Y exchanged: the noise decides which member fits best, and
           when it cannot (best_clear 0) both fixes are named */
        char robot_fix[200], cam_fix[160];
        snprintf(robot_fix, sizeof robot_fix,
                 "pass --setup %s (or, if the setup is right, "
                 "the robot poses are inverted: %s --invert-robot)",
                 other, o->invert_robot ? "drop" : "pass");
        snprintf(cam_fix, sizeof cam_fix,
                 "the camera poses are inverted (camera-in-target "
                 "instead of target-in-camera): %s --invert-cam",
                 o->invert_cam ? "drop" : "pass");
        j->status = RES_JUDGE_INCONSISTENT;
        if (d->best == MDQ_DIAG_INVERT_ROBOT) {
            j->convention = other;
            say(j, "the poses fit --setup %s %.0fx better than %s: %s%s%s", other, d->fit_ratio,
                given, robot_fix, d->best_clear ? "" : "; or else ", d->best_clear ? "" : cam_fix);
        } else {
            j->convention = "invert-cam";
            say(j, "the poses fit %.0fx better if %s%s%s", d->fit_ratio, cam_fix,
                d->best_clear ? "" : "; or else ", d->best_clear ? "" : robot_fix);
        }
        return 1;
    }
    if (d->inconsistent && d->scale_snapped != 1.0) {
        double s = d->scale_snapped;
        j->status = RES_JUDGE_INCONSISTENT;
        j->convention = "scale";
        if (s > 1.0)
            say(j,
                "robot translations look %gx smaller than the camera's (the fit improves "
                "%.0fx with that factor): %s",
                s, d->scale_fit_ratio,
                s == 1000.0 ? "pass --robot-units m (or --cam-units mm)"
                            : "check the units of the robot columns");
        else
            say(j,
                "camera translations look %gx smaller than the robot's (the fit improves "
                "%.0fx with that factor): %s",
                1.0 / s, d->scale_fit_ratio,
                s == 0.001 ? "pass --cam-units m (or --robot-units mm)"
                           : "check the units of the camera columns");
        return 1;
    }
    double rr = d->rms_robot_translation, rc = d->rms_camera_translation;
    if (rr > 0.0 && rc > 0.0 && rr < UNITS_SMALL_MM && rc < UNITS_SMALL_MM) {
        j->status = RES_JUDGE_INCONSISTENT;
        j->convention = "units";
        say(j,
            "every translation is under %g mm (RMS robot %.3g mm, camera %.3g mm): they "
            "look like metres read as millimetres; pass --units m",
            UNITS_SMALL_MM, rr, rc);
        return 1;
    }
    if (rr > UNITS_LARGE_MM || rc > UNITS_LARGE_MM) {
        j->status = RES_JUDGE_INCONSISTENT;
        j->convention = "units";
        say(j,
            "translations are %.0f m (robot RMS) and %.0f m (camera RMS): they look like "
            "millimetres read as metres; pass --units mm",
            rr / 1000.0, rc / 1000.0);
        return 1;
    }
    return 0;
}

/* What the chosen solve says of the motion: the refinement's when it ran, else the closed
   form's. */
typedef struct {
    int refined; /* the refined method ran (o->refined, buffer complete) */
    mdq_refine_observability obs;
    const char *obs_msg; /* never NULL; without a "weak: " / "degenerate: " prefix */
    const double *axis;  /* the suggested axis */
} solve_info;

/* The refined solve when it can run (o->refined and buf holds every sample), else the
   closed form's X; j->X, j->Y, have_x, have_refined, refine_status, rr set. */
static void solve(const res_judge_options *o, const mdq_refine_buffer *buf,
                  mdq_refine_detail *detail, res_judgement *j, solve_info *s)
{
    s->refined = o->refined && buf && (int64_t)buf->n == j->samples;
    if (s->refined) {
        mdq_refine_options ropt;
        mdq_refine_options_default(&ropt);
        ropt.outlier_threshold = o->outliers ? o->outlier_threshold : 0.0;
        if (o->dof != 4) j->refine_status = mdq_refine_solve(buf, &ropt, &j->rr, detail);
        if (res_4dof_applies(o, &j->rr)) res_4dof_solve(o, buf, &ropt, detail, j);
        j->have_refined = j->refine_status == MDQ_OK;
        s->obs = j->rr.observability;
        s->obs_msg = j->rr.message;
        s->axis = j->rr.suggested_axis;
        if (j->have_refined) {
            memcpy(j->X, j->rr.X, sizeof j->X);
            memcpy(j->Y, j->rr.Y, sizeof j->Y);
            j->have_x = finite8(j->X);
        }
    } else {
        s->obs = j->he.observability;
        s->obs_msg = j->he.message;
        s->axis = j->he.suggested_axis;
        if (j->he_status == MDQ_OK) {
            memcpy(j->X, j->he.dq, sizeof j->X);
            j->have_x = finite8(j->X);
        }
    }
    if (!s->obs_msg) s->obs_msg = "";
    if (strncmp(s->obs_msg, "weak: ", 6) == 0) s->obs_msg += 6; /* the status says it */
    else if (strncmp(s->obs_msg, "degenerate: ", 12) == 0) s->obs_msg += 12;
}

/* No usable X: degenerate or failed; 1 when the verdict was set. */
static int no_x_verdict(res_judgement *j, const solve_info *si)
{
    if (j->have_x) return 0;
    mdq_status s = si->refined ? j->refine_status : j->he_status;
    const double *axis = si->axis;
    if (s == MDQ_E_DEGENERATE) {
        /* the library's "...; rotate about suggested_axis" is said once, with the axis */
        char m[300];
        const char *tail = "; rotate about suggested_axis";
        snprintf(m, sizeof m, "%s", si->obs_msg[0] ? si->obs_msg : mdq_status_str(s));
        size_t ml = strlen(m), tl = strlen(tail);
        if (ml > tl && strcmp(m + ml - tl, tail) == 0) m[ml - tl] = 0;
        j->status = RES_JUDGE_DEGENERATE;
        say(j, "degenerate motion: %s; rotate about robot axis [%.3f %.3f %.3f]", m, axis[0],
            axis[1], axis[2]);
    } else {
        j->status = RES_JUDGE_FAILED;
        say(j, "solve failed (%s): %s", mdq_status_name(s == MDQ_OK ? MDQ_E_NONFINITE : s),
            mdq_status_str(s == MDQ_OK ? MDQ_E_NONFINITE : s));
    }
    return 1;
}

/* X found, but the motion limits it: a half-turn sign ambiguity, weak observability or too
   few stations for error bars; 1 when set. (Both pose sides inverted is not judged:
   docs/diagnosis.md says why.) */
static int motion_verdict(res_judgement *j, const solve_info *s)
{
    int ambiguous = s->refined ? j->rr.ambiguous : j->he.ambiguous;
    if (ambiguous) {
        j->status = RES_JUDGE_AMBIGUOUS;
        say(j,
            "two sign choices near half turns fit the data alike (fit ratio %.2f): X may be "
            "a half turn off (alternative_dual_quaternion); add stations whose rotations "
            "from the others are well away from 180 degrees",
            s->refined ? j->rr.sign_fit_ratio : j->he.sign_fit_ratio);
        return 1;
    }
    int no_sigma = s->refined && !j->rr.sigma_valid;
    if (s->obs == MDQ_REFINE_WEAK || no_sigma) {
        j->status = RES_JUDGE_WEAK;
        if (s->obs == MDQ_REFINE_WEAK && no_sigma)
            say(j, "%s; too few stations for error bars: add at least %d more", s->obs_msg,
                j->rr.stations_needed);
        else if (no_sigma)
            say(j, "too few stations for error bars: add at least %d more", j->rr.stations_needed);
        else say(j, "%s", s->obs_msg);
        return 1;
    }
    return 0;
}

/* Weighted refined: j->cov_mismatch and j->cov_scaled (judge.h) from the chi-square per
   dof of the whitened residuals, ~1 +- sqrt(2 / dof) when the stated covariances are
   right; beyond 4 of those the sigmas (from them) are not honest. */
static void covariance_check(res_judgement *j)
{
    const mdq_refine_result *rr = &j->rr;
    if (!rr->weighted || rr->n_inliers <= 2) return;
    /* mixed buffers: cov_scale is over the covariance samples only (lib/mdq.h) */
    /* with the common ("robot") variances of docs/lib/refine.md "Robot noise": the same test on
       the fitted model's scale (stated covariances + the common term; = covariance_scale
       when that term is 0, so the rule is today's there), and its trust check cov_trend:
       the common term explains a camera-only scale above 1 unless either fails. The
       common factor k (cov_factor > 1) is part of that model: stated covariances too
       small by a common factor are then scaled, and the sigmas with them */
    double nc = rr->n_cov < rr->n_inliers ? rr->n_cov : rr->n_inliers;
    double dof = 6.0 * nc - 12.0, c = rr->cov_scale_model, cs = rr->cov_scale;
    int robot = rr->robot_noise_rotation_rad > 0.0 || rr->robot_noise_translation > 0.0 ||
                rr->cov_factor > 1.0;
    if (!robot) c = cs;
    if (dof > 0.0 && isfinite(c) && c > 0.0 && fabs(c - 1.0) > 4.0 * sqrt(2.0 / dof))
        j->cov_mismatch = robot && c > 1.0 ? sqrt(fmax(cs, c)) : sqrt(c);
    if (robot && rr->cov_trend > MDQ_REFINE_COV_TREND_MAX && isfinite(cs) && cs > 1.0)
        j->cov_mismatch = sqrt(cs);
    if (j->cov_mismatch == 0.0 && dof > 0.0 && isfinite(rr->cov_factor) &&
        rr->cov_factor - 1.0 > 4.0 * sqrt(2.0 / dof))
        j->cov_scaled = sqrt(rr->cov_factor);
}

/* Stated pose covariances too small for the residuals: weak; 1 when set. */
static int covariance_verdict(res_judgement *j)
{
    if (!(j->cov_mismatch > 1.0)) return 0;
    j->status = RES_JUDGE_WEAK;
    if (j->rr.robot_noise_rotation_rad > 0.0 || j->rr.robot_noise_translation > 0.0 ||
        j->rr.cov_factor > 1.0)
        say(j,
            "the pose covariances (cov_*) look %.2gx too small for the residuals "
            "(covariance_scale %.3g) and a common per-station error (robot_noise_*) or "
            "factor (covariance_factor) does not explain it (covariance_scale_model %.3g, "
            "covariance_trend %.2g): the "
            "error bars come from them and are too small; check the detector's covariances, "
            "whether many samples share one robot pose's error (interpolate pairing of a "
            "robot that stops at stations: pair with settle), or drop the covariances "
            "(cov_* columns; mdqd --no-pose-covariance)",
            j->cov_mismatch, j->rr.cov_scale, j->rr.cov_scale_model, j->rr.cov_trend);
    else
        say(j,
            "the pose covariances (cov_*) look %.2gx too small for the residuals "
            "(covariance_scale %.3g): the error bars come from them and are too small by "
            "that factor; check the detector's covariances or drop them (cov_* columns; mdqd "
            "--no-pose-covariance)",
            j->cov_mismatch, j->rr.cov_scale);
    return 1;
}

int res_judge_run(const res_judge_options *o, const mdq_he_state *st, const mdq_refine_buffer *buf,
                  mdq_refine_detail *detail, res_judgement *j)
{
    if (!o || !st || !j || (buf && !detail)) return -1;
    memset(j, 0, sizeof *j);
    j->convention = "given";
    mdq_he_options hopt;
    mdq_he_options_default(&hopt);
    hopt.max_iterations = o->iterations;
    j->he_status = mdq_he_solve(st, &hopt, &j->he);
    j->samples = j->he.n_samples + j->he.n_motions;
    if (j->he_status == MDQ_E_TOO_FEW) {
        j->status = RES_JUDGE_TOO_FEW;
        say(j, "too few samples: %lld, at least 3 are needed", (long long)j->samples);
        return 0;
    }
    if (buf && buf->n >= 3 && mdq_he_diagnose(buf, &j->diag) == MDQ_OK) j->have_diag = 1;
    solve_info s;
    solve(o, buf, detail, j, &s);
    if (s.refined) res_scale_solve(o, buf, detail, j);
    /* the held-out error reads the buffer at s = 1: not with the scale free */
    if (j->have_refined && o->scale != RES_JUDGE_SCALE_ESTIMATE)
        res_holdout_run(buf, detail, &j->rr, o->holdout_detail, &j->holdout);
    else res_holdout_none(buf, o->holdout_detail);
    /* the first verdict that applies, worst first */
    if (convention_verdict(o, j) || res_4dof_verdict(o, buf, detail, j) || no_x_verdict(j, &s))
        return 0;
    /* a change inside the set also misleads the motion checks: before them */
    if (!o->streamed &&
        res_holdout_change_verdict(&j->holdout, o->lines, j->message, sizeof j->message)) {
        j->status = RES_JUDGE_INCONSISTENT;
        return 0;
    }
    if (motion_verdict(j, &s)) return 0;
    if (s.refined) covariance_check(j);
    if (covariance_verdict(j) || res_scale_verdict(o, j)) return 0;
    if (!o->streamed && res_holdout_weak_verdict(&j->holdout, j->message, sizeof j->message)) {
        j->status = RES_JUDGE_WEAK;
        return 0;
    }
    j->status = RES_JUDGE_OK;
    say(j, "ok");
    return 0;
}
