/* refine.c - maximum-likelihood X, Y under the absolute-pose model (contract: mdq.h). */
#include "mdq_internal.h"

#define NP MDQ_I_NP

/* --------------------------------------------------------- observability -- */

static double qdot(const double *p, const double *q) /* |p.q| = cos(angle between / 2) */
{
    return fabs(dot4(p, q));
}

/* Robot-frame rotation of sample i, R_robot_ee. */
static void robot_q(const mdq_refine_buffer *b, int32_t i, double q[4])
{
    memcpy(q, b->samples[i].T_robot_ee, 4 * sizeof *q);
}

MDQ_NOINLINE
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
    q_to_R(qm, Rm);
    for (int32_t i = 0; i < n; i++) {           /* w_i = Log(R_i R_m^T), scatter about wbar */
        double q[4], R[9], D[9], w[3];
        robot_q(b, i, q);
        q_to_R(q, R);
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
    memset(res->suggested_axis, 0, sizeof res->suggested_axis);
    mdq_observability_classify(e, mx, 0.0, &res->observability, &res->message);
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

/* The whitening factor of cov (mdq.h, Weighted samples) at the camera rotation R_c. */
static mdq_status cov_white(const double R_c[9], const double cov[21], float out[21])
{
    double S[36] = {0.0}, T[36], B[9], Q[9]; /* S: every entry set below (cppcheck cannot see it) */
    for (int i = 0, k = 0; i < 6; i++)
        for (int j = i; j < 6; j++, k++) {
            if (!isfinite(cov[k])) return MDQ_E_NONFINITE;
            S[6 * i + j] = cov[k];
            S[6 * j + i] = cov[k];
        }
    for (int a = 0; a < 2; a++)                 /* T = G S G^T: block ab = R^T S_ab R */
        for (int bb = 0; bb < 2; bb++) {
            for (int i = 0; i < 3; i++)
                for (int j = 0; j < 3; j++) B[3 * i + j] = S[6 * (3 * a + i) + 3 * bb + j];
            mtm3(R_c, B, Q);
            mm3(Q, R_c, B);
            for (int i = 0; i < 3; i++)
                for (int j = 0; j < 3; j++) T[6 * (3 * a + i) + 3 * bb + j] = B[3 * i + j];
        }
    double dg[6];
    for (int i = 0; i < 6; i++) dg[i] = T[7 * i];
    if (!mdq_chol(T, 6)) return MDQ_E_RANGE;
    for (int i = 0; i < 6; i++)                 /* numerically singular */
        if (!(T[7 * i] * T[7 * i] > 1e-12 * dg[i])) return MDQ_E_RANGE;
    for (int c = 0; c < 6; c++) {               /* column c of L^-1 by forward substitution */
        double x[6] = {0, 0, 0, 0, 0, 0};
        for (int i = c; i < 6; i++) {
            double a = i == c ? 1.0 : 0.0;
            for (int k = c; k < i; k++) a -= T[6 * i + k] * x[k];
            x[i] = a / T[7 * i];
            float fv = (float)x[i];
            if (!isfinite(fv) || (i == c && !(fv > 0.0f))) return MDQ_E_RANGE;
            out[i * (i + 1) / 2 + c] = fv;
        }
    }
    return MDQ_OK;
}

mdq_status mdq_refine_add(mdq_refine_buffer *buf, const double T_robot_ee[8],
                          const double T_cam_target[8])
{
    return mdq_refine_add_cov(buf, T_robot_ee, T_cam_target, NULL);
}

mdq_status mdq_refine_add_cov(mdq_refine_buffer *buf, const double T_robot_ee[8],
                              const double T_cam_target[8], const double cov[21])
{
    mdq_refine_sample s;
    mdq_status st;
    mdq_i_rt e, c;
    if (!buf || !buf->samples || !T_robot_ee || !T_cam_target) return MDQ_E_NULL;
    memset(s.white, 0, sizeof s.white);
    s.has_cov = 0;
    if ((st = clean_dq(T_robot_ee, s.T_robot_ee)) != MDQ_OK ||
        (st = clean_dq(T_cam_target, s.T_cam_target)) != MDQ_OK)
        return st;
    if (buf->n >= buf->capacity) return MDQ_E_FULL;
    mdq_i_dq_to_rt(s.T_robot_ee, &e);
    mdq_i_dq_to_rt(s.T_cam_target, &c);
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
    if (cov) {
        if ((st = cov_white(s.R_c, cov, s.white)) != MDQ_OK) return st;
        s.has_cov = 1;
    }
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

/* Two-stage start without the gap test (paper steps 1, 2 on the accumulated normal matrix):
   q = eigenvector of the smallest eigenvalue of K11 = T11'T11,
   q' = - sum_{k>=1} v_k (v_k' C^T q) / l_k with C = T21'T11 (q . q' = 0). */
MDQ_NOINLINE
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

/* Rotation angle and translation distance between two poses. */
static void rt_diff(const mdq_i_rt *a, const mdq_i_rt *b, double *rot, double *trans)
{
    double D[9], w[3], d[3];
    mtm3(a->R, b->R, D);
    so3_log(D, w);
    for (int k = 0; k < 3; k++) d[k] = a->t[k] - b->t[k];
    *rot = sqrt(dot3(w, w));
    *trans = sqrt(dot3(d, d));
}

/* Step 1 of mdq_refine_solve: the closed form on every sample (mdq_he_solve) into
   res->X_closed_form and res->sign_fit_ratio, its runner-up sign choice into alt when it
   reports ambiguous (*amb = 1). When only its gap test fails while the robot rotations span
   two axes, the unchecked two-stage estimate (weak data). Out of line so that its
   accumulator is off the stack during the LM. */
MDQ_NOINLINE
static mdq_status closed_form(const mdq_refine_buffer *buf, mdq_refine_result *res,
                              const double axis[3], double alt[8], int *amb)
{
    mdq_he_state st;
    mdq_he_result hr;
    mdq_status s;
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
        hr.ambiguous = 0;
        res->observability = MDQ_REFINE_WEAK;
        res->message = "weak: the closed form finds X barely observable (small, noisy "
                       "rotations); rotate further, e.g. about suggested_axis";
        memcpy(res->suggested_axis, axis, 3 * sizeof *axis);
    }
    if (s == MDQ_E_DEGENERATE) {
        res->observability = MDQ_REFINE_DEGENERATE;
        res->message = "degenerate: rotation axes do not make X observable; rotate about "
                       "suggested_axis";
        memcpy(res->suggested_axis, axis, 3 * sizeof *axis);
    }
    if (s != MDQ_OK) return s;
    memcpy(res->X_closed_form, hr.dq, sizeof hr.dq);
    res->sign_fit_ratio = hr.sign_fit_ratio;
    *amb = hr.ambiguous != 0;
    memcpy(alt, hr.dq_alternative, sizeof hr.dq_alternative);
    return MDQ_OK;
}

/* Out of line: its two fits stay off the stack of the closed-form start (mdq_refine_solve). */
MDQ_NOINLINE
static mdq_status refine_and_bars(const mdq_refine_buffer *buf, const mdq_refine_options *opt,
                                  mdq_refine_result *res, mdq_refine_detail *detail,
                                  const double x_alt[8], int amb)
{
    mdq_status s;
    double scale = 0.0;                         /* RMS |t_C| for the translation floor */
    for (int32_t i = 0; i < buf->n; i++) scale += dot3(buf->samples[i].t_c, buf->samples[i].t_c);
    scale = sqrt(scale / buf->n);
    if (!(scale > 0.0)) scale = 1.0;
    double floor_t = MDQ_REFINE_NOISE_FLOOR * scale;

    /* 2, 3. refine from the closed form, with its error bars. When its sign choice was
       ambiguous, also from the runner-up: keep the lower cost, both costs measured over
       the kept fit's inliers with its unbiased variances; ambiguous when the two refined
       X are distinct and the other's cost is less than MDQ_REFINE_AMBIGUOUS_DCOST higher */
    mdq_i_fit f, alt;
    int have_alt = 0;
    if (amb) have_alt = mdq_i_refine_from(buf, opt, x_alt, floor_t, detail, &alt) == MDQ_OK;
    if ((s = mdq_i_refine_from(buf, opt, res->X_closed_form, floor_t, detail, &f)) != MDQ_OK)
        return s;
    if ((s = mdq_i_error_bars(buf, &f, detail, floor_t, res)) != MDQ_OK ||
        (s = mdq_i_repeat_bars(buf, &f, detail, res)) != MDQ_OK)
        return s;
    if (have_alt) {
        double dr, dt, cf, ca;
        for (int k = 0;; k++) {
            mdq_i_weights w = {1.0 / (res->noise_rotation_rad * res->noise_rotation_rad),
                         1.0 / (res->noise_translation * res->noise_translation), 0.0,
                         MDQ_I_UNWEIGHTED, 1.0, 1.0, 0.0, 0.0, 1.0};
            /* the costs: the chi-square of the covariances (and the weights) */
            if (f.mode == MDQ_I_WHITENED)
                w = (mdq_i_weights){1.0, 1.0, 0.0, MDQ_I_WHITENED, 1.0, 1.0, f.rv[0], f.rv[1], f.kc};
            if (f.mode == MDQ_I_MIXED)
                w = (mdq_i_weights){1.0 / f.vr, 1.0 / f.vt, 0.0, MDQ_I_MIXED, 1.0, 1.0, 0.0, 0.0, 1.0};
            cf = mdq_i_evaluate(buf, &f.X, &f.Y, detail, w, NULL, NULL, NULL);
            ca = mdq_i_evaluate(buf, &alt.X, &alt.Y, detail, w, NULL, NULL, NULL);
            if (ca >= cf || k > 0) break;
            alt = f;                            /* the runner-up wins: redo it for its set */
            if ((s = mdq_i_refine_from(buf, opt, x_alt, floor_t, detail, &f)) != MDQ_OK ||
                (s = mdq_i_error_bars(buf, &f, detail, floor_t, res)) != MDQ_OK ||
                (s = mdq_i_repeat_bars(buf, &f, detail, res)) != MDQ_OK)
                return s;
        }
        /* ca < cf still: the two costings disagree, neither is clearly better (gap 0) */
        rt_diff(&f.X, &alt.X, &dr, &dt);
        res->alternative_cost_gap = fmax(ca - cf, 0.0);
        res->ambiguous = (dr > MDQ_REFINE_DISTINCT_ROT || dt > MDQ_REFINE_DISTINCT_REL * scale) &&
                         (!res->sigma_valid ||
                          res->alternative_cost_gap < MDQ_REFINE_AMBIGUOUS_DCOST);
        if ((s = mdq_i_rt_to_dq(&alt.X, res->X_alternative)) != MDQ_OK ||
            (s = mdq_i_rt_to_dq(&alt.Y, res->Y_alternative)) != MDQ_OK)
            return s;
    } else if (amb) {                           /* the runner-up could not be refined */
        res->ambiguous = 1;
        memcpy(res->X_alternative, x_alt, sizeof res->X_alternative);
    }
    res->iterations = f.iterations;
    res->reweights = f.reweights;
    res->weighted = f.mode != MDQ_I_UNWEIGHTED;

    mdq_i_all_residuals(buf, &f.X, &f.Y, detail);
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
    if ((s = mdq_i_rt_to_dq(&f.X, res->X)) != MDQ_OK) return s;
    return mdq_i_rt_to_dq(&f.Y, res->Y);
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
    for (int32_t i = 0; i < buf->n; i++) res->n_cov += buf->samples[i].has_cov != 0;
    double axis[3];
    if ((s = observe(buf, res, axis)) != MDQ_OK) return s;
    if (res->observability == MDQ_REFINE_DEGENERATE) return MDQ_E_DEGENERATE;

    /* 1. closed-form start */
    double x_alt[8];
    int amb = 0;
    if ((s = closed_form(buf, res, axis, x_alt, &amb)) != MDQ_OK) return s;

    return refine_and_bars(buf, opt, res, detail, x_alt, amb);
}

/* ------------------------------------------------- incremental (mdq.h) -- */

mdq_status mdq_refine_inc_init(mdq_refine_inc *inc, mdq_setup setup, const double X0[8],
                               const double Y0[8], double noise_rotation_rad,
                               double noise_translation, double outlier_threshold)
{
    if (!inc || !X0 || !Y0) return MDQ_E_NULL;
    if (setup != MDQ_EYE_TO_HAND && setup != MDQ_EYE_IN_HAND) return MDQ_E_RANGE;
    if (!(noise_rotation_rad > 0.0) || !(noise_translation > 0.0) ||
        !(outlier_threshold >= 0.0) || !isfinite(noise_rotation_rad) ||
        !isfinite(noise_translation) || !isfinite(outlier_threshold))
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
    inc->gate_white = k2;                      /* the stated covariances are the scale */
    inc->robot_cov_factor = 1.0;
    return MDQ_OK;
}

/* tr(Sigma_r) of the rotation and translation blocks of a covariance sample: Sigma_r = L L^T
   with L = (s->white)^-1 (lower triangular), so tr of block f = sum of L_ic^2 over its rows. */
void mdq_i_stated_var(const mdq_refine_sample *s, double *vr, double *vt)
{
    double L[36] = {0.0};
    for (int c = 0; c < 6; c++)                /* column c of L: W x = e_c, forward */
        for (int i = c; i < 6; i++) {
            const float *w = s->white + i * (i + 1) / 2;
            double a = i == c ? 1.0 : 0.0;
            for (int j = c; j < i; j++) a -= (double)w[j] * L[6 * j + c];
            L[6 * i + c] = a / (double)w[i];
        }
    *vr = *vt = 0.0;
    for (int i = 0; i < 6; i++)
        for (int c = 0; c <= i; c++) *(i < 3 ? vr : vt) += L[6 * i + c] * L[6 * i + c];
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
        mdq_i_whiten(smp, inc->robot_cov_factor, inc->robot_var_rotation, inc->robot_var_translation, r, J);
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
    mdq_i_rt X, Y;
    mdq_i_dq_to_rt(inc->X0, &X);
    mdq_i_dq_to_rt(inc->Y0, &Y);
    return inc_accum(inc, &smp, &X, &Y, NULL);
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
        mdq_status s = inc_accum(inc, &buf->samples[first + i], &X, &Y,
                                 detail ? &detail[i] : NULL);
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
    double ss[4];   /* at X0 (+) delta: rotation, translation, whitened rotation, translation */
    double h[4];    /* the four families' shares of the 12 parameters */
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
        o->ss[f] = fmax(ss[f] + 2.0 * a + qd, 0.0);   /* |r + J d|^2 per family */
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
    double mu = 3.0 * (double)(inc->n - inc->n_white);  /* residuals per family, no cov */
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

mdq_status mdq_refine_inc_relinearise(mdq_refine_inc *inc, const double X[8],
                                      const double Y[8])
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
