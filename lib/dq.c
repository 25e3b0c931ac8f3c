/* dq.c - quaternions and unit dual quaternions ({w,x,y,z}, Hamilton; see mdq.h). */
#include "mdq_internal.h"

static void qconj(const double *q, double *d)
{
    d[0] = q[0];
    d[1] = -q[1];
    d[2] = -q[2];
    d[3] = -q[3];
}

/* Checked unit quaternion: finite, | |q| - 1 | <= MDQ_UNIT_TOL; out = q / |q|. */
static mdq_status unit_q(const double *q, double *out)
{
    double n;
    int i;
    if (!finite_n(q, 4)) return MDQ_E_NONFINITE;
    n = sqrt(dot4(q, q));
    if (n < MDQ_EPS || fabs(n - 1.0) > MDQ_UNIT_TOL) return MDQ_E_NOT_UNIT;
    for (i = 0; i < 4; ++i) out[i] = q[i] / n;
    return MDQ_OK;
}

/* Flip the whole n-vector so v[0] >= 0 (tie: first non-zero of v[1..3] positive). */
static void canon(double *v, int n)
{
    int i, flip = 0;
    if (v[0] < 0) flip = 1;
    else if (v[0] == 0)
        for (i = 1; i < 4; ++i)
            if (v[i] != 0) {
                flip = v[i] < 0;
                break;
            }
    if (flip)
        for (i = 0; i < n; ++i) v[i] = -v[i];
}

mdq_status mdq_q_mul(const double a[4], const double b[4], double dest[4])
{
    if (!a || !b || !dest) return MDQ_E_NULL;
    if (!finite_n(a, 4) || !finite_n(b, 4)) return MDQ_E_NONFINITE;
    qmul(a, b, dest);
    return finite_n(dest, 4) ? MDQ_OK : MDQ_E_NONFINITE;
}

mdq_status mdq_q_conj(const double q[4], double dest[4])
{
    if (!q || !dest) return MDQ_E_NULL;
    if (!finite_n(q, 4)) return MDQ_E_NONFINITE;
    qconj(q, dest);
    return MDQ_OK;
}

mdq_status mdq_q_normalize(const double q[4], double dest[4])
{
    double n;
    int i;
    if (!q || !dest) return MDQ_E_NULL;
    if (!finite_n(q, 4)) return MDQ_E_NONFINITE;
    n = sqrt(dot4(q, q));
    if (!isfinite(n)) return MDQ_E_NONFINITE;
    if (n < MDQ_EPS) return MDQ_E_NOT_UNIT;
    for (i = 0; i < 4; ++i) dest[i] = q[i] / n; /* q / |q| */
    return MDQ_OK;
}

mdq_status mdq_q_rotate(const double q[4], const double v[3], double dest[3])
{
    double u[4], p[4], c[4];
    mdq_status st;
    if (!q || !v || !dest) return MDQ_E_NULL;
    if ((st = unit_q(q, u)) != MDQ_OK) return st;
    if (!finite_n(v, 3)) return MDQ_E_NONFINITE;
    p[0] = 0;
    p[1] = v[0];
    p[2] = v[1];
    p[3] = v[2];
    qconj(u, c);
    qmul(u, p, p); /* q v q* */
    qmul(p, c, p);
    dest[0] = p[1];
    dest[1] = p[2];
    dest[2] = p[3];
    return finite_n(dest, 3) ? MDQ_OK : MDQ_E_NONFINITE;
}

