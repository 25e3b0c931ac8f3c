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
 * Names            unit suffixes in public names: an angle says _rad (or _deg, _e4deg);
 *                  a length in the caller's unit has no suffix (translation, sigma_
 *                  translation); a fixed unit says it (_um, _us). Dimensionless: none.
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
 * Stack            "stack: N B" after a declaration = its worst-case stack, measured
 *                  (gcc 12 -O2, x86-64, static call graph, libm calls counted 256 B;
 *                  ARM and the method: docs/embedded.md). No heap, no recursion, no VLA.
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
const char *mdq_status_str(mdq_status s); /* stack: 8 B */
/* Short identifier of s, e.g. "MDQ_E_DEGENERATE" -> "degenerate", MDQ_OK -> "ok". */
const char *mdq_status_name(mdq_status s); /* stack: 8 B */

/* Tolerances, named once. */
#define MDQ_UNIT_TOL   1e-3   /* accepted |norm - 1| for input quaternions (then normalised) */
#define MDQ_ORTHO_TOL  1e-3   /* accepted max|R^T R - I| for input rotation matrices */
#define MDQ_EPS        1e-12  /* "zero" for unit-scale quantities (DQ_threshold) */

/* --------------------------------------------------------- quaternions ---- */
/* All q[4] are {w,x,y,z}. */

/* dest = a * b (Hamilton). */
mdq_status mdq_q_mul(const double a[4], const double b[4], double dest[4]); /* stack: 24 B */
/* dest = q* = {w, -x, -y, -z}. */
mdq_status mdq_q_conj(const double q[4], double dest[4]); /* stack: 8 B */
/* dest = q / |q|; MDQ_E_NOT_UNIT if |q| < MDQ_EPS. Any non-zero q is accepted. */
mdq_status mdq_q_normalize(const double q[4], double dest[4]); /* stack: 288 B */
/* dest = q v q* for unit q (checked against MDQ_UNIT_TOL). */
mdq_status mdq_q_rotate(const double q[4], const double v[3], double dest[3]); /* stack: 416 B */
/* Unit quaternion (w >= 0) from a rotation matrix; checks orthonormality and det > 0. */
mdq_status mdq_q_from_matrix(const double R[9], double q[4]); /* stack: 376 B */
/* Rotation matrix of a unit quaternion (norm checked, then normalised). */
mdq_status mdq_q_to_matrix(const double q[4], double R[9]); /* stack: 352 B */
/* q = exp(angle/2 * axis) exactly (so w < 0 when |angle| > pi); axis need not be unit but
   must be non-zero (MDQ_E_RANGE). */
mdq_status mdq_q_from_axis_angle(const double axis[3], double angle, double q[4]);
    /* stack: 320 B */
/* Rotation angle in [0, pi] and unit axis (axis = {1,0,0} when angle < MDQ_EPS). */
mdq_status mdq_q_axis_angle(const double q[4], double axis[3], double *angle); /* stack: 424 B */
/* 4x4 Hamilton matrices: vec(a*b) = H+(a) vec(b) = H-(b) vec(a). Row-major. */
mdq_status mdq_q_hamiplus4(const double a[4], double H[16]); /* stack: 40 B */
mdq_status mdq_q_haminus4(const double b[4], double H[16]); /* stack: 40 B */

/* ---------------------------------------------------- dual quaternions ---- */
/* All x[8] are {P | D} as in the banner. DQ Robotics names: P, D, conj, translation... */

/* dest = a * b  =  Pa Pb + eps (Pa Db + Da Pb). */
mdq_status mdq_dq_mul(const double a[8], const double b[8], double dest[8]); /* stack: 120 B */
/* dest = P* + eps D* (the inverse of a unit dual quaternion). */
mdq_status mdq_dq_conj(const double x[8], double dest[8]); /* stack: 8 B */
/* Inverse of a unit dual quaternion (unit-ness checked, MDQ_E_NOT_UNIT otherwise). */
mdq_status mdq_dq_inv(const double x[8], double dest[8]); /* stack: 464 B */
/* Nearest unit dual quaternion: P/|P|, D/|P| with its component along P removed.
   MDQ_E_NOT_UNIT only when |P| < MDQ_EPS. Sign is kept (no w >= 0 flip). */
mdq_status mdq_dq_normalize(const double x[8], double dest[8]); /* stack: 288 B */
/* Checks x is a unit dual quaternion within MDQ_UNIT_TOL (|P|, and P.D relative to 1+|D|). */
mdq_status mdq_dq_check_unit(const double x[8]); /* stack: 360 B */
/* Pose from a rotation matrix and a translation (t in the caller's length unit). */
mdq_status mdq_dq_from_rt(const double R[9], const double t[3], double dest[8]); /* stack: 480 B */
/* Pose from a quaternion {w,x,y,z} (norm checked then normalised) and a translation. */
mdq_status mdq_dq_from_qt(const double q[4], const double t[3], double dest[8]); /* stack: 416 B */
/* R and t of a unit dual quaternion. */
mdq_status mdq_dq_to_rt(const double x[8], double R[9], double t[3]); /* stack: 496 B */
/* Pose from / to a 4x4 homogeneous matrix, row-major. */
mdq_status mdq_dq_from_matrix4(const double T[16], double dest[8]); /* stack: 592 B */
mdq_status mdq_dq_to_matrix4(const double x[8], double T[16]); /* stack: 608 B */
/* P (the rotation) and t = 2 D P* (the translation). */
mdq_status mdq_dq_rotation(const double x[8], double q[4]); /* stack: 496 B */
mdq_status mdq_dq_translation(const double x[8], double t[3]); /* stack: 496 B */
/* Rotation angle in [0, pi] and axis of P (axis {1,0,0} for a zero angle). */
mdq_status mdq_dq_rotation_angle(const double x[8], double *angle); /* stack: 544 B */
mdq_status mdq_dq_rotation_axis(const double x[8], double axis[3]); /* stack: 528 B */
/* 8x8 Hamilton matrices, row-major: vec(a*b) = H+8(a) vec(b) = H-8(b) vec(a);
   H+8(a) = [[H+(Pa), 0], [H+(Da), H+(Pa)]], H-8(b) = [[H-(Pb), 0], [H-(Db), H-(Pb)]].
   These are the paper's [A^+] and [B^-]. */
mdq_status mdq_dq_hamiplus8(const double a[8], double H[64]); /* stack: 40 B */
mdq_status mdq_dq_haminus8(const double b[8], double H[64]); /* stack: 40 B */
/* Flip the whole 8-vector so P.w >= 0 (ties broken on the first non-zero of x,y,z). */
mdq_status mdq_dq_canonical(const double x[8], double dest[8]); /* stack: 16 B */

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
                                    const double rz_deg, double q[4]); /* stack: 448 B */
/* Inverse: angles in degrees, rx, rz in (-180, 180], ry in [-90, 90]. At ry = +-90
   (gimbal lock) rx is set to 0 and rz carries the rotation. Rz Ry Rx of the result gives R
   back to rounding everywhere, also near the lock (URDF rpy uses it: format.h). */
mdq_status mdq_fs100_q_to_euler_deg(const double q[4], double rxyz_deg[3]); /* stack: 552 B */
/* Controller pose -> unit dual quaternion in mm. */
mdq_status mdq_fs100_to_dq(const mdq_fs100_pose *p, double dest[8]); /* stack: 544 B */
/* Unit dual quaternion in mm -> controller units, rounded to nearest; MDQ_E_RANGE when a
   value does not fit int32 (|x| > 2147 m). */
mdq_status mdq_fs100_from_dq(const double x[8], mdq_fs100_pose *dest); /* stack: 720 B */

/* ------------------------------------------------- symmetric eigen / SVD ---- */
#define MDQ_EIG_MAX 8          /* largest n accepted by mdq_eig_sym and mdq_svd */
#define MDQ_EIG_MAX_SWEEPS 50  /* cyclic Jacobi sweep cap */

/* Eigen-decomposition of a symmetric n x n matrix A (row-major, 1 <= n <= MDQ_EIG_MAX;
   only the upper triangle is read). Cyclic Jacobi with threshold pivoting.
   ORDER: eigenvalues w[0] <= w[1] <= ... <= w[n-1] (ASCENDING, like Eigen's
   SelfAdjointEigenSolver). V (n x n, row-major) holds the eigenvector of w[k] in COLUMN k
   (V[i*n + k]), orthonormal, each with its largest-magnitude component positive.
   A is not modified; w and V must not alias A or each other (MDQ_E_RANGE if they do):
   the eigenvectors are computed in place in V (stack: the 8x8 work copy only). */
mdq_status mdq_eig_sym(const double *A, int n, double *w, double *V); /* stack: 1136 B */

/* Thin SVD A = U diag(s) V^T of an m x n matrix (row-major, m >= 1, 1 <= n <= MDQ_EIG_MAX)
   by one-sided Jacobi on a copy. ORDER: s[0] >= s[1] >= ... >= s[n-1] >= 0 (DESCENDING,
   like Eigen's JacobiSVD). V (n x n, row-major): right singular vector of s[k] in COLUMN k,
   largest-magnitude component positive. work: caller scratch of m*n doubles (must not
   alias A or V: MDQ_E_RANGE). U is not returned (the hand-eye method needs only V). */
mdq_status mdq_svd(const double *A, int m, int n, double *s, double *V, double *work);
    /* stack: 464 B */

/* ------------------------------------------------------------- hand-eye ---- */

typedef enum { MDQ_EYE_TO_HAND = 0, MDQ_EYE_IN_HAND = 1 } mdq_setup;

/* "eye-to-hand" / "eye-in-hand" <-> enum (name: "unknown" for an invalid value). Parse
   needs an exact match and returns MDQ_E_RANGE on anything else. */
const char *mdq_setup_name(mdq_setup s); /* stack: 8 B */
mdq_status mdq_setup_parse(const char *name, mdq_setup *dest); /* stack: 8 B */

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
   For any two samples, Q_AB of their motion equals (left/right unit factors times)
   M_j - M_i; see mdq_he_state for how the accumulator uses this. */
mdq_status mdq_he_sample_matrix(mdq_setup setup, const double T_robot_ee[8],
                                const double T_cam_target[8], double M[64]); /* stack: 856 B */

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
 * that, if the decided data already fix the rotation well (eigenvalues of their T11'T11
 * l1 > 1e-12 l3 and l1 >= 100 l0, so the provisional rotation q is within ~sqrt(l0/l1)
 * <~ 0.1 rad; a looser test let small noisy motions vote half turns wrongly), q votes:
 * sign of (M_i q).(Mbar q), trusted when |.| >= 0.5 (exact data give +-1). Samples still
 * undecidable against `main` form the `side` group
 * (consistent among themselves); a later sample decisive for both groups fixes their
 * relative sign and merges them. A motion's sign is chosen so that A.w * B.w >= 0 when
 * |A.w B.w| >= 0.1, else by the vote (A q).(q B). What stays undecidable is held in
 * `pending` (re-tried after every accepted input). At solve time the remaining choices
 * (the side group as one block, each pending input: at most 1 + MDQ_HE_PENDING_MAX = 9
 * binary choices, 512 combinations) are all scored by the fit of the whole 8-row system
 * (see MDQ_HE_AMBIGUOUS_RATIO) and the best is solved; the rotation rows alone cannot
 * decide: with every relative rotation a half turn several choices fit them exactly.
 *
 * PUBLIC STRUCT, PRIVATE FIELDS (issue 15). The type is complete so that the caller can
 * allocate it the lcm-lite way - static, in its task's memory or inside its own struct,
 * with the right alignment and a compile-time sizeof - and no heap. (An opaque blob with a
 * mdq_he_state_size() would need a caller buffer of unknown alignment, which C99 cannot
 * spell.) Its fields are PRIVATE: their names, meaning and layout may change in any
 * release; nothing outside lib/ reads them (the tools, the daemon and the tests use
 * mdq_he_get_counts, mdq_he_normal and mdq_he_solve). Copying the whole struct (a
 * snapshot) is fine. */
