// tagdetect.cpp - AprilTag detection, edge-based corner refinement, board pose; the
// contract is in tagdetect.h.
#include "tagdetect.h"

#include "tagrender.h"

#include <apriltag/apriltag.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>

namespace mdq
{

namespace
{

// libapriltag pixel centres are at half-integers; OpenCV's at integers.
constexpr double kApriltagPixelOffset = 0.5;

} // namespace

double edge_bias_px(double c, bool refined)
{
    return mdq_board_edge_bias_px(c, refined ? 1 : 0);
}

TagDetector::~TagDetector()
{
    if (td_) apriltag_detector_destroy(td_);
    if (fam_) family_destroy(family_, fam_);
}

bool TagDetector::init(const std::string &family, const DetectOptions &opt, std::string *err)
{
    if (family == "checkerboard" || family == "charuco" ||
        family == "circlegrid") { // board.h POINT GRIDS: no tags
        family_ = family;
        opt_ = opt;
        return true;
    }
    fam_ = family_create(family, opt.black_border);
    if (!fam_) {
        if (err) *err = "unknown tag family '" + family + "' (known: " + family_names() + ")";
        return false;
    }
    // board.h's table (mdqd's, without libapriltag) must say what libapriltag says
    if (mdq_board_family_width_at_border(family.c_str(), opt.black_border) !=
        static_cast<int>(fam_->width_at_border)) {
        if (err)
            *err = "tag family '" + family + "': board.h's width_at_border " +
                   std::to_string(
                       mdq_board_family_width_at_border(family.c_str(), opt.black_border)) +
                   " is not libapriltag's " + std::to_string(fam_->width_at_border);
        family_destroy(family, fam_);
        fam_ = nullptr;
        return false;
    }
    family_ = family;
    opt_ = opt;
    wab_ = fam_->width_at_border;
    total_ = fam_->total_width;
    td_ = apriltag_detector_create();
    apriltag_detector_add_family_bits(td_, fam_, std::min(2, std::max(0, opt.max_hamming)));
    td_->quad_decimate = opt.quad_decimate;
    td_->quad_sigma = opt.quad_sigma;
    td_->nthreads = std::max(1, opt.nthreads);
    td_->refine_edges = true;
    td_->decode_sharpening = 0.25;
    return true;
}

std::vector<TagObs> TagDetector::detect_full(const cv::Mat &gray_in, const mdq_intrinsics &K) const
{
    if (!td_ || gray_in.empty() || gray_in.type() != CV_8UC1) return {};
    return detect_at(gray_in.isContinuous() ? gray_in : gray_in.clone(), K, 1.0f);
}

std::vector<TagObs> TagDetector::detect(const cv::Mat &gray_in, const mdq_intrinsics &K,
                                        bool *full_resolution) const
{
    std::vector<TagObs> out;
    if (full_resolution) *full_resolution = !(opt_.quad_decimate > 1);
    if (!td_ || gray_in.empty() || gray_in.type() != CV_8UC1) return out;
    cv::Mat gray = gray_in.isContinuous() ? gray_in : gray_in.clone();
    out = detect_at(gray, K, opt_.quad_decimate);
    // tagdetect.h REDETECT: small (far) tags are lost by the decimated quad search.
    if (opt_.quad_decimate > 1 && opt_.redetect_cell_px > 0) {
        std::vector<double> cell;
        for (const TagObs &o : out) {
            double per = 0;
            for (int j = 0; j < 4; j++)
                per += std::hypot(o.corners[(j + 1) % 4][0] - o.corners[j][0],
                                  o.corners[(j + 1) % 4][1] - o.corners[j][1]);
            cell.push_back(per / 4 / wab_);
        }
        std::sort(cell.begin(), cell.end());
        if (cell.empty() || cell[cell.size() / 2] < opt_.redetect_cell_px) {
            std::vector<TagObs> full = detect_at(gray, K, 1.0f);
            if (full_resolution) *full_resolution = true;
            if (full.size() >= out.size()) out.swap(full); // full resolution: better corners
        }
    }
    return out;
}

std::vector<TagObs> TagDetector::detect_at(const cv::Mat &gray, const mdq_intrinsics &K,
                                           float decimate) const
{
    std::vector<TagObs> out;
    image_u8_t im = {gray.cols, gray.rows, static_cast<int32_t>(gray.step[0]), gray.data};
    td_->quad_decimate = decimate;
    zarray_t *dets = apriltag_detector_detect(td_, &im);
    td_->quad_decimate = opt_.quad_decimate;
    for (int i = 0; i < zarray_size(dets); i++) {
        apriltag_detection_t *d;
        zarray_get(dets, i, &d);
        if (d->hamming > opt_.max_hamming) continue;
        // A tag cut by the image border is still decoded, with a corner on the border.
        double per = 0;
        for (int j = 0; j < 4; j++)
            per += std::hypot(d->p[(j + 1) % 4][0] - d->p[j][0], d->p[(j + 1) % 4][1] - d->p[j][1]);
        double margin = std::max(2.0, opt_.border_margin_cells * per / 4 / wab_);
        bool inside = true;
        for (int j = 0; j < 4; j++)
            inside = inside && d->p[j][0] - kApriltagPixelOffset >= margin &&
                     d->p[j][1] - kApriltagPixelOffset >= margin &&
                     d->p[j][0] - kApriltagPixelOffset <= gray.cols - 1 - margin &&
                     d->p[j][1] - kApriltagPixelOffset <= gray.rows - 1 - margin;
        if (!inside) continue;
        TagObs o;
        o.id = d->id;
        o.hamming = d->hamming;
        o.decision_margin = d->decision_margin;
        for (int j = 0; j < 4; j++) {
            o.corners[j][0] = d->p[j][0] - kApriltagPixelOffset;
            o.corners[j][1] = d->p[j][1] - kApriltagPixelOffset;
            double x, y;
            undistort_exact(K, o.corners[j][0], o.corners[j][1], &x, &y);
            o.corners_ud[j][0] = K.K[0] * x + K.K[1] * y + K.K[2];
            o.corners_ud[j][1] = K.K[4] * y + K.K[5];
        }
        mdq_board_cell_across(o.corners, wab_, o.cell_across_px);
        o.center[0] = d->c[0] - kApriltagPixelOffset;
        o.center[1] = d->c[1] - kApriltagPixelOffset;
        out.push_back(o);
    }
    apriltag_detections_destroy(dets);
    std::sort(out.begin(), out.end(), [](const TagObs &a, const TagObs &b) { return a.id < b.id; });
    return out;
}

bool TagDetector::cells(int id, std::vector<uint8_t> *out) const
{
    return fam_ && tag_cells(fam_, id, out);
}

bool TagDetector::refine(const cv::Mat &gray, const mdq_intrinsics &K, TagObs *obs) const
{
    std::vector<uint8_t> c;
    if (!fam_ || !tag_cells(fam_, obs->id, &c)) return false;
    bool r = refine_corners(gray, K, wab_, total_, fam_->reversed_border ? nullptr : c.data(), opt_,
                            obs);
    if (opt_.debias_edges >= (r ? 2 : 1)) { // tagdetect.h DEBIAS
        double b[4];
        for (int e = 0; e < 4; e++) b[e] = edge_bias_px(obs->cell_across_px[e], r);
        move_edges_inward(K, b, obs);
    }
    return r;
}

bool move_edges_inward(const mdq_intrinsics &K, const double b[4], TagObs *obs)
{
    const double(*c)[2] = obs->corners_ud;
    double m[2] = {0, 0}, n[4][2], out[4][2];
    for (int j = 0; j < 4; j++) {
        m[0] += c[j][0] / 4;
        m[1] += c[j][1] / 4;
    }
    for (int e = 0; e < 4; e++) { // outward unit normal of edge e (c[e] -> c[e+1])
        const double *a = c[e], *z = c[(e + 1) % 4];
        double dx = z[0] - a[0], dy = z[1] - a[1], L = std::hypot(dx, dy);
        if (!(L > 1e-9)) return false;
        n[e][0] = -dy / L;
        n[e][1] = dx / L;
        if (n[e][0] * ((a[0] + z[0]) / 2 - m[0]) + n[e][1] * ((a[1] + z[1]) / 2 - m[1]) < 0) {
            n[e][0] = -n[e][0];
            n[e][1] = -n[e][1];
        }
    }
    for (int i = 0; i < 4; i++) { // corner i: edges i-1 and i
        int a = (i + 3) % 4, z = i;
        double det = n[a][0] * n[z][1] - n[a][1] * n[z][0];
        if (!(std::fabs(det) > 1e-9)) return false;
        double ra = -b[a], rz = -b[z];
        out[i][0] = c[i][0] + (ra * n[z][1] - n[a][1] * rz) / det;
        out[i][1] = c[i][1] + (n[a][0] * rz - ra * n[z][0]) / det;
    }
    for (int i = 0; i < 4; i++) {
        if (!std::isfinite(out[i][0]) || !std::isfinite(out[i][1])) return false;
    }
    for (int i = 0; i < 4; i++) {
        obs->corners_ud[i][0] = out[i][0];
        obs->corners_ud[i][1] = out[i][1];
        double x = (out[i][0] - K.K[2] - K.K[1] * (out[i][1] - K.K[5]) / K.K[4]) / K.K[0];
        double y = (out[i][1] - K.K[5]) / K.K[4];
        distort_normalized(K, x, y, &obs->corners[i][0], &obs->corners[i][1]);
    }
    return true;
}

void distort_normalized(const mdq_intrinsics &K, double x, double y, double *u, double *v)
{
    const double *d = K.dist;
    int n = K.ndist;
    double k1 = n > 0 ? d[0] : 0, k2 = n > 1 ? d[1] : 0, p1 = n > 2 ? d[2] : 0,
           p2 = n > 3 ? d[3] : 0, k3 = n > 4 ? d[4] : 0, k4 = n > 5 ? d[5] : 0,
           k5 = n > 6 ? d[6] : 0, k6 = n > 7 ? d[7] : 0;
    double r2 = x * x + y * y;
    double rad = (1 + r2 * (k1 + r2 * (k2 + r2 * k3))) / (1 + r2 * (k4 + r2 * (k5 + r2 * k6)));
    double xd = x * rad + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
    double yd = y * rad + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
    *u = K.K[0] * xd + K.K[1] * yd + K.K[2];
    *v = K.K[4] * yd + K.K[5];
}

namespace
{

double bilinear(const cv::Mat &g, double x, double y)
{
    int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
    double fx = x - x0, fy = y - y0;
    const uint8_t *r0 = g.ptr<uint8_t>(y0), *r1 = g.ptr<uint8_t>(y0 + 1);
    return (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x0 + 1]) +
           fy * ((1 - fx) * r1[x0] + fx * r1[x0 + 1]);
}

struct Line { // a x + b y = c, a^2 + b^2 = 1, normalised camera coordinates
    double a, b, c;
};

// Weighted total-least-squares line through pts.
bool fit_line(const std::vector<cv::Point2d> &pts, const std::vector<double> &w, Line *L)
{
    double sw = 0, mx = 0, my = 0;
    for (size_t i = 0; i < pts.size(); i++) {
        sw += w[i];
        mx += w[i] * pts[i].x;
        my += w[i] * pts[i].y;
    }
    if (!(sw > 0)) return false;
    mx /= sw;
    my /= sw;
    double sxx = 0, sxy = 0, syy = 0;
    for (size_t i = 0; i < pts.size(); i++) {
        double dx = pts[i].x - mx, dy = pts[i].y - my;
        sxx += w[i] * dx * dx;
        sxy += w[i] * dx * dy;
        syy += w[i] * dy * dy;
    }
    // Normal = eigenvector of the smaller eigenvalue of the scatter matrix.
    double th = 0.5 * std::atan2(2 * sxy, sxx - syy); // direction of the larger one
    L->a = -std::sin(th);
    L->b = std::cos(th);
    L->c = L->a * mx + L->b * my;
    return std::isfinite(L->c);
}

// Edge e of the tag (corner e -> corner e + 1, distorted px): its start a, length L, unit
// direction (tx, ty), unit normal (nx, ny) pointing to the tag's centre (cx, cy), and
// hw_cell: the cell depth across it (px), at most cell_px.
struct Edge {
    const double *a;
    double L, tx, ty, nx, ny, hw_cell;
};

// Edge e of the corners c (wab cells wide at the border); false when it is shorter than 4 px.
bool edge_of(const double (*c)[2], int e, double cx, double cy, int wab, double cell_px, Edge *E)
{
    const double *a = c[e], *b = c[(e + 1) % 4];
    double dx = b[0] - a[0], dy = b[1] - a[1], L = std::hypot(dx, dy);
    if (L < 4) return false;
    double tx = dx / L, ty = dy / L, nx = -ty, ny = tx;
    double mx = (a[0] + b[0]) / 2 - cx, my = (a[1] + b[1]) / 2 - cy;
    if (nx * mx + ny * my < 0) {
        nx = -nx;
        ny = -ny;
    }
    // Cell depth across this edge (px): under steep tilt the cells are foreshortened
    // across some edges, and a window sized by the mean cell reaches the next edge.
    const double *o1 = c[(e + 2) % 4], *o2 = c[(e + 3) % 4];
    double across = 0.5 *
                    (std::fabs(nx * (o1[0] - a[0]) + ny * (o1[1] - a[1])) +
                     std::fabs(nx * (o2[0] - a[0]) + ny * (o2[1] - a[1]))) /
                    wab;
    double hw_cell = std::min(cell_px, across);
    *E = Edge{a, L, tx, ty, nx, ny, hw_cell};
    return true;
}

// Sample positions s (px from the edge's start) and window half-widths along edge e:
// with the tag's cells (total x total, row-major, 0 = black; nullable), behind the data
// cells just inside the border; without them the whole edge but its ends.
void edge_samples(const uint8_t *cells, int e, int wab, int total, double cell_px, const Edge &E,
                  const DetectOptions &opt, std::vector<double> *ss_out,
                  std::vector<double> *hws_out)
{
    std::vector<double> &ss = *ss_out, &hws = *hws_out;
    const double L = E.L, hw_cell = E.hw_cell;
    const int out = (total - wab) / 2;
    if (cells) {
        // Data column j (1..wab-2) along the edge and the cell just inside the border.
        for (int j = 1; j <= wab - 2; j++) {
            int ccx, ccy;
            switch (e) {
            case 0:
                ccx = out + j;
                ccy = out + wab - 2;
                break; // bottom, +x
            case 1:
                ccx = out + wab - 2;
                ccy = out + wab - 1 - j;
                break; // right, -y
            case 2:
                ccx = out + wab - 1 - j;
                ccy = out + 1;
                break; // top, -x
            default:
                ccx = out + 1;
                ccy = out + j;
                break; // left, +y
            }
            bool black = cells[ccy * total + ccx] == 0;
            // Black inside: the dark region is two cells deep, the window may be wide.
            // White inside: the next edge is one cell in; only with big cells.
            if (!black && cell_px < opt.wide_cell_px) continue;
            double f0 = black ? 0.2 : 0.1, f1 = black ? 0.8 : 0.9;
            double hw = std::min(4.0, std::max(1.0, (black ? 0.8 : 0.4) * hw_cell));
            int k = std::max(2, static_cast<int>((f1 - f0) * cell_px / 0.75));
            for (int i = 0; i < k; i++) {
                ss.push_back((j + f0 + (f1 - f0) * (i + 0.5) / k) * L / wab);
                hws.push_back(hw);
            }
        }
    } else {
        // Unknown code: the whole edge but its ends, a narrow window.
        double hw = std::min(4.0, std::max(1.0, 0.4 * hw_cell));
        double end = std::max(0.1 * L, hw + 2.0);
        int ns = std::max(5, static_cast<int>(L - 2 * end));
        for (int k = 0; k < ns && L - 2 * end >= 3; k++) {
            ss.push_back(end + (L - 2 * end) * (k + 0.5) / ns);
            hws.push_back(hw);
        }
    }
}

// The edge crossing near (px, py) along the normal (nx, ny): *off (px along n from the
// point), the centroid of the intensity derivative over a window of half-width hw (sampled
// every step px), twice, the second window centred on the first result; *wsum = the
// derivative's sum (the sample's weight). False when the window leaves the image, the
// derivative is not positive or the crossing is more than hw + 1 px off.
bool edge_offset(const cv::Mat &gray, double px, double py, double nx, double ny, double hw,
                 double step, double *off_out, double *wsum_out)
{
    double off = 0; // edge offset along n, relative to the AprilTag edge
    bool ok = true;
    double wsum = 0;
    for (int it = 0; it < 2 && ok; it++) {
        double lo = off - hw, hi = off + hw;
        // profile samples from lo - step to hi + step
        int m = static_cast<int>(std::ceil((hi - lo) / step)) + 3;
        double vals[64];
        if (m > 64) m = 64;
        for (int k2 = 0; k2 < m; k2++) {
            double o = lo - step + k2 * step;
            double qx = px + nx * o, qy = py + ny * o;
            if (qx < 0 || qy < 0 || qx >= gray.cols - 1 || qy >= gray.rows - 1) {
                ok = false;
                break;
            }
            vals[k2] = bilinear(gray, qx, qy);
        }
        // Centroid of the signed derivative over the window: noise averages out
        // instead of pulling the centroid to the window's middle.
        double num = 0, den = 0;
        for (int k2 = 1; ok && k2 + 1 < m; k2++) {
            double at = lo - step + k2 * step;
            double g = (vals[k2 + 1] - vals[k2 - 1]) / (2 * step);
            if (at >= lo && at <= hi) {
                num += g * at;
                den += g;
            }
        }
        if (!ok || !(den > 0)) {
            ok = false;
            break;
        }
        off = num / den;
        wsum = den;
        if (std::fabs(off) > hw + 1.0) ok = false;
    }
    *off_out = off;
    *wsum_out = wsum;
    return ok;
}

// The line through edge points pts (weights wts) with one pass of outlier rejection: the
// points off by more than 3 robust sigmas dropped, the line fitted again. False when a fit
// fails.
bool fit_edge_line(const std::vector<cv::Point2d> &pts, const std::vector<double> &wts, Line *line)
{
    if (!fit_line(pts, wts, line)) return false;
    // One pass of outlier rejection: drop points off by more than 3 robust sigmas.
    std::vector<double> res(pts.size());
    for (size_t i = 0; i < pts.size(); i++)
        res[i] = std::fabs(line->a * pts[i].x + line->b * pts[i].y - line->c);
    std::vector<double> sorted = res;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    double thr = 3 * 1.4826 * sorted[sorted.size() / 2] + 1e-9;
    std::vector<cv::Point2d> p2;
    std::vector<double> w2;
    for (size_t i = 0; i < pts.size(); i++)
        if (res[i] <= thr) {
            p2.push_back(pts[i]);
            w2.push_back(wts[i]);
        }
    if (p2.size() >= 4 && p2.size() < pts.size() && !fit_line(p2, w2, line)) return false;
    return true;
}

// The line of edge E (normalised camera coordinates): the edge measured at its sample
// points ss (window half-widths hws), undistorted, fitted. False when fewer than 4 points
// are measured or a fit fails.
bool edge_line(const cv::Mat &gray, const mdq_intrinsics &K, const Edge &E,
               const std::vector<double> &ss, const std::vector<double> &hws, double step,
               Line *line)
{
    const double *a = E.a;
    const double tx = E.tx, ty = E.ty, nx = E.nx, ny = E.ny;
    std::vector<cv::Point2d> pts;
    std::vector<double> wts;
    for (size_t k = 0; k < ss.size(); k++) {
        const double hw = hws[k];
        double px = a[0] + tx * ss[k], py = a[1] + ty * ss[k];
        double off, wsum;
        if (!edge_offset(gray, px, py, nx, ny, hw, step, &off, &wsum)) continue;
        double ex = px + nx * off, ey = py + ny * off, ux, uy;
        undistort_exact(K, ex, ey, &ux, &uy);
        pts.emplace_back(ux, uy);
        wts.push_back(wsum);
    }
    if (pts.size() < 4) return false;
    return fit_edge_line(pts, wts, line);
}

// The refined corners: where the lines of neighbouring edges meet, undistorted px into
// obs->corners_ud and distorted px into obs->corners (obs->refined = true). False (obs
// untouched) when two lines are parallel or a corner moves more than opt.max_shift_px.
bool corners_of_lines(const Line lines[4], const mdq_intrinsics &K, const DetectOptions &opt,
                      TagObs *obs)
{
    double ud[4][2], dist_px[4][2];
    for (int i = 0; i < 4; i++) {
        // corner i is shared by edge i-1 (c[i-1] -> c[i]) and edge i (c[i] -> c[i+1])
        const Line &l1 = lines[(i + 3) % 4], &l2 = lines[i];
        double det = l1.a * l2.b - l1.b * l2.a;
        if (std::fabs(det) < 1e-9) return false;
        double x = (l1.c * l2.b - l1.b * l2.c) / det, y = (l1.a * l2.c - l1.c * l2.a) / det;
        double u = K.K[0] * x + K.K[1] * y + K.K[2], v = K.K[4] * y + K.K[5];
        if (std::hypot(u - obs->corners_ud[i][0], v - obs->corners_ud[i][1]) > opt.max_shift_px)
            return false;
        ud[i][0] = u;
        ud[i][1] = v;
        distort_normalized(K, x, y, &dist_px[i][0], &dist_px[i][1]);
    }
    std::memcpy(obs->corners_ud, ud, sizeof ud);
    std::memcpy(obs->corners, dist_px, sizeof dist_px);
    obs->refined = true;
    return true;
}

} // namespace