mdq_status mdq_q_from_matrix(const double R[9], double q[4])
{
    double t[4], tr, s, n, det;
    int i, j, k;
    if (!R || !q) return MDQ_E_NULL;
    if (!finite_n(R, 9)) return MDQ_E_NONFINITE;
    for (i = 0; i < 3; ++i) /* max |R^T R - I| <= MDQ_ORTHO_TOL */
        for (j = 0; j < 3; ++j) {
            double g = 0;
            for (k = 0; k < 3; ++k) g += R[3 * k + i] * R[3 * k + j];
            if (fabs(g - (i == j ? 1.0 : 0.0)) > MDQ_ORTHO_TOL) return MDQ_E_NOT_ORTHONORMAL;
        }
    det = R[0] * (R[4] * R[8] - R[5] * R[7]) - R[1] * (R[3] * R[8] - R[5] * R[6]) +
          R[2] * (R[3] * R[7] - R[4] * R[6]);
    if (!(det > 0)) return MDQ_E_NOT_ORTHONORMAL;
    /* Shepperd: pivot on the largest of 4w^2-1 = tr, and 4x^2-1 etc. */
    tr = R[0] + R[4] + R[8];
    if (tr >= R[0] && tr >= R[4] && tr >= R[8]) {
        s = 2 * sqrt(1 + tr); /* s = 4w */
        t[0] = s / 4;
        t[1] = (R[7] - R[5]) / s;
        t[2] = (R[2] - R[6]) / s;
        t[3] = (R[3] - R[1]) / s;
    } else if (R[0] >= R[4] && R[0] >= R[8]) {
        s = 2 * sqrt(1 + R[0] - R[4] - R[8]); /* s = 4x */
        t[0] = (R[7] - R[5]) / s;
        t[1] = s / 4;
        t[2] = (R[1] + R[3]) / s;
        t[3] = (R[2] + R[6]) / s;
    } else if (R[4] >= R[8]) {
        s = 2 * sqrt(1 + R[4] - R[0] - R[8]); /* s = 4y */
        t[0] = (R[2] - R[6]) / s;
        t[1] = (R[1] + R[3]) / s;
        t[2] = s / 4;
        t[3] = (R[5] + R[7]) / s;
    } else {
        s = 2 * sqrt(1 + R[8] - R[0] - R[4]); /* s = 4z */
        t[0] = (R[3] - R[1]) / s;
        t[1] = (R[2] + R[6]) / s;
        t[2] = (R[5] + R[7]) / s;
        t[3] = s / 4;
    }
    n = sqrt(dot4(t, t));
    for (i = 0; i < 4; ++i) t[i] /= n;
    canon(t, 4);
    for (i = 0; i < 4; ++i) q[i] = t[i];
    return MDQ_OK;
}

mdq_status mdq_q_to_matrix(const double q[4], double R[9])
{
    double u[4];
    mdq_status st;
    if (!q || !R) return MDQ_E_NULL;
    if ((st = unit_q(q, u)) != MDQ_OK) return st;
    q_to_R(u, R);
    return MDQ_OK;
}

mdq_status mdq_q_from_axis_angle(const double axis[3], double angle, double q[4])
{
    double n, s;
    if (!axis || !q) return MDQ_E_NULL;
    if (!finite_n(axis, 3) || !isfinite(angle)) return MDQ_E_NONFINITE;
    n = sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
    if (!isfinite(n)) return MDQ_E_NONFINITE;
    if (n < MDQ_EPS) return MDQ_E_RANGE;
    s = sin(angle / 2) / n; /* q = (cos a/2, sin a/2 * axis/|axis|) */
    q[1] = axis[0] * s;
    q[2] = axis[1] * s;
    q[3] = axis[2] * s;
    q[0] = cos(angle / 2);
    return MDQ_OK;
}

mdq_status mdq_q_axis_angle(const double q[4], double axis[3], double *angle)
{
    double u[4], vn, a;
    mdq_status st;
    if (!q || !axis || !angle) return MDQ_E_NULL;
    if ((st = unit_q(q, u)) != MDQ_OK) return st;
    canon(u, 4);
    vn = sqrt(u[1] * u[1] + u[2] * u[2] + u[3] * u[3]);
    a = 2 * atan2(vn, u[0]); /* angle = 2 atan2(|v|, w), w >= 0 */
    if (a < MDQ_EPS || vn == 0) {
        axis[0] = 1;
        axis[1] = 0;
        axis[2] = 0;
    } else {
        axis[0] = u[1] / vn;
        axis[1] = u[2] / vn;
        axis[2] = u[3] / vn;
    }
    *angle = a;
    return MDQ_OK;
}

