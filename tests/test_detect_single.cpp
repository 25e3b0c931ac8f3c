// test_detect_single - single-tag poses on rendered images with known truth.
//
// Sweep: tag36h11 and tag25h9, tag sizes 40, 80, 160 mm, tag centre at 0.3, 0.5, 0.75, 1.0,
// 1.5 m along the optical axis, tilt 0, 5, 10, 15, 25, 35, 45, 55, 70 deg, two images each
// (random azimuth of the tilt, roll, id and image position), camera
// examples/camera_1280x720.yaml with its distortion. Each image gets its own optics blur
// (0.5-1.3 px), sensor noise (1-4 grey levels), contrast (black 15-60, white 160-240,
// background 60-160) and every other image a JPEG round trip (quality 90). Each runs through
// mdq-detect's pipeline (tagdetect.h: detect, refine, board_pose on undistorted corners,
// default options) and mdq-detect --no-refine (AprilTag's corners).
//
// TOLERANCE (the "1 mm / 0.2 deg per 100 mm of tag size at 0.5 m"), read as
//     tol = (1 mm, 0.2 deg) x (100 mm / tag size) x (distance / 0.5 m),
// on the error of the board origin (the tag's top-left corner, what mdq-detect writes) and
// the rotation angle of R_est^T R_true.
//
// Every image is one of: out of frame (a corner of the black square less than 12 px inside
// the image, or the white ring around it cut by the border: not rendered), not detected (the tag's id not found: the detection rate, not an
// error), refused (any status but ok), good (ok, within tol), bad (ok, outside tol).
// Flipped: bad, and the other IPPE solution is nearer the true rotation than the one given.
//
// REQUIREMENTS
//   R1  mdq-detect, tilt >= 15 deg, tag >= 30 px in the image: >= 95 % of the detected
//       images give a good pose (per family). Tags under 30 px (here only 40 mm at 1.5 m)
//       are the "small tag far away": reported, not required (refusing is right);
//   R1n --no-refine, same images: >= 95 % of the detected images give a pose (not refused;
//       its accuracy is AprilTag's corners' and is reported);
//   R2  both: the truly ambiguous views, fronto-parallel (tilt 0) with the tag under 60 px,
//       are all refused as ambiguous; and mdq-detect gives no bad pose of a small tag far
//       away (under 30 px) at any tilt: refused or within tol;
//   R3  both, every tilt and size: no accepted pose is flipped.
// Also: the wrong-board refusal ("tags 16-35 seen, board has ids 0-15") and the id ranges.
// MDQ_SINGLE_DUMP=1 also writes one CSV line per image and pipeline on stderr.
// Prints the table of docs/vision.md and "N passed, N failed"; exit 0 when all pass.
#include "board.h"
#include "tagdetect.h"
#include "tagrender.h"

#include <apriltag/apriltag.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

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

const char *const kFamilies[] = {"tag36h11", "tag25h9"};
const double kSizes[] = {0.04, 0.08, 0.16};
const double kDists[] = {0.3, 0.5, 0.75, 1.0, 1.5};
const double kTilts[] = {0, 5, 10, 15, 25, 35, 45, 55, 70};
const int kReps = 2;              // images per family, size, distance and tilt
const double kMinTilt = 15;       // R1 applies from this tilt on (deg)
const double kMinTagPx = 30;      // R1: tags at least this wide in the image (px)
const double kAmbiguousPx = 60;   // R2: fronto-parallel tags narrower than this (px)
const double kEdgePx = 12;        // out of frame: a corner closer to the border than this

struct Truth {
    double q[4], t[3];
};

