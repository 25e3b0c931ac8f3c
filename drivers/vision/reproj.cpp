// reproj.cpp - hand-eye refinement on the tag corners (reproj.h).
#include "reproj.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <vector>

namespace
{

struct Rt {
    cv::Matx33d R;
    cv::Vec3d t;
};

Rt rt_of_dq(const double x[8])
{
    double R[9], t[3];
    mdq_dq_to_rt(x, R, t);
    Rt p;
    for (int i = 0; i < 9; i++) p.R.val[i] = R[i];
    p.t = cv::Vec3d(t[0], t[1], t[2]);
    return p;
}

void dq_of_rt(const Rt &p, double x[8])
{
    double R[9], t[3] = {p.t[0], p.t[1], p.t[2]};
    // re-orthonormalise (the updates accumulate rounding)
    cv::Matx33d U, Vt;
    cv::Vec3d w;
    cv::SVD::compute(p.R, w, U, Vt);
    cv::Matx33d Rn = U * Vt;
    for (int i = 0; i < 9; i++) R[i] = Rn.val[i];
    mdq_dq_from_rt(R, t, x);
    mdq_dq_canonical(x, x);
}

cv::Matx33d skew(const cv::Vec3d &v)
{
    return cv::Matx33d(0, -v[2], v[1], v[2], 0, -v[0], -v[1], v[0], 0);
}

cv::Matx33d expso3(const cv::Vec3d &w)
{
    cv::Matx33d R;
    cv::Rodrigues(w, R);
    return R;
}

struct Problem {
    mdq_setup setup;
    int n_st;
    std::vector<Rt> A;                 // C_i = X^-1 A_i Y
    std::vector<std::vector<int>> idx; // corner indices per station
    const mdq_reproj_obs *obs;
    int n_obs;
    int width, height;
    int ndist_real; // the caller's coefficients
    int nd;         // coefficients passed to OpenCV (>= 4)
};

struct State {
    Rt X, Y;
    double kin[4 + 14]; // fx fy cx cy dist[nd]
};

// The OpenCV model with k1 k2 p1 p2 [k3] (d[5]) and its derivative with respect to the
// camera-frame point (dp: 2 x 3 row-major; nullable): the fast path for fixed intrinsics
// (cv::projectPoints with its Jacobians costs ~4x more). tests/test_reproj.cpp checks it
// against cv::projectPoints (the same coefficients as 8 take the OpenCV path).
void project_fast(const double *kin, const cv::Point3d &P, double px[2], double *dp)
{
    const double fx = kin[0], fy = kin[1], cx = kin[2], cy = kin[3];
    const double k1 = kin[4], k2 = kin[5], p1 = kin[6], p2 = kin[7], k3 = kin[8];
    double iz = 1 / P.z, x = P.x * iz, y = P.y * iz;
    double r2 = x * x + y * y;
    double rad = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
    double xd = x * rad + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
    double yd = y * rad + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
    px[0] = fx * xd + cx;
    px[1] = fy * yd + cy;
    if (!dp) return;
    double drad = k1 + r2 * (2 * k2 + 3 * k3 * r2);
    double a = rad + 2 * x * x * drad + 2 * p1 * y + 6 * p2 * x; // dxd/dx
    double b = 2 * x * y * drad + 2 * p1 * x + 2 * p2 * y;       // dxd/dy = dyd/dx
    double c = rad + 2 * y * y * drad + 6 * p1 * y + 2 * p2 * x; // dyd/dy
    // dx/dP = (iz, 0, -x iz), dy/dP = (0, iz, -y iz)
    dp[0] = fx * a * iz;
    dp[1] = fx * b * iz;
    dp[2] = -fx * (a * x + b * y) * iz;
    dp[3] = fy * b * iz;
    dp[4] = fy * c * iz;
    dp[5] = -fy * (b * x + c * y) * iz;
}

// The largest parameter vector: X, Y (12), fx fy cx cy (4) and up to 14 coefficients.
constexpr int kMaxNp = 4 + 12 + 14;

// Station i's pose of the board in the camera (C_i = X^-1 A_i Y: rotation *RC) and the
// camera-frame points of its corners into pc (the station's corner order); a point at or
// behind the camera (z <= 1e-6) gets z = 1 and behind[k] = 1.
void station_points(const Problem &P, const State &S, int i, cv::Matx33d *RC_out,
                    std::vector<cv::Point3d> *pc_out, std::vector<char> *behind_out)
{
    const std::vector<int> &ix = P.idx[i];
    std::vector<cv::Point3d> &pc = *pc_out;
    std::vector<char> &behind = *behind_out;
    cv::Matx33d RXt = S.X.R.t();
    cv::Matx33d RC = RXt * P.A[i].R * S.Y.R;
    cv::Vec3d tC = RXt * (P.A[i].R * S.Y.t + P.A[i].t - S.X.t);
    pc.resize(ix.size());
    behind.assign(ix.size(), 0);
    for (size_t k = 0; k < ix.size(); k++) {
        const double *o = P.obs[ix[k]].obj;
        cv::Vec3d p = RC * cv::Vec3d(o[0], o[1], o[2]) + tC;
        if (!(p[2] > 1e-6)) {
            behind[k] = 1;
            p[2] = 1;
        }
        pc[k] = cv::Point3d(p[0], p[1], p[2]);
    }
    *RC_out = RC;
}

// The pixels of the camera-frame points pc into px, and with want_jac their derivatives:
// fast (project_fast): d px / d p_cam, 6 doubles per point into dpf; otherwise
// cv::projectPoints' Jacobian into jac (2 rows per point).
void project_station(bool fast, bool want_jac, const double *kin, const cv::Matx33d &K,
                     const cv::Mat &D, const std::vector<cv::Point3d> &pc,
                     std::vector<cv::Point2d> *px_out, std::vector<double> *dpf_out, cv::Mat *jac)
{
    std::vector<cv::Point2d> &px = *px_out;
    std::vector<double> &dpf = *dpf_out;
    const cv::Vec3d zero(0, 0, 0);
    px.resize(pc.size());
    dpf.resize(6 * pc.size());
    if (fast) {
        for (size_t k = 0; k < pc.size(); k++) {
            double q[2];
            project_fast(kin, pc[k], q, want_jac ? &dpf[6 * k] : nullptr);
            px[k] = cv::Point2d(q[0], q[1]);
        }
    } else if (want_jac) {
        cv::projectPoints(pc, zero, zero, K, D, px, *jac);
    } else {
        cv::projectPoints(pc, zero, zero, K, D, px);
    }
}

// The two rows (u, v) of the Jacobian of corner k (camera-frame point p, board point ob) with
// respect to the np parameters: X rotation, X translation, Y rotation, Y translation, then
// the intrinsics (from cv::projectPoints' jac; only when !fast).
void corner_jacobian(bool fast, int np, const cv::Vec3d &p, const double *ob, const cv::Matx33d &RC,
                     const std::vector<double> &dpf, const cv::Mat &jac, size_t k,
                     double Jrow[2][kMaxNp])
{
    cv::Matx33d dphx = skew(p), dphy = -(RC * skew(cv::Vec3d(ob[0], ob[1], ob[2])));
    for (int a = 0; a < 2; a++) {
        const double *jr = fast ? nullptr : jac.ptr<double>(2 * static_cast<int>(k) + a);
        // d px / d p_cam (cv: the tvec block)
        const double *dp = fast ? &dpf[6 * k + 3 * a] : jr + 3;
        for (int c = 0; c < 3; c++) {
            double sx = 0, sy = 0, ry = 0;
            for (int e = 0; e < 3; e++) {
                sx += dp[e] * dphx(e, c);
                sy += dp[e] * dphy(e, c);
                ry += dp[e] * RC(e, c);
            }
            Jrow[a][c] = sx;
            Jrow[a][3 + c] = -dp[c];
            Jrow[a][6 + c] = sy;
            Jrow[a][9 + c] = ry;
        }
        for (int c = 12; c < np; c++) Jrow[a][c] = jr[6 + (c - 12)];
    }
}

// One corner's weighted terms of the normal equations: g += w J^T r, H += w J^T J (upper
// triangle, np x np row-major); sc (nullable): set to w J^T r; Hs (nullable): += w J^T J.
void accumulate_corner(int np, double w, const double Jrow[2][kMaxNp], const double r[2],
                       double *Hp, double *gp, double *sc, double *Hs)
{
    if (sc)
        for (int u = 0; u < np; u++) sc[u] = 0;
    for (int a = 0; a < 2; a++)
        for (int u = 0; u < np; u++) {
            double ju = w * Jrow[a][u];
            gp[u] += ju * r[a];
            if (sc) sc[u] += ju * r[a];
            for (int v = u; v < np; v++) Hp[u * np + v] += ju * Jrow[a][v];
            if (Hs)
                for (int v = u; v < np; v++) Hs[u * np + v] += ju * Jrow[a][v];
        }
}

// Residuals and (optionally) the normal equations over the stations with use_st and
// corners with use_c. c2 > 0: Cauchy weights w = 1 / (1 + |r|^2 / c2). Returns the cost
// (sum |r|^2 or sum c2 log(1 + |r|^2 / c2)). r2 (nullable): |r|^2 per corner (all
// corners of the used stations; others untouched). score (nullable, needs H): the weighted
// score w J_k^T r_k of every used corner, np doubles each, at score[np * k] (obs index k;
// the caller sizes it np * n_obs), for the sandwich error bars. Hst (nullable, needs H): each
// station's own part of H (upper triangle), np * np doubles at Hst[np * np * i] (the caller
// sizes it np * np * n_st, zeroed), for the station term of the error bars.
double evaluate(const Problem &P, const State &S, const std::vector<char> &use_st,
                const std::vector<char> &use_c, double c2, int np, cv::Mat *H, cv::Mat *g,
                std::vector<double> *r2, int *m_used, std::vector<double> *score = nullptr,
                std::vector<double> *Hst = nullptr)
{
    cv::Matx33d K(S.kin[0], 0, S.kin[2], 0, S.kin[1], S.kin[3], 0, 0, 1);
    cv::Mat D(1, P.nd, CV_64F, const_cast<double *>(S.kin + 4));
    if (H) {
        *H = cv::Mat::zeros(np, np, CV_64F);
        *g = cv::Mat::zeros(np, 1, CV_64F);
    }
    double cost = 0;
    int m = 0;
    std::vector<cv::Point3d> pc;
    std::vector<cv::Point2d> px;
    cv::Mat jac;
    std::vector<double> dpf;
    std::vector<char> behind;
    double Jrow[2][kMaxNp];
    for (int i = 0; i < P.n_st; i++) {
        if (!use_st[i] || P.idx[i].empty()) continue;
        const std::vector<int> &ix = P.idx[i];
        cv::Matx33d RC;
        station_points(P, S, i, &RC, &pc, &behind);
        const bool fast = np == 12 && P.ndist_real <= 5;
        project_station(fast, H != nullptr, S.kin, K, D, pc, &px, &dpf, &jac);
        for (size_t k = 0; k < ix.size(); k++) {
            const mdq_reproj_obs &o = P.obs[ix[k]];
            double ru = px[k].x - o.px[0], rv = px[k].y - o.px[1];
            if (behind[k] || !std::isfinite(ru) || !std::isfinite(rv)) ru = rv = 1e6;
            double rr = ru * ru + rv * rv;
            if (r2) (*r2)[ix[k]] = rr;
            if (!use_c[ix[k]]) continue;
            m++;
            double w = 1;
            if (c2 > 0) {
                w = 1 / (1 + rr / c2);
                cost += c2 * std::log1p(rr / c2);
            } else {
                cost += rr;
            }
            if (!H || behind[k]) continue;
            cv::Vec3d p(pc[k].x, pc[k].y, pc[k].z);
            corner_jacobian(fast, np, p, o.obj, RC, dpf, jac, k, Jrow);
            double r[2] = {ru, rv};
            double *sc = score ? &(*score)[static_cast<size_t>(np) * ix[k]] : nullptr;
            double *Hs = Hst ? &(*Hst)[static_cast<size_t>(np) * np * i] : nullptr;
            accumulate_corner(np, w, Jrow, r, H->ptr<double>(0), g->ptr<double>(0), sc, Hs);
        }
    }
    if (H) {
        double *Hp = H->ptr<double>(0);
        for (int u = 0; u < np; u++)
            for (int v = 0; v < u; v++) Hp[u * np + v] = Hp[v * np + u];
    }
    if (m_used) *m_used = m;
    return cost;
}

State apply(const Problem &P, const State &S, const cv::Mat &d, int np)
{
    State T = S;
    const double *x = d.ptr<double>(0);
    T.X.t = S.X.t + S.X.R * cv::Vec3d(x[3], x[4], x[5]);
    T.X.R = S.X.R * expso3(cv::Vec3d(x[0], x[1], x[2]));
    T.Y.t = S.Y.t + S.Y.R * cv::Vec3d(x[9], x[10], x[11]);
    T.Y.R = S.Y.R * expso3(cv::Vec3d(x[6], x[7], x[8]));
    for (int c = 12; c < np; c++) T.kin[c - 12] += x[c];
    (void)P;
    return T;
}

// Levenberg-Marquardt; returns iterations.
int lm(const Problem &P, State *S, const std::vector<char> &use_st, const std::vector<char> &use_c,
       double c2, int np, int max_it)
{
    cv::Mat H, g;
    double cost = evaluate(P, *S, use_st, use_c, c2, np, &H, &g, nullptr, nullptr);
    double lambda = 1e-4;
    int it = 0;
    for (; it < max_it; it++) {
        bool accepted = false;
        for (int tries = 0; tries < 12 && !accepted; tries++) {
            cv::Mat A = H.clone();
            for (int u = 0; u < np; u++)
                A.at<double>(u, u) += lambda * std::max(H.at<double>(u, u), 1e-12);
            cv::Mat d;
            if (!cv::solve(A, -g, d, cv::DECOMP_CHOLESKY)) {
                lambda *= 10;
                continue;
            }
            State T = apply(P, *S, d, np);
            cv::Mat Hn, gn; // the normal equations at the trial point (kept if accepted)
            double c = evaluate(P, T, use_st, use_c, c2, np, &Hn, &gn, nullptr, nullptr);
            if (std::isfinite(c) && c <= cost) {
                double rel = (cost - c) / std::max(cost, 1e-300);
                *S = T;
                cost = c;
                H = Hn;
                g = gn;
                lambda = std::max(lambda / 10, 1e-12);
                accepted = true;
                if (rel < 1e-12) return it + 1;
            } else {
                lambda *= 10;
            }
        }
        if (!accepted) break;
    }
    return it;
}

double median(std::vector<double> v)
{
    if (v.empty()) return NAN;
    size_t h = v.size() / 2;
    std::nth_element(v.begin(), v.begin() + h, v.end());
    return v[h];
}

// 1.4826 x median |component| over the used corners; floored.
double robust_scale(const Problem &P, const std::vector<char> &use_st,
                    const std::vector<char> &use_c, const std::vector<double> &r2, const State &S)
{
    // components are not kept: recompute them
    (void)r2;
    std::vector<char> all(use_c.size(), 1);
    std::vector<double> comp;
    cv::Matx33d K(S.kin[0], 0, S.kin[2], 0, S.kin[1], S.kin[3], 0, 0, 1);
    cv::Mat D(1, P.nd, CV_64F, const_cast<double *>(S.kin + 4));
    std::vector<cv::Point3d> pc;
    std::vector<cv::Point2d> px;
    const cv::Vec3d zero(0, 0, 0);
    for (int i = 0; i < P.n_st; i++) {
        if (!use_st[i] || P.idx[i].empty()) continue;
        cv::Matx33d RXt = S.X.R.t();
        cv::Matx33d RC = RXt * P.A[i].R * S.Y.R;
        cv::Vec3d tC = RXt * (P.A[i].R * S.Y.t + P.A[i].t - S.X.t);
        pc.clear();
        for (int k : P.idx[i]) {
            const double *o = P.obs[k].obj;
            cv::Vec3d p = RC * cv::Vec3d(o[0], o[1], o[2]) + tC;
            pc.emplace_back(p[0], p[1], p[2] > 1e-6 ? p[2] : 1e-6);
        }
        if (P.ndist_real <= 5) {
            px.resize(pc.size());
            for (size_t k = 0; k < pc.size(); k++) {
                double q[2];
                project_fast(S.kin, pc[k], q, nullptr);
                px[k] = cv::Point2d(q[0], q[1]);
            }
        } else {
            cv::projectPoints(pc, zero, zero, K, D, px);
        }
        for (size_t k = 0; k < P.idx[i].size(); k++) {
            int c = P.idx[i][k];
            if (!use_c[c]) continue;
            comp.push_back(std::fabs(px[k].x - P.obs[c].px[0]));
            comp.push_back(std::fabs(px[k].y - P.obs[c].px[1]));
        }
    }
    double s = 1.4826 * median(comp);
    return std::isfinite(s) ? std::max(s, MDQ_REPROJ_SIGMA_FLOOR_PX) : 1.0;
}

// mdq_reproj_solve's problem: the camera poses A_i (E_i; conjugated for eye-in-hand) and
// every station's corner indices. -1 (err set) when a corner names no station.
int build_problem(mdq_setup setup, const double (*E)[8], int n_stations, const mdq_intrinsics *K,
                  const mdq_reproj_obs *obs, int n_obs, Problem *P_out, char *err, size_t errlen)
{
    Problem &P = *P_out;
    P.setup = setup;
    P.n_st = n_stations;
    P.obs = obs;
    P.n_obs = n_obs;
    P.width = K->width;
    P.height = K->height;
    P.ndist_real = K->ndist;
    P.nd = K->ndist >= 4 ? K->ndist : 4;
    P.A.resize(n_stations);
    P.idx.resize(n_stations);
    for (int i = 0; i < n_stations; i++) {
        double e[8];
        if (setup == MDQ_EYE_IN_HAND) mdq_dq_conj(E[i], e);
        else std::memcpy(e, E[i], sizeof e);
        P.A[i] = rt_of_dq(e);
    }
    for (int k = 0; k < n_obs; k++) {
        if (obs[k].station < 0 || obs[k].station >= n_stations) {
            std::snprintf(err, errlen, "reprojection: corner %d names no station", k);
            return -1;
        }
        P.idx[obs[k].station].push_back(k);
    }
    return 0;
}

// The stations that can take part (active[i] = 1: corners of >= MDQ_REPROJ_MIN_TAGS tags);
// st[i] gets its corners and tags, rms_px = NaN, and outlier / reason. Returns how many.
int mark_active(const Problem &P, const mdq_reproj_obs *obs, mdq_reproj_station *st,
                std::vector<char> *active_out)
{
    const int n_stations = P.n_st;
    std::vector<char> &active = *active_out;
    // stations that cannot take part: no corners, fewer than MDQ_REPROJ_MIN_TAGS tags
    active.assign(n_stations, 0);
    int n_active = 0;
    for (int i = 0; i < n_stations; i++) {
        // distinct tags: ids are not kept in obs, count distinct object points / 4
        std::set<std::tuple<double, double, double>> pts;
        for (int k : P.idx[i])
            if (obs) pts.insert(std::make_tuple(obs[k].obj[0], obs[k].obj[1], obs[k].obj[2]));
        st[i].corners = static_cast<int>(P.idx[i].size());
        st[i].tags = static_cast<int>((pts.size() + 3) / 4);
        st[i].rms_px = NAN;
        st[i].outlier = 1;
        if (P.idx[i].empty()) st[i].reason = "no corners";
        else if (st[i].tags < MDQ_REPROJ_MIN_TAGS) st[i].reason = "fewer than 2 tags";
        else {
            st[i].reason = "";
            st[i].outlier = 0;
            active[i] = 1;
            n_active++;
        }
    }
    return n_active;
}

// The start of the fit: X0, Y0 and K's intrinsics.
State initial_state(const mdq_intrinsics *K, const double X0[8], const double Y0[8])
{
    State S;
    S.X = rt_of_dq(X0);
    S.Y = rt_of_dq(Y0);
    std::memset(S.kin, 0, sizeof S.kin);
    S.kin[0] = K->K[0];
    S.kin[1] = K->K[4];
    S.kin[2] = K->K[2];
    S.kin[3] = K->K[5];
    for (int c = 0; c < K->ndist; c++) S.kin[4 + c] = K->dist[c];
    return S;
}

// What every fit of mdq_reproj_solve shares: the problem, the stations that can take part,
// the outlier threshold k (<= 0: no rejection) and the LM iteration cap.
struct Fit {
    const Problem &P;
    const std::vector<char> &active;
    int n_active;
    double k;
    int max_iterations;
};

// One fit of np parameters from *Sx: rounds of Cauchy-weighted LM that drop the stations
// whose median normalised |r|^2 is over 1.386 k (k > 0), then plain least squares without
// the gross corners. *inl: the inlier stations, *use_c: the corners used; *iters += the LM
// iterations, *rounds = the rounds.
void fit(const Fit &F, State *Sx, int np, std::vector<char> *inl, std::vector<char> *use_c,
         int *iters, int *rounds)
{
    const Problem &P = F.P;
    const std::vector<char> &active = F.active;
    const int n_stations = P.n_st, n_obs = P.n_obs, n_active = F.n_active;
    const double k = F.k;
    std::vector<char> cur = active;
    std::vector<char> allc(n_obs, 1);
    std::vector<double> r2(n_obs, 0);
    *rounds = 0;
    if (k > 0) {
        for (int round = 0; round < 8; round++) {
            (*rounds)++;
            double s = robust_scale(P, cur, allc, r2, *Sx);
            *iters += lm(P, Sx, cur, allc, 2.385 * 2.385 * s * s, np, F.max_iterations);
            s = robust_scale(P, cur, allc, r2, *Sx);
            evaluate(P, *Sx, active, allc, 0, np, nullptr, nullptr, &r2, nullptr);
            std::vector<char> next = active;
            int nin = 0;
            for (int i = 0; i < n_stations; i++) {
                if (!active[i]) continue;
                std::vector<double> z;
                for (int c : P.idx[i]) z.push_back(r2[c] / (s * s));
                if (median(z) > 1.386 * k) next[i] = 0;
                nin += next[i];
            }
            if (next == cur) break;
            if (nin < 3 || 2 * nin <= n_active) break;
            cur = next;
        }
    }
    // final: gross corners out, plain least squares
    std::vector<double> r2f(n_obs, 0);
    std::vector<char> uc(n_obs, 1);
    evaluate(P, *Sx, cur, allc, 0, np, nullptr, nullptr, &r2f, nullptr);
    if (k > 0) {
        double s = robust_scale(P, cur, allc, r2f, *Sx);
        for (int c = 0; c < n_obs; c++)
            if (r2f[c] > 2 * k * k * s * s) uc[c] = 0;
    }
    *iters += lm(P, Sx, cur, uc, 0, np, F.max_iterations);
    *inl = cur;
    *use_c = uc;
}

// --refine-intrinsics: the fit again from S12 with the intrinsics free (np_int parameters);
// kept (*Sf, *np, *inl, *use_c; res->intrinsics_refined = 1) when the stations constrain
// them, else res->warning says why not. *iters += its LM iterations.
void refine_intrinsics(const Fit &F, const State &S12, int np_int, State *Sf, int *np,
                       std::vector<char> *inl, std::vector<char> *use_c, int *iters,
                       mdq_reproj_result *res)
{
    const Problem &P = F.P;
    State Si = S12;
    std::vector<char> inl_i, use_i;
    int it2 = 0, r2n = 0;
    fit(F, &Si, np_int, &inl_i, &use_i, &it2, &r2n);
    *iters += it2;
    cv::Mat H, g;
    int m = 0;
    double cost = evaluate(P, Si, inl_i, use_i, 0, np_int, &H, &g, nullptr, &m);
    double s2 = cost / std::max(1, 2 * m - np_int);
    cv::Mat C;
    bool ok = cv::invert(H, C, cv::DECOMP_CHOLESKY) != 0;
    double sf = ok ? std::sqrt(s2 * std::max(C.at<double>(12, 12), C.at<double>(13, 13)))
                   : INFINITY;
    double sc = ok ? std::sqrt(s2 * std::max(C.at<double>(14, 14), C.at<double>(15, 15)))
                   : INFINITY;
    double f = std::min(Si.kin[0], Si.kin[1]);
    if (ok && std::isfinite(sf) && sf / f <= MDQ_REPROJ_INTRINSICS_MAX_REL &&
        sc <= MDQ_REPROJ_INTRINSICS_MAX_C_PX) {
        *Sf = Si;
        *np = np_int;
        *inl = inl_i;
        *use_c = use_i;
        res->intrinsics_refined = 1;
    } else {
        std::snprintf(res->warning, sizeof res->warning,
                      "--refine-intrinsics: the stations do not constrain the intrinsics "
                      "(sigma of f %.3g px, of the principal point %.3g px); the given "
                      "intrinsics were kept",
                      sf, sc);
    }
}

// st[i] at the solution: the active stations the fit dropped are outliers; rms_px over all
// corners of every active station (r2: |r|^2 per corner). Returns the inlier stations.
int station_stats(const Problem &P, const std::vector<char> &active, const std::vector<char> &inl,
                  const std::vector<double> &r2, mdq_reproj_station *st)
{
    int nin = 0;
    for (int i = 0; i < P.n_st; i++) {
        if (active[i] && !inl[i]) {
            st[i].outlier = 1;
            st[i].reason = "outlier";
        }
        nin += inl[i] ? 1 : 0;
        if (!P.idx[i].empty() && active[i]) {
            double s = 0;
            for (int c : P.idx[i]) s += r2[c];
            st[i].rms_px = std::sqrt(s / P.idx[i].size());
        }
    }
    return nin;
}

// res: the counts, dof, sigma_px, rms_px, X, Y and the intrinsics of the solution Sf (cost
// over the m used corners, np parameters). Returns s2 = sigma_px^2.
double fill_solution(const Problem &P, const mdq_intrinsics *K, const State &Sf,
                     const std::vector<char> &inl, const std::vector<char> &use_c, double cost,
                     int m, int np, int nin, int iters, int rounds, mdq_reproj_result *res)
{
    const int n_stations = P.n_st;
    int rej = 0;
    for (int i = 0; i < n_stations; i++)
        if (inl[i])
            for (int c : P.idx[i]) rej += use_c[c] ? 0 : 1;
    res->dof = 2.0 * m - np;
    double s2 = res->dof > 0 ? cost / res->dof : 0;
    s2 = std::max(s2, MDQ_REPROJ_SIGMA_FLOOR_PX * MDQ_REPROJ_SIGMA_FLOOR_PX);
    res->sigma_px = std::sqrt(s2);
    res->rms_px = m > 0 ? std::sqrt(cost / m) : NAN;
    res->n_inliers = nin;
    res->n_outliers = n_stations - nin;
    res->n_corners_used = m;
    res->n_corners_rejected = rej;
    res->iterations = iters;
    res->rounds = rounds;
    dq_of_rt(Sf.X, res->X);
    dq_of_rt(Sf.Y, res->Y);
    std::memcpy(res->K, K->K, sizeof res->K);
    res->K[0] = Sf.kin[0];
    res->K[4] = Sf.kin[1];
    res->K[2] = Sf.kin[2];
    res->K[5] = Sf.kin[3];
    res->ndist = K->ndist;
    for (int c = 0; c < K->ndist; c++) res->dist[c] = Sf.kin[4 + c];
    return s2;
}

// The iid error bars (reproj.h Error bars): *C = H^-1, res->sigma_valid, cov_X and the
// sigmas (NaN when not valid), also as the _iid sigmas.
void iid_error_bars(const cv::Mat &H, double s2, int nin, cv::Mat *C_out, mdq_reproj_result *res)
{
    cv::Mat &C = *C_out;
    bool inv_ok = cv::invert(H, C, cv::DECOMP_CHOLESKY) != 0;
    res->sigma_valid = inv_ok && nin >= 4 && res->dof >= 3;
    // the iid rule (reproj.h Error bars): the sigmas when the station-aware rule cannot run
    res->sigma_rotation_rad_iid = res->sigma_translation_iid = NAN;
    if (res->sigma_valid) {
        double fac = s2 * res->dof / (res->dof - 2);
        for (int a = 0; a < 6; a++)
            for (int b = 0; b < 6; b++) res->cov_X[6 * a + b] = fac * C.at<double>(a, b);
        res->sigma_rotation_rad = std::sqrt(res->cov_X[0] + res->cov_X[7] + res->cov_X[14]);
        res->sigma_translation = std::sqrt(res->cov_X[21] + res->cov_X[28] + res->cov_X[35]);
        res->sigma_rotation_rad_iid = res->sigma_rotation_rad;
        res->sigma_translation_iid = res->sigma_translation;
    } else {
        for (int a = 0; a < 36; a++) res->cov_X[a] = NAN;
        res->sigma_rotation_rad = res->sigma_translation = NAN;
    }
}

// The tag clusters of the sandwich: the used corners of one (station, tag) of the inlier
// stations (tag < 0: the corner alone) -> cluster index in *cl, s_c = the sum of their scores
// (np doubles each) at sc[np * c]. Returns the number of clusters.
int tag_clusters(const Problem &P, const std::vector<char> &inl, const std::vector<char> &use_c,
                 const std::vector<double> &score, int np,
                 std::map<std::pair<int, long>, int> *cl_out, std::vector<double> *sc_out)
{
    const mdq_reproj_obs *obs = P.obs;
    std::map<std::pair<int, long>, int> &cl = *cl_out;
    std::vector<double> &sc = *sc_out;
    for (int i = 0; i < P.n_st; i++) {
        if (!inl[i]) continue;
        for (int c : P.idx[i]) {
            if (!use_c[c]) continue;
            long key = obs[c].tag >= 0 ? obs[c].tag : -1 - static_cast<long>(c);
            auto it = cl.emplace(std::make_pair(i, key), static_cast<int>(cl.size())).first;
            sc.resize(static_cast<size_t>(np) * cl.size(), 0.0);
            for (int u = 0; u < np; u++)
                sc[static_cast<size_t>(np) * it->second + u] +=
                    score[static_cast<size_t>(np) * c + u];
        }
    }
    return static_cast<int>(cl.size());
}

// The tag-clustered sandwich (reproj.h Error bars, a diagnostic) from the G cluster scores
// sc: returns M = CR1 sum_c s_c s_c^T; res->sigma_*_sandwich from B = C M C (m used corners).
cv::Mat sandwich(const cv::Mat &C, const std::vector<double> &sc, int G, int m, int np,
                 mdq_reproj_result *res)
{
    cv::Mat M = cv::Mat::zeros(np, np, CV_64F);
    for (int c = 0; c < G; c++) {
        const double *v = &sc[static_cast<size_t>(np) * c];
        for (int u = 0; u < np; u++)
            for (int w = 0; w < np; w++) M.at<double>(u, w) += v[u] * v[w];
    }
    double n2 = 2.0 * m;
    double cr1 = (G / (G - 1.0)) * ((n2 - 1) / (n2 - np));
    M *= cr1;
    cv::Mat B = C * M * C;
    res->sigma_rotation_rad_sandwich = std::sqrt(B.at<double>(0, 0) + B.at<double>(1, 1) +
                                                 B.at<double>(2, 2));
    res->sigma_translation_sandwich = std::sqrt(B.at<double>(3, 3) + B.at<double>(4, 4) +
                                                B.at<double>(5, 5));
    return M;
}

// The station term (reproj.h Error bars): per station, Hxx = its X block of H_i, the
// score g_i = sum of its corners' scores, its tags' scores s_t (the clusters cl, sc); q =
// sum_i g_X^T Hxx^-1 g_X / s2 (its pose-level residual) against t = sum_i sum_t s_t,X^T
// Hxx^-1 s_t,X / s2 (what independent tags give): tau^2 = max(0, q / (1 - 12 / 6 n) - t) /
// (6 n) over the n stations, and S = sum_i H_i[:, X] Hxx^-1 H_i[X, :]. With >=
// MDQ_REPROJ_MIN_STATIONS_EFFECT stations: res->station_effect, cov_X = C (M + tau^2 s2 S) C,
// the sigmas from it and sigma_rule = 1; Hst (each station's upper triangle) is mirrored.
void station_term(const Problem &P, const std::vector<char> &inl, const std::vector<char> &use_c,
                  const std::vector<double> &score, std::vector<double> &Hst,
                  const std::map<std::pair<int, long>, int> &cl, std::vector<double> &sc,
                  const cv::Mat &C, const cv::Mat &M, double s2, int np, mdq_reproj_result *res)
{
    const int n_stations = P.n_st;
    cv::Mat Ssum = cv::Mat::zeros(np, np, CV_64F);
    double q = 0, t = 0;
    int ns = 0;
    for (int i = 0; i < n_stations; i++) {
        if (!inl[i]) continue;
        cv::Mat Hi(np, np, CV_64F, &Hst[static_cast<size_t>(np) * np * i]);
        for (int u = 0; u < np; u++)
            for (int v = 0; v < u; v++) Hi.at<double>(u, v) = Hi.at<double>(v, u);
        cv::Mat Hxi;
        if (!cv::invert(Hi(cv::Range(0, 6), cv::Range(0, 6)), Hxi, cv::DECOMP_CHOLESKY)) continue;
        cv::Mat gx = cv::Mat::zeros(6, 1, CV_64F);
        for (int c : P.idx[i])
            if (use_c[c])
                for (int u = 0; u < 6; u++)
                    gx.at<double>(u) += score[static_cast<size_t>(np) * c + u];
        q += gx.dot(Hxi * gx) / s2;
        ns++;
        cv::Mat Hcx = Hi(cv::Range::all(), cv::Range(0, 6));
        Ssum += Hcx * Hxi * Hcx.t();
        for (auto it = cl.lower_bound(std::make_pair(i, std::numeric_limits<long>::min()));
             it != cl.end() && it->first.first == i; ++it) {
            cv::Mat v(6, 1, CV_64F, &sc[static_cast<size_t>(np) * it->second]);
            t += v.dot(Hxi * v) / s2;
        }
    }
    if (ns < MDQ_REPROJ_MIN_STATIONS_EFFECT) return;
    double d6 = 6.0 * ns;
    double tau2 = std::max(0.0, (q / (1.0 - 12.0 / d6) - t) / d6);
    res->station_effect = tau2;
    cv::Mat V = C * (M + tau2 * s2 * Ssum) * C;
    for (int a = 0; a < 6; a++)
        for (int b = 0; b < 6; b++) res->cov_X[6 * a + b] = V.at<double>(a, b);
    res->sigma_rotation_rad = std::sqrt(res->cov_X[0] + res->cov_X[7] + res->cov_X[14]);
    res->sigma_translation = std::sqrt(res->cov_X[21] + res->cov_X[28] + res->cov_X[35]);
    res->sigma_rule = 1;
}

} // namespace