typedef struct {
    int64_t n;                /* samples in the group */
    double mean[32];          /* Mbar: real block (4x4) then dual block (4x4), row-major */
    double scatter[64];       /* sum_i (M_i - Mbar)^T (M_i - Mbar), 8x8 row-major */
} mdq_he_group;

/* Sign-invariant motion statistics of every accepted input (decided, side and pending),
 * for the observability checks of mdq_he_solve (see mdq_he_result); O(1) per input. A
 * sample's robot rotation q (of T_robot_ee) enters as r = ref* q, relative to the first
 * sample's, so that small spreads keep their precision. */
typedef struct {
    int64_t n_samples;        /* absolute samples counted */
    double qq[16];            /* sum of r r^T (upper triangle used), 4x4 row-major */
    double ref[4];            /* the first sample's robot rotation */
    double far[4];            /* r of the sample farthest from ref when it arrived */
    double far_dot;           /* |far.w| = |ref . q_far| */
    double min_dot;           /* smallest |q_i . q_j| over the pairs compared: each sample
                                 against ref and against `far` as it was when it arrived */
    int64_t n_motions;        /* motions counted */
    double vv[9];             /* sum of v v^T, v = vector part of the robot motion A's rotation */
    double min_w;             /* smallest |A.w| */
    double t2;                /* sum of |t|^2 over both poses of every input (length scale) */
} mdq_he_motion_stats;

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
    mdq_he_motion_stats motion;   /* observability statistics (all inputs) */
} mdq_he_state;

/* Empty accumulator for a setup. */
mdq_status mdq_he_init(mdq_he_state *st, mdq_setup setup); /* stack: 8 B */

/* What an accumulator holds, for callers and tests (the fields of mdq_he_state are
   private). */
typedef struct {
    mdq_setup setup;
    int64_t n_samples;        /* absolute samples whose sign is decided (the main group) */
    int64_t n_side;           /* samples consistent among themselves, sign against the
                                 main group still open (chosen at solve time) */
    int64_t n_motions;        /* sign-decided motions */
    int n_pending;            /* inputs held until their sign is known (<= PENDING_MAX) */
} mdq_he_counts;
mdq_status mdq_he_get_counts(const mdq_he_state *st, mdq_he_counts *dest); /* stack: 8 B */

/* Add one absolute sample (T_robot_ee, T_cam_target as unit dual quaternions in the
   caller's length unit). Checked: finite, unit within MDQ_UNIT_TOL; normalised before use.
   Returns MDQ_OK when accumulated or held as pending; MDQ_E_SIGN_AMBIGUOUS when it had to
   be held but the pending buffer is full. On any error the state is unchanged. O(1). */
mdq_status mdq_he_add_sample(mdq_he_state *st, const double T_robot_ee[8],
                             const double T_cam_target[8]); /* stack: 3008 B */

/* Add one motion pair (A robot side, B camera side, A X = X B; see
   mdq_he_motion_from_samples for what A and B are in each setup). Same checks. O(1). */
mdq_status mdq_he_add_motion(mdq_he_state *st, const double A[8], const double B[8]);
    /* stack: 3056 B */

/* The accumulated 8x8 normal matrix T^T T (row-major) as documented above, over the
   sign-decided data only (main group and decided motions; not side or pending), and the
   number of 8-row blocks (motions + n(n-1)/2 pairs) it holds. */
mdq_status mdq_he_normal(const mdq_he_state *st, double NtN[64], int64_t *n_blocks);
    /* stack: 8 B */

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
mdq_status mdq_he_options_default(mdq_he_options *opt); /* stack: 8 B */

/* Observability of X from the robot's rotations; used by the closed form (mdq_he_result)
   and the refinement (mdq_refine_result) with the same rules (see mdq_refine_solve). */
typedef enum {
    MDQ_REFINE_OBSERVABLE = 0,
    MDQ_REFINE_WEAK = 1,        /* result given, but poorly conditioned: see message */
    MDQ_REFINE_DEGENERATE = 2   /* X not observable: no result */
} mdq_refine_observability;

/* The one verdict both use. s: eigenvalues s0 <= s1 <= s2 of the robot-frame rotation
   scatter (rad^2; sqrt(s1) is rotation_spread_rad[1]); max_rel: the largest relative
   rotation (rad); no_rotation: s2 at or below it means the robot never rotates.
     DEGENERATE  s2 <= no_rotation, or s1 <= 1e-12 s2 (every rotation about one axis)
     WEAK        max_rel < MDQ_REFINE_WEAK_ANGLE, or sqrt(s1) < MDQ_REFINE_WEAK_SPREAD
     OBSERVABLE  otherwise.
   *message: the matching static English sentence. Errors: MDQ_E_NULL. */
mdq_status mdq_observability_classify(const double s[3], double max_rel, double no_rotation,
                                      mdq_refine_observability *obs, const char **message);
    /* stack: 288 B */

/* Sign choices at solve time (issue 10): a near-180-degree input whose sign the accumulator
   could not decide is chosen at solve time by the fit of the WHOLE 8-row system, every
   combination of the undecided choices compared. The misfit of a combination is
       (|T11 q|^2 + |T21 q + T11 q'|^2 / L^2) / blocks
   at its two-stage solution x = (q, q'): the rotation rows plus the translation rows over
   L^2, the mean |t|^2 of all input poses (robot and camera), a sign-independent length
   scale (a rotation error of 1 rad weighs like a translation error of L). The best
   combination is solved; sign_fit_ratio = misfit(runner-up) / misfit(best). When it is
   below this constant the data cannot tell the two apart: res.ambiguous = 1.
   Why 20 (measured with the generator of tests/test_halfturn.c): exact half-turn sets give
   1e12 (the cap). With 3 stations 0.02-0.1 rad off the half turns, noise up to 0.01 rad
   and no translation between the stations, a wrong choice sometimes fits better than the
   true one by chance (such a fit has only ~6 residual degrees of freedom): in 200000
   trials the wrong choice won with a ratio above 8 / 16 / 20 / 32 / 64 in 22 / 4 / 2 / 2 /
   0 of them. 20 keeps that near 1e-5 while flagging ~0.2 % of the N = 3 trials whose
   stations are +-500 mm apart (~2 % at +-100 mm, ~38 % at 0 mm, where doubt is right).
   With N = 4 no wrong choice reached a ratio of 3.3 in 100000 trials. */
#define MDQ_HE_AMBIGUOUS_RATIO 20.0

typedef struct {
    double dq[8];                /* X as a unit dual quaternion (P.w >= 0), caller's unit */
    double residual;             /* sqrt(x' N x / blocks): RMS of |Q_AB x| over the rows.
                                    Evaluated from the normal matrix, so its floor is
                                    ~1e-8 of the data's scale even for exact data */
    double residual_rotation;    /* 2 * RMS |real rows|  (~ radians of AX-XB rotation);
                                    DEPRECATED name of residual_rotation_rad (below) */
    double residual_translation; /* 2 * RMS |dual rows|  (~ caller's length unit) */
    double condition;            /* sqrt(l3 / l1) of T11'T11 (l0 <= l1 <= l2 <= l3):
                                    1 is ideal, large is ill-posed, inf when l1 = 0 */
    double eigenvalues[4];       /* of T11'T11 / blocks, ascending; l0 ~ 0 for exact data */
    int iterations;              /* Algorithm 1 iterations performed */
    int64_t n_samples, n_motions, n_blocks;
    int n_pending;               /* side-group samples and pending inputs whose sign was
                                    decided at solve time (all are included) */
    /* sign choices made at solve time (MDQ_HE_AMBIGUOUS_RATIO) */
    double sign_fit_ratio;       /* misfit of the runner-up choice / the chosen one's, in
                                    [1, 1e12] (1e12 also when the best fits exactly);
                                    0 when no sign was left to choose at solve time */
    int ambiguous;               /* 1: the runner-up fits within MDQ_HE_AMBIGUOUS_RATIO: X may
                                    be dq_alternative instead (typically a half turn away) */
    double dq_alternative[8];    /* the runner-up's X when ambiguous, else all zero */
    /* Motion checks, O(1) from mdq_he_motion_stats over every input (decided, side and
       pending), with the refinement's rules and messages (mdq_refine_solve):
         DEGENERATE  s2 <= 1e-24 (the robot never rotates) or s1 <= 1e-12 s2 (every
                     rotation about one axis): mdq_he_solve returns MDQ_E_DEGENERATE; also
                     when the solve's own gap test fails ("rotation axes do not make X
                     observable"), and on MDQ_E_TOO_FEW (message "too few samples: ...");
         WEAK        max_relative_rotation_rad < MDQ_REFINE_WEAK_ANGLE, or
                     sqrt(s1) < MDQ_REFINE_WEAK_SPREAD: the result is given, MDQ_OK;
         OBSERVABLE  otherwise, message "observable".
       s0 <= s1 <= s2 are the eigenvalues of the 3x3 robot-frame rotation scatter S: for
       samples 4 P^T (sum r r^T) P, P = the tangent basis e_k * rm at the chordal mean rm
       (two power steps from the first sample: exact to first order for small spreads,
       where it equals the refinement's S; for wide spreads it saturates, each s_k <= 2),
       for motions 2 sum v v^T (v = vector part of A's rotation, in A's frame: the robot
       base for eye-to-hand, the flange for eye-in-hand), summed and divided by the number
       of inputs. */
    mdq_refine_observability observability;
    double max_relative_rotation_rad; /* the largest relative robot rotation FOUND: over
                                    motions, the largest rotation angle of A (exact); over
                                    samples, the largest among the pairs (sample i, first
                                    sample) and (sample i, the sample farthest from the
                                    first when i arrived) - exact for N <= 3, otherwise a
                                    lower bound of the largest pairwise rotation, at
                                    least half of it */
    double rotation_spread_rad[3];    /* sqrt(s0), sqrt(s1), sqrt(s2): RMS robot rotation
                                    about the principal axes, ascending */
    double suggested_axis[3];    /* unit robot-frame axis of least excitation (eigenvector
                                    of s0) to rotate the flange about when not OBSERVABLE,
                                    else {0,0,0} */
    const char *message;         /* one English sentence (static string; the refinement's
                                    wording where the condition is the same), never NULL
                                    after a solve that got past argument checks */
    double residual_rotation_rad; /* = residual_rotation, named by the unit rule (banner,
                                    "Names"); residual_rotation is DEPRECATED, kept equal
                                    to it for one release (0.2), then removed */
} mdq_he_result;