// T_cam_board with the tag centre at (ox, oy, d), the tag normal tilted by tilt_deg about
// the in-plane axis at azimuth az, rolled by roll about its own normal.
Truth pose_at(double s, double d, double tilt_deg, double az, double roll, double ox, double oy)
{
    cv::Matx33d Rt, Rr;
    cv::Rodrigues(cv::Vec3d(std::cos(az), std::sin(az), 0) * (tilt_deg * M_PI / 180), Rt);
    cv::Rodrigues(cv::Vec3d(0, 0, roll), Rr);
    cv::Matx33d R = Rt * Rr;
    cv::Vec3d t = cv::Vec3d(ox, oy, d) - R * cv::Vec3d(s / 2, s / 2, 0);
    cv::Vec3d r;
    cv::Rodrigues(R, r);
    double a = cv::norm(r);
    Truth T;
    T.q[0] = std::cos(a / 2);
    for (int i = 0; i < 3; i++) T.q[i + 1] = a > 0 ? r[i] / a * std::sin(a / 2) : 0;
    for (int i = 0; i < 3; i++) T.t[i] = t[i];
    return T;
}

void errors(const Truth &T, const double q[4], const double t[3], double *t_mm, double *r_deg)
{
    double dt = 0, dot = 0;
    for (int i = 0; i < 3; i++) dt += (t[i] - T.t[i]) * (t[i] - T.t[i]);
    for (int i = 0; i < 4; i++) dot += q[i] * T.q[i];
    *t_mm = std::sqrt(dt) * 1000;
    *r_deg = 2 * std::acos(std::min(1.0, std::fabs(dot))) * 180 / M_PI;
}

enum Outcome { OUT_OF_FRAME, NOT_DETECTED, REFUSED, GOOD, BAD };

struct Rec {
    int fi = 0, si = 0, di = 0, pipe = 0;
    double tilt = 0, wpx = 0;             // tilt deg; the tag's longest side in the image, px
    Outcome out = OUT_OF_FRAME;
    mdq_board_status st = MDQ_BOARD_OK;
    bool flipped = false;
    double t_mm = 0, r_deg = 0, ambiguity = 0;
    bool steep() const { return tilt >= kMinTilt; }
    bool feasible() const { return wpx >= kMinTagPx; }
    bool detected() const { return out != OUT_OF_FRAME && out != NOT_DETECTED; }
    bool ambiguous_view() const { return tilt == 0 && out != OUT_OF_FRAME && wpx < kAmbiguousPx; }
};

struct Pipeline {
    const char *name;
    bool refine;
};
const Pipeline kPipes[] = {{"mdq-detect", true}, {"--no-refine", false}};

