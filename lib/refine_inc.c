/* refine_inc.c - the incremental refinement: normal equations at a fixed point, solved
   and relinearised without the samples (contract: mdq.h, refine, incremental). */
#include "mdq_internal.h"

#define NP MDQ_I_NP

/* ------------------------------------------------- incremental (mdq.h) -- */

mdq_status mdq_refine_inc_init(mdq_refine_inc *inc, mdq_setup setup, const double X0[8],
                               const double Y0[8], double noise_rotation_rad,
                               double noise_translation, double outlier_threshold)
{
    if (!inc || !X0 || !Y0) return MDQ_E_NULL;
    if (setup != MDQ_EYE_TO_HAND && setup != MDQ_EYE_IN_HAND) return MDQ_E_RANGE;
    if (!(noise_rotation_rad > 0.0) || !(noise_translation > 0.0) || !(outlier_threshold >= 0.0) ||
        !isfinite(noise_rotation_rad) || !isfinite(noise_translation) ||
        !isfinite(outlier_threshold))
        return MDQ_E_RANGE;
    double x[8], y[8];
    mdq_status s = clean_dq(X0, x);
    if (s == MDQ_OK) s = clean_dq(Y0, y);
    if (s != MDQ_OK) return s;
    memset(inc, 0, sizeof *inc);
    inc->setup = setup;
    memcpy(inc->X0, x, sizeof x);
    memcpy(inc->Y0, y, sizeof y);
    double k2 = 3.0 * outlier_threshold * outlier_threshold;
    inc->gate_rotation = k2 * noise_rotation_rad * noise_rotation_rad;
    inc->gate_translation = k2 * noise_translation * noise_translation;
    inc->gate_white = k2; /* the stated covariances are the scale */
    inc->robot_cov_factor = 1.0;
    return MDQ_OK;
}

/* One stored sample into inc at (X, Y) = (X0, Y0), gated; det (nullable) receives its
   residual magnitudes (raw, not whitened) and whether it was gated out. A sample with a
   covariance goes into the whitened sums (mdq.h, Covariance samples). */
static mdq_status inc_accum(mdq_refine_inc *inc, const mdq_refine_sample *smp, const mdq_i_rt *X,
                            const mdq_i_rt *Y, mdq_refine_detail *det)
{
    double r[6], J[6 * NP], vr = 0.0, vt = 0.0;
    mdq_i_residual(smp, X, Y, r, J);
    double sr = dot3(r, r), st = dot3(r + 3, r + 3);
    if (!isfinite(sr) || !isfinite(st)) return MDQ_E_NONFINITE;
    int white = smp->has_cov != 0, gated;
    double er = sr, et = st;
    if (white && (!(inc->robot_var_rotation >= 0.0) || !(inc->robot_var_translation >= 0.0) ||
                  !isfinite(inc->robot_var_rotation) || !isfinite(inc->robot_var_translation) ||
                  !(inc->robot_cov_factor >= 1.0) || !isfinite(inc->robot_cov_factor)))
        return MDQ_E_RANGE;
    if (white) {
        mdq_i_whiten(smp, inc->robot_cov_factor, inc->robot_var_rotation,
                     inc->robot_var_translation, r, J);
        er = dot3(r, r);
        et = dot3(r + 3, r + 3);
        mdq_i_stated_var(smp, &vr, &vt);
        if (!isfinite(er) || !isfinite(et) || !isfinite(vr) || !isfinite(vt))
            return MDQ_E_NONFINITE;
        gated = inc->gate_white > 0.0 && (er > inc->gate_white || et > inc->gate_white);
    } else {
        gated = (inc->gate_rotation > 0.0 && sr > inc->gate_rotation) ||
                (inc->gate_translation > 0.0 && st > inc->gate_translation);
    }
    if (det) {
        det->rotation_rad = sqrt(sr);
        det->translation = sqrt(st);
        det->outlier = gated;
    }
    if (gated) {
        inc->n_outliers++;
        return MDQ_OK;
    }
    for (int k = 0; k < 6; k++) {
        double *Hf = white ? (k < 3 ? inc->Hw_rotation : inc->Hw_translation)
                           : (k < 3 ? inc->H_rotation : inc->H_translation);
        double *gf = white ? (k < 3 ? inc->gw_rotation : inc->gw_translation)
                           : (k < 3 ? inc->g_rotation : inc->g_translation);
        const double *jk = J + NP * k;
        for (int p = 0; p < NP; p++) {
            if (jk[p] == 0.0) continue;
            gf[p] += jk[p] * r[k];
            for (int q = p; q < NP; q++) Hf[NP * p + q] += jk[p] * jk[q];
        }
    }
    if (white) {
        inc->ssw_rotation += er;
        inc->ssw_translation += et;
        inc->sv_rotation += vr;
        inc->sv_translation += vt;
        inc->n_white++;
    } else {
        inc->ss_rotation += sr;
        inc->ss_translation += st;
    }
    inc->n++;
    return MDQ_OK;
}

