// test_grids - checkerboard and ChArUco boards (board.h POINT GRIDS, grids.h) as mdq-detect
// reads them: the board YAML (Kalibr's checkerboard file as Kalibr ships it, ranges refused
// with units, a 180-degree symmetric checkerboard refused naming the fix), the pattern
// against OpenCV's own (cv::aruco::CharucoBoard geometry and draw()), and on images rendered
// through examples/camera_1280x720.yaml (blur 0.7 px, noise 1.5 grey levels) at 0.35-1.2 m
// (circle grid 0.45-1.05 m), tilts 0-50 deg and any roll (the board turned upside down
// included), for examples/board_{checkerboard,charuco,circlegrid}.yaml:
//   - every point's id is the board's (each detected point within 1 px of the true
//     projection of its id's board point);
//   - the pose error against truth, RMS over the images, is no worse than OpenCV's own
//     pipeline on the same images (checkerboard: findChessboardCornersSB + cornerSubPix
//     (11 x 11 window, OpenCV's tutorial's) + solvePnP, given the right one of its two
//     orders; charuco: detectMarkers +
//     interpolateCornersCharuco + estimatePoseCharucoBoard; circle grid: findCirclesGrid +
//     solvePnP, the better of two orders) in rotation and in translation
//     (to within 3 % + 0.002 deg / 0.02 mm);
//   - the covariance (board.h POINT COVARIANCE): RMS(err/sigma) pooled over the six axes in
//     [0.7, 1.4], each axis in [0.5, 1.7];
//   - a checkerboard cut by the image border is refused with a reason; a ChArUco board cut
//     by it still gives a pose (>= 6 corners) close to the truth, and slid further out is
//     refused with the one-line reason naming the 6 corners a pose needs;
//   - a ChArUco board tilted 46-58 deg at 0.86-1.26 m (four views): every corner within 1 px
//     of its true projection, the pose within 3 sigma and 1.5 x OpenCV's error;
//   - a symmetric circle grid (7 x 5, 30 mm, roll within 45 deg) as the others; rolled 80
//     deg refused (orientation unknown), 150 deg read the documented way up; likewise a
//     12 x 10 squares checkerboard of 20.2 mm with orientation: upright (refused without).
//
// usage: test_grids [--n N images per board (default 20)] [--seed S] [--verbose]
// Prints the numbers (docs/vision.md "Point grids") and "N passed, N failed".
//        test_grids --bench OUT.md [--per-bin N (default 40)] [--seed S] [--verbose]
//                   [--only 0|1|2 (checkerboard, charuco, circle grid)]
// (`make bench`): no checks; per board type and distance bin 0.3-1.5 m, tilt 0-60 deg, mdq
// against OpenCV and RMS(err/sigma), a markdown section and a goal line per type and bin.
#include "board.h"
#include "grids.h"
#include "kalibrgrid.h"
#include "tagdetect.h"
#include "tagrender.h"

#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <unistd.h>
#include <random>
#include <string>
#include <vector>

#include "check.h"

namespace {

struct Truth {
    double q[4], t[3];
};

void r_to_q(const cv::Matx33d &R, double q[4])
{
    cv::Vec3d r;
    cv::Rodrigues(R, r);
    double a = cv::norm(r);
    q[0] = std::cos(a / 2);
    for (int i = 0; i < 3; i++) q[i + 1] = a > 0 ? r[i] / a * std::sin(a / 2) : 0;
}

// Board centre at depth d near the optical axis, tilted by `tilt` about a random in-plane
// axis, rolled by `roll` about the board normal.
Truth make_pose(const mdq::BoardPattern &pat, const mdq_intrinsics &K, double d, double tilt,
                double roll, std::mt19937_64 &rng)
{
    std::uniform_real_distribution<double> U(-1, 1);
    double az = M_PI * U(rng);
    cv::Matx33d Rt, Rr;
    cv::Rodrigues(cv::Vec3d(std::cos(az), std::sin(az), 0) * tilt, Rt);
    cv::Rodrigues(cv::Vec3d(0, 0, roll), Rr);
    cv::Matx33d R = Rt * Rr;
    cv::Vec3d cb((pat.extent_min[0] + pat.extent_max[0]) / 2,
                 (pat.extent_min[1] + pat.extent_max[1]) / 2, 0);
    double u = K.K[2] + 0.08 * K.width * U(rng), v = K.K[5] + 0.08 * K.height * U(rng);
    cv::Vec3d C((u - K.K[2]) / K.K[0] * d, (v - K.K[5]) / K.K[4] * d, d);
    cv::Vec3d t = C - R * cb;
    Truth T;
    r_to_q(R, T.q);
    for (int i = 0; i < 3; i++) T.t[i] = t[i];
    return T;
}

double rot_err_deg(const double qa[4], const double qb[4])
{
    double d = std::fabs(qa[0] * qb[0] + qa[1] * qb[1] + qa[2] * qb[2] + qa[3] * qb[3]);
    return 2 * std::acos(std::min(1.0, d)) * 180 / M_PI;
}

double trans_err_mm(const double ta[3], const double tb[3])
{
    return 1000 * std::sqrt(std::pow(ta[0] - tb[0], 2) + std::pow(ta[1] - tb[1], 2) +
                            std::pow(ta[2] - tb[2], 2));
}

void rt_to_qt(const cv::Mat &rvec, const cv::Mat &tvec, double q[4], double t[3])
{
    cv::Matx33d R;
    cv::Rodrigues(rvec, R);
    r_to_q(R, q);
    for (int i = 0; i < 3; i++) t[i] = tvec.at<double>(i);
}

cv::Mat Kmat(const mdq_intrinsics &K)
{
    return (cv::Mat_<double>(3, 3) << K.K[0], K.K[1], K.K[2], K.K[3], K.K[4], K.K[5], K.K[6],
            K.K[7], K.K[8]);
}

cv::Mat Dmat(const mdq_intrinsics &K)
{
    cv::Mat D(1, K.ndist, CV_64F);
    for (int i = 0; i < K.ndist; i++) D.at<double>(i) = K.dist[i];
    return D;
}

// OpenCV's checkerboard pipeline; of its corner order and the order turned 180 degrees, the
// pose nearer the truth (the benefit of the doubt: OpenCV cannot tell them apart itself).
bool opencv_checkerboard(const mdq_board &b, const mdq_intrinsics &K, const cv::Mat &img,
                         const Truth &T, double q[4], double t[3])
{
    std::vector<cv::Point2f> c;
    // (findChessboardCornersSB: the classic findChessboardCorners gave the same poses after
    // cornerSubPix, 10x slower)
    if (!cv::findChessboardCornersSB(img, cv::Size(b.cols, b.rows), c, cv::CALIB_CB_NORMALIZE_IMAGE))
        return false;
    cv::cornerSubPix(img, c, cv::Size(5, 5), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 40, 0.001));
    std::vector<cv::Point3d> obj;
    for (int r = 0; r < b.rows; r++)
        for (int col = 0; col < b.cols; col++)
            obj.emplace_back(col * b.col_spacing_m, r * b.row_spacing_m, 0);
    double best = HUGE_VAL;
    for (int turn = 0; turn < 2; turn++) {
        std::vector<cv::Point2f> cc = c;
        if (turn) std::reverse(cc.begin(), cc.end());
        cv::Mat rvec, tvec;
        cv::solvePnP(obj, cc, Kmat(K), Dmat(K), rvec, tvec);
        double qq[4], tt[3];
        rt_to_qt(rvec, tvec, qq, tt);
        double e = rot_err_deg(qq, T.q);
        if (e < best) {
            best = e;
            std::copy(qq, qq + 4, q);
            std::copy(tt, tt + 3, t);
        }
    }
    return true;
}

