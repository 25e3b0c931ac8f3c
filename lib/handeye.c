/* handeye.c - the paper's MDQ solve over an O(1) accumulator (contract: mdq.h). */
#include "mdq.h"

#include <math.h>
#include <string.h>

/* Evidence below which a sign is not trusted from scalar parts alone: sum of cos^2 of half
   the relative angles; 0.1 = one pair within ~143 degrees, safe under degrees of noise. */
#define SIGN_MIN 0.1
/* |(M q).y| (samples) or |(A q).(q B)| (motions) above which the provisional rotation
   decides a sign; exact data gives 1, the wrong sign -1. */
#define SIGN_PROV 0.5
/* Degeneracy: l1 <= DEGEN_REL * l3, or l1 <= DEGEN_GAP * l0 (see mdq_he_solve). */
#define DEGEN_REL 1e-12
#define DEGEN_GAP 4.0

/* ------------------------------------------------------------ 4x4 blocks -- */

static void tmul4(const double *a, const double *b, double *c) /* c = a^T b */
{
    for (int r = 0; r < 4; r++)
        for (int k = 0; k < 4; k++) {
            double s = 0.0;
            for (int j = 0; j < 4; j++) s += a[4 * j + r] * b[4 * j + k];
            c[4 * r + k] = s;
        }
}

static void gram4(const double *a, double *c) /* c = a^T a, symmetric: upper half mirrored */
{
    for (int r = 0; r < 4; r++)
        for (int k = r; k < 4; k++) {
            double v = a[r] * a[k] + a[4 + r] * a[4 + k] + a[8 + r] * a[8 + k] +
                       a[12 + r] * a[12 + k];
            c[4 * r + k] = c[4 * k + r] = v;
        }
}

/* m = H+(a) H-(b), the 4x4 of v -> a v b, from the 16 products a_k b_l (each entry is a
   signed sum of four of them: 16 multiplications instead of a 64-term matrix product). */
static void lr4(const double a[4], const double b[4], double m[16])
{
    double p[16];
    for (int k = 0; k < 4; k++)
        for (int l = 0; l < 4; l++) p[4 * k + l] = a[k] * b[l];
    m[0] = p[0] - p[5] - p[10] - p[15];
    m[1] = -p[1] - p[4] + p[11] - p[14];
    m[2] = -p[2] - p[7] - p[8] + p[13];
    m[3] = -p[3] + p[6] - p[9] - p[12];
    m[4] = p[1] + p[4] + p[11] - p[14];
    m[5] = p[0] - p[5] + p[10] + p[15];
    m[6] = p[3] - p[6] - p[9] - p[12];
    m[7] = -p[2] - p[7] + p[8] - p[13];
    m[8] = p[2] - p[7] + p[8] + p[13];
    m[9] = -p[3] - p[6] - p[9] + p[12];
    m[10] = p[0] + p[5] - p[10] + p[15];
    m[11] = p[1] - p[4] - p[11] - p[14];
    m[12] = p[3] + p[6] - p[9] + p[12];
    m[13] = p[2] - p[7] - p[8] - p[13];
    m[14] = -p[1] + p[4] - p[11] - p[14];
    m[15] = p[0] + p[5] + p[10] - p[15];
}

/* Add s * [[X0'X0 + X1'X1, X1'X0], [X0'X1, X0'X0]] to the 8x8 n, the normal matrix of
   the 8x8 block-lower matrix [[X0, 0], [X1, X0]]. */
static void add_ntn(double n[64], const double x0[16], const double x1[16], double s)
{
    double a[16], b[16], c[16];
    gram4(x0, a);
    gram4(x1, b);
    tmul4(x1, x0, c);
    for (int r = 0; r < 4; r++)
        for (int k = 0; k < 4; k++) {
            n[8 * r + k] += s * (a[4 * r + k] + b[4 * r + k]);
            n[8 * r + k + 4] += s * c[4 * r + k];
            n[8 * (r + 4) + k] += s * c[4 * k + r];
            n[8 * (r + 4) + k + 4] += s * a[4 * r + k];
        }
}