/* inc_accum of one sample at inc's (X0, Y0). Out of line: X0, Y0 as (R, t) are off the
   stack of mdq_refine_inc_add_cov while it stores the sample. */
MDQ_NOINLINE static mdq_status accum_at_x0(mdq_refine_inc *inc, const mdq_refine_sample *smp)
{
    mdq_i_rt X, Y;
    mdq_i_dq_to_rt(inc->X0, &X);
    mdq_i_dq_to_rt(inc->Y0, &Y);
    return inc_accum(inc, smp, &X, &Y, NULL);
}

/* Samples go through a one-sample buffer so that they are stored exactly as
   mdq_refine_add_cov stores them (A_i, C_i as R, t; the covariance's factor). */
mdq_status mdq_refine_inc_add_cov(mdq_refine_inc *inc, const double T_robot_ee[8],
                                  const double T_cam_target[8], const double cov[21])
{
    if (!inc || !T_robot_ee || !T_cam_target) return MDQ_E_NULL;
    mdq_refine_sample smp;
    mdq_refine_buffer one;
    mdq_status s = mdq_refine_init(&one, inc->setup, &smp, 1);
    if (s == MDQ_OK) s = mdq_refine_add_cov(&one, T_robot_ee, T_cam_target, cov);
    if (s != MDQ_OK) return s;
    return accum_at_x0(inc, &smp);
}

mdq_status mdq_refine_inc_add(mdq_refine_inc *inc, const double T_robot_ee[8],
                              const double T_cam_target[8])
{
    return mdq_refine_inc_add_cov(inc, T_robot_ee, T_cam_target, NULL);
}

mdq_status mdq_refine_inc_add_stored(mdq_refine_inc *inc, const mdq_refine_buffer *buf,
                                     int32_t first, int32_t count, mdq_refine_detail *detail)
{
    if (!inc || !buf || !buf->samples) return MDQ_E_NULL;
    if (buf->setup != inc->setup || first < 0 || count < 0 || first > buf->n ||
        count > buf->n - first)
        return MDQ_E_RANGE;
    mdq_i_rt X, Y;
    mdq_i_dq_to_rt(inc->X0, &X);
    mdq_i_dq_to_rt(inc->Y0, &Y);
    for (int32_t i = 0; i < count; i++) {
        mdq_status s = inc_accum(inc, &buf->samples[first + i], &X, &Y, detail ? &detail[i] : NULL);
        if (s != MDQ_OK) return s;
    }
    return MDQ_OK;
}

mdq_status mdq_refine_inc_merge(mdq_refine_inc *dst, const mdq_refine_inc *src)
{
    if (!dst || !src) return MDQ_E_NULL;
    if (dst->setup != src->setup) return MDQ_E_RANGE;
    for (int i = 0; i < 8; i++) /* the same point, to rounding (relinearise normalises) */
        if (!(fabs(dst->X0[i] - src->X0[i]) <= 1e-12 * (1.0 + fabs(dst->X0[i]))) ||
            !(fabs(dst->Y0[i] - src->Y0[i]) <= 1e-12 * (1.0 + fabs(dst->Y0[i]))))
            return MDQ_E_RANGE;
    for (int i = 0; i < NP * NP; i++) {
        dst->H_rotation[i] += src->H_rotation[i];
        dst->H_translation[i] += src->H_translation[i];
        dst->Hw_rotation[i] += src->Hw_rotation[i];
        dst->Hw_translation[i] += src->Hw_translation[i];
    }
    for (int i = 0; i < NP; i++) {
        dst->g_rotation[i] += src->g_rotation[i];
        dst->g_translation[i] += src->g_translation[i];
        dst->gw_rotation[i] += src->gw_rotation[i];
        dst->gw_translation[i] += src->gw_translation[i];
    }
    dst->ss_rotation += src->ss_rotation;
    dst->ss_translation += src->ss_translation;
    dst->ssw_rotation += src->ssw_rotation;
    dst->ssw_translation += src->ssw_translation;
    dst->sv_rotation += src->sv_rotation;
    dst->sv_translation += src->sv_translation;
    dst->n += src->n;
    dst->n_outliers += src->n_outliers;
    dst->n_white += src->n_white;
    return MDQ_OK;
}