// OpenCV's circle grid pipeline: findCirclesGrid + solvePnP; of its order and the order
// turned 180 degrees the pose nearer the truth.
bool opencv_circlegrid(const mdq_board &b, const mdq_intrinsics &K, const cv::Mat &img,
                       const Truth &T, double q[4], double t[3])
{
    std::vector<cv::Point2f> c;
    if (!cv::findCirclesGrid(img, cv::Size(b.cols, b.rows), c,
                             b.asymmetric_grid ? cv::CALIB_CB_ASYMMETRIC_GRID
                                               : cv::CALIB_CB_SYMMETRIC_GRID))
        return false;
    std::vector<cv::Point3d> obj;
    for (int r = 0; r < b.rows; r++)
        for (int col = 0; col < b.cols; col++)
            obj.emplace_back((b.asymmetric_grid ? 2 * col + r % 2 : col) * b.col_spacing_m,
                             r * b.row_spacing_m, 0);
    double best = HUGE_VAL;
    for (int turn = 0; turn < 2; turn++) {
        std::vector<cv::Point2f> cc = c;
        if (turn) std::reverse(cc.begin(), cc.end());
        cv::Mat rvec, tvec;
        cv::solvePnP(obj, cc, Kmat(K), Dmat(K), rvec, tvec);
        double qq[4], tt[3];
        rt_to_qt(rvec, tvec, qq, tt);
        double e = rot_err_deg(qq, T.q);
        if (e < best) {
            best = e;
            std::copy(qq, qq + 4, q);
            std::copy(tt, tt + 3, t);
        }
    }
    return true;
}

cv::Ptr<cv::aruco::CharucoBoard> cv_charuco(const mdq_board &b)
{
    auto board = cv::aruco::CharucoBoard::create(
        b.squares_x, b.squares_y, static_cast<float>(b.col_spacing_m),
        static_cast<float>(b.marker_size_m),
        cv::aruco::getPredefinedDictionary(mdq_board_dictionary(b.dictionary, nullptr, nullptr)));
    for (size_t i = 0; i < board->ids.size(); i++)
        board->ids[i] = b.marker_first_id + static_cast<int>(i);
    return board;
}

bool opencv_charuco(const mdq_board &b, const mdq_intrinsics &K, const cv::Mat &img, double q[4],
                    double t[3])
{
    auto board = cv_charuco(b);
    std::vector<std::vector<cv::Point2f>> mc;
    std::vector<int> ids;
    cv::aruco::detectMarkers(img, board->dictionary, mc, ids);
    if (ids.empty()) return false;
    std::vector<cv::Point2f> cc;
    std::vector<int> cid;
    cv::aruco::interpolateCornersCharuco(mc, ids, img, board, cc, cid, Kmat(K), Dmat(K));
    if (cid.size() < 6) return false;
    cv::Mat rvec, tvec;
    if (!cv::aruco::estimatePoseCharucoBoard(cc, cid, board, Kmat(K), Dmat(K), rvec, tvec))
        return false;
    rt_to_qt(rvec, tvec, q, t);
    return true;
}

std::string write_file(const std::string &name, const std::string &text)
{
    std::string p = "/tmp/test_grids_" + std::to_string(getpid()) + "_" + name;
    std::ofstream(p) << text;
    return p;
}

mdq_board_status load_text(const std::string &text, mdq_board *b, std::string *why)
{
    std::string p = write_file("board.yaml", text);
    char err[400] = "";
    mdq_board_status st = mdq_board_load(p.c_str(), b, err, sizeof err);
    std::remove(p.c_str());
    *why = err;
    return st;
}

