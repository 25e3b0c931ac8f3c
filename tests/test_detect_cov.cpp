// test_detect_cov - the board pose covariance (board.h POSE COVARIANCE) is calibrated on
// rendered images: over a 6x6 tag36h11 board (examples/board_6x6.yaml) through
// examples/camera_1280x720.yaml at 0.3-2 m, tilts 0-60 deg, with the renderer's blur 0.7 px
// and noise 1.5 grey levels, the mdq-detect pipeline's pose (tagdetect.h: detect, refine,
// board_pose) error divided by its predicted sigma has an RMS in [0.7, 1.4] on each of the
// six axes (rotation x y z, translation x y z, camera frame, the covariance's own
// perturbation R_true = Exp(e) R_hat, e = -Log(R_hat R_true^T)), on each of three seeds
// (42 poses each), and, pooled over the seeds, in [0.6, 1.5] for the near poses
// (0.3-0.75 m), the far ones (1.25-2 m) and the steep ones (tilt 40-60 deg): the ratios are
// flat in distance and tilt (before the edge-bias term the near poses were 0.4-0.7 and the
// far ones up to 2.1, docs/vision.md "Pose covariance").
// Also: cov is symmetric positive definite, has_cov is set, a pose from exact corners
// (no noise) gets the documented sigma floor, an edge bias makes the covariance larger, and
// move_edges_inward (tagdetect.h DEBIAS) moves a square's edges by what it is given.
//
// usage: test_detect_cov [--n N poses per distance (default 6)] [--seeds S1,S2,..]
//                        [--floor PX] [--verbose]
//        (--floor: the edge-bias path's sigma floor to test, default the header's)
// Prints the RMS values and "N passed, N failed"; exit 0 when all pass.
#include "board.h"
#include "kalibrgrid.h"
#include "tagdetect.h"
#include "tagrender.h"

#include <apriltag/apriltag.h>
#include <opencv2/calib3d.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "check.h"

namespace {

struct Truth {
    double q[4], t[3];
};

// Board centre at depth d on a random ray in the central part of the view, tilted by
// `tilt` about a random in-plane axis, rolled by up to 30 deg (as bench_detect).
Truth random_pose(const mdq_board &b, const mdq_intrinsics &K, double d, double tilt,
                  std::mt19937_64 &rng)
{
    std::uniform_real_distribution<double> U(-1, 1);
    double az = M_PI * U(rng), roll = M_PI / 6 * U(rng);
    cv::Matx33d Rt, Rr;
    cv::Rodrigues(cv::Vec3d(std::cos(az), std::sin(az), 0) * tilt, Rt);
    cv::Rodrigues(cv::Vec3d(0, 0, roll), Rr);
    cv::Matx33d R = Rt * Rr;
    double p = b.tag_size * (1 + b.tag_spacing);
    cv::Vec3d cb((b.cols - 1) * p / 2 + b.tag_size / 2, (b.rows - 1) * p / 2 + b.tag_size / 2, 0);
    double u = K.K[2] + 0.15 * K.width * U(rng), v = K.K[5] + 0.15 * K.height * U(rng);
    cv::Vec3d C((u - K.K[2]) / K.K[0] * d, (v - K.K[5]) / K.K[4] * d, d);
    cv::Vec3d t = C - R * cb;
    cv::Vec3d r;
    cv::Rodrigues(R, r);
    double a = cv::norm(r);
    Truth T;
    T.q[0] = std::cos(a / 2);
    for (int i = 0; i < 3; i++) T.q[i + 1] = a > 0 ? r[i] / a * std::sin(a / 2) : 0;
    for (int i = 0; i < 3; i++) T.t[i] = t[i];
    return T;
}

bool spd(const double c[6][6])
{
    cv::Mat M(6, 6, CV_64F);
    for (int i = 0; i < 6; i++)
        for (int j = 0; j < 6; j++) {
            if (std::fabs(c[i][j] - c[j][i]) > 1e-12 * (std::fabs(c[i][j]) + 1e-300)) return false;
            M.at<double>(i, j) = c[i][j];
        }
    cv::Mat ev;
    cv::eigen(M, ev);
    return ev.at<double>(5) > 0;
}

struct Group {   // sums of (error / sigma)^2 per axis
    const char *name;
    double s[6] = {0, 0, 0, 0, 0, 0};
    int m = 0;
    void add(const double z[6])
    {
        for (int i = 0; i < 6; i++) s[i] += z[i] * z[i];
        m++;
    }
    double rms(int i) const { return m ? std::sqrt(s[i] / m) : NAN; }
};

const char *const kAxis[6] = {"rot x", "rot y", "rot z", "t x", "t y", "t z"};

void check_group(const Group &g, double lo, double hi)
{
    std::printf("  %-26s %3d poses:", g.name, g.m);
    for (int i = 0; i < 6; i++) std::printf(" %s %.3f", kAxis[i], g.rms(i));
    std::printf("\n");
    for (int i = 0; i < 6; i++)
        CHECK(g.rms(i) >= lo && g.rms(i) <= hi, "%s, %s: RMS(err/sigma) %.3f outside [%.2f, %.2f]",
              g.name, kAxis[i], g.rms(i), lo, hi);
}

}  // namespace

