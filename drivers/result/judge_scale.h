/*
 * judge_scale.h - the camera-scale part of the judge (judge.h): a common factor s on the
 * camera translations (a board printed at 98.6 %, intrinsics from another calibration)
 * estimated by the refinement (lib/refine.h, mdq_refine_scale) and judged here.
 *
 *   check (default)  X as with s = 1; when |s - 1| > RES_SCALE_SIGMAS sigma_s and
 *                    > RES_SCALE_MIN_REL, status weak, the message says how large, how
 *                    sure, what to measure and how far --scale estimate moves X
 *   estimate         X solved with s free (mdq_refine_solve_scale): cov_X and the sigmas
 *                    include the scale's uncertainty; camera_scale names the s used
 *   fixed            s = 1 without the check (the behaviour before the scale existed)
 *
 * One scale: the unit decision (1000x, 25.4x) stays the diagnosis's (mdq_he_diagnose,
 * diagnosis.scale, snapped within 10 %); the percent-level decision uses only the
 * refinement's s. Lengths are millimetres.
 */
#ifndef RES_JUDGE_SCALE_H
#define RES_JUDGE_SCALE_H

#include "judge.h"

#ifdef __cplusplus
extern "C" {
#endif

#define RES_SCALE_SIGMAS  3.0   /* check: |s - 1| beyond this many sigma_s ... */
#define RES_SCALE_MIN_REL 0.003 /* ... and beyond 0.3 %: weak */
/* Four-axis (mdq_refine_scale_4dof, the solve's gauge row): only the variation of the
   camera translations across the stations fixes s (x/y travel across the axis, z travel
   along it; a scale error in their mean along the axis is indistinguishable from the
   unobservable length). sigma_s beyond this: not observable; check gives no number
   (camera_scale null, the four-axis note says so), estimate keeps s = 1 and is weak. */
#define RES_SCALE_OBSERVABLE_SIGMA 0.01

/* "check", "estimate", "fixed". */
const char *res_judge_scale_name(res_judge_scale s);
/* Parse one of those names into *out; 0, or -1 (unknown name or NULL). */
int res_judge_scale_parse(const char *name, res_judge_scale *out);

/* After the refined solve (j->have_refined): estimate (j->rr, X, Y re-solved with s free)
   or measure (check) the camera scale into j->camera_scale, camera_scale_sigma,
   scale_shift_mm, have_scale. detail: the solve's; unchanged by check. */
void res_scale_solve(const res_judge_options *o, const mdq_refine_buffer *buf,
                     mdq_refine_detail *detail, res_judgement *j);
/* check: the verdict (weak, message) when the scale is off; 1 when set. */
int res_scale_verdict(const res_judge_options *o, res_judgement *j);

#ifdef __cplusplus
}
#endif
#endif /* RES_JUDGE_SCALE_H */
