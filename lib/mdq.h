/*
 * mdq.h - libmdq, dual-quaternion hand-eye calibration (C99, no heap, libm only).
 *
 * Method: Li, Zou, Din, Qi, "Modified Hand-Eye Calibration Using Dual Quaternions",
 * Appl. Sci. 2022, 12(23), 12480 ("MDQ": all eight dual-quaternion elements are used).
 *
 * ============================ CONVENTIONS (read once) ============================
 * Quaternion       double q[4] = { w, x, y, z }  (scalar FIRST), Hamilton product,
 *                  i*j = k. A rotation quaternion rotates v as q v q*.
 * Dual quaternion  double x[8] = { w, x, y, z | w', x', y', z' } = P + eps D, real part P
 *                  first, dual part D = 1/2 t P (t = translation as a pure quaternion).
 *                  A unit dual quaternion has |P| = 1 and P . D = 0.
 * Matrices         row-major: R[9] is 3x3 with R[3*r + c]; T[16] is 4x4 with T[4*r + c],
 *                  bottom row 0 0 0 1; H[64] is 8x8 with H[8*r + c].
 * Frames           T_a_b = pose of frame b expressed in frame a (p_a = T_a_b p_b).
 *                  Variables and arguments say their frames: T_robot_ee, T_cam_target.
 *                  ee = the frame the robot poses describe: the flange, or the TCP of the
 *                  active tool when the controller reports the TCP (an FS100 does, HSES 0x75).
 * Lengths          the caller's unit, used consistently (the tools use millimetres).
 *                  Angles are radians unless a name says _deg or _e4deg.
 * Hand-eye setups  MDQ_EYE_TO_HAND: camera fixed, target (board) on the arm (ee),
 *                    unknown X = T_robot_cam, nuisance Y = T_ee_target,
 *                    chain T_robot_ee,i * Y = X * T_cam_target,i.
 *                  MDQ_EYE_IN_HAND: camera on the arm (ee), target fixed in the cell,
 *                    unknown X = T_ee_cam, nuisance Y = T_robot_target,
 *                    chain T_robot_ee,i * X * T_cam_target,i = Y.
 * Ownership        every array is caller-owned; the library never allocates, never keeps
 *                  a pointer past a call, and never touches global state.
 * Aliasing         an output may alias an input (dest == a) unless a function says not.
 * Status           every function returns mdq_status; on failure outputs are unspecified
 *                  and accumulator state is left unchanged (nothing accepted is lost).
 * Signs            q and -q are the same rotation. Outputs are returned with w >= 0
 *                  (dual quaternions: P.w >= 0, the whole 8-vector flipped together).
 * ==================================================================================
 */
#ifndef MDQ_H
#define MDQ_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define MDQ_VERSION "0.1.0"

/* ---------------------------------------------------------------- status ---- */

typedef enum {
    MDQ_OK = 0,
    MDQ_E_NULL,            /* a required pointer argument is NULL */
    MDQ_E_NONFINITE,       /* an input (or a computed output) holds NaN or Inf */
    MDQ_E_NOT_UNIT,        /* a quaternion is zero or its norm is off 1 by > MDQ_UNIT_TOL,
                              or a dual quaternion's P.D exceeds MDQ_UNIT_TOL*(1+|D|) */
    MDQ_E_NOT_ORTHONORMAL, /* a rotation matrix is off orthonormal by > MDQ_ORTHO_TOL,
                              has det < 0, or a 4x4 bottom row is not 0 0 0 1 */
    MDQ_E_RANGE,           /* an argument is outside its documented range */
    MDQ_E_TOO_FEW,         /* not enough samples or motions for the solve */
    MDQ_E_DEGENERATE,      /* motion does not make X observable (e.g. all rotation axes
                              parallel, or no rotation at all) */
    MDQ_E_SIGN_AMBIGUOUS,  /* a near-180-degree input could not be sign-resolved and the
                              pending buffer is full; it was not accumulated */
    MDQ_E_NO_CONVERGENCE,  /* an iterative kernel hit its iteration cap */
    MDQ_E_FULL,            /* a caller-provided buffer is at capacity; nothing was stored */
    MDQ_STATUS_COUNT       /* number of codes; not a status */
} mdq_status;

