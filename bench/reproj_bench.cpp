// reproj_bench.cpp - the reprojection method (drivers/vision/reproj.h) against
// today's refined (mdq_refine_solve on the PnP poses) and an independent reprojection-level
// maximum-likelihood reference written here: Eigen's unsupported Levenberg-Marquardt with
// numeric derivatives over X, Y (rotation vectors + translations, absolute, not the
// library's right perturbations) and its own pinhole + k1 k2 p1 p2 k3 projection with the
// TRUE intrinsics, plain least squares over every corner, started at the truth.
// Also weighted refined (the weighted refinement on images): the same PnP poses through
// mdq_refine_add_cov with the detector's own covariances (board.h POSE COVARIANCE), and
// those covariances against the poses' true errors by distance (why the weighting gains
// what it gains).
// Cells: eye-to-hand, boards (tests/data/reproj_board.yaml, 0.45 m) at 0.4-2.0 m, tilts
// 0-60 deg; N = 8, 12, 20, 30 stations as nested subsets of one 30-station cell; corners
// from rendered images (blur 0.7 px, noise 1.5 grey levels) through the detector, as
// mdq-detect runs it, and (fast) projected with 0.3 px Gaussian noise.
// Cost: mdq_reproj_solve at N = 20 with 36 tags per station (examples/board_6x6.yaml at
// 0.7-1.0 m, tilts 0-40 deg), median of the cells. The run's own cost (seconds per sweep)
// is printed in the section; rendering dominates (0.3-0.5 s per image on this machine).
// usage: mdq-reproj-bench [--cells C] [--rendered-cells R] [--jpeg Q] [--out FILE]
//   --jpeg Q: every rendered image through a JPEG round trip at quality Q (cv::imencode)
#include <Eigen/Dense>
#include <unsupported/Eigen/NonLinearOptimization>
#include <unsupported/Eigen/NumericalDiff>

#include "../tests/reproj_sim.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>

using namespace rsim;

