/* refine.h - maximum-likelihood X and Y under the absolute-pose model: outliers, error
 * bars, sign and observability checks, camera covariances, and an incremental variant.
 * Residuals: r_rot (rad) and r_trans (caller's unit) of predicted^-1 * measured camera
 * pose; X perturbed on the right by (phi_x, rho_x). Rules behind every field and the
 * measurements: docs/lib/refine.md. */
#ifndef MDQ_REFINE_H
#define MDQ_REFINE_H

#include "status.h"
#include "handeye.h"

#ifdef __cplusplus
extern "C" {
#endif

#define MDQ_REFINE_NOISE_FLOOR 1e-10   /* noise floor (rad; translations times RMS |t|) */
#define MDQ_REFINE_EXACT_PAIRS 2048     /* max_relative_rotation_rad exact up to this n */
#define MDQ_REFINE_SIGMA_MIN_DOF     3.0   /* both families' dof at least this ... */
#define MDQ_REFINE_SIGMA_MIN_SAMPLES 4     /* ... and this many inliers: sigma_valid */
#define MDQ_REFINE_SAME_POSE_RAD 1e-4      /* robot rotations this close (rad) and */
#define MDQ_REFINE_SAME_POSE_REL 1e-4      /* translations within this share of the
                                              poses' extent: one station */
#define MDQ_REFINE_AMBIGUOUS_DCOST   16.0  /* chi-square cost gap: the other is "clearly
                                              worse" (4 sigma) */
#define MDQ_REFINE_DISTINCT_ROT      1e-4  /* rad: two refined X farther apart are distinct */
#define MDQ_REFINE_DISTINCT_REL      1e-4  /* times RMS |t_C|: the same for translations */

/* One stored sample (mdq_refine_add / _add_cov). READ-ONLY; `white` may change between
   versions. */
typedef struct {
    double T_robot_ee[8];    /* as given, normalised */
    double T_cam_target[8];  /* as given, normalised */
    double R_a[9], t_a[3];   /* A_i = E_i^-1 (eye-to-hand) or E_i (eye-in-hand), R and t */
    double R_c[9], t_c[3];   /* C_i, R and t */
    float white[21];         /* has_cov: L^-1 packed by rows ([r(r+1)/2 + c], c <= r), L L^T
                                = camera covariance in the residual frame; else 0 */
    int32_t has_cov;         /* 1: stored by mdq_refine_add_cov with a covariance */
} mdq_refine_sample;

/* The sample buffer: a view over CALLER-OWNED storage of `capacity` samples. */
typedef struct {
    mdq_setup setup;
    mdq_refine_sample *samples;  /* caller's array */
    int32_t capacity;
    int32_t n;                   /* samples stored, 0..capacity */
} mdq_refine_buffer;

/* Bind buf to storage[capacity] (1 <= capacity <= INT32_MAX) for a setup; n = 0; the
   storage is not read. MDQ_E_NULL, MDQ_E_RANGE. */
mdq_status mdq_refine_init(mdq_refine_buffer *buf, mdq_setup setup,
                           mdq_refine_sample *storage, int32_t capacity); /* stack: 8 B */

/* Store one absolute sample (unit dual quaternions, caller's length unit; checked finite
   and unit within MDQ_UNIT_TOL, then normalised). Errors: MDQ_E_NULL, MDQ_E_NONFINITE,
   MDQ_E_NOT_UNIT, MDQ_E_FULL (at capacity). On any error the buffer is unchanged. */
mdq_status mdq_refine_add(mdq_refine_buffer *buf, const double T_robot_ee[8],
                          const double T_cam_target[8]); /* stack: 1936 B */

/* mdq_refine_add with the camera pose's 6x6 covariance: cov = 21 upper-triangle entries
   (row by row: 00 01 .. 05 11 .. 55) over (dtheta rad, dt caller's unit) in the camera
   frame, R_C = Exp(dtheta) R_hat, t_C = t_hat + dt (mdq-detect's cov_00 .. cov_55).
   cov = NULL: mdq_refine_add. Errors: as mdq_refine_add, MDQ_E_NONFINITE, MDQ_E_RANGE (not
   positive definite, a Cholesky pivot < 1e-12 of its diagonal, or beyond single precision). */
mdq_status mdq_refine_add_cov(mdq_refine_buffer *buf, const double T_robot_ee[8],
                              const double T_cam_target[8], const double cov[21]);
    /* stack: 1936 B */

#define MDQ_REFINE_MIXED_MIN_OWN 4     /* samples without a covariance to fit their own */
#define MDQ_REFINE_ROBOT_MIN_SAMPLES 8 /* inlier covariance samples to fit robot noise */
#define MDQ_REFINE_COV_TREND_MAX 4.0   /* cov_trend beyond: the model does not hold */

typedef struct {
    int max_iterations;       /* LM iterations per (re-)solve (default 50, >= 1) */
    int max_reweights;        /* rounds (outliers, M-estimate, variances) after the first
                                 solve (default 10, >= 0) */
    double outlier_threshold; /* k: outlier when z > 3 k^2 v_rob (default 4.0); 0 = keep
                                 every sample. The tools' --outlier-threshold */
    double tolerance;         /* stop LM when the relative cost decrease < this (1e-12) */
    double camera_scale;      /* s > 0: the camera translations are read as s t_C (default
                                 1; mdq_refine_solve_scale estimates it) */
} mdq_refine_options;

/* Defaults as stated in mdq_refine_options. */
mdq_status mdq_refine_options_default(mdq_refine_options *opt); /* stack: 8 B */

/* ---- four-axis robots (SCARA, delta, palletisers): every robot rotation about one axis a.
 * X's rotation, Y's rotation and the translation components perpendicular to a are
 * observable; one length is not: eye-to-hand X's translation along a (base frame) trades
 * against Y's along the tool axis R_ee,i^T a (constant); eye-in-hand X's along the tool
 * axis against Y's along a. A measurement fixes it (docs/lib/refine.md "Four-axis"). */
#define MDQ_REFINE_FOURAXIS_SPREAD_RAD 1e-4 /* dof 4 when the rotation scatter's second */
#define MDQ_REFINE_FOURAXIS_REL        1e-3 /* spread sqrt(s1) <= min(this rad, this times
                                               sqrt(s2)), s2 > 0 (the detection line) */