/* One-line English description of s (never NULL; unknown codes give "unknown status"). */
const char *mdq_status_str(mdq_status s);
/* Short identifier of s, e.g. "MDQ_E_DEGENERATE" -> "degenerate", MDQ_OK -> "ok". */
const char *mdq_status_name(mdq_status s);

/* Tolerances, named once. */
#define MDQ_UNIT_TOL   1e-3   /* accepted |norm - 1| for input quaternions (then normalised) */
#define MDQ_ORTHO_TOL  1e-3   /* accepted max|R^T R - I| for input rotation matrices */
#define MDQ_EPS        1e-12  /* "zero" for unit-scale quantities (DQ_threshold) */

/* --------------------------------------------------------- quaternions ---- */
/* All q[4] are {w,x,y,z}. */

/* dest = a * b (Hamilton). */
mdq_status mdq_q_mul(const double a[4], const double b[4], double dest[4]);
/* dest = q* = {w, -x, -y, -z}. */
mdq_status mdq_q_conj(const double q[4], double dest[4]);
/* dest = q / |q|; MDQ_E_NOT_UNIT if |q| < MDQ_EPS. Any non-zero q is accepted. */
mdq_status mdq_q_normalize(const double q[4], double dest[4]);
/* dest = q v q* for unit q (checked against MDQ_UNIT_TOL). */
mdq_status mdq_q_rotate(const double q[4], const double v[3], double dest[3]);
/* Unit quaternion (w >= 0) from a rotation matrix; checks orthonormality and det > 0. */
mdq_status mdq_q_from_matrix(const double R[9], double q[4]);
/* Rotation matrix of a unit quaternion (norm checked, then normalised). */
mdq_status mdq_q_to_matrix(const double q[4], double R[9]);
/* q = exp(angle/2 * axis) exactly (so w < 0 when |angle| > pi); axis need not be unit but
   must be non-zero (MDQ_E_RANGE). */
mdq_status mdq_q_from_axis_angle(const double axis[3], double angle, double q[4]);
/* Rotation angle in [0, pi] and unit axis (axis = {1,0,0} when angle < MDQ_EPS). */
mdq_status mdq_q_axis_angle(const double q[4], double axis[3], double *angle);
/* 4x4 Hamilton matrices: vec(a*b) = H+(a) vec(b) = H-(b) vec(a). Row-major. */
mdq_status mdq_q_hamiplus4(const double a[4], double H[16]);
mdq_status mdq_q_haminus4(const double b[4], double H[16]);

/* ---------------------------------------------------- dual quaternions ---- */
/* All x[8] are {P | D} as in the banner. DQ Robotics names: P, D, conj, translation... */

/* dest = a * b  =  Pa Pb + eps (Pa Db + Da Pb). */
mdq_status mdq_dq_mul(const double a[8], const double b[8], double dest[8]);
/* dest = P* + eps D* (the inverse of a unit dual quaternion). */
mdq_status mdq_dq_conj(const double x[8], double dest[8]);
/* Inverse of a unit dual quaternion (unit-ness checked, MDQ_E_NOT_UNIT otherwise). */
mdq_status mdq_dq_inv(const double x[8], double dest[8]);
/* Nearest unit dual quaternion: P/|P|, D/|P| with its component along P removed.
   MDQ_E_NOT_UNIT only when |P| < MDQ_EPS. Sign is kept (no w >= 0 flip). */
mdq_status mdq_dq_normalize(const double x[8], double dest[8]);
/* Checks x is a unit dual quaternion within MDQ_UNIT_TOL (|P|, and P.D relative to 1+|D|). */
mdq_status mdq_dq_check_unit(const double x[8]);
/* Pose from a rotation matrix and a translation (t in the caller's length unit). */
mdq_status mdq_dq_from_rt(const double R[9], const double t[3], double dest[8]);
/* Pose from a quaternion {w,x,y,z} (norm checked then normalised) and a translation. */
mdq_status mdq_dq_from_qt(const double q[4], const double t[3], double dest[8]);
/* R and t of a unit dual quaternion. */
mdq_status mdq_dq_to_rt(const double x[8], double R[9], double t[3]);
/* Pose from / to a 4x4 homogeneous matrix, row-major. */
mdq_status mdq_dq_from_matrix4(const double T[16], double dest[8]);
mdq_status mdq_dq_to_matrix4(const double x[8], double T[16]);
/* P (the rotation) and t = 2 D P* (the translation). */
mdq_status mdq_dq_rotation(const double x[8], double q[4]);
mdq_status mdq_dq_translation(const double x[8], double t[3]);
/* Rotation angle in [0, pi] and axis of P (axis {1,0,0} for a zero angle). */
mdq_status mdq_dq_rotation_angle(const double x[8], double *angle);
mdq_status mdq_dq_rotation_axis(const double x[8], double axis[3]);
/* 8x8 Hamilton matrices, row-major: vec(a*b) = H+8(a) vec(b) = H-8(b) vec(a);
   H+8(a) = [[H+(Pa), 0], [H+(Da), H+(Pa)]], H-8(b) = [[H-(Pb), 0], [H-(Db), H-(Pb)]].
   These are the paper's [A^+] and [B^-]. */