/* Solve (paper Section 2 and Algorithm 1):
     1. real part q = eigenvector of the smallest eigenvalue of T11'T11 (= smallest right
        singular vector of T11);
     2. dual part q' from T21 q + T11 q' = 0 in least squares with q'.q = 0 (eq. 12);
     3. Algorithm 1: Gauss-Newton steps on the unit dual quaternion minimising
        |T11 q|^2 + w^2 |T21 q + T11 q'|^2, w^2 fixed from the step-2 residuals so both
        row families weigh alike, until the residual stops improving (options).
   The side group and pending inputs are sign-resolved (see mdq_he_state and
   MDQ_HE_AMBIGUOUS_RATIO) and included; when the runner-up combination fits almost as well,
   res.ambiguous = 1 and res.dq_alternative holds its X (the status stays MDQ_OK: the
   caller must not use dq as is). Cost: O(1); with k undecided choices 2^k two-stage fits
   (k <= 9; ~1-2 us each, so 8 choices ~10 us, 512 ~1 ms).
   Errors: MDQ_E_TOO_FEW (fewer than 3 samples / 2 motions' worth of rows),
   MDQ_E_DEGENERATE (the robot rotations span < 2 axes, see observability; or l1 <= 1e-12
   l3, or l1 <= 4 l0: X is not observable). The observability fields and message are
   filled on MDQ_OK, MDQ_E_TOO_FEW and MDQ_E_DEGENERATE. Weak data: MDQ_OK with
   res->observability == MDQ_REFINE_WEAK. `opt` may be NULL (defaults). st is not modified. */
mdq_status mdq_he_solve(const mdq_he_state *st, const mdq_he_options *opt,
                        mdq_he_result *res); /* stack: 3424 B */

/* Dual-arm relations (SDA5F, two cameras, poses in one robot base frame).
   Eq. (1):  q_ca1_ca2 = q_ca1_robot * q_robot_ca2 = conj(q_robot_ca1) * q_robot_ca2. */
mdq_status mdq_he_cam_to_cam(const double q_robot_ca1[8], const double q_robot_ca2[8],
                             double q_ca1_ca2[8]); /* stack: 696 B */
/* Eqs. (15), (16): a camera seen from the other arm's flange,
   q_e_ca = q_e_robot * q_robot_ca = conj(q_robot_e) * q_robot_ca.
   (15): e = e2 (arm 2 flange), ca = ca1;  (16): e = e1, ca = ca2. */
mdq_status mdq_he_cam_to_flange(const double q_robot_e[8], const double q_robot_ca[8],
                                double q_e_ca[8]); /* stack: 696 B */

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
 *   2. LM on all samples, per-axis variances from the robust scale of the starting residuals
 *      (MAD: median |r|^2 / 2.366, the median of chi-square with 3 dof);
 *   3. rounds (at most max_reweights after the first solve), each at the current solution:
 *      - standardised residuals z_i = 3 |r_i|^2 / (3 -+ h_i) per family, h_i the sample's
 *        leverage (trace of its 3x3 block of the hat matrix W^1/2 J (J^T W J)^-1 J^T W^1/2;
 *        "-" for an inlier, whose residual the fit partly absorbs, "+" for a left-out one):
 *        each z_i has mean 3 v and is ~ v chi-square(3). A residual the fit absorbs whole
 *        (3 - h_i < 0.03, e.g. translations at n = 3) tests nothing and is skipped;
 *      - robust scale v_rob = median z / 2.366 over ALL samples, recomputed every round at
 *        the current solution, and a sample is an outlier when z_rot > 3 k^2 v_rob,rot or
 *        z_trans > 3 k^2 v_rob,trans (k = outlier_threshold). So an outlier inflates neither
 *        the scale that tests the others nor, once out, the variances; a flagged sample
 *        comes back when it fits again. A new set is kept only if it holds >= 3 samples and
 *        more than half of them;
 *      - in the first round, when n < 40 (an outlier drags every residual, and the scale,
 *        with it) or when that round flags anything: first 3 rounds of a Cauchy M-estimate
 *        over every sample (cost c2 log(1 + w |r|^2 / c2) per family and sample, c2 =
 *        3 x 2.385^2, 95 % efficiency per axis; robust scale re-estimated at each
 *        solution), then the flagging above, from a fit the outliers do not dominate;
 *      - when the set is unchanged, the variances become their joint maximum-likelihood
 *        values over the inliers, v = sum |r|^2 / (3 n_in) (the weights of the ML estimate
 *        of X, Y), and the rounds stop when the set and both variances are stable (1e-3).
 *   outlier_threshold = 0: no flagging and no M-estimate: the plain joint maximum-likelihood
 *   fit of X, Y and both variances over every sample (tests/test_sigma.c checks it).
 * Error bars (issue 10). With the fit's weights w_f = 1/v_f, A = (J^T W J)^-1 and I_f the
 * part of J^T W J from family f's rows (f = rotation, translation), over the inliers:
 *   - unbiased variances (variance component estimation, exact for the linearised model
 *     also when w_f != 1/v_f): v_rot, v_trans solve
 *       E sum |r_f|^2 = v_f (3 n_in - 2 h_f) + sum_g v_g (w_g / w_f) tr(A I_g A I_f),
 *     h_f = tr(A I_f), h_rot + h_trans = 12. They are noise_rotation_rad^2 and
 *     noise_translation^2 (floored as below);
 *   - degrees of freedom dof_f = 3 n_in - h_f with h_f at the weights 1/v_f: the family's
 *     residuals minus its share of the 12 parameters (dof_rotation + dof_translation =
 *     6 n_in - 12). The rotation residuals depend on 6 parameters, the translation ones on
 *     all 12, and with lever arms of ~500 mm the translation rows also fix most of the
 *     rotations: typically dof_translation ~ 0.4 at n = 3, 3.2 at n = 4, 6.2 at n = 5
 *     (3 n - 6 would say 3, 6, 9);
 *   - sigma_valid = 1 iff n_in >= MDQ_REFINE_SIGMA_MIN_SAMPLES and both dof_f >=
 *     MDQ_REFINE_SIGMA_MIN_DOF. With 3 samples the 9 translation residuals are fewer than
 *     the 12 parameters: how many of them the fit absorbs depends on the estimated variance
 *     ratio itself, which then rests on < 1 dof. Below 3 dof the t factor below exceeds 3
 *     and the variance estimate is too unstable to carry an error bar;
 *   - cov_X = the X block of A (sum_f w_f^2 v'_f J_f^T J_f) A (the covariance of the fit
 *     with its weights), v'_f = v_f dof_f / (dof_f - 2): a sigma built from a variance
 *     estimated with nu dof gives err / sigma ~ Student t(nu), E[(err / sigma)^2] =
 *     nu / (nu - 2); the factor brings RMS(err / sigma) to ~1 at small n. Its 6x6 X block is
 *     over (phi_x, rho_x); sigma_rotation_rad = sqrt(trace(cov_phi)), sigma_translation =
 *     sqrt(trace(cov_rho)): the expected RMS magnitude of the error of X's rotation (rad)
 *     and translation (caller's unit). Measured (tests/test_sigma.c: noise 0.001-0.02 rad
 *     with 100 mm per rad, 300 trials per N and setup): RMS(err / sigma) 0.94-1.09 for
 *     N = 4..10 in both families and setups;
 *   - sigma_valid = 0: sigma_* and cov_X are NaN, the status stays MDQ_OK (X, Y are the
 *     estimate), stations_needed = the smallest k >= 1 with n_in + k >= 4 and
 *     min(dof_f) + 3 k >= MDQ_REFINE_SIGMA_MIN_DOF (each sample brings 3 residuals per
 *     family; a lower bound: "add at least k").
 * Estimated noise is floored at MDQ_REFINE_NOISE_FLOOR (rad; for translations times the
 * RMS |t| of the data), so exact data gives tiny but finite sigmas and flags no outliers.
 * Sign ambiguity (issue 10). When mdq_he_solve reports its sign choice ambiguous
 * (mdq_he_result.ambiguous; sign_fit_ratio is passed through either way), steps 2-3 (and
 * the error bars) also run from its runner-up dq_alternative. Both fits are costed over
 * the inliers of the one kept, with its unbiased variances: C = sum w_rot |r_rot|^2 +
 * w_trans |r_trans|^2, a chi-square. X, Y = the fit of lower C; X_alternative,
 * Y_alternative = the other; alternative_cost_gap = C_other - C >= 0 (0 when, after the
 * runner-up won and was refitted, the costing over its inliers still prefers the first:
 * neither is clearly better). ambiguous = 1 iff
 * the two X are distinct (more than MDQ_REFINE_DISTINCT_ROT rad or MDQ_REFINE_DISTINCT_REL
 * x RMS |t_C| apart; both starts reaching one minimum is no ambiguity) and either
 * sigma_valid = 0 (the noise is not known well enough to call the other worse) or
 * alternative_cost_gap < MDQ_REFINE_AMBIGUOUS_DCOST. Why 16: if the other were the truth
 * and the two fits' predictions differ by d noise units, the gap is ~ N(-d^2, 4 d^2)
 * (linearised), so P(gap >= 16) <= P(Z >= sqrt(16)) = 3e-5 for every d: a gap of 16 rejects
 * the other choice at 4 sigma. Without an ambiguous closed form: ambiguous = 0 and the
 * *_alternative fields are zero. (If the runner-up cannot be refined, ambiguous = 1 and
 * X_alternative = the closed form's dq_alternative.)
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
#define MDQ_REFINE_SIGMA_MIN_DOF     3.0   /* both families' dof at least this ... */
#define MDQ_REFINE_SIGMA_MIN_SAMPLES 4     /* ... and this many inliers: sigma_valid */
#define MDQ_REFINE_SAME_POSE_RAD 1e-4      /* robot rotations this close (rad) and */
#define MDQ_REFINE_SAME_POSE_REL 1e-4      /* translations within this share of the robot
                                              poses' extent: one station (Repeated robot
                                              poses) */
#define MDQ_REFINE_AMBIGUOUS_DCOST   16.0  /* chi-square cost gap: the other is "clearly
                                              worse" (4 sigma, see Sign ambiguity) */
#define MDQ_REFINE_DISTINCT_ROT      1e-4  /* rad: two refined X farther apart are distinct */
#define MDQ_REFINE_DISTINCT_REL      1e-4  /* times RMS |t_C|: the same for translations */

/* One stored sample. Filled by mdq_refine_add / mdq_refine_add_cov; its fields are
   READ-ONLY for the caller (documented for inspection; what `white` holds may change
   between versions: read the covariance through the result, not the sample). */
