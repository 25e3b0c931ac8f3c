/*
 * mdqpy.h - the C entry point of the Python package (python/mdq), in libmdqpy.so.
 *
 * One call does what mdq-calibrate does after reading its CSV: the same libmdq calls
 * (mdq_dq_from_qt, mdq_he_add_sample, mdq_refine_add) and the same judge
 * (drivers/result/judge.h: status, message, diagnosis) and JSON writer, so Python gets
 * mdq-calibrate's fields without a second copy of any decision. libmdqpy.so also exports
 * libmdq itself (mdq_dq_*, mdq_q_*), which the package uses for its DQ conversions.
 *
 * Conventions are lib/mdq.h's: quaternions {w,x,y,z}, T_a_b = pose of b in a; the samples
 * are T_robot_ee,i and T_cam_target,i. Translations are in robot_units / cam_units ("mm"
 * or "m") and scaled to millimetres before the solve, exactly as mdq-calibrate --units;
 * every output length is millimetres. Heap: this front end allocates (the sample buffer,
 * the JSON text); libmdq underneath does not.
 */
#ifndef MDQPY_H
#define MDQPY_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* --method mdq keeps the convention diagnosis to the first MDQPY_DIAG_CAP samples, as
   mdq-calibrate does (its DIAG_CAP). */
#define MDQPY_DIAG_CAP 2048
#define MDQPY_MAX_SAMPLES 100000000L   /* mdq-calibrate's --max-samples upper bound */

/* Calibrate n samples. q_robot_ee / q_cam_target: n x 4 quaternions {w,x,y,z} (row-major,
 * norm within MDQ_UNIT_TOL, normalised); t_robot_ee / t_cam_target: n x 3 translations.
 * setup "eye-to-hand" | "eye-in-hand"; method "refined" | "mdq"; iterations 0..1000 (mdq);
 * outliers "auto" | "off"; outlier_threshold 1..1000 robust sigmas; robot_units /
 * cam_units "mm" | "m"; invert_robot / invert_cam: the poses are given the other way round
 * (T_ee_robot, T_target_cam) and are inverted first (--invert-robot / --invert-cam).
 * lines: nullable, n labels (e.g. CSV line numbers) for rejected_lines / samples_detail
 * ("line"), else the entries carry "index" (0-based).
 * Returns:
 *   -2  a bad option (err says which; *json NULL)            [mdq-calibrate: exit 2]
 *   -1  bad data or out of memory: err is "sample I: reason" or the reason, *json NULL
 *       (I 0-based)                                           [mdq-calibrate: exit 1]
 *   0 / 1 / 3  the judge's exit code (res_judge_exit_code) with *json set: one JSON object,
 *       the fields mdq-calibrate prints (also for exit 1: no X, status and message say why).
 * *json is malloc'd: release it with mdqpy_free. err (err_len bytes, nullable) gets one line. */
int mdqpy_calibrate(const char *setup, const char *method, int iterations, const char *outliers,
                    double outlier_threshold, const char *robot_units, const char *cam_units,
                    int invert_robot, int invert_cam, long n, const double *q_robot_ee,
                    const double *t_robot_ee, const double *q_cam_target,
                    const double *t_cam_target, const long *lines, char **json, char *err,
                    size_t err_len);

/* mdqpy_calibrate with the four-axis options (docs/four-axis.md), checked and judged as
 * mdq-calibrate's --dof, --fix-axis, --fix-axis-sigma-mm, --touch, --touch-sigma-mm (the
 * same judge, drivers/result/judge_4dof.h, parses the values and decides the status):
 *   dof 0 (detected from the data), 4 or 6;
 *   fix_axis: nullable, "X=MM" or "Y=MM" (X's or Y's translation along its signed axis);
 *   fix_axis_sigma_mm: 0..1000, NaN = not given (0);
 *   touch: nullable, "x y z" (eye-in-hand: the TCP in the robot base frame, mm, touching
 *       the board origin); touch_sigma_mm: 0..1000, NaN = not given (0.5).
 * Usage errors (-2, err names the option): a malformed value, both fix_axis and touch, a
 * sigma without its measurement, touch eye-to-hand, a measurement with dof 6, dof 4 or a
 * measurement with method "mdq". A measurement on data found six-axis (dof 0) is the
 * judge's: status failed, return 1 (refused, not used as a constraint). Without a
 * measurement, four-axis data is status partial (return 3). Lengths in mm whatever the
 * units. mdqpy_calibrate(...) is mdqpy_calibrate_4dof(..., 0, NULL, NAN, NULL, NAN, ...). */
int mdqpy_calibrate_4dof(const char *setup, const char *method, int iterations,
                         const char *outliers, double outlier_threshold,
                         const char *robot_units, const char *cam_units, int invert_robot,
                         int invert_cam, long n, const double *q_robot_ee,
                         const double *t_robot_ee, const double *q_cam_target,
                         const double *t_cam_target, const long *lines, int dof,
                         const char *fix_axis, double fix_axis_sigma_mm, const char *touch,
                         double touch_sigma_mm, char **json, char *err, size_t err_len);

/* Frees what mdqpy_calibrate returned (NULL is fine). */
void mdqpy_free(char *p);

/* MDQ_VERSION of the library this was built from. */
const char *mdqpy_version(void);

#ifdef __cplusplus
}
#endif
#endif /* MDQPY_H */