mdq_status mdq_dq_hamiplus8(const double a[8], double H[64]);
mdq_status mdq_dq_haminus8(const double b[8], double H[64]);
/* Flip the whole 8-vector so P.w >= 0 (ties broken on the first non-zero of x,y,z). */
mdq_status mdq_dq_canonical(const double x[8], double dest[8]);

/* ----------------------------------------------------------------- FS100 ---- */
/* Yaskawa FS100 HSES Cartesian position (cmd 0x75, base frame): X/Y/Z in micrometres,
   Rx/Ry/Rz in 0.0001 degree, R = Rz(rz) * Ry(ry) * Rx(rx) (fixed axes X, then Y, then Z).
   The dual quaternion side is in MILLIMETRES. */
typedef struct {
    int32_t x_um, y_um, z_um;
    int32_t rx_e4deg, ry_e4deg, rz_e4deg;
} mdq_fs100_pose;

/* Quaternion of R = Rz(rz)*Ry(ry)*Rx(rx), angles in degrees (finite, |angle| <= 1e6). */
mdq_status mdq_fs100_euler_deg_to_q(const double rx_deg, const double ry_deg,
                                    const double rz_deg, double q[4]);
/* Inverse: angles in degrees, rx, rz in (-180, 180], ry in [-90, 90]. At ry = +-90
   (gimbal lock) rx is set to 0 and rz carries the rotation. */
mdq_status mdq_fs100_q_to_euler_deg(const double q[4], double rxyz_deg[3]);
/* Controller pose -> unit dual quaternion in mm. */
mdq_status mdq_fs100_to_dq(const mdq_fs100_pose *p, double dest[8]);
/* Unit dual quaternion in mm -> controller units, rounded to nearest; MDQ_E_RANGE when a
   value does not fit int32 (|x| > 2147 m). */
mdq_status mdq_fs100_from_dq(const double x[8], mdq_fs100_pose *dest);

/* ------------------------------------------------- symmetric eigen / SVD ---- */
#define MDQ_EIG_MAX 8          /* largest n accepted by mdq_eig_sym and mdq_svd */
#define MDQ_EIG_MAX_SWEEPS 50  /* cyclic Jacobi sweep cap */

/* Eigen-decomposition of a symmetric n x n matrix A (row-major, 1 <= n <= MDQ_EIG_MAX;
   only the upper triangle is read). Cyclic Jacobi with threshold pivoting.
   ORDER: eigenvalues w[0] <= w[1] <= ... <= w[n-1] (ASCENDING, like Eigen's
   SelfAdjointEigenSolver). V (n x n, row-major) holds the eigenvector of w[k] in COLUMN k
   (V[i*n + k]), orthonormal, each with its largest-magnitude component positive.
   A is not modified; w and V must not alias A (MDQ_E_RANGE if they do). */
mdq_status mdq_eig_sym(const double *A, int n, double *w, double *V);

/* Thin SVD A = U diag(s) V^T of an m x n matrix (row-major, m >= 1, 1 <= n <= MDQ_EIG_MAX)
   by one-sided Jacobi on a copy. ORDER: s[0] >= s[1] >= ... >= s[n-1] >= 0 (DESCENDING,
   like Eigen's JacobiSVD). V (n x n, row-major): right singular vector of s[k] in COLUMN k,
   largest-magnitude component positive. work: caller scratch of m*n doubles (must not
   alias A: MDQ_E_RANGE). U is not returned (the hand-eye method needs only V). */
mdq_status mdq_svd(const double *A, int m, int n, double *s, double *V, double *work);

/* ------------------------------------------------------------- hand-eye ---- */