typedef struct {
    double T_robot_ee[8];    /* as given, normalised */
    double T_cam_target[8];  /* as given, normalised */
    double R_a[9], t_a[3];   /* A_i = E_i^-1 (eye-to-hand) or E_i (eye-in-hand), R and t */
    double R_c[9], t_c[3];   /* C_i, R and t */
    float white[21];         /* has_cov: L^-1, lower triangle packed row by row ([r(r+1)/2
                                + c], c <= r), with L L^T = Sigma_r, the camera covariance in
                                the residual frame (see Weighted samples); else zero. Single
                                precision: a weight needs no more, and it keeps the sample
                                small (88 B more than without) */
    int32_t has_cov;         /* 1: stored by mdq_refine_add_cov with a covariance */
} mdq_refine_sample;        /* 408 bytes (320 before issue 14) */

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
                           mdq_refine_sample *storage, int32_t capacity); /* stack: 8 B */

/* Store one absolute sample (unit dual quaternions, caller's length unit; checked finite
   and unit within MDQ_UNIT_TOL, then normalised). Errors: MDQ_E_NULL, MDQ_E_NONFINITE,
   MDQ_E_NOT_UNIT, MDQ_E_FULL (buffer at capacity). On any error the buffer is unchanged. */
mdq_status mdq_refine_add(mdq_refine_buffer *buf, const double T_robot_ee[8],
                          const double T_cam_target[8]); /* stack: 1912 B */

/* Weighted samples (issue 14.2). mdq_refine_add_cov stores a sample as mdq_refine_add with
 * the 6x6 covariance of its camera pose: cov = the 21 upper-triangle entries (i <= j, row by
 * row: 00 01 .. 05 11 .. 55) over (dtheta, dt), rotation x y z (rad) then translation x y z
 * (caller's length unit), perturbation R_C = Exp(dtheta) R_hat, t_C = t_hat + dt, both in the
 * camera frame (mdq-detect's cov_00 .. cov_55). cov = NULL: exactly mdq_refine_add.
 * Residual frame: with D = Y^-1 A X C (refine.c), d r_rot = Jr^-1(r_rot) R_C^T dtheta and
 * d r_trans = R_D R_C^T dt (no cross terms), so at the fit (R_D ~ I, r ~ 0: second order in
 * the noise) Sigma_r = G Sigma_C G^T with G = blockdiag(R_C^T, R_C^T); its Cholesky factor
 * L (Sigma_r = L L^T) is stored as L^-1 and each residual and Jacobian row set is whitened,
 * e = L^-1 r: generalised least squares, sum_i r_i^T Sigma_r,i^-1 r_i.
 * Solve with covariances (mdq_refine_solve, when EVERY stored sample has one): the weights
 * are the covariances themselves (no estimated variances: rounds as above with the ML
 * variance step left out), the families of the whitened residual are e[0..2] ("rotation")
 * and e[3..5] ("translation"), each ~ chi-square(3) when the covariances are right; the
 * robust scale and outlier flagging, the M-estimate and the leverage work on them unchanged
 * (the robust scale is then a scale factor of the stated covariances, so miscalibrated
 * covariances do not flag everything). cov_X = the (phi_x, rho_x) block of (J^T W J)^-1
 * (known variances: no Student factor); sigma_valid as above. noise_* = RMS per axis of the
 * raw residuals over the inliers; cov_scale = sum e^T e / (6 n_in - 12) over the inliers
 * (~1 when the covariances are right; cov_X is NOT scaled by it). weighted = 1, n_cov = n.
 * Mixed buffers (some samples with a covariance, n_u >= 1 without): both are used. The
 * covariance samples are whitened as above (weight 1); the others get per-axis variances
 * v_rot, v_trans (weights 1/v_f on their raw rows):
 *   - n_u >= MDQ_REFINE_MIXED_MIN_OWN (4, 12 residuals per family): estimated from THEIR
 *     OWN residuals, the steps above restricted to them: start from the MAD of their raw
 *     residuals, ML step v_f = sum |r_f|^2 / (3 n_u,in) over their inliers;
 *   - fewer: v_f = the mean stated per-axis variance of the covariance samples, sum
 *     tr(Sigma_r,f) / (3 n_cov), fixed (a sample without a covariance taken as a draw from
 *     the same stations: its expected |r_f|^2 / 3; 1-3 samples' own 3-9 residuals would let
 *     the fit absorb them and the variance collapse).
 * Robust scale, flagging and the M-estimate work on every sample's z in units of its own
 * weights (whitened, or |r_f|^2 / v_f), each ~ chi-square(3) times one common scale: one
 * median over all samples, the rules above unchanged (so 1-3 samples of either kind are
 * still tested against the others). The samples without a covariance share one variance:
 * on mixed distances their far ones are flagged as the unweighted solve flags them (fewer:
 * the covariance samples fix X better). With own variances a group of them that is bad
 * throughout reads as a noisy group (noise_* large) weighing next to nothing, not as
 * outliers: X and its sigmas then rest on the covariance samples. Error bars: A = (J^T W J)^-1 at the fit's weights,
 * shares h_u,f, h_w,f of the 12 parameters from the leverages of each group; own variances:
 * noise_f = sqrt(sum |r_f|^2 / nu_f) over the inliers without a covariance (unbiased, nu_f =
 * 3 n_u,in - h_u,f), cov_X = the X block of A (sum_f c_f I_u,f + I_w) A with c_f = w_f
 * noise_f^2 nu_f / (nu_f - 2) (the Student factor of their estimated weights, as above) and
 * sigma_valid also needs nu_f >= MDQ_REFINE_SIGMA_MIN_DOF; assigned variances: cov_X = the
 * X block of A, noise_* = RMS per axis of the raw residuals over the inliers. dof_f = 3 n_in
 * - h_u,f - h_w,f; cov_scale = sum e^T e / (6 n_cov,in - h_w,rot - h_w,trans) over the
 * inlier covariance samples only; weighted = 1, n_cov = how many had one. Unlike an
 * all-covariance buffer, a mixed one ranks the stated covariances against estimated
 * variances, so their absolute scale matters: covariances stated c times too small weigh
 * their samples c times too much (cov_scale ~ c says so; the judge reads it). Buffers where
 * every sample or none has a covariance: bit for bit as before this rule. Measured
 * (tests/test_refine_weighted.c, N = 20 at 0.4-2.0 m, 120 cells): half with covariances:
 * RMS error of X 0.33x / 0.27x (rotation / translation) the unweighted solve's (all
 * weighted: 0.19x / 0.12x), RMS(err / sigma) 1.02-1.10; 1-2 without: 0.20x / 0.14x,
 * RMS(err / sigma) 0.92-1.03.
 * Robot noise (the common terms): the covariances describe the CAMERA's error only; a
 * robot adds its own per-station error (repeatability, e.g. 0.02 mm / 0.002 deg), which
 * the stated covariances do not contain, and a detector's covariance model may be off by a
 * common factor (rendered stations: about 1.2-1.4x too small in sigma, docs/benchmarks.md).
 * So a buffer where EVERY sample has a covariance models each sample's residual covariance
 * as
 *     Sigma_i = k G Sigma_C,i G^T + V,   V = diag(v_r I3, v_t I3),  v_r, v_t >= 0,  k >= 1,
 * v_f a common per-axis variance of each family in the residual frame and k a common factor
 * on the stated covariances, all three estimated from the data: after each round's fit,
 * one Fisher-scoring step of the restricted likelihood of (v_r, v_t, k) (the score of a
 * component with dSigma/dtheta = Q: sum over the inliers of u^T Q u - tr(S^-1 Q) +
 * tr(A P^T Q P), u = S^-1 r, P = S^-1 J, A = (J^T S^-1 J)^-1, i.e. the whitened chi-square
 * against its expectation with the fit's share of the 12 parameters taken out; Q = the
 * family's rows for v_f, k's Q = G Sigma_C G^T), bounded (v_f >= 0, k >= 1: a stated
 * covariance is never taken as too large, so conservative ones stay conservative); the
 * round is solved again while a v_f moves by more than 1e-3 of (v_f + k times the family's
 * least stated per-axis variance) or k by more than 1e-3 of k, within max_reweights rounds.
 * When every station's stated covariance is alike, k and v are the same model and the step
 * keeps k (refine.c bounded_step). The whitening of a sample is then by the Cholesky factor
 * of Sigma_i (refine.c white_factor: k^-1/2 N^-1 L^-1 with N N^T = I + L^-1 (V / k) L^-T, so
 * the families' split e[0..2] / e[3..5] holds); every rule above (robust scale, flagging,
 * M-estimate, leverage, cov_X = the X block of (J^T W J)^-1) runs at these weights. When
 * the stated covariances explain the residuals the score at (v = 0, k = 1) is <= 0, the
 * terms stay there and the solve is bit for bit the one without them (by construction: the
 * same whitening arithmetic, no extra round); by chance v > 0 in about 60 % and k > 1 in
 * about 45 % of clean cells (tests/test_refine_weighted.c, N = 20), then small (within
 * their own noise: mean k 1.05), with RMS(err / sigma) 0.96 / 0.96 (rotation / translation)
 * over them all; with the covariances stated 4x too small (in variance) k ~ 3.8-4.0 and
 * RMS(err / sigma) 1.0-1.1. Cost: the scoring steps (up to 8 per round, two passes over the
 * samples each) make a weighted solve 2-4x slower (docs/benchmarks.md "Weighted
 * refinement"). Estimated only with at least MDQ_REFINE_ROBOT_MIN_SAMPLES inlier samples
 * (fewer: v = 0, k = 1, the stated covariances alone) and not in mixed buffers (there the
 * samples without a covariance carry their own variances and the stated covariances are
 * ranked against them as they are; v = 0, k = 1). Model limits: V is isotropic per family
 * in the residual frame; a robot's rotation error also moves the translation residual by
 * its lever arm (|t_Y| eye-to-hand, constant over the stations, so absorbed into v_t;
 * eye-in-hand the lever is the target's distance from the flange, which varies: then v_t
 * is its average); k is one factor for every station (a covariance model wrong by a factor
 * that varies with distance is a trend, below).
 * Reported: robot_noise_rotation_rad = sqrt(v_r), robot_noise_translation = sqrt(v_t),
 * cov_factor = k; cov_scale stays the chi-square per dof of the STATED covariances alone
 * (at the fit; 2-3 on mdq-sim's logs, whose robot error is 0.02 mm / 0.002 deg), cov_scale_model
 * the same with k and V (~1 when the model holds; = cov_scale when v = 0 and k = 1), and
 * cov_trend, the trust check of the common terms: the standardised regression slope of
 * each inlier's z_i = |e_i|^2 (~ chi-square(6)) on its stated share s_i = mean_f k
 * tr_f(Sigma_C,i) / (k tr_f(Sigma_C,i) + 3 v_f), T = sum (s_i - s_bar) z_i / sqrt(12 (z_bar
 * / 6)^2 sum (s_i - s_bar)^2), ~ N(0, 1) when the model holds (0 when v = 0: s does not
 * vary). Residuals that grow with the stated share beyond what k and V explain give a large
 * T (the judge flags T > MDQ_REFINE_COV_TREND_MAX). When every station's stated covariance
 * is alike, s does not vary, T cannot tell, and a common variance and a common factor are
 * then the same model (the error bars hold either way).
 * Measured (tests/test_refine_weighted.c, N = 20 at 0.4-2.0 m): see docs/benchmarks.md
 * "Weighted refinement: robot noise".
 * The incremental path (mdq_refine_inc_*) carries the covariance samples in separate
 * whitened sums (see "refine, incremental").
 * Errors: as mdq_refine_add, and MDQ_E_NONFINITE (an entry is NaN or Inf), MDQ_E_RANGE (not
 * positive definite, numerically singular (a Cholesky pivot below 1e-12 of its diagonal),
 * or an inverse factor beyond single precision). A 21-entry upper triangle is symmetric by
 * construction. On any error the buffer is unchanged. */
