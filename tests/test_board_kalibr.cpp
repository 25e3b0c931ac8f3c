// test_board_kalibr - Kalibr's aprilgrid: layout kalibr against Kalibr's own
// definition, written here again from ethz-asl/kalibr and independent of drivers/vision:
//   kalibr_create_target_pdf: tag id = nx*y + x at (x, y)*(1 + tagSpacing)*tagSize, PyX's y
//     up (tag 0 bottom left); a black border of borderBits = 2 cells of tagSize/(6 + 2*2);
//     bit (i, j) black when !(code & 1 << 6i + j), the matrix turned 180 deg (np.rot90(m,
//     2)), cell (i, j) drawn at x = (j + 2) cells, y = (1 + 6 - i) cells; black squares of
//     side tagSpacing*tagSize at the four corners of every tag;
//   GridCalibrationTargetAprilgrid::createGridPoints: point (r, c) of the 2*rows x 2*cols
//     grid at x = (c/2)(1 + spacing)size + (c%2)size, y likewise (the target frame); a tag's
//     detector corners 0..3 go to points base, base+1, base+cols2+1, base+cols2.
// The codes are Kalibr's (the AprilTags C++ library's) tag36h11 table, ids 0..19.
//
// Checked: (1) corners = Kalibr's grid points; (2) mdq's board pattern and the sheet
// mdq-board prints (PNG and PDF share it) equal Kalibr's drawing pixel for pixel; (3)
// camera images rendered from Kalibr's drawing are detected (mdq's detector with the
// 2-cell border) and the pose is Kalibr's T_cam_target within tolerance, also from a single
// tag; the shipped 1-cell family finds none of them; with the tags a plain detection finds
// blotted out, the grown-white seed still finds the others; (4) the YAML: "kalibr:FILE" for a
// Kalibr target file as Kalibr writes it, the layout / blackTagBorder keys and their errors.
// With an argument DIR it also writes DIR/kalibr_<i>.png and DIR/truth.csv for the CLI test.
#include "board.h"
#include "kalibrgrid.h"
#include "tagdetect.h"
#include "tagrender.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

static int g_fail = 0, g_pass = 0;
#define CHECK(c)                                                                   \
    do {                                                                           \
        if (c) g_pass++;                                                           \
        else {                                                                     \
            g_fail++;                                                              \
            std::fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #c); \
        }                                                                          \
    } while (0)

