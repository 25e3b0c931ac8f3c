/* refine_scale.c - the camera scale s (t_C <- s t_C) as a nuisance parameter of the
   refinement (contract: refine.h, "camera scale"; derivation: docs/lib/refine.md). At a
   solution of mdq_refine_solve the joint (X, Y, s) normal equations add one row and column
   to the fit's 12x12 J^T W J; their Schur complement gives s's Gauss-Newton step, its
   variance and X's covariance with s free. */
#include "mdq_internal.h"

#define NP MDQ_I_NP

/* The scale's row of the joint normal equations over the inliers of det: h[p] = sum
   j_s^T W J_p, *hss = sum j_s^T W j_s, *gs = sum j_s^T W r, j_s = d r / d s = (0, K t_C),
   K = R_Y^T R_A R_X (refine_lm.c's residual; s enters as X->cs t_C). */
static void scale_row(const mdq_refine_buffer *b, const mdq_i_rt *X, const mdq_i_rt *Y,
                      const mdq_refine_detail *det, mdq_i_weights w, double h[NP], double *hss,
                      double *gs)
{
    double r[6], J[6 * NP];
    memset(h, 0, NP * sizeof *h);
    *hss = *gs = 0.0;
    for (int32_t i = 0; i < b->n; i++) {
        if (det[i].outlier) continue;
        const mdq_refine_sample *smp = &b->samples[i];
        double P[9], K[9], js[6] = {0.0, 0.0, 0.0}, wr, wt;
        mdq_i_residual(smp, X, Y, r, J);
        mm3(smp->R_a, X->R, P);
        mtm3(Y->R, P, K);
        mv3(K, smp->t_c, js + 3);
        if (w.mode != MDQ_I_UNWEIGHTED && smp->has_cov) {
            mdq_i_whiten(smp, w.kc, w.vr0, w.vt0, r, J);
            mdq_i_whiten(smp, w.kc, w.vr0, w.vt0, js, NULL);
        }
        sample_w(&w, smp, &wr, &wt);
        for (int k = 0; k < 6; k++) {
            double a = (k < 3 ? wr : wt) * js[k];
            *hss += a * js[k];
            *gs += a * r[k];
            for (int p = 0; p < NP; p++) h[p] += a * J[NP * k + p];
        }
    }
}

/* mdq_refine_scale with the gauge row pr of a four-axis fit in the normal equations (NULL:
   none) and gv, the variance gauge_outputs (refine_4dof.c) added to the trace of cov_X's
   translation block (the measurement's sigma^2; not the fit's, so not in the inflation). The
   gauge row fixes a direction no residual sees, so s's information is the same with it:
   only the variation of the camera translations across the stations fixes s. */