/* H+(a): vec(a*b) = H+(a) vec(b); writes a 4x4 block into H with row stride ld. */
static void hplus(const double *a, double *H, int ld)
{
    double r[16];
    int i, j;
    r[0] = a[0];
    r[1] = -a[1];
    r[2] = -a[2];
    r[3] = -a[3];
    r[4] = a[1];
    r[5] = a[0];
    r[6] = -a[3];
    r[7] = a[2];
    r[8] = a[2];
    r[9] = a[3];
    r[10] = a[0];
    r[11] = -a[1];
    r[12] = a[3];
    r[13] = -a[2];
    r[14] = a[1];
    r[15] = a[0];
    for (i = 0; i < 4; ++i)
        for (j = 0; j < 4; ++j) H[i * ld + j] = r[4 * i + j];
}

/* H-(b): vec(a*b) = H-(b) vec(a). */
static void hminus(const double *b, double *H, int ld)
{
    double r[16];
    int i, j;
    r[0] = b[0];
    r[1] = -b[1];
    r[2] = -b[2];
    r[3] = -b[3];
    r[4] = b[1];
    r[5] = b[0];
    r[6] = b[3];
    r[7] = -b[2];
    r[8] = b[2];
    r[9] = -b[3];
    r[10] = b[0];
    r[11] = b[1];
    r[12] = b[3];
    r[13] = b[2];
    r[14] = -b[1];
    r[15] = b[0];
    for (i = 0; i < 4; ++i)
        for (j = 0; j < 4; ++j) H[i * ld + j] = r[4 * i + j];
}

mdq_status mdq_q_hamiplus4(const double a[4], double H[16])
{
    if (!a || !H) return MDQ_E_NULL;
    if (!finite_n(a, 4)) return MDQ_E_NONFINITE;
    hplus(a, H, 4);
    return MDQ_OK;
}

mdq_status mdq_q_haminus4(const double b[4], double H[16])
{
    if (!b || !H) return MDQ_E_NULL;
    if (!finite_n(b, 4)) return MDQ_E_NONFINITE;
    hminus(b, H, 4);
    return MDQ_OK;
}

/* ------------------------------------------------------------ dual quaternions ---- */

/* x/|P| with the component of D along P removed: D -= (P.D) P. */
static void dq_norm(const double *x, double n, double *d)
{
    double pd;
    int i;
    for (i = 0; i < 8; ++i) d[i] = x[i] / n;
    pd = dot4(d, d + 4);
    for (i = 0; i < 4; ++i) d[4 + i] -= pd * d[i];
}

/* Checked unit dual quaternion, normalised into out. */
static mdq_status unit_dq(const double *x, double *out)
{
    mdq_status st = mdq_dq_check_unit(x);
    if (st != MDQ_OK) return st;
    dq_norm(x, sqrt(dot4(x, x)), out);
    return MDQ_OK;
}

/* t = 2 D P* (vector part), for unit x. */
static void dq_t(const double *x, double *t)
{
    double c[4], r[4];
    qconj(x, c);
    qmul(x + 4, c, r);
    t[0] = 2 * r[1];
    t[1] = 2 * r[2];
    t[2] = 2 * r[3];
}

/* x = P + eps 1/2 t P for unit P. */
static void qt_to_dq(const double *P, const double *t, double *d)
{
    double tq[4], D[4];
    int i;
    tq[0] = 0;
    tq[1] = t[0] / 2;
    tq[2] = t[1] / 2;
    tq[3] = t[2] / 2;
    qmul(tq, P, D);
    for (i = 0; i < 4; ++i) {
        d[i] = P[i];
        d[4 + i] = D[i];
    }
    canon(d, 8);
}

