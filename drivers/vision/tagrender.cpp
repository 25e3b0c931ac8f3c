// tagrender.cpp - board patterns, printable boards and synthetic camera images; the
// contract is in tagrender.h.
#include "tagrender.h"

#include <apriltag/apriltag.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagCircle21h7.h>
#include <apriltag/tagCircle49h12.h>
#include <apriltag/tagCustom48h12.h>
#include <apriltag/tagStandard41h12.h>
#include <apriltag/tagStandard52h13.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace mdq {

namespace {

struct family_entry {
    const char *name;
    apriltag_family_t *(*create)();
    void (*destroy)(apriltag_family_t *);
};

const family_entry kFamilies[] = {
    {"tag36h11", tag36h11_create, tag36h11_destroy},
    {"tag25h9", tag25h9_create, tag25h9_destroy},
    {"tag16h5", tag16h5_create, tag16h5_destroy},
    {"tagCircle21h7", tagCircle21h7_create, tagCircle21h7_destroy},
    {"tagCircle49h12", tagCircle49h12_create, tagCircle49h12_destroy},
    {"tagCustom48h12", tagCustom48h12_create, tagCustom48h12_destroy},
    {"tagStandard41h12", tagStandard41h12_create, tagStandard41h12_destroy},
    {"tagStandard52h13", tagStandard52h13_create, tagStandard52h13_destroy},
};

}  // namespace

apriltag_family *family_create(const std::string &name)
{
    for (const auto &f : kFamilies)
        if (name == f.name) return f.create();
    return nullptr;
}

void family_destroy(const std::string &name, apriltag_family *fam)
{
    if (!fam) return;
    for (const auto &f : kFamilies)
        if (name == f.name) {
            f.destroy(fam);
            return;
        }
}

const char *family_names()
{
    return "tag36h11, tag25h9, tag16h5, tagCircle21h7, tagCircle49h12, tagCustom48h12, "
           "tagStandard41h12, tagStandard52h13";
}

bool tag_cells(const apriltag_family *fam, int id, std::vector<uint8_t> *out)
{
    if (!fam || id < 0 || static_cast<uint32_t>(id) >= fam->ncodes) return false;
    const int T = fam->total_width, wab = fam->width_at_border, b = (T - wab) / 2;
    out->assign(static_cast<size_t>(T) * T, 0);
    uint8_t *c = out->data();
    // White ring just outside the black square (reversed-border families: the ring just
    // inside it), as apriltag_to_image() draws it.
    int ring = wab + (fam->reversed_border ? 0 : 2);
    int lo = (T - ring) / 2, hi = lo + ring - 1;
    for (int i = lo; i <= hi; i++) {
        c[lo * T + i] = c[hi * T + i] = 1;
        c[i * T + lo] = c[i * T + hi] = 1;
    }
    uint64_t code = fam->codes[id];
    for (uint32_t i = 0; i < fam->nbits; i++)
        if ((code >> (fam->nbits - 1 - i)) & 1u) c[(fam->bit_y[i] + b) * T + fam->bit_x[i] + b] = 1;
    return true;
}

// ---------------------------------------------------------------- BoardPattern ----

