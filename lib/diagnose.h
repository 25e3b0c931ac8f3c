/* diagnose.h - convention and unit checks: do the samples fit the convention they were
 * given in (the buffer's setup, poses as stored), or does an inverted side, the other
 * setup or a unit factor explain them far better? Method, the two classes of conventions
 * and the measurements behind the thresholds: docs/lib/diagnose.md. */
#ifndef MDQ_DIAGNOSE_H
#define MDQ_DIAGNOSE_H

#include "status.h"
#include "refine.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The conventions compared. GIVEN and INVERT_BOTH fit any data equally well (X and Y
   trade places), and so do INVERT_ROBOT and INVERT_CAM: only the class is a verdict. */
typedef enum {
    MDQ_DIAG_GIVEN = 0,
    MDQ_DIAG_INVERT_ROBOT = 1,   /* E_i -> E_i^-1: = the other setup */
    MDQ_DIAG_INVERT_CAM = 2,     /* C_i -> C_i^-1 */
    MDQ_DIAG_INVERT_BOTH = 3,    /* = the other setup with the camera poses inverted */
    MDQ_DIAG_COUNT
} mdq_diag_convention;

#define MDQ_DIAG_RATIO        10.0  /* fit_ratio / scale_fit_ratio above this: inconsistent */
#define MDQ_DIAG_MIN_SAMPLES  5     /* fewer: no verdict (inconsistent stays 0) */
#define MDQ_DIAG_SNAP_TOL     0.1   /* the scale snaps to a common factor within 10 % */
#define MDQ_DIAG_NOISE_FLOOR  1e-9  /* median floor (rad; translations times RMS |t_cam|) */
#define MDQ_DIAG_MEDIAN_MAX   192   /* medians over at most this many samples (a stride) */
#define MDQ_DIAG_GN_ITERATIONS 4    /* Gauss-Newton steps per fit */
#define MDQ_DIAG_INLIER_K     3.0   /* refit without samples beyond this many medians */
#define MDQ_DIAG_TRIM_MIN_SAMPLES 10 /* refit only from this many samples */
#define MDQ_DIAG_HINT_RATIO   2.0   /* member_ratio / swap_ratio above this: a hint */
#define MDQ_DIAG_HINT_MIN_SAMPLES 10 /* hints only from this many samples */

typedef struct {
    /* per convention, indexed by mdq_diag_convention */
    double misfit[MDQ_DIAG_COUNT];              /* >= 1 (1: the best fit); HUGE_VAL if
                                                   unsolvable */
    double misfit_rotation_rad[MDQ_DIAG_COUNT]; /* median |r_rot| (rad) */
    double misfit_translation[MDQ_DIAG_COUNT];  /* median |r_trans| (camera's unit) */
    /* the verdict */
    double fit_ratio;          /* min(misfit GIVEN, INVERT_BOTH) / min(misfit INVERT_ROBOT,
                                  INVERT_CAM): < 1 the given class fits better; above
                                  MDQ_DIAG_RATIO the other class fits that many times better */
    int inconsistent;          /* 1: fit_ratio > MDQ_DIAG_RATIO, or scale_snapped != 1 and
                                  scale_fit_ratio > MDQ_DIAG_RATIO (n >= MIN_SAMPLES) */
    mdq_diag_convention best;  /* GIVEN unless fit_ratio > MDQ_DIAG_RATIO; then the better
                                  of INVERT_ROBOT (= other setup) and INVERT_CAM */
    double member_ratio;       /* fit_ratio > MDQ_DIAG_RATIO: misfit of the other member
                                  of best's class / misfit[best] (>= 1), else 1 */
    int best_clear;            /* 1: best is GIVEN, or member_ratio > MDQ_DIAG_HINT_RATIO
                                  with n >= MDQ_DIAG_HINT_MIN_SAMPLES; 0: INVERT_ROBOT and
                                  INVERT_CAM are equally likely (name both fixes) */
    double swap_ratio;         /* misfit[GIVEN] / misfit[INVERT_BOTH]: > 1 both-inverted
                                  poses fit the translations better (hint only) */
    int swap_suspected;        /* 1: not wrong, n >= MDQ_DIAG_HINT_MIN_SAMPLES and
                                  swap_ratio > MDQ_DIAG_HINT_RATIO: the robot and camera
                                  poses may both be inverted, X and Y then trade places
                                  (X would be T_ee_target / T_robot_target): check */
    /* units, for best */
    double scale;              /* least-squares s: robot translations times s match the
                                  camera's (1 for consistent units) */
    double scale_snapped;      /* s rounded to a common factor (1000, 1/1000, 25.4, 1/25.4,
                                  100, 1/100, 10, 1/10) within MDQ_DIAG_SNAP_TOL, else 1 */
    double scale_fit_ratio;    /* median |r_trans| at s = 1 / at s = scale_snapped (1 when
                                  nothing snapped) */
    double rms_robot_translation;   /* RMS |t| of T_robot_ee (caller's unit) */
    double rms_camera_translation;  /* RMS |t| of T_cam_target (caller's unit) */
} mdq_diagnosis;

/* "given", "invert-robot", "invert-cam", "invert-both" ("unknown" otherwise). */
const char *mdq_diag_convention_name(mdq_diag_convention c); /* stack: 8 B */

/* Diagnose the samples of buf (its setup is the given convention; buf is not modified).
   Errors: MDQ_E_NULL; MDQ_E_RANGE (bad setup); MDQ_E_TOO_FEW (n < 3). With
   n < MDQ_DIAG_MIN_SAMPLES the fields are filled but inconsistent is 0. When the given
   convention cannot be fitted at all (e.g. no rotation): MDQ_OK with every misfit
   HUGE_VAL, ratios 1, inconsistent 0. Time O(n) per convention. Stack: fixed, below. */
mdq_status mdq_he_diagnose(const mdq_refine_buffer *buf, mdq_diagnosis *out); /* stack: 9840 B */

#ifdef __cplusplus
}
#endif
#endif /* MDQ_DIAGNOSE_H */
