/* handeye.c - the paper's MDQ solve over an O(1) accumulator (contract: mdq.h). */
#include "mdq_internal.h"

/* Evidence below which a sign is not trusted from scalar parts alone: sum of cos^2 of half
   the relative angles; 0.1 = one pair within ~143 degrees, safe under degrees of noise. */
#define SIGN_MIN 0.1
/* |(M q).y| (samples) or |(A q).(q B)| (motions) above which the provisional rotation
   decides a sign; exact data gives 1, the wrong sign -1. */
#define SIGN_PROV 0.5
/* Degeneracy: l1 <= DEGEN_REL * l3, or l1 <= DEGEN_GAP * l0 (see mdq_he_solve). */
#define DEGEN_REL 1e-12
#define DEGEN_GAP 4.0
/* The provisional rotation votes only when l1 >= PROV_GAP * l0 (its error is then about
   sqrt(l0 / l1) <~ 0.1 rad, far from flipping a vote of +-1 below SIGN_PROV; with the
   solve's DEGEN_GAP, small noisy motions voted half turns wrongly). */
#define PROV_GAP 100.0
/* Rotation scatter (rad^2) below which the robot counts as not rotating at all. */
#define NO_ROTATION (MDQ_EPS * MDQ_EPS)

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
            c[4 * r + k] = v;   /* two statements: for r == k one would write the same */
            c[4 * k + r] = v;   /* element twice unsequenced (undefined; GCC -O1 drops it) */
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

/* clean_dq out of line: the callers' frames (mdq_he_add_sample's) stay within their stack
   budgets. */
MDQ_NOINLINE static mdq_status clean(const double in[8], double out[8])
{
    return clean_dq(in, out);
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
    if (!finite_n(A, 8) || !finite_n(B, 8)) return MDQ_E_NONFINITE;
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
    st->motion.far_dot = st->motion.min_dot = st->motion.min_w = 1.0;
    return MDQ_OK;
}

/* Motion statistics of an accepted sample: its robot rotation relative to the first one,
   r = ref* e (sign-invariant terms only; small spreads keep their precision). */
static void stats_sample(mdq_he_motion_stats *o, const double e[8], const double c[8])
{
    double r[4], *qq = o->qq;
    if (o->n_samples == 0) memcpy(o->ref, e, sizeof o->ref);
    const double *f = o->ref;
    r[0] = f[0] * e[0] + f[1] * e[1] + f[2] * e[2] + f[3] * e[3];
    r[1] = f[0] * e[1] - f[1] * e[0] - f[2] * e[3] + f[3] * e[2];
    r[2] = f[0] * e[2] + f[1] * e[3] - f[2] * e[0] - f[3] * e[1];
    r[3] = f[0] * e[3] - f[1] * e[2] + f[2] * e[1] - f[3] * e[0];
    qq[0] += r[0] * r[0];     /* upper half of sum r r^T */
    qq[1] += r[0] * r[1];
    qq[2] += r[0] * r[2];
    qq[3] += r[0] * r[3];
    qq[5] += r[1] * r[1];
    qq[6] += r[1] * r[2];
    qq[7] += r[1] * r[3];
    qq[10] += r[2] * r[2];
    qq[11] += r[2] * r[3];
    qq[15] += r[3] * r[3];
    if (o->n_samples == 0) {
        memcpy(o->far, r, sizeof o->far);
    } else {                  /* |r.(1,0,0,0)| = |e.ref|, |r.far| = |e.(ref far)| */
        double d0 = fabs(r[0]), d1 = fabs(dot4(r, o->far)), d = d0 < d1 ? d0 : d1;
        if (d < o->min_dot) o->min_dot = d;
        if (d0 < o->far_dot) {
            o->far_dot = d0;
            memcpy(o->far, r, sizeof o->far);
        }
    }
    o->n_samples++;
    o->t2 += 4.0 * (dot4(e + 4, e + 4) + dot4(c + 4, c + 4));   /* |t|^2 = 4 |D|^2 */
}

