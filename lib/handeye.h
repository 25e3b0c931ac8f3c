/* handeye.h - the MDQ closed form (paper Section 2, Algorithm 1): X from poses or motions,
 * O(1) per input; the dual-arm relations. Setups and frames: mdq.h. Method, signs and
 * the measurements behind the constants: docs/lib/handeye.md. */
#ifndef MDQ_HANDEYE_H
#define MDQ_HANDEYE_H

#include "status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Relative motions from two absolute samples i, j such that A X = X B (paper eq. AX = XB):
     eye-to-hand: A = T_robot_ee,i * T_robot_ee,j^-1,  B = T_cam_target,i * T_cam_target,j^-1
     eye-in-hand: A = T_robot_ee,j^-1 * T_robot_ee,i,  B = T_cam_target,j * T_cam_target,i^-1 */
mdq_status mdq_he_motion_from_samples(mdq_setup setup,
                                      const double T_robot_ee_i[8], const double T_cam_target_i[8],
                                      const double T_robot_ee_j[8], const double T_cam_target_j[8],
                                      double A[8], double B[8]); /* stack: 792 B */

/* Q_AB = [A^+] - [B^-] (8x8, row-major) so that Q_AB x = vec(A x - x B) (paper eq. 6/7);
   Q_AB = [[Q11, 0], [Q21, Q22]] with Q22 = Q11. Signs of A, B are taken as given. */
mdq_status mdq_he_motion_matrix(const double A[8], const double B[8], double Q[64]);
    /* stack: 1112 B */

/* Absolute-sample matrix M_i (8x8, row-major) with M_i x = y for the true X, Y:
     eye-to-hand: M_i = [T_robot_ee,i^*  +] [T_cam_target,i -]   (y = e_i^* x c_i)
     eye-in-hand: M_i = [T_robot_ee,i    +] [T_cam_target,i -]   (y = e_i  x c_i)
   For two samples, Q_AB of their motion equals M_j - M_i up to unit factors. */
mdq_status mdq_he_sample_matrix(mdq_setup setup, const double T_robot_ee[8],
                                const double T_cam_target[8], double M[64]); /* stack: 856 B */

#define MDQ_HE_PENDING_MAX 8   /* near-180-degree inputs held until their sign is known */

/* The online accumulator (normal matrix of all motions and all sample pairs, no history):
 * caller-allocated, no heap, O(1) per input. FIELDS ARE PRIVATE (layout may change in any
 * release; what they hold: docs/lib/handeye.md); read it through mdq_he_get_counts,
 * mdq_he_normal, mdq_he_solve. Copying the struct is fine. */
typedef struct {
    int64_t n;                /* samples in the group */
    double mean[32];          /* Mbar: real then dual 4x4 block */
    double scatter[64];       /* sum_i (M_i - Mbar)^T (M_i - Mbar) */
} mdq_he_group;

typedef struct {              /* observability statistics, sign-invariant */
    int64_t n_samples;
    double qq[16];            /* sum of r r^T, r = ref* q */
    double ref[4];            /* the first sample's robot rotation */
    double far[4];            /* r farthest from ref so far */
    double far_dot;           /* |far.w| */
    double min_dot;           /* smallest |q_i . q_j| compared */
    int64_t n_motions;
    double vv[9];             /* sum of v v^T, v = vector part of A's rotation */
    double min_w;             /* smallest |A.w| */
    double t2;                /* sum of |t|^2 of every input pose */
} mdq_he_motion_stats;

typedef struct {
    mdq_setup setup;
    mdq_he_group main;        /* the sign-decided absolute samples */
    mdq_he_group side;        /* consistent among themselves, sign against main open */
    int64_t n_motions;        /* sign-decided motions */
    double motion_ntn[64];    /* sum of their Q_AB^T Q_AB */
    int n_pending;
    struct {
        int is_motion;        /* 1: a = A, b = B; 0: a = T_robot_ee, b = T_cam_target */
        double a[8], b[8];
    } pending[MDQ_HE_PENDING_MAX];
    mdq_he_motion_stats motion;   /* over all inputs */
} mdq_he_state;

