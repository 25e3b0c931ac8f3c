// bench_detect - accuracy and timing of the vision front end on rendered images.
//
// Renders a board (default examples/board_6x6.yaml: 6x6 tag36h11, 40 mm) through a
// 1280x720, f = 900 px camera with mild distortion at distances 0.3..2 m and tilts up to
// 60 deg, then measures against the truth, on the same images:
//   plain    AprilTag corners (OpenCV pixel convention) straight into the board PnP with
//            the distortion coefficients (board.h),
//   refined  the mdq-detect pipeline: its detection (kalibrgrid.h detect_board_tags, so
//            MISSING TAGS included; plain and raw use the same tags), edge-refined,
//            undistorted corners, same PnP,
//   solvePnP the reference: AprilTag corners (half-pixel fix) of every board tag
//            found at quad_decimate 1 (a separate detector) straight into cv::solvePnP
//            (SOLVEPNP_ITERATIVE) with the distortion,
// and the detection time with quad_decimate 1 and 2. Output: Markdown tables on stdout.
//
// usage: bench_detect [--board FILE] [--n N per distance] [--decimate D] [--seed S]
//                     [--dists D1,D2,..] [--blur PX] [--noise GREY] [--redetect PX]
//                     [--debias 0|1|2] (tagdetect.h DEBIAS, experimental) [--timing-only]
//                     [--no-timing]
//        bench_detect --cov S1,S2,.. [--n N] [--dists ..] [--cov-floor PX] [--no-refine]
//                     [--verbose]
//   --cov: the pose covariance against the truth instead (tables of RMS(error / sigma) per
//   axis by seed, distance and tilt, and the edges' outward offset by cell size: the
//   EDGE BIAS table of tagdetect.h); with --dists 0.3,0.5,0.75,1.0,1.25,1.5,2.0 --n 6 the
//   poses of tests/test_detect_cov.cpp. --cov-floor: the sigma floor (default board.h's);
//   --no-refine: AprilTag's corners only; --verbose: one line per pose on stderr.
//        bench_detect --pnp-check INTRINSICS BOARD POSES.csv CORNERS.csv [LIMIT_PX]
//   --pnp-check: mdq-detect's poses against cv::solvePnP on the same corners (pnp_check;
//   bench/twosession.sh).
#include "board.h"
#include "kalibrgrid.h"
#include "tagdetect.h"
#include "tagrender.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