bool BoardPattern::init(const mdq_board &board, std::string *err)
{
    apriltag_family_t *fam = family_create(board.family);
    if (!fam) {
        if (err) *err = std::string("unknown tag family '") + board.family + "' (known: " +
                        family_names() + ")";
        return false;
    }
    int ntags = board.cols * board.rows;
    if (board.first_id < 0 || static_cast<long>(board.first_id) + ntags > fam->ncodes) {
        if (err) {
            char b[160];
            std::snprintf(b, sizeof b, "ids %d..%d are not all in %s (%u codes)",
                          board.first_id, board.first_id + ntags - 1, board.family,
                          fam->ncodes);
            *err = b;
        }
        family_destroy(board.family, fam);
        return false;
    }
    board_ = board;
    total_ = fam->total_width;
    wab_ = fam->width_at_border;
    cell_ = board.tag_size / wab_;
    pitch_ = board.tag_size * (1.0 + board.tag_spacing);
    // Cells outside the black square on each side; neighbours must not overlap.
    int out = (total_ - wab_) / 2;
    double need = 2.0 * out * cell_;
    if (ntags > 1 && board.tag_spacing * board.tag_size + 1e-12 < need) {
        if (err) {
            char b[200];
            std::snprintf(b, sizeof b,
                          "tagSpacing %.3g too small for %s: tags need a gap of %d cells "
                          "(spacing >= %.3g)",
                          board.tag_spacing, board.family, 2 * out,
                          need / board.tag_size);
            *err = b;
        }
        family_destroy(board.family, fam);
        return false;
    }
    cells_.assign(static_cast<size_t>(ntags) * total_ * total_, 0);
    for (int k = 0; k < ntags; k++) {
        std::vector<uint8_t> c;
        tag_cells(fam, board.first_id + k, &c);
        std::copy(c.begin(), c.end(), cells_.begin() + static_cast<size_t>(k) * total_ * total_);
    }
    family_destroy(board.family, fam);
    double gap = board.tag_spacing * board.tag_size;
    double margin = std::max(gap, (out + 2) * cell_);
    paper_min[0] = paper_min[1] = -margin;
    paper_max[0] = (board.cols - 1) * pitch_ + board.tag_size + margin;
    paper_max[1] = (board.rows - 1) * pitch_ + board.tag_size + margin;
    return true;
}

int BoardPattern::cell(int k, int cx, int cy) const
{
    return cells_[(static_cast<size_t>(k) * total_ + cy) * total_ + cx];
}

double BoardPattern::sample(double x, double y, double outside) const
{
    if (!(x >= paper_min[0] && x < paper_max[0] && y >= paper_min[1] && y < paper_max[1]))
        return outside;
    double s = board_.tag_size;
    // The tag whose centre is nearest in each direction.
    int col = static_cast<int>(std::floor((x - s / 2) / pitch_ + 0.5));
    int row = static_cast<int>(std::floor((y - s / 2) / pitch_ + 0.5));
    col = std::min(std::max(col, 0), board_.cols - 1);
    row = std::min(std::max(row, 0), board_.rows - 1);
    int out = (total_ - wab_) / 2;
    double u = (x - col * pitch_) / cell_ + out, v = (y - row * pitch_) / cell_ + out;
    if (u < 0 || v < 0 || u >= total_ || v >= total_) return 1.0;
    int cx = std::min(static_cast<int>(u), total_ - 1), cy = std::min(static_cast<int>(v), total_ - 1);
    return cell(row * board_.cols + col, cx, cy);
}

// ------------------------------------------------------------ printable board ----

cv::Mat render_board_image(const BoardPattern &pat, double dpi, cv::Point2d *origin_px)
{
    double px_per_m = dpi / 0.0254;
    int w = static_cast<int>(std::lround((pat.paper_max[0] - pat.paper_min[0]) * px_per_m));
    int h = static_cast<int>(std::lround((pat.paper_max[1] - pat.paper_min[1]) * px_per_m));
    cv::Mat img(h, w, CV_8U);
    for (int r = 0; r < h; r++) {
        uint8_t *row = img.ptr<uint8_t>(r);
        double y = pat.paper_min[1] + (r + 0.5) / px_per_m;
        for (int c = 0; c < w; c++) {
            double x = pat.paper_min[0] + (c + 0.5) / px_per_m;
            row[c] = pat.sample(x, y, 1.0) > 0.5 ? 255 : 0;
        }
    }
    // Pixel (c, r) is centred on x = paper_min + (c + 1/2)/px_per_m: the origin's pixel
    // coordinate in OpenCV's convention is -paper_min*px_per_m - 1/2.
    if (origin_px)
        *origin_px = cv::Point2d(-pat.paper_min[0] * px_per_m - 0.5,
                                 -pat.paper_min[1] * px_per_m - 0.5);
    return img;
}

