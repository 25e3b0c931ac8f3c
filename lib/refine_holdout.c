/* refine_holdout.c - accuracy from data the fit did not see: each station's prediction error
   with the station left out (one Gauss-Newton step from the full fit), what the noise model
   predicts for it, and the change point inside one set, a likelihood-ratio test over the
   split points (contract: refine.h; rules: docs/lib/refine.md, Held-out error, Change point). */
#include "mdq_internal.h"

#define NP MDQ_I_NP
#define NC (NP + 6) /* parameters of a split model: X, Y and the change of X or Y */

/* Checks shared by both entry points; X, Y of res; w its weights (with a four-axis fit's
   gauge row in *pr). */
static mdq_status setup_fit(const mdq_refine_buffer *b, const mdq_refine_result *res,
                            const mdq_refine_detail *det, const void *out, mdq_i_rt *X, mdq_i_rt *Y,
                            mdq_i_weights *w, mdq_i_prior *pr)
{
    if (!b || !b->samples || !res || !det || !out) return MDQ_E_NULL;
    if (res->n_samples != b->n || b->n < 3) return MDQ_E_RANGE;
    if (!(res->noise_rotation_rad > 0.0) || !(res->noise_translation > 0.0)) return MDQ_E_RANGE;
    if (!finite_n(res->X, 8) || !finite_n(res->Y, 8)) return MDQ_E_NONFINITE;
    mdq_i_dq_to_rt(res->X, X);
    mdq_i_dq_to_rt(res->Y, Y);
    *w = mdq_i_result_weights(res);
    if (res->dof == 4) { /* the fit's gauge row: its normal equations are singular without */
        mdq_refine_gauge g = {res->fixed_by == MDQ_REFINE_FIX_X_AXIS ? MDQ_REFINE_FIX_X_AXIS
                                                                     : MDQ_REFINE_FIX_Y_AXIS,
                              res->fixed_value,
                              {0.0, 0.0, 0.0},
                              0.0};
        double gv;
        if (mdq_i_4dof_prior(b, &g, res->rotation_axis, pr, &gv) != MDQ_OK) return MDQ_E_RANGE;
        w->prior = pr;
    }
    return MDQ_OK;
}

/* Sample i at (X, Y) under w: the raw Jacobian J, the whitened residual e = F r and
   Jacobian G = F J (the weights W = F^T F), and the traces of its raw residual covariance
   F^-1 F^-T over the rotation, translation rows (var[0], var[1]). */
MDQ_NOINLINE
static void white_row(const mdq_refine_buffer *b, int32_t i, const mdq_i_rt *X, const mdq_i_rt *Y,
                      mdq_i_weights w, double J[6 * NP], double e[6], double G[6 * NP],
                      double var[2])
{
    const mdq_refine_sample *s = &b->samples[i];
    double r[6];
    mdq_i_residual(s, X, Y, r, J);
    memcpy(e, r, sizeof r);
    memcpy(G, J, 6 * NP * sizeof *G);
    if (w.mode != MDQ_I_UNWEIGHTED && s->has_cov) {
        double F[21], Fi[36] = {0};
        mdq_i_whiten(s, w.kc, w.vr0, w.vt0, e, G);
        mdq_i_white_factor(s, w.kc, w.vr0, w.vt0, F);
        for (int c = 0; c < 6; c++) /* column c of F^-1, forward */
            for (int k = c; k < 6; k++) {
                double a = k == c ? 1.0 : 0.0;
                for (int j = c; j < k; j++) a -= F[k * (k + 1) / 2 + j] * Fi[6 * j + c];
                Fi[6 * k + c] = a / F[k * (k + 1) / 2 + k];
            }
        var[0] = var[1] = 0.0;
        for (int k = 0; k < 6; k++)
            for (int c = 0; c <= k; c++) var[k >= 3] += Fi[6 * k + c] * Fi[6 * k + c];
        return;
    }
    double wr, wt;
    sample_w(&w, s, &wr, &wt);
    for (int k = 0; k < 6; k++) {
        double f = sqrt(k < 3 ? wr : wt);
        e[k] *= f;
        for (int p = 0; p < NP; p++) G[NP * k + p] *= f;
    }
    var[0] = 3.0 / wr;
    var[1] = 3.0 / wt;
}

/* H += sh G^T G (H full, nh columns), g += sg G^T e (g nullable). */
static void add_rows(double *H, int nh, double *g, const double *G, const double *e, double sh,
                     double sg)
{
    for (int k = 0; k < 6; k++) {
        const double *j = G + NP * k;
        for (int p = 0; p < NP; p++) {
            if (j[p] == 0.0) continue;
            if (g) g[p] += sg * j[p] * e[k];
            for (int q = 0; q < NP; q++) H[nh * p + q] += sh * j[p] * j[q];
        }
    }
}