static int finite8(const double *x)
{
    for (int i = 0; i < 8; i++)
        if (!isfinite(x[i])) return 0;
    return 1;
}

/* Validate and normalise one input pose. */
static mdq_status clean(const double in[8], double out[8])
{
    if (!finite8(in)) return MDQ_E_NONFINITE;
    mdq_status s = mdq_dq_check_unit(in);
    if (s != MDQ_OK) return s;
    return mdq_dq_normalize(in, out);
}

/* Real block (m) and dual block (md) of H+8(a) H-8(b):
   m = H+(Pa) H-(Pb),  md = H+(Da) H-(Pb) + H+(Pa) H-(Db). */
static void lr_blocks(const double a[8], const double b[8], double m[16], double md[16])
{
    double t[16];
    lr4(a, b, m);
    lr4(a + 4, b, md);
    lr4(a, b + 4, t);
    for (int i = 0; i < 16; i++) md[i] += t[i];
}

/* M_i blocks: eye-to-hand M = [e*+][c-], eye-in-hand M = [e+][c-] (mdq.h). */
static void sample_blocks(mdq_setup setup, const double e[8], const double c[8],
                          double m[16], double md[16])
{
    double el[8];
    if (setup == MDQ_EYE_TO_HAND)
        mdq_dq_conj(e, el);
    else
        memcpy(el, e, sizeof el);
    lr_blocks(el, c, m, md);
}

/* Q11 = H+(Pa) - H-(Pb), Q21 = H+(Da) - H-(Db) (paper eqs. 6, 7). */
static void motion_blocks(const double a[8], const double b[8], double q11[16], double q21[16])
{
    double h[16];
    mdq_q_hamiplus4(a, q11);
    mdq_q_haminus4(b, h);
    for (int i = 0; i < 16; i++) q11[i] -= h[i];
    mdq_q_hamiplus4(a + 4, q21);
    mdq_q_haminus4(b + 4, h);
    for (int i = 0; i < 16; i++) q21[i] -= h[i];
}

static void neg8(const double in[8], double out[8])
{
    for (int i = 0; i < 8; i++) out[i] = -in[i];
}

/* ------------------------------------------------------- public helpers -- */

mdq_status mdq_he_motion_from_samples(mdq_setup setup,
                                      const double T_robot_ee_i[8], const double T_cam_target_i[8],
                                      const double T_robot_ee_j[8], const double T_cam_target_j[8],
                                      double A[8], double B[8])
{
    double ei[8], ci[8], ej[8], cj[8], inv[8];
    mdq_status s;
    if (!T_robot_ee_i || !T_cam_target_i || !T_robot_ee_j || !T_cam_target_j || !A || !B)
        return MDQ_E_NULL;
    if (setup != MDQ_EYE_TO_HAND && setup != MDQ_EYE_IN_HAND) return MDQ_E_RANGE;
    if ((s = clean(T_robot_ee_i, ei)) != MDQ_OK || (s = clean(T_cam_target_i, ci)) != MDQ_OK ||
        (s = clean(T_robot_ee_j, ej)) != MDQ_OK || (s = clean(T_cam_target_j, cj)) != MDQ_OK)
        return s;
    if (setup == MDQ_EYE_TO_HAND) {
        mdq_dq_conj(ej, inv);
        mdq_dq_mul(ei, inv, A);      /* A = E_i E_j^-1 */
        mdq_dq_conj(cj, inv);
        mdq_dq_mul(ci, inv, B);      /* B = C_i C_j^-1 */
    } else {
        mdq_dq_conj(ej, inv);
        mdq_dq_mul(inv, ei, A);      /* A = E_j^-1 E_i */
        mdq_dq_conj(ci, inv);
        mdq_dq_mul(cj, inv, B);      /* B = C_j C_i^-1 */
    }
    return MDQ_OK;
}