extern "C" void mdq_reproj_options_default(mdq_reproj_options *opt)
{
    opt->max_iterations = 50;
    opt->outlier_threshold = 4.0;
    opt->refine_intrinsics = 0;
}

extern "C" int mdq_reproj_solve(mdq_setup setup, const double (*E)[8], int n_stations,
                                const mdq_intrinsics *K, const mdq_reproj_obs *obs, int n_obs,
                                const double X0[8], const double Y0[8],
                                const mdq_reproj_options *opt_in, mdq_reproj_result *res,
                                mdq_reproj_station *st, char *err, size_t errlen)
{
    if (!E || !K || (!obs && n_obs) || !X0 || !Y0 || !res || !st || n_stations < 1 || n_obs < 0) {
        if (err && errlen) std::snprintf(err, errlen, "reprojection: bad arguments");
        return -1;
    }
    mdq_reproj_options opt;
    if (opt_in) opt = *opt_in;
    else mdq_reproj_options_default(&opt);
    *res = mdq_reproj_result{};
    Problem P{};
    if (build_problem(setup, E, n_stations, K, obs, n_obs, &P, err, errlen) != 0) return -1;
    std::vector<char> active;
    int n_active = mark_active(P, obs, st, &active);
    res->n_stations = n_stations;
    res->n_corners = n_obs;
    if (n_active < 3) {
        std::snprintf(err, errlen,
                      "reprojection: %d station(s) with corners of >= %d tags, "
                      "need at least 3",
                      n_active, MDQ_REPROJ_MIN_TAGS);
        return -1;
    }
    State S = initial_state(K, X0, Y0);
    const int np12 = 12;
    const int np_int = 12 + 4 + P.ndist_real;
    const Fit F{P, active, n_active, opt.outlier_threshold, opt.max_iterations};

    State S12 = S;
    std::vector<char> inl, use_c;
    int iters = 0, rounds = 0;
    fit(F, &S12, np12, &inl, &use_c, &iters, &rounds);
    State Sf = S12;
    int np = np12;
    if (opt.refine_intrinsics)
        refine_intrinsics(F, S12, np_int, &Sf, &np, &inl, &use_c, &iters, res);
    // error bars at the solution
    cv::Mat H, g;
    int m = 0;
    std::vector<double> r2(n_obs, 0);
    std::vector<double> score(static_cast<size_t>(np) * n_obs, 0.0);
    std::vector<double> Hst(static_cast<size_t>(np) * np * n_stations, 0.0);
    double cost = evaluate(P, Sf, inl, use_c, 0, np, &H, &g, nullptr, &m, &score, &Hst);
    evaluate(P, Sf, active, use_c, 0, np, nullptr, nullptr, &r2, nullptr);
    int nin = station_stats(P, active, inl, r2, st);
    double s2 = fill_solution(P, K, Sf, inl, use_c, cost, m, np, nin, iters, rounds, res);
    cv::Mat C;
    iid_error_bars(H, s2, nin, &C, res);
    // the tag-clustered sandwich (reproj.h Error bars, a diagnostic): clusters = the used
    // corners of one (station, tag) (tag < 0: the corner alone), s_c = sum of their scores
    // J^T r, B = CR1 C (sum_c s_c s_c^T) C
    std::map<std::pair<int, long>, int> cl;
    std::vector<double> sc;
    const int G = tag_clusters(P, inl, use_c, score, np, &cl, &sc);
    res->n_clusters = G;
    res->sigma_rotation_rad_sandwich = res->sigma_translation_sandwich = NAN;
    res->station_effect = NAN;
    if (!res->sigma_valid || G < MDQ_REPROJ_MIN_CLUSTERS) return 0;
    cv::Mat M = sandwich(C, sc, G, m, np, res);
    station_term(P, inl, use_c, score, Hst, cl, sc, C, M, s2, np, res);

    return 0;
}

