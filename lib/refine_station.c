/* refine_station.c - repeated robot poses: stations, the one-way random-effects split of
   the residuals and the widened cov_X (contract: docs/lib/refine.md, Repeated robot poses). */
#include "mdq_internal.h"

#define NP MDQ_I_NP

/* *same for the robot pose B against A given by its rotation qa and translation ta (as
   mdq_dq_rotation, mdq_dq_translation give them): mdq_refine_same_pose's rule and
   arithmetic (written out there too, so that its own frame stays one). */
MDQ_NOINLINE
static mdq_status same_pose_q(const double qa[4], const double ta[3], const double B[8], double tol,
                              int *same)
{
    double qb[4], tb[3];
    mdq_status s;
    if ((s = mdq_dq_rotation(B, qb)) != MDQ_OK || (s = mdq_dq_translation(B, tb)) != MDQ_OK)
        return s;
    double d = fabs(dot4(qa, qb)), nq = sqrt(dot4(qa, qa) * dot4(qb, qb));
    if (!isfinite(d) || !(nq > 0.0)) return MDQ_E_NONFINITE;
    *same = 2.0 * acos(fmin(d / nq, 1.0)) <= MDQ_REFINE_SAME_POSE_RAD;
    for (int k = 0; k < 3; k++)
        if (!(fabs(ta[k] - tb[k]) <= tol)) *same = 0;
    return MDQ_OK;
}

/* Out of line: its pose arrays stay off the frame of repeat_bars, its caller per sample. */
MDQ_NOINLINE
mdq_status mdq_refine_same_pose(const double A[8], const double B[8], double tol, int *same)
{
    double qa[4], qb[4], ta[3], tb[3];
    mdq_status s;
    if (!A || !B || !same) return MDQ_E_NULL;
    if (!(tol >= 0.0) || !isfinite(tol)) return MDQ_E_RANGE;
    if ((s = mdq_dq_rotation(A, qa)) != MDQ_OK || (s = mdq_dq_rotation(B, qb)) != MDQ_OK ||
        (s = mdq_dq_translation(A, ta)) != MDQ_OK || (s = mdq_dq_translation(B, tb)) != MDQ_OK)
        return s;
    double d = fabs(dot4(qa, qb)), nq = sqrt(dot4(qa, qa) * dot4(qb, qb));
    if (!isfinite(d) || !(nq > 0.0)) return MDQ_E_NONFINITE;
    *same = 2.0 * acos(fmin(d / nq, 1.0)) <= MDQ_REFINE_SAME_POSE_RAD;
    for (int k = 0; k < 3; k++)
        if (!(fabs(ta[k] - tb[k]) <= tol)) *same = 0;
    return MDQ_OK;
}

/* A run's first robot pose, converted once (its rotation, translation; ok: they are). */
typedef struct {
    double q[4], t[3];
    int ok;
} pose_ref;

MDQ_NOINLINE
static void pose_ref_set(pose_ref *p, const double A[8])
{
    p->ok = mdq_dq_rotation(A, p->q) == MDQ_OK && mdq_dq_translation(A, p->t) == MDQ_OK;
}

/* 1 when sample j has the robot pose of ref (mdq_refine_same_pose's rule and checks). */
MDQ_NOINLINE
static int same_pose(const mdq_refine_buffer *b, const pose_ref *ref, int32_t j, double tol_t)
{
    int same = 0;
    if (!ref->ok || !(tol_t >= 0.0) || !isfinite(tol_t)) return 0;
    return same_pose_q(ref->q, ref->t, b->samples[j].T_robot_ee, tol_t, &same) == MDQ_OK && same;
}

/* The stations (refine.h, before mdq_refine_holdout): the robot-pose tolerance, MDQ_REFINE_SAME_POSE_REL of
   the translation extent of the inliers' robot poses. */