namespace {

const uint64_t kKalibrT36h11[20] = {
    0xd5d628584ULL, 0xd97f18b49ULL, 0xdd280910eULL, 0xe479e9c98ULL, 0xebcbca822ULL,
    0xf31dab3acULL, 0x056a5d085ULL, 0x10652e1d4ULL, 0x22b1dfeadULL, 0x265ad0472ULL,
    0x34fe91b86ULL, 0x3ff962cd5ULL, 0x43a25329aULL, 0x474b4385fULL, 0x4e9d243e9ULL,
    0x5246149aeULL, 0x5997f5538ULL, 0x683bb6c4cULL, 0x6be4a7211ULL, 0x7e3158eeaULL};

struct KRect { double x0, y0, x1, y1; };  // Kalibr's target frame (y up), metres

// Every black rectangle kalibr_create_target_pdf fills, in its order.
std::vector<KRect> kalibr_drawing(int nx, int ny, double size, double spacing)
{
    std::vector<KRect> r;
    const int sqrtBits = 6, borderBits = 2;
    double bit = size / (sqrtBits + borderBits * 2), border = borderBits * bit;
    for (int y = 0; y < ny; y++)
        for (int x = 0; x < nx; x++) {
            int id = nx * y + x;
            double xp = x * (1 + spacing) * size, yp = y * (1 + spacing) * size;
            r.push_back({xp, yp, xp + size, yp + border});                       // bottom
            r.push_back({xp, yp + size - border, xp + size, yp + size});         // top
            r.push_back({xp + size - border, yp, xp + size, yp + size});         // right
            r.push_back({xp, yp, xp + border, yp + size});                       // left
            int m[6][6], rot[6][6];
            for (int i = 0; i < 6; i++)
                for (int j = 0; j < 6; j++)
                    m[i][j] = !(kKalibrT36h11[id] & (1ULL << (sqrtBits * i + j)));
            for (int i = 0; i < 6; i++)
                for (int j = 0; j < 6; j++) rot[i][j] = m[5 - i][5 - j];  // np.rot90(m, 2)
            for (int i = 0; i < 6; i++)
                for (int j = 0; j < 6; j++)
                    if (rot[i][j]) {
                        double bx = xp + (j + borderBits) * bit;
                        double by = yp + ((borderBits - 1) + sqrtBits - i) * bit;
                        r.push_back({bx, by, bx + bit, by + bit});
                    }
            double g = spacing * size;  // symmCorners
            const double c[4][2] = {{xp - g, yp - g}, {xp + size, yp - g}, {xp + size, yp + size},
                                    {xp - g, yp + size}};
            for (const auto &p : c) r.push_back({p[0], p[1], p[0] + g, p[1] + g});
        }
    return r;
}

// Kalibr's drawing rasterised: pixel (c, r) (r counted DOWN from the top y = y_top) is
// black when its centre lies in a rectangle. res metres per pixel.
struct Raster {
    double x_left, y_top, res;
    int w, h;
    std::vector<uint8_t> ink;  // 1 black
    int at(double x, double y) const
    {
        int c = static_cast<int>(std::floor((x - x_left) / res));
        int r = static_cast<int>(std::floor((y_top - y) / res));
        if (c < 0 || r < 0 || c >= w || r >= h) return 0;
        return ink[static_cast<size_t>(r) * w + c];
    }
};

Raster rasterise(const std::vector<KRect> &rects, double x_left, double x_right, double y_bottom,
                 double y_top, double res)
{
    Raster R{x_left, y_top, res, static_cast<int>(std::lround((x_right - x_left) / res)),
             static_cast<int>(std::lround((y_top - y_bottom) / res)), {}};
    R.ink.assign(static_cast<size_t>(R.w) * R.h, 0);
    for (const auto &k : rects) {
        int c0 = static_cast<int>(std::ceil((k.x0 - x_left) / res - 0.5));
        int c1 = static_cast<int>(std::ceil((k.x1 - x_left) / res - 0.5));
        int r0 = static_cast<int>(std::ceil((y_top - k.y1) / res - 0.5));
        int r1 = static_cast<int>(std::ceil((y_top - k.y0) / res - 0.5));
        for (int r = std::max(0, r0); r < std::min(R.h, r1); r++)
            for (int c = std::max(0, c0); c < std::min(R.w, c1); c++)
                R.ink[static_cast<size_t>(r) * R.w + c] = 1;
    }
    return R;
}

cv::Matx33d q_to_R(const double q[4])
{
    double w = q[0], x = q[1], y = q[2], z = q[3];
    return cv::Matx33d(1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
                       2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                       2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y));
}

void R_to_q(const cv::Matx33d &R, double q[4])
{
    cv::Vec3d r;
    cv::Rodrigues(R, r);
    double a = cv::norm(r);
    cv::Vec3d ax = a > 1e-15 ? r / a : cv::Vec3d(1, 0, 0);
    q[0] = std::cos(a / 2);
    for (int i = 0; i < 3; i++) q[i + 1] = ax[i] * std::sin(a / 2);
}

double angle_deg(const cv::Matx33d &A, const cv::Matx33d &B)
{
    cv::Matx33d D = A.t() * B;
    double c = (D(0, 0) + D(1, 1) + D(2, 2) - 1) / 2;
    return std::acos(std::max(-1.0, std::min(1.0, c))) * 180 / M_PI;
}