/* Motion statistics of an accepted motion: the robot motion a's rotation. */
static void stats_motion(mdq_he_motion_stats *o, const double a[8], const double b[8])
{
    for (int r = 0; r < 3; r++)
        for (int k = 0; k < 3; k++) o->vv[3 * r + k] += a[1 + r] * a[1 + k];
    if (fabs(a[0]) < o->min_w) o->min_w = fabs(a[0]);
    o->n_motions++;
    o->t2 += 4.0 * (dot4(a + 4, a + 4) + dot4(b + 4, b + 4));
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
    if (!(l[3] > 0.0) || l[1] <= DEGEN_REL * l[3] || l[1] <= PROV_GAP * l0) return 0;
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
    if (!place(st, m)) {
        if (!hold(st, 0, e, c)) return MDQ_E_SIGN_AMBIGUOUS;
        stats_sample(&st->motion, e, c);
        return MDQ_OK;
    }
    stats_sample(&st->motion, e, c);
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
        if (fabs(ev) < SIGN_PROV) {
            if (!hold(st, 1, a, b)) return MDQ_E_SIGN_AMBIGUOUS;
            stats_motion(&st->motion, a, b);
            return MDQ_OK;
        }
    }
    if (ev < 0.0) neg8(b, b);
    accumulate_motion(st, a, b);
    stats_motion(&st->motion, a, b);
    retry_pending(st);
    return MDQ_OK;
}

