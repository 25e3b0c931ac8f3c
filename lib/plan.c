/* plan.c - station planning: the Fisher information of X under the refinement's absolute-pose
   model, its marginal error bars, and D-optimal station selection (contract: mdq.h,
   "Station planning"). No heap. */
#include "mdq_internal.h"

#define NP MDQ_PLAN_NP


mdq_status mdq_plan_info_add(const double T_cam_target[8], double sigma_rotation_rad,
                             double sigma_translation, double info[MDQ_PLAN_NP * MDQ_PLAN_NP])
{
    if (!T_cam_target || !info) return MDQ_E_NULL;
    if (!finite_n(T_cam_target, 8) || !isfinite(sigma_rotation_rad) || !isfinite(sigma_translation))
        return MDQ_E_NONFINITE;
    if (!(sigma_rotation_rad > 0.0) || !(sigma_translation > 0.0)) return MDQ_E_RANGE;
    mdq_status s = mdq_dq_check_unit(T_cam_target);
    if (s != MDQ_OK) return s;
    double x[8], R[9], t[3];
    mdq_dq_normalize(T_cam_target, x);
    mdq_dq_to_rt(x, R, t);
    /* J (6 x 12) at the truth: rot rows [R^T, 0, -I, 0]; trans rows [-R^T [t]x, R^T, 0, -I] */
    double J[6 * NP];
    memset(J, 0, sizeof J);
    for (int a = 0; a < 3; a++) {
        double *jr = J + NP * a, *jt = J + NP * (a + 3);
        const double k[3] = {R[a], R[3 + a], R[6 + a]}; /* row a of R^T */
        for (int b = 0; b < 3; b++) {
            jr[b] = k[b];
            jt[3 + b] = k[b];
        }
        jr[6 + a] = -1.0;
        jt[0] = -(k[1] * t[2] - k[2] * t[1]); /* -(k x t)^T */
        jt[1] = -(k[2] * t[0] - k[0] * t[2]);
        jt[2] = -(k[0] * t[1] - k[1] * t[0]);
        jt[9 + a] = -1.0;
    }
    double w[2] = {1.0 / (sigma_rotation_rad * sigma_rotation_rad),
                   1.0 / (sigma_translation * sigma_translation)};
    for (int r = 0; r < 6; r++) {
        const double *jr = J + NP * r;
        double wr = w[r / 3];
        for (int p = 0; p < NP; p++) {
            if (jr[p] == 0.0) continue;
            double a = wr * jr[p];
            for (int q = 0; q < NP; q++) info[NP * p + q] += a * jr[q];
        }
    }
    return MDQ_OK;
}

mdq_status mdq_plan_x_sigma(const double info[MDQ_PLAN_NP * MDQ_PLAN_NP], mdq_plan_sigma *out)
{
    if (!info || !out) return MDQ_E_NULL;
    if (!finite_n(info, NP * NP)) return MDQ_E_NONFINITE;
    /* S = A - B D^-1 B^T, A = X block (0..5), D = Y block (6..11), B = A-D coupling */
    double D[36], S[36], col[6];
    for (int i = 0; i < 6; i++)
        for (int j = 0; j < 6; j++) {
            D[6 * i + j] = info[NP * (6 + i) + 6 + j];
            S[6 * i + j] = info[NP * i + j];
        }
    if (!mdq_chol(D, 6)) return MDQ_E_DEGENERATE;
    for (int j = 0; j < 6; j++) {
        for (int k = 0; k < 6; k++) col[k] = info[NP * (6 + k) + j]; /* column j of B^T */
        mdq_chol_solve(D, 6, col);                                   /* D^-1 B^T e_j */
        for (int i = 0; i < 6; i++) {
            double s = 0.0;
            for (int k = 0; k < 6; k++) s += info[NP * i + 6 + k] * col[k];
            S[6 * i + j] -= s;
        }
    }
    for (int i = 0; i < 6; i++) /* symmetrise */
        for (int j = 0; j < i; j++)
            S[6 * i + j] = S[6 * j + i] = 0.5 * (S[6 * i + j] + S[6 * j + i]);
    memcpy(out->info_X, S, sizeof S);
    if (!mdq_chol(S, 6)) return MDQ_E_DEGENERATE;
    double ld = 0.0;
    for (int i = 0; i < 6; i++) ld += 2.0 * log(S[6 * i + i]);
    out->logdet_info_X = ld;
    for (int j = 0; j < 6; j++) {
        double e[6] = {0, 0, 0, 0, 0, 0};
        e[j] = 1.0;
        mdq_chol_solve(S, 6, e);
        for (int i = 0; i < 6; i++) out->cov_X[6 * i + j] = e[i];
    }
    out->sigma_rotation_rad = sqrt(out->cov_X[0] + out->cov_X[7] + out->cov_X[14]);
    out->sigma_translation = sqrt(out->cov_X[21] + out->cov_X[28] + out->cov_X[35]);
    return finite_n(out->cov_X, 36) ? MDQ_OK : MDQ_E_NONFINITE;
}