mdq_status mdq_he_motion_matrix(const double A[8], const double B[8], double Q[64])
{
    double hp[64], hm[64];
    if (!A || !B || !Q) return MDQ_E_NULL;
    if (!finite8(A) || !finite8(B)) return MDQ_E_NONFINITE;
    mdq_dq_hamiplus8(A, hp);
    mdq_dq_haminus8(B, hm);
    for (int i = 0; i < 64; i++) Q[i] = hp[i] - hm[i];   /* Q_AB = [A+] - [B-] */
    return MDQ_OK;
}

mdq_status mdq_he_sample_matrix(mdq_setup setup, const double T_robot_ee[8],
                                const double T_cam_target[8], double M[64])
{
    double e[8], c[8], m[16], md[16];
    mdq_status s;
    if (!T_robot_ee || !T_cam_target || !M) return MDQ_E_NULL;
    if (setup != MDQ_EYE_TO_HAND && setup != MDQ_EYE_IN_HAND) return MDQ_E_RANGE;
    if ((s = clean(T_robot_ee, e)) != MDQ_OK || (s = clean(T_cam_target, c)) != MDQ_OK) return s;
    sample_blocks(setup, e, c, m, md);
    memset(M, 0, 64 * sizeof *M);
    for (int r = 0; r < 4; r++)
        for (int k = 0; k < 4; k++) {
            M[8 * r + k] = m[4 * r + k];
            M[8 * (r + 4) + k] = md[4 * r + k];
            M[8 * (r + 4) + k + 4] = m[4 * r + k];
        }
    return MDQ_OK;
}

/* --------------------------------------------------------- accumulator -- */

mdq_status mdq_he_init(mdq_he_state *st, mdq_setup setup)
{
    if (!st) return MDQ_E_NULL;
    if (setup != MDQ_EYE_TO_HAND && setup != MDQ_EYE_IN_HAND) return MDQ_E_RANGE;
    memset(st, 0, sizeof *st);
    st->setup = setup;
    return MDQ_OK;
}

/* Chan/Welford merge of n2 samples with mean m2 (32) and scatter s2 (64, NULL = 0) into g,
   the second set's sign flipped by sgn: d = sgn m2 - mean, mean += d n2 / n,
   scatter += s2 + (n1 n2 / n) D^T D with D = [[d0, 0], [d1, d0]]. */
static void merge(mdq_he_group *g, int64_t n2, const double m2[32], const double s2[64],
                  double sgn)
{
    double d[32];
    double n1 = (double)g->n, n = n1 + (double)n2;
    for (int i = 0; i < 32; i++) {
        d[i] = sgn * m2[i] - g->mean[i];
        g->mean[i] += d[i] * (double)n2 / n;
    }
    if (s2)
        for (int i = 0; i < 64; i++) g->scatter[i] += s2[i];
    add_ntn(g->scatter, d, d + 16, n1 * (double)n2 / n);
    g->n += n2;
}

static void add_to(mdq_he_group *g, const double m[32], double sgn)
{
    merge(g, 1, m, NULL, sgn);
}

static void accumulate_motion(mdq_he_state *st, const double a[8], const double b[8])
{
    double q11[16], q21[16];
    motion_blocks(a, b, q11, q21);
    add_ntn(st->motion_ntn, q11, q21, 1.0);
    st->n_motions++;
}

/* trace(M^T S) / 4 with S = n * Mbar (real block): sum_j A.w B.w over the group. */
static double evidence(const mdq_he_group *g, const double m[32])
{
    double t = 0.0;
    for (int i = 0; i < 16; i++) t += m[i] * g->mean[i];
    return t * (double)g->n / 4.0;
}