typedef enum {
    MDQ_REFINE_FIX_NONE = 0, /* no measurement: Y's component along the axis is set to 0 (the
                                convention), the result is partial */
    MDQ_REFINE_FIX_X_AXIS,   /* X's translation component along the axis = value: eye-to-hand
                                along rotation_axis (base frame), eye-in-hand along the tool
                                axis (ee frame) */
    MDQ_REFINE_FIX_Y_AXIS,   /* Y's component along the axis = value: eye-to-hand along the tool
                                axis (ee frame), eye-in-hand along rotation_axis (base frame) */
    MDQ_REFINE_FIX_TOUCH     /* eye-in-hand only: Y's origin (T_robot_target translation) =
                                touch, base frame; fixes the along-axis part, the other two
                                coordinates are a check */
} mdq_refine_fix;

typedef struct {
    mdq_refine_fix fix;
    double value;     /* FIX_X_AXIS / FIX_Y_AXIS: caller's unit, along the signed axis */
    double touch[3];  /* FIX_TOUCH: caller's unit, robot base frame */
    double sigma;     /* the measurement's sigma (caller's unit, >= 0; 0 = exact): added to
                         X's error bars */
} mdq_refine_gauge;

typedef struct {
    double X[8];                  /* T_robot_cam (eye-to-hand) / T_ee_cam, P.w >= 0 */
    double Y[8];                  /* T_ee_target (eye-to-hand) / T_robot_target, P.w >= 0 */
    double sigma_rotation_rad;    /* expected RMS rotation error of X (rad) */
    double sigma_translation;     /* the same for translation (caller's unit) */
    double cov_X[36];             /* 6x6 covariance of (phi_x, rho_x), row-major */
    double noise_rotation_rad;    /* estimated per-axis noise of one sample, rad */
    double noise_translation;     /* and caller's unit */
    double rms_rotation_rad;      /* RMS |r_rot| over the inliers */
    double rms_translation;       /* RMS |r_trans| over the inliers */
    double X_closed_form[8];      /* the starting point (mdq_he_solve), P.w >= 0 */
    int32_t n_samples, n_inliers, n_outliers;
    int iterations;               /* LM iterations, all rounds */
    int reweights;                /* rounds performed */
    mdq_refine_observability observability;
    double rotation_spread_rad[3]; /* sqrt(s0 <= s1 <= s2) of the rotation scatter */
    double max_relative_rotation_rad;
    double suggested_axis[3];     /* robot frame, unit; {0,0,0} when OBSERVABLE */
    const char *message;          /* English diagnosis, static, never NULL */
    /* error bars */
    int sigma_valid;              /* 0: sigma_*, cov_X are NaN (too few samples or dof) */
    int stations_needed;          /* sigma_valid = 0: add at least this many; else 0 */
    double dof_rotation;          /* residual dof per family: 3 n_in minus its share */
    double dof_translation;       /* of the 12 parameters */
    /* sign choice */
    int ambiguous;                /* 1: X_alternative fits not clearly worse than X */
    double X_alternative[8];      /* the other refined X, or zero */
    double sign_fit_ratio;        /* mdq_he_result.sign_fit_ratio, passed through */
    double Y_alternative[8];      /* its Y, or zero */
    double alternative_cost_gap;  /* chi-square cost of the other minus X's, >= 0 */
    /* weighted samples */
    int weighted;                 /* 1: the fit used covariances */
    int32_t n_cov;                /* samples stored with a covariance */
    double cov_scale;             /* weighted: chi-square per dof against the STATED
                                     covariances (~1 when right); else 0 */
    /* common per-station variances ("robot noise") */
    double robot_noise_rotation_rad; /* sqrt(v_r), per axis, rad; 0: none */
    double robot_noise_translation;  /* sqrt(v_t), per axis, caller's unit; 0: none */
    double cov_scale_model;       /* weighted: cov_scale with k and V (~1); else 0 */
    double cov_trend;             /* trust check, ~N(0, 1) when the model holds; else 0 */
    double cov_factor;            /* weighted: k >= 1 on the stated covariances; else 0 */
    /* repeated robot poses */
    int32_t n_stations;           /* runs of inliers at one robot pose */
    double repeat_factor_rotation;   /* d_f: factor on X's error variance from the */
    double repeat_factor_translation;/* samples' sharing a station (1: none) */
    double repeat_rho_rotation;      /* rho_f: share of a residual's variance common */
    double repeat_rho_translation;   /* to its station (0: none) */
    /* four-axis */
    int dof;                        /* 6, or 4: every robot rotation about one axis (detected
                                       by mdq_refine_solve, assumed by mdq_refine_solve_4dof) */
    double rotation_axis[3];        /* dof 4: unit, robot base frame, sign: its largest-
                                       magnitude component positive; else 0 */
    double rotation_axis_sigma_rad; /* its angular sigma (rad) */
    double axis_halves_rad;         /* angle between the axes estimated from the first and the
                                       second half of the samples (a joint not really fixed) */
    double axis_halves_sigma_rad;   /* its sigma */
    mdq_refine_fix fixed_by;        /* what fixed the unobservable length */
    double fixed_value;             /* the along-axis component that was fixed (FIX_NONE: Y's, 0;
                                       X_AXIS: X's; Y_AXIS / TOUCH: Y's), caller's unit */
    double x_axis_component;        /* X's translation along its axis at the solution */
    double y_axis_component;        /* Y's along its axis */
    double touch_disagreement;      /* FIX_TOUCH: |Y's origin - touch| perpendicular to the
                                       axis, caller's unit; else 0 */
    double touch_disagreement_sigma;/* its sigma (touch sigma and Y's) */
    /* camera scale (mdq_refine_scale) */
    double camera_scale;          /* s the solve used (options; mdq_refine_solve_scale: its
                                     estimate) */
    double camera_scale_sigma;    /* its sigma when estimated (cov_X, sigma_* include it);
                                     0: fixed */
} mdq_refine_result;