// ------------------------------------------------------------------ corners CSV ----

namespace
{

std::vector<std::string> split(const std::string &s)
{
    std::vector<std::string> f;
    size_t a = 0;
    for (;;) {
        size_t b = s.find(',', a);
        f.push_back(s.substr(a, b == std::string::npos ? std::string::npos : b - a));
        if (b == std::string::npos) break;
        a = b + 1;
    }
    for (std::string &x : f) {
        while (!x.empty() && (x.back() == ' ' || x.back() == '\r')) x.pop_back();
        size_t p = x.find_first_not_of(' ');
        x = p == std::string::npos ? "" : x.substr(p);
    }
    return f;
}

std::string base_of(const std::string &p)
{
    size_t s = p.find_last_of('/');
    return s == std::string::npos ? p : p.substr(s + 1);
}

bool num(const std::string &s, double *v)
{
    if (s.empty()) return false;
    char *end;
    errno = 0;
    *v = std::strtod(s.c_str(), &end);
    return *end == 0 && errno == 0 && std::isfinite(*v);
}

bool integer(const std::string &s, long *v)
{
    if (s.empty()) return false;
    char *end;
    errno = 0;
    *v = std::strtol(s.c_str(), &end, 10);
    return *end == 0 && errno == 0;
}

// The stations by image: the exact path -> station, and the name part alone -> station (-1:
// not unique). -1 (err set) when two stations name the same image.
int station_names(const char *const *images, int n_stations, std::map<std::string, int> *exact_out,
                  std::map<std::string, int> *base_out, char *err, size_t errlen)
{
    std::map<std::string, int> &exact = *exact_out, &base = *base_out;
    for (int i = 0; i < n_stations; i++) {
        std::string im = images[i] ? images[i] : "";
        if (im.empty()) continue;
        if (exact.count(im)) {
            std::snprintf(err, errlen, "image '%s' names two stations of the pairs file",
                          im.c_str());
            return -1;
        }
        exact[im] = i;
        std::string b = base_of(im);
        base[b] = base.count(b) ? -1 : i; // -1: the name part alone is not unique
    }
    return 0;
}

// The header (line 1) of the corners CSV in: col = the columns of image, tag_id, corner,
// u_px, v_px. Returns the fields a row needs (the last of them + 1), or -1 (err set).
int read_header(std::ifstream &in, const char *path, int col[5], char *err, size_t errlen)
{
    std::string line;
    if (!std::getline(in, line)) {
        std::snprintf(err, errlen, "%s: empty file (no header)", path);
        return -1;
    }
    std::vector<std::string> h = split(line);
    const char *need[] = {"image", "tag_id", "corner", "u_px", "v_px"};
    for (int c = 0; c < 5; c++) {
        auto it = std::find(h.begin(), h.end(), need[c]);
        if (it == h.end()) {
            std::snprintf(err, errlen,
                          "%s:1: header has no column '%s' (mdq-detect --corners "
                          "writes image,stamp_us,tag_id,corner,u_px,v_px)",
                          path, need[c]);
            return -1;
        }
        col[c] = static_cast<int>(it - h.begin());
    }
    return *std::max_element(col, col + 5) + 1;
}

// What the rows of a corners CSV are read against.
struct CornerCsv {
    const char *path;
    const mdq_board *board;
    const mdq_intrinsics *K;
    const std::map<std::string, int> &exact, &base; // station_names
    const int *col;                                 // read_header
    int ncol;
};

// Row ln (fields f) of the corners CSV: 1 with *o filled, 0 when its image is no station's
// (skipped), -1 (err set) on a bad row or a (station, tag, corner) already in *seen.
int parse_row(const CornerCsv &C, const std::vector<std::string> &f, long ln,
              std::set<std::tuple<int, long, long>> *seen, mdq_reproj_obs *o, char *err,
              size_t errlen)
{
    const char *path = C.path;
    const mdq_board *board = C.board;
    const mdq_intrinsics *K = C.K;
    const std::map<std::string, int> &exact = C.exact, &base = C.base;
    const int *col = C.col;
    const int ncol = C.ncol;
    if (static_cast<int>(f.size()) < ncol) {
        std::snprintf(err, errlen, "%s:%ld: %d fields, the header needs %d", path, ln,
                      static_cast<int>(f.size()), ncol);
        return -1;
    }
    const std::string &im = f[col[0]];
    int station = -1;
    auto e = exact.find(im);
    if (e != exact.end()) station = e->second;
    else {
        auto b = base.find(base_of(im));
        if (b != base.end()) station = b->second;
    }
    long id, corner;
    double u, w;
    if (!integer(f[col[1]], &id)) {
        std::snprintf(err, errlen, "%s:%ld: tag_id '%s' is not an integer", path, ln,
                      f[col[1]].c_str());
        return -1;
    }
    if (!integer(f[col[2]], &corner) || corner < 0 || corner > 3) {
        std::snprintf(err, errlen, "%s:%ld: corner '%s' is not 0..3", path, ln, f[col[2]].c_str());
        return -1;
    }
    if (corner >= mdq_board_corners_per_id(board)) { // board.h POINT GRIDS
        std::snprintf(err, errlen, "%s:%ld: corner %ld: a %s point has corner 0 only", path, ln,
                      corner, mdq_board_target_type_name(board->target_type));
        return -1;
    }
    if (!num(f[col[3]], &u) || !num(f[col[4]], &w)) {
        std::snprintf(err, errlen, "%s:%ld: u_px / v_px '%s', '%s' is not a finite number", path,
                      ln, f[col[3]].c_str(), f[col[4]].c_str());
        return -1;
    }
    double obj[4][3];
    if (id < 0 || id > 1000000000 ||
        mdq_board_tag_corners(board, static_cast<int>(id), obj) != MDQ_BOARD_OK) {
        std::snprintf(err, errlen,
                      "%s:%ld: tag %ld is not on the board (ids %d-%d): wrong "
                      "--board?",
                      path, ln, id, board->first_id, board->first_id + mdq_board_ntags(board) - 1);
        return -1;
    }
    if (u < -0.5 || w < -0.5 || u > K->width - 0.5 || w > K->height - 0.5) {
        std::snprintf(err, errlen,
                      "%s:%ld: corner (%.2f, %.2f) px is outside the %dx%d "
                      "image of the intrinsics",
                      path, ln, u, w, K->width, K->height);
        return -1;
    }
    if (station == -1 && base.count(base_of(im)) && base.at(base_of(im)) == -1) {
        std::snprintf(err, errlen,
                      "%s:%ld: image '%s' matches several stations by its "
                      "file name; give the same paths as the pairs file",
                      path, ln, im.c_str());
        return -1;
    }
    if (station < 0) return 0;
    if (!seen->insert(std::make_tuple(station, id, corner)).second) {
        std::snprintf(err, errlen, "%s:%ld: tag %ld corner %ld of image '%s' given twice", path, ln,
                      id, corner, im.c_str());
        return -1;
    }
    o->station = station;
    o->tag = static_cast<int>(id);
    for (int a = 0; a < 3; a++) o->obj[a] = obj[corner][a] * 1000.0;
    o->px[0] = u;
    o->px[1] = w;
    return 1;
}

} // namespace

