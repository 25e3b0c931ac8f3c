/* refine.c - maximum-likelihood X, Y under the absolute-pose model (contract: mdq.h). */
#include "mdq.h"

#include <math.h>
#include <string.h>

#define CHI2_3_MEDIAN 2.3659738843753377 /* median of chi-square, 3 dof */
#define DEGEN_REL     1e-12              /* s1 <= DEGEN_REL s2: one rotation axis */
#define NP            12                 /* parameters: phi_x, rho_x, phi_y, rho_y */

typedef struct {
    double R[9], t[3];
} rt;

/* ------------------------------------------------------------- 3x3 algebra -- */

static void mm3(const double *a, const double *b, double *c) /* c = a b */
{
    for (int r = 0; r < 3; r++)
        for (int k = 0; k < 3; k++)
            c[3 * r + k] = a[3 * r] * b[k] + a[3 * r + 1] * b[3 + k] + a[3 * r + 2] * b[6 + k];
}

static void mtm3(const double *a, const double *b, double *c) /* c = a^T b */
{
    for (int r = 0; r < 3; r++)
        for (int k = 0; k < 3; k++)
            c[3 * r + k] = a[r] * b[k] + a[3 + r] * b[3 + k] + a[6 + r] * b[6 + k];
}

static void mv3(const double *a, const double *v, double *o) /* o = a v */
{
    for (int r = 0; r < 3; r++) o[r] = a[3 * r] * v[0] + a[3 * r + 1] * v[1] + a[3 * r + 2] * v[2];
}

static void mtv3(const double *a, const double *v, double *o) /* o = a^T v */
{
    for (int r = 0; r < 3; r++) o[r] = a[r] * v[0] + a[3 + r] * v[1] + a[6 + r] * v[2];
}