/* criterion of info0 + station j (larger is better), -HUGE_VAL when X is not observable:
   D: log det info_X; A: -(sigma_rot^2 / scale_rot^2 + sigma_trans^2 / scale_trans^2) */
static double score_with(const double *base, const double *T, double sr, double st,
                         const mdq_plan_select_options *o)
{
    double I[NP * NP];
    mdq_plan_sigma s;
    memcpy(I, base, sizeof I);
    if (T && mdq_plan_info_add(T, sr, st, I) != MDQ_OK) return -HUGE_VAL;
    if (mdq_plan_x_sigma(I, &s) != MDQ_OK) return -HUGE_VAL;
    if (o->criterion == MDQ_PLAN_D_OPTIMAL) return s.logdet_info_X;
    double a = s.sigma_rotation_rad / o->scale_rotation_rad,
           b = s.sigma_translation / o->scale_translation;
    return -(a * a + b * b);
}

mdq_status mdq_plan_select_options_default(mdq_plan_select_options *o)
{
    if (!o) return MDQ_E_NULL;
    o->criterion = MDQ_PLAN_D_OPTIMAL;
    o->max_passes = 10;
    o->scale_rotation_rad = 1e-3;
    o->scale_translation = 1.0;
    return MDQ_OK;
}

static int chosen_has(const int *chosen, int n, int j, int skip)
{
    for (int i = 0; i < n; i++)
        if (i != skip && chosen[i] == j) return 1;
    return 0;
}

mdq_status mdq_plan_select(const double (*T_cam_target)[8], const double *sigma_rotation_rad,
                           const double *sigma_translation, int m, int n,
                           const double info0[MDQ_PLAN_NP * MDQ_PLAN_NP],
                           const mdq_plan_select_options *opt, int *chosen, double *score)
{
    mdq_plan_select_options o;
    if (!T_cam_target || !sigma_rotation_rad || !sigma_translation || !info0 || !chosen)
        return MDQ_E_NULL;
    if (opt) o = *opt;
    else mdq_plan_select_options_default(&o);
    int max_passes = o.max_passes;
    if (m < 1 || n < 1 || n > m || max_passes < 0 ||
        (o.criterion != MDQ_PLAN_D_OPTIMAL && o.criterion != MDQ_PLAN_A_OPTIMAL) ||
        !(o.scale_rotation_rad > 0) || !(o.scale_translation > 0))
        return MDQ_E_RANGE;
    double base[NP * NP], I[NP * NP];
    /* greedy: each step adds the candidate that raises log det(info_X) most */
    memcpy(I, info0, sizeof I);
    for (int k = 0; k < n; k++) {
        double best = -HUGE_VAL;
        int bj = -1;
        for (int j = 0; j < m; j++) {
            if (chosen_has(chosen, k, j, -1)) continue;
            double v = score_with(I, T_cam_target[j], sigma_rotation_rad[j], sigma_translation[j],
                                  &o);
            if (v > best) {
                best = v;
                bj = j;
            }
        }
        if (bj < 0) return MDQ_E_DEGENERATE;
        chosen[k] = bj;
        mdq_plan_info_add(T_cam_target[bj], sigma_rotation_rad[bj], sigma_translation[bj], I);
    }
    /* exchange (Fedorov): replace a station by the best other candidate while that helps */
    double cur = score_with(I, NULL, 0, 0, &o);
    for (int pass = 0; pass < max_passes; pass++) {
        int improved = 0;
        for (int p = 0; p < n; p++) {
            memcpy(base, info0, sizeof base);
            for (int k = 0; k < n; k++)
                if (k != p)
                    mdq_plan_info_add(T_cam_target[chosen[k]], sigma_rotation_rad[chosen[k]],
                                      sigma_translation[chosen[k]], base);
            double best = cur;
            int bj = chosen[p];
            for (int j = 0; j < m; j++) {
                if (j == chosen[p] || chosen_has(chosen, n, j, p)) continue;
                double v = score_with(base, T_cam_target[j], sigma_rotation_rad[j],
                                      sigma_translation[j], &o);
                if (v > best + 1e-9 * fabs(best) + 1e-12) {
                    best = v;
                    bj = j;
                }
            }
            if (bj != chosen[p]) {
                chosen[p] = bj;
                cur = best;
                improved = 1;
            }
        }
        if (!improved) break;
    }
    if (score) *score = cur;
    return MDQ_OK;
}

/* ------------------------------------------------------------- ordering -- */

static double pose_cost(const double a[8], const double b[8], double mm_per_rad)
{
    double tr = 0.0, rot = 0.0;
    mdq_pair_pose_distance(a, b, &tr, &rot);
    return tr + mm_per_rad * rot;
}