mdq_status mdq_dq_mul(const double a[8], const double b[8], double dest[8])
{
    double p[4], d1[4], d2[4];
    int i;
    if (!a || !b || !dest) return MDQ_E_NULL;
    if (!finite_n(a, 8) || !finite_n(b, 8)) return MDQ_E_NONFINITE;
    qmul(a, b, p); /* Pa Pb + eps (Pa Db + Da Pb) */
    qmul(a, b + 4, d1);
    qmul(a + 4, b, d2);
    for (i = 0; i < 4; ++i) {
        dest[i] = p[i];
        dest[4 + i] = d1[i] + d2[i];
    }
    return finite_n(dest, 8) ? MDQ_OK : MDQ_E_NONFINITE;
}

mdq_status mdq_dq_conj(const double x[8], double dest[8])
{
    if (!x || !dest) return MDQ_E_NULL;
    if (!finite_n(x, 8)) return MDQ_E_NONFINITE;
    qconj(x, dest); /* P* + eps D* */
    qconj(x + 4, dest + 4);
    return MDQ_OK;
}

mdq_status mdq_dq_inv(const double x[8], double dest[8])
{
    double u[8];
    mdq_status st;
    if (!x || !dest) return MDQ_E_NULL;
    if ((st = unit_dq(x, u)) != MDQ_OK) return st;
    qconj(u, dest); /* x^-1 = x* for unit x */
    qconj(u + 4, dest + 4);
    return MDQ_OK;
}

mdq_status mdq_dq_normalize(const double x[8], double dest[8])
{
    double n;
    if (!x || !dest) return MDQ_E_NULL;
    if (!finite_n(x, 8)) return MDQ_E_NONFINITE;
    n = sqrt(dot4(x, x));
    if (!isfinite(n)) return MDQ_E_NONFINITE;
    if (n < MDQ_EPS) return MDQ_E_NOT_UNIT;
    dq_norm(x, n, dest);
    return MDQ_OK;
}

mdq_status mdq_dq_check_unit(const double x[8])
{
    double np, nd;
    if (!x) return MDQ_E_NULL;
    if (!finite_n(x, 8)) return MDQ_E_NONFINITE;
    np = sqrt(dot4(x, x));
    nd = sqrt(dot4(x + 4, x + 4));
    if (!isfinite(np) || !isfinite(nd)) return MDQ_E_NONFINITE;
    if (np < MDQ_EPS || fabs(np - 1.0) > MDQ_UNIT_TOL) return MDQ_E_NOT_UNIT;
    if (fabs(dot4(x, x + 4)) > MDQ_UNIT_TOL * (1.0 + nd)) return MDQ_E_NOT_UNIT;
    return MDQ_OK;
}

mdq_status mdq_dq_from_qt(const double q[4], const double t[3], double dest[8])
{
    double u[4];
    mdq_status st;
    if (!q || !t || !dest) return MDQ_E_NULL;
    if ((st = unit_q(q, u)) != MDQ_OK) return st;
    if (!finite_n(t, 3)) return MDQ_E_NONFINITE;
    qt_to_dq(u, t, dest);
    return finite_n(dest, 8) ? MDQ_OK : MDQ_E_NONFINITE;
}

mdq_status mdq_dq_from_rt(const double R[9], const double t[3], double dest[8])
{
    double q[4];
    mdq_status st;
    if (!R || !t || !dest) return MDQ_E_NULL;
    if ((st = mdq_q_from_matrix(R, q)) != MDQ_OK) return st;
    return mdq_dq_from_qt(q, t, dest);
}

mdq_status mdq_dq_to_rt(const double x[8], double R[9], double t[3])
{
    double u[8];
    mdq_status st;
    if (!x || !R || !t) return MDQ_E_NULL;
    if ((st = unit_dq(x, u)) != MDQ_OK) return st;
    q_to_R(u, R);
    dq_t(u, t);
    return MDQ_OK;
}