static double dot3(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/* Unit quaternion {w,x,y,z}, w >= 0, of a rotation matrix (Shepperd: largest pivot). */
static void r_to_q(const double *R, double *q)
{
    double tr = R[0] + R[4] + R[8], s;
    if (tr >= R[0] && tr >= R[4] && tr >= R[8]) {
        s = 2.0 * sqrt(1.0 + tr);
        q[0] = 0.25 * s; q[1] = (R[7] - R[5]) / s; q[2] = (R[2] - R[6]) / s; q[3] = (R[3] - R[1]) / s;
    } else if (R[0] >= R[4] && R[0] >= R[8]) {
        s = 2.0 * sqrt(1.0 + R[0] - R[4] - R[8]);
        q[0] = (R[7] - R[5]) / s; q[1] = 0.25 * s; q[2] = (R[1] + R[3]) / s; q[3] = (R[2] + R[6]) / s;
    } else if (R[4] >= R[8]) {
        s = 2.0 * sqrt(1.0 + R[4] - R[0] - R[8]);
        q[0] = (R[2] - R[6]) / s; q[1] = (R[1] + R[3]) / s; q[2] = 0.25 * s; q[3] = (R[5] + R[7]) / s;
    } else {
        s = 2.0 * sqrt(1.0 + R[8] - R[0] - R[4]);
        q[0] = (R[3] - R[1]) / s; q[1] = (R[2] + R[6]) / s; q[2] = (R[5] + R[7]) / s; q[3] = 0.25 * s;
    }
    double n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (q[0] < 0.0) n = -n;
    for (int i = 0; i < 4; i++) q[i] /= n;
}

static void q_to_r(const double *q, double *R)
{
    double w = q[0], x = q[1], y = q[2], z = q[3];
    R[0] = 1 - 2 * (y * y + z * z); R[1] = 2 * (x * y - w * z);     R[2] = 2 * (x * z + w * y);
    R[3] = 2 * (x * y + w * z);     R[4] = 1 - 2 * (x * x + z * z); R[5] = 2 * (y * z - w * x);
    R[6] = 2 * (x * z - w * y);     R[7] = 2 * (y * z + w * x);     R[8] = 1 - 2 * (x * x + y * y);
}

/* w = Log(R) in rad via the quaternion: theta = 2 atan2(|v|, qw), qw >= 0. */
static void so3_log(const double *R, double *w)
{
    double q[4];
    r_to_q(R, q);
    double vn = sqrt(q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    double f = vn < 1e-12 ? 2.0 / q[0] : 2.0 * atan2(vn, q[0]) / vn;
    w[0] = f * q[1]; w[1] = f * q[2]; w[2] = f * q[3];
}

/* R = Exp(w) through the quaternion (exactly orthonormal). */
static void so3_exp(const double *w, double *R)
{
    double th = sqrt(dot3(w, w)), q[4], s;
    s = th < 1e-12 ? 0.5 : sin(0.5 * th) / th;
    q[0] = cos(0.5 * th); q[1] = s * w[0]; q[2] = s * w[1]; q[3] = s * w[2];
    q_to_r(q, R);
}

/* Jr^-1(w) = I + 1/2 [w]x + (1/th^2 - (1 + cos th) / (2 th sin th)) [w]x^2. */
static void jr_inv(const double *w, double *J)
{
    double th2 = dot3(w, w), th = sqrt(th2), c;
    c = th < 1e-6 ? 1.0 / 12.0 : 1.0 / th2 - (1.0 + cos(th)) / (2.0 * th * sin(th));
    double W[9] = {0, -w[2], w[1], w[2], 0, -w[0], -w[1], w[0], 0}, W2[9];
    mm3(W, W, W2);
    for (int i = 0; i < 9; i++) J[i] = 0.5 * W[i] + c * W2[i];
    J[0] += 1.0; J[4] += 1.0; J[8] += 1.0;
}

static void dq_to_rt(const double x[8], rt *p)
{
    double q[4] = {x[0], x[1], x[2], x[3]}, tq[4], pc[4] = {x[0], -x[1], -x[2], -x[3]};
    q_to_r(q, p->R);
    mdq_q_mul(x + 4, pc, tq);                              /* t = 2 D P* */
    p->t[0] = 2.0 * tq[1]; p->t[1] = 2.0 * tq[2]; p->t[2] = 2.0 * tq[3];
}

static mdq_status rt_to_dq(const rt *p, double x[8])
{
    double q[4], y[8];
    r_to_q(p->R, q);
    mdq_status s = mdq_dq_from_qt(q, p->t, y);
    return s != MDQ_OK ? s : mdq_dq_canonical(y, x);
}

/* X <- X (Exp(phi), rho): R <- R Exp(phi), t <- t + R rho. Re-orthonormalised. */
static void retract(rt *p, const double *phi, const double *rho)
{
    double E[9], R[9], d[3], q[4];
    so3_exp(phi, E);
    mv3(p->R, rho, d);
    mm3(p->R, E, R);
    r_to_q(R, q);
    q_to_r(q, p->R);
    for (int i = 0; i < 3; i++) p->t[i] += d[i];
}

/* ----------------------------------------------------- 12x12 Cholesky -- */

/* A = L L^T in place (lower triangle), 0 when not positive definite. */
static int chol(double *A, int n)
{
    for (int j = 0; j < n; j++) {
        double d = A[n * j + j];
        for (int k = 0; k < j; k++) d -= A[n * j + k] * A[n * j + k];
        if (!(d > 0.0)) return 0;
        d = sqrt(d);
        A[n * j + j] = d;
        for (int i = j + 1; i < n; i++) {
            double s = A[n * i + j];
            for (int k = 0; k < j; k++) s -= A[n * i + k] * A[n * j + k];
            A[n * i + j] = s / d;
        }
    }
    return 1;
}

static void chol_solve(const double *L, int n, double *b) /* b <- (L L^T)^-1 b */
{
    for (int i = 0; i < n; i++) {
        for (int k = 0; k < i; k++) b[i] -= L[n * i + k] * b[k];
        b[i] /= L[n * i + i];
    }
    for (int i = n - 1; i >= 0; i--) {
        for (int k = i + 1; k < n; k++) b[i] -= L[n * k + i] * b[k];
        b[i] /= L[n * i + i];
    }
}

/* ---------------------------------------------------------- residuals -- */

/* D = Y^-1 A X C:  R_D = R_Y^T R_A R_X R_C,  t_D = R_Y^T (R_A (R_X t_C + t_X) + t_A - t_Y).
   r = (Log R_D, t_D). With K = R_Y^T R_A R_X the Jacobian rows are
     d r_rot   = Jr^-1 R_C^T dphi_x - Jr^-1 R_D^T dphi_y
     d r_trans = -K [t_C]x dphi_x + K drho_x + [t_D]x dphi_y - drho_y. */
static void residual(const mdq_refine_sample *s, const rt *X, const rt *Y, double r[6],
                     double J[6 * NP])
{
    double P[9], K[9], RD[9], u[3], v[3];
    mm3(s->R_a, X->R, P);
    mtm3(Y->R, P, K);
    mm3(K, s->R_c, RD);
    mv3(X->R, s->t_c, u);
    for (int i = 0; i < 3; i++) u[i] += X->t[i];
    mv3(s->R_a, u, v);
    for (int i = 0; i < 3; i++) v[i] += s->t_a[i] - Y->t[i];
    mtv3(Y->R, v, r + 3);
    so3_log(RD, r);
    if (!J) return;
    double Ji[9], A1[9], A2[9];
    const double *tc = s->t_c, *td = r + 3;
    jr_inv(r, Ji);
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++) {
            A1[3 * a + b] = Ji[3 * a] * s->R_c[3 * b] + Ji[3 * a + 1] * s->R_c[3 * b + 1] +
                            Ji[3 * a + 2] * s->R_c[3 * b + 2];           /* Jr^-1 R_C^T */
            A2[3 * a + b] = Ji[3 * a] * RD[3 * b] + Ji[3 * a + 1] * RD[3 * b + 1] +
                            Ji[3 * a + 2] * RD[3 * b + 2];               /* Jr^-1 R_D^T */
        }
    memset(J, 0, 6 * NP * sizeof *J);
    for (int a = 0; a < 3; a++) {
        double *jr = J + NP * a, *jt = J + NP * (a + 3);
        const double *k = K + 3 * a;
        for (int b = 0; b < 3; b++) {
            jr[b] = A1[3 * a + b];
            jr[6 + b] = -A2[3 * a + b];
            jt[3 + b] = k[b];
        }
        /* row a of -K [t_C]x is -(k x t_C)^T, k = row a of K (k^T (t x v) = (k x t) . v) */
        jt[0] = -(k[1] * tc[2] - k[2] * tc[1]);
        jt[1] = -(k[2] * tc[0] - k[0] * tc[2]);
        jt[2] = -(k[0] * tc[1] - k[1] * tc[0]);
        jt[9 + a] = -1.0;
    }
    /* [t_D]x */
    J[NP * 3 + 7] = -td[2]; J[NP * 3 + 8] = td[1];
    J[NP * 4 + 6] = td[2];  J[NP * 4 + 8] = -td[0];
    J[NP * 5 + 6] = -td[1]; J[NP * 5 + 7] = td[0];
}

typedef struct {
    double wr, wt;      /* 1 / per-axis variances */
} weights;

/* One pass: cost = sum_in wr |r_rot|^2 + wt |r_trans|^2; with H, g: J^T W J and J^T W r. */
static double evaluate(const mdq_refine_buffer *b, const rt *X, const rt *Y,
                       const mdq_refine_detail *det, weights w, double *H, double *g)
{
    double cost = 0.0, r[6], J[6 * NP];
    if (H) {
        memset(H, 0, NP * NP * sizeof *H);
        memset(g, 0, NP * sizeof *g);
    }
    for (int32_t i = 0; i < b->n; i++) {
        if (det[i].outlier) continue;
        residual(&b->samples[i], X, Y, r, H ? J : NULL);
        double rr = dot3(r, r), tt = dot3(r + 3, r + 3);
        cost += w.wr * rr + w.wt * tt;
        if (!H) continue;
        for (int k = 0; k < 6; k++) {
            double wk = k < 3 ? w.wr : w.wt, *jk = J + NP * k;
            for (int p = 0; p < NP; p++) {
                if (jk[p] == 0.0) continue;
                double a = wk * jk[p];
                g[p] += a * r[k];
                for (int q = p; q < NP; q++) H[NP * p + q] += a * jk[q];
            }
        }
    }
    if (H)
        for (int p = 0; p < NP; p++)
            for (int q = 0; q < p; q++) H[NP * p + q] = H[NP * q + p];
    return cost;
}

/* Levenberg-Marquardt: (H + lambda diag H) delta = -g, accept when the cost drops. */
static int lm(const mdq_refine_buffer *b, rt *X, rt *Y, const mdq_refine_detail *det,
              weights w, int max_it, double tol)
{
    double H[NP * NP], g[NP], Ht[NP * NP], gt[NP], A[NP * NP], d[NP];
    double f = evaluate(b, X, Y, det, w, H, g), lambda = 1e-6;
    int it = 0;
    while (it < max_it && f > 0.0) {
        memcpy(A, H, sizeof A);
        for (int p = 0; p < NP; p++) A[NP * p + p] += lambda * (H[NP * p + p] + 1e-300);
        if (!chol(A, NP)) {
            lambda *= 10.0;
            if (lambda > 1e12) break;
            continue;
        }
        for (int p = 0; p < NP; p++) d[p] = -g[p];
        chol_solve(A, NP, d);
        rt Xn = *X, Yn = *Y;
        retract(&Xn, d, d + 3);
        retract(&Yn, d + 6, d + 9);
        double fn = evaluate(b, &Xn, &Yn, det, w, Ht, gt);
        it++;
        if (fn < f) {
            double gain = (f - fn) / f;
            *X = Xn;
            *Y = Yn;
            f = fn;
            memcpy(H, Ht, sizeof H);
            memcpy(g, gt, sizeof g);
            lambda = fmax(lambda * 0.1, 1e-12);
            if (gain < tol) break;
        } else {
            lambda *= 10.0;
            if (lambda > 1e12) break;
        }
    }
    return it;
}

/* ------------------------------------------------------------ statistics -- */

/* k-th smallest (0-based) of the n non-negative magnitudes det[i].rotation_rad (which = 0)
   or det[i].translation (which = 1), by bisection on their ordered bit patterns: no
   scratch memory, 64 passes. */
static double kth(const mdq_refine_detail *det, int32_t n, int which, int32_t k)
{
    uint64_t lo = 0, hi = 0x7ff0000000000000ull;
    while (lo < hi) {
        uint64_t mid = lo + (hi - lo) / 2;
        int32_t c = 0;
        for (int32_t i = 0; i < n; i++) {
            uint64_t u;
            memcpy(&u, which ? &det[i].translation : &det[i].rotation_rad, sizeof u);
            c += u <= mid;
        }
        if (c > k) hi = mid; else lo = mid + 1;
    }
    double out;
    memcpy(&out, &lo, sizeof out);
    return out;
}

/* Residual magnitudes of every sample into det (outlier flags untouched). */
static void all_residuals(const mdq_refine_buffer *b, const rt *X, const rt *Y,
                          mdq_refine_detail *det)
{
    double r[6];
    for (int32_t i = 0; i < b->n; i++) {
        residual(&b->samples[i], X, Y, r, NULL);
        det[i].rotation_rad = sqrt(dot3(r, r));
        det[i].translation = sqrt(dot3(r + 3, r + 3));
    }
}

/* Per-axis variances: robust = median |r|^2 / chi2_3 median over all samples;
   otherwise sum_in |r|^2 / (3 n_in - 6). Floored. */
static void variances(const mdq_refine_buffer *b, const mdq_refine_detail *det, int robust,
                      double floor_t, double *vr, double *vt)
{
    double fr = MDQ_REFINE_NOISE_FLOOR * MDQ_REFINE_NOISE_FLOOR, ft = floor_t * floor_t;
    if (robust) {
        double mr = kth(det, b->n, 0, (b->n - 1) / 2);    /* median of |r|: |r|^2 is */
        double mt = kth(det, b->n, 1, (b->n - 1) / 2);    /* monotone in it */
        *vr = mr * mr / CHI2_3_MEDIAN;
        *vt = mt * mt / CHI2_3_MEDIAN;
    } else {
        double sr = 0.0, st = 0.0;
        int32_t m = 0;
        for (int32_t i = 0; i < b->n; i++)
            if (!det[i].outlier) {
                sr += det[i].rotation_rad * det[i].rotation_rad;
                st += det[i].translation * det[i].translation;
                m++;
            }
        double dof = 3.0 * m - 6.0;
        *vr = sr / dof;
        *vt = st / dof;
    }
    *vr = fmax(*vr, fr);
    *vt = fmax(*vt, ft);
}

/* --------------------------------------------------------- observability -- */

static double qdot(const double *p, const double *q) /* |p.q| = cos(angle between / 2) */
{
    return fabs(p[0] * q[0] + p[1] * q[1] + p[2] * q[2] + p[3] * q[3]);
}

/* Robot-frame rotation of sample i, R_robot_ee. */
static void robot_q(const mdq_refine_buffer *b, int32_t i, double q[4])
{
    memcpy(q, b->samples[i].T_robot_ee, 4 * sizeof *q);
}

static mdq_status observe(const mdq_refine_buffer *b, mdq_refine_result *res, double axis[3])
{
    double M[16] = {0}, l[4], V[16], qm[4], Rm[9], S[9] = {0}, wbar[3] = {0};
    int32_t n = b->n;
    for (int32_t i = 0; i < n; i++) {           /* chordal mean: max eigvec of sum q q^T */
        double q[4];
        robot_q(b, i, q);
        for (int r = 0; r < 4; r++)
            for (int c = 0; c < 4; c++) M[4 * r + c] += q[r] * q[c];
    }
    mdq_status s = mdq_eig_sym(M, 4, l, V);
    if (s != MDQ_OK) return s;
    for (int i = 0; i < 4; i++) qm[i] = V[4 * i + 3];
    q_to_r(qm, Rm);
    for (int32_t i = 0; i < n; i++) {           /* w_i = Log(R_i R_m^T), scatter about wbar */
        double q[4], R[9], D[9], w[3];
        robot_q(b, i, q);
        q_to_r(q, R);
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++)
                D[3 * r + c] = R[3 * r] * Rm[3 * c] + R[3 * r + 1] * Rm[3 * c + 1] +
                               R[3 * r + 2] * Rm[3 * c + 2];
        so3_log(D, w);
        for (int r = 0; r < 3; r++) {
            wbar[r] += w[r] / n;
            for (int c = 0; c < 3; c++) S[3 * r + c] += w[r] * w[c] / n;
        }
    }
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) S[3 * r + c] -= wbar[r] * wbar[c];
    double e[3], U[9];
    if ((s = mdq_eig_sym(S, 3, e, U)) != MDQ_OK) return s;
    for (int k = 0; k < 3; k++) res->rotation_spread_rad[k] = sqrt(fmax(e[k], 0.0));
    double mn = 1.0, qa[4], qb[4];               /* smallest |q_i . q_j|: largest angle */
    if (n <= MDQ_REFINE_EXACT_PAIRS) {
        for (int32_t i = 0; i < n; i++) {
            robot_q(b, i, qa);
            for (int32_t j = i + 1; j < n; j++) {
                robot_q(b, j, qb);
                mn = fmin(mn, qdot(qa, qb));
            }
        }
    } else {                                    /* two sweeps: a lower bound within 2x */
        int32_t far = 0;
        robot_q(b, 0, qa);
        for (int32_t j = 1; j < n; j++) {
            robot_q(b, j, qb);
            double d = qdot(qa, qb);
            if (d < mn) { mn = d; far = j; }
        }
        robot_q(b, far, qa);
        for (int32_t j = 0; j < n; j++) {
            robot_q(b, j, qb);
            mn = fmin(mn, qdot(qa, qb));
        }
    }
    double mx = 2.0 * acos(mn > 1.0 ? 1.0 : mn);   /* angle = 2 acos |q_i . q_j| */
    res->max_relative_rotation_rad = mx;
    res->observability = MDQ_REFINE_OBSERVABLE;
    res->message = "observable";
    memset(res->suggested_axis, 0, sizeof res->suggested_axis);
    if (!(e[2] > 0.0) || e[1] <= DEGEN_REL * e[2]) {
        res->observability = MDQ_REFINE_DEGENERATE;
        res->message = e[2] > 0.0
            ? "degenerate: every rotation is about one axis; rotate about suggested_axis"
            : "degenerate: the robot never rotates; rotate about two different axes";
    } else if (mx < MDQ_REFINE_WEAK_ANGLE) {
        res->observability = MDQ_REFINE_WEAK;
        res->message = "weak: every relative rotation is under 10 degrees; rotate further, "
                       "e.g. about suggested_axis";
    } else if (res->rotation_spread_rad[1] < MDQ_REFINE_WEAK_SPREAD) {
        res->observability = MDQ_REFINE_WEAK;
        res->message = "weak: rotation axes are nearly parallel; rotate about suggested_axis";
    }
    for (int k = 0; k < 3; k++) axis[k] = U[3 * k];    /* least-excited direction */
    if (res->observability != MDQ_REFINE_OBSERVABLE)
        memcpy(res->suggested_axis, axis, 3 * sizeof *axis);
    return MDQ_OK;
}