/* Empty accumulator for a setup. MDQ_E_NULL, MDQ_E_RANGE (setup). */
mdq_status mdq_he_init(mdq_he_state *st, mdq_setup setup); /* stack: 8 B */

/* What an accumulator holds (the public view of mdq_he_state). */
typedef struct {
    mdq_setup setup;
    int64_t n_samples;        /* absolute samples whose sign is decided (the main group) */
    int64_t n_side;           /* samples consistent among themselves, sign against the
                                 main group still open (chosen at solve time) */
    int64_t n_motions;        /* sign-decided motions */
    int n_pending;            /* inputs held until their sign is known (<= PENDING_MAX) */
} mdq_he_counts;
mdq_status mdq_he_get_counts(const mdq_he_state *st, mdq_he_counts *dest); /* stack: 8 B */

/* Add one absolute sample (unit dual quaternions, caller's unit; checked finite and unit
   within MDQ_UNIT_TOL, normalised). MDQ_OK: accumulated or held as pending;
   MDQ_E_SIGN_AMBIGUOUS: pending is full; MDQ_E_NULL, MDQ_E_NONFINITE, MDQ_E_NOT_UNIT.
   On any error the state is unchanged. O(1). */
mdq_status mdq_he_add_sample(mdq_he_state *st, const double T_robot_ee[8],
                             const double T_cam_target[8]); /* stack: 3008 B */

/* Add one motion pair (A robot side, B camera side, A X = X B; A and B per setup: see
   mdq_he_motion_from_samples). Same checks and statuses. O(1). */
mdq_status mdq_he_add_motion(mdq_he_state *st, const double A[8], const double B[8]);
    /* stack: 3056 B */

/* NtN = the 8x8 normal matrix T^T T over the sign-decided data (not side or pending);
   *n_blocks = its 8-row blocks (motions + n(n-1)/2 pairs). */
mdq_status mdq_he_normal(const mdq_he_state *st, double NtN[64], int64_t *n_blocks);
    /* stack: 8 B */

typedef struct {
    int max_iterations;   /* Algorithm 1 iterations (default 0: two-stage closed form;
                             20 is plenty when enabled) */
    double tolerance;     /* stop when the relative residual decrease is below (1e-12) */
} mdq_he_options;

/* Defaults as stated in mdq_he_options. */
mdq_status mdq_he_options_default(mdq_he_options *opt); /* stack: 8 B */

/* Observability of X from the robot's rotations (closed form and refinement). */
typedef enum {
    MDQ_REFINE_OBSERVABLE = 0,
    MDQ_REFINE_WEAK = 1,        /* result given, but poorly conditioned: see message */
    MDQ_REFINE_DEGENERATE = 2   /* X not observable: no result */
} mdq_refine_observability;

/* WEAK thresholds of mdq_observability_classify: */
#define MDQ_REFINE_WEAK_ANGLE  0.17453292519943295   /* 10 degrees, rad */
#define MDQ_REFINE_WEAK_SPREAD 0.035                  /* ~2 degrees RMS, rad */

/* The verdict. s: eigenvalues s0 <= s1 <= s2 of the robot-frame rotation scatter (rad^2);
   max_rel: the largest relative rotation (rad); no_rotation: the s2 at or below which the
   robot never rotates.
     DEGENERATE  s2 <= no_rotation, or s1 <= 1e-12 s2 (every rotation about one axis)
     WEAK        max_rel < MDQ_REFINE_WEAK_ANGLE, or sqrt(s1) < MDQ_REFINE_WEAK_SPREAD
     OBSERVABLE  otherwise.
   *message: the matching static English sentence. Errors: MDQ_E_NULL. */