/* j^T (L L^T)^-1 j for each of rows [r0, r0 + 3) of J, summed (forward substitution). */
static double leverage3(const double *L, const double *J, int r0)
{
    double sum = 0.0, u[NP] = {0};
    for (int k = r0; k < r0 + 3; k++)
        for (int p = 0; p < NP; p++) {
            double a = J[NP * k + p];
            for (int q = 0; q < p; q++) a -= L[NP * p + q] * u[q];
            u[p] = a / L[NP * p + p];
            sum += u[p] * u[p];
        }
    return sum;
}

/* One sample's prediction error at (X, Y) and its predicted E|r|^2 (L: the Cholesky factor
   of the J^T W J that fitted X, Y without it; J at the full fit). */
static void predict(const mdq_refine_buffer *b, int32_t i, const mdq_i_rt *X, const mdq_i_rt *Y,
                    const double *L, const double *J, const double var[2],
                    mdq_refine_holdout_sample *o)
{
    double r[6];
    mdq_i_residual(&b->samples[i], X, Y, r, NULL);
    o->rotation_rad = sqrt(dot3(r, r));
    o->translation = sqrt(dot3(r + 3, r + 3));
    o->predicted_rotation_rad = sqrt(var[0] + leverage3(L, J, 0));
    o->predicted_translation = sqrt(var[1] + leverage3(L, J, 3));
}

/* Running sums of the result. */
typedef struct {
    double ssr, sst, spr, spt;
} sums;

static void tally(mdq_refine_holdout_result *out, sums *s, const mdq_refine_holdout_sample *o)
{
    if (!isfinite(o->rotation_rad) || !isfinite(o->translation)) return;
    out->n_samples++;
    s->ssr += o->rotation_rad * o->rotation_rad;
    s->sst += o->translation * o->translation;
    s->spr += o->predicted_rotation_rad * o->predicted_rotation_rad;
    s->spt += o->predicted_translation * o->predicted_translation;
    out->max_rotation_rad = fmax(out->max_rotation_rad, o->rotation_rad);
    out->max_translation = fmax(out->max_translation, o->translation);
}

/* The station [a, e) (index st) left out: J^T W J and the gradient downdated by its rows,
   one Gauss-Newton step from (X, Y), each of its samples predicted there (into per when
   given, and tallied). 0 when the rest does not determine X, Y. */
MDQ_NOINLINE
static int leave_out(const mdq_refine_buffer *b, const mdq_refine_detail *det, int32_t a, int32_t e,
                     int32_t st, const mdq_i_rt *X, const mdq_i_rt *Y, mdq_i_weights w,
                     const double *H, const double *g, mdq_refine_holdout_result *out, sums *sm,
                     mdq_refine_holdout_sample *per)
{
    double Hs[NP * NP], d[NP], J[6 * NP], G[6 * NP], ev[6], var[2];
    memcpy(Hs, H, sizeof Hs);
    for (int p = 0; p < NP; p++) d[p] = -g[p];
    for (int32_t i = a; i < e; i++) {
        if (det[i].outlier) continue;
        white_row(b, i, X, Y, w, J, ev, G, var);
        add_rows(Hs, NP, d, G, ev, -1.0, 1.0); /* d = -(g - G^T e) */
    }
    int ok = mdq_chol(Hs, NP);
    if (ok) {
        mdq_chol_solve(Hs, NP, d);
        if (!finite_n(d, NP)) ok = 0;
    }
    mdq_i_rt Xs = *X, Ys = *Y;
    if (ok) {
        mdq_i_retract(&Xs, d, d + 3);
        mdq_i_retract(&Ys, d + 6, d + 9);
    }
    for (int32_t i = a; i < e; i++) {
        if (det[i].outlier) continue;
        mdq_refine_holdout_sample o = {NAN, NAN, NAN, NAN, st};
        if (ok) {
            white_row(b, i, X, Y, w, J, ev, G, var);
            predict(b, i, &Xs, &Ys, Hs, J, var, &o);
            tally(out, sm, &o);
        }
        if (per) per[i] = o;
    }
    return ok;
}

/* The outliers: their error at the full fit (which did not see them) into per. L: the
   factor of the fit's J^T W J. */
MDQ_NOINLINE
static void outliers_at_fit(const mdq_refine_buffer *b, const mdq_refine_detail *det,
                            const mdq_i_rt *X, const mdq_i_rt *Y, mdq_i_weights w, const double *L,
                            mdq_refine_holdout_sample *per)
{
    double J[6 * NP], G[6 * NP], ev[6], var[2];
    for (int32_t i = 0; i < b->n; i++) {
        if (!det[i].outlier) continue;
        per[i].station = -1;
        white_row(b, i, X, Y, w, J, ev, G, var);
        predict(b, i, X, Y, L, J, var, &per[i]);
    }
}