/* ------------------------------------------------------------ public API -- */

mdq_status mdq_refine_init(mdq_refine_buffer *buf, mdq_setup setup,
                           mdq_refine_sample *storage, int32_t capacity)
{
    if (!buf || !storage) return MDQ_E_NULL;
    if (setup != MDQ_EYE_TO_HAND && setup != MDQ_EYE_IN_HAND) return MDQ_E_RANGE;
    if (capacity < 1) return MDQ_E_RANGE;
    buf->setup = setup;
    buf->samples = storage;
    buf->capacity = capacity;
    buf->n = 0;
    return MDQ_OK;
}

static mdq_status clean(const double in[8], double out[8])
{
    for (int i = 0; i < 8; i++)
        if (!isfinite(in[i])) return MDQ_E_NONFINITE;
    mdq_status s = mdq_dq_check_unit(in);
    return s != MDQ_OK ? s : mdq_dq_normalize(in, out);
}

mdq_status mdq_refine_add(mdq_refine_buffer *buf, const double T_robot_ee[8],
                          const double T_cam_target[8])
{
    mdq_refine_sample s;
    mdq_status st;
    rt e, c;
    if (!buf || !buf->samples || !T_robot_ee || !T_cam_target) return MDQ_E_NULL;
    if ((st = clean(T_robot_ee, s.T_robot_ee)) != MDQ_OK ||
        (st = clean(T_cam_target, s.T_cam_target)) != MDQ_OK)
        return st;
    if (buf->n >= buf->capacity) return MDQ_E_FULL;
    dq_to_rt(s.T_robot_ee, &e);
    dq_to_rt(s.T_cam_target, &c);
    if (buf->setup == MDQ_EYE_TO_HAND) {       /* A = E^-1 = (R^T, -R^T t) */
        double R[9];
        for (int r = 0; r < 3; r++)
            for (int k = 0; k < 3; k++) R[3 * r + k] = e.R[3 * k + r];
        memcpy(s.R_a, R, sizeof R);
        mv3(R, e.t, s.t_a);
        for (int k = 0; k < 3; k++) s.t_a[k] = -s.t_a[k];
    } else {                                   /* A = E */
        memcpy(s.R_a, e.R, sizeof e.R);
        memcpy(s.t_a, e.t, sizeof e.t);
    }
    memcpy(s.R_c, c.R, sizeof c.R);
    memcpy(s.t_c, c.t, sizeof c.t);
    buf->samples[buf->n++] = s;
    return MDQ_OK;
}

