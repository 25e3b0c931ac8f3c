/*
 * mdq.h - libmdq, dual-quaternion hand-eye calibration (C99, no heap, libm only).
 *
 * Method: Li, Zou, Din, Qi, "Modified Hand-Eye Calibration Using Dual Quaternions",
 * Appl. Sci. 2022, 12(23), 12480 ("MDQ": all eight dual-quaternion elements are used).
 * This is the umbrella: the conventions every module follows, an index of every function,
 * and the module headers. Contracts are in the module headers; methods, derivations and
 * measurements in docs/lib/<module>.md.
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
/*
 * ================================ INDEX ==========================================
 * status.h    status codes, the setup enum, tolerances (MDQ_UNIT_TOL, MDQ_ORTHO_TOL,
 *             MDQ_EPS), MDQ_VERSION, MDQ_DEPRECATED
 *   mdq_status_str             one-line description of a status
 *   mdq_status_name            short identifier of a status ("degenerate")
 *   mdq_setup_name             "eye-to-hand" / "eye-in-hand" of a setup
 *   mdq_setup_parse            setup from its name
 * dq.h        quaternions {w,x,y,z} and unit dual quaternions {P | D}     docs/lib/dq.md
 *   mdq_q_mul                  Hamilton product a * b
 *   mdq_q_conj                 conjugate
 *   mdq_q_normalize            q / |q|
 *   mdq_q_rotate               rotate a vector: q v q*
 *   mdq_q_from_matrix          unit quaternion of a rotation matrix
 *   mdq_q_to_matrix            rotation matrix of a unit quaternion
 *   mdq_q_from_axis_angle      exp(angle/2 * axis)
 *   mdq_q_axis_angle           rotation angle in [0, pi] and unit axis
 *   mdq_q_hamiplus4            4x4 left Hamilton matrix H+(a)
 *   mdq_q_haminus4             4x4 right Hamilton matrix H-(b)
 *   mdq_dq_mul                 dual quaternion product
 *   mdq_dq_conj                P* + eps D* (inverse of a unit one)
 *   mdq_dq_inv                 inverse, unit-ness checked
 *   mdq_dq_normalize           nearest unit dual quaternion
 *   mdq_dq_check_unit          is it unit within MDQ_UNIT_TOL
 *   mdq_dq_from_rt             pose from R and t
 *   mdq_dq_from_qt             pose from q and t
 *   mdq_dq_to_rt               R and t of a pose
 *   mdq_dq_from_matrix4        pose from a 4x4 homogeneous matrix
 *   mdq_dq_to_matrix4          4x4 homogeneous matrix of a pose
 *   mdq_dq_rotation            the rotation quaternion P
 *   mdq_dq_translation         the translation t = 2 D P*
 *   mdq_dq_rotation_angle      rotation angle of P in [0, pi]
 *   mdq_dq_rotation_axis       rotation axis of P
 *   mdq_dq_hamiplus8           8x8 left Hamilton matrix [A^+]
 *   mdq_dq_haminus8            8x8 right Hamilton matrix [B^-]
 *   mdq_dq_canonical           flip the 8-vector so P.w >= 0
 * eig.h       symmetric eigen-decomposition and thin SVD, n <= 8         docs/lib/eig.md
 *   mdq_eig_sym                eigenvalues ascending, eigenvectors in columns
 *   mdq_svd                    singular values descending, right vectors V
 * fs100.h     Yaskawa FS100 HSES poses (um, 1e-4 deg) <-> mm poses       docs/lib/fs100.md
 *   mdq_fs100_euler_deg_to_q   quaternion of Rz Ry Rx, degrees
 *   mdq_fs100_q_to_euler_deg   Rx, Ry, Rz in degrees of a quaternion
 *   mdq_fs100_to_dq            controller pose -> unit dual quaternion (mm)
 *   mdq_fs100_from_dq          unit dual quaternion (mm) -> controller pose
 * handeye.h   the MDQ closed form, O(1) per input                        docs/lib/handeye.md
 *   mdq_he_motion_from_samples relative motions A, B of two samples
 *   mdq_he_motion_matrix       Q_AB = [A^+] - [B^-] of one motion
 *   mdq_he_sample_matrix       M_i of one absolute sample
 *   mdq_he_init                empty accumulator
 *   mdq_he_get_counts          what an accumulator holds
 *   mdq_he_add_sample          add an absolute sample (T_robot_ee, T_cam_target)
 *   mdq_he_add_motion          add a motion pair (A, B)
 *   mdq_he_normal              the accumulated 8x8 normal matrix
 *   mdq_he_options_default     default solve options
 *   mdq_observability_classify observable / weak / degenerate from rotation spreads
 *   mdq_he_solve               X by the two-stage closed form (+ Algorithm 1)
 *   mdq_he_cam_to_cam          camera 2 in camera 1 (dual arm, eq. 1)
 *   mdq_he_cam_to_flange       a camera in the other arm's flange (eqs. 15, 16)
 * refine.h    maximum-likelihood X, Y with error bars                    docs/lib/refine.md
 *   mdq_refine_init            bind a sample buffer to caller storage
 *   mdq_refine_add             store one sample
 *   mdq_refine_add_cov         store one sample with its camera covariance
 *   mdq_refine_options_default default refinement options
 *   mdq_refine_same_pose       are two robot poses one station
 *   mdq_refine_solve           refine X, Y: outliers, sigmas, sign, observability
 *   mdq_refine_solve_4dof      refine X, Y of a four-axis robot (one rotation axis)
 *   mdq_refine_inc_init        incremental sums at a linearisation point
 *   mdq_refine_inc_add         add one sample, O(1)
 *   mdq_refine_inc_add_cov     add one sample with its camera covariance, O(1)
 *   mdq_refine_inc_solve       one Gauss-Newton step over every sample
 *   mdq_refine_inc_add_stored  add a slice of a sample buffer
 *   mdq_refine_inc_merge       dst += src
 *   mdq_refine_inc_relinearise move the linearisation point
 *   mdq_refine_scale           camera scale s at a solution: s_hat, sigma, X's shift
 *   mdq_refine_solve_scale     refine with the camera scale free
 *   mdq_refine_scale_4dof      the camera scale at a four-axis solution
 *   mdq_refine_solve_scale_4dof refine a four-axis robot with the scale free
 *   mdq_refine_holdout         leave-one-station-out prediction error
 *   mdq_refine_change_point    a change of X or Y inside one set
 * diagnose.h  convention and unit checks                                 docs/lib/diagnose.md
 *   mdq_diag_convention_name   "given", "invert-robot", "invert-cam", "invert-both"
 *   mdq_he_diagnose            which convention and unit factor fit the samples
 * pair.h      robot pose for a camera time; clock offset                 docs/lib/pair.md
 *   mdq_pair_ring_init         pose history over caller storage
 *   mdq_pair_ring_insert       insert a pose in time order
 *   mdq_pair_interp            interpolate two poses (slerp + linear)
 *   mdq_pair_pose_distance     translation and rotation between two poses
 *   mdq_pair_at                pose at a time
 *   mdq_pair_still             pose at a time if the robot stood still
 *   mdq_pair_clock_scratch_len scratch size of mdq_pair_clock_offset
 *   mdq_pair_clock_offset      clock offset of two orientation streams
 * plan.h      station planning: predicted error bars, selection, order   docs/lib/plan.md
 *   mdq_plan_info_add          add one station's information
 *   mdq_plan_x_sigma           X's marginal error bars from an information
 *   mdq_plan_select_options_default  default selection options
 *   mdq_plan_select            choose n of m stations (D- or A-optimal)
 *   mdq_plan_order             visit order of robot poses
 *   mdq_plan_path_length       cost of a visit order
 *   mdq_plan_vision_noise_scale  detector error factor vs distance
 * drift.h     a stored calibration tested against new samples           docs/lib/drift.md
 *   mdq_drift_reference_from_sigma  a reference from scalar error bars
 *   mdq_drift_init             start the sequential test against a reference
 *   mdq_drift_add              test one sample, O(1): CUSUM, change point, change of X
 *   mdq_drift_batch            a whole set against a reference: consistent, change, sigma
 * (lib/mdq_internal.h, the small helpers the .c files share, is internal to lib/: not
 * installed, not part of the API.)
 * ==================================================================================
 */
#ifndef MDQ_H
#define MDQ_H

#include "status.h"
#include "dq.h"
#include "eig.h"
#include "fs100.h"
#include "handeye.h"
#include "refine.h"
#include "diagnose.h"
#include "pair.h"
#include "plan.h"
#include "drift.h"

#endif /* MDQ_H */