void test_yaml()
{
    mdq_board b;
    std::string why;
    // Kalibr's own checkerboard.yaml, as its wiki gives it.
    CHECK(load_text("target_type: 'checkerboard' #gridtype\n"
                    "targetCols: 6               #number of internal chessboard corners\n"
                    "targetRows: 7               #number of internal chessboard corners\n"
                    "rowSpacingMeters: 0.06      #size of one chessboard square [m]\n"
                    "colSpacingMeters: 0.06      #size of one chessboard square [m]\n",
                    &b, &why) == MDQ_BOARD_OK &&
              b.target_type == MDQ_BOARD_CHECKERBOARD && b.cols == 6 && b.rows == 7 &&
              mdq_board_ntags(&b) == 42 && mdq_board_corners_per_id(&b) == 1,
          "Kalibr's checkerboard.yaml: %s", why.c_str());
    double c[4][3];
    CHECK(mdq_board_tag_corners(&b, 13, c) == MDQ_BOARD_OK && std::fabs(c[3][0] - 0.06) < 1e-12 &&
              std::fabs(c[3][1] - 0.12) < 1e-12 && c[0][0] == c[3][0],
          "checkerboard point 13 = (col 1, row 2) at (0.06, 0.12) m, four times");
    CHECK(mdq_board_tag_corners(&b, 42, c) == MDQ_BOARD_E_ARG, "point 42 is not on a 6x7 board");
    struct Bad {
        const char *text, *says;
    } bad[] = {
        {"target_type: checkerboard\ntargetCols: 7\ntargetRows: 7\nrowSpacingMeters: 0.03\n"
         "colSpacingMeters: 0.03\n", "even x odd"},
        {"target_type: checkerboard\ntargetCols: 8\ntargetRows: 6\nrowSpacingMeters: 0.03\n"
         "colSpacingMeters: 0.03\n", "turned 180 degrees"},
        {"target_type: checkerboard\ntargetCols: 7\ntargetRows: 6\nrowSpacingMeters: 3\n"
         "colSpacingMeters: 0.03\n", "in metres"},
        {"target_type: checkerboard\ntargetCols: 7\ntargetRows: 6\nrowSpacingMeters: 0.03\n"
         "colSpacingMeters: 0.0005\n", "in metres"},
        {"target_type: checkerboard\ntargetCols: 7\ntargetRows: 6\nrowSpacingMeters: 0.03\n",
         "colSpacingMeters missing"},
        {"target_type: checkerboard\ntargetCols: 1\ntargetRows: 6\nrowSpacingMeters: 0.03\n"
         "colSpacingMeters: 0.03\n", "targetCols"},
        {"target_type: checkerboard\ntargetCols: 7\ntargetRows: 6\nrowSpacingMeters: 0.03\n"
         "colSpacingMeters: 0.03\ntargetRow: 6\n", "did you mean"},
        {"target_type: charuco\nsquaresX: 5\nsquaresY: 7\nsquareSize: 0.035\nmarkerSize: 0.04\n"
         "dictionary: DICT_5X5_100\n", "markerSize"},
        {"target_type: charuco\nsquaresX: 5\nsquaresY: 7\nsquareSize: 0.035\nmarkerSize: 0.026\n"
         "dictionary: DICT_5X5_10\n", "dictionary"},
        {"target_type: charuco\nsquaresX: 12\nsquaresY: 12\nsquareSize: 0.035\nmarkerSize: 0.026\n"
         "dictionary: DICT_4X4_50\n", "do not fit"},
        {"target_type: charuco\nsquaresX: 5\nsquaresY: 7\nsquareSize: 3.5\nmarkerSize: 2.6\n"
         "dictionary: DICT_5X5_100\n", "in metres"},
        {"target_type: circlegird\ntagCols: 6\n", "target_type must be"},
        {"target_type: 'circlegrid'\ntargetCols: 6\ntargetRows: 6\nspacingMeters: 0.02\n"
         "asymmetricGrid: False\n", "turned 90"},
        {"target_type: circlegrid\ntargetCols: 4\ntargetRows: 10\nspacingMeters: 0.02\n"
         "asymmetricGrid: true\n", "odd targetRows"},
        {"target_type: circlegrid\ntargetCols: 4\ntargetRows: 11\nspacingMeters: 20\n"
         "asymmetricGrid: true\n", "spacingMeters"},
    };
    for (const Bad &x : bad) {
        mdq_board_status st = load_text(x.text, &b, &why);
        CHECK(st == MDQ_BOARD_E_PARSE && why.find(x.says) != std::string::npos,
              "refused, saying '%s': %s", x.says, why.c_str());
    }
    CHECK(load_text("target_type: 'circlegrid'\ntargetCols: 5\ntargetRows: 4\n"
                    "spacingMeters: 0.02\nasymmetricGrid: False\n", &b, &why) == MDQ_BOARD_OK &&
              !b.asymmetric_grid && mdq_board_ntags(&b) == 20 &&
              mdq_board_tag_corners(&b, 8, c) == MDQ_BOARD_OK && std::fabs(c[0][0] - 0.06) < 1e-12 &&
              std::fabs(c[0][1] - 0.02) < 1e-12,
          "symmetric circle grid 5x4: point 8 = (col 3, row 1) at (0.06, 0.02) m: %s", why.c_str());
    CHECK(load_text("target_type: charuco\nsquaresX: 5\nsquaresY: 7\nsquareSize: 0.035\n"
                    "markerSize: 0.026\ndictionary: DICT_5X5_100\nfirstId: 40\n", &b, &why) ==
                  MDQ_BOARD_OK && b.cols == 4 && b.rows == 6 && b.marker_first_id == 40 &&
              mdq_board_ntags(&b) == 24,
          "charuco 5x7: 4x6 corners, markers from 40: %s", why.c_str());
    for (const char *d : {"DICT_4X4_50", "DICT_5X5_100", "DICT_6X6_250", "DICT_7X7_1000",
                          "DICT_ARUCO_ORIGINAL", "DICT_APRILTAG_36h11"}) {
        int n = 0, bits = 0, id = mdq_board_dictionary(d, &n, &bits);
        auto dict = cv::aruco::getPredefinedDictionary(id);
        CHECK(id >= 0 && dict->bytesList.rows == n && dict->markerSize == bits,
              "%s: %d markers of %d bits, OpenCV's %d of %d", d, n, bits, dict->bytesList.rows,
              dict->markerSize);
    }
}

// The ChArUco pattern and corners are OpenCV's.
void test_charuco_geometry(const mdq_board &b)
{
    auto board = cv_charuco(b);
    double worst = 0;
    for (int id = 0; id < mdq_board_ntags(&b); id++) {
        double c[4][3];
        mdq_board_tag_corners(&b, id, c);
        const cv::Point3f &o = board->chessboardCorners[id];
        worst = std::max(worst, std::hypot(c[0][0] - o.x, c[0][1] - o.y));
    }
    CHECK(worst < 1e-6, "charuco corners = cv::aruco::CharucoBoard's chessboardCorners (%.2g m)",
          worst);
    // OpenCV's drawing at 40 px a square against ours sampled at the same pixel centres.
    const int px = 40;
    cv::Mat drawn;
    board->draw(cv::Size(b.squares_x * px, b.squares_y * px), drawn, 0, 1);
    mdq::BoardPattern pat;
    std::string err;
    CHECK(pat.init(b, &err), "BoardPattern of a charuco board: %s", err.c_str());
    long differ = 0, total = 0;
    for (int r = 0; r < drawn.rows; r++)
        for (int c = 0; c < drawn.cols; c++) {
            double x = (c + 0.5) / px * b.col_spacing_m, y = (r + 0.5) / px * b.col_spacing_m;
            int ours = pat.sample(x, y, 1.0) > 0.5 ? 255 : 0;
            differ += std::abs(ours - drawn.at<uint8_t>(r, c)) > 127;
            total++;
        }
    // markers are resized by OpenCV to whole pixels: its cell edges may be off by a pixel
    CHECK(differ < total / 50, "our charuco pattern = CharucoBoard::draw (%ld of %ld px differ)",
          differ, total);
}