mdq_status mdq_refine_options_default(mdq_refine_options *opt)
{
    if (!opt) return MDQ_E_NULL;
    opt->max_iterations = 50;
    opt->max_reweights = 10;
    opt->outlier_threshold = 4.0;
    opt->tolerance = 1e-12;
    return MDQ_OK;
}

/* Y = chordal mean over i of Y_i = A_i X C_i (eye-to-hand E^-1 X C, eye-in-hand E X C). */
static mdq_status start_y(const mdq_refine_buffer *b, const rt *X, rt *Y)
{
    double M[16] = {0}, l[4], V[16], q[4];
    memset(Y->t, 0, sizeof Y->t);
    for (int32_t i = 0; i < b->n; i++) {
        const mdq_refine_sample *s = &b->samples[i];
        double P[9], R[9], u[3], v[3];
        mm3(s->R_a, X->R, P);
        mm3(P, s->R_c, R);                      /* R_Yi = R_A R_X R_C */
        mv3(X->R, s->t_c, u);
        for (int k = 0; k < 3; k++) u[k] += X->t[k];
        mv3(s->R_a, u, v);                      /* t_Yi = R_A (R_X t_C + t_X) + t_A */
        for (int k = 0; k < 3; k++) Y->t[k] += (v[k] + s->t_a[k]) / b->n;
        r_to_q(R, q);
        for (int r = 0; r < 4; r++)
            for (int c = 0; c < 4; c++) M[4 * r + c] += q[r] * q[c];
    }
    mdq_status s = mdq_eig_sym(M, 4, l, V);
    if (s != MDQ_OK) return s;
    for (int i = 0; i < 4; i++) q[i] = V[4 * i + 3];
    q_to_r(q, Y->R);
    return MDQ_OK;
}