/* Per-sample output, one per stored sample in buffer order. */
typedef struct {
    double rotation_rad;          /* |r_rot,i| at the solution */
    double translation;           /* |r_trans,i| at the solution (caller's unit) */
    int outlier;                  /* 1: excluded from the final solve */
} mdq_refine_detail;

/* *same = 1 when robot poses A, B are one station's: rotations within
   MDQ_REFINE_SAME_POSE_RAD, each translation axis within tol (caller's unit).
   Errors: MDQ_E_NULL, MDQ_E_RANGE (tol < 0 or not finite), MDQ_E_NONFINITE. */
mdq_status mdq_refine_same_pose(const double A[8], const double B[8], double tol, int *same);
    /* stack: 704 B */

/* Refine X, Y over buf (not modified); opt NULL: defaults. detail[buf->n]: REQUIRED (also
   the inlier set's working memory), must not alias buf. MDQ_OK also with observability
   WEAK, sigma_valid = 0 or ambiguous = 1: the caller reports them. Errors: MDQ_E_NULL,
   MDQ_E_RANGE (options), MDQ_E_TOO_FEW (n < 3), MDQ_E_DEGENERATE (only the observability
   fields valid), MDQ_E_SIGN_AMBIGUOUS / MDQ_E_NONFINITE (closed-form start). Time O(n) per
   LM iteration (+ O(n^2) when n <= MDQ_REFINE_EXACT_PAIRS). Stack budget 8 KB. */
