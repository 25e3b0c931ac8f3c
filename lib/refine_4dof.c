/* refine_4dof.c - four-axis robots (every robot rotation about one axis a): the gauge-fixed
   start and mdq_refine_solve_4dof (the axis: refine_axis.c; contract: refine.h;
   geometry, gauge and the detection line: docs/lib/refine.md "Four-axis"). The fit itself is
   mdq_refine_solve's (refine_robust.c, refine_noise.c) with a gauge row (refine_lm.c). */
#include "mdq_internal.h"

#define NP MDQ_I_NP
#define PI 3.14159265358979323846

#define PRIOR_REL 1e4    /* gauge row weight / the largest rho diagonal of J^T W J */
#define START_GRID 720   /* psi grid of the start (0.5 degree) */
#define START_FLAT 1e-10 /* f(psi) range below this share of its maximum: psi undetermined */

/* ------------------------------------------------------------------ start -- */

/* X's axis beta and Y's gamma (R_A,i beta = gamma for every i): eye-to-hand beta = a (base),
   gamma = the tool axis R_ee^T a; eye-in-hand beta = the tool axis, gamma = a. */
static void frame_axes(const mdq_refine_buffer *b, const double a[3], double beta[3],
                       double gamma[3])
{
    int eih = b->setup == MDQ_EYE_IN_HAND;
    double *known = eih ? gamma : beta, *mean = eih ? beta : gamma;
    memcpy(known, a, 3 * sizeof *a);
    memset(mean, 0, 3 * sizeof *mean);
    for (int32_t i = 0; i < b->n; i++) {
        double v[3];
        if (eih) mtv3(b->samples[i].R_a, a, v);
        else mv3(b->samples[i].R_a, a, v);
        for (int k = 0; k < 3; k++) mean[k] += v[k];
    }
    double nm = sqrt(dot3(mean, mean));
    for (int k = 0; k < 3; k++) mean[k] /= nm;
}

/* vee of the skew part of R: sin(angle) times the axis. */
static void skew_vee(const double R[9], double v[3])
{
    v[0] = 0.5 * (R[7] - R[5]);
    v[1] = 0.5 * (R[2] - R[6]);
    v[2] = 0.5 * (R[3] - R[1]);
}

/* The camera-frame axis b (R_X b = beta): sum over the pairs (i, 0) and (i, i - 1) of
   s v, s = beta . vee(R_A,i^T R_A,j) (the robot's sin angle), v = vee(R_C,i R_C,j^T) = s b
   (no wrap at half turns). 0 when the robot does not rotate. */
static int camera_axis(const mdq_refine_buffer *b, const double beta[3], double bc[3])
{
    double ss = 0.0;
    memset(bc, 0, 3 * sizeof *bc);
    for (int32_t i = 1; i < b->n; i++)
        for (int p = 0; p < 2; p++) {
            const mdq_refine_sample *x = &b->samples[i], *y = &b->samples[p ? i - 1 : 0];
            double Ra[9], Rc[9], va[3], vc[3];
            if (p && i == 1) continue;
            mtm3(x->R_a, y->R_a, Ra);
            for (int r = 0; r < 3; r++)
                for (int c = 0; c < 3; c++) Rc[3 * r + c] = dot3(x->R_c + 3 * r, y->R_c + 3 * c);
            skew_vee(Ra, va);
            skew_vee(Rc, vc);
            double s = dot3(beta, va);
            ss += s * s;
            for (int k = 0; k < 3; k++) bc[k] += s * vc[k];
        }
    double sum = sqrt(dot3(bc, bc));
    if (!(ss > 1e-24) || !(sum > 0.0)) return 0;
    for (int k = 0; k < 3; k++) bc[k] /= sum;
    return 1;
}

/* The least-squares translation problem of the start at psi (R_X = Rot(beta, psi) R0):
   e_i = R_A (c p + s q + beta (beta . u) + t_X) + t_A - t_Y, u = R0 t_C, p = u - beta (beta . u),
   q = beta x u, z = (c, s, t_X, t_Y): N = sum G^T G, g = sum G^T h, c0 = sum |h|^2, plus the
   gauge row w (u_p . t_P - value)^2. */
