/*
 * judge.h - one implementation of "samples -> a judged result", shared by mdq-calibrate,
 * mdqd and the python package: no silent wrong answer. judge_json.h writes the result.
 *
 * A result is right within its own error bars, or its status says why not and what to do:
 *   ok            X with calibrated error bars                               (exit 0)
 *   weak          X given, but the motion or the number of stations limits it:
 *                 small rotations, nearly parallel axes, or too few stations for
 *                 error bars (sigma_* null), or the held-out error is far above
 *                 its prediction (judge_holdout.h); message says what to add   (exit 0)
 *   ambiguous     two sign choices near half turns fit equally well: X may be a
 *                 half turn off (alternative_dual_quaternion)                 (exit 3)
 *   inconsistent  another convention or unit explains the data far better than
 *                 the given one (mdq_he_diagnose, implausible units), or the
 *                 residuals change inside the set (judge_holdout.h); the
 *                 message names the fix                                        (exit 3)
 *   too-few, degenerate, failed: no X                                          (exit 1)
 *   partial       four-axis data without a measurement: one length is a guess
 *                 (judge_4dof.h; the message names the fixes)                   (exit 3)
 * Exit codes are mdq-calibrate's (res_judge_exit_code). Lengths are millimetres here.
 */
#ifndef RES_JUDGE_H
#define RES_JUDGE_H

#include <stdint.h>
#include <stdio.h>

#include "judge_holdout.h"
#include "mdq.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
    RES_JUDGE_OK = 0,
    RES_JUDGE_WEAK,
    RES_JUDGE_AMBIGUOUS,
    RES_JUDGE_INCONSISTENT,
    RES_JUDGE_TOO_FEW,
    RES_JUDGE_DEGENERATE,
    RES_JUDGE_FAILED,
    RES_JUDGE_PARTIAL /* appended: the values above keep their numbers */
} res_judge_status;

/* "ok", "weak", "ambiguous", "inconsistent", "too-few", "degenerate", "failed", "partial". */
const char *res_judge_status_name(res_judge_status s);
/* 0 ok / weak, 3 ambiguous / inconsistent / partial, 1 otherwise. */
int res_judge_exit_code(res_judge_status s);
/* 1 when a result with this status carries a usable transform (ok, weak). */
int res_judge_usable(res_judge_status s);
/* "T_robot_cam" / "T_ee_cam" (X) and "T_ee_target" / "T_robot_target" (Y) of a setup. */
const char *res_judge_transform_name(mdq_setup setup);
const char *res_judge_y_name(mdq_setup setup);

/* The camera scale (judge_scale.h): check (default), estimate, fixed. */
typedef enum {
    RES_JUDGE_SCALE_CHECK = 0,
    RES_JUDGE_SCALE_ESTIMATE,
    RES_JUDGE_SCALE_FIXED
} res_judge_scale;

typedef struct {
    mdq_setup setup;
    int refined;                 /* 1: --method refined, 0: --method mdq */
    int iterations;              /* Algorithm 1 cap (mdq) */
    int outliers;                /* 1: --outliers auto, 0: off (keep every sample) */
    double outlier_threshold;    /* in robust sigmas (mdq_refine_options) */
    const char *robot_units;     /* "mm" / "m": what the robot columns were read as */
    const char *cam_units;
    int invert_robot, invert_cam;/* the input was inverted on reading (--invert-*) */
    const char *method;          /* the JSON "method" when not NULL (default NULL: "refined"
                                    or "mdq" from refined); e.g. "reprojection" */
    res_judge_scale scale;       /* --scale (refined): check (default), estimate, fixed */
    int dof;                     /* 0 auto (the refined solve detects four-axis data), 4
                                    (every rotation about one axis: judge_4dof.h), 6 */
    mdq_refine_gauge gauge;      /* four-axis: the measurement fixing the unobservable
                                    length (mm); FIX_NONE = none (default) */
    int streamed;                /* 1: samples interpolated from robot / camera streams
                                    (consecutive samples share their errors): the held-out
                                    and change-point verdicts, which assume independent
                                    stations, do not run; their numbers are still reported */
    const long *lines;           /* nullable: each stored sample's input line (the change
                                    point's message names it) */
    mdq_refine_holdout_sample *holdout_detail; /* nullable, one per stored sample: the
                                    held-out errors (judge_holdout.h) written there */
} res_judge_options;