// Camera image of Kalibr's drawing (pinhole, no distortion), T_cam_target in Kalibr's frame:
// 4x4 samples per pixel on paper white 220 / ink 30 / background 110, blur 0.7 px, noise 1.5.
cv::Mat camera_image(const Raster &ink, const mdq_intrinsics &K, const cv::Matx33d &R,
                     const cv::Vec3d &t, double paper[4], uint64_t seed)
{
    cv::Mat acc(K.height, K.width, CV_64F);
    const cv::Vec3d n(R(0, 2), R(1, 2), R(2, 2));
    const double dpl = n.dot(t);
    const int ss = 4;
    cv::parallel_for_(cv::Range(0, K.height), [&](const cv::Range &rg) {
        for (int v = rg.start; v < rg.end; v++)
            for (int u = 0; u < K.width; u++) {
                double sum = 0;
                for (int a = 0; a < ss; a++)
                    for (int b = 0; b < ss; b++) {
                        double px = u - 0.5 + (b + 0.5) / ss, py = v - 0.5 + (a + 0.5) / ss;
                        cv::Vec3d ray((px - K.K[2]) / K.K[0], (py - K.K[5]) / K.K[4], 1);
                        double lam = dpl / n.dot(ray);
                        cv::Vec3d P = R.t() * (lam * ray - t);
                        double val = 110;
                        if (lam > 0 && P[0] >= paper[0] && P[0] < paper[1] && P[1] >= paper[2] &&
                            P[1] < paper[3])
                            val = ink.at(P[0], P[1]) ? 30 : 220;
                        sum += val;
                    }
                acc.at<double>(v, u) = sum / (ss * ss);
            }
    });
    cv::GaussianBlur(acc, acc, cv::Size(0, 0), 0.7);
    cv::Mat noise(acc.size(), CV_64F);
    cv::RNG rng(seed);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, 1.5);
    acc += noise;
    cv::Mat out;
    acc.convertTo(out, CV_8U);
    return out;
}

std::string write_tmp(const std::string &name, const std::string &text)
{
    std::string p = "/tmp/test_board_kalibr_" + std::to_string(getpid()) + "_" + name;
    FILE *f = std::fopen(p.c_str(), "w");
    if (!f) return p;
    std::fputs(text.c_str(), f);
    std::fclose(f);
    return p;
}

}  // namespace