struct Stats {
    double rot2 = 0, tr2 = 0, rot2_cv = 0, tr2_cv = 0, z2[6] = {0, 0, 0, 0, 0, 0};
    int n = 0, found = 0, cv_found = 0, ids_bad = 0;
    double sigma_px = 0;
    double t_render = 0, t_ours = 0, t_cv = 0;   /* s */
};

// One rendered view through mdq (as mdq-detect) and through OpenCV's own pipeline.
struct View {
    bool ok = false, cv_ok = false;
    double er = 0, et = 0, ecr = 0, ect = 0, z2[6] = {0, 0, 0, 0, 0, 0}, sigma_px = 0, rms_px = 0;
    double mx = 0, my = 0, crms = 0;   /* corners - truth: mean u, v and RMS, px */
    int ids_bad = 0, npts = 0;
    double t_render = 0, t_ours = 0, t_cv = 0;
    std::string why;
};

View one_view(const mdq_board &b, const mdq_intrinsics &K, const mdq::BoardPattern &pat,
              const mdq::TagDetector &det, const Truth &T, uint64_t seed)
{
    View v;
    mdq::CameraRenderOptions ro;
    ro.seed = seed;
    ro.roi = mdq::paper_roi(pat, K, T.q, T.t);
    auto c0 = std::chrono::steady_clock::now();
    cv::Mat img = mdq::render_camera_image(pat, K, T.q, T.t, ro);
    auto c1 = std::chrono::steady_clock::now();
    std::vector<mdq::TagObs> obs = mdq::detect_board_tags(det, b, img, K, &v.why);
    mdq_board_pose P;
    std::vector<int> used;
    char e[256] = "";
    v.ok = !obs.empty() &&
           mdq::board_pose(b, K, obs, true, true, nullptr, &P, &used, e, sizeof e) == MDQ_BOARD_OK;
    v.why += e;
    auto c2 = std::chrono::steady_clock::now();
    double qc[4], tc[3];
    v.cv_ok = b.target_type == MDQ_BOARD_CHECKERBOARD ? opencv_checkerboard(b, K, img, T, qc, tc)
              : b.target_type == MDQ_BOARD_CIRCLEGRID ? opencv_circlegrid(b, K, img, T, qc, tc)
                                                      : opencv_charuco(b, K, img, qc, tc);
    auto c3 = std::chrono::steady_clock::now();
    v.t_render = std::chrono::duration<double>(c1 - c0).count();
    v.t_ours = std::chrono::duration<double>(c2 - c1).count();
    v.t_cv = std::chrono::duration<double>(c3 - c2).count();
    if (v.ok) {
        double e2 = 0;
        for (const mdq::TagObs &o : obs) {   // every id where its board point projects
            double c[4][3], px[1][2];
            mdq_board_tag_corners(&b, o.id, c);
            mdq_board_project(&K, T.q, T.t, c, 1, px, nullptr);
            double ex = o.corners[0][0] - px[0][0], ey = o.corners[0][1] - px[0][1];
            v.mx += ex / obs.size();
            v.my += ey / obs.size();
            e2 += ex * ex + ey * ey;
            if (std::hypot(ex, ey) > 1.0) v.ids_bad++;
        }
        v.crms = std::sqrt(e2 / obs.size());
        v.er = rot_err_deg(P.q, T.q);
        v.et = trans_err_mm(P.t, T.t);
        double e6[6];
        mdq::pose_error6(T.q, T.t, P.q, P.t, e6);
        for (int k = 0; k < 6; k++) v.z2[k] = e6[k] * e6[k] / (P.has_cov ? P.cov[k][k] : 1e-300);
        v.sigma_px = P.sigma_px;
        v.rms_px = P.rms_px;
        v.npts = P.ntags;
    }
    if (v.cv_ok) {
        v.ecr = rot_err_deg(qc, T.q);
        v.ect = trans_err_mm(tc, T.t);
    }
    return v;
}

// Render n views of board b, detect as mdq-detect does, compare with truth and OpenCV.
// roll_max > 0: the roll uniform in [-roll_max, roll_max] (a symmetric circle grid's rule).
Stats run_views(const mdq_board &b, const mdq_intrinsics &K, int n, unsigned seed, bool verbose,
                double roll_max = 0)
{
    Stats s;
    mdq::BoardPattern pat;
    std::string err;
    if (!pat.init(b, &err)) {
        CHECK(false, "BoardPattern: %s", err.c_str());
        return s;
    }
    mdq::TagDetector det;
    mdq::DetectOptions dopt;
    CHECK(det.init(b.family, dopt, &err), "TagDetector for %s: %s", b.family, err.c_str());
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> U(0, 1);
    const double dists[] = {0.35, 0.5, 0.7, 0.9, 1.2};
    const bool checker = b.target_type == MDQ_BOARD_CHECKERBOARD;
    for (int i = 0; i < n; i++) {
        double d = b.target_type == MDQ_BOARD_CIRCLEGRID ? 0.45 + 0.15 * (i % 5)   // 8 mm dots
                                                         : dists[i % 5] * (checker ? 1.0 : 0.9);
        double tilt = (i % 3) * 25 * M_PI / 180 * (0.8 + 0.2 * U(rng));
        double u_roll = U(rng);
        double roll = roll_max > 0 ? roll_max * (2 * u_roll - 1)
                                   : 2 * M_PI * u_roll;   // any roll: upside down too
        Truth T = make_pose(pat, K, d, tilt, roll, rng);
        View v = one_view(b, K, pat, det, T, seed * 1000 + i);
        s.n++;
        s.t_render += v.t_render;
        s.t_ours += v.t_ours;
        s.t_cv += v.t_cv;
        if (verbose)
            std::printf("    view %2d: %.2f m, tilt %4.1f, roll %5.1f: %s%s\n", i, d,
                        tilt * 180 / M_PI, roll * 180 / M_PI, v.ok ? "ok" : "no pose: ",
                        v.ok ? "" : v.why.c_str());
        if (!v.ok || !v.cv_ok) continue;   // both or neither count
        s.found++;
        s.cv_found++;
        s.ids_bad += v.ids_bad;
        if (verbose)
            std::printf("      corners - truth: mean (%.3f, %.3f) px, rms %.3f px\n", v.mx, v.my,
                        v.crms);
        s.rot2 += v.er * v.er;
        s.tr2 += v.et * v.et;
        s.rot2_cv += v.ecr * v.ecr;
        s.tr2_cv += v.ect * v.ect;
        for (int k = 0; k < 6; k++) s.z2[k] += v.z2[k];
        s.sigma_px += v.sigma_px;
        if (verbose)
            std::printf("      ours %.4f deg %.3f mm (%d points, rms %.3f px, sigma %.3f px); "
                        "OpenCV %.4f deg %.3f mm\n", v.er, v.et, v.npts, v.rms_px, v.sigma_px,
                        v.ecr, v.ect);
    }
    return s;
}