mdq_status mdq_refine_solve(const mdq_refine_buffer *buf, const mdq_refine_options *opt,
                            mdq_refine_result *res, mdq_refine_detail *detail); /* stack: 7976 B */

/* Refine X, Y under the four-axis model (gauge NULL: FIX_NONE). Same buffer, options and
   detail contract as mdq_refine_solve; res gets every mdq_refine_solve field plus the
   four-axis ones below (dof = 4). Errors: as mdq_refine_solve, MDQ_E_RANGE (gauge: touch
   with eye-to-hand, sigma < 0 or not finite), MDQ_E_DEGENERATE (no rotation, or the
   rotation angles / translations do not determine the observable part). */
mdq_status mdq_refine_solve_4dof(const mdq_refine_buffer *buf, const mdq_refine_options *opt,
                                 const mdq_refine_gauge *gauge, mdq_refine_result *res,
                                 mdq_refine_detail *detail); /* stack: 7488 B */

/* ---- incremental: one Gauss-Newton step over every sample from a fixed linearisation
 * point (X0, Y0), O(1) memory and time per sample; sums per family, covariance samples
 * whitened apart. Deterministic. docs/lib/refine.md "Incremental". The caller may set the
 * gates and robot_* terms between adds. */
typedef struct {
    mdq_setup setup;
    double X0[8], Y0[8];                 /* linearisation point, unit, canonical */
    double gate_rotation, gate_translation; /* |r|^2 gates (rad^2, unit^2); 0 = none */
    double H_rotation[144], H_translation[144]; /* upper triangles, row-major */
    double g_rotation[12], g_translation[12];
    double ss_rotation, ss_translation;  /* at (X0, Y0) */
    int64_t n, n_outliers;               /* samples added (both groups) / gated out */
    /* covariance samples: whitened rows, weight 1 */
    double gate_white;                   /* |e_f|^2 gate per family; init 3 k^2; 0 = none */
    double Hw_rotation[144], Hw_translation[144]; /* e[0..2] / e[3..5] rows */
    double gw_rotation[12], gw_translation[12];
    double ssw_rotation, ssw_translation; /* sum |e_f|^2 at (X0, Y0) */
    double sv_rotation, sv_translation;  /* sum of tr(Sigma_r,f) (rad^2, unit^2) */
    int64_t n_white;                     /* of n: added with a covariance */
    double robot_var_rotation;           /* v_r, v_t (rad^2, unit^2) whitening covariance */
    double robot_var_translation;        /* samples at their add (>= 0; init 0) */
    double robot_cov_factor;             /* k likewise (>= 1; init 1) */
} mdq_refine_inc;