bool refine_corners(const cv::Mat &gray, const mdq_intrinsics &K, int wab, int total,
                    const uint8_t *cells, const DetectOptions &opt, TagObs *obs)
{
    if (gray.empty() || gray.type() != CV_8UC1 || wab < 3) return false;
    const double(*c)[2] = obs->corners;
    double cell_px = mdq_board_cell_px(c, wab);
    if (cell_px < opt.min_cell_px) return false;
    const double step = 0.25;
    double cx = 0, cy = 0;
    for (int i = 0; i < 4; i++) {
        cx += c[i][0] / 4;
        cy += c[i][1] / 4;
    }
    Line lines[4];
    for (int e = 0; e < 4; e++) {
        Edge E;
        if (!edge_of(c, e, cx, cy, wab, cell_px, &E)) return false;
        // Sample positions s (px from a) and window half-widths along this edge.
        std::vector<double> ss, hws;
        edge_samples(cells, e, wab, total, cell_px, E, opt, &ss, &hws);
        if (!edge_line(gray, K, E, ss, hws, step, &lines[e])) return false;
    }
    return corners_of_lines(lines, K, opt, obs);
}

namespace
{

mdq_board_status pose_once(const mdq_board &board, const mdq_intrinsics &k,
                           const std::vector<TagObs> &obs, bool use_ud,
                           const mdq_board_pose_options *opt, mdq_board_pose *pose, char *err,
                           size_t errlen)
{
    std::vector<mdq_board_tag_obs> o(obs.size());
    for (size_t i = 0; i < obs.size(); i++) {
        o[i].id = obs[i].id;
        std::memcpy(o[i].corners, use_ud ? obs[i].corners_ud : obs[i].corners, sizeof o[i].corners);
    }
    return mdq_board_estimate_pose(&board, &k, o.data(), static_cast<int>(o.size()), opt, pose, err,
                                   errlen);
}

} // namespace