namespace {

uint32_t crc32_png(const uint8_t *p, size_t n)
{
    static uint32_t table[256];
    static bool init = false;
    if (!init) {
        for (uint32_t i = 0; i < 256; i++) {
            uint32_t c = i;
            for (int k = 0; k < 8; k++) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
            table[i] = c;
        }
        init = true;
    }
    uint32_t c = 0xFFFFFFFFu;
    for (size_t i = 0; i < n; i++) c = table[(c ^ p[i]) & 0xFF] ^ (c >> 8);
    return c ^ 0xFFFFFFFFu;
}

void put_be32(std::vector<uint8_t> *v, uint32_t x)
{
    v->push_back(static_cast<uint8_t>(x >> 24));
    v->push_back(static_cast<uint8_t>(x >> 16));
    v->push_back(static_cast<uint8_t>(x >> 8));
    v->push_back(static_cast<uint8_t>(x));
}

}  // namespace

bool encode_png_with_dpi(const cv::Mat &img, double dpi, std::vector<uint8_t> *png,
                         std::string *err)
{
    std::vector<uint8_t> raw;
    if (!cv::imencode(".png", img, raw) || raw.size() < 33) {
        if (err) *err = "PNG encoding failed";
        return false;
    }
    // Signature (8) + IHDR chunk (4 len + 4 type + 13 data + 4 crc) = 33 bytes.
    uint32_t ppm = static_cast<uint32_t>(std::lround(dpi / 0.0254));
    std::vector<uint8_t> chunk;
    put_be32(&chunk, 9);
    const char *type = "pHYs";
    chunk.insert(chunk.end(), type, type + 4);
    put_be32(&chunk, ppm);
    put_be32(&chunk, ppm);
    chunk.push_back(1);  // unit: metre
    put_be32(&chunk, crc32_png(chunk.data() + 4, 13));
    png->assign(raw.begin(), raw.begin() + 33);
    png->insert(png->end(), chunk.begin(), chunk.end());
    png->insert(png->end(), raw.begin() + 33, raw.end());
    return true;
}

bool write_board_pdf(const BoardPattern &pat, const std::string &path, std::string *err)
{
    const double pt_per_m = 72.0 / 0.0254;
    double W = (pat.paper_max[0] - pat.paper_min[0]) * pt_per_m;
    double H = (pat.paper_max[1] - pat.paper_min[1]) * pt_per_m;
    // Content: black rectangles, one per horizontal run of black cells. PDF's y is up.
    std::string content = "0 g\n";
    char buf[160];
    const mdq_board &b = pat.board();
    int T = pat.total_width(), out = (T - pat.width_at_border()) / 2;
    double cell = pat.cell_m(), pitch = b.tag_size * (1.0 + b.tag_spacing);
    for (int row = 0; row < b.rows; row++)
        for (int col = 0; col < b.cols; col++) {
            int k = row * b.cols + col;
            for (int cy = 0; cy < T; cy++) {
                for (int cx = 0; cx < T;) {
                    if (pat.cell(k, cx, cy)) {
                        cx++;
                        continue;
                    }
                    int end = cx;
                    while (end < T && !pat.cell(k, end, cy)) end++;
                    double x0 = col * pitch + (cx - out) * cell - pat.paper_min[0];
                    double y0 = row * pitch + (cy - out) * cell - pat.paper_min[1];
                    double w = (end - cx) * cell;
                    std::snprintf(buf, sizeof buf, "%.4f %.4f %.4f %.4f re\n", x0 * pt_per_m,
                                  H - (y0 + cell) * pt_per_m, w * pt_per_m, cell * pt_per_m);
                    content += buf;
                    cx = end;
                }
            }
        }
    content += "f\n";

    std::vector<std::string> objs;
    objs.push_back("<< /Type /Catalog /Pages 2 0 R >>");
    objs.push_back("<< /Type /Pages /Kids [3 0 R] /Count 1 >>");
    std::snprintf(buf, sizeof buf,
                  "<< /Type /Page /Parent 2 0 R /MediaBox [0 0 %.4f %.4f] /Contents 4 0 R "
                  "/Resources << >> >>",
                  W, H);
    objs.push_back(buf);
    std::snprintf(buf, sizeof buf, "<< /Length %zu >>\nstream\n", content.size());
    objs.push_back(std::string(buf) + content + "endstream");

    std::string pdf = "%PDF-1.4\n%\xE2\xE3\xCF\xD3\n";
    std::vector<size_t> offs;
    for (size_t i = 0; i < objs.size(); i++) {
        offs.push_back(pdf.size());
        std::snprintf(buf, sizeof buf, "%zu 0 obj\n", i + 1);
        pdf += buf + objs[i] + "\nendobj\n";
    }
    size_t xref = pdf.size();
    std::snprintf(buf, sizeof buf, "xref\n0 %zu\n0000000000 65535 f \n", objs.size() + 1);
    pdf += buf;
    for (size_t o : offs) {
        std::snprintf(buf, sizeof buf, "%010zu 00000 n \n", o);
        pdf += buf;
    }
    std::snprintf(buf, sizeof buf, "trailer\n<< /Size %zu /Root 1 0 R >>\nstartxref\n%zu\n%%%%EOF\n",
                  objs.size() + 1, xref);
    pdf += buf;
    FILE *f = std::fopen(path.c_str(), "wb");
    if (!f) {
        if (err) *err = path + ": cannot open for writing";
        return false;
    }
    bool ok = std::fwrite(pdf.data(), 1, pdf.size(), f) == pdf.size();
    ok = (std::fclose(f) == 0) && ok;
    if (!ok && err) *err = path + ": write error";
    return ok;
}

