// test_detect_far - tags the decimated quad search loses on a far, steep board (kalibrgrid.h
// MISSING TAGS), on rendered images with known truth:
//   1. bench_detect's worst view at 1.2 m (--dists 1.2 --n 16, view 16: tilt 50.9 deg; the
//      truth pose and render seed it prints with --verbose): mdq-detect's detection
//      (detect_board_tags with mdq-detect's defaults, quad_decimate 2) finds the board's
//      36 tags, as AprilTag at quad_decimate 1 does (the decimated pass alone: 2), and the
//      refined pose is within 0.05 deg / 0.2 mm of the truth (AprilTag at quad_decimate 1 +
//      cv::solvePnP: 0.029 deg / 0.14 mm; from the 2 tags: 0.148 deg / 0.27 mm);
//   2. a board partly outside the image: no tag is predicted missing (no second pass), every
//      tag the full-resolution search finds is found, and none outside the image invented;
//   3. a near board whose tags the decimated pass finds: none predicted missing, the same
//      tags and corners as the decimated pass.
// Exit 0 when all pass; prints "N passed, N failed".
#include "board.h"
#include "kalibrgrid.h"
#include "tagdetect.h"
#include "tagrender.h"

#include <opencv2/calib3d.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "check.h"

namespace {

struct Truth {
    double q[4], t[3];
};

mdq_intrinsics camera()
{
    mdq_intrinsics K;
    char err[256];
    if (mdq_board_intrinsics_load(MDQ_SOURCE_DIR "/examples/camera_1280x720.yaml", &K, err,
                                  sizeof err) != MDQ_BOARD_OK) {
        std::printf("FAIL: %s\n", err);
        std::exit(1);
    }
    return K;
}

mdq_board board_6x6()
{
    mdq_board b;
    char err[256];
    if (mdq_board_load(MDQ_SOURCE_DIR "/examples/board_6x6.yaml", &b, err, sizeof err) !=
        MDQ_BOARD_OK) {
        std::printf("FAIL: %s\n", err);
        std::exit(1);
    }
    return b;
}

void errors(const Truth &T, const mdq_board_pose &P, double *t_mm, double *r_deg)
{
    double dt = 0, dot = 0;
    for (int i = 0; i < 3; i++) dt += (P.t[i] - T.t[i]) * (P.t[i] - T.t[i]);
    for (int i = 0; i < 4; i++) dot += P.q[i] * T.q[i];
    *t_mm = std::sqrt(dt) * 1000;
    *r_deg = 2 * std::acos(std::min(1.0, std::fabs(dot))) * 180 / M_PI;
}

int count_on_board(const mdq_board &b, const std::vector<mdq::TagObs> &obs)
{
    int n = 0;
    for (const auto &o : obs) {
        double c[4][3];
        n += mdq_board_tag_corners(&b, o.id, c) == MDQ_BOARD_OK;
    }
    return n;
}

bool has_id(const std::vector<mdq::TagObs> &obs, int id)
{
    for (const auto &o : obs)
        if (o.id == id) return true;
    return false;
}

void test_far_steep(const mdq_board &b, const mdq_intrinsics &K, const mdq::BoardPattern &pat)
{
    // bench_detect --dists 1.2 --n 16 --no-timing --verbose, view 16 (tilt 50.9 deg)
    const Truth T = {{0.88752032351608845, 0.05838973905441211, 0.42540738585872956,
                      -0.16711334409883993},
                     {-0.34020781570751057, -0.049073297738568902, 1.3219753728112562}};
    mdq::CameraRenderOptions ro;
    ro.seed = 17211349819532915490ull;
    cv::Mat img = mdq::render_camera_image(pat, K, T.q, T.t, ro);
    mdq::TagDetector det, det1;
    std::string e;
    mdq::DetectOptions d1;
    d1.quad_decimate = 1;
    CHECK(det.init(b.family, mdq::DetectOptions(), &e) && det1.init(b.family, d1, &e), "%s",
          e.c_str());
    int n1 = count_on_board(b, det1.detect(img, K));
    std::vector<mdq::TagObs> dec = det.detect(img, K);
    int missing = mdq::missing_board_tags(det, b, dec, K);
    std::printf("far steep view: the decimated pass found %d tags, %d missing in view\n",
                count_on_board(b, dec), missing);
    CHECK(missing == mdq_board_ntags(&b) - count_on_board(b, dec),
          "%d tags predicted in view and missing, %d not found", missing,
          mdq_board_ntags(&b) - count_on_board(b, dec));
    std::vector<mdq::TagObs> obs = mdq::detect_board_tags(det, b, img, K);
    int n = count_on_board(b, obs);
    std::printf("far steep view: %d tags found (quad_decimate 1 alone: %d)\n", n, n1);
    CHECK(n1 == mdq_board_ntags(&b), "quad_decimate 1 found %d of %d tags", n1,
          mdq_board_ntags(&b));
    CHECK(n == n1, "detect_board_tags found %d tags, quad_decimate 1 %d", n, n1);
    for (auto &o : obs) det.refine(img, K, &o);
    mdq_board_pose P;
    char err[256];
    mdq_board_status st = mdq::board_pose(b, K, obs, true, true, nullptr, &P, nullptr, err,
                                          sizeof err);
    CHECK(st == MDQ_BOARD_OK, "no pose: %s", err);
    if (st != MDQ_BOARD_OK) return;
    double t_mm, r_deg;
    errors(T, P, &t_mm, &r_deg);
    std::printf("far steep view: refined pose %.3f mm %.4f deg from %d tags\n", t_mm, r_deg,
                P.ntags);
    CHECK(r_deg < 0.05, "rotation error %.4f deg", r_deg);
    CHECK(t_mm < 0.2, "translation error %.3f mm", t_mm);
}

// Board 0.6 m away, its centre 0.38 m right of the axis: the right columns leave the image.
void test_partly_outside(const mdq_board &b, const mdq_intrinsics &K, const mdq::BoardPattern &pat)
{
    double p = b.tag_size * (1 + b.tag_spacing);
    double cx = ((b.cols - 1) * p + b.tag_size) / 2, cy = ((b.rows - 1) * p + b.tag_size) / 2;
    const Truth T = {{1, 0, 0, 0}, {0.38 - cx, -cy, 0.6}};
    mdq::CameraRenderOptions ro;
    ro.seed = 3;
    cv::Mat img = mdq::render_camera_image(pat, K, T.q, T.t, ro);
    mdq::TagDetector det, det1;
    std::string e;
    mdq::DetectOptions d1;
    d1.quad_decimate = 1;
    det.init(b.family, mdq::DetectOptions(), &e);
    det1.init(b.family, d1, &e);
    std::vector<mdq::TagObs> full = det1.detect(img, K), obs = mdq::detect_board_tags(det, b, img, K);
    std::printf("board partly outside: %d tags found (quad_decimate 1 alone: %d of %d)\n",
                count_on_board(b, obs), count_on_board(b, full), mdq_board_ntags(&b));
    CHECK(count_on_board(b, full) > 0 && count_on_board(b, full) < mdq_board_ntags(&b),
          "the view should show part of the board: %d tags", count_on_board(b, full));
    int pred = mdq::missing_board_tags(det, b, det.detect(img, K), K);
    CHECK(pred == 0, "%d tags outside the image predicted inside (a second pass per image)", pred);
    int missing = 0, extra = 0;
    for (const auto &o : full) missing += !has_id(obs, o.id);
    for (const auto &o : obs) extra += !has_id(full, o.id);
    CHECK(missing == 0 && extra == 0, "%d tags missing, %d extra", missing, extra);
}

// Board 0.5 m away, tilted 30 deg: the decimated pass finds every tag; detect_board_tags
// returns exactly that pass.
void test_near(const mdq_board &b, const mdq_intrinsics &K, const mdq::BoardPattern &pat)
{
    double p = b.tag_size * (1 + b.tag_spacing);
    cv::Vec3d cb(((b.cols - 1) * p + b.tag_size) / 2, ((b.rows - 1) * p + b.tag_size) / 2, 0);
    cv::Matx33d R;
    cv::Rodrigues(cv::Vec3d(0.5236, 0, 0), R);
    cv::Vec3d t = cv::Vec3d(0, 0, 0.5) - R * cb;
    const Truth T = {{std::cos(0.2618), std::sin(0.2618), 0, 0}, {t[0], t[1], t[2]}};
    mdq::CameraRenderOptions ro;
    ro.seed = 5;
    cv::Mat img = mdq::render_camera_image(pat, K, T.q, T.t, ro);
    mdq::TagDetector det;
    std::string e;
    det.init(b.family, mdq::DetectOptions(), &e);
    std::vector<mdq::TagObs> plain = det.detect(img, K), obs = mdq::detect_board_tags(det, b, img, K);
    CHECK(count_on_board(b, plain) == mdq_board_ntags(&b), "near view: %d tags",
          count_on_board(b, plain));
    bool same = plain.size() == obs.size();
    for (size_t i = 0; same && i < obs.size(); i++)
        same = obs[i].id == plain[i].id &&
               std::memcmp(obs[i].corners, plain[i].corners, sizeof obs[i].corners) == 0;
    CHECK(same, "near view: detect_board_tags differs from the decimated pass");
    CHECK(mdq::missing_board_tags(det, b, plain, K) == 0, "near view: tags predicted missing");
    std::vector<mdq::TagObs> none;
    CHECK(mdq::missing_board_tags(det, b, none, K) == 0, "no tags: tags predicted missing");
}

}  // namespace

int main()
{
    mdq_intrinsics K = camera();
    mdq_board b = board_6x6();
    mdq::BoardPattern pat;
    std::string e;
    if (!pat.init(b, &e)) {
        std::printf("FAIL: %s\n", e.c_str());
        return 1;
    }
    test_far_steep(b, K, pat);
    test_partly_outside(b, K, pat);
    test_near(b, K, pat);
    std::printf("%d passed, %d failed\n", g_pass, g_fail);
    return g_fail ? 1 : 0;
}