mdq_status mdq_dq_from_matrix4(const double T[16], double dest[8])
{
    double R[9], t[3];
    int i, j;
    if (!T || !dest) return MDQ_E_NULL;
    if (!finite_n(T, 16)) return MDQ_E_NONFINITE;
    if (fabs(T[12]) > MDQ_ORTHO_TOL || fabs(T[13]) > MDQ_ORTHO_TOL || fabs(T[14]) > MDQ_ORTHO_TOL ||
        fabs(T[15] - 1.0) > MDQ_ORTHO_TOL)
        return MDQ_E_NOT_ORTHONORMAL;
    for (i = 0; i < 3; ++i) {
        for (j = 0; j < 3; ++j) R[3 * i + j] = T[4 * i + j];
        t[i] = T[4 * i + 3];
    }
    return mdq_dq_from_rt(R, t, dest);
}

mdq_status mdq_dq_to_matrix4(const double x[8], double T[16])
{
    double u[8], R[9], t[3];
    int i, j;
    mdq_status st;
    if (!x || !T) return MDQ_E_NULL;
    if ((st = unit_dq(x, u)) != MDQ_OK) return st;
    q_to_R(u, R);
    dq_t(u, t);
    for (i = 0; i < 3; ++i) {
        for (j = 0; j < 3; ++j) T[4 * i + j] = R[3 * i + j];
        T[4 * i + 3] = t[i];
    }
    T[12] = 0;
    T[13] = 0;
    T[14] = 0;
    T[15] = 1;
    return MDQ_OK;
}

mdq_status mdq_dq_rotation(const double x[8], double q[4])
{
    double u[8];
    int i;
    mdq_status st;
    if (!x || !q) return MDQ_E_NULL;
    if ((st = unit_dq(x, u)) != MDQ_OK) return st;
    canon(u, 4);
    for (i = 0; i < 4; ++i) q[i] = u[i];
    return MDQ_OK;
}

mdq_status mdq_dq_translation(const double x[8], double t[3])
{
    double u[8];
    mdq_status st;
    if (!x || !t) return MDQ_E_NULL;
    if ((st = unit_dq(x, u)) != MDQ_OK) return st;
    dq_t(u, t);
    return MDQ_OK;
}

mdq_status mdq_dq_rotation_angle(const double x[8], double *angle)
{
    double u[8], axis[3];
    mdq_status st;
    if (!x || !angle) return MDQ_E_NULL;
    if ((st = unit_dq(x, u)) != MDQ_OK) return st;
    return mdq_q_axis_angle(u, axis, angle);
}

mdq_status mdq_dq_rotation_axis(const double x[8], double axis[3])
{
    double u[8], angle;
    mdq_status st;
    if (!x || !axis) return MDQ_E_NULL;
    if ((st = unit_dq(x, u)) != MDQ_OK) return st;
    return mdq_q_axis_angle(u, axis, &angle);
}

mdq_status mdq_dq_hamiplus8(const double a[8], double H[64])
{
    int i, j;
    if (!a || !H) return MDQ_E_NULL;
    if (!finite_n(a, 8)) return MDQ_E_NONFINITE;
    hplus(a, H, 8); /* [[H+(Pa), 0], [H+(Da), H+(Pa)]] */
    hplus(a + 4, H + 32, 8);
    hplus(a, H + 36, 8);
    for (i = 0; i < 4; ++i)
        for (j = 4; j < 8; ++j) H[8 * i + j] = 0;
    return MDQ_OK;
}

mdq_status mdq_dq_haminus8(const double b[8], double H[64])
{
    int i, j;
    if (!b || !H) return MDQ_E_NULL;
    if (!finite_n(b, 8)) return MDQ_E_NONFINITE;
    hminus(b, H, 8); /* [[H-(Pb), 0], [H-(Db), H-(Pb)]] */
    hminus(b + 4, H + 32, 8);
    hminus(b, H + 36, 8);
    for (i = 0; i < 4; ++i)
        for (j = 4; j < 8; ++j) H[8 * i + j] = 0;
    return MDQ_OK;
}

mdq_status mdq_dq_canonical(const double x[8], double dest[8])
{
    int i;
    if (!x || !dest) return MDQ_E_NULL;
    if (!finite_n(x, 8)) return MDQ_E_NONFINITE;
    for (i = 0; i < 8; ++i) dest[i] = x[i];
    canon(dest, 8);
    return MDQ_OK;
}