// ------------------------------------------------------------- camera images ----

void undistort_exact(const mdq_intrinsics &K, double u, double v, double *xo, double *yo)
{
    double fx = K.K[0], s = K.K[1], cx = K.K[2], fy = K.K[4], cy = K.K[5];
    double yd = (v - cy) / fy, xd = (u - cx - s * yd) / fx;
    const double *d = K.dist;
    int n = K.ndist;
    double k1 = n > 0 ? d[0] : 0, k2 = n > 1 ? d[1] : 0, p1 = n > 2 ? d[2] : 0,
           p2 = n > 3 ? d[3] : 0, k3 = n > 4 ? d[4] : 0, k4 = n > 5 ? d[5] : 0,
           k5 = n > 6 ? d[6] : 0, k6 = n > 7 ? d[7] : 0;
    double x = xd, y = yd;
    if (n == 0) {
        *xo = x;
        *yo = y;
        return;
    }
    for (int it = 0; it < 50; it++) {
        double r2 = x * x + y * y;
        double rad = (1 + r2 * (k1 + r2 * (k2 + r2 * k3))) / (1 + r2 * (k4 + r2 * (k5 + r2 * k6)));
        double dx = 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
        double dy = p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
        double nx = (xd - dx) / rad, ny = (yd - dy) / rad;
        double step = std::fabs(nx - x) + std::fabs(ny - y);
        x = nx;
        y = ny;
        if (step < 1e-13) break;
    }
    *xo = x;
    *yo = y;
}