static void start_normal(const mdq_refine_buffer *b, const double R0[9], const double beta[3],
                         const mdq_i_prior *pr, double N[64], double g[8], double *c0)
{
    memset(N, 0, 64 * sizeof *N);
    memset(g, 0, 8 * sizeof *g);
    *c0 = 0.0;
    for (int32_t i = 0; i < b->n; i++) {
        const mdq_refine_sample *s = &b->samples[i];
        double u[3], p[3], q[3], G[24], h[3], rb[3];
        mv3(R0, s->t_c, u);
        double ub = dot3(beta, u);
        for (int k = 0; k < 3; k++) p[k] = u[k] - beta[k] * ub;
        q[0] = beta[1] * u[2] - beta[2] * u[1];
        q[1] = beta[2] * u[0] - beta[0] * u[2];
        q[2] = beta[0] * u[1] - beta[1] * u[0];
        double Gp[3], Gq[3];
        mv3(s->R_a, p, Gp);
        mv3(s->R_a, q, Gq);
        mv3(s->R_a, beta, rb);
        for (int r = 0; r < 3; r++) {
            G[8 * r] = Gp[r];
            G[8 * r + 1] = Gq[r];
            for (int c = 0; c < 3; c++) {
                G[8 * r + 2 + c] = s->R_a[3 * r + c];
                G[8 * r + 5 + c] = r == c ? -1.0 : 0.0;
            }
            h[r] = rb[r] * ub + s->t_a[r];
        }
        for (int r = 0; r < 8; r++) {
            for (int c = 0; c < 8; c++)
                N[8 * r + c] += G[r] * G[c] + G[8 + r] * G[8 + c] + G[16 + r] * G[16 + c];
            g[r] += G[r] * h[0] + G[8 + r] * h[1] + G[16 + r] * h[2];
        }
        *c0 += dot3(h, h);
    }
    int o = pr->on_y ? 5 : 2;
    double w = 1e3 * b->n;
    for (int r = 0; r < 3; r++) {
        g[o + r] -= w * pr->u[r] * pr->value;
        for (int c = 0; c < 3; c++) N[8 * (o + r) + o + c] += w * pr->u[r] * pr->u[c];
    }
    *c0 += w * pr->value * pr->value;
}

/* f(psi) = [c s] Q [c s]^T + 2 q . [c s] + k. */
static double start_f(const double Q[4], const double q[2], double k, double psi)
{
    double c = cos(psi), s = sin(psi);
    return Q[0] * c * c + 2.0 * Q[1] * c * s + Q[3] * s * s + 2.0 * (q[0] * c + q[1] * s) + k;
}

/* psi minimising f over a grid, then golden-section within one step; 0 when f is flat (the
   translations do not pick the rotation about the axis). */
static int start_psi(const double Q[4], const double q[2], double k, double *psi)
{
    double best = INFINITY, worst = -INFINITY, step = 2.0 * PI / START_GRID;
    for (int i = 0; i < START_GRID; i++) {
        double f = start_f(Q, q, k, i * step);
        if (f < best) {
            best = f;
            *psi = i * step;
        }
        worst = fmax(worst, f);
    }
    if (!(worst - best > START_FLAT * fabs(worst))) return 0;
    double lo = *psi - step, hi = *psi + step, gr = 0.5 * (sqrt(5.0) - 1.0);
    for (int it = 0; it < 60; it++) {
        double x1 = hi - gr * (hi - lo), x2 = lo + gr * (hi - lo);
        if (start_f(Q, q, k, x1) < start_f(Q, q, k, x2)) hi = x2;
        else lo = x1;
    }
    *psi = 0.5 * (lo + hi);
    return 1;
}

/* The gauge-fixed start (docs/lib/refine.md, Four-axis): R_X = Rot(beta, psi) R0 with R0 the
   least rotation taking the camera axis to beta, psi and t_X from the translations (the
   least-squares problem of start_normal, t eliminated), the gauge row holding. */