void report(const char *name, const Stats &s, int n_expected)
{
    int m = s.found;
    std::printf("%s: %d of %d views with a pose (OpenCV too), ids off their point: %d "
                "(render %.1f s, mdq %.1f s, OpenCV %.1f s)\n", name, m, s.n, s.ids_bad,
                s.t_render, s.t_ours, s.t_cv);
    CHECK(m >= n_expected, "%s: %d views with a pose, want >= %d", name, m, n_expected);
    CHECK(s.ids_bad == 0, "%s: %d points with the wrong id", name, s.ids_bad);
    if (m == 0) return;
    double r = std::sqrt(s.rot2 / m), t = std::sqrt(s.tr2 / m), rc = std::sqrt(s.rot2_cv / m),
           tc = std::sqrt(s.tr2_cv / m);
    std::printf("  pose error RMS: ours %.4f deg %.3f mm, OpenCV %.4f deg %.3f mm\n", r, t, rc, tc);
    CHECK(r <= 1.03 * rc + 0.002, "%s: rotation error %.4f deg worse than OpenCV's %.4f", name, r,
          rc);
    CHECK(t <= 1.03 * tc + 0.02, "%s: translation error %.3f mm worse than OpenCV's %.3f", name, t,
          tc);
    double pooled = 0;
    std::printf("  RMS(err/sigma):");
    for (int k = 0; k < 6; k++) {
        double z = std::sqrt(s.z2[k] / m);
        pooled += s.z2[k];
        std::printf(" %.2f", z);
        CHECK(z >= 0.5 && z <= 1.7, "%s: axis %d RMS(err/sigma) %.2f outside [0.5, 1.7]", name, k,
              z);
    }
    pooled = std::sqrt(pooled / (6.0 * m));
    std::printf("  pooled %.2f, mean sigma %.3f px\n", pooled, s.sigma_px / m);
    CHECK(pooled >= 0.7 && pooled <= 1.4, "%s: pooled RMS(err/sigma) %.2f outside [0.7, 1.4]",
          name, pooled);
}

// A board cut by the image's right border: checkerboard refused with a reason, charuco
// posed from what it shows.
void test_partial(const mdq_board &b, const mdq_intrinsics &K)
{
    mdq::BoardPattern pat;
    std::string err;
    pat.init(b, &err);
    mdq::TagDetector det;
    det.init(b.family, mdq::DetectOptions(), &err);
    std::mt19937_64 rng(7);
    Truth T = make_pose(pat, K, 0.5, 0.2, 0.1, rng);
    double cx[1][3] = {{(pat.extent_min[0] + pat.extent_max[0]) / 2,
                        (pat.extent_min[1] + pat.extent_max[1]) / 2, 0}}, px[1][2];
    mdq_board_project(&K, T.q, T.t, cx, 1, px, nullptr);
    // move the camera so the board's centre is 100 px from the right border
    double dx = (K.width - 100 - px[0][0]) / K.K[0] * T.t[2];
    T.t[0] += dx;
    mdq::CameraRenderOptions ro;
    cv::Mat img = mdq::render_camera_image(pat, K, T.q, T.t, ro);
    std::string why;
    std::vector<mdq::TagObs> obs = mdq::detect_board_tags(det, b, img, K, &why);
    if (b.target_type == MDQ_BOARD_CHECKERBOARD) {
        CHECK(obs.empty() && why.find("whole") != std::string::npos,
              "partial checkerboard refused with a reason: '%s'", why.c_str());
        return;
    }
    mdq_board_pose P;
    char e[256] = "";
    mdq_board_status st = mdq::board_pose(b, K, obs, true, true, nullptr, &P, nullptr, e, sizeof e);
    bool ok = st == MDQ_BOARD_OK;
    CHECK(ok && P.ntags >= MDQ_BOARD_MIN_POINTS && P.ntags < mdq_board_ntags(&b) &&
              rot_err_deg(P.q, T.q) < 0.5 && trans_err_mm(P.t, T.t) < 3,
          "partial charuco: pose from %d of %d corners, %.3f deg %.2f mm off (%s%s)",
          ok ? P.ntags : 0, mdq_board_ntags(&b), ok ? rot_err_deg(P.q, T.q) : -1.0,
          ok ? trans_err_mm(P.t, T.t) : -1.0, why.c_str(), e);
}