mdq_status mdq_refine_holdout(const mdq_refine_buffer *buf, const mdq_refine_result *res,
                              const mdq_refine_detail *detail, mdq_refine_holdout_result *out,
                              mdq_refine_holdout_sample *per)
{
    mdq_i_rt X, Y;
    mdq_i_weights w;
    mdq_i_prior pr;
    mdq_status s = setup_fit(buf, res, detail, out, &X, &Y, &w, &pr);
    if (s != MDQ_OK) return s;
    double H[NP * NP], g[NP], L[NP * NP], tol = mdq_i_station_tol(buf, detail);
    mdq_i_evaluate(buf, &X, &Y, detail, w, H, g, NULL);
    memcpy(L, H, sizeof L);
    if (!mdq_chol(L, NP)) return MDQ_E_DEGENERATE;
    memset(out, 0, sizeof *out);
    sums sm = {0.0, 0.0, 0.0, 0.0};
    for (int32_t a = 0; a < buf->n;) {
        if (detail[a].outlier) {
            a++;
            continue;
        }
        int32_t e = mdq_i_station_end(buf, detail, a, tol);
        if (!leave_out(buf, detail, a, e, out->n_stations, &X, &Y, w, H, g, out, &sm, per))
            out->n_unpredictable++;
        out->n_stations++;
        a = e;
    }
    if (per) outliers_at_fit(buf, detail, &X, &Y, w, L, per);
    if (out->n_samples == 0) {
        out->rms_rotation_rad = out->rms_translation = NAN;
        out->max_rotation_rad = out->max_translation = NAN;
        out->predicted_rms_rotation_rad = out->predicted_rms_translation = NAN;
        return MDQ_OK;
    }
    out->rms_rotation_rad = sqrt(sm.ssr / out->n_samples);
    out->rms_translation = sqrt(sm.sst / out->n_samples);
    out->predicted_rms_rotation_rad = sqrt(sm.spr / out->n_samples);
    out->predicted_rms_translation = sqrt(sm.spt / out->n_samples);
    return MDQ_OK;
}

/* ------------------------------------------------------------ change point -- */

/* P(6 F(6, nu) > x) = I_z(nu / 2, 3), z = nu / (nu + x): the incomplete beta function with
   an integer second argument, z^a (1 + a (1 - z) + a (a + 1) (1 - z)^2 / 2). */
static double f6_tail(double x, double nu)
{
    double a = 0.5 * nu, z = nu / (nu + x), u = 1.0 - z;
    return exp(a * log(z)) * (1.0 + a * u + 0.5 * a * (a + 1.0) * u * u);
}

/* x with f6_tail(x, nu) = p, by bisection (the tail falls monotonically). */
static double f6_quantile(double p, double nu)
{
    double lo = 0.0, hi = 1.0;
    while (f6_tail(hi, nu) > p && hi < 1e12) hi *= 2.0;
    for (int k = 0; k < 200 && hi - lo > 1e-9 * hi; k++) {
        double mid = 0.5 * (lo + hi);
        if (f6_tail(mid, nu) > p) lo = mid;
        else hi = mid;
    }
    return hi;
}

/* The cost reduction of the split model "the parameters c0 .. c0 + 5 (X: 0, Y: 6) change by
   delta on the samples of the suffix sums S (J^T W J), sv (J^T W e)": the joint normal
   equations [[H, S_c], [S_c^T, S_cc]] over (theta, delta), right side (g, sv_c); minus the
   reduction base of theta alone. delta: its change. -1 when singular. */
MDQ_NOINLINE
static double split_gain(const double *H, const double *g, const double *S, const double *sv,
                         int c0, double base, double delta[6])
{
    double N[NC * NC], v[NC];
    for (int p = 0; p < NC; p++)
        for (int q = 0; q < NC; q++) {
            int pp = p < NP ? p : c0 + p - NP, qq = q < NP ? q : c0 + q - NP;
            N[NC * p + q] = p < NP && q < NP ? H[NP * p + q] : S[NP * pp + qq];
        }
    for (int p = 0; p < NC; p++) v[p] = p < NP ? g[p] : sv[c0 + p - NP];
    double b[NC];
    memcpy(b, v, sizeof b);
    if (!mdq_chol(N, NC)) return -1.0;
    mdq_chol_solve(N, NC, v);
    double gain = -base;
    for (int p = 0; p < NC; p++) gain += b[p] * v[p];
    for (int k = 0; k < 6; k++) delta[k] = -v[NP + k];
    return gain;
}

