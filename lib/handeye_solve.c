/* handeye_solve.c - the paper's MDQ solve on the accumulated normal matrix: the two-stage
   estimate and Algorithm 1, the solve-time sign choice, the motion checks (observability)
   and mdq_he_solve (contract: mdq.h; the accumulator: handeye.c). */
#include "mdq_internal.h"

/* Degeneracy: l1 <= DEGEN_REL * l3 (mdq_internal.h), or l1 <= DEGEN_GAP * l0 (see
   mdq_he_solve). */
#define DEGEN_REL MDQ_I_HE_DEGEN_REL
#define DEGEN_GAP 4.0
/* Rotation scatter (rad^2) below which the robot counts as not rotating at all. */
#define NO_ROTATION (MDQ_EPS * MDQ_EPS)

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
    for (int i = 0; i < 4; i++) { /* g = C^T q = T11' T21 q */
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
    const double c[12] = {-a[1], -a[2], -a[3], a[0],  -a[3], a[2],
                          a[3],  a[0],  -a[1], -a[2], a[1],  a[0]};
    for (int r = 0; r < 4; r++)
        for (int k = 0; k < 3; k++) out[ld * r + k] = 0.5 * c[3 * r + k];
}

/* One Gauss-Newton step of Algorithm 1 on f(x) = |T11 q|^2 + w2 |T21 q + T11 q'|^2 with
   x <- x * d(delta), d = (exp(omega/2), 1/2 nu exp(omega/2)); first order x + J delta,
   J = H+8(x) E with E mapping (omega, nu) to (0, omega/2, 0, nu/2). Stack (docs/embedded.md): the
   weighted normal matrix Nw and Nw J are formed one row at a time (same sums, same order).
   Out of line: its arrays are off the stack during the two-stage solve. */