static int hold(mdq_he_state *st, int is_motion, const double a[8], const double b[8])
{
    if (st->n_pending >= MDQ_HE_PENDING_MAX) return 0;
    st->pending[st->n_pending].is_motion = is_motion;
    memcpy(st->pending[st->n_pending].a, a, 8 * sizeof *a);
    memcpy(st->pending[st->n_pending].b, b, 8 * sizeof *b);
    st->n_pending++;
    return 1;
}

static void drop_pending(mdq_he_state *st, int k)
{
    for (int i = k + 1; i < st->n_pending; i++) st->pending[i - 1] = st->pending[i];
    st->n_pending--;
}

/* The rotation the decided data already fixes: the smallest eigenvector of its T11'T11,
   when well posed (the solve's own degeneracy test). 1 if q was set. */
static int provisional_q(const mdq_he_state *st, double q[4])
{
    double n[64], k11[16], l[4], v[16];
    if (st->n_motions + (st->main.n > 0 ? st->main.n - 1 : 0) < 2) return 0;
    mdq_he_normal(st, n, NULL);
    for (int r = 0; r < 4; r++)
        for (int k = 0; k < 4; k++) k11[4 * r + k] = n[8 * (r + 4) + k + 4];
    if (mdq_eig_sym(k11, 4, l, v) != MDQ_OK) return 0;
    double l0 = l[0] > 0.0 ? l[0] : 0.0;
    if (!(l[3] > 0.0) || l[1] <= DEGEN_REL * l[3] || l[1] <= DEGEN_GAP * l0) return 0;
    for (int i = 0; i < 4; i++) q[i] = v[4 * i];
    return 1;
}

/* (M q) . (Mbar q) / |Mbar q| for a sample matrix real block m: ~ +-1 for exact data. */
static double sample_vote(const mdq_he_group *g, const double m[16], const double q[4])
{
    double y0[4], y1[4], dot = 0.0, nn = 0.0;
    for (int r = 0; r < 4; r++) {
        y0[r] = y1[r] = 0.0;
        for (int j = 0; j < 4; j++) {
            y0[r] += m[4 * r + j] * q[j];
            y1[r] += g->mean[4 * r + j] * q[j];
        }
        dot += y0[r] * y1[r];
        nn += y1[r] * y1[r];
    }
    return nn > 0.0 ? dot / sqrt(nn) : 0.0;
}

/* (A q) . (q B) for unit quaternions: +1 for the true sign of exact data, -1 otherwise. */
static double motion_vote(const double a[8], const double b[8], const double q[4])
{
    double aq[4], qb[4];
    mdq_q_mul(a, q, aq);
    mdq_q_mul(q, b, qb);
    return aq[0] * qb[0] + aq[1] * qb[1] + aq[2] * qb[2] + aq[3] * qb[3];
}

/* Place one (cleaned) sample's M = [m | md] into main or side; 0 if undecidable. */
static int place(mdq_he_state *st, const double m[32])
{
    if (st->main.n == 0) {
        add_to(&st->main, m, 1.0);
        return 1;
    }
    double em = evidence(&st->main, m);
    double es = st->side.n > 0 ? evidence(&st->side, m) : 0.0;
    int dm = fabs(em) >= SIGN_MIN, ds = fabs(es) >= SIGN_MIN;
    if (dm) {
        add_to(&st->main, m, em > 0.0 ? 1.0 : -1.0);
        if (ds) {     /* the sample ties both groups: their relative sign is known */
            merge(&st->main, st->side.n, st->side.mean, st->side.scatter,
                  (em > 0.0) == (es > 0.0) ? 1.0 : -1.0);
            memset(&st->side, 0, sizeof st->side);
        }
        return 1;
    }
    double q[4];
    if (provisional_q(st, q)) {   /* the decided data already fixes the rotation */
        double v = sample_vote(&st->main, m, q);
        if (fabs(v) >= SIGN_PROV) {
            add_to(&st->main, m, v > 0.0 ? 1.0 : -1.0);
            return 1;
        }
    }
    if (ds || st->side.n == 0) {
        add_to(&st->side, m, es < 0.0 ? -1.0 : 1.0);
        return 1;
    }
    return 0;
}

