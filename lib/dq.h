/* dq.h - quaternions q[4] = {w,x,y,z} and unit dual quaternions x[8] = {P | D} (storage,
 * signs, aliasing: the banner of mdq.h). Every output may alias an input. Names follow
 * DQ Robotics (P, D, conj, translation, hamiplus/haminus). See docs/lib/dq.md. */
#ifndef MDQ_DQ_H
#define MDQ_DQ_H

#include "status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- quaternions ---- */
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

/* ---- dual quaternions ---- */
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

#ifdef __cplusplus
}
#endif
#endif /* MDQ_DQ_H */