namespace {

struct RefFunctor {
    typedef double Scalar;
    enum { InputsAtCompileTime = Eigen::Dynamic, ValuesAtCompileTime = Eigen::Dynamic };
    typedef Eigen::VectorXd InputType;
    typedef Eigen::VectorXd ValueType;
    typedef Eigen::MatrixXd JacobianType;
    const std::vector<mdq_reproj_obs> *obs;
    std::vector<Eigen::Matrix4d> E;
    double fx, fy, cx, cy, k1, k2, p1, p2, k3;
    int inputs() const { return 12; }
    int values() const { return static_cast<int>(2 * obs->size()); }
    static Eigen::Matrix4d pose(const Eigen::VectorXd &x, int o)
    {
        Eigen::Vector3d r = x.segment<3>(o);
        double a = r.norm();
        Eigen::Matrix3d R = a > 0 ? Eigen::AngleAxisd(a, r / a).toRotationMatrix()
                                  : Eigen::Matrix3d::Identity();
        Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
        T.block<3, 3>(0, 0) = R;
        T.block<3, 1>(0, 3) = x.segment<3>(o + 3);
        return T;
    }
    int operator()(const Eigen::VectorXd &x, Eigen::VectorXd &f) const
    {
        Eigen::Matrix4d X = pose(x, 0), Y = pose(x, 6), Xi = X.inverse();
        std::vector<Eigen::Matrix4d> C(E.size());
        for (size_t i = 0; i < E.size(); i++) C[i] = Xi * E[i] * Y;
        for (size_t k = 0; k < obs->size(); k++) {
            const mdq_reproj_obs &o = (*obs)[k];
            Eigen::Vector4d p = C[o.station] * Eigen::Vector4d(o.obj[0], o.obj[1], o.obj[2], 1);
            double u = p[0] / p[2], v = p[1] / p[2], r2 = u * u + v * v;
            double rad = 1 + k1 * r2 + k2 * r2 * r2 + k3 * r2 * r2 * r2;
            double ud = u * rad + 2 * p1 * u * v + p2 * (r2 + 2 * u * u);
            double vd = v * rad + p1 * (r2 + 2 * v * v) + 2 * p2 * u * v;
            f[2 * k] = fx * ud + cx - o.px[0];
            f[2 * k + 1] = fy * vd + cy - o.px[1];
        }
        return 0;
    }
};

Eigen::VectorXd params_of(const Pose &X, const Pose &Y)
{
    Eigen::VectorXd x(12);
    for (int h = 0; h < 2; h++) {
        const Pose &P = h ? Y : X;
        cv::Vec3d r;
        cv::Rodrigues(P.R, r);
        for (int a = 0; a < 3; a++) {
            x[6 * h + a] = r[a];
            x[6 * h + 3 + a] = P.t[a];
        }
    }
    return x;
}

// the reference's X for the corners of the first n posed stations
Pose reference(const Cell &c, const std::vector<mdq_reproj_obs> &obs, const std::vector<double> &E,
               const mdq_intrinsics &K)
{
    RefFunctor fn;
    fn.obs = &obs;
    for (size_t i = 0; i < E.size() / 8; i++) {
        Pose p = of_dq(&E[8 * i]);
        Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
        for (int r = 0; r < 3; r++) {
            for (int q = 0; q < 3; q++) T(r, q) = p.R(r, q);
            T(r, 3) = p.t[r];
        }
        fn.E.push_back(T);
    }
    fn.fx = K.K[0];
    fn.fy = K.K[4];
    fn.cx = K.K[2];
    fn.cy = K.K[5];
    double d[5] = {0, 0, 0, 0, 0};
    for (int k = 0; k < std::min(5, K.ndist); k++) d[k] = K.dist[k];
    fn.k1 = d[0];
    fn.k2 = d[1];
    fn.p1 = d[2];
    fn.p2 = d[3];
    fn.k3 = d[4];
    Eigen::VectorXd x = params_of(c.X, c.Y);
    Eigen::NumericalDiff<RefFunctor> nd(fn);
    Eigen::LevenbergMarquardt<Eigen::NumericalDiff<RefFunctor>> lm(nd);
    lm.parameters.ftol = 1e-14;
    lm.parameters.xtol = 1e-14;
    lm.parameters.maxfev = 2000;
    lm.minimize(x);
    Eigen::Matrix4d X = RefFunctor::pose(x, 0);
    Pose P;
    for (int r = 0; r < 3; r++) {
        for (int q = 0; q < 3; q++) P.R(r, q) = X(r, q);
        P.t[r] = X(r, 3);
    }
    return P;
}

constexpr int kRows = 4;
const int kNs[kRows] = {8, 12, 20, 30};
constexpr int kBins = 4;  // station distance bins of 0.4 m from 0.4 m

struct Sums {
    // methods: 0 refined, 1 reprojection, 2 reference, 3 weighted refined
    double r2[4] = {0, 0, 0, 0}, t2[4] = {0, 0, 0, 0};
    double zr = 0, zt = 0, zr_sw = 0, zt_sw = 0;    // reprojection: its sigma, the sandwich
    double zr_iid = 0, zt_iid = 0;                  // and the iid rule's
    int n_rule = 0;                                 // fits with sigma_rule 1
    double tau2 = 0;                                // sum of station_effect over those
    double wzr = 0, wzt = 0, wcs = 0, wkf = 0;      // weighted: err/sigma, cov_scale, cov_factor
    int n = 0, fail = 0, unweighted = 0, n_sw = 0;
};

// per distance bin: the detector's pose error against its own covariance (camera frame)
struct Calib {
    double zr2[kBins] = {}, zt2[kBins] = {}, d2[kBins] = {}, er2[kBins] = {}, et2[kBins] = {};
    double sr2[kBins] = {}, st2[kBins] = {};
    // the corners against their true projections: sum of squared error (px^2, per axis),
    // of the radial component (outward from the tag's centre), of the per-image mean radial
    double c2[kBins] = {}, crad[kBins] = {}, crad2[kBins] = {}, img_rad2[kBins] = {};
    int nc[kBins] = {}, nimg[kBins] = {};
    int n[kBins] = {}, nocov = 0, nopose = 0;
    void corners(const mdq_board &b, const mdq_intrinsics &K, const Station &s, int bin)
    {
        double q[4], R[9], t[3];
        for (int i = 0; i < 9; i++) R[i] = s.C.R.val[i];
        mdq_q_from_matrix(R, q);
        for (int i = 0; i < 3; i++) t[i] = s.C.t[i] / 1000;
        double sum_rad = 0;
        int m = 0;
        for (const mdq_board_tag_obs &o : s.tags) {
            double obj[4][3], px[4][2], z[4];
            mdq_board_tag_corners(&b, o.id, obj);
            mdq_board_project(&K, q, t, obj, 4, px, z);
            double cx = (px[0][0] + px[1][0] + px[2][0] + px[3][0]) / 4;
            double cy = (px[0][1] + px[1][1] + px[2][1] + px[3][1]) / 4;
            for (int k = 0; k < 4; k++) {
                double ex = o.corners[k][0] - px[k][0], ey = o.corners[k][1] - px[k][1];
                double ux = px[k][0] - cx, uy = px[k][1] - cy, un = std::hypot(ux, uy);
                double rad = un > 0 ? (ex * ux + ey * uy) / un : 0;
                c2[bin] += (ex * ex + ey * ey) / 2;
                crad[bin] += rad;
                crad2[bin] += rad * rad;
                sum_rad += rad;
                nc[bin]++;
                m++;
            }
        }
        if (m > 0) {
            img_rad2[bin] += (sum_rad / m) * (sum_rad / m);
            nimg[bin]++;
        }
    }
    void add(const mdq_board &bd, const mdq_intrinsics &K, const Station &s)
    {
        if (!s.pose_ok) {
            nopose++;
            return;
        }
        if (!s.has_cov) {
            nocov++;
            return;
        }
        int b = std::min(kBins - 1, std::max(0, static_cast<int>((s.dist_mm - 400) / 400)));
        corners(bd, K, s, b);
        Pose m = of_dq(s.Cm);
        cv::Vec3d th;
        cv::Rodrigues(s.C.R * m.R.t(), th);  // R_true = Exp(th) R_hat
        cv::Vec3d dt = s.C.t - m.t;
        double e[6] = {th[0], th[1], th[2], dt[0], dt[1], dt[2]};
        Eigen::Matrix<double, 6, 6> S;
        for (int i = 0, k = 0; i < 6; i++)
            for (int j = i; j < 6; j++, k++) S(i, j) = S(j, i) = s.cov[k];
        Eigen::Matrix<double, 6, 1> ev;
        for (int a = 0; a < 6; a++) ev[a] = e[a];
        for (int a = 0; a < 3; a++) {
            zr2[b] += e[a] * e[a] / S(a, a);
            zt2[b] += e[3 + a] * e[3 + a] / S(3 + a, 3 + a);
            er2[b] += e[a] * e[a];
            et2[b] += e[3 + a] * e[3 + a];
            sr2[b] += S(a, a);
            st2[b] += S(3 + a, 3 + a);
        }
        d2[b] += ev.dot(S.ldlt().solve(ev));
        n[b]++;
    }
};

// cells x 30 stations; the N = 8, 12, 20, 30 nested subsets
int g_jpeg = 0;   // --jpeg Q

void sweep(const mdq_board &b, const mdq_intrinsics &K, int cells, bool rendered, Sums out[kRows],
           Calib *cal, unsigned seed)
{
    Renderer R;
    if (rendered) R.init(b);
    R.jpeg_quality = g_jpeg;
    std::mt19937_64 rng(seed);
    for (int k = 0; k < cells; k++) {
        Cell full = make_cell(MDQ_EYE_TO_HAND, b, K, kNs[kRows - 1], 400, 2000, 60 * M_PI / 180,
                              rng);
        for (size_t i = 0; i < full.st.size(); i++) {
            if (rendered) {
                R.corners(b, K, &full.st[i], 100000 * seed + 100 * k + i);
            } else {
                project_corners(b, K, &full.st[i], 0.3, rng);
                measure_pose(b, K, &full.st[i]);
            }
            cal->add(b, K, full.st[i]);
        }
        for (int h = 0; h < kRows; h++) {
            Cell c = full;
            c.st.resize(kNs[h]);
            mdq_refine_result rr, rw;
            std::vector<mdq_reproj_obs> obs;
            std::vector<double> E;
            if (refine(c, &rr) != 0) {
                out[h].fail++;
                continue;
            }
            corners_of(b, c, &obs, &E);
            std::vector<mdq_reproj_station> st(E.size() / 8);
            mdq_reproj_result res;
            char err[256];
            if (mdq_reproj_solve(c.setup, reinterpret_cast<const double(*)[8]>(E.data()),
                                 static_cast<int>(E.size() / 8), &K, obs.data(),
                                 static_cast<int>(obs.size()), rr.X, rr.Y, nullptr, &res,
                                 st.data(), err, sizeof err) != 0 || !res.sigma_valid) {
                out[h].fail++;
                continue;
            }
            int ncov = 0;
            bool wok = refine_cov(c, &rw, &ncov) == 0 && rw.sigma_valid;
            if (!wok) {
                out[h].fail++;
                continue;
            }
            if (!rw.weighted) out[h].unweighted++;
            Pose ref = reference(c, obs, E, K);
            double ref_dq[8];
            to_dq(ref, ref_dq);
            double er[4], et[4];
            x_error(rr.X, c.X, &er[0], &et[0]);
            x_error(res.X, c.X, &er[1], &et[1]);
            x_error(ref_dq, c.X, &er[2], &et[2]);
            x_error(rw.X, c.X, &er[3], &et[3]);
            for (int m = 0; m < 4; m++) {
                out[h].r2[m] += er[m] * er[m];
                out[h].t2[m] += et[m] * et[m];
            }
            out[h].zr += er[1] * er[1] / (res.sigma_rotation_rad * res.sigma_rotation_rad);
            out[h].zt += et[1] * et[1] / (res.sigma_translation * res.sigma_translation);
            if (std::isfinite(res.sigma_rotation_rad_sandwich)) {
                out[h].zr_sw += er[1] * er[1] / (res.sigma_rotation_rad_sandwich *
                                                 res.sigma_rotation_rad_sandwich);
                out[h].zt_sw += et[1] * et[1] / (res.sigma_translation_sandwich *
                                                 res.sigma_translation_sandwich);
                out[h].n_sw++;
            }
            out[h].zr_iid += er[1] * er[1] / (res.sigma_rotation_rad_iid * res.sigma_rotation_rad_iid);
            out[h].zt_iid += et[1] * et[1] / (res.sigma_translation_iid * res.sigma_translation_iid);
            if (res.sigma_rule) {
                out[h].n_rule++;
                out[h].tau2 += res.station_effect;
            }
            out[h].wzr += er[3] * er[3] / (rw.sigma_rotation_rad * rw.sigma_rotation_rad);
            out[h].wzt += et[3] * et[3] / (rw.sigma_translation * rw.sigma_translation);
            out[h].wcs += rw.cov_scale;
            out[h].wkf += rw.cov_factor;
            out[h].n++;
        }
        std::fprintf(stderr, "\r%s cell %d/%d", rendered ? "rendered" : "projected", k + 1, cells);
    }
    std::fprintf(stderr, "\n");
    std::fflush(stderr);
}

void table(FILE *f, const char *title, const Sums s[kRows], bool *goal_ratio, bool *goal_ref,
           bool *goal_sigma)
{
    std::fprintf(f, "%s\n\n", title);
    std::fprintf(f, "| N | cells | refined rot / trans | reprojection rot / trans | reference rot / "
                    "trans | reproj / refined (rot, trans) | reproj / reference (rot, trans) | "
                    "RMS err/sigma (rot, trans) | cells with the tag + station rule, mean "
                    "station_effect | diagnostic: RMS err/sigma of the iid rule (rot, trans) | "
                    "diagnostic: RMS err/sigma of the tag part alone (rot, trans) |\n"
                    "|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (int h = 0; h < kRows; h++) {
        int n = std::max(1, s[h].n);
        double r[3], t[3];
        for (int m = 0; m < 3; m++) {
            r[m] = std::sqrt(s[h].r2[m] / n) * 180 / M_PI;
            t[m] = std::sqrt(s[h].t2[m] / n);
        }
        double zr = std::sqrt(s[h].zr / n), zt = std::sqrt(s[h].zt / n);
        std::fprintf(f, "| %d | %d%s | %.5f deg / %.4f mm | %.5f deg / %.4f mm | %.5f deg / %.4f "
                        "mm | %.2f, %.2f | %.3f, %.3f | %.2f, %.2f | %d, %.3f | %.2f, %.2f | "
                        "%.2f, %.2f%s |\n", kNs[h],
                     s[h].n, s[h].fail ? " (+ failed)" : "", r[0], t[0], r[1], t[1], r[2], t[2],
                     r[1] / r[0], t[1] / t[0], r[1] / r[2], t[1] / t[2], zr, zt, s[h].n_rule,
                     s[h].tau2 / std::max(1, s[h].n_rule), std::sqrt(s[h].zr_iid / n),
                     std::sqrt(s[h].zt_iid / n), std::sqrt(s[h].zr_sw / std::max(1, s[h].n_sw)),
                     std::sqrt(s[h].zt_sw / std::max(1, s[h].n_sw)),
                     s[h].n_sw == s[h].n ? "" : " (not all cells)");
        *goal_ratio = *goal_ratio && r[1] <= 0.5 * r[0] && t[1] <= 0.5 * t[0];
        *goal_ref = *goal_ref && r[1] <= 1.10 * r[2] && t[1] <= 1.10 * t[2];
        *goal_sigma = *goal_sigma && zr >= 0.7 && zr <= 1.4 && zt >= 0.7 && zt <= 1.4;
    }
    std::fprintf(f, "\n");
}

void wtable(FILE *f, const char *title, const Sums s[kRows], bool *goal_ratio, bool *goal_sigma)
{
    std::fprintf(f, "%s\n\n", title);
    std::fprintf(f, "| N | cells | refined rot / trans | weighted rot / trans | weighted / refined "
                    "(rot, trans) | weighted RMS err/sigma (rot, trans) | mean cov_scale | "
                    "mean cov_factor |\n"
                    "|---|---|---|---|---|---|---|---|\n");
    for (int h = 0; h < kRows; h++) {
        int n = std::max(1, s[h].n);
        double r0 = std::sqrt(s[h].r2[0] / n) * 180 / M_PI, t0 = std::sqrt(s[h].t2[0] / n);
        double r3 = std::sqrt(s[h].r2[3] / n) * 180 / M_PI, t3 = std::sqrt(s[h].t2[3] / n);
        double zr = std::sqrt(s[h].wzr / n), zt = std::sqrt(s[h].wzt / n);
        char note[64] = "";
        if (s[h].unweighted)
            std::snprintf(note, sizeof note, " (%d not weighted: a pose without cov)",
                          s[h].unweighted);
        std::fprintf(f, "| %d | %d%s%s | %.5f deg / %.4f mm | %.5f deg / %.4f mm | %.2f, %.2f | "
                        "%.2f, %.2f | %.2f | %.2f |\n", kNs[h], s[h].n,
                     s[h].fail ? " (+ failed)" : "", note, r0, t0, r3, t3, r3 / r0, t3 / t0, zr,
                     zt, s[h].wcs / n, s[h].wkf / n);
        *goal_ratio = *goal_ratio && r3 <= 0.6 * r0 && t3 <= 0.6 * t0;
        *goal_sigma = *goal_sigma && zr >= 0.7 && zr <= 1.4 && zt >= 0.7 && zt <= 1.4;
    }
    std::fprintf(f, "\n");
}

void ctable(FILE *f, const char *title, const Calib &c)
{
    std::fprintf(f, "%s\n\n", title);
    std::fprintf(f, "| distance m | poses | RMS rot error (deg) / predicted | RMS trans error (mm) "
                    "/ predicted | RMS err/sigma rot (3 axes) | RMS err/sigma trans (3 axes) | "
                    "mean Mahalanobis^2 / 6 | corners: RMS error vs truth (px, per axis) | "
                    "radial error: mean / RMS (px) | per-image mean radial error, RMS (px) |\n"
                    "|---|---|---|---|---|---|---|---|---|---|\n");
    for (int b = 0; b < kBins; b++) {
        int n = std::max(1, c.n[b]), nc = std::max(1, c.nc[b]), ni = std::max(1, c.nimg[b]);
        std::fprintf(f, "| %.1f-%.1f | %d | %.5f / %.5f | %.4f / %.4f | %.2f | %.2f | %.2f | "
                        "%.4f | %+.4f / %.4f | %.4f |\n",
                     0.4 + 0.4 * b, 0.8 + 0.4 * b, c.n[b],
                     std::sqrt(c.er2[b] / (3 * n)) * 180 / M_PI,
                     std::sqrt(c.sr2[b] / (3 * n)) * 180 / M_PI, std::sqrt(c.et2[b] / (3 * n)),
                     std::sqrt(c.st2[b] / (3 * n)), std::sqrt(c.zr2[b] / (3 * n)),
                     std::sqrt(c.zt2[b] / (3 * n)), c.d2[b] / (6 * n), std::sqrt(c.c2[b] / nc),
                     c.crad[b] / nc, std::sqrt(c.crad2[b] / nc), std::sqrt(c.img_rad2[b] / ni));
    }
    std::fprintf(f, "\n(%d poses without a covariance, %d stations without a pose.)\n\n", c.nocov,
                 c.nopose);
}

}  // namespace