static void sample_m(mdq_setup setup, const double e[8], const double c[8], double m[32])
{
    sample_blocks(setup, e, c, m, m + 16);
}

/* Re-try held inputs after the decided data grew. */
static void retry_pending(mdq_he_state *st)
{
    for (int k = 0; k < st->n_pending; k++) {
        double m[32], q[4], *a = st->pending[k].a, *b = st->pending[k].b;
        int placed = 0;
        if (st->pending[k].is_motion) {
            double v = provisional_q(st, q) ? motion_vote(a, b, q) : 0.0;
            if (fabs(v) >= SIGN_PROV) {
                if (v < 0.0) neg8(b, b);
                accumulate_motion(st, a, b);
                placed = 1;
            }
        } else {
            sample_m(st->setup, a, b, m);
            placed = place(st, m);
        }
        if (placed) {
            drop_pending(st, k);
            k = -1;               /* start over: the evidence changed */
        }
    }
}

mdq_status mdq_he_add_sample(mdq_he_state *st, const double T_robot_ee[8],
                             const double T_cam_target[8])
{
    double e[8], c[8], m[32];
    mdq_status s;
    if (!st || !T_robot_ee || !T_cam_target) return MDQ_E_NULL;
    if ((s = clean(T_robot_ee, e)) != MDQ_OK || (s = clean(T_cam_target, c)) != MDQ_OK) return s;
    sample_m(st->setup, e, c, m);
    if (!place(st, m))
        return hold(st, 0, e, c) ? MDQ_OK : MDQ_E_SIGN_AMBIGUOUS;
    retry_pending(st);
    return MDQ_OK;
}

mdq_status mdq_he_add_motion(mdq_he_state *st, const double A[8], const double B[8])
{
    double a[8], b[8];
    mdq_status s;
    if (!st || !A || !B) return MDQ_E_NULL;
    if ((s = clean(A, a)) != MDQ_OK || (s = clean(B, b)) != MDQ_OK) return s;
    double ev = a[0] * b[0];    /* exact data: A.w = +-B.w (same rotation angle) */
    double q[4];
    if (fabs(ev) < SIGN_MIN) {  /* near a half turn: ask the rotation decided so far */
        ev = provisional_q(st, q) ? motion_vote(a, b, q) : 0.0;
        if (fabs(ev) < SIGN_PROV)
            return hold(st, 1, a, b) ? MDQ_OK : MDQ_E_SIGN_AMBIGUOUS;
    }
    if (ev < 0.0) neg8(b, b);
    accumulate_motion(st, a, b);
    retry_pending(st);
    return MDQ_OK;
}

mdq_status mdq_he_normal(const mdq_he_state *st, double NtN[64], int64_t *n_blocks)
{
    if (!st || !NtN) return MDQ_E_NULL;
    double n = (double)st->main.n;
    for (int i = 0; i < 64; i++) NtN[i] = n * st->main.scatter[i] + st->motion_ntn[i];
    if (n_blocks) *n_blocks = st->n_motions + st->main.n * (st->main.n - 1) / 2;
    return MDQ_OK;
}

mdq_status mdq_he_options_default(mdq_he_options *opt)
{
    if (!opt) return MDQ_E_NULL;
    opt->max_iterations = 0;
    opt->tolerance = 1e-12;
    return MDQ_OK;
}

/* ----------------------------------------------------------------- solve -- */

/* Blocks of the normal matrix: K11 = T11'T11, K22 = T21'T21, C = T21'T11. */
typedef struct {
    double k11[16], k22[16], c[16];
} blocks;

static void split(const double n[64], blocks *b)
{
    for (int r = 0; r < 4; r++)
        for (int k = 0; k < 4; k++) {
            b->k11[4 * r + k] = n[8 * (r + 4) + k + 4];
            b->k22[4 * r + k] = n[8 * r + k] - b->k11[4 * r + k];
            b->c[4 * r + k] = n[8 * r + k + 4];
        }
}