/* Start empty at (X0, Y0) (unit, checked, normalised) with the seed's per-axis noise (> 0,
   e.g. mdq_refine_result.noise_*) and outlier_threshold k >= 0 (gates 3 k^2 noise^2).
   Errors: MDQ_E_NULL, MDQ_E_RANGE (setup, noise, k), MDQ_E_NONFINITE, MDQ_E_NOT_UNIT. */
mdq_status mdq_refine_inc_init(mdq_refine_inc *inc, mdq_setup setup, const double X0[8],
                               const double Y0[8], double noise_rotation_rad,
                               double noise_translation, double outlier_threshold);
    /* stack: 552 B */
/* Add one absolute sample (as mdq_refine_add: checked, normalised). A gated outlier is
   MDQ_OK (counted in n_outliers). On error inc is unchanged. O(1). */
mdq_status mdq_refine_inc_add(mdq_refine_inc *inc, const double T_robot_ee[8],
                              const double T_cam_target[8]); /* stack: 2584 B */
/* Add one sample with its camera covariance (mdq_refine_add_cov's convention and checks;
   cov = NULL: mdq_refine_inc_add), whitened with inc's robot_* terms (robot_cov_factor < 1
   or not finite: MDQ_E_RANGE), gated by gate_white. On error inc is unchanged. O(1). */
mdq_status mdq_refine_inc_add_cov(mdq_refine_inc *inc, const double T_robot_ee[8],
                                  const double T_cam_target[8], const double cov[21]);
    /* stack: 2584 B */
/* The step into res: X, Y, sigma_*, cov_X, noise_*, rms_*, dof_*, sigma_valid, n_samples
   (added + gated), n_inliers, n_outliers, weighted, n_cov, cov_scale*, robot_noise_*,
   cov_factor, X_closed_form = X0, message; observability OBSERVABLE, the rest zero. inc is
   not modified. Errors: MDQ_E_NULL, MDQ_E_TOO_FEW (n < 4), MDQ_E_DEGENERATE (normal
   matrix not positive definite), MDQ_E_NONFINITE. */
mdq_status mdq_refine_inc_solve(const mdq_refine_inc *inc, mdq_refine_result *res);
    /* stack: 2512 B */
/* Add buf->samples[first .. first + count) as mdq_refine_inc_add / _add_cov would (has_cov:
   its stored factor); buf->setup must be inc's. detail[count] (nullable): |r_rot|, |r_trans|
   at (X0, Y0), outlier = gated. Errors: MDQ_E_NULL, MDQ_E_RANGE (setup, range),
   MDQ_E_NONFINITE (inc then holds the samples before the bad one). O(count). */
mdq_status mdq_refine_inc_add_stored(mdq_refine_inc *inc, const mdq_refine_buffer *buf,
                                     int32_t first, int32_t count, mdq_refine_detail *detail);
    /* stack: 2112 B */
/* dst += src (sums, counts; dst's robot_* kept). Same setup and point (1e-12 relative per
   component) or MDQ_E_RANGE; MDQ_E_NULL. */
mdq_status mdq_refine_inc_merge(mdq_refine_inc *dst, const mdq_refine_inc *src); /* stack: 8 B */
/* Move the linearisation point to (X, Y), keeping every sample's information. Errors as
   init. */
mdq_status mdq_refine_inc_relinearise(mdq_refine_inc *inc, const double X[8],
                                      const double Y[8]); /* stack: 1296 B */

/* ---- camera scale: a common factor s on the camera translations (t_C <- s t_C: a board
 * printed at 98.6 %, intrinsics from another calibration), a nuisance parameter of the fit
 * beside X and Y. docs/lib/refine.md "Camera scale". */
#define MDQ_REFINE_SCALE_MAX_ROUNDS 8    /* mdq_refine_solve_scale: re-solves at most */
#define MDQ_REFINE_SCALE_CONVERGED 1e-3  /* ... until |ds| < this times sigma_s */