MDQ_NOINLINE
static mdq_status start_4dof(const mdq_refine_buffer *b, const double beta[3],
                             const mdq_i_prior *pr, double x0[8])
{
    double bc[3], x[3], R0[9], N[64], g[8], c0, T[36], M[12], m6[6], Q[4], q[2], k;
    if (!camera_axis(b, beta, bc)) return MDQ_E_DEGENERATE;
    x[0] = bc[1] * beta[2] - bc[2] * beta[1];
    x[1] = bc[2] * beta[0] - bc[0] * beta[2];
    x[2] = bc[0] * beta[1] - bc[1] * beta[0];
    double sn = sqrt(dot3(x, x)), ang = atan2(sn, dot3(bc, beta));
    if (sn < 1e-12) { /* parallel or opposite: any axis perpendicular to beta */
        double e[3] = {fabs(beta[0]) < 0.9 ? 1.0 : 0.0, fabs(beta[0]) < 0.9 ? 0.0 : 1.0, 0.0};
        x[0] = e[1] * beta[2] - e[2] * beta[1];
        x[1] = e[2] * beta[0] - e[0] * beta[2];
        x[2] = e[0] * beta[1] - e[1] * beta[0];
        sn = sqrt(dot3(x, x));
    }
    for (int i = 0; i < 3; i++) x[i] *= ang / sn;
    so3_exp(x, R0);
    start_normal(b, R0, beta, pr, N, g, &c0);
    for (int r = 0; r < 6; r++)
        for (int c = 0; c < 6; c++) T[6 * r + c] = N[8 * (r + 2) + c + 2];
    if (!mdq_chol(T, 6)) return MDQ_E_DEGENERATE;
    for (int r = 0; r < 6; r++) {
        m6[r] = g[r + 2];
        M[r] = N[8 * (r + 2)];
        M[6 + r] = N[8 * (r + 2) + 1];
    }
    mdq_chol_solve(T, 6, m6);
    mdq_chol_solve(T, 6, M);
    mdq_chol_solve(T, 6, M + 6);
    k = c0;
    for (int a = 0; a < 2; a++) {
        q[a] = g[a];
        for (int r = 0; r < 6; r++) q[a] -= N[8 * (r + 2) + a] * m6[r];
        for (int c = 0; c < 2; c++) {
            Q[2 * a + c] = N[8 * a + c];
            for (int r = 0; r < 6; r++) Q[2 * a + c] -= N[8 * (r + 2) + a] * M[6 * c + r];
        }
    }
    for (int r = 0; r < 6; r++) k -= g[r + 2] * m6[r];
    double psi = 0.0;
    if (!start_psi(Q, q, k, &psi)) return MDQ_E_DEGENERATE;
    double c = cos(psi), s = sin(psi), w[3] = {psi * beta[0], psi * beta[1], psi * beta[2]}, Rp[9];
    mdq_i_rt X;
    so3_exp(w, Rp);
    mm3(Rp, R0, X.R);
    for (int r = 0; r < 3; r++) X.t[r] = -(M[r] * c + M[6 + r] * s + m6[r]);
    return mdq_i_rt_to_dq(&X, x0);
}

/* ---------------------------------------------------------------- solve -- */

static mdq_status check_gauge(const mdq_refine_buffer *b, const mdq_refine_gauge *g)
{
    if (g->fix != MDQ_REFINE_FIX_NONE && g->fix != MDQ_REFINE_FIX_X_AXIS &&
        g->fix != MDQ_REFINE_FIX_Y_AXIS && g->fix != MDQ_REFINE_FIX_TOUCH)
        return MDQ_E_RANGE; /* (an enum may be unsigned: no range comparison) */
    if (!isfinite(g->sigma) || g->sigma < 0.0 || !isfinite(g->value)) return MDQ_E_RANGE;
    if (g->fix == MDQ_REFINE_FIX_TOUCH && (b->setup != MDQ_EYE_IN_HAND || !finite_n(g->touch, 3)))
        return MDQ_E_RANGE;
    return MDQ_OK;
}

/* The fixed component, the axis components, cov_X with the measurement's sigma along the
   gauge direction (X's translation along beta: n_X = (0, R_X^T beta)) and the touch check. */