typedef enum { MDQ_EYE_TO_HAND = 0, MDQ_EYE_IN_HAND = 1 } mdq_setup;

/* "eye-to-hand" / "eye-in-hand" <-> enum (name: "unknown" for an invalid value). Parse
   needs an exact match and returns MDQ_E_RANGE on anything else. */
const char *mdq_setup_name(mdq_setup s);
mdq_status mdq_setup_parse(const char *name, mdq_setup *dest);

/* Relative motions from two absolute samples i, j such that A X = X B (paper eq. AX = XB):
     eye-to-hand: A = T_robot_ee,i * T_robot_ee,j^-1,  B = T_cam_target,i * T_cam_target,j^-1
     eye-in-hand: A = T_robot_ee,j^-1 * T_robot_ee,i,  B = T_cam_target,j * T_cam_target,i^-1 */
mdq_status mdq_he_motion_from_samples(mdq_setup setup,
                                      const double T_robot_ee_i[8], const double T_cam_target_i[8],
                                      const double T_robot_ee_j[8], const double T_cam_target_j[8],
                                      double A[8], double B[8]);

/* Q_AB = [A^+] - [B^-] (8x8, row-major) so that Q_AB x = vec(A x - x B) (paper eq. 6/7);
   Q_AB = [[Q11, 0], [Q21, Q22]] with Q22 = Q11. Signs of A, B are taken as given. */
mdq_status mdq_he_motion_matrix(const double A[8], const double B[8], double Q[64]);

/* Absolute-sample matrix M_i (8x8, row-major) with M_i x = y for the true X, Y:
     eye-to-hand: M_i = [T_robot_ee,i^*  +] [T_cam_target,i -]   (y = e_i^* x c_i)
     eye-in-hand: M_i = [T_robot_ee,i    +] [T_cam_target,i -]   (y = e_i  x c_i)
   For any two samples, Q_AB of their motion equals (left/right unit factors times)
   M_j - M_i; see mdq_he_state for how the accumulator uses this. */
mdq_status mdq_he_sample_matrix(mdq_setup setup, const double T_robot_ee[8],
                                const double T_cam_target[8], double M[64]);

#define MDQ_HE_PENDING_MAX 8   /* near-180-degree inputs held until their sign is known */

/* The online accumulator: fixed size, caller-allocated, no heap, O(1) per sample.
 *
 * What it represents. Let the stacked system be T x = 0 with T = [[T11, 0], [T21, T11]]
 * (paper eqs. 8-12). The state holds the 8x8 normal matrix N = T^T T =
 *     [[T11'T11 + T21'T21, T21'T11], [T11'T21, T11'T11]]
 * over these rows:
 *   - every motion added with mdq_he_add_motion contributes its Q_AB (8 rows);
 *   - the absolute samples 1..n contribute ALL n(n-1)/2 pairs i < j, each pair as the 8 rows
 *     (M_i - M_j) (the pair's motion equation multiplied on the left and right by unit dual
 *     quaternions: the real rows are exactly as long as the paper's Q11 rows of that
 *     motion, the dual rows equal them up to that known unit factor). Using
 *       sum_{i<j} (M_i - M_j)^T (M_i - M_j) = n * sum_i (M_i - Mbar)^T (M_i - Mbar),
 *     a group keeps the running mean Mbar and the centred scatter (Welford/Chan updates,
 *     numerically stable), so no history is stored. Its real block is n^2 I - S^T S with
 *     S = sum of the real blocks, the closed form of the all-pairs T11'T11.
 * Signs. q and -q are one rotation, but M_i must be sign-consistent. A sample joins a group
 * with the sign that makes trace(M_i^T S) >= 0, S over the group; for exact data that trace
 * is 4 s_i sum_j cos^2(theta_ij/2), a sum of squares, trusted when it is >= 0.1 * 4 (one
 * earlier sample within ~143 degrees is enough, with margin for degrees of noise). Below
 * that, if the decided data already fix the rotation (the solve's own tests pass), the
 * provisional rotation q votes: sign of (M_i q).(Mbar q), trusted when |.| >= 0.5 (exact
 * data give +-1). Samples still undecidable against `main` form the `side` group
 * (consistent among themselves); a later sample decisive for both groups fixes their
 * relative sign and merges them. A motion's sign is chosen so that A.w * B.w >= 0 when
 * |A.w B.w| >= 0.1, else by the vote (A q).(q B). What stays undecidable is held in
 * `pending` (re-tried after every accepted input), and at solve time each remaining choice
 * (side group, pending input) takes the sign whose merged system fits best (smaller l0 / l3
 * of T11'T11): the true sign fits exactly, the other does not.
 * Fields are readable but should only be changed through mdq_he_* functions. */