double mdq_i_station_tol(const mdq_refine_buffer *b, const mdq_refine_detail *det)
{
    double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0}, ext = 0.0, t[3];
    int32_t n = 0;
    for (int32_t i = 0; i < b->n; i++) {
        if (det[i].outlier || mdq_dq_translation(b->samples[i].T_robot_ee, t) != MDQ_OK) continue;
        for (int k = 0; k < 3; k++) {
            lo[k] = n == 0 ? t[k] : fmin(lo[k], t[k]);
            hi[k] = n == 0 ? t[k] : fmax(hi[k], t[k]);
        }
        n++;
    }
    for (int k = 0; k < 3; k++) ext = fmax(ext, hi[k] - lo[k]);
    return MDQ_REFINE_SAME_POSE_REL * ext;
}

/* The end (exclusive) of the station starting at inlier a: the inliers after it at its robot
   pose (tolerance tol), outliers between them skipped. */
MDQ_NOINLINE
int32_t mdq_i_station_end(const mdq_refine_buffer *b, const mdq_refine_detail *det, int32_t a,
                          double tol)
{
    pose_ref ref;
    int32_t e = a + 1;
    pose_ref_set(&ref, b->samples[a].T_robot_ee);
    for (int32_t i = a + 1; i < b->n; i++) {
        if (det[i].outlier) continue;
        if (!same_pose(b, &ref, i, tol)) break;
        e = i + 1;
    }
    return e;
}

/* cov_X += s ((d_t - 1) A + (d_r - d_t) A Hr A), X block; A = (J^T W J)^-1 at the fit's
   weights w, Hr its rotation rows' part, s = tr cov_X / tr A_X (the factors the rules of
   mdq_i_error_bars put on A); then sigma_*. d: the factors d_r, d_t. */
static mdq_status widen_cov(const mdq_refine_buffer *b, const mdq_i_fit *f,
                            const mdq_refine_detail *det, mdq_i_weights w, const double d[2],
                            mdq_refine_result *res)
{
    double H[NP * NP], Hr[NP * NP], g12[NP], a[6][NP], ahra[36], tra = 0.0, trc = 0.0;
    mdq_i_evaluate(b, &f->X, &f->Y, det, w, H, g12, Hr);
    for (int p = 0; p < NP; p++)
        for (int q = 0; q < p; q++) Hr[NP * p + q] = Hr[NP * q + p];
    if (!mdq_chol(H, NP)) return MDQ_E_DEGENERATE;
    for (int p = 0; p < 6; p++) {
        for (int q = 0; q < NP; q++) a[p][q] = p == q ? 1.0 : 0.0;
        mdq_chol_solve(H, NP, a[p]);
        tra += a[p][p];
        trc += res->cov_X[7 * p];
    }
    for (int p = 0; p < 6; p++)
        for (int q = 0; q < 6; q++) {
            double v = 0.0;
            for (int i = 0; i < NP; i++) {
                double hv = 0.0;
                for (int j = 0; j < NP; j++) hv += Hr[NP * i + j] * a[q][j];
                v += a[p][i] * hv;
            }
            ahra[6 * p + q] = v;
        }
    double sc = tra > 0.0 ? trc / tra : 1.0;
    for (int p = 0; p < 6; p++)
        for (int q = 0; q < 6; q++)
            res->cov_X[6 * p + q] += sc *
                                     ((d[1] - 1.0) * a[p][q] + (d[0] - d[1]) * ahra[6 * p + q]);
    res->sigma_rotation_rad = sqrt(res->cov_X[0] + res->cov_X[7] + res->cov_X[14]);
    res->sigma_translation = sqrt(res->cov_X[21] + res->cov_X[28] + res->cov_X[35]);
    if (!isfinite(res->sigma_rotation_rad) || !isfinite(res->sigma_translation))
        return MDQ_E_NONFINITE;
    return MDQ_OK;
}

/* The standardised residuals u of the inliers of station [a, e) at the fit f (raw times sqrt of
   the fit's weight, or whitened): their sums per component into sum, their squares added to
   ss (rotation, translation). Returns the station's inlier count. */