/* Entry (p, q) of a symmetric matrix stored as its upper triangle. */
static double up(const double *U, int p, int q)
{
    return q >= p ? U[NP * p + q] : U[NP * q + p];
}

/* The linear model of one family (upper-triangle H, g, ss at X0, Y0) moved by d:
   a = g.d, qd = d^T H d (|r + J d|^2 = ss + 2 a + qd). */
static void inc_move(const double *H, const double *g, const double *d, double *a, double *qd)
{
    *a = 0.0;
    *qd = 0.0;
    for (int p = 0; p < NP; p++) {
        *a += g[p] * d[p];
        for (int q = 0; q < NP; q++) *qd += d[p] * up(H, p, q) * d[q];
    }
}

/* tr(A w H), A = (L L^T)^-1, H an upper triangle. */
static double inc_share(const double *L, const double *H, double w)
{
    double v[NP], h = 0.0;
    for (int c = 0; c < NP; c++) {
        for (int r = 0; r < NP; r++) v[r] = w * up(H, r, c);
        mdq_chol_solve(L, NP, v);
        h += v[c];
    }
    return h;
}

typedef struct {
    double ss[4]; /* at X0 (+) delta: rotation, translation, whitened rotation, translation */
    double h[4];  /* the four families' shares of the 12 parameters */
} incfit;

/* The linear model at X0, Y0 with weights wr, wt on the samples without a covariance (and
   1 on the whitened ones): delta (12), each family's sum of squares at X0 (+) delta and its
   share tr(A w_f H_f), A = (wr H_r + wt H_t + Hw_r + Hw_t)^-1 (L: its Cholesky factor).
   Without covariance samples h[1] = 12 - h[0] (the unweighted solve's arithmetic). 0 when
   not positive definite. */
static int inc_step(const mdq_refine_inc *inc, double wr, double wt, double *L, double *d,
                    incfit *o)
{
    int white = inc->n_white > 0;
    for (int i = 0; i < NP * NP; i++) {
        int p = i / NP, q = i % NP;
        L[i] = wr * up(inc->H_rotation, p, q) + wt * up(inc->H_translation, p, q);
        if (white) L[i] += up(inc->Hw_rotation, p, q) + up(inc->Hw_translation, p, q);
    }
    if (!mdq_chol(L, NP)) return 0;
    for (int p = 0; p < NP; p++) {
        d[p] = -(wr * inc->g_rotation[p] + wt * inc->g_translation[p]);
        if (white) d[p] -= inc->gw_rotation[p] + inc->gw_translation[p];
    }
    mdq_chol_solve(L, NP, d);
    const double *H[4] = {inc->H_rotation, inc->H_translation, inc->Hw_rotation,
                          inc->Hw_translation};
    const double *g[4] = {inc->g_rotation, inc->g_translation, inc->gw_rotation,
                          inc->gw_translation};
    const double ss[4] = {inc->ss_rotation, inc->ss_translation, inc->ssw_rotation,
                          inc->ssw_translation};
    const double w[4] = {wr, wt, 1.0, 1.0};
    memset(o, 0, sizeof *o);
    for (int f = 0; f < (white ? 4 : 2); f++) {
        double a, qd;
        inc_move(H[f], g[f], d, &a, &qd);
        o->ss[f] = fmax(ss[f] + 2.0 * a + qd, 0.0); /* |r + J d|^2 per family */
        o->h[f] = f == 1 && !white ? NP - o->h[0] : inc_share(L, H[f], w[f]);
    }
    return 1;
}