typedef struct {
    int64_t n;                /* samples in the group */
    double mean[32];          /* Mbar: real block (4x4) then dual block (4x4), row-major */
    double scatter[64];       /* sum_i (M_i - Mbar)^T (M_i - Mbar), 8x8 row-major */
} mdq_he_group;

typedef struct {
    mdq_setup setup;
    mdq_he_group main;        /* the sign-decided absolute samples */
    mdq_he_group side;        /* consistent among themselves, sign against main unknown */
    int64_t n_motions;        /* sign-decided motions */
    double motion_ntn[64];    /* sum over those motions of Q_AB^T Q_AB, 8x8 row-major */
    int n_pending;
    struct {
        int is_motion;        /* 1: a = A, b = B; 0: a = T_robot_ee, b = T_cam_target */
        double a[8], b[8];
    } pending[MDQ_HE_PENDING_MAX];
} mdq_he_state;

/* Empty accumulator for a setup. */
mdq_status mdq_he_init(mdq_he_state *st, mdq_setup setup);

/* Add one absolute sample (T_robot_ee, T_cam_target as unit dual quaternions in the
   caller's length unit). Checked: finite, unit within MDQ_UNIT_TOL; normalised before use.
   Returns MDQ_OK when accumulated or held as pending; MDQ_E_SIGN_AMBIGUOUS when it had to
   be held but the pending buffer is full. On any error the state is unchanged. O(1). */
mdq_status mdq_he_add_sample(mdq_he_state *st, const double T_robot_ee[8],
                             const double T_cam_target[8]);

/* Add one motion pair (A robot side, B camera side, A X = X B; see
   mdq_he_motion_from_samples for what A and B are in each setup). Same checks. O(1). */
mdq_status mdq_he_add_motion(mdq_he_state *st, const double A[8], const double B[8]);

/* The accumulated 8x8 normal matrix T^T T (row-major) as documented above, over the
   sign-decided data only (main group and decided motions; not side or pending), and the
   number of 8-row blocks (motions + n(n-1)/2 pairs) it holds. */
mdq_status mdq_he_normal(const mdq_he_state *st, double NtN[64], int64_t *n_blocks);

typedef struct {
    int max_iterations;   /* Algorithm 1 iteration cap (default 0 = the two-stage closed
                             form; 20 is plenty when enabled) */
    double tolerance;     /* stop when the relative residual decrease is below (1e-12) */
} mdq_he_options;
/* Why Algorithm 1 is off by default: it lowers the weighted algebraic residual, and on
   synthetic data with noise it lowered the true error several-fold (docs/benchmarks.md;
   tests/test_handeye.c prints both), but on the 42 real jhu pairs it raised the geometric
   AX-XB residuals (rotation 5.750 -> 5.841 deg RMS, translation 76.29 -> 77.58 mm), where the
   two-stage answer is no worse than OpenCV's Park method in rotation. The maximum-likelihood
   refinement (mdq_refine_*) is the accurate path. */

/* Defaults as stated in mdq_he_options. */
mdq_status mdq_he_options_default(mdq_he_options *opt);

typedef struct {
    double dq[8];                /* X as a unit dual quaternion (P.w >= 0), caller's unit */
    double residual;             /* sqrt(x' N x / blocks): RMS of |Q_AB x| over the rows.
                                    Evaluated from the normal matrix, so its floor is
                                    ~1e-8 of the data's scale even for exact data */
    double residual_rotation;    /* 2 * RMS |real rows|  (~ radians of AX-XB rotation) */
    double residual_translation; /* 2 * RMS |dual rows|  (~ caller's length unit) */
    double condition;            /* sqrt(l3 / l1) of T11'T11 (l0 <= l1 <= l2 <= l3):
                                    1 is ideal, large is ill-posed, inf when l1 = 0 */
    double eigenvalues[4];       /* of T11'T11 / blocks, ascending; l0 ~ 0 for exact data */
    int iterations;              /* Algorithm 1 iterations performed */
    int64_t n_samples, n_motions, n_blocks;
    int n_pending;               /* side-group samples and pending inputs whose sign was
                                    decided at solve time (all are included) */
} mdq_he_result;