typedef struct {
    double camera_scale;          /* s_hat: one joint (X, Y, s) Gauss-Newton step from the
                                     solution at res->camera_scale */
    double camera_scale_sigma;    /* sigma of s_hat, same noise model as res->cov_X */
    double dX_ds[6];              /* d(phi_x, rho_x) / ds along the profile of the fit */
    double shift_rotation_rad;    /* |dphi_x| and */
    double shift_translation;     /* |drho_x| (caller's unit) from res's s to s_hat */
    double cov_X[36];             /* res->cov_X with s free (>= it; the Schur complement) */
} mdq_refine_scale_result;

/* At the solution res (mdq_refine_solve over buf, opt and detail: not modified; MDQ_OK and
   sigma_valid) the Schur complement of the joint (X, Y, s) normal equations: s_hat,
   sigma_s, how far X moves to s_hat, and cov_X with the scale free. Errors: MDQ_E_NULL,
   MDQ_E_RANGE (res not a valid solution: sigma_valid 0), MDQ_E_DEGENERATE (s not
   observable: the camera translations carry no scale, e.g. all zero), MDQ_E_NONFINITE.
   O(n). */
mdq_status mdq_refine_scale(const mdq_refine_buffer *buf, const mdq_refine_options *opt,
                            const mdq_refine_result *res, const mdq_refine_detail *detail,
                            mdq_refine_scale_result *out); /* stack: 4712 B */

/* mdq_refine_solve with s free: solve at opt->camera_scale, step s to mdq_refine_scale's
   s_hat and solve again until |ds| < MDQ_REFINE_SCALE_CONVERGED sigma_s (at most
   MDQ_REFINE_SCALE_MAX_ROUNDS solves after the first). res as mdq_refine_solve at the final
   s, with camera_scale = s, camera_scale_sigma = sigma_s and cov_X, sigma_* from the joint
   problem; sc (nullable): the last step's numbers, camera_scale = the s used and shift_* the
   distance from the X solved at opt's scale to the final X. sigma_valid = 0: the first solve only
   (s = opt's, sigma 0). Errors: mdq_refine_solve's, mdq_refine_scale's. */
mdq_status mdq_refine_solve_scale(const mdq_refine_buffer *buf, const mdq_refine_options *opt,
                                  mdq_refine_result *res, mdq_refine_detail *detail,
                                  mdq_refine_scale_result *sc); /* stack: 8920 B */

/* The same on a four-axis fit (mdq_refine_solve_4dof, the same gauge; NULL: FIX_NONE): its
   gauge row in the normal equations. Only the variation of the camera translations across
   the stations fixes s: perpendicular to the axis the x/y travel, along it the z travel
   (their mean along the axis trades with the unobservable length). res->dof must be 4
   (MDQ_E_RANGE). docs/four-axis.md "Camera scale". */
mdq_status mdq_refine_scale_4dof(const mdq_refine_buffer *buf, const mdq_refine_options *opt,
                                 const mdq_refine_gauge *gauge, const mdq_refine_result *res,
                                 const mdq_refine_detail *detail, mdq_refine_scale_result *out);
    /* stack: 4832 B */
mdq_status mdq_refine_solve_scale_4dof(const mdq_refine_buffer *buf,
                                       const mdq_refine_options *opt,
                                       const mdq_refine_gauge *gauge, mdq_refine_result *res,
                                       mdq_refine_detail *detail, mdq_refine_scale_result *sc);
    /* stack: 8920 B */

/* ---- held-out accuracy and the change point inside one set (refine_holdout.c): read the
 * fit of mdq_refine_solve (res, detail on the same buf) and never modify it. A station is a
 * run of consecutive inlier samples at one robot pose (mdq_refine_same_pose, tolerance
 * MDQ_REFINE_SAME_POSE_REL of the poses' extent); usually one sample. docs/lib/refine.md
 * "Held-out error" and "Change point". O(1) memory, no scratch. */
#define MDQ_REFINE_CHANGE_ALPHA    1e-3 /* false-alarm rate of the change test per set */
#define MDQ_REFINE_CHANGE_MIN_SIDE 5    /* inlier samples on each side of a split */
#define MDQ_REFINE_CHANGE_MIN_SHARE 0.5 /* and the change explains at least this share of
                                           the residuals' chi-square (an effect, not only a
                                           significant one: real data has structure) */