// A ChArUco board slid out through the image's right border, 10 px a step: while >= 6
// corners show, a pose; then the one-line reason naming the 6 it needs; never a pose from
// fewer.
void test_charuco_few(const mdq_board &b, const mdq_intrinsics &K)
{
    mdq::BoardPattern pat;
    std::string err;
    pat.init(b, &err);
    mdq::TagDetector det;
    det.init(b.family, mdq::DetectOptions(), &err);
    std::mt19937_64 rng(11);
    Truth T0 = make_pose(pat, K, 0.5, 0.2, 0.1, rng);
    double cx[1][3] = {{pat.extent_min[0], (pat.extent_min[1] + pat.extent_max[1]) / 2, 0}},
           px[1][2];
    mdq_board_project(&K, T0.q, T0.t, cx, 1, px, nullptr);
    int poses = 0, refused_few = 0, bad = 0, min_pose_pts = 1 << 30;
    std::string said;
    for (int shift = 0; shift < 400; shift += 10) {
        // the board's left edge at K.width - 400 + shift px
        Truth T = T0;
        T.t[0] += (K.width - 400 + shift - px[0][0]) / K.K[0] * T.t[2];
        cv::Mat img = mdq::render_camera_image(pat, K, T.q, T.t, mdq::CameraRenderOptions());
        std::string why;
        std::vector<mdq::TagObs> obs = mdq::detect_board_tags(det, b, img, K, &why);
        mdq_board_pose P;
        char e[256] = "";
        if (!obs.empty() &&
            mdq::board_pose(b, K, obs, true, true, nullptr, &P, nullptr, e, sizeof e) ==
                MDQ_BOARD_OK) {
            poses++;
            min_pose_pts = std::min(min_pose_pts, P.ntags);
            if (P.ntags < MDQ_BOARD_MIN_POINTS) bad++;
        } else if (why.find("a pose needs 6") != std::string::npos) {
            refused_few++;
            if (why.find('\n') != std::string::npos) bad++;
            said = why;
        }
    }
    CHECK(poses > 0 && refused_few > 0 && bad == 0 && min_pose_pts >= MDQ_BOARD_MIN_POINTS,
          "charuco sliding out of view: %d poses (fewest %d corners), %d refusals naming the 6 "
          "corners a pose needs ('%s'), %d bad", poses, poses ? min_pose_pts : 0, refused_few,
          said.c_str(), bad);
}

// A symmetric circle grid (asymmetricGrid false): rolled 30 deg, the pose is the truth;
// rolled 80 deg, refused with the reason; rolled 150 deg, the upright reading (grids.h): the
// truth turned 180 degrees about the board normal, as documented.
void test_symmetric_roll(const mdq_board &b, const mdq_intrinsics &K)
{
    mdq::BoardPattern pat;
    std::string err;
    pat.init(b, &err);
    mdq::TagDetector det;
    det.init(b.family, mdq::DetectOptions(), &err);
    const double rolls[] = {30, 80, 150};
    double got[3] = {-1, -1, -1};
    std::string why80;
    for (int k = 0; k < 3; k++) {
        std::mt19937_64 rng(5);
        Truth T = make_pose(pat, K, 0.6, 0.0, rolls[k] * M_PI / 180, rng);
        cv::Mat img = mdq::render_camera_image(pat, K, T.q, T.t, mdq::CameraRenderOptions());
        std::string why;
        std::vector<mdq::TagObs> obs = mdq::detect_board_tags(det, b, img, K, &why);
        mdq_board_pose P;
        char e[256] = "";
        if (!obs.empty() &&
            mdq::board_pose(b, K, obs, true, true, nullptr, &P, nullptr, e, sizeof e) == MDQ_BOARD_OK)
            got[k] = rot_err_deg(P.q, T.q);
        else if (k == 1)
            why80 = why;
    }
    CHECK(got[0] >= 0 && got[0] < 0.2, "%s symmetric, rolled 30 deg: pose %.3f deg off", b.family,
          got[0]);
    CHECK(got[1] < 0 && why80.find("cannot tell its 180-degree orientation") != std::string::npos,
          "symmetric grid rolled 80 deg: refused with the reason: '%s'", why80.c_str());
    CHECK(std::fabs(got[2] - 180) < 0.2,
          "symmetric grid rolled 150 deg: the upright reading, %.3f deg from the truth (180)",
          got[2]);
}

// ---- --bench OUT.md (bench/bench.mk, `make bench`): the goal's measurement by distance.
// Each board type, distance bins 0.3-0.6, 0.6-0.9, 0.9-1.2, 1.2-1.5 m (depth uniform in the
// bin), tilt uniform 0-60 deg, any roll; per bin the views each pipeline posed, the pose
// error RMS over the views both posed (mdq, OpenCV), its standard error, and RMS(err/sigma).

struct Bin {
    int n = 0, ours = 0, cv = 0, both = 0, ids_bad = 0;
    std::vector<double> er, et, ecr, ect;
    double z2 = 0;
};

double rms(const std::vector<double> &x)
{
    double s = 0;
    for (double v : x) s += v * v;
    return x.empty() ? 0 : std::sqrt(s / x.size());
}

// The relative standard error of rms(x) (delta method: sd(x^2) / (2 mean(x^2) sqrt(n))).
double rms_rel_se(const std::vector<double> &x)
{
    const size_t n = x.size();
    if (n < 2) return HUGE_VAL;
    double m = 0, v = 0;
    for (double a : x) m += a * a / n;
    for (double a : x) v += (a * a - m) * (a * a - m) / (n - 1);
    return m > 0 ? std::sqrt(v) / (2 * m * std::sqrt(static_cast<double>(n))) : 0;
}

// View i of n of a bench bin (depth d0-d1 m, stratified; tilt 0-60 deg; any roll).
Truth bench_truth(const mdq::BoardPattern &pat, const mdq_intrinsics &K, double d0, double d1,
                  int n, unsigned seed, int i, double *d, double *tilt, double *roll)
{
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> U(0, 1);
    Truth T{};
    for (int j = 0; j <= i; j++) {
        *d = d0 + (d1 - d0) * (j + U(rng)) / n;
        *tilt = 60 * M_PI / 180 * U(rng);
        *roll = 2 * M_PI * U(rng);
        T = make_pose(pat, K, *d, *tilt, *roll, rng);
    }
    return T;
}