/* The split before inlier i (suffix sums S, sv over the inliers from i on): both models,
   the best kept in out. */
MDQ_NOINLINE
static void test_split(const double *H, const double *g, const double *S, const double *sv,
                       double base, double c0, double dof, int32_t i, mdq_refine_change *out)
{
    for (int which = 0; which < 2; which++) {
        double delta[6], gain = split_gain(H, g, S, sv, 6 * which, base, delta);
        if (!(gain >= 0.0)) continue;
        double s2 = (c0 - base - gain) / dof;
        double stat = s2 > 0.0 ? gain / s2 : INFINITY;
        if (!(stat > out->statistic)) continue;
        out->statistic = stat;
        out->share = gain / (c0 - base);
        out->index = i;
        out->which = which;
        out->rotation_rad = sqrt(dot3(delta, delta));
        out->translation = sqrt(dot3(delta + 3, delta + 3));
    }
}

/* 1 when inlier i starts a station: the previous inlier is at another robot pose. */
static int starts_station(const mdq_refine_buffer *b, const mdq_refine_detail *det, int32_t i,
                          double tol)
{
    int32_t p = i - 1;
    while (p >= 0 && det[p].outlier) p--;
    int same = 0;
    return p < 0 ||
           mdq_refine_same_pose(b->samples[p].T_robot_ee, b->samples[i].T_robot_ee, tol, &same) !=
               MDQ_OK ||
           !same;
}

/* S += G^T G, sv += G^T e of inlier i (its frame off the caller's). */
MDQ_NOINLINE
static void accumulate(const mdq_refine_buffer *b, int32_t i, const mdq_i_rt *X, const mdq_i_rt *Y,
                       mdq_i_weights w, double *S, double *sv)
{
    double J[6 * NP], G[6 * NP], ev[6], var[2];
    white_row(b, i, X, Y, w, J, ev, G, var);
    add_rows(S, NP, sv, G, ev, 1.0, 1.0);
}

/* g^T H^-1 g into *base; 0 when H is not positive definite. */
MDQ_NOINLINE
static int theta_gain(const double *H, const double *g, double *base)
{
    double L[NP * NP], v[NP];
    memcpy(L, H, sizeof L);
    memcpy(v, g, sizeof v);
    if (!mdq_chol(L, NP)) return 0;
    mdq_chol_solve(L, NP, v);
    *base = 0.0;
    for (int p = 0; p < NP; p++) *base += g[p] * v[p];
    return 1;
}

mdq_status mdq_refine_change_point(const mdq_refine_buffer *buf, const mdq_refine_result *res,
                                   const mdq_refine_detail *detail, mdq_refine_change *out)
{
    mdq_i_rt X, Y;
    mdq_i_weights w;
    mdq_i_prior pr;
    mdq_status s = setup_fit(buf, res, detail, out, &X, &Y, &w, &pr);
    if (s != MDQ_OK) return s;
    memset(out, 0, sizeof *out);
    out->index = -1;
    double H[NP * NP], g[NP], S[NP * NP] = {0}, sv[NP] = {0}, tol = mdq_i_station_tol(buf, detail);
    double c0 = mdq_i_evaluate(buf, &X, &Y, detail, w, H, g, NULL), base = 0.0;
    if (!theta_gain(H, g, &base)) return MDQ_E_DEGENERATE;
    int32_t n_in = 0, suffix = 0;
    for (int32_t i = 0; i < buf->n; i++) n_in += !detail[i].outlier;
    double dof = 6.0 * n_in - NC;
    if (n_in < 2 * MDQ_REFINE_CHANGE_MIN_SIDE || !(dof > 0.0)) return MDQ_OK;
    out->statistic = -1.0;
    for (int32_t i = buf->n - 1; i >= 0; i--) {
        if (detail[i].outlier) continue;
        accumulate(buf, i, &X, &Y, w, S, sv);
        suffix++;
        if (suffix < MDQ_REFINE_CHANGE_MIN_SIDE || n_in - suffix < MDQ_REFINE_CHANGE_MIN_SIDE ||
            !starts_station(buf, detail, i, tol))
            continue;
        out->n_splits++;
        test_split(H, g, S, sv, base, c0, dof, i, out);
    }
    if (out->n_splits == 0 || out->index < 0) {
        out->statistic = 0.0;
        out->index = -1;
        return MDQ_OK;
    }
    out->threshold = f6_quantile(MDQ_REFINE_CHANGE_ALPHA / (2.0 * out->n_splits), dof);
    out->found = out->statistic > out->threshold && out->share >= MDQ_REFINE_CHANGE_MIN_SHARE;
    return MDQ_OK;
}