/* Solve (paper Section 2 and Algorithm 1):
     1. real part q = eigenvector of the smallest eigenvalue of T11'T11 (= smallest right
        singular vector of T11);
     2. dual part q' from T21 q + T11 q' = 0 in least squares with q'.q = 0 (eq. 12);
     3. Algorithm 1: Gauss-Newton steps on the unit dual quaternion minimising
        |T11 q|^2 + w^2 |T21 q + T11 q'|^2, w^2 fixed from the step-2 residuals so both
        row families weigh alike, until the residual stops improving (options).
   The side group and pending inputs are sign-resolved (see mdq_he_state) and included.
   Errors: MDQ_E_TOO_FEW (fewer than 3 samples / 2 motions' worth of rows),
   MDQ_E_DEGENERATE (l1 <= 1e-12 l3, or l1 <= 4 l0: rotation axes do not span two
   directions, X is not observable). `opt` may be NULL (defaults). st is not modified. */
mdq_status mdq_he_solve(const mdq_he_state *st, const mdq_he_options *opt,
                        mdq_he_result *res);

/* Dual-arm relations (SDA5F, two cameras, poses in one robot base frame).
   Eq. (1):  q_ca1_ca2 = q_ca1_robot * q_robot_ca2 = conj(q_robot_ca1) * q_robot_ca2. */
mdq_status mdq_he_cam_to_cam(const double q_robot_ca1[8], const double q_robot_ca2[8],
                             double q_ca1_ca2[8]);
/* Eqs. (15), (16): a camera seen from the other arm's flange,
   q_e_ca = q_e_robot * q_robot_ca = conj(q_robot_e) * q_robot_ca.
   (15): e = e2 (arm 2 flange), ca = ca1;  (16): e = e1, ca = ca2. */
mdq_status mdq_he_cam_to_flange(const double q_robot_e[8], const double q_robot_ca[8],
                                double q_e_ca[8]);