void run_sweep(const mdq_intrinsics &K, std::vector<Rec> *recs)
{
    int fam_wab[2] = {8, 7}, fam_out[2] = {1, 1};
    std::mt19937_64 rng(20261211);
    std::uniform_real_distribution<double> U(0, 1);
    const bool dump = std::getenv("MDQ_SINGLE_DUMP") != nullptr;
    int image = 0;
    for (int fi = 0; fi < 2; fi++) {
        mdq::TagDetector det;
        std::string e;
        CHECK(det.init(kFamilies[fi], mdq::DetectOptions(), &e), "%s", e.c_str());
        apriltag_family *fam = mdq::family_create(kFamilies[fi]);
        int ncodes = fam ? static_cast<int>(fam->ncodes) : 1;
        fam_wab[fi] = fam ? fam->width_at_border : 8;
        fam_out[fi] = fam ? (fam->total_width - fam->width_at_border) / 2 : 1;
        mdq::family_destroy(kFamilies[fi], fam);
        for (int si = 0; si < 3; si++)
            for (int di = 0; di < 5; di++)
                for (double tilt : kTilts)
                    for (int rep = 0; rep < kReps; rep++, image++) {
                        double s = kSizes[si], d = kDists[di];
                        mdq_board b;
                        std::memset(&b, 0, sizeof b);
                        std::snprintf(b.family, sizeof b.family, "%s", kFamilies[fi]);
                        b.first_id = static_cast<int>(U(rng) * ncodes) % ncodes;
                        b.cols = b.rows = 1;
                        b.tag_size = s;
                        b.tag_spacing = 0.3;
                        double az = 2 * M_PI * U(rng), roll = 2 * M_PI * U(rng);
                        double ox = (U(rng) - 0.5) * 0.5 * d * K.width / K.K[0] / 2;
                        double oy = (U(rng) - 0.5) * 0.5 * d * K.height / K.K[4] / 2;
                        Truth T = pose_at(s, d, tilt, az, roll, ox, oy);
                        mdq::CameraRenderOptions ro;
                        ro.blur_sigma_px = 0.5 + 0.8 * U(rng);
                        ro.noise_sigma = 1 + 3 * U(rng);
                        ro.black = 15 + 45 * U(rng);
                        ro.white = 160 + 80 * U(rng);
                        ro.background = 60 + 100 * U(rng);
                        ro.seed = rng();
                        bool jpeg = image % 2;
                        double tol = (0.1 / s) * (d / 0.5), tol_t = 1.0 * tol, tol_r = 0.2 * tol;

                        // In frame: the black square's corners kEdgePx inside the image and
                        // the white ring around it (one cell) inside too.
                        double obj[8][3], px[8][2], z[8];
                        mdq_board_tag_corners(&b, b.first_id, obj);
                        double cell = s / (fam_wab[fi]), ring = cell * fam_out[fi];
                        for (int j = 0; j < 4; j++) {
                            obj[4 + j][0] = obj[j][0] + (obj[j][0] > s / 2 ? ring : -ring);
                            obj[4 + j][1] = obj[j][1] + (obj[j][1] > s / 2 ? ring : -ring);
                            obj[4 + j][2] = 0;
                        }
                        mdq_board_project(&K, T.q, T.t, obj, 8, px, z);
                        bool in = true;
                        double wpx = 0;
                        for (int j = 0; j < 8; j++) {
                            double m = j < 4 ? kEdgePx : 0;
                            in = in && z[j] > 0 && px[j][0] >= m && px[j][0] <= K.width - 1 - m &&
                                 px[j][1] >= m && px[j][1] <= K.height - 1 - m;
                        }
                        for (int j = 0; j < 4; j++)
                            wpx = std::max(wpx, std::hypot(px[j][0] - px[(j + 1) % 4][0],
                                                           px[j][1] - px[(j + 1) % 4][1]));
                        Rec r[2];
                        for (int pi = 0; pi < 2; pi++) {
                            r[pi].fi = fi;
                            r[pi].si = si;
                            r[pi].di = di;
                            r[pi].pipe = pi;
                            r[pi].tilt = tilt;
                            r[pi].wpx = wpx;
                        }
                        if (in) {
                            mdq::BoardPattern pat;
                            CHECK(pat.init(b, &e), "%s", e.c_str());
                            ro.roi = mdq::paper_roi(pat, K, T.q, T.t);
                            cv::Mat img = mdq::render_camera_image(pat, K, T.q, T.t, ro);
                            if (jpeg) {
                                std::vector<uint8_t> buf;
                                cv::imencode(".jpg", img, buf, {cv::IMWRITE_JPEG_QUALITY, 90});
                                img = cv::imdecode(buf, cv::IMREAD_GRAYSCALE);
                            }
                            std::vector<mdq::TagObs> raw = det.detect(img, K);
                            bool found = false;
                            for (const auto &o : raw) found = found || o.id == b.first_id;
                            for (int pi = 0; pi < 2; pi++) {
                                Rec &q = r[pi];
                                if (!found) {
                                    q.out = NOT_DETECTED;
                                    if (dump)
                                        std::fprintf(stderr, "DUMP,%s,%s,%.0f,%.2f,%.0f,%.1f,%d,"
                                                     "not_detected\n", kFamilies[fi],
                                                     kPipes[pi].name, s * 1000, d, tilt, wpx,
                                                     jpeg);
                                    continue;
                                }
                                std::vector<mdq::TagObs> obs = raw;
                                if (kPipes[pi].refine)
                                    for (auto &o : obs) det.refine(img, K, &o);
                                mdq_board_pose P;
                                std::memset(&P, 0, sizeof P);
                                char err[256];
                                q.st = mdq::board_pose(b, K, obs, true, true, nullptr, &P,
                                                       nullptr, err, sizeof err);
                                q.ambiguity = P.ambiguity;  // also filled when ambiguous
                                double at, ar;
                                errors(T, P.q, P.t, &q.t_mm, &q.r_deg);
                                errors(T, P.alt_q, P.alt_t, &at, &ar);
                                if (q.st != MDQ_BOARD_OK) q.out = REFUSED;
                                else if (q.t_mm <= tol_t && q.r_deg <= tol_r) q.out = GOOD;
                                else q.out = BAD;
                                q.flipped = q.out == BAD && ar < q.r_deg;
                                if (q.out == BAD)
                                    std::printf("%s (%s): %s %.0f mm %.2f m tilt %.0f: %.2f mm "
                                                "%.3f deg (tol %.2f mm %.3f deg), ambiguity "
                                                "%.2f, other solution %.3f deg off\n",
                                                q.flipped ? "flipped" : "bad", kPipes[pi].name,
                                                kFamilies[fi], s * 1000, d, tilt, q.t_mm,
                                                q.r_deg, tol_t, tol_r, q.ambiguity, ar);
                                if (dump)
                                    std::fprintf(stderr,
                                                 "DUMP,%s,%s,%.0f,%.2f,%.0f,%.1f,%d,%s,%.4f,"
                                                 "%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f\n",
                                                 kFamilies[fi], kPipes[pi].name, s * 1000, d,
                                                 tilt, wpx, jpeg, mdq_board_status_name(q.st),
                                                 P.ambiguity, P.best_rms_px, P.alt_rms_px,
                                                 q.t_mm, q.r_deg, at, ar, tol_t, tol_r);
                            }
                        }
                        recs->push_back(r[0]);
                        recs->push_back(r[1]);
                    }
    }
}