extern "C" int mdq_reproj_read_corners(const char *path, const mdq_board *board,
                                       const mdq_intrinsics *K, const char *const *images,
                                       int n_stations, mdq_reproj_obs **obs_out, int *n_obs,
                                       int *skipped, char *err, size_t errlen)
{
    *obs_out = nullptr;
    *n_obs = 0;
    *skipped = 0;
    std::ifstream in(path);
    if (!in) {
        std::snprintf(err, errlen, "%s: cannot open: %s", path, std::strerror(errno));
        return -1;
    }
    std::map<std::string, int> exact, base;
    if (station_names(images, n_stations, &exact, &base, err, errlen) != 0) return -1;
    int col[5];
    int ncol = read_header(in, path, col, err, errlen);
    if (ncol < 0) return -1;
    const CornerCsv C{path, board, K, exact, base, col, ncol};
    std::string line;
    long ln = 1;
    std::vector<mdq_reproj_obs> v;
    std::set<std::tuple<int, long, long>> seen;
    while (std::getline(in, line)) {
        ln++;
        if (line.empty() || line == "\r") continue;
        mdq_reproj_obs o;
        int r = parse_row(C, split(line), ln, &seen, &o, err, errlen);
        if (r < 0) return -1;
        if (r == 0) {
            (*skipped)++;
            continue;
        }
        v.push_back(o);
    }
    if (in.bad()) {
        std::snprintf(err, errlen, "%s: read error", path);
        return -1;
    }
    if (v.empty()) {
        std::snprintf(err, errlen,
                      "%s: no corner row belongs to an image of the pairs file "
                      "(%d rows skipped): pairs and corners from different runs?",
                      path, *skipped);
        return -1;
    }
    *obs_out = static_cast<mdq_reproj_obs *>(std::malloc(v.size() * sizeof(mdq_reproj_obs)));
    if (!*obs_out) {
        std::snprintf(err, errlen, "out of memory");
        return -1;
    }
    std::memcpy(*obs_out, v.data(), v.size() * sizeof(mdq_reproj_obs));
    *n_obs = static_cast<int>(v.size());
    return 0;
}