MDQ_NOINLINE
static mdq_status gauge_outputs(const mdq_refine_buffer *b, const mdq_i_fit *f,
                                const mdq_refine_detail *det, const mdq_refine_gauge *g,
                                const double beta[3], const double gamma[3], mdq_refine_result *res)
{
    double nx[3];
    res->x_axis_component = dot3(beta, f->X.t);
    res->y_axis_component = dot3(gamma, f->Y.t);
    mtv3(f->X.R, beta, nx);
    if (res->sigma_valid) {
        double s2 = g->fix == MDQ_REFINE_FIX_NONE ? 0.0 : g->sigma * g->sigma;
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++) res->cov_X[6 * (r + 3) + c + 3] += s2 * nx[r] * nx[c];
        res->sigma_translation = sqrt(res->cov_X[21] + res->cov_X[28] + res->cov_X[35]);
    }
    if (g->fix != MDQ_REFINE_FIX_TOUCH) return MDQ_OK;
    /* Y's origin against the touch, perpendicular to a (= gamma, eye-in-hand) */
    double d[3], L[NP * NP], gg[NP], C[9], e[NP];
    for (int k = 0; k < 3; k++) d[k] = f->Y.t[k] - g->touch[k];
    double da = dot3(d, gamma);
    for (int k = 0; k < 3; k++) d[k] -= da * gamma[k];
    res->touch_disagreement = sqrt(dot3(d, d));
    mdq_i_weights w = {1.0 / f->vr, 1.0 / f->vt, 0.0,      f->mode, 1.0,
                       1.0,         f->rv[0],    f->rv[1], f->kc,   f->prior};
    mdq_i_evaluate(b, &f->X, &f->Y, det, w, L, gg, NULL);
    if (!mdq_chol(L, NP)) return MDQ_E_DEGENERATE;
    for (int c = 0; c < 3; c++) { /* cov(rho_y) -> cov(t_Y) = R_Y cov R_Y^T */
        memset(e, 0, sizeof e);
        e[9 + c] = 1.0;
        mdq_chol_solve(L, NP, e);
        for (int r = 0; r < 3; r++) C[3 * r + c] = e[9 + r];
    }
    double RC[9], CY[9];
    mm3(f->Y.R, C, RC);
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) CY[3 * r + c] = dot3(RC + 3 * r, f->Y.R + 3 * c);
    double tr = CY[0] + CY[4] + CY[8], ga[3]; /* trace perpendicular to gamma */
    mv3(CY, gamma, ga);
    tr -= dot3(gamma, ga);
    res->touch_disagreement_sigma = sqrt(fmax(tr, 0.0) + 2.0 * g->sigma * g->sigma);
    return MDQ_OK;
}

/* Residual summaries and the poses into res, as mdq_refine_solve fills them. */
static mdq_status fill_fit(const mdq_refine_buffer *b, const mdq_i_fit *f, mdq_refine_detail *det,
                           mdq_refine_result *res)
{
    double sr = 0.0, st = 0.0;
    res->iterations = f->iterations;
    res->reweights = f->reweights;
    res->weighted = f->mode != MDQ_I_UNWEIGHTED;
    mdq_i_all_residuals(b, &f->X, &f->Y, det);
    for (int32_t i = 0; i < b->n; i++) {
        if (det[i].outlier) {
            res->n_outliers++;
            continue;
        }
        res->n_inliers++;
        sr += det[i].rotation_rad * det[i].rotation_rad;
        st += det[i].translation * det[i].translation;
    }
    res->rms_rotation_rad = sqrt(sr / res->n_inliers);
    res->rms_translation = sqrt(st / res->n_inliers);
    mdq_status s = mdq_i_rt_to_dq(&f->X, res->X);
    return s != MDQ_OK ? s : mdq_i_rt_to_dq(&f->Y, res->Y);
}

/* The fit from res->X_closed_form with the gauge row pr, its error bars and the four-axis
   outputs. Out of line: the fit is off the frame of the start. */
MDQ_NOINLINE
static mdq_status fit_4dof(const mdq_refine_buffer *buf, const mdq_refine_options *opt,
                           const mdq_refine_gauge *gauge, const mdq_i_prior *pr,
                           const double beta[3], const double gamma[3], mdq_refine_result *res,
                           mdq_refine_detail *detail)
{
    mdq_status s;
    double scale = 0.0; /* RMS |t_C| for the translation floor, as mdq_refine_solve */
    for (int32_t i = 0; i < buf->n; i++) scale += dot3(buf->samples[i].t_c, buf->samples[i].t_c);
    scale = sqrt(scale / buf->n);
    double floor_t = MDQ_REFINE_NOISE_FLOOR * (scale > 0.0 ? scale : 1.0);
    mdq_i_fit f;
    if ((s = mdq_i_refine_from_prior(buf, opt, res->X_closed_form, floor_t, pr, detail, &f)) !=
            MDQ_OK ||
        (s = mdq_i_error_bars(buf, &f, detail, floor_t, res)) != MDQ_OK ||
        (s = mdq_i_repeat_bars(buf, &f, detail, res)) != MDQ_OK)
        return s;
    res->observability = MDQ_REFINE_OBSERVABLE;
    res->message = gauge->fix == MDQ_REFINE_FIX_NONE
                     ? "partial: four-axis robot, Y's translation along the axis set to 0 (no "
                       "measurement)"
                     : "four-axis robot: the translation along the axis fixed by the measurement";
    if ((s = gauge_outputs(buf, &f, detail, gauge, beta, gamma, res)) != MDQ_OK) return s;
    return fill_fit(buf, &f, detail, res);
}