mdq_status mdq_he_get_counts(const mdq_he_state *st, mdq_he_counts *dest)
{
    if (!st || !dest) return MDQ_E_NULL;
    dest->setup = st->setup;
    dest->n_samples = st->main.n;
    dest->n_side = st->side.n;
    dest->n_motions = st->n_motions;
    dest->n_pending = st->n_pending;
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

/* 0.5 * columns 1..3 of H+(a) (dq.c's hplus layout) into out[ld * r + k], r, k < 4, 3. */
static void half_cols123(const double a[4], double *out, int ld)
{
    const double c[12] = {-a[1], -a[2], -a[3], a[0], -a[3], a[2],
                          a[3], a[0], -a[1], -a[2], a[1], a[0]};
    for (int r = 0; r < 4; r++)
        for (int k = 0; k < 3; k++) out[ld * r + k] = 0.5 * c[3 * r + k];
}

/* One Gauss-Newton step of Algorithm 1 on f(x) = |T11 q|^2 + w2 |T21 q + T11 q'|^2 with
   x <- x * d(delta), d = (exp(omega/2), 1/2 nu exp(omega/2)); first order x + J delta,
   J = H+8(x) E with E mapping (omega, nu) to (0, omega/2, 0, nu/2). Stack (issue 15): the
   weighted normal matrix Nw and Nw J are formed one row at a time (same sums, same order).
   Out of line: its arrays are off the stack during the two-stage solve. */
MDQ_NOINLINE static mdq_status gn_step(const blocks *b, double w2, const double x[8],
                                       double out[8])
{
    double jm[48], nw[8], nj[6], hh[36], g[6], ev[6], *ew = jm, dlt[6];   /* ew reuses jm */
    for (int i = 0; i < 48; i++) jm[i] = 0.0;      /* J = 0.5 cols {1,2,3,5,6,7} of H+8(x) */
    half_cols123(x, jm, 6);
    half_cols123(x + 4, jm + 24, 6);
    half_cols123(x, jm + 27, 6);
    for (int i = 0; i < 36; i++) hh[i] = 0.0;
    for (int i = 0; i < 6; i++) g[i] = 0.0;
    for (int j = 0; j < 8; j++) {
        int r4 = j & 3;
        for (int k = 0; k < 4; k++) {   /* row j of Nw = [[K11 + w2 K22, w2 C], [w2 C', w2 K11]] */
            if (j < 4) {
                nw[k] = b->k11[4 * r4 + k] + w2 * b->k22[4 * r4 + k];
                nw[k + 4] = w2 * b->c[4 * r4 + k];
            } else {
                nw[k] = w2 * b->c[4 * k + r4];
                nw[k + 4] = w2 * b->k11[4 * r4 + k];
            }
        }
        for (int k = 0; k < 6; k++) {   /* row j of Nw J */
            double t = 0.0;
            for (int i = 0; i < 8; i++) t += nw[i] * jm[6 * i + k];
            nj[k] = t;
        }
        for (int r = 0; r < 6; r++) {   /* hh = J' Nw J, g = J' Nw x, summed over j in order */
            g[r] += nj[r] * x[j];
            for (int k = 0; k < 6; k++) hh[6 * r + k] += jm[6 * j + r] * nj[k];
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

/* ------------------------------------------------ solve-time sign choice -- */

/* The undecided inputs are "items": item 0 the side group when it is non-empty, then each
   pending input in order. Bit k of a mask flips item k (side: -mean; sample: -M; motion:
   -B). The normal matrix of a choice is built from sums, without copying the state: with
   the shift c = Mbar_main and nu_g = the signed mean of group g (main, side, each pending
   sample), the all-pairs scatter is
       sum_g W_g + sum_g n_g D(nu_g - c) - n D(nubar - c),   D(d) = ntn of [[d0, 0], [d1, d0]],
   times n (Chan's merge, the same matrix the accumulator would hold after merging). */
static int item_bit(const mdq_he_state *st, unsigned mask, int k) /* pending k flipped? */
{
    return (int)((mask >> (k + (st->side.n > 0 ? 1 : 0))) & 1u);
}

MDQ_NOINLINE static int64_t choice_normal(const mdq_he_state *st, unsigned mask, double N[64])
{
    const mdq_he_group *mg = &st->main, *sg = &st->side;
    double ss = sg->n > 0 && (mask & 1u) ? -1.0 : 1.0;
    double sum[32] = {0}, d[32], w[64];
    int64_t ns = mg->n + sg->n, nm = st->n_motions;
    memcpy(N, st->motion_ntn, sizeof w);
    for (int i = 0; i < 64; i++) w[i] = mg->scatter[i] + sg->scatter[i];
    if (sg->n > 0) {
        for (int i = 0; i < 32; i++) d[i] = ss * sg->mean[i] - mg->mean[i];
        add_ntn(w, d, d + 16, (double)sg->n);
        for (int i = 0; i < 32; i++) sum[i] += (double)sg->n * d[i];
    }
    for (int k = 0; k < st->n_pending; k++) {
        const double *a = st->pending[k].a, *b = st->pending[k].b;
        double sgn = item_bit(st, mask, k) ? -1.0 : 1.0, m[32], q11[16], q21[16], nb8[8];
        if (st->pending[k].is_motion) {
            for (int i = 0; i < 8; i++) nb8[i] = sgn * b[i];
            motion_blocks(a, nb8, q11, q21);
            add_ntn(N, q11, q21, 1.0);
            nm++;
        } else {
            sample_m(st->setup, a, b, m);
            for (int i = 0; i < 32; i++) d[i] = sgn * m[i] - mg->mean[i];
            add_ntn(w, d, d + 16, 1.0);
            for (int i = 0; i < 32; i++) sum[i] += d[i];
            ns++;
        }
    }
    if (ns > 0) {
        for (int i = 0; i < 32; i++) d[i] = sum[i] / (double)ns;
        add_ntn(w, d, d + 16, -(double)ns);
        for (int i = 0; i < 64; i++) N[i] += (double)ns * w[i];
    }
    return nm + ns * (ns - 1) / 2;
}

/* Misfit of a choice: the two-stage solution's rotation rows plus its translation rows over
   L2 (a sign-independent squared length: the mean |t|^2 of the input poses), per block. */
static double misfit(const double N[64], int64_t nb, double L2)
{
    blocks b;
    double x[8], l[4], re, du;
    split(N, &b);
    if (nb < 1 || two_stage(&b, x, l) != MDQ_OK) return HUGE_VAL;
    row_norms(&b, x, &re, &du);
    double f = (re + du / L2) / (double)nb;
    return isfinite(f) ? f : HUGE_VAL;
}

#define RATIO_CAP 1e12   /* sign_fit_ratio is reported up to this */

/* Every combination of the undecided signs, scored by misfit: the best and the runner-up
   masks and runner-up / best. */
MDQ_NOINLINE static void choose_signs(const mdq_he_state *st, unsigned *best,
                                      unsigned *second, double *ratio)
{
    const mdq_he_motion_stats *o = &st->motion;
    int items = st->n_pending + (st->side.n > 0 ? 1 : 0);
    double n_poses = 2.0 * (double)(o->n_samples + o->n_motions);
    double L2 = n_poses > 0.0 ? o->t2 / n_poses : 0.0;
    if (!(L2 > 0.0) || !isfinite(L2)) L2 = 1.0;
    double N[64];
    double f1 = misfit(N, choice_normal(st, 0u, N), L2);
    double f2 = misfit(N, choice_normal(st, 1u, N), L2);
    *best = 0u;
    *second = 1u;
    if (f2 < f1) {
        double t = f1; f1 = f2; f2 = t;
        *best = 1u;
        *second = 0u;
    }
    for (unsigned mask = 2u; mask < (1u << items); mask++) {
        double f = misfit(N, choice_normal(st, mask, N), L2);
        if (f < f1) {
            f2 = f1;
            *second = *best;
            f1 = f;
            *best = mask;
        } else if (f < f2) {
            f2 = f;
            *second = mask;
        }
    }
    if (!(f1 < HUGE_VAL))
        *ratio = 1.0;
    else if (!(f1 > 0.0))
        *ratio = f2 > 0.0 ? RATIO_CAP : 1.0;
    else
        *ratio = fmin(f2 / f1, RATIO_CAP);
}

/* ------------------------------------------------------ observability -- */

/* Eigenvalues of a symmetric 3x3, ascending (closed form, trigonometric). */
static void eig3_values(const double A[9], double e[3])
{
    double p1 = A[1] * A[1] + A[2] * A[2] + A[5] * A[5];
    double q = (A[0] + A[4] + A[8]) / 3.0;
    double a = A[0] - q, b = A[4] - q, c = A[8] - q;
    double p = sqrt((a * a + b * b + c * c + 2.0 * p1) / 6.0);
    if (!(p > 0.0)) {
        e[0] = e[1] = e[2] = q;
        return;
    }
    double r = (a * (b * c - A[5] * A[5]) - A[1] * (A[1] * c - A[5] * A[2]) +
                A[2] * (A[1] * A[5] - b * A[2])) / (2.0 * p * p * p);
    double phi = acos(r < -1.0 ? -1.0 : (r > 1.0 ? 1.0 : r)) / 3.0;
    e[2] = q + 2.0 * p * cos(phi);
    e[0] = q + 2.0 * p * cos(phi + 2.0943951023931957);   /* + 2 pi / 3 */
    e[1] = 3.0 * q - e[0] - e[2];
    if (e[1] < e[0]) { double t = e[0]; e[0] = e[1]; e[1] = t; }
    if (e[2] < e[1]) { double t = e[1]; e[1] = e[2]; e[2] = t; }
    if (e[1] < 0.01 * e[2]) {
        /* acos near +-1 leaves the two small ones only ~sqrt(eps) p accurate (both 0 for
           rotations about one axis); with the isolated e2 accurate, take them from
           e0 + e1 = trace - e2 and e0 e1 = det / e2 (clamped >= 0): e1 <= trace - e2. */
        double sum = 3.0 * q - e[2];
        double det = A[0] * (A[4] * A[8] - A[5] * A[5]) - A[1] * (A[1] * A[8] - A[5] * A[2]) +
                     A[2] * (A[1] * A[5] - A[4] * A[2]);
        double prod = det > 0.0 ? det / e[2] : 0.0, disc = 0.25 * sum * sum - prod;
        e[1] = 0.5 * sum + (disc > 0.0 ? sqrt(disc) : 0.0);
        e[0] = sum - e[1];
    }
}

/* The refinement's motion checks from the O(1) statistics (mdq.h, mdq_he_result). S is the
   3x3 robot-frame rotation scatter: for samples 4 P^T (sum r r^T) P, the columns of P the
   robot-frame tangent directions at the chordal mean (in the first sample's frame, where
   r lives); for motions 2 sum v v^T; over the number of inputs. */
MDQ_NOINLINE static void observe(const mdq_he_state *st, mdq_he_result *res, double S[9])
{
    const mdq_he_motion_stats *o = &st->motion;
    double e[3], mx = 0.0;
    int64_t cnt = o->n_samples + o->n_motions;
    memset(S, 0, 9 * sizeof *S);
    if (o->n_samples > 0) {
        double Q[16], rm[4], P[12], QP[12], u[9];
        for (int r = 0; r < 4; r++)         /* qq holds the upper triangle */
            for (int k = 0; k < 4; k++)
                Q[4 * r + k] = r <= k ? o->qq[4 * r + k] : o->qq[4 * k + r];
        /* chordal mean rm: two power steps from the first sample (r = 1), staying in the
           span of the samples */
        for (int r = 0; r < 4; r++)
            rm[r] = Q[4 * r] * Q[0] + Q[4 * r + 1] * Q[4] + Q[4 * r + 2] * Q[8] +
                    Q[4 * r + 3] * Q[12];
        double nn = 1.0 / sqrt(dot4(rm, rm));
        for (int r = 0; r < 4; r++) rm[r] *= nn;
        /* robot axis e_k in the first sample's frame: u_k = R_ref^T e_k = row k of R_ref */
        q_to_R(o->ref, u);
        for (int k = 0; k < 3; k++) {          /* column k of P: u_k * rm (u_k pure) */
            const double *v = u + 3 * k;
            P[k] = -v[0] * rm[1] - v[1] * rm[2] - v[2] * rm[3];
            P[3 + k] = v[0] * rm[0] + v[1] * rm[3] - v[2] * rm[2];
            P[6 + k] = -v[0] * rm[3] + v[1] * rm[0] + v[2] * rm[1];
            P[9 + k] = v[0] * rm[2] - v[1] * rm[1] + v[2] * rm[0];
        }
        for (int r = 0; r < 4; r++)
            for (int k = 0; k < 3; k++)
                QP[3 * r + k] = Q[4 * r] * P[k] + Q[4 * r + 1] * P[3 + k] +
                                Q[4 * r + 2] * P[6 + k] + Q[4 * r + 3] * P[9 + k];
        for (int r = 0; r < 3; r++)
            for (int k = r; k < 3; k++) {
                S[3 * r + k] = 4.0 * (P[r] * QP[k] + P[3 + r] * QP[3 + k] +
                                      P[6 + r] * QP[6 + k] + P[9 + r] * QP[9 + k]);
                S[3 * k + r] = S[3 * r + k];   /* separate: r == k is one element */
            }
        mx = 2.0 * acos(o->min_dot < 1.0 ? o->min_dot : 1.0);
    }
    if (o->n_motions > 0) {
        for (int i = 0; i < 9; i++) S[i] += 2.0 * o->vv[i];
        double m = 2.0 * acos(o->min_w < 1.0 ? o->min_w : 1.0);
        if (m > mx) mx = m;
    }
    double inv_cnt = cnt > 0 ? 1.0 / (double)cnt : 1.0;
    for (int i = 0; i < 9; i++) S[i] *= inv_cnt;
    eig3_values(S, e);
    for (int k = 0; k < 3; k++) res->rotation_spread_rad[k] = e[k] > 0.0 ? sqrt(e[k]) : 0.0;
    res->max_relative_rotation_rad = mx;
    mdq_observability_classify(e, mx, NO_ROTATION, &res->observability, &res->message);
}

mdq_status mdq_observability_classify(const double s[3], double max_rel, double no_rotation,
                                      mdq_refine_observability *obs, const char **message)
{
    if (!s || !obs || !message) return MDQ_E_NULL;
    *obs = MDQ_REFINE_OBSERVABLE;
    *message = "observable";
    if (!(s[2] > no_rotation) || s[1] <= DEGEN_REL * s[2]) {
        *obs = MDQ_REFINE_DEGENERATE;
        *message = s[2] > no_rotation
            ? "degenerate: every rotation is about one axis; rotate about suggested_axis"
            : "degenerate: the robot never rotates; rotate about two different axes";
    } else if (max_rel < MDQ_REFINE_WEAK_ANGLE) {
        *obs = MDQ_REFINE_WEAK;
        *message = "weak: every relative rotation is under 10 degrees; rotate further, "
                   "e.g. about suggested_axis";
    } else if (sqrt(s[1] > 0.0 ? s[1] : 0.0) < MDQ_REFINE_WEAK_SPREAD) {
        *obs = MDQ_REFINE_WEAK;
        *message = "weak: rotation axes are nearly parallel; rotate about suggested_axis";
    }
    return MDQ_OK;
}

/* suggested_axis = the least-excited direction of S (only computed when needed). */
MDQ_NOINLINE static void suggest(const double S[9], mdq_he_result *res)
{
    double e[3], U[9];
    if (mdq_eig_sym(S, 3, e, U) != MDQ_OK) return;
    for (int k = 0; k < 3; k++) res->suggested_axis[k] = U[3 * k];
}

/* ----------------------------------------------------------------- solve -- */

/* What one solve on a normal matrix gives (copied into mdq_he_result by fit_to_result). */
typedef struct {
    double dq[8], residual, residual_rotation, residual_translation, condition;
    double eigenvalues[4];
    int iterations;
    int64_t n_blocks;
} fit_out;

static void fit_to_result(const fit_out *f, mdq_he_result *res)
{
    memcpy(res->dq, f->dq, sizeof f->dq);
    res->residual = f->residual;
    res->residual_rotation = f->residual_rotation;
    res->residual_rotation_rad = f->residual_rotation;   /* residual_rotation: deprecated */
    res->residual_translation = f->residual_translation;
    res->condition = f->condition;
    memcpy(res->eigenvalues, f->eigenvalues, sizeof f->eigenvalues);
    res->iterations = f->iterations;
    res->n_blocks = f->n_blocks;
}

/* The normal matrix of the decided data (all = 1) or of the sign choice mask (all = 0),
   checked finite, as blocks, and its number of blocks. Out of line: N is off the stack
   during the solve. */
MDQ_NOINLINE static mdq_status normal_blocks(const mdq_he_state *st, int all, unsigned mask,
                                             blocks *b, int64_t *nb)
{
    double n[64];
    if (all)
        mdq_he_normal(st, n, nb);
    else
        *nb = choice_normal(st, mask, n);
    for (int i = 0; i < 64; i++)
        if (!isfinite(n[i])) return MDQ_E_NONFINITE;
    split(n, b);
    return MDQ_OK;
}

/* The solve on one normal matrix (as blocks) over nb blocks (fills f; on an error the
   fields already computed stay as they are, the rest zero). */
static mdq_status solve_normal(const blocks *b, int64_t nb, const mdq_he_options *opt,
                               fit_out *out)
{
    double x[8], l[4];
    memset(out, 0, sizeof *out);
    mdq_status s = two_stage(b, x, l);
    if (s != MDQ_OK) return s;
    for (int i = 0; i < 4; i++) out->eigenvalues[i] = l[i] / (double)nb;
    double l0 = l[0] > 0.0 ? l[0] : 0.0;
    if (!(l[3] > 0.0) || l[1] <= DEGEN_REL * l[3] || l[1] <= DEGEN_GAP * l0)
        return MDQ_E_DEGENERATE;
    out->condition = sqrt(l[3] / l[1]);

    /* Algorithm 1: iterate while the weighted residual keeps improving. */
    double re, du;
    row_norms(b, x, &re, &du);
    double w2 = re / (du > 0.0 ? du : 1.0);
    double tsq = 4.0 * (x[4] * x[4] + x[5] * x[5] + x[6] * x[6] + x[7] * x[7]);
    double wmax = 1e6 / (1.0 + tsq), wmin = 1e-6 / (1.0 + tsq);
    w2 = w2 < wmin ? wmin : (w2 > wmax ? wmax : w2);
    double f = re + w2 * du;
    int it = 0;
    while (it < opt->max_iterations && f > 0.0) {
        double y[8], r2, d2;
        if (gn_step(b, w2, x, y) != MDQ_OK) break;
        row_norms(b, y, &r2, &d2);
        double fy = r2 + w2 * d2;
        if (!(fy < f)) break;
        it++;
        memcpy(x, y, sizeof x);
        double gain = (f - fy) / f;
        f = fy;
        if (gain < opt->tolerance) break;
    }
    out->iterations = it;
    row_norms(b, x, &re, &du);
    double nbd = (double)nb;
    out->residual = sqrt((re + du) / nbd);
    out->residual_rotation = 2.0 * sqrt(re / nbd);
    out->residual_translation = 2.0 * sqrt(du / nbd);
    out->n_blocks = nb;
    return mdq_dq_canonical(x, out->dq);
}

/* Solve the decided data (all = 1) or the sign choice mask into res's fit fields. */
MDQ_NOINLINE static mdq_status solve_choice(const mdq_he_state *st, int all, unsigned mask,
                                            const mdq_he_options *opt, mdq_he_result *res)
{
    blocks b;
    fit_out f;
    int64_t nb;
    mdq_status s = normal_blocks(st, all, mask, &b, &nb);
    if (s != MDQ_OK) return s;
    s = solve_normal(&b, nb, opt, &f);
    fit_to_result(&f, res);
    return s;
}

/* The runner-up choice's X into dq (left zero when even its two-stage estimate fails;
   when only the gap test fails, its unchecked estimate). */
MDQ_NOINLINE static void alternative(const mdq_he_state *st, unsigned mask,
                                     const mdq_he_options *opt, double dq[8])
{
    blocks b;
    fit_out f;
    int64_t nb;
    double l[4];
    if (normal_blocks(st, 0, mask, &b, &nb) != MDQ_OK) return;
    if (solve_normal(&b, nb, opt, &f) == MDQ_OK)
        memcpy(dq, f.dq, sizeof f.dq);
    else if (two_stage(&b, f.dq, l) == MDQ_OK)
        mdq_dq_canonical(f.dq, dq);
}

mdq_status mdq_he_solve(const mdq_he_state *st, const mdq_he_options *opt,
                        mdq_he_result *res)
{
    mdq_he_options def;
    double S[9];
    if (!st || !res) return MDQ_E_NULL;
    if (!opt) {
        mdq_he_options_default(&def);
        opt = &def;
    }
    if (opt->max_iterations < 0 || !(opt->tolerance >= 0.0)) return MDQ_E_RANGE;
    memset(res, 0, sizeof *res);
    int undecided = (int)st->side.n + st->n_pending;
    int64_t n_abs = st->main.n + st->side.n, n_mot = st->n_motions;
    for (int k = 0; k < st->n_pending; k++) {
        if (st->pending[k].is_motion)
            n_mot++;
        else
            n_abs++;
    }
    res->n_samples = n_abs;
    res->n_motions = n_mot;
    res->n_pending = undecided;
    observe(st, res, S);
    mdq_status s = MDQ_OK;
    if (n_mot + (n_abs > 0 ? n_abs - 1 : 0) < 2) {
        s = MDQ_E_TOO_FEW;
        res->observability = MDQ_REFINE_DEGENERATE;
        res->message = "too few samples: at least 3 samples (or 2 motions) are needed";
    } else if (res->observability == MDQ_REFINE_DEGENERATE) {
        s = MDQ_E_DEGENERATE;
    } else if (undecided == 0) {
        s = solve_choice(st, 1, 0u, opt, res);
    } else {                  /* choose the remaining signs by the fit of all 8 rows */
        unsigned best, second;
        double ratio;
        choose_signs(st, &best, &second, &ratio);
        s = solve_choice(st, 0, best, opt, res);
        res->sign_fit_ratio = ratio;
        if (s == MDQ_OK && ratio < MDQ_HE_AMBIGUOUS_RATIO) {
            res->ambiguous = 1;
            alternative(st, second, opt, res->dq_alternative);
        }
    }
    if (s == MDQ_E_DEGENERATE && res->observability != MDQ_REFINE_DEGENERATE) {
        res->observability = MDQ_REFINE_DEGENERATE;   /* the solve's own gap test */
        res->message = "degenerate: rotation axes do not make X observable; rotate about "
                       "suggested_axis";
    }
    if (res->observability != MDQ_REFINE_OBSERVABLE) suggest(S, res);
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