mdq_status mdq_refine_inc_solve(const mdq_refine_inc *inc, mdq_refine_result *res)
{
    if (!inc || !res) return MDQ_E_NULL;
    if (inc->n < MDQ_REFINE_SIGMA_MIN_SAMPLES) return MDQ_E_TOO_FEW;
    double L[NP * NP], d[NP];
    incfit o;
    const double fr = MDQ_REFINE_NOISE_FLOOR * MDQ_REFINE_NOISE_FLOOR;
    double m = 3.0 * (double)inc->n, nw = (double)inc->n_white;
    double mu = 3.0 * (double)(inc->n - inc->n_white); /* residuals per family, no cov */
    double vr = 1.0, vt = 1.0;
    if (inc->n_white == 0 || inc->n - inc->n_white >= MDQ_REFINE_MIXED_MIN_OWN) {
        /* variances at X0, Y0, then the joint ML fixed point (v_f = ss_f / dof_f at the
           step) over the samples without a covariance */
        vr = fmax(inc->ss_rotation / fmax(mu - 6.0, 1.0), 1e-20);
        vt = fmax(inc->ss_translation / fmax(mu - 6.0, 1.0), 1e-20);
        for (int it = 0; it < 8; it++) {
            if (!inc_step(inc, 1.0 / vr, 1.0 / vt, L, d, &o)) return MDQ_E_DEGENERATE;
            double nr = fmax(o.ss[0] / fmax(mu - o.h[0], 1.0), fr);
            double nt = fmax(o.ss[1] / fmax(mu - o.h[1], 1.0), 1e-20);
            int stable = fabs(nr - vr) <= 1e-3 * vr && fabs(nt - vt) <= 1e-3 * vt;
            vr = nr;
            vt = nt;
            if (stable) break;
        }
    } else if (inc->n_white < inc->n) {
        /* too few without a covariance: the mean stated per-axis variance */
        vr = fmax(inc->sv_rotation / (3.0 * nw), fr);
        vt = fmax(inc->sv_translation / (3.0 * nw), 1e-20);
    }
    if (!inc_step(inc, 1.0 / vr, 1.0 / vt, L, d, &o)) return MDQ_E_DEGENERATE;
    memset(res, 0, sizeof *res);
    mdq_i_rt X, Y;
    mdq_i_dq_to_rt(inc->X0, &X);
    mdq_i_dq_to_rt(inc->Y0, &Y);
    mdq_i_retract(&X, d, d + 3);
    mdq_i_retract(&Y, d + 6, d + 9);
    mdq_status s = mdq_i_rt_to_dq(&X, res->X);
    if (s == MDQ_OK) s = mdq_i_rt_to_dq(&Y, res->Y);
    if (s != MDQ_OK) return s;
    memcpy(res->X_closed_form, inc->X0, sizeof res->X_closed_form);
    res->noise_rotation_rad = sqrt(vr);
    res->noise_translation = sqrt(vt);
    res->rms_rotation_rad = sqrt(o.ss[0] / (double)inc->n);
    res->rms_translation = sqrt(o.ss[1] / (double)inc->n);
    res->dof_rotation = m - o.h[0];
    res->dof_translation = m - o.h[1];
    if (inc->n_white > 0) {
        double dw = 6.0 * nw - o.h[2] - o.h[3];
        res->weighted = 1;
        res->n_cov = (int32_t)(inc->n_white > INT32_MAX ? INT32_MAX : inc->n_white);
        res->cov_scale = dw > 0.0 ? (o.ss[2] + o.ss[3]) / dw : NAN;
        res->dof_rotation -= o.h[2];
        res->dof_translation -= o.h[3];
        double cs = (isfinite(res->cov_scale) ? res->cov_scale : 1.0) * inc->robot_cov_factor;
        if (inc->n_white == inc->n) {
            res->noise_rotation_rad = sqrt(cs * inc->sv_rotation / (3.0 * nw));
            res->noise_translation = sqrt(cs * inc->sv_translation / (3.0 * nw));
        }
        res->cov_scale_model = res->cov_scale;
        res->robot_noise_rotation_rad = sqrt(inc->robot_var_rotation);
        res->robot_noise_translation = sqrt(inc->robot_var_translation);
        res->cov_factor = inc->robot_cov_factor;
        res->rms_rotation_rad = sqrt((o.ss[0] + cs * inc->sv_rotation) / (double)inc->n);
        res->rms_translation = sqrt((o.ss[1] + cs * inc->sv_translation) / (double)inc->n);
    }
    res->n_samples = (int32_t)(inc->n + inc->n_outliers > INT32_MAX ? INT32_MAX
                                                                    : inc->n + inc->n_outliers);
    res->n_inliers = (int32_t)(inc->n > INT32_MAX ? INT32_MAX : inc->n);
    res->n_outliers = (int32_t)(inc->n_outliers > INT32_MAX ? INT32_MAX : inc->n_outliers);
    res->observability = MDQ_REFINE_OBSERVABLE;
    res->message = "incremental normal equations over every sample";
    res->sigma_valid = res->dof_rotation >= MDQ_REFINE_SIGMA_MIN_DOF &&
                       res->dof_translation >= MDQ_REFINE_SIGMA_MIN_DOF;
    /* cov_X = the (phi_x, rho_x) block of A = (J^T W J)^-1 at w = 1/v */
    double e[NP];
    for (int c = 0; c < 6; c++) {
        memset(e, 0, sizeof e);
        e[c] = 1.0;
        mdq_chol_solve(L, NP, e);
        for (int r = 0; r < 6; r++) res->cov_X[6 * r + c] = e[r];
    }
    res->sigma_rotation_rad = sqrt(res->cov_X[0] + res->cov_X[7] + res->cov_X[14]);
    res->sigma_translation = sqrt(res->cov_X[21] + res->cov_X[28] + res->cov_X[35]);
    if (!isfinite(res->sigma_rotation_rad) || !isfinite(res->sigma_translation))
        return MDQ_E_NONFINITE;
    return MDQ_OK;
}