/* The gauge row of gauge (FIX_NONE: Y's component 0) on the frame axes beta, gamma. */
static void gauge_prior(const mdq_refine_gauge *gauge, const double beta[3], const double gamma[3],
                        mdq_i_prior *pr)
{
    *pr = (mdq_i_prior){gauge->fix != MDQ_REFINE_FIX_X_AXIS, {0, 0, 0}, gauge->value, PRIOR_REL};
    memcpy(pr->u, pr->on_y ? gamma : beta, sizeof pr->u);
    if (gauge->fix == MDQ_REFINE_FIX_NONE) pr->value = 0.0;
    if (gauge->fix == MDQ_REFINE_FIX_TOUCH) pr->value = dot3(gamma, gauge->touch);
}

mdq_status mdq_i_4dof_prior(const mdq_refine_buffer *b, const mdq_refine_gauge *gauge,
                            const double axis[3], mdq_i_prior *pr, double *gv)
{
    mdq_refine_gauge none = {MDQ_REFINE_FIX_NONE, 0.0, {0.0, 0.0, 0.0}, 0.0};
    double beta[3], gamma[3];
    if (!gauge) gauge = &none;
    if (check_gauge(b, gauge) != MDQ_OK || !finite_n(axis, 3) || !(dot3(axis, axis) > 0.5))
        return MDQ_E_RANGE;
    frame_axes(b, axis, beta, gamma);
    gauge_prior(gauge, beta, gamma, pr);
    *gv = gauge->fix == MDQ_REFINE_FIX_NONE ? 0.0 : gauge->sigma * gauge->sigma;
    return MDQ_OK;
}

mdq_status mdq_refine_solve_4dof(const mdq_refine_buffer *buf, const mdq_refine_options *opt,
                                 const mdq_refine_gauge *gauge, mdq_refine_result *res,
                                 mdq_refine_detail *detail)
{
    mdq_refine_options def;
    mdq_refine_gauge none = {MDQ_REFINE_FIX_NONE, 0.0, {0.0, 0.0, 0.0}, 0.0};
    mdq_status s;
    double axis[3], beta[3], gamma[3];
    if (!buf || !buf->samples || !res || !detail) return MDQ_E_NULL;
    if (!opt) {
        mdq_refine_options_default(&def);
        opt = &def;
    }
    if (!gauge) gauge = &none;
    if (opt->max_iterations < 1 || opt->max_reweights < 0 || !(opt->outlier_threshold >= 0.0) ||
        !(opt->tolerance >= 0.0) || check_gauge(buf, gauge) != MDQ_OK)
        return MDQ_E_RANGE;
    if (buf->n < 3) return MDQ_E_TOO_FEW;
    memset(res, 0, sizeof *res);
    res->n_samples = buf->n;
    for (int32_t i = 0; i < buf->n; i++) res->n_cov += buf->samples[i].has_cov != 0;
    if ((s = mdq_i_observe(buf, res, axis)) != MDQ_OK) return s;
    memset(res->suggested_axis, 0, sizeof res->suggested_axis);
    if ((s = mdq_i_axis_fields(buf, res)) != MDQ_OK) {
        res->message = "degenerate: the robot does not rotate";
        return s;
    }
    res->fixed_by = gauge->fix;
    frame_axes(buf, res->rotation_axis, beta, gamma);
    mdq_i_prior pr;
    gauge_prior(gauge, beta, gamma, &pr);
    res->fixed_value = pr.value;
    res->observability = MDQ_REFINE_DEGENERATE;
    res->message = "degenerate: the rotation angles and translations do not determine the "
                   "rotation about the axis";
    if ((s = start_4dof(buf, beta, &pr, res->X_closed_form)) != MDQ_OK) return s;

    return fit_4dof(buf, opt, gauge, &pr, beta, gamma, res, detail);
}