namespace
{

void q_from_R(const cv::Matx33d &R, double q[4])
{
    cv::Vec3d r;
    cv::Rodrigues(R, r);
    double a = cv::norm(r);
    cv::Vec3d ax = a > 1e-15 ? r / a : cv::Vec3d(1, 0, 0);
    q[0] = std::cos(a / 2);
    for (int i = 0; i < 3; i++) q[i + 1] = ax[i] * std::sin(a / 2);
}

struct Truth {
    double q[4], t[3];
};

using mdq::R_from_q;

// Board centre at depth d on a random ray within the central part of the view, tilted by
// `tilt` about a random in-plane axis, rolled randomly by up to 30 deg.
Truth random_pose(const mdq_board &b, const mdq_intrinsics &K, double d, double tilt,
                  std::mt19937_64 &rng)
{
    std::uniform_real_distribution<double> U(-1, 1);
    double az = M_PI * U(rng), roll = M_PI / 6 * U(rng);
    cv::Vec3d axis(std::cos(az), std::sin(az), 0);
    cv::Matx33d Rt, Rr;
    cv::Rodrigues(axis * tilt, Rt);
    cv::Rodrigues(cv::Vec3d(0, 0, roll), Rr);
    cv::Matx33d R = Rt * Rr;
    double p = b.tag_size * (1 + b.tag_spacing);
    cv::Vec3d cb((b.cols - 1) * p / 2 + b.tag_size / 2, (b.rows - 1) * p / 2 + b.tag_size / 2, 0);
    double u = K.K[2] + 0.15 * K.width * U(rng), v = K.K[5] + 0.15 * K.height * U(rng);
    cv::Vec3d C((u - K.K[2]) / K.K[0] * d, (v - K.K[5]) / K.K[4] * d, d);
    cv::Vec3d t = C - R * cb;
    Truth T;
    q_from_R(R, T.q);
    for (int i = 0; i < 3; i++) T.t[i] = t[i];
    return T;
}

void pose_error(const Truth &T, const mdq_board_pose &P, double *t_mm, double *r_deg)
{
    double dt = 0;
    for (int i = 0; i < 3; i++) dt += (P.t[i] - T.t[i]) * (P.t[i] - T.t[i]);
    *t_mm = std::sqrt(dt) * 1000;
    cv::Matx33d D = R_from_q(P.q).t() * R_from_q(T.q);
    double c = std::max(-1.0, std::min(1.0, (cv::trace(D) - 1) / 2));
    *r_deg = std::acos(c) * 180 / M_PI;
}

struct Stats {
    std::vector<double> v;
    double median() const
    {
        if (v.empty()) return NAN;
        std::vector<double> s = v;
        std::sort(s.begin(), s.end());
        return s[s.size() / 2];
    }
    double rms() const
    {
        if (v.empty()) return NAN;
        double s = 0;
        for (double x : v) s += x * x;
        return std::sqrt(s / v.size());
    }
    double p90() const
    {
        if (v.empty()) return NAN;
        std::vector<double> s = v;
        std::sort(s.begin(), s.end());
        return s[std::min(s.size() - 1, static_cast<size_t>(0.9 * s.size()))];
    }
};


// --cov: the pose covariance (board.h POSE COVARIANCE) against the truth, as
// tests/test_detect_cov.cpp measures it (same poses for the same seed: tilt, then
// random_pose, then the noise seed, distances outer), over several seeds; tables of
// RMS(error / predicted sigma) per axis by distance and by tilt, and the corner errors
// behind them: true corner error (undistorted px, used tags), the fit's own sigma (no
// floor), the common radial bias (mean over the used tags of the outward corner error).
struct CovRec {
    unsigned seed;
    double d, tilt_deg, sigma_px, sigma_raw_px, corner_rms_px, radial_px, shift_px[2], z[6];
    int ntags, nref;
};

void cov_table(const char *title, const std::vector<CovRec> &recs,
               const std::vector<std::pair<double, double>> &bins, bool by_tilt)
{
    const char *ax[6] = {"rot x", "rot y", "rot z", "t x", "t y", "t z"};
    std::printf("\n%s\n\n| %s | poses |", title, by_tilt ? "tilt deg" : "distance m");
    for (const char *a : ax) std::printf(" %s |", a);
    std::printf(" sigma_px med | fit sigma px med (no floor) | true corner err px RMS | "
                "common radial bias px RMS | refined tags %% |\n|---|---|");
    for (int i = 0; i < 6; i++) std::printf("---|");
    std::printf("---|---|---|---|---|\n");
    for (const auto &b : bins) {
        double sz[6] = {0};
        Stats sg, sr, cr, rb;
        double nr = 0, nt = 0;
        int m = 0;
        for (const CovRec &r : recs) {
            double v = by_tilt ? r.tilt_deg : r.d;
            if (v < b.first || v >= b.second) continue;
            for (int i = 0; i < 6; i++) sz[i] += r.z[i] * r.z[i];
            sg.v.push_back(r.sigma_px);
            sr.v.push_back(r.sigma_raw_px);
            cr.v.push_back(r.corner_rms_px);
            rb.v.push_back(r.radial_px);
            nr += r.nref;
            nt += r.ntags;
            m++;
        }
        if (!m) continue;
        if (by_tilt) std::printf("| %.0f-%.0f | %d |", b.first, b.second, m);
        else std::printf("| %.2f | %d |", b.first, m);
        for (int i = 0; i < 6; i++) std::printf(" %.2f |", std::sqrt(sz[i] / m));
        std::printf(" %.3f | %.3f | %.3f | %.3f | %.0f |\n", sg.median(), sr.median(), cr.rms(),
                    rb.rms(), nt > 0 ? 100 * nr / nt : 0.0);
    }
}

int run_cov(const mdq_board &board, const mdq_intrinsics &K, const mdq::BoardPattern &pat,
            const std::vector<unsigned> &seeds, const std::vector<double> &dists, int n,
            mdq::CameraRenderOptions ro, bool refine, double floor_px, bool verbose)
{
    mdq::DetectOptions dopt; // mdq-detect's defaults
    mdq::TagDetector det;
    std::string e;
    if (!det.init(board.family, dopt, &e)) {
        std::fprintf(stderr, "bench_detect: %s\n", e.c_str());
        return 1;
    }
    mdq_intrinsics Kp = K; // the pinhole camera of the undistorted corners
    Kp.ndist = 0;
    std::memset(Kp.dist, 0, sizeof Kp.dist);
    std::vector<CovRec> recs;
    // per-edge outward offset of the used tags' edges (px) by the cell size across the edge
    const double cbins[] = {1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 5.0, 6.0, 8.0, 12.0, 1e9};
    const int ncb = sizeof cbins / sizeof cbins[0] - 1;
    std::vector<Stats> eb_ref(ncb), eb_at(ncb);
    char err[256];
    int fails = 0;
    for (unsigned seed : seeds) {
        std::mt19937_64 rng(seed);
        std::uniform_real_distribution<double> Ut(0, 60 * M_PI / 180);
        for (double d : dists) {
            for (int k = 0; k < n; k++) {
                double tilt = Ut(rng);
                Truth T = random_pose(board, K, d, tilt, rng);
                ro.seed = rng();
                ro.roi = mdq::paper_roi(pat, K, T.q, T.t);
                cv::Mat img = mdq::render_camera_image(pat, K, T.q, T.t, ro);
                // mdq-detect's detection (kalibrgrid.h, MISSING TAGS included)
                std::vector<mdq::TagObs> obs = mdq::detect_board_tags(det, board, img, K);
                if (refine)
                    for (auto &o : obs) det.refine(img, K, &o);
                mdq_board_pose P, P0;
                std::vector<int> used;
                mdq_board_pose_options po;
                mdq_board_pose_options_default(&po);
                if (floor_px >= 0) po.cov_edge_sigma_floor_px = po.cov_sigma_floor_px = floor_px;
                if (mdq::board_pose(board, K, obs, true, true, &po, &P, &used, err, sizeof err) !=
                        MDQ_BOARD_OK ||
                    !P.has_cov) {
                    fails++;
                    continue;
                }
                mdq_board_pose_options o0;
                mdq_board_pose_options_default(&o0);
                o0.cov_sigma_floor_px = o0.cov_edge_sigma_floor_px = 0;
                mdq::board_pose(board, K, obs, true, true, &o0, &P0, nullptr, err, sizeof err);
                CovRec r{};
                r.seed = seed;
                r.d = d;
                r.tilt_deg = tilt * 180 / M_PI;
                r.sigma_px = P.sigma_px;
                r.sigma_raw_px = P0.has_cov ? P0.sigma_px : NAN;
                r.ntags = P.ntags;
                double ev[6];
                mdq::pose_error6(T.q, T.t, P.q, P.t, ev);
                for (int i = 0; i < 6; i++) r.z[i] = ev[i] / std::sqrt(P.cov[i][i]);
                double se = 0, srad = 0, sh[2] = {0, 0};
                int nc = 0;
                for (const auto &o : obs) {
                    if (std::find(used.begin(), used.end(), o.id) == used.end()) continue;
                    double c[4][3], px[4][2];
                    mdq_board_tag_corners(&board, o.id, c);
                    mdq_board_project(&Kp, T.q, T.t, c, 4, px, nullptr);
                    double mx = 0, my = 0;
                    for (int j = 0; j < 4; j++) {
                        mx += px[j][0] / 4;
                        my += px[j][1] / 4;
                    }
                    for (int eg = 0; eg < 4; eg++) { // edge eg: corner eg -> eg + 1
                        const double *a = px[eg], *b = px[(eg + 1) % 4];
                        double tx = b[0] - a[0], ty = b[1] - a[1], L = std::hypot(tx, ty);
                        double nx = -ty / L, ny = tx / L;
                        if (nx * ((a[0] + b[0]) / 2 - mx) + ny * ((a[1] + b[1]) / 2 - my) < 0) {
                            nx = -nx;
                            ny = -ny;
                        }
                        const double *o1 = px[(eg + 2) % 4], *o2 = px[(eg + 3) % 4];
                        double across = 0.5 *
                                        (std::fabs(nx * (o1[0] - a[0]) + ny * (o1[1] - a[1])) +
                                         std::fabs(nx * (o2[0] - a[0]) + ny * (o2[1] - a[1]))) /
                                        det.width_at_border();
                        double off = 0;
                        for (int j : {eg, (eg + 1) % 4})
                            off += 0.5 * (nx * (o.corners_ud[j][0] - px[j][0]) +
                                          ny * (o.corners_ud[j][1] - px[j][1]));
                        int bi = 0;
                        while (bi + 1 < ncb && across >= cbins[bi + 1]) bi++;
                        (o.refined ? eb_ref : eb_at)[bi].v.push_back(off);
                    }
                    for (int j = 0; j < 4; j++) {
                        double ex = o.corners_ud[j][0] - px[j][0],
                               ey = o.corners_ud[j][1] - px[j][1];
                        double ux = px[j][0] - mx, uy = px[j][1] - my, l = std::hypot(ux, uy);
                        se += ex * ex + ey * ey;
                        sh[0] += ex;
                        sh[1] += ey;
                        srad += (ex * ux + ey * uy) / l;
                        nc++;
                    }
                    r.nref += o.refined ? 1 : 0;
                }
                r.corner_rms_px = nc ? std::sqrt(se / (2.0 * nc)) : NAN;
                r.radial_px = nc ? srad / nc : NAN;
                r.shift_px[0] = nc ? sh[0] / nc : NAN;
                r.shift_px[1] = nc ? sh[1] / nc : NAN;
                recs.push_back(r);
                if (verbose) {
                    std::fprintf(stderr,
                                 "seed %u d %.2f tilt %4.1f tags %2d/%2d sigma %.3f fit %.3f "
                                 "true %.3f radial %+.3f shift %+.4f %+.4f z",
                                 seed, d, r.tilt_deg, r.nref, r.ntags, r.sigma_px, r.sigma_raw_px,
                                 r.corner_rms_px, r.radial_px, r.shift_px[0], r.shift_px[1]);
                    for (int i = 0; i < 6; i++) std::fprintf(stderr, " %6.2f", r.z[i]);
                    std::fprintf(stderr, "\n");
                }
            }
        }
    }
    std::vector<std::pair<double, double>> db, tb = {{0, 15}, {15, 30}, {30, 45}, {45, 60.01}};
    for (double d : dists) db.push_back({d, d + 1e-9});
    for (unsigned seed : seeds) {
        std::vector<CovRec> one;
        for (const CovRec &r : recs)
            if (r.seed == seed) one.push_back(r);
        char t[96];
        std::snprintf(t, sizeof t, "seed %u: RMS(error / sigma) per axis, all poses", seed);
        cov_table(t, one, {{0, 100}}, false);
    }
    cov_table("All seeds, by distance", recs, db, false);
    cov_table("All seeds, by tilt", recs, tb, true);
    std::printf("\nOutward offset of the used tags' edges (px, mean / RMS / edges) by the cell "
                "size across the edge\n\n| cell px | refined | AprilTag |\n|---|---|---|\n");
    for (int i = 0; i < ncb; i++) {
        auto mean = [](const Stats &st) {
            double s = 0;
            for (double x : st.v) s += x;
            return st.v.empty() ? NAN : s / st.v.size();
        };
        if (eb_ref[i].v.empty() && eb_at[i].v.empty()) continue;
        std::printf("| %.1f-%.1f | %+.4f / %.4f / %zu | %+.4f / %.4f / %zu |\n", cbins[i],
                    std::min(cbins[i + 1], 99.0), mean(eb_ref[i]), eb_ref[i].rms(),
                    eb_ref[i].v.size(), mean(eb_at[i]), eb_at[i].rms(), eb_at[i].v.size());
    }
    std::printf("\n%d images without a pose or covariance\n", fails);
    return 0;
}

// --pnp-check: mdq-detect's poses against cv::solvePnP (SOLVEPNP_ITERATIVE, the
// distortion) on the same corners. For each image of POSES.csv (mdq-detect --csv) with
// its points in CORNERS.csv (--corners): the RMS over the points of the distance between
// the two poses' projections, px. Prints one line per image and the worst; exit 0 when
// every image is within LIMIT px (default 0.05), 1 when one is not, 2 on bad input.
std::vector<std::string> csv_fields(const std::string &line)
{
    std::vector<std::string> f;
    size_t a = 0;
    for (size_t b; (b = line.find(',', a)) != std::string::npos; a = b + 1)
        f.push_back(line.substr(a, b - a));
    f.push_back(line.substr(a));
    return f;
}

int pnp_check(const char *kpath, const char *bpath, const char *poses, const char *corners,
              double limit)
{
    mdq_intrinsics K;
    mdq_board b;
    char err[400];
    if (mdq_board_intrinsics_load(kpath, &K, err, sizeof err) != MDQ_BOARD_OK ||
        mdq_board_load(bpath, &b, err, sizeof err) != MDQ_BOARD_OK) {
        std::fprintf(stderr, "bench_detect --pnp-check: %s\n", err);
        return 2;
    }
    std::FILE *fp = std::fopen(poses, "r"), *fc = std::fopen(corners, "r");
    if (!fp || !fc) {
        std::fprintf(stderr, "bench_detect --pnp-check: cannot read %s\n", fp ? corners : poses);
        if (fp) std::fclose(fp);
        if (fc) std::fclose(fc);
        return 2;
    }
    struct Img {
        std::vector<cv::Point3d> obj;
        std::vector<cv::Point2d> px;
    };
    std::vector<std::pair<std::string, Img>> imgs;
    char line[4096];
    std::fgets(line, sizeof line, fc); // header: image,stamp_us,tag_id,corner,u_px,v_px
    while (std::fgets(line, sizeof line, fc)) {
        std::vector<std::string> f = csv_fields(std::string(line, std::strcspn(line, "\r\n")));
        if (f.size() < 6 || f[3] != "0") continue;
        if (imgs.empty() || imgs.back().first != f[0]) imgs.push_back({f[0], Img()});
        double o[4][3];
        if (mdq_board_tag_corners(&b, std::atoi(f[2].c_str()), o) != MDQ_BOARD_OK) continue;
        imgs.back().second.obj.emplace_back(o[0][0], o[0][1], o[0][2]);
        imgs.back().second.px.emplace_back(std::atof(f[4].c_str()), std::atof(f[5].c_str()));
    }
    std::fclose(fc);
    cv::Mat Km(3, 3, CV_64F, K.K), Dm(1, std::max(K.ndist, 4), CV_64F, cv::Scalar(0));
    for (int i = 0; i < K.ndist; i++) Dm.at<double>(i) = K.dist[i];
    double worst = 0;
    int n = 0, over = 0;
    std::fgets(line, sizeof line, fp); // image,stamp_us,cam_x,..,cam_qz,...
    while (std::fgets(line, sizeof line, fp)) {
        std::vector<std::string> f = csv_fields(std::string(line, std::strcspn(line, "\r\n")));
        if (f.size() < 9) continue;
        const Img *im = nullptr;
        for (const auto &p : imgs)
            if (p.first == f[0]) im = &p.second;
        if (!im || im->obj.size() < 4) continue;
        double q[4], t[3];
        for (int k = 0; k < 3; k++) t[k] = std::atof(f[2 + k].c_str()) / 1000; // mm -> m
        for (int k = 0; k < 4; k++) q[k] = std::atof(f[5 + k].c_str());
        const double w = q[0], x = q[1], y = q[2], z = q[3];
        cv::Matx33d R(1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
                      2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                      2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y));
        cv::Mat rv_m, tv_m(3, 1, CV_64F, t), rv, tv;
        cv::Rodrigues(cv::Mat(R), rv_m);
        cv::solvePnP(im->obj, im->px, Km, Dm, rv, tv, false, cv::SOLVEPNP_ITERATIVE);
        std::vector<cv::Point2d> pm, pc;
        cv::projectPoints(im->obj, rv_m, tv_m, Km, Dm, pm);
        cv::projectPoints(im->obj, rv, tv, Km, Dm, pc);
        double d2 = 0, rm = 0, rc = 0;
        for (size_t k = 0; k < pm.size(); k++) {
            d2 += std::pow(cv::norm(pm[k] - pc[k]), 2);
            rm += std::pow(cv::norm(pm[k] - im->px[k]), 2);
            rc += std::pow(cv::norm(pc[k] - im->px[k]), 2);
        }
        double d = std::sqrt(d2 / pm.size());
        std::printf("%s: %zu points, mdq vs solvePnP %.4f px RMS (reprojection mdq %.4f, "
                    "solvePnP %.4f px)\n",
                    f[0].c_str(), pm.size(), d, std::sqrt(rm / pm.size()),
                    std::sqrt(rc / pm.size()));
        worst = std::max(worst, d);
        n++;
        if (!(d <= limit)) over++;
    }
    std::fclose(fp);
    std::printf("pnp-check: %d images, worst %.4f px, %d over %.3f px\n", n, worst, over, limit);
    return n > 0 && over == 0 ? 0 : 1;
}

} // namespace