/* One family's linear model moved to the new point: g += H d, ss += 2 g.d + d^T H d. */
static void inc_relin(const double *H, double *g, double *ss, const double *d)
{
    double a, qd, gn[NP];
    inc_move(H, g, d, &a, &qd);
    for (int p = 0; p < NP; p++) {
        gn[p] = g[p];
        for (int q = 0; q < NP; q++) gn[p] += up(H, p, q) * d[q];
    }
    memcpy(g, gn, sizeof gn);
    *ss = fmax(*ss + 2.0 * a + qd, 0.0);
}

mdq_status mdq_refine_inc_relinearise(mdq_refine_inc *inc, const double X[8], const double Y[8])
{
    if (!inc || !X || !Y) return MDQ_E_NULL;
    double x[8], y[8];
    mdq_status s = clean_dq(X, x);
    if (s == MDQ_OK) s = clean_dq(Y, y);
    if (s != MDQ_OK) return s;
    /* delta with X0 (+) delta = X, Y0 (+) delta = Y (right perturbations) */
    mdq_i_rt X0, Y0, X1, Y1;
    mdq_i_dq_to_rt(inc->X0, &X0);
    mdq_i_dq_to_rt(inc->Y0, &Y0);
    mdq_i_dq_to_rt(x, &X1);
    mdq_i_dq_to_rt(y, &Y1);
    double d[NP], Rd[9], u[3];
    mtm3(X0.R, X1.R, Rd);
    so3_log(Rd, d);
    for (int i = 0; i < 3; i++) u[i] = X1.t[i] - X0.t[i];
    mtv3(X0.R, u, d + 3);
    mtm3(Y0.R, Y1.R, Rd);
    so3_log(Rd, d + 6);
    for (int i = 0; i < 3; i++) u[i] = Y1.t[i] - Y0.t[i];
    mtv3(Y0.R, u, d + 9);
    /* the linear model moved to the new point: r <- r + J d, J kept */
    inc_relin(inc->H_rotation, inc->g_rotation, &inc->ss_rotation, d);
    inc_relin(inc->H_translation, inc->g_translation, &inc->ss_translation, d);
    inc_relin(inc->Hw_rotation, inc->gw_rotation, &inc->ssw_rotation, d);
    inc_relin(inc->Hw_translation, inc->gw_translation, &inc->ssw_translation, d);
    memcpy(inc->X0, x, sizeof x);
    memcpy(inc->Y0, y, sizeof y);
    return MDQ_OK;
}