mdq_status mdq_refine_add_cov(mdq_refine_buffer *buf, const double T_robot_ee[8],
                              const double T_cam_target[8], const double cov[21]);
    /* stack: 1912 B */

#define MDQ_REFINE_MIXED_MIN_OWN 4   /* samples without a covariance: at least this many to
                                        estimate their variances from their own residuals */
#define MDQ_REFINE_ROBOT_MIN_SAMPLES 8 /* inlier covariance samples to estimate the common
                                          ("robot") variances (Robot noise above) */
#define MDQ_REFINE_COV_TREND_MAX 4.0  /* cov_trend beyond this (4 sigma of N(0, 1)): the
                                         common term does not explain the residuals */

typedef struct {
    int max_iterations;       /* LM iterations per (re-)solve (default 50, >= 1) */
    int max_reweights;        /* rounds (outliers, M-estimate, variances) after the first
                                 solve (default 10, >= 0) */
    double outlier_threshold; /* k: a sample is an outlier when a standardised residual
                                 exceeds k RMS magnitudes of the robust scale, z > 3 k^2
                                 v_rob (default 4.0, i.e. chi-square(3) > 48: ~1e-10 false
                                 alarms per sample with a known scale; measured on clean
                                 data with the estimated one: <= 1 in 300 solves at
                                 N = 4..10, none from N = 10 up). 0 = keep every sample:
                                 the plain maximum likelihood over all of them. The tools'
                                 --outlier-threshold K sets it to K */
    double tolerance;         /* stop LM when the relative cost decrease < this (1e-12) */
} mdq_refine_options;

/* Defaults as stated in mdq_refine_options. */
mdq_status mdq_refine_options_default(mdq_refine_options *opt); /* stack: 8 B */

typedef struct {
    double X[8];                  /* T_robot_cam (eye-to-hand) / T_ee_cam, P.w >= 0 */
    double Y[8];                  /* T_ee_target (eye-to-hand) / T_robot_target, P.w >= 0 */
    double sigma_rotation_rad;    /* expected RMS rotation error of X (rad) */
    double sigma_translation;     /* expected RMS translation error of X (caller's unit;
                                     the tools report it as sigma_translation_mm) */
    double cov_X[36];             /* 6x6 covariance of (phi_x, rho_x), row-major */
    double noise_rotation_rad;    /* estimated per-axis rotation noise of one sample: the
                                     unbiased estimate (see Error bars), dof_rotation dof */
    double noise_translation;     /* the same for translations (caller's unit); from
                                     dof_translation dof, so rough when that is small */
    double rms_rotation_rad;      /* RMS |r_rot| over the inliers */
    double rms_translation;       /* RMS |r_trans| over the inliers */
    double X_closed_form[8];      /* the starting point (mdq_he_solve), P.w >= 0 */
    int32_t n_samples, n_inliers, n_outliers;
    int iterations;               /* LM iterations, all rounds */
    int reweights;                /* rounds performed (outliers, M-estimate, variances) */
    mdq_refine_observability observability;
    double rotation_spread_rad[3]; /* sqrt of s0 <= s1 <= s2 (see above) */
    double max_relative_rotation_rad;
    double suggested_axis[3];     /* robot frame, unit; {0,0,0} when OBSERVABLE */
    const char *message;          /* short English diagnosis, static string, never NULL */
    /* error bars (issue 10, rules under "Error bars" above) */
    int sigma_valid;              /* 1: sigma_*, cov_X are valid error bars; 0: they are
                                     NaN (too few samples or dof), X, Y still the estimate */
    int stations_needed;          /* sigma_valid = 0: add at least this many samples; else 0 */
    double dof_rotation;          /* residual dof of each family: 3 n_in minus its share of */
    double dof_translation;       /* the 12 parameters (trace of its hat-matrix block) */
    /* sign choice (issue 10, rules under "Sign ambiguity" above) */
    int ambiguous;                /* 1: X_alternative fits not clearly worse than X */
    double X_alternative[8];      /* the other refined X when the closed form was
                                     ambiguous, else zero */
    double sign_fit_ratio;        /* mdq_he_result.sign_fit_ratio, passed through */
    double Y_alternative[8];      /* the other refined Y (zero when X_alternative is) */
    double alternative_cost_gap;  /* chi-square cost of the other fit minus X's, >= 0 */
    /* weighted refinement (issue 14.2, rules under "Weighted samples" above) */
    int weighted;                 /* 1: the fit used covariances (every sample had one, or a
                                     mixed buffer: "Mixed buffers" above) */
    int32_t n_cov;                /* samples stored with a covariance */
    double cov_scale;             /* weighted: chi-square per dof of the whitened residuals
                                     of the covariance samples (~1 when the covariances are
                                     right), else 0; against the STATED covariances alone
                                     (without the common term, Robot noise above) */
    /* common per-station variances (Robot noise above) */
    double robot_noise_rotation_rad; /* sqrt(v_r): per-axis, rad; 0 when v_r = 0 or unused */
    double robot_noise_translation;  /* sqrt(v_t): per-axis, caller's unit; 0 likewise */
    double cov_scale_model;       /* weighted: cov_scale with the common term (~1 when the
                                     model holds); = cov_scale when v = 0; else 0 */
    double cov_trend;             /* its trust check (N(0, 1) when the model holds), 0 when
                                     v = 0 or not weighted */
    double cov_factor;            /* weighted: k, the common factor on the stated
                                     covariances (Robot noise above; >= 1, 1 when they
                                     explain the residuals, in mixed buffers and with fewer
                                     than MDQ_REFINE_ROBOT_MIN_SAMPLES inliers); else 0 */
    /* repeated robot poses (Repeated robot poses above) */
    int32_t n_stations;           /* distinct robot poses among the inliers (runs of samples
                                     at one pose); = n_inliers when every pose is distinct */
    double repeat_factor_rotation;   /* d_f: the factor on the variance of X's error from */
    double repeat_factor_translation;/* each family for the samples' sharing (1: none) */
    double repeat_rho_rotation;      /* rho_f: the share of a sample's residual variance */
    double repeat_rho_translation;   /* common to its station (0 when none) */
} mdq_refine_result;

/* Per-sample output, one per stored sample in buffer order. */
typedef struct {
    double rotation_rad;          /* |r_rot,i| at the solution */
    double translation;           /* |r_trans,i| at the solution (caller's unit) */
    int outlier;                  /* 1: excluded from the final solve */
} mdq_refine_detail;

/* Repeated robot poses (issue 14). A robot that stops at a station while the camera keeps
 * streaming (mdqd --pairing interpolate, a CSV recorded at the camera's rate) gives many
 * samples with one robot reading, hence one robot error (and the same view, so much of the
 * same camera error): they are not independent, and error bars that count them as such are
 * too small (10 stations x 30 samples, robot error 0.05 mm / 0.005 deg: RMS err/sigma 5.5 /
 * 6.2, tests/test_refine_repeat.c). mdq_refine_solve therefore groups the inliers into
 * stations: runs of consecutive samples (buffer order) whose robot pose is the run's first
 * within MDQ_REFINE_SAME_POSE_RAD and, per translation axis, MDQ_REFINE_SAME_POSE_REL times
 * the largest per-axis extent of the inliers' robot translations (mdq_refine_same_pose).
 * When some station has more than one sample, each family's standardised residuals u (raw
 * times sqrt of the fit's weight, or whitened) are split as a one-way random effect: MS_W =
 * the within-station mean square over 3 (n - G) dof, MS_B = sum_c m_c |u_bar_c|^2 / (3G -
 * h_f) (h_f = 3n - dof_f), sigma_u^2 = max(0, (MS_B - MS_W) / m~), m~ = (n - sum m_c^2 / n)
 * / (G - 1), rho_f = sigma_u^2 / (sigma_u^2 + MS_W); the samples of a station then weigh on
 * X as (1 + (m_c - 1) rho_f) of them, i.e. the variance of X's error from family f grows by
 * d_f = 1 + rho_f (sum m_c^2 / n - 1): cov_X += s ((d_t - 1) A + (d_r - d_t) A H_r A) (X
 * block; A = (J^T W J)^-1 at the fit's weights, H_r its rotation rows' part, s = tr cov_X /
 * tr A_X, the factors the rules above put on A). The fit itself (X, Y, outliers) is
 * unchanged. Fewer than MDQ_REFINE_SIGMA_MIN_SAMPLES stations: sigma_valid = 0 and
 * stations_needed says how many more. Every pose distinct (G = n): nothing changes, bit for
 * bit. Measured (same test, 80 cells): RMS err/sigma 1.12-1.30 with the robot error
 * (unweighted and weighted, both setups; d_f ~ 20-26), 0.94-1.00 with camera noise only
 * (the samples of a station are then independent draws: d_f ~ 1.1, and averaging them
 * does help). Reported: n_stations, repeat_factor_*, repeat_rho_*. */

/* Whether robot poses A and B (unit dual quaternions) are one station's (*same = 1): their
   rotations within MDQ_REFINE_SAME_POSE_RAD and each translation axis within tol (caller's
   unit). Errors: MDQ_E_NULL, MDQ_E_RANGE (tol < 0 or not finite), MDQ_E_NONFINITE. */
mdq_status mdq_refine_same_pose(const double A[8], const double B[8], double tol, int *same);
    /* stack: 704 B */

/* Solve as described above. detail: caller array of at least buf->n entries (REQUIRED:
   it is also the working memory of the inlier set); must not alias the buffer.
   opt may be NULL (defaults). The buffer is not modified.
   Errors: MDQ_E_NULL; MDQ_E_RANGE (bad options); MDQ_E_TOO_FEW (n < 3);
   MDQ_E_DEGENERATE (observability fields of res are valid, the rest unspecified);
   MDQ_E_SIGN_AMBIGUOUS / MDQ_E_NONFINITE from the closed-form start. Weak data: MDQ_OK
   with res->observability == MDQ_REFINE_WEAK. No error bar (sigma_valid = 0) and an
   ambiguous sign (ambiguous = 1) are MDQ_OK too: the caller reports them. Cost O(n) per
   LM iteration (plus O(n^2) quaternion dots for the exact max_relative_rotation_rad when
   n <= 2048); the ambiguous case runs steps 2-3 twice (three times when the runner-up
   wins). Stack (below, <= 8 KB budget): the closed-form accumulator (sizeof(mdq_he_state))
   plus mdq_he_solve's; the refinement's own arrays (12x12 normal matrices) come after. */