static double quad4(const double *m, const double *x, const double *y) /* x' m y */
{
    double s = 0.0;
    for (int r = 0; r < 4; r++)
        for (int k = 0; k < 4; k++) s += x[r] * m[4 * r + k] * y[k];
    return s;
}

/* The two row families at x = (q, q'): |T11 q|^2 and |T21 q + T11 q'|^2. */
static void row_norms(const blocks *b, const double x[8], double *real, double *dual)
{
    *real = quad4(b->k11, x, x);
    *dual = quad4(b->k22, x, x) + 2.0 * quad4(b->c, x, x + 4) + quad4(b->k11, x + 4, x + 4);
    if (*real < 0.0) *real = 0.0;
    if (*dual < 0.0) *dual = 0.0;
}

/* Steps 1, 2: q = smallest eigenvector of K11; q' from eq. (12) with q.q' = 0:
   q' = - sum_{k>=1} v_k (v_k' C^T q) / l_k. Also returns the ascending eigenvalues. */
static mdq_status two_stage(const blocks *b, double x[8], double l[4])
{
    double v[16], g[4];
    mdq_status s = mdq_eig_sym(b->k11, 4, l, v);
    if (s != MDQ_OK) return s;
    for (int i = 0; i < 4; i++) x[i] = v[4 * i];
    for (int i = 0; i < 4; i++) {          /* g = C^T q = T11' T21 q */
        g[i] = 0.0;
        for (int j = 0; j < 4; j++) g[i] += b->c[4 * j + i] * x[j];
    }
    for (int i = 0; i < 4; i++) x[4 + i] = 0.0;
    for (int k = 1; k < 4; k++) {
        if (!(l[k] > 0.0)) return MDQ_E_DEGENERATE;
        double p = 0.0;
        for (int j = 0; j < 4; j++) p += v[4 * j + k] * g[j];
        for (int i = 0; i < 4; i++) x[4 + i] -= v[4 * i + k] * p / l[k];
    }
    return MDQ_OK;
}

/* One Gauss-Newton step of Algorithm 1 on f(x) = |T11 q|^2 + w2 |T21 q + T11 q'|^2 with
   x <- x * d(delta), d = (exp(omega/2), 1/2 nu exp(omega/2)); first order x + J delta,
   J = H+8(x) E with E mapping (omega, nu) to (0, omega/2, 0, nu/2). */