/* ---- refine ---- */
/* Maximum-likelihood refinement under the ABSOLUTE-pose model (issue 3, "beyond the paper").
 *
 * Model. Every sample i is a robot pose E_i = T_robot_ee,i (taken as exact) and a camera
 * measurement C_i = T_cam_target,i with noise in its own frame:
 *     eye-to-hand: predicted C_i = X^-1 E_i Y     (X = T_robot_cam, Y = T_ee_target)
 *     eye-in-hand: predicted C_i = X^-1 E_i^-1 Y  (X = T_ee_cam,   Y = T_robot_target)
 * Residual of a sample, D_i = predicted^-1 * measured = (R_D, t_D) split into rotation and
 * translation (not the coupled SE(3) log):
 *     r_rot,i = log(R_D) (rad, 3-vector),   r_trans,i = t_D = R_pred^T (t_meas - t_pred)
 *     (caller's length unit), so |r_trans,i| = |t_meas - t_pred|.
 * Cost  sum_i w_r |r_rot,i|^2 + w_t |r_trans,i|^2 over the inlier samples, w = 1/variance,
 * minimised by Levenberg-Marquardt over the 12 parameters of X and Y (right perturbations
 * X <- X (Exp(phi_x), rho_x): R_X <- R_X Exp(phi_x), t_X <- t_X + R_X rho_x; same for Y),
 * a 12x12 normal matrix solved by Cholesky: fixed memory, no heap.
 * Loop (mdq_refine_solve):
 *   1. start: X from the O(1) closed form (mdq_he_solve with default options on all
 *      samples), Y = chordal (quaternion-eigenvector) mean of the per-sample Y_i = A_i X C_i
 *      (A_i = E_i^-1 eye-to-hand, E_i eye-in-hand) with the mean translation;
 *   2. LM on all samples, variances from a robust scale (MAD: median |r|^2 / 2.366, the
 *      median of chi-square with 3 dof);
 *   3. repeat up to max_reweights times: flag as outliers the samples with
 *      |r_rot| > k sqrt(3) sigma_r or |r_trans| > k sqrt(3) sigma_t (per-axis sigmas,
 *      sqrt(3) sigma = RMS magnitude of a 3-vector residual; k = outlier_threshold;
 *      the first pass uses the MAD scale over all samples, later ones the inlier estimate),
 *      re-estimate the two variances from the inliers, sigma^2 = sum |r|^2 / (3 n_in - 6),
 *      and re-solve; stop when the inlier set and both variances are stable (1e-3).
 * Uncertainty. cov = (J^T W J)^-1 at the optimum with W from the estimated variances; its
 * 6x6 X block is over (phi_x, rho_x). sigma_rotation_rad = sqrt(trace(cov_phi)),
 * sigma_translation = sqrt(trace(cov_rho)): the expected RMS magnitude of the error of X's
 * rotation (rad) and translation (caller's unit). Estimated noise is floored at
 * MDQ_REFINE_NOISE_FLOOR (rad; for translations times the RMS |t| of the data), so exact
 * data gives tiny but finite sigmas and flags no outliers.
 * Observability (always computed, also on MDQ_E_DEGENERATE). w_i = log(R_robot_ee,i R_m^T)
 * with R_m the chordal mean of the robot rotations; the relative rotation of samples i, j
 * is ~ w_i - w_j, so the robot-frame 3x3 scatter S = (1/n) sum (w_i - wbar)(w_i - wbar)^T
 * (the all-pairs scatter over n^2, in O(n)) has eigenvalues s0 <= s1 <= s2 whose square
 * roots are the RMS rotation about its principal axes (rotation_spread_rad).
 *   DEGENERATE: s1 <= 1e-12 s2 (the axes span < 2 directions), or mdq_he_solve
 *               reports MDQ_E_DEGENERATE and the two-stage start fails. mdq_refine_solve then returns MDQ_E_DEGENERATE and fills
 *               only the observability fields.
 *   WEAK:       every relative rotation is under MDQ_REFINE_WEAK_ANGLE (10 deg), or
 *               sqrt(s1) < MDQ_REFINE_WEAK_SPREAD (axes nearly parallel), or
 *               mdq_he_solve's gap test reports MDQ_E_DEGENERATE while s1 > 0 (small,
 *               noisy rotations: the start is then the paper's two-stage estimate without
 *               that test). The full result is given, status MDQ_OK, flagged.
 *   suggested_axis: unit robot-frame axis to rotate the flange about (eigenvector of s0,
 *   the least-excited direction) when not OBSERVABLE, else {0,0,0}.
 *   max_relative_rotation_rad is exact (all pairs) for n <= MDQ_REFINE_EXACT_PAIRS, else
 *   the two-sweep estimate (farthest from sample 0, then farthest from that), a lower bound
 *   within a factor 2. */

#define MDQ_REFINE_NOISE_FLOOR 1e-10
#define MDQ_REFINE_WEAK_ANGLE  0.17453292519943295   /* 10 degrees, rad */
#define MDQ_REFINE_WEAK_SPREAD 0.035                  /* ~2 degrees RMS, rad */
#define MDQ_REFINE_EXACT_PAIRS 2048

/* One stored sample. Filled by mdq_refine_add; fields are readable, do not change them. */
typedef struct {
    double T_robot_ee[8];    /* as given, normalised */
    double T_cam_target[8];  /* as given, normalised */
    double R_a[9], t_a[3];   /* A_i = E_i^-1 (eye-to-hand) or E_i (eye-in-hand), R and t */
    double R_c[9], t_c[3];   /* C_i, R and t */
} mdq_refine_sample;        /* 320 bytes */

/* The sample buffer: a view over CALLER-OWNED storage of `capacity` samples (lcm-lite
 * style: the caller allocates, the library only initialises). Capacity: whatever the
 * caller passes (1 <= capacity <= INT32_MAX); memory = capacity * sizeof(mdq_refine_sample).
 * Past capacity mdq_refine_add returns MDQ_E_FULL and stores NOTHING (the buffer is
 * unchanged, n stays == capacity); the caller decides whether to stop or solve. */
typedef struct {
    mdq_setup setup;
    mdq_refine_sample *samples;  /* caller's array; the library keeps it only in this view */
    int32_t capacity;
    int32_t n;                   /* samples stored, 0..capacity */
} mdq_refine_buffer;

/* Bind buf to caller storage (capacity >= 1) for a setup; n = 0. The storage is not read. */
mdq_status mdq_refine_init(mdq_refine_buffer *buf, mdq_setup setup,
                           mdq_refine_sample *storage, int32_t capacity);