int main(int argc, char **argv)
{
    int cells = 30, rcells = 30;
    const char *out = nullptr;
    for (int i = 1; i + 1 < argc; i += 2) {
        if (!std::strcmp(argv[i], "--cells")) cells = std::atoi(argv[i + 1]);
        else if (!std::strcmp(argv[i], "--rendered-cells")) rcells = std::atoi(argv[i + 1]);
        else if (!std::strcmp(argv[i], "--out")) out = argv[i + 1];
        else if (!std::strcmp(argv[i], "--jpeg")) g_jpeg = std::atoi(argv[i + 1]);
    }
    mdq_board b, b36;
    mdq_intrinsics K;
    char err[256];
    if (mdq_board_load(MDQ_SOURCE_DIR "/tests/data/reproj_board.yaml", &b, err, sizeof err) ||
        mdq_board_load(MDQ_SOURCE_DIR "/examples/board_6x6.yaml", &b36, err, sizeof err) ||
        mdq_board_intrinsics_load(MDQ_SOURCE_DIR "/examples/camera_1280x720.yaml", &K, err,
                                  sizeof err)) {
        std::fprintf(stderr, "mdq-reproj-bench: %s\n", err);
        return 1;
    }
    Sums proj[kRows], rend[kRows];
    Calib cproj, crend;
    auto c0 = std::chrono::steady_clock::now();
    sweep(b, K, cells, false, proj, &cproj, 1);
    auto c1 = std::chrono::steady_clock::now();
    if (rcells > 0) sweep(b, K, rcells, true, rend, &crend, 2);
    auto c2 = std::chrono::steady_clock::now();

    // cost at N = 20, 36 tags per station
    std::vector<double> ms;
    int tags_min = 1000;
    std::mt19937_64 rng(3);
    for (int k = 0; k < 20; k++) {
        Cell c = make_cell(MDQ_EYE_TO_HAND, b36, K, 20, 700, 1000, 40 * M_PI / 180, rng);
        for (Station &s : c.st) {
            project_corners(b36, K, &s, 0.3, rng);
            measure_pose(b36, K, &s);
            tags_min = std::min(tags_min, static_cast<int>(s.tags.size()));
        }
        mdq_refine_result rr;
        if (refine(c, &rr) != 0) continue;
        std::vector<mdq_reproj_obs> obs;
        std::vector<double> E;
        corners_of(b36, c, &obs, &E);
        std::vector<mdq_reproj_station> st(E.size() / 8);
        mdq_reproj_result res;
        auto t0 = std::chrono::steady_clock::now();
        mdq_reproj_solve(c.setup, reinterpret_cast<const double(*)[8]>(E.data()),
                         static_cast<int>(E.size() / 8), &K, obs.data(),
                         static_cast<int>(obs.size()), rr.X, rr.Y, nullptr, &res, st.data(),
                         err, sizeof err);
            ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() -
                                                               t0).count());
    }
    std::sort(ms.begin(), ms.end());
    double med = ms.empty() ? NAN : ms[ms.size() / 2], mx = ms.empty() ? NAN : ms.back();

    FILE *f = out ? std::fopen(out, "w") : stdout;
    if (!f) return 1;
    char when[64];
    std::time_t now = std::time(nullptr);
    std::strftime(when, sizeof when, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
    double load[3] = {0, 0, 0};
    if (FILE *l = std::fopen("/proc/loadavg", "r")) {
        if (std::fscanf(l, "%lf %lf %lf", &load[0], &load[1], &load[2]) != 3) load[0] = NAN;
        std::fclose(l);
    }
    double sec_proj = std::chrono::duration<double>(c1 - c0).count();
    double sec_rend = std::chrono::duration<double>(c2 - c1).count();
    char jpeg_arg[32] = "";
    if (g_jpeg > 0) std::snprintf(jpeg_arg, sizeof jpeg_arg, " --jpeg %d", g_jpeg);
    std::fprintf(f, "\n## Reprojection refinement (build/bin/mdq-reproj-bench)\n\n"
                    "Run: %s, load average %.2f %.2f %.2f, `mdq-reproj-bench --cells %d "
                    "--rendered-cells %d%s` (projected sweep %.0f s, rendered sweep %.0f s). "
                    "Eye-to-hand cells, 0.45 m board at 0.4-2.0 m, tilts 0-60 deg, N = 8 / 12 / "
                    "20 / 30 nested stations per cell. RMS error of X over the cells for refined "
                    "(mdq_refine_solve on the PnP poses), reprojection (mdq-calibrate --method "
                    "reprojection's solver, started from refined) and the reference (an "
                    "independent Eigen LM over the same corners with the true intrinsics, plain "
                    "least squares, started at the truth). RMS err/sigma: of the reprojection "
                    "result's sigma (reproj.h Error bars: the tag-clustered corners plus a "
                    "station term estimated from the residuals, sigma_rule 1, station_effect = "
                    "tau^2; the iid rule when too few clusters or stations) and, as "
                    "diagnostics, of the iid rule (sigma_*_iid: sigma_px^2 (J^T J)^-1, the "
                    "reported sigma before 2026-12-15) and of the tag part alone "
                    "(sigma_*_sandwich).\n\n",
                 when, load[0], load[1], load[2], cells, rcells, jpeg_arg, sec_proj, sec_rend);
    bool gr = true, gf = true, gs = true, gr2 = true, gf2 = true, gs2 = true;
    table(f, "Projected corners, Gaussian noise 0.3 px:", proj, &gr, &gf, &gs);
    if (rcells > 0)
        table(f, g_jpeg > 0 ? "Rendered images (blur 0.7 px, noise 1.5 grey levels, then JPEG "
                              "at --jpeg quality) through the detector:"
                            : "Rendered images (blur 0.7 px, noise 1.5 grey levels) through the "
                              "detector:",
              rend, &gr2, &gf2, &gs2);
    std::fprintf(f, "Cost of mdq_reproj_solve at N = 20, %d-36 tags per station (board_6x6 at "
                    "0.7-1.0 m, tilts 0-40 deg): median %.1f ms, max %.1f ms over %zu cells.\n\n",
                 tags_min, med, mx, ms.size());
    bool wr = true, ws = true, wr2 = true, ws2 = true;
    std::fprintf(f, "### Weighted refined on the same cells (the weighted-refinement goal "
                    "on rendered stations)\n\n"
                    "weighted = mdq_refine_solve on the same PnP poses stored with "
                    "their own covariances (mdq_refine_add_cov, board.h POSE COVARIANCE); "
                    "refined = the same poses without (today's estimated common variances). "
                    "Goal: weighted RMS error <= 0.6x refined, RMS err/sigma in 0.7-1.4.\n\n");
    if (rcells > 0)
        wtable(f, "Rendered images through the detector, the detector's own covariances:", rend,
               &wr2, &ws2);
    wtable(f, "Projected corners (iid 0.3 px; the covariance model assumes the detector's "
              "edge-correlated corners, so it is not the model of this noise):", proj, &wr, &ws);
    if (rcells > 0)
        ctable(f, "The rendered stations' pose covariances against their errors, by distance "
                  "(camera frame, per axis):", crend);
    ctable(f, "The same for the projected stations:", cproj);
    std::fprintf(f, "Goals (pose covariances and the reprojection method): "
                    "reprojection <= 0.5x refined RMS: projected %s%s; "
                    "within 1.10x of the reference: projected %s%s; RMS err/sigma in 0.7-1.4: "
                    "projected %s%s; cost <= 50 ms at N = 20: %s; weighted refined <= 0.6x "
                    "refined%s; weighted RMS err/sigma in 0.7-1.4%s.\n",
                 gr ? "met" : "NOT met", rcells > 0 ? (gr2 ? ", rendered met" : ", rendered NOT met") : "",
                 gf ? "met" : "NOT met", rcells > 0 ? (gf2 ? ", rendered met" : ", rendered NOT met") : "",
                 gs ? "met" : "NOT met", rcells > 0 ? (gs2 ? ", rendered met" : ", rendered NOT met") : "",
                 med <= 50 ? "met" : "NOT met",
                 rcells > 0 ? (wr2 ? ": rendered met" : ": rendered NOT met") : ": rendered not run",
                 rcells > 0 ? (ws2 ? ": rendered met" : ": rendered NOT met") : ": rendered not run");
    if (f != stdout) std::fclose(f);
    return 0;
}