static mdq_status gn_step(const blocks *b, double w2, const double x[8], double out[8])
{
    double nw[64], h[64], jm[48], nj[48], hh[36], g[6], ev[6], ew[36], dlt[6];
    for (int r = 0; r < 4; r++)
        for (int k = 0; k < 4; k++) {
            nw[8 * r + k] = b->k11[4 * r + k] + w2 * b->k22[4 * r + k];
            nw[8 * r + k + 4] = w2 * b->c[4 * r + k];
            nw[8 * (r + 4) + k] = w2 * b->c[4 * k + r];
            nw[8 * (r + 4) + k + 4] = w2 * b->k11[4 * r + k];
        }
    mdq_dq_hamiplus8(x, h);
    static const int cols[6] = {1, 2, 3, 5, 6, 7};
    for (int r = 0; r < 8; r++)
        for (int k = 0; k < 6; k++) jm[6 * r + k] = 0.5 * h[8 * r + cols[k]];
    for (int r = 0; r < 8; r++)         /* nj = Nw J */
        for (int k = 0; k < 6; k++) {
            double s = 0.0;
            for (int j = 0; j < 8; j++) s += nw[8 * r + j] * jm[6 * j + k];
            nj[6 * r + k] = s;
        }
    for (int r = 0; r < 6; r++) {       /* hh = J' Nw J, g = J' Nw x */
        double s = 0.0;
        for (int j = 0; j < 8; j++) s += nj[6 * j + r] * x[j];
        g[r] = s;
        for (int k = 0; k < 6; k++) {
            double t = 0.0;
            for (int j = 0; j < 8; j++) t += jm[6 * j + r] * nj[6 * j + k];
            hh[6 * r + k] = t;
        }
    }
    mdq_status s = mdq_eig_sym(hh, 6, ev, ew);
    if (s != MDQ_OK) return s;
    for (int i = 0; i < 6; i++) dlt[i] = 0.0;
    for (int k = 0; k < 6; k++) {       /* delta = -H^+ g (pseudo-inverse) */
        if (!(ev[k] > 1e-14 * ev[5])) continue;
        double p = 0.0;
        for (int j = 0; j < 6; j++) p += ew[6 * j + k] * g[j];
        for (int i = 0; i < 6; i++) dlt[i] -= ew[6 * i + k] * p / ev[k];
    }
    double dq[4], d[8], ang = sqrt(dlt[0] * dlt[0] + dlt[1] * dlt[1] + dlt[2] * dlt[2]);
    if (ang > 0.0) {
        if ((s = mdq_q_from_axis_angle(dlt, ang, dq)) != MDQ_OK) return s;
    } else {
        dq[0] = 1.0; dq[1] = dq[2] = dq[3] = 0.0;
    }
    if ((s = mdq_dq_from_qt(dq, dlt + 3, d)) != MDQ_OK) return s;
    double y[8];
    mdq_dq_mul(x, d, y);
    return mdq_dq_normalize(y, out);
}

/* l0 / l3 of the decided T11'T11: 0 for a sign-consistent exact system. */
static double fit(const mdq_he_state *st)
{
    double n[64], k11[16], l[4], v[16];
    mdq_he_normal(st, n, NULL);
    for (int r = 0; r < 4; r++)
        for (int k = 0; k < 4; k++) k11[4 * r + k] = n[8 * (r + 4) + k + 4];
    if (mdq_eig_sym(k11, 4, l, v) != MDQ_OK || !(l[3] > 0.0)) return HUGE_VAL;
    return l[0] / l[3];
}

/* Decide every remaining sign by fit: the side group, then each pending input. */
static void resolve_all(mdq_he_state *st)
{
    mdq_he_state plus, minus;
    if (st->side.n > 0) {
        plus = minus = *st;
        merge(&plus.main, st->side.n, st->side.mean, st->side.scatter, 1.0);
        merge(&minus.main, st->side.n, st->side.mean, st->side.scatter, -1.0);
        *st = fit(&minus) < fit(&plus) ? minus : plus;
        memset(&st->side, 0, sizeof st->side);
    }
    int held = st->n_pending;
    st->n_pending = 0;
    for (int k = 0; k < held; k++) {
        double *a = st->pending[k].a, *b = st->pending[k].b, nb[8], m[32];
        plus = minus = *st;
        if (st->pending[k].is_motion) {
            neg8(b, nb);
            accumulate_motion(&plus, a, b);
            accumulate_motion(&minus, a, nb);
        } else {
            sample_m(st->setup, a, b, m);
            add_to(&plus.main, m, 1.0);
            add_to(&minus.main, m, -1.0);
        }
        *st = fit(&minus) < fit(&plus) ? minus : plus;
    }
}