int main(int argc, char **argv)
{
    if (argc >= 6 && std::strcmp(argv[1], "--pnp-check") == 0)
        return pnp_check(argv[2], argv[3], argv[4], argv[5], argc > 6 ? std::atof(argv[6]) : 0.05);
    std::string board_path = std::string(MDQ_SOURCE_DIR) + "/examples/board_6x6.yaml";
    int n = 10;
    float decimate = 2;
    unsigned seed = 7;
    bool timing = true, accuracy = true, verbose = false;
    std::vector<double> dists = {0.3, 0.4, 0.5, 0.75, 1.0, 1.25, 1.5, 2.0};
    mdq::CameraRenderOptions ro;
    double redetect = mdq::DetectOptions().redetect_cell_px;
    std::vector<unsigned> cov_seeds;
    bool refine = true;
    int debias = 0;        // --debias 0|1|2: tagdetect.h DEBIAS (experimental)
    double cov_floor = -1; // --cov-floor: the sigma floor (default board.h's)
    for (int i = 1; i < argc; i++) {
        std::string a = argv[i];
        if (a == "--board" && i + 1 < argc) board_path = argv[++i];
        else if (a == "--n" && i + 1 < argc) n = std::atoi(argv[++i]);
        else if (a == "--decimate" && i + 1 < argc) decimate = std::atof(argv[++i]);
        else if (a == "--seed" && i + 1 < argc) seed = std::atoi(argv[++i]);
        else if (a == "--timing-only") accuracy = false;
        else if (a == "--no-timing") timing = false;
        else if (a == "--verbose") verbose = true;
        else if (a == "--no-refine") refine = false;
        else if (a == "--debias" && i + 1 < argc) debias = std::atoi(argv[++i]);
        else if (a == "--cov-floor" && i + 1 < argc) cov_floor = std::atof(argv[++i]);
        else if (a == "--blur" && i + 1 < argc) ro.blur_sigma_px = std::atof(argv[++i]);
        else if (a == "--noise" && i + 1 < argc) ro.noise_sigma = std::atof(argv[++i]);
        else if (a == "--redetect" && i + 1 < argc) redetect = std::atof(argv[++i]);
        else if (a == "--cov" && i + 1 < argc) {
            for (const char *c = argv[++i]; *c;) {
                char *end;
                unsigned long v = std::strtoul(c, &end, 10);
                if (end == c) break;
                cov_seeds.push_back(static_cast<unsigned>(v));
                c = *end == ',' ? end + 1 : end;
            }
            if (cov_seeds.empty()) {
                std::fprintf(stderr, "bench_detect: --cov wants seeds, e.g. --cov 14,3,5\n");
                return 2;
            }
        } else if (a == "--dists" && i + 1 < argc) {
            dists.clear();
            for (const char *c = argv[++i]; *c;) {
                char *end;
                double v = std::strtod(c, &end);
                if (end == c || !(v > 0)) break;
                dists.push_back(v);
                c = *end == ',' ? end + 1 : end;
            }
        } else {
            std::fprintf(
                stderr, "usage: bench_detect [--board FILE] [--n N] [--decimate D] "
                        "[--seed S] [--dists D1,D2,..] [--blur PX] [--noise GREY] [--redetect PX]\n"
                        "                    [--debias 0|1|2] [--timing-only] [--no-timing]\n"
                        "       bench_detect --cov S1,S2,.. [--n N] [--dists ..] [--cov-floor PX] "
                        "[--no-refine] [--verbose]\n");
            return 2;
        }
    }
    char err[256];
    mdq_board board;
    if (mdq_board_load(board_path.c_str(), &board, err, sizeof err) != MDQ_BOARD_OK) {
        std::fprintf(stderr, "bench_detect: %s\n", err);
        return 1;
    }
    mdq_intrinsics K;
    std::memset(&K, 0, sizeof K);
    const double Km[9] = {900, 0, 639.5, 0, 900, 359.5, 0, 0, 1};
    std::memcpy(K.K, Km, sizeof Km);
    const double dist[5] = {-0.08, 0.05, 0.0005, -0.0003, 0.0};
    std::memcpy(K.dist, dist, sizeof dist);
    K.ndist = 5;
    K.width = 1280;
    K.height = 720;

    mdq::BoardPattern pat;
    std::string e;
    if (!pat.init(board, &e)) {
        std::fprintf(stderr, "bench_detect: %s\n", e.c_str());
        return 1;
    }
    if (!cov_seeds.empty())
        return run_cov(board, K, pat, cov_seeds, dists, n, ro, refine, cov_floor, verbose);
    std::mt19937_64 rng(seed);

    std::printf("board %dx%d %s, tag %.0f mm, spacing %.2f; camera 1280x720 f=900, "
                "dist k1 k2 p1 p2 = %.3g %.3g %.3g %.3g; render %dx%d supersampling, blur "
                "%.2g px, noise %.2g grey levels; %d poses per distance, tilt uniform in "
                "[0, 60] deg, quad_decimate %.0f (again at 1 below %.1f px cells)\n\n",
                board.cols, board.rows, board.family, board.tag_size * 1000, board.tag_spacing,
                dist[0], dist[1], dist[2], dist[3], ro.supersample, ro.supersample,
                ro.blur_sigma_px, ro.noise_sigma, n, decimate, redetect);

    if (accuracy) {
        mdq::DetectOptions dopt;
        dopt.quad_decimate = decimate;
        dopt.nthreads = 2;
        dopt.redetect_cell_px = redetect;
        dopt.debias_edges = debias;
        mdq::TagDetector det, det1;
        if (!det.init(board.family, dopt, &e)) return 1;
        mdq::DetectOptions d1 = dopt; // the solvePnP reference's own detection
        d1.quad_decimate = 1;
        d1.debias_edges = 0;
        d1.redetect_cell_px = 0;
        if (!det1.init(board.family, d1, &e)) return 1;
        std::printf("| distance m | tags (median) | raw t mm med | raw rot deg med | plain t mm "
                    "med / p90 | plain rot deg med / "
                    "p90 | refined t mm med / p90 | refined rot deg med / p90 | corner err px "
                    "plain / refined (RMS) | refined tags %% |\n");
        std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
        std::string vs;     // the solvePnP comparison table, printed after this one
        std::string passes; // the full-resolution searches table, after that
        for (double d : dists) {
            Stats pt, pr, rt, rr, ntag, cp, cr, wt, wr, st, sr, ct, cr2;
            double nref = 0, nall = 0;
            int n_img = 0, n_redetect = 0, n_missing = 0, n_gained = 0; // passes table
            std::uniform_real_distribution<double> Ut(0, 60 * M_PI / 180);
            for (int k = 0; k < n; k++) {
                double tilt = Ut(rng);
                Truth T = random_pose(board, K, d, tilt, rng);
                ro.seed = rng();
                cv::Mat img = mdq::render_camera_image(pat, K, T.q, T.t, ro);
                // mdq-detect's detection (kalibrgrid.h, MISSING TAGS included)
                std::vector<mdq::TagObs> obs = mdq::detect_board_tags(det, board, img, K);
                { // which full-resolution search ran (tagdetect.h REDETECT, MISSING TAGS)
                    bool full = true;
                    std::vector<mdq::TagObs> dec = det.detect(img, K, &full);
                    n_img++;
                    n_redetect += full && decimate > 1;
                    bool second = !full && mdq::missing_board_tags(det, board, dec, K) > 0;
                    n_missing += second;
                    n_gained += second && obs.size() > dec.size();
                }
                if (obs.empty()) continue;
                std::vector<mdq::TagObs> ref = obs;
                for (auto &o : ref) {
                    nall++;
                    if (det.refine(img, K, &o)) nref++;
                }
                // corner errors against the truth (distorted pixels)
                double se_p = 0, se_r = 0, worst = 0;
                int nc = 0, worst_id = -1;
                for (size_t i = 0; i < obs.size(); i++) {
                    double obj[4][3], px[4][2];
                    if (mdq_board_tag_corners(&board, obs[i].id, obj) != MDQ_BOARD_OK) continue;
                    mdq_board_project(&K, T.q, T.t, obj, 4, px, nullptr);
                    for (int j = 0; j < 4; j++) {
                        se_p += std::pow(obs[i].corners[j][0] - px[j][0], 2) +
                                std::pow(obs[i].corners[j][1] - px[j][1], 2);
                        se_r += std::pow(ref[i].corners[j][0] - px[j][0], 2) +
                                std::pow(ref[i].corners[j][1] - px[j][1], 2);
                        nc++;
                        double ej = std::hypot(obs[i].corners[j][0] - px[j][0],
                                               obs[i].corners[j][1] - px[j][1]);
                        if (ej > worst) {
                            worst = ej;
                            worst_id = obs[i].id;
                        }
                    }
                }
                if (nc) {
                    cp.v.push_back(std::sqrt(se_p / nc));
                    cr.v.push_back(std::sqrt(se_r / nc));
                }
                // raw: AprilTag's corners without the half-pixel convention fix
                std::vector<mdq::TagObs> raw = obs;
                for (auto &o : raw)
                    for (int j = 0; j < 4; j++) {
                        o.corners[j][0] += 0.5;
                        o.corners[j][1] += 0.5;
                    }
                mdq_board_pose P0, P1, P2;
                if (mdq::board_pose(board, K, raw, false, false, nullptr, &P0, nullptr, err,
                                    sizeof err) == MDQ_BOARD_OK) {
                    double a, b;
                    pose_error(T, P0, &a, &b);
                    wt.v.push_back(a);
                    wr.v.push_back(b);
                }
                double e_plain = NAN, e_ref = NAN, s_t = NAN, s_r = NAN;
                int n_full = 0; // tags of the solvePnP reference's own detection
                if (mdq::board_pose(board, K, obs, false, false, nullptr, &P1, nullptr, err,
                                    sizeof err) == MDQ_BOARD_OK) {
                    double a, b;
                    pose_error(T, P1, &a, &b);
                    pt.v.push_back(a);
                    pr.v.push_back(b);
                    e_plain = a;
                }
                if (mdq::board_pose(board, K, ref, true, true, nullptr, &P2, nullptr, err,
                                    sizeof err) == MDQ_BOARD_OK) {
                    double a, b;
                    pose_error(T, P2, &a, &b);
                    rt.v.push_back(a);
                    rr.v.push_back(b);
                    e_ref = a;
                }
                { // AprilTag corners at quad_decimate 1 + cv::solvePnP, the same images
                    std::vector<cv::Point3d> O;
                    std::vector<cv::Point2d> I;
                    for (const auto &o : det1.detect(img, K)) {
                        double c[4][3];
                        if (mdq_board_tag_corners(&board, o.id, c) != MDQ_BOARD_OK) continue;
                        n_full++;
                        for (int j = 0; j < 4; j++) {
                            O.emplace_back(c[j][0], c[j][1], c[j][2]);
                            I.emplace_back(o.corners[j][0], o.corners[j][1]);
                        }
                    }
                    cv::Mat Km(3, 3, CV_64F, K.K), Dm(1, K.ndist, CV_64F, K.dist), rv, tv;
                    if (O.size() >= 8 && !std::isnan(e_ref) &&
                        cv::solvePnP(O, I, Km, Dm, rv, tv, false, cv::SOLVEPNP_ITERATIVE)) {
                        mdq_board_pose S{};
                        cv::Matx33d R;
                        cv::Rodrigues(rv, R);
                        q_from_R(R, S.q);
                        for (int i = 0; i < 3; i++) S.t[i] = tv.at<double>(i);
                        double a, b, a2, b2;
                        pose_error(T, S, &a, &b);
                        pose_error(T, P2, &a2, &b2);
                        s_t = a;
                        s_r = b;
                        // both on the images where both gave a pose
                        st.v.push_back(a);
                        sr.v.push_back(b);
                        ct.v.push_back(a2);
                        cr2.v.push_back(b2);
                    }
                }
                ntag.v.push_back(static_cast<double>(obs.size()));
                if (verbose && worst > 3) {
                    char name[64];
                    std::snprintf(name, sizeof name, "/tmp/bench_bad_%.2f_%d.png", d, k);
                    cv::imwrite(name, img);
                    for (auto &o : obs) {
                        double obj[4][3], px[4][2];
                        if (mdq_board_tag_corners(&board, o.id, obj) != MDQ_BOARD_OK) continue;
                        mdq_board_project(&K, T.q, T.t, obj, 4, px, nullptr);
                        for (int j = 0; j < 4; j++)
                            if (std::hypot(o.corners[j][0] - px[j][0], o.corners[j][1] - px[j][1]) >
                                3)
                                std::fprintf(stderr,
                                             "  id %d corner %d det (%.1f %.1f) true (%.1f %.1f) "
                                             "ham %d margin %.0f\n",
                                             o.id, j, o.corners[j][0], o.corners[j][1], px[j][0],
                                             px[j][1], o.hamming, o.decision_margin);
                    }
                }
                if (verbose && !std::isnan(e_ref)) { // the refined corners' LM started at the truth
                    std::vector<cv::Point3d> O;
                    std::vector<cv::Point2d> I;
                    for (const auto &o : ref) {
                        double c[4][3];
                        if (mdq_board_tag_corners(&board, o.id, c) != MDQ_BOARD_OK) continue;
                        for (int j = 0; j < 4; j++) {
                            O.emplace_back(c[j][0], c[j][1], c[j][2]);
                            I.emplace_back(o.corners_ud[j][0], o.corners_ud[j][1]);
                        }
                    }
                    cv::Mat Km(3, 3, CV_64F, K.K), rv, tv;
                    cv::Rodrigues(R_from_q(T.q), rv);
                    tv = (cv::Mat_<double>(3, 1) << T.t[0], T.t[1], T.t[2]);
                    cv::solvePnPRefineLM(O, I, Km, cv::Mat(), rv, tv);
                    mdq_board_pose S{}; // the minimum reached from the truth
                    Truth L;
                    cv::Matx33d R;
                    cv::Rodrigues(rv, R);
                    q_from_R(R, S.q);
                    std::memcpy(L.q, S.q, sizeof L.q);
                    for (int i = 0; i < 3; i++) S.t[i] = L.t[i] = tv.at<double>(i);
                    double a, b, a2, b2;
                    pose_error(T, S, &a, &b);
                    pose_error(L, P2, &a2, &b2); // mdq's pose against that minimum
                    std::fprintf(stderr,
                                 "  LM from the truth: %.3f mm %.4f deg off the truth, %.4f mm "
                                 "%.5f deg from mdq's pose\n",
                                 a, b, a2, b2);
                }
                if (verbose && !std::isnan(e_ref) &&
                    ref.size() >= 4) { // experiment: tag centres only
                    std::vector<cv::Point3d> O;
                    std::vector<cv::Point2d> I;
                    for (const auto &o : ref) {
                        double c[4][3];
                        if (mdq_board_tag_corners(&board, o.id, c) != MDQ_BOARD_OK) continue;
                        O.emplace_back((c[0][0] + c[2][0]) / 2, (c[0][1] + c[2][1]) / 2, 0);
                        const double(*u)[2] = o.corners_ud;
                        // diagonal intersection
                        double x1 = u[0][0], y1 = u[0][1], x2 = u[2][0], y2 = u[2][1];
                        double x3 = u[1][0], y3 = u[1][1], x4 = u[3][0], y4 = u[3][1];
                        double den = (x1 - x2) * (y3 - y4) - (y1 - y2) * (x3 - x4);
                        double a = x1 * y2 - y1 * x2, b = x3 * y4 - y3 * x4;
                        I.emplace_back((a * (x3 - x4) - (x1 - x2) * b) / den,
                                       (a * (y3 - y4) - (y1 - y2) * b) / den);
                    }
                    cv::Mat Km(3, 3, CV_64F, K.K), rv, tv;
                    double qq[4] = {P2.q[0], P2.q[1], P2.q[2], P2.q[3]};
                    cv::Matx33d R0 = R_from_q(qq);
                    cv::Rodrigues(R0, rv);
                    tv = (cv::Mat_<double>(3, 1) << P2.t[0], P2.t[1], P2.t[2]);
                    cv::solvePnPRefineLM(O, I, Km, cv::Mat(), rv, tv);
                    mdq_board_pose S{};
                    cv::Matx33d R;
                    cv::Rodrigues(rv, R);
                    q_from_R(R, S.q);
                    for (int i = 0; i < 3; i++) S.t[i] = tv.at<double>(i);
                    double a, b;
                    pose_error(T, S, &a, &b);
                    std::fprintf(stderr, "centres: %.3f mm %.4f deg\n", a, b);
                }
                if (verbose)
                    std::fprintf(stderr,
                                 "d %.2f tilt %.1f tags %zu worst corner %.2f px (id %d)"
                                 " plain %.3f mm %.4f deg refined %.3f mm %.4f deg (%d tags)"
                                 " solvePnP %.3f mm %.4f deg (%d tags)\n",
                                 d, tilt * 180 / M_PI, obs.size(), worst, worst_id, e_plain,
                                 pr.v.empty() ? NAN : pr.v.back(), e_ref,
                                 rr.v.empty() ? NAN : rr.v.back(), std::isnan(e_ref) ? 0 : P2.ntags,
                                 s_t, s_r, n_full);
                if (verbose)
                    std::fprintf(stderr,
                                 "  truth q %.17g %.17g %.17g %.17g t %.17g %.17g %.17g "
                                 "render seed %llu\n",
                                 T.q[0], T.q[1], T.q[2], T.q[3], T.t[0], T.t[1], T.t[2],
                                 static_cast<unsigned long long>(ro.seed));
            }
            std::printf("| %.2f | %.0f | %.3f | %.4f | %.3f / %.3f | %.4f / %.4f | %.3f / %.3f | "
                        "%.4f / %.4f "
                        "| %.3f / %.3f | %.0f |\n",
                        d, ntag.median(), wt.median(), wr.median(), pt.median(), pt.p90(),
                        pr.median(), pr.p90(), rt.median(), rt.p90(), rr.median(), rr.p90(),
                        cp.rms(), cr.rms(), nall > 0 ? 100 * nref / nall : 0.0);
            std::fflush(stdout);
            char row[256];
            std::snprintf(row, sizeof row,
                          "| %.2f | %zu | %.3f / %.3f | %.4f / %.4f | %.3f / %.3f | %.4f / %.4f "
                          "| %.2f |\n",
                          d, sr.v.size(), st.median(), st.rms(), sr.median(), sr.rms(), ct.median(),
                          ct.rms(), cr2.median(), cr2.rms(), cr2.rms() / sr.rms());
            vs += row;
            std::snprintf(row, sizeof row, "| %.2f | %d | %d | %d | %d |\n", d, n_img, n_redetect,
                          n_missing, n_gained);
            passes += row;
        }
        std::printf(
            "\nAprilTag corners (quad_decimate 1) + cv::solvePnP vs mdq-detect "
            "(refined), the same images (those where both gave a pose): translation mm, rotation "
            "deg, median / RMS\n\n"
            "| distance m | images | solvePnP t mm | solvePnP rot deg | refined t mm | "
            "refined rot deg | rot RMS refined / solvePnP |\n|---|---|---|---|---|---|---|\n"
            "%s\n",
            vs.c_str());
        std::printf("Searches at quad_decimate 1 besides the decimated pass (tagdetect.h "
                    "REDETECT, kalibrgrid.h MISSING TAGS)\n\n| distance m | images | "
                    "REDETECT | MISSING TAGS | MISSING TAGS found more tags |\n"
                    "|---|---|---|---|---|\n%s\n",
                    passes.c_str());
    }

    if (timing) {
        std::printf("| quad_decimate | distance m | detect ms (median, 1 thread) | tags found "
                    "(median) | refine+pose ms (median) |\n|---|---|---|---|---|\n");
        for (float dec : {1.0f, 2.0f}) {
            mdq::DetectOptions dopt;
            dopt.quad_decimate = dec;
            dopt.nthreads = 1;
            mdq::TagDetector det;
            if (!det.init(board.family, dopt, &e)) return 1;
            std::mt19937_64 trng(seed + 1);
            for (double d : {0.5, 1.0, 2.0}) {
                Stats ms, tags, post;
                for (int k = 0; k < std::max(3, n / 2); k++) {
                    Truth T = random_pose(board, K, d, 30 * M_PI / 180, trng);
                    cv::Mat img = mdq::render_camera_image(pat, K, T.q, T.t, ro);
                    auto t0 = std::chrono::steady_clock::now();
                    std::vector<mdq::TagObs> obs = mdq::detect_board_tags(det, board, img, K);
                    auto t1 = std::chrono::steady_clock::now();
                    for (auto &o : obs) det.refine(img, K, &o);
                    mdq_board_pose P;
                    mdq::board_pose(board, K, obs, true, true, nullptr, &P, nullptr, err,
                                    sizeof err);
                    auto t2 = std::chrono::steady_clock::now();
                    ms.v.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
                    post.v.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
                    tags.v.push_back(static_cast<double>(obs.size()));
                }
                std::printf("| %.0f | %.1f | %.1f | %.0f | %.1f |\n", dec, d, ms.median(),
                            tags.median(), post.median());
                std::fflush(stdout);
            }
        }
    }
    return 0;
}
