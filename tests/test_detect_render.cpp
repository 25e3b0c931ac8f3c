// test_detect_render - the vision pipeline on rendered images with known truth.
//   1. tag cells from the family bits equal apriltag_to_image() for every family;
//   2. 6x6 board at 0.5 m: refined pose within the goal (0.15 mm, 0.02 deg) and
//      no worse than the plain pipeline; at 2 m, refined no worse than plain (mean);
//   3. the half-pixel convention: refined corners are unbiased (mean offset < 0.03 px);
//   4. a single tag: a tilted view gives a pose with a low ambiguity ratio; a
//      fronto-parallel far view is refused as ambiguous.
// Exit 0 when all pass; prints "N passed, N failed".
#include "board.h"
#include "tagdetect.h"
#include "tagrender.h"

#include <apriltag/apriltag.h>
#include <opencv2/calib3d.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>

#include "check.h"

namespace {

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

struct Truth {
    double q[4], t[3];
};

Truth pose_at(const mdq_board &b, double d, double tilt_deg, double az, double roll,
              double ox, double oy)
{
    cv::Matx33d Rt, Rr;
    cv::Rodrigues(cv::Vec3d(std::cos(az), std::sin(az), 0) * (tilt_deg * M_PI / 180), Rt);
    cv::Rodrigues(cv::Vec3d(0, 0, roll), Rr);
    cv::Matx33d R = Rt * Rr;
    double p = b.tag_size * (1 + b.tag_spacing);
    cv::Vec3d cb((b.cols - 1) * p / 2 + b.tag_size / 2, (b.rows - 1) * p / 2 + b.tag_size / 2, 0);
    cv::Vec3d t = cv::Vec3d(ox, oy, d) - R * cb;
    cv::Vec3d r;
    cv::Rodrigues(R, r);
    double a = cv::norm(r);
    Truth T;
    T.q[0] = std::cos(a / 2);
    for (int i = 0; i < 3; i++) T.q[i + 1] = a > 0 ? r[i] / a * std::sin(a / 2) : 0;
    for (int i = 0; i < 3; i++) T.t[i] = t[i];
    return T;
}

void errors(const Truth &T, const mdq_board_pose &P, double *t_mm, double *r_deg)
{
    double dt = 0, dot = 0;
    for (int i = 0; i < 3; i++) dt += (P.t[i] - T.t[i]) * (P.t[i] - T.t[i]);
    for (int i = 0; i < 4; i++) dot += P.q[i] * T.q[i];
    *t_mm = std::sqrt(dt) * 1000;
    *r_deg = 2 * std::acos(std::min(1.0, std::fabs(dot))) * 180 / M_PI;
}

void test_cells()
{
    for (const char *name : {"tag36h11", "tag25h9", "tag16h5", "tagStandard41h12",
                             "tagCircle21h7"}) {
        apriltag_family *f = mdq::family_create(name);
        CHECK(f != nullptr, "%s", name);
        if (!f) continue;
        int bad = 0;
        for (int id : {0, 1, 7, static_cast<int>(f->ncodes) - 1}) {
            std::vector<uint8_t> c;
            mdq::tag_cells(f, id, &c);
            image_u8_t *im = apriltag_to_image(f, id);
            for (int y = 0; y < f->total_width; y++)
                for (int x = 0; x < f->total_width; x++)
                    bad += (im->buf[y * im->stride + x] ? 1 : 0) != c[y * f->total_width + x];
            std::free(im->buf);  // image_u8_destroy is not exported by Debian's build
            std::free(im);
        }
        CHECK(bad == 0, "%s: %d cells differ from apriltag_to_image", name, bad);
        mdq::family_destroy(name, f);
    }
}

struct Run {
    double t_plain = 0, r_plain = 0, t_ref = 0, r_ref = 0, max_t_ref = 0, max_r_ref = 0;
    double bias[2] = {0, 0};
    int n = 0, nc = 0;
};

Run run(const mdq_board &b, const mdq_intrinsics &K, double d, int n, unsigned seed)
{
    mdq::BoardPattern pat;
    std::string e;
    pat.init(b, &e);
    mdq::TagDetector det;
    det.init(b.family, mdq::DetectOptions(), &e);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> U(-1, 1);
    Run r;
    char err[256];
    for (int k = 0; k < n; k++) {
        Truth T = pose_at(b, d, 15 + 40 * (0.5 + 0.5 * U(rng)), M_PI * U(rng), 0.5 * U(rng),
                          0.05 * d * U(rng), 0.03 * d * U(rng));
        mdq::CameraRenderOptions ro;
        ro.seed = seed * 100 + k;
        cv::Mat img = mdq::render_camera_image(pat, K, T.q, T.t, ro);
        std::vector<mdq::TagObs> obs = det.detect(img, K), ref = obs;
        for (auto &o : ref) det.refine(img, K, &o);
        mdq_board_pose P1, P2;
        bool ok1 = mdq::board_pose(b, K, obs, false, false, nullptr, &P1, nullptr, err,
                                   sizeof err) == MDQ_BOARD_OK;
        bool ok2 = mdq::board_pose(b, K, ref, true, true, nullptr, &P2, nullptr, err,
                                   sizeof err) == MDQ_BOARD_OK;
        CHECK(ok1 && ok2, "d %.1f image %d: no pose (%zu tags): %s", d, k, obs.size(), err);
        if (!ok1 || !ok2) continue;
        double a, c;
        errors(T, P1, &a, &c);
        r.t_plain += a;
        r.r_plain += c;
        errors(T, P2, &a, &c);
        r.t_ref += a;
        r.r_ref += c;
        r.max_t_ref = std::max(r.max_t_ref, a);
        r.max_r_ref = std::max(r.max_r_ref, c);
        r.n++;
        for (const auto &o : ref) {
            double obj[4][3], px[4][2];
            if (mdq_board_tag_corners(&b, o.id, obj) != MDQ_BOARD_OK || !o.refined) continue;
            mdq_board_project(&K, T.q, T.t, obj, 4, px, nullptr);
            for (int j = 0; j < 4; j++) {
                r.bias[0] += o.corners[j][0] - px[j][0];
                r.bias[1] += o.corners[j][1] - px[j][1];
                r.nc++;
            }
        }
    }
    if (r.n) {
        r.t_plain /= r.n;
        r.r_plain /= r.n;
        r.t_ref /= r.n;
        r.r_ref /= r.n;
    }
    if (r.nc) {
        r.bias[0] /= r.nc;
        r.bias[1] /= r.nc;
    }
    std::printf("d %.1f m, %d images: plain %.4f mm %.5f deg, refined %.4f mm %.5f deg "
                "(max %.4f mm %.5f deg), refined corner bias %+.4f %+.4f px\n",
                d, r.n, r.t_plain, r.r_plain, r.t_ref, r.r_ref, r.max_t_ref, r.max_r_ref,
                r.bias[0], r.bias[1]);
    return r;
}

void test_grid(const mdq_intrinsics &K)
{
    mdq_board b;
    char err[256];
    CHECK(mdq_board_load(MDQ_SOURCE_DIR "/examples/board_6x6.yaml", &b, err, sizeof err) ==
              MDQ_BOARD_OK, "%s", err);
    Run r = run(b, K, 0.5, 4, 11);
    CHECK(r.n == 4, "poses at 0.5 m: %d of 4", r.n);
    CHECK(r.max_t_ref <= 0.15, "0.5 m translation %.4f mm > 0.15", r.max_t_ref);
    CHECK(r.max_r_ref <= 0.02, "0.5 m rotation %.5f deg > 0.02", r.max_r_ref);
    CHECK(r.t_ref <= r.t_plain, "0.5 m refined %.4f mm worse than plain %.4f", r.t_ref, r.t_plain);
    CHECK(std::fabs(r.bias[0]) < 0.03 && std::fabs(r.bias[1]) < 0.03, "corner bias %.4f %.4f px",
          r.bias[0], r.bias[1]);
    Run f = run(b, K, 2.0, 3, 12);
    CHECK(f.n >= 2, "poses at 2 m: %d of 3", f.n);
    // At 2 m the cells are under 2.5 px: refinement is off and both use AprilTag's corners
    // (refined: undistorted first), so "no worse" up to the undistortion's 2 %.
    CHECK(f.t_ref <= 1.02 * f.t_plain, "2 m refined %.3f mm worse than plain %.3f", f.t_ref,
          f.t_plain);
    CHECK(f.t_ref < 3.0 && f.r_ref < 0.5, "2 m refined %.3f mm %.4f deg", f.t_ref, f.r_ref);
}

void test_single(const mdq_intrinsics &K)
{
    mdq_board b;
    std::memset(&b, 0, sizeof b);
    std::snprintf(b.family, sizeof b.family, "tag36h11");
    b.first_id = 5;
    b.cols = b.rows = 1;
    b.tag_size = 0.04;
    b.tag_spacing = 0.3;
    mdq::BoardPattern pat;
    std::string e;
    CHECK(pat.init(b, &e), "%s", e.c_str());
    mdq::TagDetector det;
    det.init(b.family, mdq::DetectOptions(), &e);
    char err[256];
    // Tilted 40 deg at 0.4 m: unambiguous.
    Truth T = pose_at(b, 0.4, 40, 0.3, 0.2, 0.01, 0.0);
    mdq::CameraRenderOptions ro;
    cv::Mat img = mdq::render_camera_image(pat, K, T.q, T.t, ro);
    std::vector<mdq::TagObs> obs = det.detect(img, K);
    CHECK(obs.size() == 1 && obs[0].id == 5, "single tag detections: %zu", obs.size());
    for (auto &o : obs) det.refine(img, K, &o);
    mdq_board_pose P;
    mdq_board_status st = mdq::board_pose(b, K, obs, true, true, nullptr, &P, nullptr, err, sizeof err);
    CHECK(st == MDQ_BOARD_OK, "tilted single tag: %s", err);
    if (st == MDQ_BOARD_OK) {
        double a, c;
        errors(T, P, &a, &c);
        std::printf("single tag 0.4 m 40 deg: %.3f mm %.4f deg, ambiguity %.3f\n", a, c, P.ambiguity);
        CHECK(P.ambiguity < 0.6 && P.ntags == 1, "ambiguity %.3f", P.ambiguity);
        CHECK(a < 1.0 && c < 0.5, "single tag error %.3f mm %.3f deg", a, c);
    }
    // Fronto-parallel at 1.5 m: the two IPPE solutions fit equally well.
    T = pose_at(b, 1.5, 0, 0, 0, 0, 0);
    img = mdq::render_camera_image(pat, K, T.q, T.t, ro);
    obs = det.detect(img, K);
    CHECK(obs.size() == 1, "far single tag detections: %zu", obs.size());
    for (auto &o : obs) det.refine(img, K, &o);
    st = mdq::board_pose(b, K, obs, true, true, nullptr, &P, nullptr, err, sizeof err);
    std::printf("single tag fronto-parallel 1.5 m: %s (%s)\n", mdq_board_status_name(st), err);
    CHECK(st == MDQ_BOARD_E_AMBIGUOUS, "expected ambiguous, got %s", mdq_board_status_name(st));
}

}  // namespace

int main()
{
    mdq_intrinsics K = camera();
    test_cells();
    test_grid(K);
    test_single(K);
    std::printf("%d passed, %d failed\n", g_pass, g_fail);
    return g_fail ? 1 : 0;
}