/* Two-stage start without the gap test (paper steps 1, 2 on the accumulated normal matrix):
   q = eigenvector of the smallest eigenvalue of K11 = T11'T11,
   q' = - sum_{k>=1} v_k (v_k' C^T q) / l_k with C = T21'T11 (q . q' = 0). */
static mdq_status start_two_stage(const mdq_he_state *st, double x[8])
{
    double n[64], k11[16], c[16], l[4], v[16], g[4], y[8];
    mdq_status s = mdq_he_normal(st, n, NULL);
    if (s != MDQ_OK) return s;
    for (int r = 0; r < 4; r++)
        for (int k = 0; k < 4; k++) {
            k11[4 * r + k] = n[8 * (r + 4) + k + 4];
            c[4 * r + k] = n[8 * r + k + 4];
        }
    if ((s = mdq_eig_sym(k11, 4, l, v)) != MDQ_OK) return s;
    for (int i = 0; i < 4; i++) y[i] = v[4 * i];
    for (int i = 0; i < 4; i++) {
        g[i] = 0.0;
        for (int j = 0; j < 4; j++) g[i] += c[4 * j + i] * y[j];
        y[4 + i] = 0.0;
    }
    for (int k = 1; k < 4; k++) {
        if (!(l[k] > 0.0)) return MDQ_E_DEGENERATE;
        double p = 0.0;
        for (int j = 0; j < 4; j++) p += v[4 * j + k] * g[j];
        for (int i = 0; i < 4; i++) y[4 + i] -= v[4 * i + k] * p / l[k];
    }
    if ((s = mdq_dq_normalize(y, y)) != MDQ_OK) return s;
    return mdq_dq_canonical(y, x);
}