MDQ_NOINLINE static mdq_status gn_step(const blocks *b, double w2, const double x[8], double out[8])
{
    double jm[48], nw[8], nj[6], hh[36], g[6], ev[6], *ew = jm, dlt[6]; /* ew reuses jm */
    for (int i = 0; i < 48; i++) jm[i] = 0.0; /* J = 0.5 cols {1,2,3,5,6,7} of H+8(x) */
    half_cols123(x, jm, 6);
    half_cols123(x + 4, jm + 24, 6);
    half_cols123(x, jm + 27, 6);
    for (int i = 0; i < 36; i++) hh[i] = 0.0;
    for (int i = 0; i < 6; i++) g[i] = 0.0;
    for (int j = 0; j < 8; j++) {
        int r4 = j & 3;
        for (int k = 0; k < 4; k++) { /* row j of Nw = [[K11 + w2 K22, w2 C], [w2 C', w2 K11]] */
            if (j < 4) {
                nw[k] = b->k11[4 * r4 + k] + w2 * b->k22[4 * r4 + k];
                nw[k + 4] = w2 * b->c[4 * r4 + k];
            } else {
                nw[k] = w2 * b->c[4 * k + r4];
                nw[k + 4] = w2 * b->k11[4 * r4 + k];
            }
        }
        for (int k = 0; k < 6; k++) { /* row j of Nw J */
            double t = 0.0;
            for (int i = 0; i < 8; i++) t += nw[i] * jm[6 * i + k];
            nj[k] = t;
        }
        for (int r = 0; r < 6; r++) { /* hh = J' Nw J, g = J' Nw x, summed over j in order */
            g[r] += nj[r] * x[j];
            for (int k = 0; k < 6; k++) hh[6 * r + k] += jm[6 * j + r] * nj[k];
        }
    }
    mdq_status s = mdq_eig_sym(hh, 6, ev, ew);
    if (s != MDQ_OK) return s;
    for (int i = 0; i < 6; i++) dlt[i] = 0.0;
    for (int k = 0; k < 6; k++) { /* delta = -H^+ g (pseudo-inverse) */
        if (!(ev[k] > 1e-14 * ev[5])) continue;
        double p = 0.0;
        for (int j = 0; j < 6; j++) p += ew[6 * j + k] * g[j];
        for (int i = 0; i < 6; i++) dlt[i] -= ew[6 * i + k] * p / ev[k];
    }
    double dq[4], d[8], ang = sqrt(dlt[0] * dlt[0] + dlt[1] * dlt[1] + dlt[2] * dlt[2]);
    if (ang > 0.0) {
        if ((s = mdq_q_from_axis_angle(dlt, ang, dq)) != MDQ_OK) return s;
    } else {
        dq[0] = 1.0;
        dq[1] = dq[2] = dq[3] = 0.0;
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
        mdq_i_he_add_ntn(w, d, d + 16, (double)sg->n);
        for (int i = 0; i < 32; i++) sum[i] += (double)sg->n * d[i];
    }
    for (int k = 0; k < st->n_pending; k++) {
        const double *a = st->pending[k].a, *b = st->pending[k].b;
        double sgn = item_bit(st, mask, k) ? -1.0 : 1.0, m[32], q11[16], q21[16], nb8[8];
        if (st->pending[k].is_motion) {
            for (int i = 0; i < 8; i++) nb8[i] = sgn * b[i];
            mdq_i_he_motion_blocks(a, nb8, q11, q21);
            mdq_i_he_add_ntn(N, q11, q21, 1.0);
            nm++;
        } else {
            mdq_i_he_sample_blocks(st->setup, a, b, m, m + 16);
            for (int i = 0; i < 32; i++) d[i] = sgn * m[i] - mg->mean[i];
            mdq_i_he_add_ntn(w, d, d + 16, 1.0);
            for (int i = 0; i < 32; i++) sum[i] += d[i];
            ns++;
        }
    }
    if (ns > 0) {
        for (int i = 0; i < 32; i++) d[i] = sum[i] / (double)ns;
        mdq_i_he_add_ntn(w, d, d + 16, -(double)ns);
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

#define RATIO_CAP 1e12 /* sign_fit_ratio is reported up to this */

/* Every combination of the undecided signs, scored by misfit: the best and the runner-up
   masks and runner-up / best. */
MDQ_NOINLINE static void choose_signs(const mdq_he_state *st, unsigned *best, unsigned *second,
                                      double *ratio)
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
        double t = f1;
        f1 = f2;
        f2 = t;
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
    if (!(f1 < HUGE_VAL)) *ratio = 1.0;
    else if (!(f1 > 0.0)) *ratio = f2 > 0.0 ? RATIO_CAP : 1.0;
    else *ratio = fmin(f2 / f1, RATIO_CAP);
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
                A[2] * (A[1] * A[5] - b * A[2])) /
               (2.0 * p * p * p);
    double phi = acos(r < -1.0 ? -1.0 : (r > 1.0 ? 1.0 : r)) / 3.0;
    e[2] = q + 2.0 * p * cos(phi);
    e[0] = q + 2.0 * p * cos(phi + 2.0943951023931957); /* + 2 pi / 3 */
    e[1] = 3.0 * q - e[0] - e[2];
    if (e[1] < e[0]) {
        double t = e[0];
        e[0] = e[1];
        e[1] = t;
    }
    if (e[2] < e[1]) {
        double t = e[1];
        e[1] = e[2];
        e[2] = t;
    }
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
        for (int r = 0; r < 4; r++) /* qq holds the upper triangle */
            for (int k = 0; k < 4; k++) Q[4 * r + k] = r <= k ? o->qq[4 * r + k] : o->qq[4 * k + r];
        /* chordal mean rm: two power steps from the first sample (r = 1), staying in the
           span of the samples */
        for (int r = 0; r < 4; r++)
            rm[r] = Q[4 * r] * Q[0] + Q[4 * r + 1] * Q[4] + Q[4 * r + 2] * Q[8] +
                    Q[4 * r + 3] * Q[12];
        double nn = 1.0 / sqrt(dot4(rm, rm));
        for (int r = 0; r < 4; r++) rm[r] *= nn;
        /* robot axis e_k in the first sample's frame: u_k = R_ref^T e_k = row k of R_ref */
        q_to_R(o->ref, u);
        for (int k = 0; k < 3; k++) { /* column k of P: u_k * rm (u_k pure) */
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
                S[3 * r + k] = 4.0 * (P[r] * QP[k] + P[3 + r] * QP[3 + k] + P[6 + r] * QP[6 + k] +
                                      P[9 + r] * QP[9 + k]);
                S[3 * k + r] = S[3 * r + k]; /* separate: r == k is one element */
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
#if defined(__GNUC__) || defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
#endif
    res->residual_rotation = f->residual_rotation; /* the deprecated twin, still filled */
#if defined(__GNUC__) || defined(__clang__)
#pragma GCC diagnostic pop
#endif
    res->residual_rotation_rad = f->residual_rotation;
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
    if (all) mdq_he_normal(st, n, nb);
    else *nb = choice_normal(st, mask, n);
    for (int i = 0; i < 64; i++)
        if (!isfinite(n[i])) return MDQ_E_NONFINITE;
    split(n, b);
    return MDQ_OK;
}

/* The solve on one normal matrix (as blocks) over nb blocks (fills f; on an error the
   fields already computed stay as they are, the rest zero). */
static mdq_status solve_normal(const blocks *b, int64_t nb, const mdq_he_options *opt, fit_out *out)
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
    if (solve_normal(&b, nb, opt, &f) == MDQ_OK) memcpy(dq, f.dq, sizeof f.dq);
    else if (two_stage(&b, f.dq, l) == MDQ_OK) mdq_dq_canonical(f.dq, dq);
}

mdq_status mdq_he_solve(const mdq_he_state *st, const mdq_he_options *opt, mdq_he_result *res)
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
        if (st->pending[k].is_motion) n_mot++;
        else n_abs++;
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
    } else { /* choose the remaining signs by the fit of all 8 rows */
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
        res->observability = MDQ_REFINE_DEGENERATE; /* the solve's own gap test */
        res->message = "degenerate: rotation axes do not make X observable; rotate about "
                       "suggested_axis";
    }
    if (res->observability != MDQ_REFINE_OBSERVABLE) suggest(S, res);
    return s;
}