MDQ_NOINLINE
static int32_t station_sums(const mdq_refine_buffer *b, const mdq_i_fit *f,
                            const mdq_refine_detail *det, const mdq_i_weights *w, int32_t a,
                            int32_t e, double sum[6], double ss[2])
{
    int32_t mc = 0;
    memset(sum, 0, 6 * sizeof *sum);
    for (int32_t i = a; i < e; i++) {
        if (det[i].outlier) continue;
        const mdq_refine_sample *smp = &b->samples[i];
        double wr, wt, r[6];
        mdq_i_residual(smp, &f->X, &f->Y, r, NULL);
        if (w->mode != MDQ_I_UNWEIGHTED && smp->has_cov)
            mdq_i_whiten(smp, w->kc, w->vr0, w->vt0, r, NULL);
        sample_w(w, smp, &wr, &wt);
        for (int k = 0; k < 6; k++) {
            double u = r[k] * sqrt(k < 3 ? wr : wt);
            sum[k] += u;
            ss[k >= 3] += u * u;
        }
        mc++;
    }
    return mc;
}

/* Repeated robot poses (mdq.h): the stations (runs of inliers at one robot pose, in buffer
   order), the one-way random-effects split of each family's standardised residuals u (raw
   times sqrt of the fit's weight, or whitened) into a station part and a sample part, and
   cov_X widened by the factors d_f = 1 + rho_f (sum m_c^2 / n - 1). Streaming: per run only
   its sum and size. Out of line: its 12x12 matrices are off the stack during the fit. */
MDQ_NOINLINE
mdq_status mdq_i_repeat_bars(const mdq_refine_buffer *b, const mdq_i_fit *f,
                             const mdq_refine_detail *det, mdq_refine_result *res)
{
    mdq_i_weights w = {1.0 / f->vr, 1.0 / f->vt, 0.0,      f->mode, 1.0,
                       1.0,         f->rv[0],    f->rv[1], f->kc,   f->prior};
    double tol_t = mdq_i_station_tol(b, det);
    int32_t n = 0, g = 0;
    for (int32_t a = 0; a < b->n;) { /* count the stations and their inliers */
        if (det[a].outlier) {
            a++;
            continue;
        }
        int32_t e = mdq_i_station_end(b, det, a, tol_t);
        for (int32_t i = a; i < e; i++) n += !det[i].outlier;
        g++;
        a = e;
    }
    res->n_stations = g;
    res->repeat_factor_rotation = res->repeat_factor_translation = 1.0;
    res->repeat_rho_rotation = res->repeat_rho_translation = 0.0;
    if (g == n) return MDQ_OK; /* every station one sample (or none) */
    double ss[2] = {0, 0}, sb[2] = {0, 0}, m2 = 0.0;
    for (int32_t a = 0; a < b->n;) {
        if (det[a].outlier) {
            a++;
            continue;
        }
        int32_t e = mdq_i_station_end(b, det, a, tol_t);
        double sum[6];
        int32_t mc = station_sums(b, f, det, &w, a, e, sum, ss);
        for (int k = 0; k < 6; k++) sb[k >= 3] += sum[k] * sum[k] / mc;
        m2 += (double)mc * mc;
        a = e;
    }
    double d[2], mt = g > 1 ? (n - m2 / n) / (g - 1.0) : 1.0;
    for (int k = 0; k < 2; k++) {
        double h = 3.0 * n - (k ? res->dof_translation : res->dof_rotation);
        double dfw = 3.0 * (n - g), dfb = fmax(3.0 * g - h, 1.0);
        double msw = (ss[k] - sb[k]) / dfw, msb = sb[k] / dfb;
        double su = fmax(0.0, (msb - msw) / mt), rho = su + msw > 0.0 ? su / (su + msw) : 0.0;
        if (!isfinite(rho)) rho = 1.0;
        d[k] = 1.0 + rho * (m2 / n - 1.0);
        if (k) res->repeat_rho_translation = rho;
        else res->repeat_rho_rotation = rho;
    }
    res->repeat_factor_rotation = d[0];
    res->repeat_factor_translation = d[1];
    if (g < MDQ_REFINE_SIGMA_MIN_SAMPLES) { /* too few stations for error bars */
        res->sigma_valid = 0;
        res->stations_needed = MDQ_REFINE_SIGMA_MIN_SAMPLES - g;
        for (int i = 0; i < 36; i++) res->cov_X[i] = NAN;
        res->sigma_rotation_rad = res->sigma_translation = NAN;
        return MDQ_OK;
    }
    if (!res->sigma_valid) return MDQ_OK;
    return widen_cov(b, f, det, w, d, res);
}