mdq_status mdq_refine_solve(const mdq_refine_buffer *buf, const mdq_refine_options *opt,
                            mdq_refine_result *res, mdq_refine_detail *detail); /* stack: 7952 B */

/* ---- refine, incremental (issue 11.5: a daemon at 100 000 samples) ----
 * The refinement's Gauss-Newton normal equations carried over EVERY sample in O(1) memory
 * and O(1) time per sample, at a fixed linearisation point (X0, Y0) (e.g. a
 * mdq_refine_solve result over a subset). Per family f (rotation, translation) it keeps the
 * UNWEIGHTED sums H_f = sum J_f,i^T J_f,i (12x12, upper triangle), g_f = sum J_f,i^T r_f,i
 * and ss_f = sum |r_f,i|^2, with r_i, J_i the refinement's residual and Jacobian (model and
 * parameters of mdq_refine_solve) at (X0, Y0), so the weights can change at solve time.
 * Solve: delta = -(w_r H_r + w_t H_t)^-1 (w_r g_r + w_t g_t), X = X0 (+) delta (right
 * perturbations), iterated with the joint ML variances v_f = ss_f(delta) / (3 n - h_f),
 * ss_f(delta) = ss_f + 2 g_f.delta + delta^T H_f delta (the linear model), h_f the family's
 * share of the 12 parameters; w_f = 1 / v_f. This is ONE Gauss-Newton step over all samples
 * from (X0, Y0): exact for the linearised model, its error is second order in |delta| (from
 * a start within the error of a few hundred samples, far below the error of 100 000).
 * Error bars: cov_X = the (phi_x, rho_x) block of (J^T W J)^-1 (n large: no Student factor),
 * sigma_* = sqrt(trace) as in mdq_refine_solve; sigma_valid as there (dof >= 3).
 * Outliers: a sample whose |r_rot|^2 > 3 k^2 noise_rotation^2 or |r_trans|^2 >
 * 3 k^2 noise_translation^2 at (X0, Y0) is counted (n_outliers) and not added (k =
 * outlier_threshold, 0 = keep every sample); the noise is the seed fit's.
 * Relinearise: move (X0, Y0) to a better point (X, Y) keeping every sample's information:
 * g_f += H_f delta, ss_f as above, H_f kept (Jacobians of the old samples stay at the old
 * point; later samples are linearised at the new one). Deterministic: results depend only
 * on the samples and the calls, never on time.
 * Covariance samples (issue 14.2; mdq_refine_inc_add_cov, or stored by mdq_refine_add_cov
 * and added by mdq_refine_inc_add_stored): their rows are whitened as in mdq_refine_solve
 * (e = L^-1 r, "Weighted samples") and summed SEPARATELY, weight 1 (known variances):
 * Hw_f, gw_f, ssw_f for the whitened families f = e[0..2], e[3..5], n_white of them, and
 * sv_f = sum of their stated per-family variance tr(Sigma_r,f) (3 axes). The samples without
 * a covariance (n_u = n - n_white) stay in H_f, g_f, ss_f. Solve with
 *     H = w_r H_r + w_t H_t + Hw_r + Hw_t,  g = w_r g_r + w_t g_t + gw_r + gw_t,
 * mdq_refine_solve's mixed rule ("Mixed buffers" above; here own variances from the
 * fixed point below rather than its ML rounds then unbiased values: measured within 0.03
 * sigma of its plain fit (outlier_threshold 0) for half without a covariance, 1e-6 sigma
 * with 1-2):
 *   - n_u >= MDQ_REFINE_MIXED_MIN_OWN: w_f = 1/v_f from the samples WITHOUT a covariance
 *     only, the fixed point v_f = ss_f(delta) / (3 n_u - h_f), h_f = tr(A w_f H_f),
 *     A = H^-1 (their share of the 12 parameters);
 *   - 0 < n_u < MDQ_REFINE_MIXED_MIN_OWN: v_f = sv_f / (3 n_white), the mean stated
 *     per-axis variance of the covariance samples (a sample without one taken as a draw
 *     from the same stations), fixed;
 *   - n_white = 0: exactly the unweighted solve above (bit for bit); n_u = 0: the weighted
 *     one (no variance to estimate).
 * With covariance samples: dof_f = 3 n - tr(A (w_f H_f + Hw_f)), cov_X = the X block of A,
 * cov_scale = ssw(delta) / (6 n_white - tr(A (Hw_r + Hw_t))) (ssw = ssw_r + ssw_t; that of
 * mdq_refine_solve when n_u = 0), weighted = 1, n_cov = n_white. noise_f: the estimated
 * (or assigned) v_f of the samples without one; when n_u = 0, sqrt(cov_scale sv_f /
 * (3 n_white)) (the stated per-axis variance scaled by the fit; mdq_refine_solve reports the
 * raw residuals' RMS there, which the sums cannot). rms_f = sqrt((ss_f(delta) + cov_scale
 * sv_f) / n): the covariance samples' raw residuals estimated from their covariances.
 * Common ("robot") variances: the sums hold FIXED weights, so the whitening of a covariance
 * sample uses inc's robot_var_rotation, robot_var_translation and robot_cov_factor (v_r,
 * v_t, k of Robot noise above; init sets 0, 0, 1: the stated covariances alone) AT ITS ADD:
 * a caller that re-evaluates its stored samples in passes (mdqd) sets them, before a pass,
 * to the last full solve's robot_noise_*^2 and cov_factor (the seed's, then its own fit's
 * over the judged subset) and keeps them for the whole pass; relinearise and merge carry the
 * sums as they are (each sample keeps the terms it was added with; merge takes dst's
 * values). inc_solve does not estimate them (it cannot re-whiten the sums); it reports
 * robot_noise_* = sqrt of inc's values and cov_factor = k, and its cov_scale and
 * cov_scale_model are both the chi-square per dof of the sums (with k and V); noise_* and
 * rms_* scale the stated variances by cov_scale k. robot_cov_factor < 1 or not finite:
 * an add with a covariance returns MDQ_E_RANGE.
 * Gate of a covariance sample: |e_rot|^2 > gate_white or |e_trans|^2 > gate_white at (X0, Y0),
 * each ~ chi-square(3) when the covariances are right; init sets gate_white = 3 k^2 (k =
 * outlier_threshold, the rule of the per-axis gates with the stated covariances as the
 * scale; 3 x 16 = 48: a false alarm 2e-10 per family). Covariances off by a known factor
 * (the seed's cov_scale): the caller may set gate_white = 3 k^2 cov_scale. Relinearise and
 * merge carry the whitened sums like the others (merge adds n_white, sv_f too).
 * Memory: sizeof(mdq_refine_inc) = 5248 B on x86-64 (2680 B before the covariance sums,
 * +2544 B: kept per family like the unweighted ones, so that dof_f stays per family; +24 B
 * for the common terms). */
typedef struct {
    mdq_setup setup;
    double X0[8], Y0[8];                 /* linearisation point, unit, canonical */
    double gate_rotation, gate_translation; /* |r|^2 gates (rad^2, unit^2); 0 = none;
                                            the caller may set them between adds */
    double H_rotation[144], H_translation[144]; /* upper triangles, row-major */
    double g_rotation[12], g_translation[12];
    double ss_rotation, ss_translation;  /* at (X0, Y0) */
    int64_t n, n_outliers;               /* samples added (both groups) / gated out */
    /* covariance samples (issue 14.2, rules above): whitened rows, weight 1 */
    double gate_white;                   /* |e_f|^2 gate per family (chi-square(3)); 0 = none */
    double Hw_rotation[144], Hw_translation[144]; /* upper triangles, e[0..2] / e[3..5] rows */
    double gw_rotation[12], gw_translation[12];
    double ssw_rotation, ssw_translation; /* sum |e_f|^2 at (X0, Y0) */
    double sv_rotation, sv_translation;  /* sum of tr(Sigma_r,f) (rad^2, unit^2) */
    int64_t n_white;                     /* of n: added with a covariance */
    double robot_var_rotation;           /* v_r, v_t (rad^2, unit^2) whitening the covariance */
    double robot_var_translation;        /* samples at their add (>= 0; init: 0) */
    double robot_cov_factor;             /* k of Robot noise likewise (>= 1; init: 1) */
} mdq_refine_inc;

/* Start empty at (X0, Y0) (unit dual quaternions, checked and normalised) with the seed's
   per-axis noise (> 0; e.g. mdq_refine_result.noise_*) and outlier_threshold k >= 0.
   Errors: MDQ_E_NULL, MDQ_E_RANGE (setup, noise, k), MDQ_E_NONFINITE, MDQ_E_NOT_UNIT. */
mdq_status mdq_refine_inc_init(mdq_refine_inc *inc, mdq_setup setup, const double X0[8],
                               const double Y0[8], double noise_rotation_rad,
                               double noise_translation, double outlier_threshold);
    /* stack: 552 B */
/* Add one absolute sample (as mdq_refine_add: checked, normalised). A gated outlier is
   MDQ_OK (counted in n_outliers). On error inc is unchanged. O(1). */
mdq_status mdq_refine_inc_add(mdq_refine_inc *inc, const double T_robot_ee[8],
                              const double T_cam_target[8]); /* stack: 2600 B */
/* Add one absolute sample with the 6x6 covariance of its camera pose (as mdq_refine_add_cov:
   same 21-entry convention and checks; cov = NULL: exactly mdq_refine_inc_add), whitened and
   gated as above. Errors: as mdq_refine_inc_add, and MDQ_E_NONFINITE / MDQ_E_RANGE for a bad
   covariance (mdq_refine_add_cov's). On error inc is unchanged. O(1). */
mdq_status mdq_refine_inc_add_cov(mdq_refine_inc *inc, const double T_robot_ee[8],
                                  const double T_cam_target[8], const double cov[21]);
    /* stack: 2600 B */
/* The step above into res: X, Y, sigma_*, cov_X, noise_*, rms_* (at the solution, linear
   model), dof_*, sigma_valid, n_samples (added + gated), n_inliers, n_outliers,
   weighted, n_cov, cov_scale (covariance samples, above),
   X_closed_form = X0, message; observability OBSERVABLE, other fields zero (the caller
   judges observability on its subset). inc is not modified. Errors: MDQ_E_NULL,
   MDQ_E_TOO_FEW (n < 4), MDQ_E_DEGENERATE (normal matrix not positive definite),
   MDQ_E_NONFINITE. */
mdq_status mdq_refine_inc_solve(const mdq_refine_inc *inc, mdq_refine_result *res);
    /* stack: 2544 B */
/* Add the stored samples buf->samples[first .. first + count) (as mdq_refine_add /
   mdq_refine_add_cov stored them: a sample with has_cov goes into the whitened sums with
   its stored factor, exactly as mdq_refine_inc_add_cov; buf->setup must be inc's) at inc's
   point, gated as mdq_refine_inc_add: a
   Gauss-Newton pass over a caller's buffer, in slices of any size. detail (nullable, count
   entries) receives each sample's |r_rot|, |r_trans| at (X0, Y0) and outlier = 1 when it was
   gated out. Errors: MDQ_E_NULL, MDQ_E_RANGE (setup, range outside the buffer),
   MDQ_E_NONFINITE (inc then holds the slice's samples before the bad one). O(count). */