static mdq_status scale_step(const mdq_refine_buffer *buf, const mdq_refine_options *opt,
                             const mdq_refine_result *res, const mdq_refine_detail *detail,
                             const mdq_i_prior *pr, double gv, mdq_refine_scale_result *out)
{
    mdq_refine_options def;
    if (!buf || !buf->samples || !res || !detail || !out) return MDQ_E_NULL;
    if (!opt) {
        mdq_refine_options_default(&def);
        opt = &def;
    }
    if (!res->sigma_valid || !(opt->camera_scale > 0.0) || !isfinite(opt->camera_scale) ||
        !(res->noise_rotation_rad > 0.0) || !(res->noise_translation > 0.0))
        return MDQ_E_RANGE;
    mdq_i_rt X, Y;
    mdq_i_dq_to_rt(res->X, &X);
    mdq_i_dq_to_rt(res->Y, &Y);
    X.cs = opt->camera_scale;
    mdq_i_weights w = mdq_i_result_weights(res);
    w.prior = pr;
    double H[NP * NP], g[NP], hs[NP], hss, gs, bx[NP], gx[NP];
    mdq_i_evaluate(buf, &X, &Y, detail, w, H, g, NULL);
    scale_row(buf, &X, &Y, detail, w, hs, &hss, &gs);
    if (!mdq_chol(H, NP)) return MDQ_E_DEGENERATE;
    memcpy(bx, hs, sizeof bx);
    memcpy(gx, g, sizeof gx);
    mdq_chol_solve(H, NP, bx); /* H^-1 h_xs */
    mdq_chol_solve(H, NP, gx); /* H^-1 g (~0 at the solution) */
    double S = hss, gr = gs;   /* Schur complement and reduced gradient */
    for (int p = 0; p < NP; p++) {
        S -= hs[p] * bx[p];
        gr -= hs[p] * gx[p];
    }
    if (!(S > 1e-12 * hss) || !(hss > 0.0)) return MDQ_E_DEGENERATE;
    double ds = -gr / S;
    /* the fit's error bars scale its 12x12 inverse (dof, repeated stations, common terms):
       the same factor, measured on X's translation block, on the scale's variance */
    double tr_a = 0.0, e[NP];
    for (int c = 3; c < 6; c++) {
        memset(e, 0, sizeof e);
        e[c] = 1.0;
        mdq_chol_solve(H, NP, e);
        tr_a += e[c];
    }
    double tr_c = res->cov_X[21] + res->cov_X[28] + res->cov_X[35] - gv;
    double infl = tr_a > 0.0 && tr_c > 0.0 ? tr_c / tr_a : 1.0, vs = infl / S;
    memset(out, 0, sizeof *out);
    out->camera_scale = opt->camera_scale + ds;
    out->camera_scale_sigma = sqrt(vs);
    double sr = 0.0, st = 0.0;
    for (int k = 0; k < 6; k++) {
        double dx = -(gx[k] + bx[k] * ds); /* the joint step's X part */
        out->dX_ds[k] = -bx[k];
        (k < 3 ? &sr : &st)[0] += dx * dx;
    }
    out->shift_rotation_rad = sqrt(sr);
    out->shift_translation = sqrt(st);
    for (int r = 0; r < 6; r++) /* [H_joint^-1]_XX = H^-1 + b b^T / S */
        for (int c = 0; c < 6; c++)
            out->cov_X[6 * r + c] = res->cov_X[6 * r + c] + vs * bx[r] * bx[c];
    if (!(out->camera_scale > 0.0) || !finite_n(out->cov_X, 36) || !isfinite(vs))
        return MDQ_E_NONFINITE;
    return MDQ_OK;
}

mdq_status mdq_refine_scale(const mdq_refine_buffer *buf, const mdq_refine_options *opt,
                            const mdq_refine_result *res, const mdq_refine_detail *detail,
                            mdq_refine_scale_result *out)
{
    return scale_step(buf, opt, res, detail, NULL, 0.0, out);
}

mdq_status mdq_refine_scale_4dof(const mdq_refine_buffer *buf, const mdq_refine_options *opt,
                                 const mdq_refine_gauge *gauge, const mdq_refine_result *res,
                                 const mdq_refine_detail *detail, mdq_refine_scale_result *out)
{
    mdq_i_prior pr;
    double gv;
    if (!buf || !buf->samples || !res || !detail || !out) return MDQ_E_NULL;
    if (res->dof != 4) return MDQ_E_RANGE;
    mdq_status s = mdq_i_4dof_prior(buf, gauge, res->rotation_axis, &pr, &gv);
    return s != MDQ_OK ? s : scale_step(buf, opt, res, detail, &pr, gv, out);
}

/* Rotation angle (rad) and translation distance of two unit dual quaternions' poses. */
static void pose_diff(const double a[8], const double b[8], double *rot, double *trans)
{
    mdq_i_rt A, B;
    double D[9], wv[3], d[3];
    mdq_i_dq_to_rt(a, &A);
    mdq_i_dq_to_rt(b, &B);
    mtm3(A.R, B.R, D);
    so3_log(D, wv);
    for (int k = 0; k < 3; k++) d[k] = A.t[k] - B.t[k];
    *rot = sqrt(dot3(wv, wv));
    *trans = sqrt(dot3(d, d));
}

