/*
 * judge_4dof.h - the judge's four-axis part (judge.h; the geometry: docs/four-axis.md).
 *
 * A four-axis robot (SCARA, delta, palletiser) rotates its tool about one axis only: X's
 * rotation and X's translation across that axis are observable, one length is not
 * (eye-to-hand X's translation along rotation_axis against Y's along the tool axis;
 * eye-in-hand X's along the tool axis against Y's along rotation_axis). The judge solves
 * such data with mdq_refine_solve_4dof when the refined solve reports dof 4 (or
 * res_judge_options.dof is 4) and judges it:
 *   partial       no measurement (gauge FIX_NONE): Y's along-axis component set to 0 (the
 *                 convention), X's along-axis component a guess; the message names the axis
 *                 and the two fixes (--fix-axis, --touch)                          (exit 3)
 *   ok            one measurement fixed it (--fix-axis X=MM | Y=MM, --touch)          (exit 0)
 *   weak          the touch check (the touched origin across the axis) disagrees by more
 *                 than RES_4DOF_TOUCH_SIGMAS sigma                                  (exit 0)
 *   inconsistent  the axes of the first and second half of the stations differ by more
 *                 than RES_4DOF_HALVES_SIGMAS sigma and RES_4DOF_HALVES_MIN_DEG (a joint not
 *                 really fixed), or the measurement puts the tool-side component (the
 *                 board's or camera's offset from the flange along the tool axis) beyond
 *                 RES_4DOF_TOOL_OFFSET_MAX_MM (a wrong sign, unit or frame)           (exit 3)
 *   failed        a measurement given for six-axis data (every component is observable:
 *                 refused, not used as a constraint), --touch eye-to-hand, or the closed
 *                 form (--method mdq) on four-axis data (refused: --method refined)  (exit 1)
 *   degenerate    four-axis data whose rotation angles or translations do not determine
 *                 the observable part                                               (exit 1)
 * Lengths are millimetres (the judge's unit).
 */
#ifndef RES_JUDGE_4DOF_H
#define RES_JUDGE_4DOF_H

#include <stdio.h>

#include "judge.h"

#ifdef __cplusplus
extern "C" {
#endif

#define RES_4DOF_TOUCH_SIGMAS 3.0   /* touch check: weak beyond this many sigma */
#define RES_4DOF_HALVES_SIGMAS 3.0  /* axis halves: inconsistent beyond this ... */
#define RES_4DOF_HALVES_MIN_DEG 0.5 /* ... and beyond this angle */
/* |the board's (eye-to-hand) or camera's (eye-in-hand) offset from the TCP along the tool
   axis| beyond this once a measurement is applied: no cell has it */
#define RES_4DOF_TOOL_OFFSET_MAX_MM 1000.0

/* "X=MM" / "Y=MM" (--fix-axis, mdqd fix_axis:; a finite number, |MM| <= 1e6) into g (fix,
   value; sigma untouched): 0, or -1 with why = "'V' is not X=MM or Y=MM (...)" (the caller
   names the option). */
int res_4dof_parse_fix(const char *v, mdq_refine_gauge *g, char *why, size_t n);
/* "x y z" (--touch; spaces or commas between three finite numbers, mm, |.| <= 1e6) into
   g (fix = FIX_TOUCH, touch): 0, or -1 with why. */
int res_4dof_parse_touch(const char *v, mdq_refine_gauge *g, char *why, size_t n);

/* 1 when the four-axis solve is the one to run: o->dof 4, or o->dof 0 (auto) and rr (the
   six-axis refined solve's result) says dof 4. */
int res_4dof_applies(const res_judge_options *o, const mdq_refine_result *rr);

/* mdq_refine_solve_4dof with o->gauge into j->rr (j->four_axis = 1, j->refine_status);
   the caller copies X, Y as for mdq_refine_solve. */
void res_4dof_solve(const res_judge_options *o, const mdq_refine_buffer *buf,
                    const mdq_refine_options *ropt, mdq_refine_detail *detail, res_judgement *j);

/* The four-axis verdicts of the table above, worst first; 1 when one was set (status and
   message), 0 to let the judge go on (a four-axis result with a measurement, or six-axis
   data without a four-axis option). buf, detail: as res_judge_run's (nullable). */
int res_4dof_verdict(const res_judge_options *o, const mdq_refine_buffer *buf,
                     mdq_refine_detail *detail, res_judgement *j);

/* 1 when the JSON carries the four-axis members: the four-axis solve ran, or the caller
   asked for it (o->dof != 0 or a gauge). */
int res_4dof_json_wanted(const res_judge_options *o, const res_judgement *j);

/* The four-axis JSON members, each on its own line after ",\n" + indent (mm, degrees):
   dof, rotation_axis, rotation_axis_sigma_deg, tool_axis, unobservable, unobservable_Y,
   fixed_by, fixed_component, fixed_value_mm, fixed_sigma_mm, x_axis_component_mm,
   y_axis_component_mm, touch_mm, touch_disagreement_mm, touch_disagreement_sigma_mm,
   axis_halves_deg, axis_halves_sigma_deg (null where not known). */
void res_4dof_write_json(FILE *f, const char *indent, const res_judge_options *o,
                         const res_judgement *j);

/* One line for people (format status lines, the report, mdq-emit): "four-axis: rotation
   axis [0 0 1] (base frame), X translation along rotation_axis fixed by --fix-axis
   (842.000 mm)" or "... not fixed (partial)"; "" when j is not four-axis. */
void res_4dof_summary(const res_judge_options *o, const res_judgement *j, char *out, size_t n);

/* The values of res_4dof_write_json's members for a message (mdqd's calibration_axis_t,
   lcmtypes/calibration_axis_t.lcm): solved 1 when the four-axis solve ran; unknown numbers
   -1 (vectors 0), unknown strings "" (static, never NULL). j NULL: not judged yet. */
typedef struct {
    int solved;
    double rotation_axis[3], rotation_axis_sigma_rad, tool_axis[3];
    const char *unobservable, *fixed_by, *fixed_component; /* fixed_by "fix-axis" | "touch" */
    double fixed_value_mm, fixed_sigma_mm, x_axis_component_mm, y_axis_component_mm;
    double touch_disagreement_mm, touch_disagreement_sigma_mm;
} res_4dof_info;
void res_4dof_info_get(const res_judge_options *o, const res_judgement *j, res_4dof_info *out);

#ifdef __cplusplus
}
#endif
#endif /* RES_JUDGE_4DOF_H */
