/* fs100.c - Yaskawa FS100 Cartesian pose (um, 1e-4 deg, R = Rz Ry Rx) <-> dual quaternion (mm). */
#include "mdq.h"

#include <math.h>

#define FS_PI 3.14159265358979323846
#define FS_LOCK 1e-9 /* cos(ry) below this is treated as gimbal lock */

/* q = qz(rz) * qy(ry) * qx(rx), q_axis(a) = (cos a/2, sin a/2 * axis). */
mdq_status mdq_fs100_euler_deg_to_q(const double rx_deg, const double ry_deg, const double rz_deg,
                                    double q[4])
{
    double qx[4] = {0}, qy[4] = {0}, qz[4] = {0}, r[4];
    mdq_status st;
    int i;
    if (!q) return MDQ_E_NULL;
    if (!isfinite(rx_deg) || !isfinite(ry_deg) || !isfinite(rz_deg)) return MDQ_E_NONFINITE;
    if (fabs(rx_deg) > 1e6 || fabs(ry_deg) > 1e6 || fabs(rz_deg) > 1e6) return MDQ_E_RANGE;
    qx[0] = cos(fmod(rx_deg, 360.0) * FS_PI / 360.0);
    qx[1] = sin(fmod(rx_deg, 360.0) * FS_PI / 360.0);
    qy[0] = cos(fmod(ry_deg, 360.0) * FS_PI / 360.0);
    qy[2] = sin(fmod(ry_deg, 360.0) * FS_PI / 360.0);
    qz[0] = cos(fmod(rz_deg, 360.0) * FS_PI / 360.0);
    qz[3] = sin(fmod(rz_deg, 360.0) * FS_PI / 360.0);
    if ((st = mdq_q_mul(qy, qx, r)) != MDQ_OK) return st;
    if ((st = mdq_q_mul(qz, r, r)) != MDQ_OK) return st;
    if (r[0] < 0)
        for (i = 0; i < 4; ++i) r[i] = -r[i];
    for (i = 0; i < 4; ++i) q[i] = r[i];
    return MDQ_OK;
}

/* Radians to degrees in (-180, 180]. */
static double deg180(double rad)
{
    double d = rad * (180.0 / FS_PI);
    if (d <= -180.0) d += 360.0;
    if (d > 180.0) d = 180.0;
    return d;
}

/* R = Rz Ry Rx: R20 = -sy, R21 = cy sx, R22 = cy cx, R10 = sz cy, R00 = cz cy. */
mdq_status mdq_fs100_q_to_euler_deg(const double q[4], double rxyz_deg[3])
{
    double R[9], cy, rx, ry, rz;
    mdq_status st;
    if (!q || !rxyz_deg) return MDQ_E_NULL;
    if ((st = mdq_q_to_matrix(q, R)) != MDQ_OK) return st;
    cy = sqrt(R[0] * R[0] + R[3] * R[3]);
    if (cy < FS_LOCK) {
        rx = 0; /* gimbal lock: R01 = -sin rz, R11 = cos rz with rx = 0 */
        ry = atan2(-R[6], cy);
        rz = atan2(-R[1], R[4]);
    } else {
        /* rx first, then ry and rz from M = R Rx(rx)^T = Rz Ry (M01 = -sz, M11 = cz,
           M22 = cy): near the lock rx alone is ill-conditioned (R21, R22 ~ cy), and taking
           rz from M keeps Rz Ry Rx = R to rounding there too (tests/test_format_eigen.cpp) */
        double cx, sx;
        rx = atan2(R[7], R[8]);
        cx = cos(rx);
        sx = sin(rx);
        ry = atan2(-R[6], R[7] * sx + R[8] * cx);
        rz = atan2(-(R[1] * cx - R[2] * sx), R[4] * cx - R[5] * sx);
    }
    rxyz_deg[0] = deg180(rx);
    rxyz_deg[1] = ry * (180.0 / FS_PI);
    rxyz_deg[2] = deg180(rz);
    return MDQ_OK;
}

mdq_status mdq_fs100_to_dq(const mdq_fs100_pose *p, double dest[8])
{
    double q[4], t[3];
    mdq_status st;
    if (!p || !dest) return MDQ_E_NULL;
    st = mdq_fs100_euler_deg_to_q(p->rx_e4deg / 1e4, p->ry_e4deg / 1e4, p->rz_e4deg / 1e4, q);
    if (st != MDQ_OK) return st;
    t[0] = p->x_um / 1e3; /* um -> mm */
    t[1] = p->y_um / 1e3;
    t[2] = p->z_um / 1e3;
    return mdq_dq_from_qt(q, t, dest);
}

/* Round v to the nearest int32, MDQ_E_RANGE if it does not fit. */
static mdq_status to_i32(double v, int32_t *out)
{
    double r = floor(v + 0.5);
    if (!isfinite(r)) return MDQ_E_NONFINITE;
    if (r < -2147483648.0 || r > 2147483647.0) return MDQ_E_RANGE;
    *out = (int32_t)r;
    return MDQ_OK;
}

mdq_status mdq_fs100_from_dq(const double x[8], mdq_fs100_pose *dest)
{
    double q[4], t[3], e[3];
    int32_t v[6];
    mdq_status st;
    int i;
    if (!x || !dest) return MDQ_E_NULL;
    if ((st = mdq_dq_rotation(x, q)) != MDQ_OK) return st;
    if ((st = mdq_dq_translation(x, t)) != MDQ_OK) return st;
    if ((st = mdq_fs100_q_to_euler_deg(q, e)) != MDQ_OK) return st;
    for (i = 0; i < 3; ++i)
        if ((st = to_i32(t[i] * 1e3, &v[i])) != MDQ_OK) return st; /* mm -> um */
    for (i = 0; i < 3; ++i)
        if ((st = to_i32(e[i] * 1e4, &v[3 + i])) != MDQ_OK) return st;
    if (v[3] == -1800000) v[3] = 1800000; /* keep rx, rz in (-180, 180] after rounding */
    if (v[5] == -1800000) v[5] = 1800000;
    dest->x_um = v[0];
    dest->y_um = v[1];
    dest->z_um = v[2];
    dest->rx_e4deg = v[3];
    dest->ry_e4deg = v[4];
    dest->rz_e4deg = v[5];
    return MDQ_OK;
}
