/* judge_scale.c - the camera scale in the judge (contract: judge_scale.h). */
#include "judge_scale.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *res_judge_scale_name(res_judge_scale s)
{
    return s == RES_JUDGE_SCALE_ESTIMATE ? "estimate"
         : s == RES_JUDGE_SCALE_FIXED    ? "fixed"
                                         : "check";
}

int res_judge_scale_parse(const char *name, res_judge_scale *out)
{
    static const res_judge_scale all[] = {RES_JUDGE_SCALE_CHECK, RES_JUDGE_SCALE_ESTIMATE,
                                          RES_JUDGE_SCALE_FIXED};
    if (!name || !out) return -1;
    for (int k = 0; k < 3; k++)
        if (strcmp(name, res_judge_scale_name(all[k])) == 0) {
            *out = all[k];
            return 0;
        }
    return -1;
}

static void refine_options(const res_judge_options *o, mdq_refine_options *ropt)
{
    mdq_refine_options_default(ropt);
    ropt->outlier_threshold = o->outliers ? o->outlier_threshold : 0.0;
}

/* check: the one-step estimate at s = 1; when it is beyond RES_SCALE_MIN_REL the converged
   one (its sigma is the honest one: at s = 1 the noise estimate carries the scale's bias)
   and X's measured shift, on scratch memory so that j's solve stays s = 1's. */
/* The gauge of a four-axis solve (judge_4dof.c's: o's measurement, or none). */
static const mdq_refine_gauge *gauge_of(const res_judge_options *o)
{
    return o->gauge.fix != MDQ_REFINE_FIX_NONE ? &o->gauge : NULL;
}

/* The scale step and the solve with s free on j's kind of fit: six-axis, or four-axis with
   the same gauge row (mdq_refine_scale_4dof). */
static mdq_status step(const res_judge_options *o, const mdq_refine_buffer *buf,
                       const mdq_refine_options *ropt, const mdq_refine_detail *detail,
                       const res_judgement *j, mdq_refine_scale_result *sc)
{
    return j->four_axis ? mdq_refine_scale_4dof(buf, ropt, gauge_of(o), &j->rr, detail, sc)
                        : mdq_refine_scale(buf, ropt, &j->rr, detail, sc);
}

static mdq_status solve_free(const res_judge_options *o, const mdq_refine_buffer *buf,
                             const mdq_refine_options *ropt, const res_judgement *j,
                             mdq_refine_result *rr, mdq_refine_detail *det,
                             mdq_refine_scale_result *sc)
{
    return j->four_axis ? mdq_refine_solve_scale_4dof(buf, ropt, gauge_of(o), rr, det, sc)
                        : mdq_refine_solve_scale(buf, ropt, rr, det, sc);
}

/* Four-axis: 1 (and j->scale_unobservable set) when the stations do not fix s: the solve
   failed (st) or sigma_s > RES_SCALE_OBSERVABLE_SIGMA. Six-axis: 0 (as before). */
static int unobservable(res_judgement *j, mdq_status st, double sigma)
{
    if (!j->four_axis) return 0;
    if (st == MDQ_OK && sigma > 0.0 && sigma <= RES_SCALE_OBSERVABLE_SIGMA) return 0;
    j->scale_unobservable = st == MDQ_OK && isfinite(sigma) && sigma > 0.0 ? sigma : 1.0;
    j->have_scale = 0;
    return 1;
}

static void check(const res_judge_options *o, const mdq_refine_buffer *buf,
                  const mdq_refine_options *ropt, mdq_refine_detail *detail, res_judgement *j)
{
    mdq_refine_scale_result sc;
    memset(&sc, 0, sizeof sc);
    mdq_status st = step(o, buf, ropt, detail, j, &sc);
    if (unobservable(j, st, sc.camera_scale_sigma) || st != MDQ_OK) return;
    j->have_scale = 1;
    j->camera_scale = sc.camera_scale;
    j->camera_scale_sigma = sc.camera_scale_sigma;
    j->scale_shift_mm = sc.shift_translation;
    if (!(fabs(sc.camera_scale - 1.0) > RES_SCALE_MIN_REL)) return;
    mdq_refine_detail *det = malloc((size_t)buf->n * sizeof *det);
    mdq_refine_result *rr = malloc(sizeof *rr);
    if (det && rr && solve_free(o, buf, ropt, j, rr, det, &sc) == MDQ_OK &&
        rr->camera_scale_sigma > 0.0 && !unobservable(j, MDQ_OK, rr->camera_scale_sigma)) {
        j->camera_scale = rr->camera_scale;
        j->camera_scale_sigma = rr->camera_scale_sigma;
        j->scale_shift_mm = sc.shift_translation;
    }
    free(det);
    free(rr);
}