static mdq_status solve_core(const mdq_he_state *st, const mdq_he_options *opt,
                             mdq_he_result *res)
{
    double n[64], x[8], l[4];
    int64_t nb;
    blocks b;
    mdq_he_normal(st, n, &nb);
    if (st->n_motions + (st->main.n > 0 ? st->main.n - 1 : 0) < 2) return MDQ_E_TOO_FEW;
    for (int i = 0; i < 64; i++)
        if (!isfinite(n[i])) return MDQ_E_NONFINITE;
    split(n, &b);
    mdq_status s = two_stage(&b, x, l);
    if (s != MDQ_OK) return s;
    for (int i = 0; i < 4; i++) res->eigenvalues[i] = l[i] / (double)nb;
    double l0 = l[0] > 0.0 ? l[0] : 0.0;
    if (!(l[3] > 0.0) || l[1] <= DEGEN_REL * l[3] || l[1] <= DEGEN_GAP * l0)
        return MDQ_E_DEGENERATE;
    res->condition = sqrt(l[3] / l[1]);

    /* Algorithm 1: iterate while the weighted residual keeps improving. */
    double re, du;
    row_norms(&b, x, &re, &du);
    double w2 = re / (du > 0.0 ? du : 1.0);
    double tsq = 4.0 * (x[4] * x[4] + x[5] * x[5] + x[6] * x[6] + x[7] * x[7]);
    double wmax = 1e6 / (1.0 + tsq), wmin = 1e-6 / (1.0 + tsq);
    w2 = w2 < wmin ? wmin : (w2 > wmax ? wmax : w2);
    double f = re + w2 * du;
    int it = 0;
    while (it < opt->max_iterations && f > 0.0) {
        double y[8], r2, d2;
        if (gn_step(&b, w2, x, y) != MDQ_OK) break;
        row_norms(&b, y, &r2, &d2);
        double fy = r2 + w2 * d2;
        if (!(fy < f)) break;
        it++;
        memcpy(x, y, sizeof x);
        double gain = (f - fy) / f;
        f = fy;
        if (gain < opt->tolerance) break;
    }
    res->iterations = it;
    row_norms(&b, x, &re, &du);
    double nbd = (double)nb;
    res->residual = sqrt((re + du) / nbd);
    res->residual_rotation = 2.0 * sqrt(re / nbd);
    res->residual_translation = 2.0 * sqrt(du / nbd);
    res->n_blocks = nb;
    return mdq_dq_canonical(x, res->dq);
}

mdq_status mdq_he_solve(const mdq_he_state *st, const mdq_he_options *opt,
                        mdq_he_result *res)
{
    mdq_he_options def;
    if (!st || !res) return MDQ_E_NULL;
    if (!opt) {
        mdq_he_options_default(&def);
        opt = &def;
    }
    if (opt->max_iterations < 0 || !(opt->tolerance >= 0.0)) return MDQ_E_RANGE;
    memset(res, 0, sizeof *res);
    int undecided = (int)st->side.n + st->n_pending;
    mdq_he_state full;
    if (undecided > 0) {      /* decide the remaining signs on a copy: st stays const */
        full = *st;
        resolve_all(&full);
        st = &full;
    }
    mdq_status s = solve_core(st, opt, res);
    res->n_samples = st->main.n;
    res->n_motions = st->n_motions;
    res->n_pending = undecided;
    return s;
}

/* ------------------------------------------------------------- dual arm -- */

/* Eq. (1): q_ca1_ca2 = conj(q_robot_ca1) * q_robot_ca2. */
mdq_status mdq_he_cam_to_cam(const double q_robot_ca1[8], const double q_robot_ca2[8],
                             double q_ca1_ca2[8])
{
    return mdq_he_cam_to_flange(q_robot_ca1, q_robot_ca2, q_ca1_ca2);
}

/* Eqs. (15), (16): q_e_ca = conj(q_robot_e) * q_robot_ca. */
mdq_status mdq_he_cam_to_flange(const double q_robot_e[8], const double q_robot_ca[8],
                                double q_e_ca[8])
{
    double a[8], b[8], inv[8], y[8];
    mdq_status s;
    if (!q_robot_e || !q_robot_ca || !q_e_ca) return MDQ_E_NULL;
    if ((s = clean(q_robot_e, a)) != MDQ_OK || (s = clean(q_robot_ca, b)) != MDQ_OK) return s;
    mdq_dq_conj(a, inv);
    mdq_dq_mul(inv, b, y);
    return mdq_dq_canonical(y, q_e_ca);
}