mdq_status mdq_refine_inc_add_stored(mdq_refine_inc *inc, const mdq_refine_buffer *buf,
                                     int32_t first, int32_t count, mdq_refine_detail *detail);
    /* stack: 2096 B */
/* dst += src (sums, counts): both at the same linearisation point (to 1e-12 relative per
   component; relinearise one first) and setup, else MDQ_E_RANGE. Errors: MDQ_E_NULL, MDQ_E_RANGE. */
mdq_status mdq_refine_inc_merge(mdq_refine_inc *dst, const mdq_refine_inc *src); /* stack: 8 B */
/* Move the linearisation point to (X, Y) (e.g. the last solve's X, Y). Errors as init. */
mdq_status mdq_refine_inc_relinearise(mdq_refine_inc *inc, const double X[8],
                                      const double Y[8]); /* stack: 1232 B */

/* ---- diagnose ---- */
/* Convention and unit checks (issue 10): do the samples fit the convention they were given
 * in, or does an alternative explain them far better? The given convention is the buffer's
 * setup with its poses as stored (E_i = T_robot_ee,i, C_i = T_cam_target,i); the others:
 *   MDQ_DIAG_INVERT_ROBOT  E_i -> E_i^-1. Identical to the OTHER SETUP (eye-to-hand
 *                          E_i Y = X C_i is eye-in-hand's E_i^-1 X C_i = Y, same X and Y):
 *                          no data can tell "wrong --setup" from "robot poses inverted".
 *   MDQ_DIAG_INVERT_CAM    C_i -> C_i^-1 (camera-in-target given for target-in-camera).
 *   MDQ_DIAG_INVERT_BOTH   both.
 * Two classes. Inverting both sides turns E Y = X C into E X' = Y' C, the same chain with
 * X' = Y and Y' = X (likewise for eye-in-hand), so GIVEN and INVERT_BOTH fit the data
 * equally well, and so do INVERT_ROBOT and INVERT_CAM: exact data cannot tell the two
 * members of a class apart, only which class fits. The class test is the verdict; within
 * a class only the noise hints at the member: a pose's rotation noise leaks into the
 * translation of its inverse (|t| x angle), so the member that keeps the poses as they
 * were measured fits the translations better. That hint assumes the camera measures the
 * target in its own frame (PnP-like) and the robot reports the flange in its base; it is
 * reported (member_ratio, swap_ratio) but never sets `inconsistent`.
 * Scale: s such that the robot translations times s match the camera's (1000 when the
 * robot poses are in metres and the camera's in millimetres, 1/1000 the other way round).
 *
 * Method, per convention (the transformed samples computed on the fly, nothing copied):
 *   1. R_X from the closed form (mdq_he_init / add_sample / solve on the transformed
 *      samples; when its gap test fails, the smallest eigenvector of T11'T11 instead);
 *   2. up to MDQ_DIAG_GN_ITERATIONS Gauss-Newton steps on (R_X, t_X, t_Y, s) over the
 *      translation rows r_i = R_A' (R_X t_C' + t_X) + s t_A' - t_Y (the chain Y = A' X C',
 *      A' = E^-1 eye-to-hand, E eye-in-hand, then inverted or not): the translations fix
 *      R_X far better than the closed form when the rotations are small or noisy. Run
 *      from the closed form and from the rotation that best maps the centred camera
 *      translations onto the robot's (Horn's method, right for small robot rotations);
 *      the better least-squares fit with s > 0 is kept (s < 0 is a mirror image);
 *   3. R_Y = chordal mean of R_A' R_X R_C';
 *   4. residuals per sample: |r_rot| = angle of R_Y^T R_A' R_X R_C', |r_trans| = |r_i| (in
 *      the camera's length unit, like the refinement's); medians over the samples (over a
 *      stride of MDQ_DIAG_MEDIAN_MAX of them when n is larger);
 *   5. when n >= MDQ_DIAG_TRIM_MIN_SAMPLES and some sample lies beyond MDQ_DIAG_INLIER_K
 *      medians in either family, 1-4 again on the other samples (medians still over all).
 * Misfit of convention c = max(median |r_rot| / best median |r_rot| over the four,
 * median |r_trans| / best median |r_trans|) (medians floored at MDQ_DIAG_NOISE_FLOOR):
 * 1 for the best-fitting convention, large for one that does not fit. |r_trans| is taken
 * at s = 1 or at scale_snapped, whichever fits better, so a unit mistake does not hide
 * the convention.
 * Verdict (n >= MDQ_DIAG_MIN_SAMPLES), a residual ratio of robust (median) scales:
 *   fit_ratio = min(misfit GIVEN, INVERT_BOTH) / min(misfit INVERT_ROBOT, INVERT_CAM);
 *   inconsistent = fit_ratio > MDQ_DIAG_RATIO, or scale_snapped != 1 and
 *   scale_fit_ratio > MDQ_DIAG_RATIO.
 * Measured (tests/test_diagnose.c prints them): correct data gives fit_ratio 0.027 (jhu,
 * 42 real pairs), 0.020 (ETH, 85 real stations) and below 1 over the synthetic grid with
 * N >= 5 (noise 0.001-0.02 rad, 100 mm/rad, motions 0.1-2 rad, 20 % outliers: ~0.3 at
 * worst, 0 of ~50 000 trials above 1); a wrong setup or an inverted side gives 37 (jhu)
 * and 49 (ETH), >= 32 on synthetic data with N >= 10 (also with 6-degree motions and
 * 20 % outliers; misses only at N = 5-6). Scale: scale_fit_ratio 1 for correct data (s
 * stays within 0.95-1.1, nothing snaps), 45-53 on the real sets, >= 55 synthetic.
 * Cost: 0.7-1.5x one mdq_refine_solve on the same samples (O(n) per convention).
 * Memory: fixed, on the stack: ~4.6 KB of its own (one mdq_he_state, shared with the
 * median buffers) plus mdq_he_solve's (the total is written after the declaration). */
typedef enum {
    MDQ_DIAG_GIVEN = 0,
    MDQ_DIAG_INVERT_ROBOT = 1,   /* = the other setup */
    MDQ_DIAG_INVERT_CAM = 2,
    MDQ_DIAG_INVERT_BOTH = 3,    /* = the other setup with the camera poses inverted */
    MDQ_DIAG_COUNT
} mdq_diag_convention;

#define MDQ_DIAG_RATIO        10.0  /* fit_ratio / scale_fit_ratio above this: inconsistent */
#define MDQ_DIAG_MIN_SAMPLES  5     /* fewer: no verdict (inconsistent stays 0); at N = 4
                                       the 10 translation parameters leave 2 residuals and
                                       one outlier can make a wrong convention fit best */
#define MDQ_DIAG_SNAP_TOL     0.1   /* the scale snaps to a common factor within 10 % */
#define MDQ_DIAG_NOISE_FLOOR  1e-9  /* median floor (rad; translations times RMS |t_cam|) */
#define MDQ_DIAG_MEDIAN_MAX   192   /* medians over at most this many samples (a stride) */
#define MDQ_DIAG_GN_ITERATIONS 4    /* Gauss-Newton steps per fit (step 2) */
#define MDQ_DIAG_INLIER_K     3.0   /* refit without samples beyond this many medians */
#define MDQ_DIAG_TRIM_MIN_SAMPLES 10 /* refit (step 5) only from this many samples */
#define MDQ_DIAG_HINT_RATIO   2.0   /* member_ratio / swap_ratio above this: a hint */
#define MDQ_DIAG_HINT_MIN_SAMPLES 10 /* hints only from this many samples */

typedef struct {
    /* per convention, indexed by mdq_diag_convention */
    double misfit[MDQ_DIAG_COUNT];              /* as above, >= 1; HUGE_VAL if unsolvable */
    double misfit_rotation_rad[MDQ_DIAG_COUNT]; /* median |r_rot| (rad) */
    double misfit_translation[MDQ_DIAG_COUNT];  /* median |r_trans| (camera's unit) */
    /* the verdict */
    double fit_ratio;          /* the class ratio above: < 1 the given class fits better
                                  (correct data: ~0.02-0.3); > MDQ_DIAG_RATIO the other
                                  class fits that many times better */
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
    double scale;              /* least-squares s (1 for consistent units) */
    double scale_snapped;      /* s rounded to a common factor (1000, 1/1000, 25.4, 1/25.4,
                                  100, 1/100, 10, 1/10) within MDQ_DIAG_SNAP_TOL, else 1 */
    double scale_fit_ratio;    /* median |r_trans| at s = 1 / at s = scale_snapped (1 when
                                  nothing snapped) */
    double rms_robot_translation;   /* RMS |t| of T_robot_ee (caller's unit) */
    double rms_camera_translation;  /* RMS |t| of T_cam_target (caller's unit) */
} mdq_diagnosis;

/* "given", "invert-robot", "invert-cam", "invert-both" ("unknown" otherwise). */
const char *mdq_diag_convention_name(mdq_diag_convention c); /* stack: 8 B */

/* Diagnose the samples of buf (its setup is the given convention). Errors: MDQ_E_NULL;
   MDQ_E_RANGE (bad setup); MDQ_E_TOO_FEW (n < 3). With n < MDQ_DIAG_MIN_SAMPLES the
   fields are filled but inconsistent is 0. When the given convention cannot be fitted at
   all (e.g. no rotation), MDQ_OK with every misfit HUGE_VAL, ratios 1, inconsistent 0.
   The buffer is not modified. */
mdq_status mdq_he_diagnose(const mdq_refine_buffer *buf, mdq_diagnosis *out); /* stack: 9840 B */


/* ============================================================================================
 * Pairing engine (pair.c, prefix mdq_pair_): which robot pose belongs to a camera image.
 * One implementation for mdqd (live) and mdq-calibrate --robot/--camera (offline).
 * Times int64 microseconds on the robot's clock; poses unit dual quaternions T_robot_ee in the
 * caller's translation unit (mm in mdqd); quaternions {w,x,y,z}. No heap: the caller owns the
 * ring storage and the clock-offset scratch. The query result (ok / no robot / gap / moving /
 * duplicate) is an mdq_pair_result out-parameter; the mdq_status says whether the call ran.
 * ========================================================================================== */
#define MDQ_PAIR_SPEED_BASELINE_US 100000  /* angular speed over >= this baseline (clock offset) */
#define MDQ_PAIR_SPEED_MAX_RAD_S   20.0    /* faster "motion" is a tracking glitch: dropped */
#define MDQ_PAIR_SPEED_SMOOTH      5       /* moving-average half width, grid steps */
#define MDQ_PAIR_CLOCK_MIN_OVERLAP 50      /* grid steps both speeds must share */

typedef enum {
    MDQ_PAIR_OK = 0,
    MDQ_PAIR_NO_ROBOT,   /* no robot poses bracketing t */
    MDQ_PAIR_GAP,        /* bracketing poses further apart than max_gap_us */
    MDQ_PAIR_MOVING,     /* settle: a pose in the window moved more than the limits */
    MDQ_PAIR_DUPLICATE   /* insert: a pose with this time is already held (not stored) */
} mdq_pair_result;