mdq_status mdq_plan_order(const double start[8], const double (*T_robot_ee)[8], int n,
                          double mm_per_rad, int *order)
{
    if (!start || !T_robot_ee || !order) return MDQ_E_NULL;
    if (n < 1 || !(mm_per_rad >= 0.0) || !isfinite(mm_per_rad)) return MDQ_E_RANGE;
    /* nearest neighbour from start */
    for (int i = 0; i < n; i++) order[i] = i;
    const double *cur = start;
    for (int k = 0; k < n; k++) {
        int bi = k;
        double bc = HUGE_VAL;
        for (int i = k; i < n; i++) {
            double c = pose_cost(cur, T_robot_ee[order[i]], mm_per_rad);
            if (c < bc) {
                bc = c;
                bi = i;
            }
        }
        int t = order[k];
        order[k] = order[bi];
        order[bi] = t;
        cur = T_robot_ee[order[k]];
    }
    /* 2-opt on the open path start -> order[0] -> ... -> order[n-1]: reverse order[i..j]
       when d(prev_i, o_i) + d(o_j, next_j) > d(prev_i, o_j) + d(o_i, next_j) */
    for (int pass = 0; pass < 50; pass++) {
        int improved = 0;
        for (int i = 0; i < n - 1; i++)
            for (int j = i + 1; j < n; j++) {
                const double *pi = i == 0 ? start : T_robot_ee[order[i - 1]];
                const double *oi = T_robot_ee[order[i]], *oj = T_robot_ee[order[j]];
                double before = pose_cost(pi, oi, mm_per_rad),
                       after = pose_cost(pi, oj, mm_per_rad);
                if (j + 1 < n) {
                    const double *nj = T_robot_ee[order[j + 1]];
                    before += pose_cost(oj, nj, mm_per_rad);
                    after += pose_cost(oi, nj, mm_per_rad);
                }
                if (after < before - 1e-9) {
                    for (int a = i, b = j; a < b; a++, b--) {
                        int t = order[a];
                        order[a] = order[b];
                        order[b] = t;
                    }
                    improved = 1;
                }
            }
        if (!improved) break;
    }
    return MDQ_OK;
}

mdq_status mdq_plan_path_length(const double start[8], const double (*T_robot_ee)[8],
                                const int *order, int n, double mm_per_rad, double *cost)
{
    if (!start || !T_robot_ee || !cost) return MDQ_E_NULL;
    if (n < 0) return MDQ_E_RANGE;
    double c = 0.0;
    const double *cur = start;
    for (int k = 0; k < n; k++) {
        const double *nx = T_robot_ee[order ? order[k] : k];
        c += pose_cost(cur, nx, mm_per_rad);
        cur = nx;
    }
    *cost = c;
    return MDQ_OK;
}

/* Refined board-pose error vs distance, docs/vision.md "Accuracy" table (6x6 tag36h11,
   40 mm tags, 900 px focal length), medians relative to 0.5 m. */
static const double vis_d_m[] = {0.30, 0.40, 0.50, 0.75, 1.00, 1.25, 1.50, 2.00};
static const double vis_rot[] = {0.0007, 0.0009, 0.0013, 0.0029, 0.0053, 0.0095, 0.0232, 0.1370};
static const double vis_tr[] = {0.002, 0.002, 0.004, 0.009, 0.017, 0.049, 0.108, 1.898};

mdq_status mdq_plan_vision_noise_scale(double distance_mm, double tag_size_mm, double focal_px,
                                       double *scale_rotation, double *scale_translation)
{
    if (!scale_rotation || !scale_translation) return MDQ_E_NULL;
    if (!isfinite(distance_mm) || !isfinite(tag_size_mm) || !isfinite(focal_px))
        return MDQ_E_NONFINITE;
    if (!(distance_mm > 0) || !(tag_size_mm > 0) || !(focal_px > 0)) return MDQ_E_RANGE;
    double d = distance_mm / 1000.0 * (40.0 / tag_size_mm) * (900.0 / focal_px);
    int n = (int)(sizeof vis_d_m / sizeof vis_d_m[0]), k = 0;
    if (d <= vis_d_m[0]) d = vis_d_m[0];
    if (d >= vis_d_m[n - 1]) d = vis_d_m[n - 1];
    while (k < n - 2 && d > vis_d_m[k + 1]) k++;
    double u = (d - vis_d_m[k]) / (vis_d_m[k + 1] - vis_d_m[k]);
    /* interpolate log errors (the growth is roughly geometric) */
    double lr = (1 - u) * log(vis_rot[k]) + u * log(vis_rot[k + 1]);
    double lt = (1 - u) * log(vis_tr[k]) + u * log(vis_tr[k + 1]);
    *scale_rotation = exp(lr) / vis_rot[2];
    *scale_translation = exp(lt) / vis_tr[2];
    return MDQ_OK;
}