/* Defaults: eye-to-hand, refined, 0 iterations, outliers auto, threshold 4, mm, mm, dof 0,
   no gauge. */
void res_judge_options_default(res_judge_options *o);

typedef struct {
    res_judge_status status;
    char message[400];           /* one plain sentence: what is wrong and what to do */
    int64_t samples;             /* accepted samples (the accumulator's) */
    int have_x;                  /* X (and for refined Y) valid: ok, weak, ambiguous,
                                    inconsistent with a solution */
    double X[8], Y[8];
    mdq_status he_status;        /* the closed form's solve */
    mdq_he_result he;
    int have_refined;            /* rr valid (refined method, buffer complete) */
    mdq_status refine_status;
    mdq_refine_result rr;
    int have_diag;
    mdq_diagnosis diag;
    const char *convention;      /* the diagnosis: "given" or the convention that fits */
    double cov_mismatch;         /* weighted refined: the factor (sqrt of covariance_scale)
                                    by which the stated pose covariances (cov_*) look too
                                    small (> 1) or too large (< 1) for the residuals, when
                                    covariance_scale is beyond 4 sqrt(2 / dof) of 1; else 0.
                                    Too small makes the sigmas too small: status weak.
                                    With a common per-station variance (lib/mdq.h "Robot
                                    noise", robot_noise_* > 0) the test runs on
                                    cov_scale_model instead (the stated covariances plus
                                    that term: a robot's own error does not make good data
                                    weak), or fires on cov_trend > MDQ_REFINE_COV_TREND_MAX;
                                    the factor is then sqrt(covariance_scale). The
                                    model's common factor k (cov_factor > 1) counts as such
                                    a term: covariances too small by a common factor are
                                    scaled by the fit, not weak. */
    double cov_scaled;           /* weighted refined: sqrt(cov_factor) when the fit scaled
                                    the stated covariances by more than its noise (k - 1 >
                                    4 sqrt(2 / dof), the test above) and cov_mismatch is 0:
                                    the sigmas include it, the tools say so in a note;
                                    else 0 */
    int have_scale;              /* the camera scale was estimated (judge_scale.h) */
    double camera_scale;         /* s on the camera translations: estimate's used s, check's
                                    measured one (X stays s = 1's) */
    double camera_scale_sigma;
    double scale_shift_mm;       /* how far X's translation moves from s = 1 to s */
    double scale_unobservable;   /* four-axis: sigma_s when the stations do not fix s
                                    (> RES_SCALE_OBSERVABLE_SIGMA; 1: no scale step at all):
                                    no number, the message or note says so; else 0 */
    int four_axis;               /* 1: mdq_refine_solve_4dof ran (rr is its result) */
    double tool_axis[3];         /* four-axis: R_ee^T rotation_axis (ee frame), else 0 */
    res_holdout holdout;         /* refined: held-out error and change point
                                    (judge_holdout.h; its verdicts: weak, inconsistent) */
} res_judgement;

/* Solve and judge. st: the O(1) accumulator over all samples (required). buf: the stored
   samples (nullable; NULL or buf->n < st's samples means the refined method cannot run
   and the closed form is the estimate; the diagnosis runs on whatever buf holds, >= 3).
   detail: buf->n entries of scratch / per-sample output (required when buf). 0 when j was
   filled (any status), -1 on NULL arguments. */
int res_judge_run(const res_judge_options *o, const mdq_he_state *st,
                  const mdq_refine_buffer *buf, mdq_refine_detail *detail, res_judgement *j);

#ifdef __cplusplus
}
#endif
#endif /* RES_JUDGE_H */