template <class F> int count(const std::vector<Rec> &v, F f)
{
    int n = 0;
    for (const Rec &r : v) n += f(r) ? 1 : 0;
    return n;
}

double median_of(const std::vector<Rec> &v, double Rec::*m, bool (*keep)(const Rec &), int si,
                 int di)
{
    std::vector<double> x;
    for (const Rec &r : v)
        if (r.pipe == 0 && r.si == si && r.di == di && keep(r)) x.push_back(r.*m);
    if (x.empty()) return NAN;
    std::nth_element(x.begin(), x.begin() + x.size() / 2, x.end());
    return x[x.size() / 2];
}

bool steep_good(const Rec &r) { return r.steep() && r.out == GOOD; }

void report(const std::vector<Rec> &v, const mdq_intrinsics &K)
{
    std::printf("\nmdq-detect, both families, %d images per size / distance / tilt:\n"
                "| tag mm | distance m | tag px | tol mm / deg | tilt >= 15: detected | good "
                "| refused | bad | median t mm / rot deg | tilt 0-10: detected | refused "
                "(ambiguous) | good | bad |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
                2 * kReps);
    for (int si = 0; si < 3; si++)
        for (int di = 0; di < 5; di++) {
            auto bin = [&](const Rec &r) { return r.pipe == 0 && r.si == si && r.di == di; };
            auto st = [&](const Rec &r) { return bin(r) && r.steep(); };
            auto fl = [&](const Rec &r) { return bin(r) && !r.steep(); };
            double tol = (0.1 / kSizes[si]) * (kDists[di] / 0.5);
            int inf = count(v, [&](const Rec &r) { return st(r) && r.out != OUT_OF_FRAME; });
            int det = count(v, [&](const Rec &r) { return st(r) && r.detected(); });
            std::printf("| %.0f | %.2f | %.0f | %.2f / %.3f | %d/%d | %d | %d | %d | %.3f / "
                        "%.3f | %d | %d (%d) | %d | %d |\n",
                        kSizes[si] * 1000, kDists[di], K.K[0] * kSizes[si] / kDists[di], tol,
                        0.2 * tol, det, inf,
                        count(v, [&](const Rec &r) { return st(r) && r.out == GOOD; }),
                        count(v, [&](const Rec &r) { return st(r) && r.out == REFUSED; }),
                        count(v, [&](const Rec &r) { return st(r) && r.out == BAD; }),
                        median_of(v, &Rec::t_mm, steep_good, si, di),
                        median_of(v, &Rec::r_deg, steep_good, si, di),
                        count(v, [&](const Rec &r) { return fl(r) && r.detected(); }),
                        count(v, [&](const Rec &r) { return fl(r) && r.out == REFUSED; }),
                        count(v, [&](const Rec &r) {
                            return fl(r) && r.st == MDQ_BOARD_E_AMBIGUOUS && r.detected();
                        }),
                        count(v, [&](const Rec &r) { return fl(r) && r.out == GOOD; }),
                        count(v, [&](const Rec &r) { return fl(r) && r.out == BAD; }));
        }
    std::printf("\n");
}