Bin bench_bin(const mdq_board &b, const mdq_intrinsics &K, double d0, double d1, int n,
              unsigned seed, bool verbose)
{
    Bin r;
    mdq::BoardPattern pat;
    mdq::TagDetector det;
    std::string err;
    if (!pat.init(b, &err) || !det.init(b.family, mdq::DetectOptions(), &err)) {
        std::fprintf(stderr, "test_grids --bench: %s\n", err.c_str());
        return r;
    }
    for (int i = 0; i < n; i++) {
        double d, tilt, roll;
        Truth T = bench_truth(pat, K, d0, d1, n, seed, i, &d, &tilt, &roll);
        View v = one_view(b, K, pat, det, T, seed * 1000 + i);
        if (verbose)
            std::printf("    view %2d: %.3f m, tilt %4.1f, roll %5.1f: mdq %s %.4f deg %.3f mm "
                        "(%d points, corners - truth rms %.3f px, %d off by > 1 px), OpenCV %s "
                        "%.4f deg %.3f mm%s%s\n",
                        i, d, tilt * 180 / M_PI, roll * 180 / M_PI, v.ok ? "ok" : "no pose", v.er,
                        v.et, v.npts, v.crms, v.ids_bad, v.cv_ok ? "ok" : "no pose", v.ecr, v.ect,
                        v.ok ? "" : ": ", v.ok ? "" : v.why.c_str());
        r.n++;
        r.ours += v.ok;
        r.cv += v.cv_ok;
        if (!v.ok || !v.cv_ok) continue;
        r.both++;
        r.ids_bad += v.ids_bad;
        r.er.push_back(v.er);
        r.et.push_back(v.et);
        r.ecr.push_back(v.ecr);
        r.ect.push_back(v.ect);
        for (int k = 0; k < 6; k++) r.z2 += v.z2[k];
    }
    return r;
}

int run_bench(const char *out, int per_bin, unsigned seed, const mdq_intrinsics &K,
              const mdq_board *boards[3], const char *names[3], int only, bool verbose)
{
    const double bins[][2] = {{0.3, 0.6}, {0.6, 0.9}, {0.9, 1.2}, {1.2, 1.5}};
    std::string md, goals;
    char buf[600];
    std::snprintf(buf, sizeof buf,
                  "\n## Point grids against OpenCV by distance (build/bin/test_grids --bench)\n\n"
                  "Rendered through examples/camera_1280x720.yaml (blur 0.7 px, noise 1.5 grey "
                  "levels), %d views per board and distance bin (depth stratified over the bin, "
                  "tilt uniform 0-60 deg, any roll, seed %u). mdq = mdq-detect's points + "
                  "board_pose; OpenCV = its own detector + solvePnP (tests/test_grids.cpp). Errors "
                  "RMS over the views both posed, +- its standard error; goal: mdq no worse than "
                  "OpenCV (3 %% + 0.002 deg / 0.02 mm) in rotation and translation, pooled "
                  "RMS(err/sigma) in [0.7, 1.4].\n\n",
                  per_bin, seed);
    md += buf;
    md += "| board | depth m | views | mdq posed | OpenCV posed | both | mdq rotation deg | OpenCV "
          "rotation deg | mdq translation mm | OpenCV translation mm | RMS(err/sigma) |\n"
          "|---|---|---|---|---|---|---|---|---|---|---|\n";
    int fails = 0;
    for (int t = 0; t < 3; t++)
        for (int k = 0; k < 4; k++) {
            if (only >= 0 && only != t) continue;
            Bin r = bench_bin(*boards[t], K, bins[k][0], bins[k][1], per_bin,
                              seed * 100 + t * 10 + k, verbose);
            double z = r.both ? std::sqrt(r.z2 / (6.0 * r.both)) : 0;
            double mr = rms(r.er), cr = rms(r.ecr), mt = rms(r.et), ct = rms(r.ect);
            std::snprintf(buf, sizeof buf,
                          "| %s | %.1f-%.1f | %d | %d | %d | %d | %.4f +- %.0f %% | %.4f +- %.0f %% "
                          "| %.3f +- %.0f %% | %.3f +- %.0f %% | %.2f |\n",
                          names[t], bins[k][0], bins[k][1], r.n, r.ours, r.cv, r.both, mr,
                          100 * rms_rel_se(r.er), cr, 100 * rms_rel_se(r.ecr), mt,
                          100 * rms_rel_se(r.et), ct, 100 * rms_rel_se(r.ect), z);
            md += buf;
            if (r.both < 3) {
                std::snprintf(buf, sizeof buf,
                              "goal %s %.1f-%.1f m: not measured (mdq posed %d, OpenCV %d of %d "
                              "views)\n",
                              names[t], bins[k][0], bins[k][1], r.ours, r.cv, r.n);
                goals += buf;
                continue;
            }
            bool rot = mr <= 1.03 * cr + 0.002, tr = mt <= 1.03 * ct + 0.02,
                 cov = z >= 0.7 && z <= 1.4, ids = r.ids_bad == 0;
            fails += !rot + !tr + !cov + !ids;
            std::snprintf(buf, sizeof buf,
                          "goal %s %.1f-%.1f m: rotation %.4f vs OpenCV %.4f deg %s, translation "
                          "%.3f vs %.3f mm %s, RMS(err/sigma) %.2f %s%s\n",
                          names[t], bins[k][0], bins[k][1], mr, cr, rot ? "met" : "NOT MET", mt, ct,
                          tr ? "met" : "NOT MET", z, cov ? "met" : "NOT MET",
                          ids ? "" : ", points with a wrong id");
            goals += buf;
            std::fputs(goals.c_str() + goals.rfind("goal"), stdout);
            std::fflush(stdout);
        }
    md += "\n```\n" + goals + "```\n";
    std::FILE *f = std::fopen(out, "w");
    if (!f || std::fputs(md.c_str(), f) < 0 || std::fclose(f) != 0) {
        std::fprintf(stderr, "test_grids --bench: cannot write %s\n", out);
        return 1;
    }
    std::printf("test_grids --bench: %d goal(s) not met, %s written\n", fails, out);
    return 0;
}