static int flag(const mdq_refine_buffer *b, mdq_refine_detail *det, double k, double vr,
                double vt)
{
    int changed = 0;
    int32_t in = 0;
    k *= sqrt(3.0);                             /* k in RMS magnitudes: sqrt(3) sigma */
    for (int32_t i = 0; i < b->n; i++) {
        int o = det[i].rotation_rad * det[i].rotation_rad > k * k * vr ||
                det[i].translation * det[i].translation > k * k * vt;
        in += !o;
    }
    if (in < 3) return 0;                       /* never reject down to an unsolvable set */
    for (int32_t i = 0; i < b->n; i++) {
        int o = det[i].rotation_rad * det[i].rotation_rad > k * k * vr ||
                det[i].translation * det[i].translation > k * k * vt;
        changed |= o != det[i].outlier;
        det[i].outlier = o;
    }
    return changed;
}

mdq_status mdq_refine_solve(const mdq_refine_buffer *buf, const mdq_refine_options *opt,
                            mdq_refine_result *res, mdq_refine_detail *detail)
{
    mdq_refine_options def;
    mdq_status s;
    if (!buf || !buf->samples || !res || !detail) return MDQ_E_NULL;
    if (!opt) {
        mdq_refine_options_default(&def);
        opt = &def;
    }
    if (opt->max_iterations < 1 || opt->max_reweights < 0 || !(opt->outlier_threshold >= 0.0) ||
        !(opt->tolerance >= 0.0))
        return MDQ_E_RANGE;
    if (buf->n < 3) return MDQ_E_TOO_FEW;
    memset(res, 0, sizeof *res);
    res->n_samples = buf->n;
    double axis[3];
    if ((s = observe(buf, res, axis)) != MDQ_OK) return s;
    if (res->observability == MDQ_REFINE_DEGENERATE) return MDQ_E_DEGENERATE;

    /* 1. closed-form start */
    mdq_he_state st;
    mdq_he_result hr;
    mdq_he_init(&st, buf->setup);
    for (int32_t i = 0; i < buf->n; i++) {
        s = mdq_he_add_sample(&st, buf->samples[i].T_robot_ee, buf->samples[i].T_cam_target);
        if (s != MDQ_OK) return s;
    }
    s = mdq_he_solve(&st, NULL, &hr);
    if (s == MDQ_E_DEGENERATE && res->rotation_spread_rad[1] > 0.0 &&
        start_two_stage(&st, hr.dq) == MDQ_OK) {
        /* noisy, small motion: the closed form's gap test fails but the robot rotations span
           two axes, so start from the unchecked two-stage estimate and flag the data weak */
        s = MDQ_OK;
        res->observability = MDQ_REFINE_WEAK;
        res->message = "weak: the closed form finds X barely observable (small, noisy "
                       "rotations); rotate further, e.g. about suggested_axis";
        memcpy(res->suggested_axis, axis, sizeof axis);
    }
    if (s == MDQ_E_DEGENERATE) {
        res->observability = MDQ_REFINE_DEGENERATE;
        res->message = "degenerate: rotation axes do not make X observable; rotate about "
                       "suggested_axis";
        memcpy(res->suggested_axis, axis, sizeof axis);
        return s;
    }
    if (s != MDQ_OK) return s;
    memcpy(res->X_closed_form, hr.dq, sizeof hr.dq);
    rt X, Y;
    dq_to_rt(hr.dq, &X);
    if ((s = start_y(buf, &X, &Y)) != MDQ_OK) return s;

    double scale = 0.0;                         /* RMS |t_C| for the translation floor */
    for (int32_t i = 0; i < buf->n; i++) scale += dot3(buf->samples[i].t_c, buf->samples[i].t_c);
    scale = sqrt(scale / buf->n);
    double floor_t = MDQ_REFINE_NOISE_FLOOR * (scale > 0.0 ? scale : 1.0);

    /* 2. LM on every sample, robust (MAD) variances at the start */
    for (int32_t i = 0; i < buf->n; i++) detail[i].outlier = 0;
    all_residuals(buf, &X, &Y, detail);
    double vr, vt;
    variances(buf, detail, 1, floor_t, &vr, &vt);
    weights w = {1.0 / vr, 1.0 / vt};
    res->iterations = lm(buf, &X, &Y, detail, w, opt->max_iterations, opt->tolerance);
    all_residuals(buf, &X, &Y, detail);
    variances(buf, detail, opt->outlier_threshold > 0.0, floor_t, &vr, &vt);

    /* 3. flag outliers, re-estimate the two variances, re-solve, until stable */
    for (int k = 0; k < opt->max_reweights; k++) {
        int changed = 0;
        if (opt->outlier_threshold > 0.0)
            changed = flag(buf, detail, opt->outlier_threshold, vr, vt);
        double vr0, vt0;
        variances(buf, detail, 0, floor_t, &vr0, &vt0);   /* from the inliers */
        w.wr = 1.0 / vr0;
        w.wt = 1.0 / vt0;
        res->iterations += lm(buf, &X, &Y, detail, w, opt->max_iterations, opt->tolerance);
        res->reweights++;
        all_residuals(buf, &X, &Y, detail);
        variances(buf, detail, 0, floor_t, &vr, &vt);
        if (!changed && fabs(vr / vr0 - 1.0) < 1e-3 && fabs(vt / vt0 - 1.0) < 1e-3) break;
    }

    /* covariance (J^T W J)^-1 at the optimum, X block; W from the final variances */
    double H[NP * NP], g[NP];
    w.wr = 1.0 / vr;
    w.wt = 1.0 / vt;
    evaluate(buf, &X, &Y, detail, w, H, g);
    if (!chol(H, NP)) return MDQ_E_DEGENERATE;
    for (int c = 0; c < 6; c++) {
        double e[NP] = {0};
        e[c] = 1.0;
        chol_solve(H, NP, e);
        for (int r = 0; r < 6; r++) res->cov_X[6 * r + c] = e[r];
    }
    res->sigma_rotation_rad = sqrt(res->cov_X[0] + res->cov_X[7] + res->cov_X[14]);
    res->sigma_translation = sqrt(res->cov_X[21] + res->cov_X[28] + res->cov_X[35]);
    res->noise_rotation_rad = sqrt(vr);
    res->noise_translation = sqrt(vt);
    double sr = 0.0, stt = 0.0;
    for (int32_t i = 0; i < buf->n; i++) {
        if (detail[i].outlier) {
            res->n_outliers++;
            continue;
        }
        res->n_inliers++;
        sr += detail[i].rotation_rad * detail[i].rotation_rad;
        stt += detail[i].translation * detail[i].translation;
    }
    res->rms_rotation_rad = sqrt(sr / res->n_inliers);
    res->rms_translation = sqrt(stt / res->n_inliers);
    if ((s = rt_to_dq(&X, res->X)) != MDQ_OK) return s;
    if ((s = rt_to_dq(&Y, res->Y)) != MDQ_OK) return s;
    if (!isfinite(res->sigma_rotation_rad) || !isfinite(res->sigma_translation))
        return MDQ_E_NONFINITE;
    return MDQ_OK;
}
