/* handeye.c - the O(1) accumulator of the paper's MDQ method: sample and motion matrices,
   the sign-consistent groups, the normal matrix, and the dual-arm relations (contract:
   mdq.h; the solve: handeye_solve.c). */
#include "mdq_internal.h"

/* Evidence below which a sign is not trusted from scalar parts alone: sum of cos^2 of half
   the relative angles; 0.1 = one pair within ~143 degrees, safe under degrees of noise. */
#define SIGN_MIN 0.1
/* |(M q).y| (samples) or |(A q).(q B)| (motions) above which the provisional rotation
   decides a sign; exact data gives 1, the wrong sign -1. */
#define SIGN_PROV 0.5
/* Degeneracy: l1 <= DEGEN_REL * l3 (mdq_internal.h; see mdq_he_solve). */
#define DEGEN_REL MDQ_I_HE_DEGEN_REL
/* The provisional rotation votes only when l1 >= PROV_GAP * l0 (its error is then about
   sqrt(l0 / l1) <~ 0.1 rad, far from flipping a vote of +-1 below SIGN_PROV; with the
   solve's DEGEN_GAP, small noisy motions voted half turns wrongly). */
#define PROV_GAP 100.0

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
            c[4 * r + k] = v; /* two statements: for r == k one would write the same */
            c[4 * k + r] = v; /* element twice unsequenced (undefined; GCC -O1 drops it) */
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
void mdq_i_he_add_ntn(double n[64], const double x0[16], const double x1[16], double s)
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
void mdq_i_he_sample_blocks(mdq_setup setup, const double e[8], const double c[8], double m[16],
                            double md[16])
{
    double el[8];
    if (setup == MDQ_EYE_TO_HAND) mdq_dq_conj(e, el);
    else memcpy(el, e, sizeof el);
    lr_blocks(el, c, m, md);
}

/* Q11 = H+(Pa) - H-(Pb), Q21 = H+(Da) - H-(Db) (paper eqs. 6, 7). */
void mdq_i_he_motion_blocks(const double a[8], const double b[8], double q11[16], double q21[16])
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

mdq_status mdq_he_motion_from_samples(mdq_setup setup, const double T_robot_ee_i[8],
                                      const double T_cam_target_i[8], const double T_robot_ee_j[8],
                                      const double T_cam_target_j[8], double A[8], double B[8])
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
        mdq_dq_mul(ei, inv, A); /* A = E_i E_j^-1 */
        mdq_dq_conj(cj, inv);
        mdq_dq_mul(ci, inv, B); /* B = C_i C_j^-1 */
    } else {
        mdq_dq_conj(ej, inv);
        mdq_dq_mul(inv, ei, A); /* A = E_j^-1 E_i */
        mdq_dq_conj(ci, inv);
        mdq_dq_mul(cj, inv, B); /* B = C_j C_i^-1 */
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
    for (int i = 0; i < 64; i++) Q[i] = hp[i] - hm[i]; /* Q_AB = [A+] - [B-] */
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
    mdq_i_he_sample_blocks(setup, e, c, m, md);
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
    qq[0] += r[0] * r[0]; /* upper half of sum r r^T */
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
    } else { /* |r.(1,0,0,0)| = |e.ref|, |r.far| = |e.(ref far)| */
        double d0 = fabs(r[0]), d1 = fabs(dot4(r, o->far)), d = d0 < d1 ? d0 : d1;
        if (d < o->min_dot) o->min_dot = d;
        if (d0 < o->far_dot) {
            o->far_dot = d0;
            memcpy(o->far, r, sizeof o->far);
        }
    }
    o->n_samples++;
    o->t2 += 4.0 * (dot4(e + 4, e + 4) + dot4(c + 4, c + 4)); /* |t|^2 = 4 |D|^2 */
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
static void merge(mdq_he_group *g, int64_t n2, const double m2[32], const double s2[64], double sgn)
{
    double d[32];
    double n1 = (double)g->n, n = n1 + (double)n2;
    for (int i = 0; i < 32; i++) {
        d[i] = sgn * m2[i] - g->mean[i];
        g->mean[i] += d[i] * (double)n2 / n;
    }
    if (s2)
        for (int i = 0; i < 64; i++) g->scatter[i] += s2[i];
    mdq_i_he_add_ntn(g->scatter, d, d + 16, n1 * (double)n2 / n);
    g->n += n2;
}

static void add_to(mdq_he_group *g, const double m[32], double sgn)
{
    merge(g, 1, m, NULL, sgn);
}

static void accumulate_motion(mdq_he_state *st, const double a[8], const double b[8])
{
    double q11[16], q21[16];
    mdq_i_he_motion_blocks(a, b, q11, q21);
    mdq_i_he_add_ntn(st->motion_ntn, q11, q21, 1.0);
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
        if (ds) { /* the sample ties both groups: their relative sign is known */
            merge(&st->main, st->side.n, st->side.mean, st->side.scatter,
                  (em > 0.0) == (es > 0.0) ? 1.0 : -1.0);
            memset(&st->side, 0, sizeof st->side);
        }
        return 1;
    }
    double q[4];
    if (provisional_q(st, q)) { /* the decided data already fixes the rotation */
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
    mdq_i_he_sample_blocks(setup, e, c, m, m + 16);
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
            k = -1; /* start over: the evidence changed */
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
    double ev = a[0] * b[0]; /* exact data: A.w = +-B.w (same rotation angle) */
    double q[4];
    if (fabs(ev) < SIGN_MIN) { /* near a half turn: ask the rotation decided so far */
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