typedef struct {
    int64_t t_us;        /* robot clock */
    double dq[8];        /* T_robot_ee, unit */
} mdq_pair_pose;

/* Robot pose history over caller storage, sorted by t_us (oldest first). Full: the oldest
   half is dropped (amortised O(1)). Fields are read-only for the caller. */
typedef struct {
    mdq_pair_pose *p;
    int n, cap;
} mdq_pair_ring;

/* storage[cap] stays the caller's; cap >= 2. MDQ_E_NULL, MDQ_E_RANGE. */
mdq_status mdq_pair_ring_init(mdq_pair_ring *r, mdq_pair_pose *storage, int cap); /* stack: 8 B */
/* Insert in time order (late poses are sorted in). *result = MDQ_PAIR_OK or
   MDQ_PAIR_DUPLICATE. MDQ_E_NULL. */
mdq_status mdq_pair_ring_insert(mdq_pair_ring *r, int64_t t_us, const double dq[8],
                                mdq_pair_result *result); /* stack: 336 B */
/* Interpolation between a (u = 0) and b (u = 1): rotation slerp (shorter arc), translation
   linear; dest may alias a or b. MDQ_E_NULL, MDQ_E_NONFINITE. */
mdq_status mdq_pair_interp(const double a[8], const double b[8], double u, double dest[8]);
    /* stack: 920 B */
/* How far apart two poses are: |t_a - t_b| (caller's unit) and the rotation angle between
   them in [0, pi] (either quaternion sign). Either output may be NULL. */
mdq_status mdq_pair_pose_distance(const double a[8], const double b[8], double *translation,
                                  double *rotation_rad); /* stack: 608 B */
/* Pose at t: the held pose at exactly t, else interpolated between the bracketing poses.
   *result MDQ_PAIR_OK (dest set), MDQ_PAIR_NO_ROBOT, MDQ_PAIR_GAP. MDQ_E_NULL. */
mdq_status mdq_pair_at(const mdq_pair_ring *r, int64_t t_us, int64_t max_gap_us, double dest[8],
                       mdq_pair_result *result); /* stack: 960 B */
/* Settle: still at t when every pose from the last one at or before t - window_us up to the
   first at or after t lies within settle_mm (translation unit) and settle_deg of the pose at
   t, with no gap > max_gap_us. Decided from the poses alone (no "running" bit).
   *result MDQ_PAIR_OK (dest = pose at t), MOVING, NO_ROBOT, GAP. MDQ_E_NULL. */
mdq_status mdq_pair_still(const mdq_pair_ring *r, int64_t t_us, int64_t max_gap_us,
                          int64_t window_us, double settle_mm, double settle_deg,
                          double dest[8], mdq_pair_result *result); /* stack: 1152 B */
/* Scratch doubles mdq_pair_clock_offset needs for streams spanning span_us:
   3 * (span_us / step_us + 1) + 2 * (max_offset_us / step_us) + 1. MDQ_E_RANGE. */
mdq_status mdq_pair_clock_scratch_len(int64_t span_us, int64_t max_offset_us, int64_t step_us,
                                      long *dest); /* stack: 8 B */
/* Constant clock offset between two orientation streams by correlating their angular-speed
   profiles (speed over >= MDQ_PAIR_SPEED_BASELINE_US, on a grid of step_us, smoothed):
   robot time = camera time + *offset_us. Times strictly increasing; any rates. Searches
   |offset| <= max_offset_us, then a parabola through the peak gives the sub-step value;
   *corr = normalised correlation at the peak (nullable). scratch[scratch_len] is caller
   memory (mdq_pair_clock_scratch_len). MDQ_E_NULL; MDQ_E_RANGE (bad step/range, nr or
   nc < 10, span <= 0); MDQ_E_FULL (scratch too small); MDQ_E_DEGENERATE (too little
   overlap or motion: no correlation). */
mdq_status mdq_pair_clock_offset(const int64_t *t_robot_us, const double (*q_robot)[4], int nr,
                                 const int64_t *t_cam_us, const double (*q_cam)[4], int nc,
                                 int64_t max_offset_us, int64_t step_us, double *scratch,
                                 long scratch_len, int64_t *offset_us, double *corr);
    /* stack: 560 B */


/* ============================================================================================
 * Station planning (plan.c, prefix mdq_plan_, issue 13): how well a set of stations would fix
 * X, before any is visited, and which stations to visit. No heap; caller-owned arrays.
 * Model: the refinement's absolute-pose model (mdq_refine_solve) linearised at the truth, where
 * every residual is zero: station i is its predicted T_cam_target C_i = (R_C, t_C), the
 * camera's measurement noise is isotropic per family in the target frame (sigma_rot rad per
 * axis, sigma_trans per axis in the caller's length unit), the robot poses are exact. The
 * residual Jacobian over (phi_x, rho_x, phi_y, rho_y) (mdq_refine_solve's right perturbations)
 * at D = I is, for both setups,
 *     d r_rot   = R_C^T dphi_x - dphi_y
 *     d r_trans = -R_C^T [t_C]x dphi_x + R_C^T drho_x - drho_y
 * (refine.c's rows with Jr^-1 = I, R_D = I, t_D = 0, K = R_Y^T R_A R_X = R_C^T), so the
 * Fisher information of X and Y, J^T W J, needs only the C_i: where the board sits in the
 * camera. X's error bars are those of its marginal (Y a nuisance): info_X = the Schur
 * complement A - B D^-1 B^T of the 12x12 information (A the X block, D the Y block),
 * cov_X = info_X^-1, sigma_rotation_rad = sqrt(trace cov_phi), sigma_translation =
 * sqrt(trace cov_rho): the same definitions as mdq_refine_result's, for known noise.
 * ========================================================================================== */
#define MDQ_PLAN_NP 12   /* parameters: phi_x, rho_x, phi_y, rho_y (3 each) */

/* 1 when v[0..n) are all finite. */
int mdq_plan_finite(const double *v, int n); /* stack: 8 B */

/* info (12x12 row-major, caller-initialised, e.g. zero or a prior) += J_i^T W_i J_i of one
   station with predicted T_cam_target (unit, checked) and per-axis noise sigmas (> 0).
   Errors: MDQ_E_NULL, MDQ_E_NONFINITE, MDQ_E_RANGE, MDQ_E_NOT_UNIT; info unchanged then. */
mdq_status mdq_plan_info_add(const double T_cam_target[8], double sigma_rotation_rad,
                             double sigma_translation, double info[MDQ_PLAN_NP * MDQ_PLAN_NP]);
    /* stack: 1336 B */

typedef struct {
    double info_X[36];          /* X's marginal information (phi_x, rho_x), 6x6 row-major */
    double cov_X[36];           /* its inverse */
    double sigma_rotation_rad;  /* sqrt(trace of cov_X's rotation block), rad */
    double sigma_translation;   /* sqrt(trace of its translation block), caller's unit */
    double logdet_info_X;       /* log det info_X: the D-optimal criterion */
} mdq_plan_sigma;

/* X's marginal error bars from a 12x12 information. MDQ_E_DEGENERATE when the Y block or
   info_X is not positive definite (X not observable from these stations; e.g. < 3 stations,
   or all rotations about one axis). */
mdq_status mdq_plan_x_sigma(const double info[MDQ_PLAN_NP * MDQ_PLAN_NP], mdq_plan_sigma *out);
    /* stack: 1096 B */

/* Which criterion mdq_plan_select maximises over the chosen stations' information:
     MDQ_PLAN_D_OPTIMAL  log det info_X (the volume of X's error ellipsoid, invariant to the
                         units of the parameters: no weighting of rad against mm needed);
     MDQ_PLAN_A_OPTIMAL  -(sigma_rotation_rad^2 / scale_rotation_rad^2 + sigma_translation^2 /
                         scale_translation^2): the expected squared error itself, each family
                         in the caller's unit of concern (default 1 mrad ~ 1 mm). */
typedef enum { MDQ_PLAN_D_OPTIMAL = 0, MDQ_PLAN_A_OPTIMAL = 1 } mdq_plan_criterion;

typedef struct {
    mdq_plan_criterion criterion;  /* default MDQ_PLAN_D_OPTIMAL */
    int max_passes;                /* exchange passes after the greedy start (10, >= 0) */
    double scale_rotation_rad;     /* A-optimal weights (1e-3 rad, 1.0 length unit), > 0 */
    double scale_translation;
} mdq_plan_select_options;

mdq_status mdq_plan_select_options_default(mdq_plan_select_options *opt); /* stack: 8 B */

/* Choice of n of m candidate stations maximising the criterion of info0 + the chosen
   stations' information (info0: a prior, e.g. a tiny multiple of the identity so that the
   first greedy steps are defined). Greedy (each step adds the candidate raising it most),
   then at most max_passes Fedorov exchange passes (each station in turn replaced by the best
   other candidate while that raises it). opt may be NULL (defaults).
   chosen[n]: distinct candidate indices; *score (nullable) the final criterion value.
   Cost ~ m n (1 + max_passes) evaluations of ~2000 flops. Errors: MDQ_E_NULL, MDQ_E_RANGE
   (n < 1, n > m, bad options), MDQ_E_DEGENERATE (no candidate gives a finite score). */
mdq_status mdq_plan_select(const double (*T_cam_target)[8], const double *sigma_rotation_rad,
                           const double *sigma_translation, int m, int n,
                           const double info0[MDQ_PLAN_NP * MDQ_PLAN_NP],
                           const mdq_plan_select_options *opt, int *chosen, double *score);
    /* stack: 5616 B */

/* Visit order of n robot poses (T_robot_ee) starting at `start`: nearest neighbour, then
   2-opt on the open path, with the pose distance |dt| + mm_per_rad * rotation angle (a
   stand-in for joint motion: no kinematics is known). order[n] receives a permutation of
   0..n-1. mdq_plan_path_length: that cost of start -> poses in `order` (NULL: 0..n-1). */
mdq_status mdq_plan_order(const double start[8], const double (*T_robot_ee)[8], int n,
                          double mm_per_rad, int *order); /* stack: 800 B */
mdq_status mdq_plan_path_length(const double start[8], const double (*T_robot_ee)[8],
                                const int *order, int n, double mm_per_rad, double *cost);
    /* stack: 720 B */

/* The board-pose error of mdq's detector vs distance (docs/vision.md "Accuracy", refined
   pipeline, medians; 40 mm tags seen with a 900 px focal length), as factors relative to its
   error at 0.5 m, rotation and translation. The distance is first scaled to that board:
   d_eff = distance * (40 mm / tag_size_mm) * (900 px / focal_px) (the same tag pixels);
   log-linear between the table's distances 0.3 .. 2.0 m, clamped outside. A default a
   caller may replace with its own measurements. */
mdq_status mdq_plan_vision_noise_scale(double distance_mm, double tag_size_mm, double focal_px,
                                       double *scale_rotation, double *scale_translation);
    /* stack: 352 B */

#ifdef __cplusplus
}
#endif
#endif /* MDQ_H */