cv::Mat render_camera_image(const BoardPattern &pat, const mdq_intrinsics &K,
                            const double q[4], const double t[3],
                            const CameraRenderOptions &opt)
{
    double w = q[0], x = q[1], y = q[2], z = q[3];
    double nq = std::sqrt(w * w + x * x + y * y + z * z);
    w /= nq; x /= nq; y /= nq; z /= nq;
    const double R[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
                         2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                         2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)};
    // Board plane in the camera frame: n . X = dplane, n = R e_z.
    const double n[3] = {R[2], R[5], R[8]};
    const double dplane = n[0] * t[0] + n[1] * t[1] + n[2] * t[2];
    const int W = K.width, H = K.height, ss = std::max(1, opt.supersample);
    cv::Rect roi = opt.roi.empty() ? cv::Rect(0, 0, W, H) : (opt.roi & cv::Rect(0, 0, W, H));
    const int c0 = roi.x, r0 = roi.y;
    // Exact undistortion at the pixel corners (u - 1/2, v - 1/2); the samples inside a
    // pixel interpolate it bilinearly (the map is smooth: the error is far below 1e-6 px).
    // grid(i, j) is the corner of pixel (c0 + j, r0 + i).
    cv::Mat grid(roi.height + 1, roi.width + 1, CV_64FC2);
    cv::parallel_for_(cv::Range(0, roi.height + 1), [&](const cv::Range &range) {
        for (int i = range.start; i < range.end; i++) {
            cv::Vec2d *g = grid.ptr<cv::Vec2d>(i);
            for (int j = 0; j <= roi.width; j++)
                undistort_exact(K, c0 + j - 0.5, r0 + i - 0.5, &g[j][0], &g[j][1]);
        }
    });
    cv::Mat acc(H, W, CV_64F, cv::Scalar(opt.background));
    const double lo = opt.black, hi = opt.white;
    cv::parallel_for_(cv::Range(0, roi.height), [&](const cv::Range &range) {
        for (int i = range.start; i < range.end; i++) {
            double *row = acc.ptr<double>(r0 + i) + c0;
            for (int j = 0; j < roi.width; j++) {
                double sum = 0;
                for (int sy = 0; sy < ss; sy++)
                    for (int sx = 0; sx < ss; sx++) {
                        // N-rooks ("rotated grid") pattern: every sample has its own
                        // column and row, so an edge along x or y moves the pixel value
                        // in ss*ss steps instead of ss.
                        double fu = (sx + (sy + 0.5) / ss) / ss, fv = (sy + (sx + 0.5) / ss) / ss;
                        const cv::Vec2d &g00 = grid.at<cv::Vec2d>(i, j),
                                        &g01 = grid.at<cv::Vec2d>(i, j + 1),
                                        &g10 = grid.at<cv::Vec2d>(i + 1, j),
                                        &g11 = grid.at<cv::Vec2d>(i + 1, j + 1);
                        double rx = (1 - fv) * ((1 - fu) * g00[0] + fu * g01[0]) +
                                    fv * ((1 - fu) * g10[0] + fu * g11[0]);
                        double ry = (1 - fv) * ((1 - fu) * g00[1] + fu * g01[1]) +
                                    fv * ((1 - fu) * g10[1] + fu * g11[1]);
                        double den = n[0] * rx + n[1] * ry + n[2];
                        double val = opt.background;
                        if (std::fabs(den) > 1e-12) {
                            double lam = dplane / den;
                            if (lam > 0) {
                                double X[3] = {lam * rx - t[0], lam * ry - t[1], lam - t[2]};
                                // p_board = R^T (X_cam - t)
                                double bx = R[0] * X[0] + R[3] * X[1] + R[6] * X[2];
                                double by = R[1] * X[0] + R[4] * X[1] + R[7] * X[2];
                                double s = pat.sample(bx, by, -1.0);
                                if (s >= 0) val = lo + (hi - lo) * s;
                            }
                        }
                        sum += val;
                    }
                row[j] = sum / (ss * ss);
            }
        }
    });
    if (opt.blur_sigma_px > 0)
        cv::GaussianBlur(acc, acc, cv::Size(0, 0), opt.blur_sigma_px, opt.blur_sigma_px,
                         cv::BORDER_REPLICATE);
    if (opt.noise_sigma > 0) {
        cv::Mat noise(H, W, CV_64F);
        cv::RNG rng(opt.seed);
        rng.fill(noise, cv::RNG::NORMAL, 0.0, opt.noise_sigma);
        acc += noise;
    }
    cv::Mat out;
    acc.convertTo(out, CV_8U);  // rounds and saturates
    return out;
}

}  // namespace mdq
