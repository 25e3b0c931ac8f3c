/* fs100.h - Yaskawa FS100 HSES Cartesian positions (cmd 0x75, base frame) <-> unit dual
 * quaternions. Controller side: X/Y/Z in micrometres, Rx/Ry/Rz in 0.0001 degree,
 * R = Rz(rz) * Ry(ry) * Rx(rx) (fixed axes X, then Y, then Z). The dual quaternion side is
 * in MILLIMETRES. See docs/lib/fs100.md. */
#ifndef MDQ_FS100_H
#define MDQ_FS100_H

#include "status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    int32_t x_um, y_um, z_um;
    int32_t rx_e4deg, ry_e4deg, rz_e4deg;
} mdq_fs100_pose;

/* Quaternion of R = Rz(rz)*Ry(ry)*Rx(rx), angles in degrees (finite, |angle| <= 1e6). */
mdq_status mdq_fs100_euler_deg_to_q(const double rx_deg, const double ry_deg,
                                    const double rz_deg, double q[4]); /* stack: 448 B */
/* Inverse: angles in degrees, rx, rz in (-180, 180], ry in [-90, 90]. At ry = +-90
   (gimbal lock) rx is set to 0 and rz carries the rotation; Rz Ry Rx of the result gives R
   back to rounding everywhere, also near the lock. */
mdq_status mdq_fs100_q_to_euler_deg(const double q[4], double rxyz_deg[3]); /* stack: 552 B */
/* Controller pose -> unit dual quaternion in mm. */
mdq_status mdq_fs100_to_dq(const mdq_fs100_pose *p, double dest[8]); /* stack: 544 B */
/* Unit dual quaternion in mm -> controller units, rounded to nearest; MDQ_E_RANGE when a
   value does not fit int32 (|x| > 2147 m). */
mdq_status mdq_fs100_from_dq(const double x[8], mdq_fs100_pose *dest); /* stack: 720 B */

#ifdef __cplusplus
}
#endif
#endif /* MDQ_FS100_H */