/* The solve (six-axis: gauge unused; four: mdq_refine_solve_4dof) and its scale step. */
static mdq_status solve_at(const mdq_refine_buffer *buf, const mdq_refine_options *o, int four,
                           const mdq_refine_gauge *gauge, mdq_refine_result *res,
                           mdq_refine_detail *detail)
{
    mdq_status s = four ? mdq_refine_solve_4dof(buf, o, gauge, res, detail)
                        : mdq_refine_solve(buf, o, res, detail);
    if (s == MDQ_OK && four) res->camera_scale = o->camera_scale;
    return s;
}

static mdq_status step_at(const mdq_refine_buffer *buf, const mdq_refine_options *o, int four,
                          const mdq_refine_gauge *gauge, const mdq_refine_result *res,
                          const mdq_refine_detail *detail, mdq_refine_scale_result *step)
{
    return four ? mdq_refine_scale_4dof(buf, o, gauge, res, detail, step)
                : mdq_refine_scale(buf, o, res, detail, step);
}

/* mdq_refine_solve_scale and its four-axis twin (four: the gauge row, gauge nullable). */
static mdq_status solve_scale(const mdq_refine_buffer *buf, const mdq_refine_options *opt, int four,
                              const mdq_refine_gauge *gauge, mdq_refine_result *res,
                              mdq_refine_detail *detail, mdq_refine_scale_result *sc)
{
    mdq_refine_options o;
    mdq_refine_scale_result step;
    double X0[8];
    mdq_status s;
    if (!buf || !res || !detail) return MDQ_E_NULL;
    if (opt) o = *opt;
    else mdq_refine_options_default(&o);
    if ((s = solve_at(buf, &o, four, gauge, res, detail)) != MDQ_OK) return s;
    if (!res->sigma_valid) return MDQ_OK; /* no error bars: nothing to weigh s against */
    memcpy(X0, res->X, sizeof X0);
    for (int round = 0;; round++) {
        if ((s = step_at(buf, &o, four, gauge, res, detail, &step)) != MDQ_OK) return s;
        double ds = step.camera_scale - o.camera_scale;
        if (fabs(ds) < MDQ_REFINE_SCALE_CONVERGED * step.camera_scale_sigma ||
            round >= MDQ_REFINE_SCALE_MAX_ROUNDS)
            break;
        o.camera_scale = step.camera_scale;
        if ((s = solve_at(buf, &o, four, gauge, res, detail)) != MDQ_OK) return s;
        if (!res->sigma_valid) return MDQ_E_DEGENERATE; /* lost its error bars on the way */
    }
    res->camera_scale = o.camera_scale;
    res->camera_scale_sigma = step.camera_scale_sigma;
    memcpy(res->cov_X, step.cov_X, sizeof res->cov_X);
    res->sigma_rotation_rad = sqrt(res->cov_X[0] + res->cov_X[7] + res->cov_X[14]);
    res->sigma_translation = sqrt(res->cov_X[21] + res->cov_X[28] + res->cov_X[35]);
    if (sc) {
        *sc = step;
        sc->camera_scale = o.camera_scale;
        pose_diff(X0, res->X, &sc->shift_rotation_rad, &sc->shift_translation);
    }
    return MDQ_OK;
}

mdq_status mdq_refine_solve_scale(const mdq_refine_buffer *buf, const mdq_refine_options *opt,
                                  mdq_refine_result *res, mdq_refine_detail *detail,
                                  mdq_refine_scale_result *sc)
{
    return solve_scale(buf, opt, 0, NULL, res, detail, sc);
}

mdq_status mdq_refine_solve_scale_4dof(const mdq_refine_buffer *buf, const mdq_refine_options *opt,
                                       const mdq_refine_gauge *gauge, mdq_refine_result *res,
                                       mdq_refine_detail *detail, mdq_refine_scale_result *sc)
{
    return solve_scale(buf, opt, 1, gauge, res, detail, sc);
}