mdq_status mdq_observability_classify(const double s[3], double max_rel, double no_rotation,
                                      mdq_refine_observability *obs, const char **message);
    /* stack: 288 B */

/* ambiguous = 1 when sign_fit_ratio is below this (docs/lib/handeye.md: why 20). */
#define MDQ_HE_AMBIGUOUS_RATIO 20.0

typedef struct {
    double dq[8];                /* X as a unit dual quaternion (P.w >= 0), caller's unit */
    double residual;             /* RMS of |Q_AB x| over the rows (floor ~1e-8 of scale) */
    double residual_rotation MDQ_DEPRECATED; /* = residual_rotation_rad: read that one */
    double residual_translation; /* 2 RMS |dual rows|, ~ caller's length unit */
    double condition;            /* sqrt(l3 / l1) of T11'T11: 1 ideal, inf when l1 = 0 */
    double eigenvalues[4];       /* of T11'T11 / blocks, ascending */
    int iterations;              /* Algorithm 1 iterations performed */
    int64_t n_samples, n_motions, n_blocks;
    int n_pending;               /* side and pending inputs signed at solve time */
    double sign_fit_ratio;       /* runner-up sign choice's misfit / the chosen one's, in
                                    [1, 1e12]; 0 when nothing was left to choose */
    int ambiguous;               /* 1: X may be dq_alternative (often a half turn away) */
    double dq_alternative[8];    /* the runner-up's X when ambiguous, else zero */
    mdq_refine_observability observability; /* no_rotation = 1e-24, over all inputs */
    double max_relative_rotation_rad; /* largest relative robot rotation found (a lower
                                    bound >= half the true one for N > 3 samples) */
    double rotation_spread_rad[3];    /* sqrt(s0 <= s1 <= s2), rad */
    double suggested_axis[3];    /* robot-frame axis to rotate about; {0,0,0} if OBSERVABLE */
    const char *message;         /* English sentence, static, never NULL after a solve */
    double residual_rotation_rad; /* 2 RMS |real rows|, ~ rad of AX-XB rotation */
} mdq_he_result;

/* X: q = smallest eigenvector of T11'T11, q' from T21 q + T11 q' = 0, q'.q = 0 (eq. 12),
   then Algorithm 1 steps. st not modified; opt NULL: defaults. MDQ_OK also when WEAK or
   ambiguous (then do not use dq as is). Errors: MDQ_E_NULL, MDQ_E_RANGE, MDQ_E_TOO_FEW
   (< 3 samples / 2 motions), MDQ_E_DEGENERATE (rotations span < 2 axes, l1 <= 1e-12 l3 or
   l1 <= 4 l0); observability filled on OK, TOO_FEW, DEGENERATE. O(2^k), k <= 9 signs. */
mdq_status mdq_he_solve(const mdq_he_state *st, const mdq_he_options *opt,
                        mdq_he_result *res); /* stack: 3424 B */

/* Dual-arm relations (two cameras, poses in one robot base frame).
   Eq. (1):  q_ca1_ca2 = q_ca1_robot * q_robot_ca2 = conj(q_robot_ca1) * q_robot_ca2. */
mdq_status mdq_he_cam_to_cam(const double q_robot_ca1[8], const double q_robot_ca2[8],
                             double q_ca1_ca2[8]); /* stack: 696 B */
/* Eqs. (15), (16): a camera seen from the other arm's flange,
   q_e_ca = q_e_robot * q_robot_ca = conj(q_robot_e) * q_robot_ca.
   (15): e = e2 (arm 2 flange), ca = ca1;  (16): e = e1, ca = ca2. */
mdq_status mdq_he_cam_to_flange(const double q_robot_e[8], const double q_robot_ca[8],
                                double q_e_ca[8]); /* stack: 696 B */

#ifdef __cplusplus
}
#endif
#endif /* MDQ_HANDEYE_H */