void check(const std::vector<Rec> &v)
{
    for (int pi = 0; pi < 2; pi++) {
        for (int fi = 0; fi < 2; fi++) {
            auto set = [&](const Rec &r) { return r.pipe == pi && r.fi == fi && r.steep(); };
            auto feas = [&](const Rec &r) { return set(r) && r.feasible(); };
            int inf = count(v, [&](const Rec &r) { return set(r) && r.out != OUT_OF_FRAME; });
            int det = count(v, [&](const Rec &r) { return set(r) && r.detected(); });
            int fdet = count(v, [&](const Rec &r) { return feas(r) && r.detected(); });
            int fgood = count(v, [&](const Rec &r) { return feas(r) && r.out == GOOD; });
            int fref = count(v, [&](const Rec &r) { return feas(r) && r.out == REFUSED; });
            int fbad = count(v, [&](const Rec &r) { return feas(r) && r.out == BAD; });
            auto small = [&](const Rec &r) { return set(r) && !r.feasible(); };
            std::printf("%s %s, tilt >= %.0f: %d in frame, %d detected (%.1f %%). Tags >= %.0f "
                        "px: %d detected, %d good (%.1f %%), %d refused, %d bad. Under %.0f px: "
                        "%d of %d detected, %d good, %d refused, %d bad. All detected: %.1f %% "
                        "good\n", kPipes[pi].name, kFamilies[fi], kMinTilt, inf, det,
                        100.0 * det / std::max(1, inf), kMinTagPx, fdet, fgood,
                        100.0 * fgood / std::max(1, fdet), fref, fbad, kMinTagPx,
                        count(v, [&](const Rec &r) { return small(r) && r.detected(); }),
                        count(v, [&](const Rec &r) { return small(r) && r.out != OUT_OF_FRAME; }),
                        count(v, [&](const Rec &r) { return small(r) && r.out == GOOD; }),
                        count(v, [&](const Rec &r) { return small(r) && r.out == REFUSED; }),
                        count(v, [&](const Rec &r) { return small(r) && r.out == BAD; }),
                        100.0 * count(v, [&](const Rec &r) { return set(r) && r.out == GOOD; }) /
                            std::max(1, det));
            if (pi == 0)
                CHECK(fgood >= 0.95 * fdet, "R1 %s: %d good of %d detected (%.1f %% < 95 %%)",
                      kFamilies[fi], fgood, fdet, 100.0 * fgood / std::max(1, fdet));
            else
                CHECK(fdet - fref >= 0.95 * fdet, "R1n %s: %d refused of %d detected",
                      kFamilies[fi], fref, fdet);
        }
        auto amb = [&](const Rec &r) { return r.pipe == pi && r.ambiguous_view(); };
        int adet = count(v, [&](const Rec &r) { return amb(r) && r.detected(); });
        int aref = count(v, [&](const Rec &r) { return amb(r) && r.st == MDQ_BOARD_E_AMBIGUOUS; });
        std::printf("%s, fronto-parallel under %.0f px: %d in frame, %d detected, %d refused as "
                    "ambiguous\n", kPipes[pi].name, kAmbiguousPx, count(v, amb), adet, aref);
        CHECK(adet > 0 && aref == adet, "R2 %s: %d of %d detected ambiguous views refused",
              kPipes[pi].name, aref, adet);
        auto small = [&](const Rec &r) { return r.pipe == pi && !r.feasible(); };
        int sdet = count(v, [&](const Rec &r) { return small(r) && r.detected(); });
        int sref = count(v, [&](const Rec &r) { return small(r) && r.out == REFUSED; });
        int sbad = count(v, [&](const Rec &r) { return small(r) && r.out == BAD; });
        std::printf("%s, tags under %.0f px, all tilts: %d in frame, %d detected, %d refused, "
                    "%d bad\n", kPipes[pi].name, kMinTagPx,
                    count(v, [&](const Rec &r) { return small(r) && r.out != OUT_OF_FRAME; }),
                    sdet, sref, sbad);
        if (pi == 0) CHECK(sbad == 0, "R2 %s: %d bad poses of tags under %.0f px",
                           kPipes[pi].name, sbad, kMinTagPx);
        int flipped = count(v, [&](const Rec &r) { return r.pipe == pi && r.flipped; });
        int accepted = count(v, [&](const Rec &r) {
            return r.pipe == pi && (r.out == GOOD || r.out == BAD);
        });
        std::printf("%s, all tilts: %d poses given, %d flipped\n", kPipes[pi].name, accepted,
                    flipped);
        CHECK(flipped == 0, "R3 %s: %d accepted poses are flipped", kPipes[pi].name, flipped);
    }
}