/* Four-axis estimate: 1 when the stations fix s (then solved in place by the caller), else
   0 with X, Y, rr and detail left at s = 1's and j->scale_unobservable set. */
static int estimate_4dof(const res_judge_options *o, const mdq_refine_buffer *buf,
                         const mdq_refine_options *ropt, mdq_refine_detail *detail,
                         res_judgement *j)
{
    mdq_refine_scale_result sc;
    memset(&sc, 0, sizeof sc);
    mdq_status st = step(o, buf, ropt, detail, j, &sc); /* before sc is read */
    return !unobservable(j, st, sc.camera_scale_sigma);
}

void res_scale_solve(const res_judge_options *o, const mdq_refine_buffer *buf,
                     mdq_refine_detail *detail, res_judgement *j)
{
    mdq_refine_options ropt;
    if (o->scale == RES_JUDGE_SCALE_FIXED || !j->have_refined || !j->rr.sigma_valid || !buf) return;
    refine_options(o, &ropt);
    if (o->scale == RES_JUDGE_SCALE_CHECK) {
        check(o, buf, &ropt, detail, j);
        return;
    }
    mdq_refine_scale_result sc;
    if (j->four_axis && !estimate_4dof(o, buf, &ropt, detail, j)) return;
    mdq_status s = solve_free(o, buf, &ropt, j, &j->rr, detail, &sc);
    j->refine_status = s;
    j->have_refined = s == MDQ_OK;
    if (!j->have_refined) {
        j->have_x = 0;
        return;
    }
    memcpy(j->X, j->rr.X, sizeof j->X);
    memcpy(j->Y, j->rr.Y, sizeof j->Y);
    j->have_scale = j->rr.camera_scale_sigma > 0.0;
    j->camera_scale = j->rr.camera_scale;
    j->camera_scale_sigma = j->rr.camera_scale_sigma;
    j->scale_shift_mm = sc.shift_translation;
}

/* Four-axis stations that do not fix s: the estimate refused (weak, X at s = 1); 1 when set. */
static int unobservable_verdict(const res_judge_options *o, res_judgement *j)
{
    if (o->scale != RES_JUDGE_SCALE_ESTIMATE || !(j->scale_unobservable > 0.0)) return 0;
    char sig[24] = ""; /* " (sigma 1.3 %)": short enough that the sentence fits message */
    if (j->scale_unobservable < 1.0)
        snprintf(sig, sizeof sig, " (sigma %.2g %%)", 100.0 * j->scale_unobservable);
    j->status = RES_JUDGE_WEAK;
    snprintf(j->message, sizeof j->message,
             "--scale estimate: the camera scale is not observable from these stations%s: "
             "with every rotation about one axis only the x/y travel across the axis and the "
             "z travel along it fix it (along the axis a scale error is indistinguishable "
             "from the unobservable length); X is solved with the scale 1: move further "
             "across the axis, or measure the printed board and use --scale fixed",
             sig);
    return 1;
}

int res_scale_verdict(const res_judge_options *o, res_judgement *j)
{
    if (unobservable_verdict(o, j)) return 1;
    double s = j->camera_scale, ds = fabs(s - 1.0);
    if (o->scale != RES_JUDGE_SCALE_CHECK || !j->have_scale || !(s > 0.0)) return 0;
    if (!(ds > RES_SCALE_SIGMAS * j->camera_scale_sigma) || !(ds > RES_SCALE_MIN_REL)) return 0;
    /* s t_cam matches the robot: the camera's translations are 1/s of what they should be */
    double pct = 100.0 * fabs(1.0 / s - 1.0), sig = 100.0 * j->camera_scale_sigma / (s * s);
    j->status = RES_JUDGE_WEAK;
    snprintf(j->message, sizeof j->message,
             "camera translations are %.2g %% +- %.1g %% %s than the robot's: measure the "
             "printed board (tagSize) or check the intrinsics; --scale estimate solves with "
             "the scale free (X moves by %.1f mm)",
             pct, sig, s < 1.0 ? "larger" : "smaller", j->scale_shift_mm);
    return 1;
}