int main(int argc, char **argv)
{
    const char *out_dir = argc > 1 ? argv[1] : nullptr;
    char err[256];
    mdq_board b;
    CHECK(mdq_board_load(MDQ_SOURCE_DIR "/examples/board_kalibr_a4.yaml", &b, err, sizeof err) ==
          MDQ_BOARD_OK);
    CHECK(b.layout == MDQ_BOARD_LAYOUT_KALIBR && b.black_border == 2 && b.first_id == 0);
    CHECK(b.cols * b.rows <= 20);
    const int nx = b.cols, ny = b.rows;
    const double s = b.tag_size, sp = b.tag_spacing, g = s * sp, p = s * (1 + sp);

    // (1) corners: Kalibr's grid points, in its detector's corner order.
    {
        const int cols2 = 2 * nx;
        double maxd = 0;
        for (int id = 0; id < nx * ny; id++) {
            int base = (id / (cols2 / 2)) * cols2 * 2 + (id % (cols2 / 2)) * 2;
            const int idx[4] = {base, base + 1, base + cols2 + 1, base + cols2};
            double obj[4][3];
            CHECK(mdq_board_tag_corners(&b, id, obj) == MDQ_BOARD_OK);
            for (int j = 0; j < 4; j++) {
                int r = idx[j] / cols2, c = idx[j] % cols2;
                double x = (c / 2) * (1 + sp) * s + (c % 2) * s;
                double y = (r / 2) * (1 + sp) * s + (r % 2) * s;
                maxd = std::max(maxd, std::hypot(obj[j][0] - x, obj[j][1] - y) + std::fabs(obj[j][2]));
            }
        }
        std::printf("corners vs Kalibr's grid points: max difference %.3g m\n", maxd);
        CHECK(maxd < 1e-12);
    }

    // (2) the printed pattern, pixel for pixel at 0.05 mm.
    std::vector<KRect> drawing = kalibr_drawing(nx, ny, s, sp);
    const double res = 5e-5;
    // The extent (tags and corner squares) and 1 mm of the white around it.
    const double xl = -g - 0.001, xr = (nx - 1) * p + s + g + 0.001;
    const double yb = -g - 0.001, yt = (ny - 1) * p + s + g + 0.001;
    Raster ink = rasterise(drawing, xl, xr, yb, yt, res);
    mdq::BoardPattern pat;
    std::string e;
    CHECK(pat.init(b, &e));
    {
        long diff = 0, black = 0;
        for (int r = 0; r < ink.h; r++)
            for (int c = 0; c < ink.w; c++) {
                double x = xl + (c + 0.5) * res, y = yt - (r + 0.5) * res;
                int k = ink.ink[static_cast<size_t>(r) * ink.w + c];
                int m = pat.sample(x, y, 1.0) < 0.5;
                black += k;
                diff += k != m;
            }
        std::printf("board pattern vs Kalibr's drawing: %ld of %ld px differ (%ld black)\n", diff,
                    static_cast<long>(ink.w) * ink.h, black);
        CHECK(black > 0 && diff == 0);
        // The sheet mdq-board prints (PNG and PDF draw the same items), at 508 dpi = 0.05 mm.
        mdq::Sheet sh;
        CHECK(mdq::make_sheet(pat, "a4", "test", &sh, &e));
        cv::Mat img = mdq::render_sheet_image(sh, 0.0254 / res);
        long sdiff = 0, sblack = 0;
        for (int r = 0; r < img.rows; r++)
            for (int c = 0; c < img.cols; c++) {
                double x = (c + 0.5) * res - sh.board_origin[0];
                double y = sh.board_origin[1] - (r + 0.5) * res;
                if (x < xl || x >= xr || y < yb || y >= yt) continue;
                cv::Vec3b v = img.at<cv::Vec3b>(r, c);
                int m = v[0] < 128 && v[1] < 128 && v[2] < 128;
                sblack += m;
                sdiff += m != ink.at(x, y);
            }
        std::printf("a4 sheet vs Kalibr's drawing: %ld px differ (%ld black)\n", sdiff, sblack);
        CHECK(sblack > 0 && sdiff == 0);
    }

    // (3) images of Kalibr's drawing: detection and T_cam_target in Kalibr's frame.
    mdq_intrinsics K{};
    K.K[0] = K.K[4] = 1000;
    K.K[2] = 639.5;
    K.K[5] = 479.5;
    K.K[8] = 1;
    K.width = 1280;
    K.height = 960;
    mdq::TagDetector det, det_plain;
    mdq::DetectOptions dopt;
    dopt.black_border = b.black_border;
    CHECK(det.init(b.family, dopt, &e));
    CHECK(det_plain.init(b.family, mdq::DetectOptions(), &e));
    double paper[4] = {xl - 0.007, xr + 0.007, yb - 0.007, yt + 0.007};  // 8 mm of white
    std::mt19937_64 rng(12);
    std::uniform_real_distribution<double> U(-1, 1);
    const cv::Vec3d centre((nx - 1) * p / 2 + s / 2, (ny - 1) * p / 2 + s / 2, 0);
    FILE *truth = out_dir ? std::fopen((std::string(out_dir) + "/truth.csv").c_str(), "w") : nullptr;
    if (truth) std::fprintf(truth, "image,x_mm,y_mm,z_mm,qw,qx,qy,qz\n");
    double worst_rot = 0, worst_t = 0, worst_single_rot = 0, worst_single_t = 0;
    int min_tags = 1 << 30, plain_found = 0;
    const int nimg = 5;
    for (int i = 0; i < nimg; i++) {
        // The camera looks at the printed side: Kalibr's z points back at it (R = tilt * Rx(pi)).
        double tilt = (10 + 25 * (0.5 + 0.5 * U(rng))) * M_PI / 180, az = M_PI * U(rng);
        cv::Matx33d Rt, Rz;
        cv::Rodrigues(cv::Vec3d(std::cos(az), std::sin(az), 0) * tilt, Rt);
        cv::Rodrigues(cv::Vec3d(0, 0, 0.6 * U(rng)), Rz);
        cv::Matx33d R = Rt * cv::Matx33d(1, 0, 0, 0, -1, 0, 0, 0, -1) * Rz;
        cv::Vec3d C(0.03 * U(rng), 0.02 * U(rng), 0.42 + 0.08 * (0.5 + 0.5 * U(rng)));
        cv::Vec3d t = C - R * centre;
        cv::Mat img = camera_image(ink, K, R, t, paper, 50 + i);
        if (out_dir) {
            std::string name = "kalibr_" + std::to_string(i) + ".png";
            cv::imwrite(std::string(out_dir) + "/" + name, img);
            double q[4];
            R_to_q(R, q);
            if (truth)
                std::fprintf(truth, "%s,%.6f,%.6f,%.6f,%.12f,%.12f,%.12f,%.12f\n", name.c_str(),
                             t[0] * 1000, t[1] * 1000, t[2] * 1000, q[0], q[1], q[2], q[3]);
        }
        int single_pass = static_cast<int>(det.detect(img, K).size());
        std::vector<mdq::TagObs> obs = mdq::detect_board_tags(det, b, img, K);
        {
            // The seed from the grown-white copy: blot (paper white) every tag one plain
            // detection finds until it finds none; the others must still come out.
            cv::Mat blot = img.clone();
            int blotted = 0;
            for (int round = 0; round < 4; round++) {
                std::vector<mdq::TagObs> plain = det.detect(blot, K);
                if (plain.empty()) break;
                for (const auto &o : plain) {
                    std::vector<cv::Point> poly;
                    for (int j = 0; j < 4; j++) // grown by 20 % about the centre
                        poly.emplace_back(
                            static_cast<int>(o.center[0] + 1.2 * (o.corners[j][0] - o.center[0])),
                            static_cast<int>(o.center[1] + 1.2 * (o.corners[j][1] - o.center[1])));
                    cv::fillConvexPoly(blot, poly, cv::Scalar(220));
                    blotted++;
                }
            }
            int plain_after = static_cast<int>(det.detect(blot, K).size());
            int seeded = static_cast<int>(mdq::detect_board_tags(det, b, blot, K).size());
            std::printf("image %d, %d tags blotted: plain detection %d, detect_board_tags %d\n", i,
                        blotted, plain_after, seeded);
            CHECK(plain_after == 0 && seeded >= nx * ny - blotted - 2);
        }
        for (auto &o : obs) det.refine(img, K, &o);
        plain_found += static_cast<int>(det_plain.detect(img, K).size());
        min_tags = std::min(min_tags, static_cast<int>(obs.size()));
        std::printf("image %d: %zu tags (one plain detection: %d)\n", i, obs.size(), single_pass);
        mdq_board_pose pose;
        std::vector<int> used;
        mdq_board_status st =
            mdq::board_pose(b, K, obs, true, true, nullptr, &pose, &used, err, sizeof err);
        CHECK(st == MDQ_BOARD_OK);
        if (st != MDQ_BOARD_OK) {
            std::fprintf(stderr, "image %d: %s\n", i, err);
            continue;
        }
        double dr = angle_deg(q_to_R(pose.q), R);
        double dt = cv::norm(cv::Vec3d(pose.t[0], pose.t[1], pose.t[2]) - t) * 1000;
        worst_rot = std::max(worst_rot, dr);
        worst_t = std::max(worst_t, dt);
        // One tag alone (the single-tag IPPE path, Kalibr's tag frame turned to the board's).
        const mdq::TagObs *one = nullptr;
        for (const auto &o : obs)
            if (!one || std::fabs(o.center[0] - 640) + std::fabs(o.center[1] - 480) <
                            std::fabs(one->center[0] - 640) + std::fabs(one->center[1] - 480))
                one = &o;
        if (one) {
            std::vector<mdq::TagObs> single = {*one};
            mdq_board_pose_options po;
            mdq_board_pose_options_default(&po);
            po.max_ambiguity = 1.0;  // the geometry is under test here, not the refusal
            st = mdq::board_pose(b, K, single, true, false, &po, &pose, nullptr, err, sizeof err);
            CHECK(st == MDQ_BOARD_OK);
            if (st == MDQ_BOARD_OK) {
                worst_single_rot = std::max(worst_single_rot, angle_deg(q_to_R(pose.q), R));
                worst_single_t = std::max(
                    worst_single_t, cv::norm(cv::Vec3d(pose.t[0], pose.t[1], pose.t[2]) - t) * 1000);
            }
        }
    }
    if (truth) std::fclose(truth);
    std::printf("%d images of Kalibr's drawing: >= %d of %d tags found, T_cam_target error "
                "<= %.3f deg, %.3f mm; single tag <= %.2f deg, %.2f mm; 1-cell family found "
                "%d tags\n",
                nimg, min_tags, nx * ny, worst_rot, worst_t, worst_single_rot, worst_single_t,
                plain_found);
    CHECK(min_tags >= nx * ny - 2);
    CHECK(worst_rot < 0.05 && worst_t < 0.1);  // measured 0.012 deg, 0.012 mm
    CHECK(worst_single_rot < 1.0 && worst_single_t < 2.0);  // measured 0.10 deg, 0.25 mm
    CHECK(plain_found == 0);

    // (4) YAML: a Kalibr target file as Kalibr writes it (wiki "Calibration targets").
    std::string kal = write_tmp("april.yaml",
                                "target_type: 'aprilgrid' #gridtype\n"
                                "tagCols: 6               #number of apriltags\n"
                                "tagRows: 6               #number of apriltags\n"
                                "tagSize: 0.088           #size of apriltag, edge to edge [m]\n"
                                "tagSpacing: 0.3          #ratio of space between tags to tagSize\n"
                                "                         #example: tagSize=2m, spacing=0.5m --> "
                                "tagSpacing=0.25[-]\n");
    mdq_board kb;
    CHECK(mdq_board_load(kal.c_str(), &kb, err, sizeof err) == MDQ_BOARD_OK &&
          kb.layout == MDQ_BOARD_LAYOUT_MDQ);  // the default stays mdq
    CHECK(mdq_board_load(("kalibr:" + kal).c_str(), &kb, err, sizeof err) == MDQ_BOARD_OK &&
          kb.layout == MDQ_BOARD_LAYOUT_KALIBR && kb.black_border == 2 && kb.cols == 6 &&
          std::strcmp(kb.family, "tag36h11") == 0 && std::fabs(kb.tag_size - 0.088) < 1e-15);
    struct Bad { const char *extra, *msg; } bad[] = {
        {"layout: kalibr\nfamily: tag25h9\n", "needs family tag36h11"},
        {"layout: kalibr\nfirstId: 3\n", "firstId must be 0"},
        {"layout: kalibr\nblackTagBorder: 3\n", "blackTagBorder must be 1 or 2"},
        {"blackTagBorder: 2\n", "blackTagBorder needs layout: kalibr"},
        {"layout: checker\n", "layout must be mdq or kalibr, not 'checker'"},
        {"layout: 3\n", "layout must be mdq or kalibr"},
        // a typo is an error naming the closest key, not a silently ignored line
        {"layuot: kalibr\n", "line 6: layuot: unknown key; did you mean layout?"},
        {"FirstID: 3\n", "FirstID: unknown key; did you mean firstId?"},
        {"wibble: 1\n", "wibble: unknown key; known keys: target_type, tagCols"},
    };
    const std::string base = "target_type: aprilgrid\ntagCols: 4\ntagRows: 5\ntagSize: 0.03\n"
                             "tagSpacing: 0.3\n";
    for (const auto &x : bad) {
        std::string f = write_tmp("bad.yaml", base + x.extra);
        err[0] = 0;
        bool refused = mdq_board_load(f.c_str(), &kb, err, sizeof err) == MDQ_BOARD_E_PARSE &&
                       std::strstr(err, x.msg) && !std::strchr(err, '\n');
        if (!refused) std::fprintf(stderr, "'%s': got '%s'\n", x.extra, err);
        CHECK(refused);
        std::remove(f.c_str());
    }
    // Values outside their plausible range name the unit they expect.
    struct BadValue { const char *text, *msg; } bad_values[] = {
        {"target_type: aprilgrid\ntagCols: 4\ntagRows: 5\ntagSize: 0.04\ntagSpacing: 0.012\n",
         "tagSpacing 0.012 is not a plausible ratio (the gap divided by tagSize, 0 or [0.05, 2]; "
         "a 0.012 m gap would be tagSpacing 0.3)"},
        {"target_type: aprilgrid\ntagCols: 4\ntagRows: 5\ntagSize: 0.001\ntagSpacing: 0.3\n",
         "tagSize 0.001 is not a plausible tag edge in metres"},
        {"target_type: aprilgrid\ntagCols: 4\ntagRows: 5\ntagSize: 4\ntagSpacing: 0.3\n",
         "tagSize 4 is not a plausible tag edge in metres"},
    };
    for (const auto &x : bad_values) {
        std::string f = write_tmp("badv.yaml", x.text);
        err[0] = 0;
        bool refused = mdq_board_load(f.c_str(), &kb, err, sizeof err) == MDQ_BOARD_E_PARSE &&
                       std::strstr(err, x.msg) && !std::strchr(err, '\n');
        if (!refused) std::fprintf(stderr, "'%s': got '%s'\n", x.text, err);
        CHECK(refused);
        std::remove(f.c_str());
    }
    // Kalibr's keys of its other target types are read and ignored; tagSpacing 0 stays legal.
    std::string other = write_tmp("other.yaml", "target_type: aprilgrid\ntagCols: 4\n"
                                  "tagRows: 5\ntagSize: 0.03\ntagSpacing: 0\ntargetCols: 6\n"
                                  "rowSpacingMeters: 0.06\n");
    CHECK(mdq_board_load(other.c_str(), &kb, err, sizeof err) == MDQ_BOARD_OK &&
          kb.tag_spacing == 0);
    std::remove(other.c_str());
    // Intrinsics: OpenCV's calibration output keys are known; a typo is named.
    const std::string Kmat = "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
                          "   data: [ 900., 0., 640., 0., 900., 360., 0., 0., 1. ]\n";
    mdq_intrinsics ki;
    std::string kok = write_tmp("k.yaml", "calibration_time: \"x\"\nimage_width: 1280\n"
                                "image_height: 720\nflags: 0\navg_reprojection_error: 0.2\n" + Kmat);
    CHECK(mdq_board_intrinsics_load(kok.c_str(), &ki, err, sizeof err) == MDQ_BOARD_OK);
    std::string ktypo = write_tmp("kt.yaml", "image_width: 1280\nimage_height: 720\n"
                                  "distorsion_coefficients: 0\n" + Kmat);
    err[0] = 0;
    CHECK(mdq_board_intrinsics_load(ktypo.c_str(), &ki, err, sizeof err) == MDQ_BOARD_E_PARSE &&
          std::strstr(err, "line 3: distorsion_coefficients: unknown key; did you mean "
                           "distortion_coefficients?"));
    std::remove(kok.c_str());
    std::remove(ktypo.c_str());
    std::string one = write_tmp("b1.yaml", base + "layout: kalibr\nblackTagBorder: 1\nname: \"x y\"\n");
    CHECK(mdq_board_load(one.c_str(), &kb, err, sizeof err) == MDQ_BOARD_OK &&
          kb.black_border == 1 && std::strcmp(kb.name, "x y") == 0);
    std::string lay = write_tmp("lay.yaml", base + "layout: mdq\n");
    CHECK(mdq_board_load(("kalibr:" + lay).c_str(), &kb, err, sizeof err) == MDQ_BOARD_OK &&
          kb.layout == MDQ_BOARD_LAYOUT_MDQ);  // the file's layout key wins over the prefix
    std::remove(one.c_str());
    std::remove(lay.c_str());
    std::remove(kal.c_str());

    std::printf("%d passed, %d failed\n", g_pass, g_fail);
    return g_fail ? 1 : 0;
}