// The wrong-board refusal names what was seen (the example), and the id ranges.
void test_wrong_board()
{
    mdq_board b;
    std::memset(&b, 0, sizeof b);
    std::snprintf(b.family, sizeof b.family, "tag36h11");
    b.cols = b.rows = 4;
    b.tag_size = 0.04;
    b.tag_spacing = 0.3;
    mdq_intrinsics K;
    std::memset(&K, 0, sizeof K);
    K.K[0] = K.K[4] = 900;
    K.K[2] = 640;
    K.K[5] = 360;
    K.K[8] = 1;
    K.width = 1280;
    K.height = 720;
    std::vector<mdq_board_tag_obs> obs(20);
    for (int i = 0; i < 20; i++) {
        obs[i].id = 35 - i;  // any order
        for (int j = 0; j < 4; j++) {
            obs[i].corners[j][0] = 100 + 30 * i + (j == 1 || j == 2 ? 20 : 0);
            obs[i].corners[j][1] = 300 + (j < 2 ? 20 : 0);
        }
    }
    mdq_board_pose P;
    char err[256] = "";
    mdq_board_status st = mdq_board_estimate_pose(&b, &K, obs.data(), 20, nullptr, &P, err,
                                                  sizeof err);
    CHECK(st == MDQ_BOARD_E_NO_TAGS && std::strcmp(err, "tags 16-35 seen, board has ids 0-15") == 0,
          "%s: '%s'", mdq_board_status_name(st), err);
    b.cols = b.rows = 1;
    b.first_id = 10;
    st = mdq_board_estimate_pose(&b, &K, obs.data(), 1, nullptr, &P, err, sizeof err);
    CHECK(std::strcmp(err, "tag 35 seen, board has id 10") == 0, "'%s'", err);
    const int ids[] = {7, 3, 16, 17, 18, 3, 40, 20, 19};
    char out[64];
    CHECK(mdq_board_format_ids(ids, 9, out, sizeof out) == 8 &&
              std::strcmp(out, "3, 7, 16-20, 40") == 0, "'%s'", out);
    int many[40];
    for (int i = 0; i < 40; i++) many[i] = 2 * i;
    mdq_board_format_ids(many, 40, out, sizeof out);
    CHECK(std::strcmp(out, "0, 2, 4, 6, 8, 10, 12, 14, ...") == 0, "'%s'", out);
    CHECK(mdq_board_format_ids(many, 40, out, 5) == 40 && std::strcmp(out, "0, 2") == 0,
          "'%s'", out);
}

}  // namespace

int main()
{
    test_wrong_board();
    mdq_intrinsics K;
    char err[256];
    if (mdq_board_intrinsics_load(MDQ_SOURCE_DIR "/examples/camera_1280x720.yaml", &K, err,
                                  sizeof err) != MDQ_BOARD_OK) {
        std::printf("FAIL: %s\n", err);
        return 1;
    }
    std::vector<Rec> recs;
    run_sweep(K, &recs);
    report(recs, K);
    check(recs);
    std::printf("%d passed, %d failed\n", g_pass, g_fail);
    return g_fail ? 1 : 0;
}