/* Store one absolute sample (unit dual quaternions, caller's length unit; checked finite
   and unit within MDQ_UNIT_TOL, then normalised). Errors: MDQ_E_NULL, MDQ_E_NONFINITE,
   MDQ_E_NOT_UNIT, MDQ_E_FULL (buffer at capacity). On any error the buffer is unchanged. */
mdq_status mdq_refine_add(mdq_refine_buffer *buf, const double T_robot_ee[8],
                          const double T_cam_target[8]);

typedef struct {
    int max_iterations;       /* LM iterations per (re-)solve (default 50, >= 1) */
    int max_reweights;        /* variance / outlier rounds after the first solve
                                 (default 10, >= 0) */
    double outlier_threshold; /* k in RMS residual magnitudes, sqrt(3) sigma (default 4.0,
                                 i.e. chi-square(3) > 48: ~1e-10 false alarms per sample;
                                 0 = keep every sample) */
    double tolerance;         /* stop LM when the relative cost decrease < this (1e-12) */
} mdq_refine_options;

/* Defaults as stated in mdq_refine_options. */
mdq_status mdq_refine_options_default(mdq_refine_options *opt);

typedef enum {
    MDQ_REFINE_OBSERVABLE = 0,
    MDQ_REFINE_WEAK = 1,        /* result given, but poorly conditioned: see message */
    MDQ_REFINE_DEGENERATE = 2   /* X not observable: no result */
} mdq_refine_observability;

typedef struct {
    double X[8];                  /* T_robot_cam (eye-to-hand) / T_ee_cam, P.w >= 0 */
    double Y[8];                  /* T_ee_target (eye-to-hand) / T_robot_target, P.w >= 0 */
    double sigma_rotation_rad;    /* expected RMS rotation error of X (rad) */
    double sigma_translation;     /* expected RMS translation error of X (caller's unit;
                                     the tools report it as sigma_translation_mm) */
    double cov_X[36];             /* 6x6 covariance of (phi_x, rho_x), row-major */
    double noise_rotation_rad;    /* estimated per-axis rotation noise of one sample */
    double noise_translation;     /* estimated per-axis translation noise (caller's unit) */
    double rms_rotation_rad;      /* RMS |r_rot| over the inliers */
    double rms_translation;       /* RMS |r_trans| over the inliers */
    double X_closed_form[8];      /* the starting point (mdq_he_solve), P.w >= 0 */
    int32_t n_samples, n_inliers, n_outliers;
    int iterations;               /* LM iterations, all rounds */
    int reweights;                /* variance / outlier rounds performed */
    mdq_refine_observability observability;
    double rotation_spread_rad[3]; /* sqrt of s0 <= s1 <= s2 (see above) */
    double max_relative_rotation_rad;
    double suggested_axis[3];     /* robot frame, unit; {0,0,0} when OBSERVABLE */
    const char *message;          /* short English diagnosis, static string, never NULL */
} mdq_refine_result;

/* Per-sample output, one per stored sample in buffer order. */
typedef struct {
    double rotation_rad;          /* |r_rot,i| at the solution */
    double translation;           /* |r_trans,i| at the solution (caller's unit) */
    int outlier;                  /* 1: excluded from the final solve */
} mdq_refine_detail;

/* Solve as described above. detail: caller array of at least buf->n entries (REQUIRED:
   it is also the working memory of the inlier set); must not alias the buffer.
   opt may be NULL (defaults). The buffer is not modified.
   Errors: MDQ_E_NULL; MDQ_E_RANGE (bad options); MDQ_E_TOO_FEW (n < 3);
   MDQ_E_DEGENERATE (observability fields of res are valid, the rest unspecified);
   MDQ_E_SIGN_AMBIGUOUS / MDQ_E_NONFINITE from the closed-form start. Weak data: MDQ_OK
   with res->observability == MDQ_REFINE_WEAK. Cost O(n) per LM iteration (plus
   O(n^2) quaternion dots for the exact max_relative_rotation_rad when n <= 2048). */
mdq_status mdq_refine_solve(const mdq_refine_buffer *buf, const mdq_refine_options *opt,
                            mdq_refine_result *res, mdq_refine_detail *detail);

#ifdef __cplusplus
}
#endif
#endif /* MDQ_H */