// ChArUco tilted 46-58 deg at 0.86-1.26 m (four views of `test_grids --bench` seed 1, 48 a
// bin, where the saddle refinement's window reached the markers: 1-8 corners 1.0-1.7 px off,
// up to 11 mm): every corner within 1 px of its true projection, the pose within 3 x its
// sigma and no worse than 1.5 x OpenCV's.
void test_charuco_steep(const mdq_board &b, const mdq_intrinsics &K)
{
    mdq::BoardPattern pat;
    mdq::TagDetector det;
    std::string err;
    pat.init(b, &err);
    det.init(b.family, mdq::DetectOptions(), &err);
    const struct { double d0, d1; unsigned seed; int i; } views[] = {
        {0.6, 0.9, 111, 41}, {0.9, 1.2, 112, 24}, {0.9, 1.2, 112, 44}, {1.2, 1.5, 113, 9}};
    for (const auto &w : views) {
        double d, tilt, roll;
        Truth T = bench_truth(pat, K, w.d0, w.d1, 48, w.seed, w.i, &d, &tilt, &roll);
        View v = one_view(b, K, pat, det, T, w.seed * 1000 + w.i);
        double z = std::sqrt((v.z2[0] + v.z2[1] + v.z2[2] + v.z2[3] + v.z2[4] + v.z2[5]) / 6);
        CHECK(v.ok && v.ids_bad == 0 && z < 3 && v.er <= 1.5 * v.ecr + 0.01 &&
                  v.et <= 1.5 * v.ect + 0.1,
              "charuco at %.2f m, tilt %.1f deg, roll %.1f: %d of %d corners > 1 px off (corners "
              "- truth rms %.3f px), pose %.4f deg %.3f mm (OpenCV %.4f deg %.3f mm), RMS(err/sigma) "
              "%.2f%s",
              d, tilt * 180 / M_PI, roll * 180 / M_PI, v.ids_bad, v.npts, v.crms, v.er, v.et, v.ecr,
              v.ect, z, v.ok ? "" : " (no pose)");
    }
}

}  // namespace

int main(int argc, char **argv)
{
    int n = 20;
    unsigned seed = 1;
    bool verbose = false;
    const char *bench_out = nullptr;
    int per_bin = 40, only = -1;
    for (int i = 1; i < argc; i++) {
        std::string a = argv[i];
        if (a == "--n" && i + 1 < argc) n = std::atoi(argv[++i]);
        else if (a == "--seed" && i + 1 < argc) seed = static_cast<unsigned>(std::atoi(argv[++i]));
        else if (a == "--verbose") verbose = true;
        else if (a == "--bench" && i + 1 < argc) bench_out = argv[++i];
        else if (a == "--per-bin" && i + 1 < argc) per_bin = std::atoi(argv[++i]);
        else if (a == "--only" && i + 1 < argc) only = std::atoi(argv[++i]);
        else {
            std::fprintf(stderr, "usage: test_grids [--n N] [--seed S] [--verbose] "
                                 "[--bench OUT.md [--per-bin N] [--only 0|1|2]]\n");
            return 2;
        }
    }
    cv::setNumThreads(1);
    char err[400];
    mdq_intrinsics K;
    mdq_board cb, ch, cg;
    if (mdq_board_intrinsics_load(MDQ_SOURCE_DIR "/examples/camera_1280x720.yaml", &K, err,
                                  sizeof err) != MDQ_BOARD_OK ||
        mdq_board_load(MDQ_SOURCE_DIR "/examples/board_checkerboard.yaml", &cb, err, sizeof err) !=
            MDQ_BOARD_OK ||
        mdq_board_load(MDQ_SOURCE_DIR "/examples/board_charuco.yaml", &ch, err, sizeof err) !=
            MDQ_BOARD_OK ||
        mdq_board_load(MDQ_SOURCE_DIR "/examples/board_circlegrid.yaml", &cg, err, sizeof err) !=
            MDQ_BOARD_OK) {
        std::fprintf(stderr, "test_grids: %s\n", err);
        return 1;
    }
    if (bench_out) {
        const mdq_board *boards[3] = {&cb, &ch, &cg};
        const char *names[3] = {"checkerboard 7x6 inner, 30 mm", "ChArUco 5x7, 35 mm",
                                "circle grid 4x11 asymmetric, 20 mm"};
        return run_bench(bench_out, per_bin, seed, K, boards, names, only, verbose);
    }
    auto t0 = std::chrono::steady_clock::now();
    test_yaml();
    test_charuco_geometry(ch);
    report("checkerboard 7x6 inner, 30 mm", run_views(cb, K, n, seed, verbose), n * 9 / 10);
    report("charuco 5x7, 35 mm", run_views(ch, K, n, seed + 100, verbose), n * 9 / 10);
    report("circlegrid 4x11 asymmetric, 20 mm", run_views(cg, K, n, seed + 200, verbose),
           n * 9 / 10);
    mdq_board sym;
    std::string sym_why;
    CHECK(load_text("target_type: circlegrid\ntargetCols: 7\ntargetRows: 5\nspacingMeters: "
                    "0.03\nasymmetricGrid: False\n", &sym, &sym_why) == MDQ_BOARD_OK,
          "symmetric 7x5 circle grid: %s", sym_why.c_str());
    mdq_board up;
    CHECK(load_text("target_type: checkerboard\ntargetCols: 11\ntargetRows: 9\n"
                    "rowSpacingMeters: 0.0202\ncolSpacingMeters: 0.0202\norientation: upright\n",
                    &up, &sym_why) == MDQ_BOARD_OK && up.upright,
          "12 x 10 squares checkerboard with orientation: upright: %s", sym_why.c_str());
    CHECK(load_text("target_type: checkerboard\ntargetCols: 11\ntargetRows: 9\n"
                    "rowSpacingMeters: 0.0202\ncolSpacingMeters: 0.0202\n", &up, &sym_why) ==
                  MDQ_BOARD_E_PARSE && sym_why.find("orientation: upright") != std::string::npos,
          "12 x 10 squares checkerboard without it: refused naming the key: %s", sym_why.c_str());
    load_text("target_type: checkerboard\ntargetCols: 11\ntargetRows: 9\nrowSpacingMeters: "
              "0.0202\ncolSpacingMeters: 0.0202\norientation: upright\n", &up, &sym_why);
    test_symmetric_roll(up, K);
    report("circlegrid 7x5 symmetric, 30 mm, roll within 45 deg",
           run_views(sym, K, n, seed + 300, verbose, 45 * M_PI / 180), n * 9 / 10);
    test_symmetric_roll(sym, K);
    test_partial(cb, K);
    test_partial(ch, K);
    test_charuco_few(ch, K);
    test_charuco_steep(ch, K);
    std::printf("%.1f s\n", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    std::printf("%d passed, %d failed\n", g_pass, g_fail);
    return g_fail != 0;
}