/* One stored sample's prediction error with its station left out. */
typedef struct {
    double rotation_rad;  /* angle of predicted^-1 measured T_cam_target (rad) */
    double translation;   /* |board-origin error| (caller's unit); both NaN: unpredictable */
    double predicted_rotation_rad; /* sqrt E|r_rot|^2 under the fit's noise model and */
    double predicted_translation;  /* the left-out fit's covariance (caller's unit) */
    int32_t station;      /* 0-based station index; -1: outlier (its error at the full fit,
                             which did not see it either) */
} mdq_refine_holdout_sample;

typedef struct {
    int32_t n_stations;      /* stations left out */
    int32_t n_samples;       /* their samples with an error (the RMS runs over these) */
    int32_t n_unpredictable; /* stations without which X, Y are not determined (J^T W J of
                                the rest not positive definite): not in the RMS, NaN */
    double rms_rotation_rad, rms_translation;  /* RMS over those samples */
    double max_rotation_rad, max_translation;  /* maxima */
    double predicted_rms_rotation_rad;         /* sqrt of the mean predicted E|r|^2: what */
    double predicted_rms_translation;          /* sigma and the noise model predict */
} mdq_refine_holdout_result;

/* Leave-one-station-out prediction error of the fit (res, detail) of buf: per station one
   Gauss-Newton step from the full solution over the inliers minus the station (J^T W J
   and the gradient downdated by its rows; the full fit's weights), then the station's exact
   residual at the stepped X, Y. Exact for a linear model; within 2 % (+ 1 % of the noise)
   of full re-solves (tests/test_holdout.c). A four-axis fit (res->dof 4) keeps its gauge row
   (the fixed along-axis length, res->fixed_by / fixed_value; the change point too). Cost O(n)
   in all. per[buf->n] nullable. Errors: MDQ_E_NULL,
   MDQ_E_RANGE (res not of buf: n_samples, noise not > 0), MDQ_E_DEGENERATE (J^T W J of the
   fit not positive definite), MDQ_E_NONFINITE. */
mdq_status mdq_refine_holdout(const mdq_refine_buffer *buf, const mdq_refine_result *res,
                              const mdq_refine_detail *detail, mdq_refine_holdout_result *out,
                              mdq_refine_holdout_sample *per); /* stack: 7632 B */

/* A change inside the set: at each station boundary k with >= MDQ_REFINE_CHANGE_MIN_SIDE
   inliers on each side, the generalised likelihood ratio of "X (or Y) changed by a
   6-vector from sample k on" against one X, Y, linearised at the fit (18-parameter normal
   equations per split) and scaled by the split model's own residual variance:
   statistic = 6 F(6, 6 n_in - 18) under no change. found when its maximum over splits and
   over {X, Y} exceeds the F quantile at MDQ_REFINE_CHANGE_ALPHA / (number of tests) and
   that split explains at least MDQ_REFINE_CHANGE_MIN_SHARE of the chi-square. */
typedef struct {
    int found;             /* 1: a change point */
    int32_t index;         /* buffer index of the first sample after the best split; -1 */
    int which;             /* 0: X changed, 1: Y changed (at the best split) */
    double rotation_rad;   /* estimated change of that transform, |phi| (rad) */
    double translation;    /* and |rho| (caller's unit) */
    double statistic;      /* the maximum */
    double threshold;      /* its threshold; 0 when nothing was tested */
    double share;          /* the share of the chi-square the best split explains */
    int32_t n_splits;      /* split points tested */
} mdq_refine_change;

/* The change test above over the fit (res, detail) of buf. Too few inliers for two sides:
   MDQ_OK with n_splits = 0, found = 0. Errors: as mdq_refine_holdout. O(n) time. */
mdq_status mdq_refine_change_point(const mdq_refine_buffer *buf, const mdq_refine_result *res,
                                   const mdq_refine_detail *detail, mdq_refine_change *out);
    /* stack: 6592 B */

#ifdef __cplusplus
}
#endif
#endif /* MDQ_REFINE_H */