int main(int argc, char **argv)
{
    int n = 6;
    std::vector<unsigned> seeds = {14, 3, 5};
    bool verbose = false;
    double floor_px = MDQ_BOARD_COV_EDGE_SIGMA_FLOOR_PX;
    for (int i = 1; i < argc; i++) {
        std::string a = argv[i];
        if (a == "--n" && i + 1 < argc) n = std::atoi(argv[++i]);
        else if (a == "--seeds" && i + 1 < argc) {
            seeds.clear();
            for (const char *c = argv[++i]; *c;) {
                char *end;
                unsigned long v = std::strtoul(c, &end, 10);
                if (end == c) break;
                seeds.push_back(static_cast<unsigned>(v));
                c = *end == ',' ? end + 1 : end;
            }
        }
        else if (a == "--verbose") verbose = true;
        else if (a == "--floor" && i + 1 < argc) floor_px = std::atof(argv[++i]);
        else {
            std::fprintf(stderr, "usage: test_detect_cov [--n N] [--seeds S1,S2,..] [--floor PX] "
                                 "[--verbose]\n");
            return 2;
        }
    }
    if (seeds.empty() || n < 1) {
        std::fprintf(stderr, "test_detect_cov: no seeds or --n < 1\n");
        return 2;
    }
    char err[256];
    mdq_board board;
    mdq_intrinsics K;
    if (mdq_board_load(MDQ_SOURCE_DIR "/examples/board_6x6.yaml", &board, err, sizeof err) !=
            MDQ_BOARD_OK ||
        mdq_board_intrinsics_load(MDQ_SOURCE_DIR "/examples/camera_1280x720.yaml", &K, err,
                                  sizeof err) != MDQ_BOARD_OK) {
        std::printf("FAIL: %s\n", err);
        return 1;
    }
    mdq::BoardPattern pat;
    std::string e;
    if (!pat.init(board, &e)) {
        std::printf("FAIL: %s\n", e.c_str());
        return 1;
    }
    mdq::DetectOptions dopt;
    mdq::TagDetector det;
    if (!det.init(board.family, dopt, &e)) {
        std::printf("FAIL: %s\n", e.c_str());
        return 1;
    }

    // 1. Exact corners (projected truth): sigma is the floor, cov SPD, the upper-triangle
    //    packing is row by row.
    {
        std::mt19937_64 rng(seeds[0]);
        Truth T = random_pose(board, K, 0.6, 0.5, rng);
        std::vector<mdq_board_tag_obs> obs;
        for (int id = 0; id < mdq_board_ntags(&board); id++) {
            double c[4][3];
            mdq_board_tag_obs o;
            o.id = id;
            mdq_board_tag_corners(&board, id, c);
            mdq_board_project(&K, T.q, T.t, c, 4, o.corners, nullptr);
            obs.push_back(o);
        }
        mdq_board_pose P;
        mdq_board_status st = mdq_board_estimate_pose(&board, &K, obs.data(),
                                                      static_cast<int>(obs.size()), nullptr, &P,
                                                      err, sizeof err);
        CHECK(st == MDQ_BOARD_OK, "%s", err);
        CHECK(P.has_cov == 1 && spd(P.cov), "exact corners: has_cov %d", P.has_cov);
        CHECK(std::fabs(P.sigma_px - MDQ_BOARD_COV_SIGMA_FLOOR_PX) < 1e-12,
              "exact corners: sigma %.4g px, the floor is %.4g", P.sigma_px,
              MDQ_BOARD_COV_SIGMA_FLOOR_PX);
        double up[MDQ_BOARD_COV_UPPER];
        mdq_board_cov_upper(P.cov, up);
        CHECK(up[0] == P.cov[0][0] && up[5] == P.cov[0][5] && up[6] == P.cov[1][1] &&
              up[11] == P.cov[2][2] && up[20] == P.cov[5][5], "upper-triangle order");
        // translation sigma along the optical axis exceeds the lateral ones at 0.6 m
        CHECK(P.cov[5][5] > P.cov[3][3] && P.cov[5][5] > P.cov[4][4],
              "depth sigma %.3g mm not above lateral %.3g / %.3g", std::sqrt(P.cov[5][5]),
              std::sqrt(P.cov[3][3]), std::sqrt(P.cov[4][4]));
        // a floor of 0 gives the fit's own (tiny) sigma
        mdq_board_pose_options o0;
        mdq_board_pose_options_default(&o0);
        o0.cov_sigma_floor_px = 0;
        mdq_board_pose P0;
        mdq_board_estimate_pose(&board, &K, obs.data(), static_cast<int>(obs.size()), &o0, &P0,
                                err, sizeof err);
        CHECK(P0.has_cov == 0 || P0.sigma_px < 1e-3, "floor 0: sigma %.3g px", P0.sigma_px);
        // EDGE BIAS: every edge 0.1 px outward instead of the radial default: sigma is the
        // edge path's floor; every edge 0 px: the covariance is the noise term alone,
        // smaller than with the bias on every diagonal entry, and the depth grows most.
        std::vector<double> b1(4 * obs.size(), 0.1), b0(4 * obs.size(), 0.0);
        mdq_board_pose_options ob;
        mdq_board_pose_options_default(&ob);
        ob.cov_edge_bias_px = reinterpret_cast<const double (*)[4]>(b1.data());
        mdq_board_pose Pb, Pz;
        mdq_board_estimate_pose(&board, &K, obs.data(), static_cast<int>(obs.size()), &ob, &Pb,
                                err, sizeof err);
        ob.cov_edge_bias_px = reinterpret_cast<const double (*)[4]>(b0.data());
        mdq_board_estimate_pose(&board, &K, obs.data(), static_cast<int>(obs.size()), &ob, &Pz,
                                err, sizeof err);
        CHECK(Pb.has_cov && Pz.has_cov && spd(Pb.cov) && spd(Pz.cov), "edge bias: no cov");
        CHECK(std::fabs(Pb.sigma_px - MDQ_BOARD_COV_EDGE_SIGMA_FLOOR_PX) < 1e-12,
              "edge bias: sigma %.4g px, the edge floor is %.4g", Pb.sigma_px,
              MDQ_BOARD_COV_EDGE_SIGMA_FLOOR_PX);
        bool larger = true;
        for (int i = 0; i < 6; i++) larger = larger && Pb.cov[i][i] > Pz.cov[i][i];
        CHECK(larger, "edge bias 0.1 px: cov not larger than without");
        CHECK(Pb.cov[5][5] - Pz.cov[5][5] > Pb.cov[3][3] - Pz.cov[3][3] &&
              Pb.cov[5][5] - Pz.cov[5][5] > Pb.cov[4][4] - Pz.cov[4][4],
              "edge bias: depth variance grows %.3g mm^2, lateral %.3g / %.3g",
              Pb.cov[5][5] - Pz.cov[5][5], Pb.cov[3][3] - Pz.cov[3][3],
              Pb.cov[4][4] - Pz.cov[4][4]);
        // the bias table: largest on the smallest cells, falling to 0, AprilTag's above ours
        CHECK(mdq::edge_bias_px(1.0, true) == mdq_board_edge_bias_refined_px[0] &&
              mdq::edge_bias_px(2.0, true) > mdq::edge_bias_px(3.0, true) &&
              mdq::edge_bias_px(3.0, true) > mdq::edge_bias_px(4.0, true) &&
              mdq::edge_bias_px(10.0, true) == 0 && mdq::edge_bias_px(3.0, false) >
              mdq::edge_bias_px(3.0, true), "edge_bias_px table");
        // board.h's width_at_border (mdqd's, without libapriltag) is libapriltag's for every
        // family and border tagrender.h can make, 0 for the others; TagDetector::init agrees
        {
            std::string names = mdq::family_names();
            int nfam = 0, bad = 0;
            for (size_t a = 0; a < names.size();) {
                size_t z = names.find(", ", a);
                std::string f = names.substr(a, z == std::string::npos ? z : z - a);
                a = z == std::string::npos ? names.size() : z + 2;
                nfam++;
                for (int bb = 0; bb <= 3; bb++) {
                    apriltag_family *fam = mdq::family_create(f, bb);
                    int lib = fam ? static_cast<int>(fam->width_at_border) : 0;
                    int ours = mdq_board_family_width_at_border(f.c_str(), bb);
                    if (lib != ours) {
                        bad++;
                        std::printf("%s border %d: libapriltag width_at_border %d, board.h %d\n",
                                    f.c_str(), bb, lib, ours);
                    }
                    if (fam) {
                        mdq::family_destroy(f, fam);
                        mdq::DetectOptions dopt;
                        dopt.black_border = bb;
                        mdq::TagDetector det;
                        std::string e;
                        if (!det.init(f, dopt, &e) || det.width_at_border() != lib) {
                            bad++;
                            std::printf("%s border %d: TagDetector::init: %s\n", f.c_str(), bb,
                                        e.c_str());
                        }
                    }
                }
            }
            CHECK(nfam == 8 && bad == 0 && mdq_board_family_width_at_border("tag99x1", 0) == 0 &&
                      mdq_board_family_width_at_border(nullptr, 0) == 0,
                  "width_at_border: %d families, %d disagree", nfam, bad);
        }
        // DEBIAS: a 10 px square (pinhole K) with every edge moved 0.1 px inward shrinks
        // by 0.1 px on every side; only the bottom edge (corner 0 -> 1) moved: only y moves.
        mdq_intrinsics Kp = K;
        Kp.ndist = 0;
        mdq::TagObs sq;
        const double c0[4][2] = {{100, 110}, {110, 110}, {110, 100}, {100, 100}};
        std::memcpy(sq.corners_ud, c0, sizeof c0);
        const double b4[4] = {0.1, 0.1, 0.1, 0.1}, bb[4] = {0.1, 0, 0, 0};
        mdq::TagObs s4 = sq, s1 = sq;
        bool ok = mdq::move_edges_inward(Kp, b4, &s4) && mdq::move_edges_inward(Kp, bb, &s1);
        double e4 = 0, e1 = 0;
        for (int j = 0; j < 4; j++) {
            double cx = c0[j][0] < 105 ? 0.1 : -0.1, cy = c0[j][1] < 105 ? 0.1 : -0.1;
            e4 = std::max(e4, std::hypot(s4.corners_ud[j][0] - c0[j][0] - cx,
                                         s4.corners_ud[j][1] - c0[j][1] - cy));
            e4 = std::max(e4, std::hypot(s4.corners[j][0] - s4.corners_ud[j][0],
                                         s4.corners[j][1] - s4.corners_ud[j][1]));
            double dy1 = c0[j][1] > 105 ? -0.1 : 0.0;
            e1 = std::max(e1, std::hypot(s1.corners_ud[j][0] - c0[j][0],
                                         s1.corners_ud[j][1] - c0[j][1] - dy1));
        }
        CHECK(ok && e4 < 1e-9 && e1 < 1e-9, "move_edges_inward: off by %.3g / %.3g px", e4, e1);
    }

    // 2. Calibration over rendered images, per seed, then pooled by distance and tilt.
    const double dists[] = {0.3, 0.5, 0.75, 1.0, 1.25, 1.5, 2.0};
    const int ndist = sizeof dists / sizeof dists[0];
    mdq::CameraRenderOptions ro;
    Group near{"near (0.3-0.75 m)"}, far{"far (1.25-2 m)"}, steep{"steep (tilt 40-60 deg)"};
    for (unsigned seed : seeds) {
        std::mt19937_64 rng(seed);
        std::uniform_real_distribution<double> Ut(0, 60 * M_PI / 180);
        double se[6] = {0};
        char name[32];
        std::snprintf(name, sizeof name, "seed %u", seed);
        Group all{name};
        int nocov = 0;
        for (double d : dists) {
            for (int k = 0; k < n; k++) {
                double tilt = Ut(rng);
                Truth T = random_pose(board, K, d, tilt, rng);
                ro.seed = rng();
                ro.roi = mdq::paper_roi(pat, K, T.q, T.t);
                cv::Mat img = mdq::render_camera_image(pat, K, T.q, T.t, ro);
                // mdq-detect's detection (kalibrgrid.h, MISSING TAGS included)
                std::vector<mdq::TagObs> obs = mdq::detect_board_tags(det, board, img, K);
                for (auto &o : obs) det.refine(img, K, &o);
                mdq_board_pose P;
                mdq_board_pose_options po;
                mdq_board_pose_options_default(&po);
                po.cov_edge_sigma_floor_px = floor_px;
                if (mdq::board_pose(board, K, obs, true, true, &po, &P, nullptr, err,
                                    sizeof err) != MDQ_BOARD_OK)
                    continue;
                if (!P.has_cov || !spd(P.cov)) {
                    nocov++;
                    continue;
                }
                double ev[6], z[6];
                mdq::pose_error6(T.q, T.t, P.q, P.t, ev);
                for (int i = 0; i < 6; i++) {
                    z[i] = ev[i] / std::sqrt(P.cov[i][i]);
                    se[i] += ev[i] * ev[i];
                }
                all.add(z);
                if (d <= 0.75) near.add(z);
                if (d >= 1.25) far.add(z);
                if (tilt >= 40 * M_PI / 180) steep.add(z);
                if (verbose) {
                    std::printf("d %.2f tilt %4.1f tags %2d sigma %.3f px z", d,
                                tilt * 180 / M_PI, P.ntags, P.sigma_px);
                    for (int i = 0; i < 6; i++) std::printf(" %6.2f", z[i]);
                    std::printf("  sd rot deg %.4f %.4f %.4f t mm %.3f %.3f %.3f\n",
                                std::sqrt(P.cov[0][0]) * 180 / M_PI,
                                std::sqrt(P.cov[1][1]) * 180 / M_PI,
                                std::sqrt(P.cov[2][2]) * 180 / M_PI, std::sqrt(P.cov[3][3]),
                                std::sqrt(P.cov[4][4]), std::sqrt(P.cov[5][5]));
                }
            }
        }
        CHECK(nocov == 0, "seed %u: %d poses without a covariance", seed, nocov);
        CHECK(all.m >= static_cast<int>(0.8 * n * ndist), "seed %u: only %d poses of %d images",
              seed, all.m, n * ndist);
        std::printf("seed %u: %d poses at 0.3-2 m, tilt 0-60 deg, RMS error", seed, all.m);
        for (int i = 0; i < 6; i++)
            std::printf(" %s %.4g %s", kAxis[i],
                        all.m ? std::sqrt(se[i] / all.m) * (i < 3 ? 180 / M_PI : 1) : NAN,
                        i < 3 ? "deg" : "mm");
        std::printf("\nRMS(error / predicted sigma) per axis:\n");
        check_group(all, 0.7, 1.4);
    }
    std::printf("pooled over the seeds:\n");
    check_group(near, 0.6, 1.5);
    check_group(far, 0.6, 1.5);
    check_group(steep, 0.6, 1.5);
    std::printf("%d passed, %d failed\n", g_pass, g_fail);
    return g_fail ? 1 : 0;
}