mdq_board_status board_pose(const mdq_board &board, const mdq_intrinsics &K,
                            const std::vector<TagObs> &obs, bool use_undistorted,
                            bool reject_outlier_tags, const mdq_board_pose_options *opt,
                            mdq_board_pose *pose, std::vector<int> *used, char *err, size_t errlen)
{
    mdq_intrinsics k = K;
    if (use_undistorted) {
        k.ndist = 0;
        std::memset(k.dist, 0, sizeof k.dist);
    }
    std::vector<TagObs> on;
    for (const TagObs &o : obs) {
        double c[4][3];
        if (mdq_board_tag_corners(&board, o.id, c) == MDQ_BOARD_OK) on.push_back(o);
    }
    if (on.empty()) { // E_NO_TAGS, with the ids seen and the board's in err
        if (used) used->clear();
        return pose_once(board, k, obs, use_undistorted, opt, pose, err, errlen);
    }
    // A first solve without the RMS bound, to find tags that disagree with the rest.
    mdq_board_pose_options o1;
    if (opt) o1 = *opt;
    else mdq_board_pose_options_default(&o1);
    mdq_board_status st;
    if (reject_outlier_tags && on.size() >= 3) {
        mdq_board_pose_options loose = o1;
        loose.max_rms_px = 1e9;
        mdq_board_pose p0;
        st = pose_once(board, k, on, use_undistorted, &loose, &p0, err, errlen);
        if (st == MDQ_BOARD_OK) {
            std::vector<double> rms(on.size());
            for (size_t i = 0; i < on.size(); i++) {
                double c[4][3], px[4][2];
                mdq_board_tag_corners(&board, on[i].id, c);
                mdq_board_project(&k, p0.q, p0.t, c, 4, px, nullptr);
                const double(*m)[2] = use_undistorted ? on[i].corners_ud : on[i].corners;
                double s = 0;
                for (int j = 0; j < 4; j++)
                    s += std::pow(px[j][0] - m[j][0], 2) + std::pow(px[j][1] - m[j][1], 2);
                rms[i] = std::sqrt(s / 4);
            }
            std::vector<double> sorted = rms;
            std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
            double thr = std::max(1.0, 5 * sorted[sorted.size() / 2]);
            std::vector<TagObs> kept;
            for (size_t i = 0; i < on.size(); i++)
                if (rms[i] <= thr) kept.push_back(on[i]);
            if (kept.size() >= 2) on.swap(kept);
        }
    }
    // tagdetect.h COVARIANCE EDGE BIAS, one row per observation given to the pose
    std::unique_ptr<double[][4]> bias(new double[on.size() + 1][4]);
    bool known = !on.empty();
    for (size_t i = 0; i < on.size(); i++)
        for (int e = 0; e < 4; e++) {
            known = known && on[i].cell_across_px[e] > 0;
            bias[i][e] = edge_bias_px(on[i].cell_across_px[e], on[i].refined);
        }
    if (known) o1.cov_edge_bias_px = bias.get();
    st = pose_once(board, k, on, use_undistorted, &o1, pose, err, errlen);
    if (used) {
        used->clear();
        for (const TagObs &o : on) used->push_back(o.id);
    }
    return st;
}

} // namespace mdq
