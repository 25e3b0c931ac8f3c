// grids.cpp - checkerboard and ChArUco points in images, and their printed pattern; the
// contract is in grids.h.
#include "grids.h"

#include "tagrender.h"

#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace mdq
{

namespace
{

// A point as grids.h OUTPUT has it.
TagObs point_obs(int id, cv::Point2f p, const mdq_intrinsics &K)
{
    TagObs o;
    o.id = id;
    double x, y;
    undistort_exact(K, p.x, p.y, &x, &y);
    for (int j = 0; j < 4; j++) {
        o.corners[j][0] = p.x;
        o.corners[j][1] = p.y;
        o.corners_ud[j][0] = K.K[0] * x + K.K[1] * y + K.K[2];
        o.corners_ud[j][1] = K.K[4] * y + K.K[5];
    }
    o.center[0] = p.x;
    o.center[1] = p.y;
    return o;
}

bool inside(const cv::Point2f &p, const cv::Mat &g)
{
    const double m = MDQ_GRID_BORDER_PX;
    return p.x >= m && p.y >= m && p.x <= g.cols - 1 - m && p.y <= g.rows - 1 - m;
}

// Mean grey in a 3x3 neighbourhood of (x, y), clamped to the image.
double grey_at(const cv::Mat &g, double x, double y)
{
    int cx = static_cast<int>(std::lround(x)), cy = static_cast<int>(std::lround(y));
    double s = 0;
    int n = 0;
    for (int dy = -1; dy <= 1; dy++)
        for (int dx = -1; dx <= 1; dx++) {
            int u = cx + dx, v = cy + dy;
            if (u < 0 || v < 0 || u >= g.cols || v >= g.rows) continue;
            s += g.at<uint8_t>(v, u);
            n++;
        }
    return n ? s / n : 0;
}

// grids.h SADDLE REFINEMENT: cv::cornerSubPix on each point alone, its window half-size
// `ratio` times the distance to the nearest other point, clamped.
void refine_saddles(const cv::Mat &g, double ratio, std::vector<cv::Point2f> *pts)
{
    const std::vector<cv::Point2f> in = *pts;
    for (size_t i = 0; i < in.size(); i++) {
        double nd = HUGE_VAL;
        for (size_t j = 0; j < in.size(); j++)
            if (j != i) nd = std::min(nd, static_cast<double>(cv::norm(in[i] - in[j])));
        if (!std::isfinite(nd)) continue;
        int w = static_cast<int>(ratio * nd);
        w = std::min(std::max(w, MDQ_GRID_SUBPIX_MIN_HALF), MDQ_GRID_SUBPIX_MAX_HALF);
        std::vector<cv::Point2f> one(1, in[i]);
        cv::cornerSubPix(
            g, one, cv::Size(w, w), cv::Size(-1, -1),
            cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 40, 0.001));
        if (cv::norm(one[0] - in[i]) <= w) (*pts)[i] = one[0];
    }
}

// grids.h SADDLE REFINEMENT, CHARUCO: on the image with the markers painted out
// (paint_markers), each corner's window half-size MDQ_GRID_SUBPIX_CHECKER x squareSize times
// the smallest singular value of the Jacobian J of the board-to-image homography of all
// corners at the corner (the board's least scale there, px/m), clamped.
// grids.h SADDLE REFINEMENT, CHARUCO: a copy of g with each marker's quad, 1 px larger,
// painted the paper's white (the 90th percentile of grey over the corners' bounding box).
cv::Mat paint_markers(const cv::Mat &g, const std::vector<std::vector<cv::Point2f>> &quads,
                      const std::vector<cv::Point2f> &corners)
{
    if (corners.empty()) return g;
    cv::Rect box = cv::boundingRect(corners) & cv::Rect(0, 0, g.cols, g.rows);
    if (box.area() <= 0) return g;
    const cv::Mat roi = g(box);
    std::vector<uint8_t> v(roi.begin<uint8_t>(), roi.end<uint8_t>());
    std::nth_element(v.begin(), v.begin() + v.size() * 9 / 10, v.end());
    const int white = v[v.size() * 9 / 10];
    cv::Mat p = g.clone();
    for (const std::vector<cv::Point2f> &q : quads) {
        cv::Point2f c = (q[0] + q[1] + q[2] + q[3]) * 0.25f;
        std::vector<cv::Point> poly;
        for (const cv::Point2f &x : q) {
            cv::Point2f d = x - c;
            float n = std::sqrt(d.dot(d));
            cv::Point2f e = n > 0 ? x + d * (1.0f / n) : x;
            poly.emplace_back(static_cast<int>(std::lround(e.x * 16)),
                              static_cast<int>(std::lround(e.y * 16)));
        }
        cv::fillConvexPoly(p, poly, cv::Scalar(white), cv::LINE_AA, 4);
    }
    return p;
}

void refine_charuco(const mdq_board &b, const cv::Mat &g, const std::vector<int> &ids,
                    std::vector<cv::Point2f> *pts)
{
    std::vector<cv::Point2f> model;
    for (int id : ids) {
        double o[4][3];
        mdq_board_tag_corners(&b, id, o);
        model.emplace_back(static_cast<float>(o[0][0]), static_cast<float>(o[0][1]));
    }
    cv::Mat H = model.size() >= 4 ? cv::findHomography(model, *pts, 0) : cv::Mat();
    if (H.empty()) return; // too few corners for a pose: refused by the caller
    const double m = MDQ_GRID_SUBPIX_CHECKER * b.col_spacing_m;
    const cv::Matx33d h(H);
    for (size_t i = 0; i < pts->size(); i++) {
        const double x = model[i].x, y = model[i].y;
        const double w = h(2, 0) * x + h(2, 1) * y + h(2, 2);
        const double u = (h(0, 0) * x + h(0, 1) * y + h(0, 2)) / w,
                     v = (h(1, 0) * x + h(1, 1) * y + h(1, 2)) / w;
        const cv::Matx22d J((h(0, 0) - u * h(2, 0)) / w, (h(0, 1) - u * h(2, 1)) / w,
                            (h(1, 0) - v * h(2, 0)) / w, (h(1, 1) - v * h(2, 1)) / w);
        const cv::Matx22d JtJ = J.t() * J; // its smaller eigenvalue: the board's least scale
        const double tr = JtJ(0, 0) + JtJ(1, 1),
                     det = JtJ(0, 0) * JtJ(1, 1) - JtJ(0, 1) * JtJ(1, 0);
        const double smin = std::sqrt(
            std::max(0.0, tr / 2 - std::sqrt(std::max(0.0, tr * tr / 4 - det))));
        if (!std::isfinite(smin)) continue;
        int half = static_cast<int>(m * smin);
        half = std::min(std::max(half, MDQ_GRID_SUBPIX_MIN_HALF), MDQ_GRID_SUBPIX_MAX_HALF);
        std::vector<cv::Point2f> one(1, (*pts)[i]);
        cv::cornerSubPix(
            g, one, cv::Size(half, half), cv::Size(-1, -1),
            cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 40, 0.001));
        if (cv::norm(one[0] - (*pts)[i]) <= half) (*pts)[i] = one[0];
    }
}

// grids.h OUTPUT decision_margin: the grey-level range over 8 points on a circle of radius
// 0.25 x the distance to the nearest other point (a saddle's circle crosses both colours).
void set_contrast(const cv::Mat &g, std::vector<TagObs> *obs)
{
    for (TagObs &o : *obs) {
        double nd = HUGE_VAL;
        for (const TagObs &p : *obs)
            if (&p != &o)
                nd = std::min(nd, std::hypot(p.center[0] - o.center[0], p.center[1] - o.center[1]));
        if (!std::isfinite(nd)) nd = 8;
        double lo = HUGE_VAL, hi = -HUGE_VAL;
        for (int k = 0; k < 8; k++) {
            double a = k * M_PI / 4, v = grey_at(g, o.center[0] + 0.25 * nd * std::cos(a),
                                                 o.center[1] + 0.25 * nd * std::sin(a));
            lo = std::min(lo, v);
            hi = std::max(hi, v);
        }
        o.decision_margin = static_cast<float>(hi - lo);
    }
}

// grids.h CHECKERBOARD: HANDEDNESS and COLOUR on OpenCV's row-major corners c (cols x rows).
bool order_checkerboard(const mdq_board &b, const cv::Mat &g, std::vector<cv::Point2f> *c,
                        std::string *why)
{
    const int C = b.cols, R = b.rows;
    auto at = [&](int col, int row) -> cv::Point2f & { return (*c)[row * C + col]; };
    cv::Point2f ex = at(C - 1, 0) - at(0, 0), ey = at(0, R - 1) - at(0, 0);
    if (ex.x * ey.y - ex.y * ey.x < 0) // HANDEDNESS: mirrored rows
        for (int r = 0; r < R; r++) std::reverse(c->begin() + r * C, c->begin() + (r + 1) * C);
    double sum[2] = {0, 0};
    int n[2] = {0, 0};
    for (int r = 0; r + 1 < R; r++)
        for (int col = 0; col + 1 < C; col++) {
            cv::Point2f m = (at(col, r) + at(col + 1, r) + at(col, r + 1) + at(col + 1, r + 1)) *
                            0.25f;
            int k = (col + r) % 2;
            sum[k] += grey_at(g, m.x, m.y);
            n[k]++;
        }
    if (!n[0] || !n[1]) return false;
    double even = sum[0] / n[0], odd = sum[1] / n[1]; // even: black when in order
    if (std::fabs(even - odd) < MDQ_GRID_MIN_CONTRAST) {
        if (why)
            *why = "checkerboard: found, but its black and white squares differ by " +
                   std::to_string(static_cast<int>(std::fabs(even - odd))) +
                   " grey levels only: cannot tell its orientation";
        return false;
    }
    if (even > odd) std::reverse(c->begin(), c->end()); // COLOUR: turned 180 degrees
    return true;
}

bool order_symmetric(const mdq_board &b, std::vector<cv::Point2f> *c, std::string *why);

std::vector<TagObs> detect_checkerboard(const mdq_board &b, const cv::Mat &g,
                                        const mdq_intrinsics &K, std::string *why)
{
    std::vector<TagObs> out;
    std::vector<cv::Point2f> c;
    const cv::Size ps(b.cols, b.rows);
    bool found = cv::findChessboardCornersSB(g, ps, c, cv::CALIB_CB_NORMALIZE_IMAGE);
    if (!found || static_cast<int>(c.size()) != b.cols * b.rows) {
        if (why) {
            // Some checkerboard in view, only not this one whole?
            std::vector<cv::Point2f> part;
            bool some = cv::findChessboardCornersSB(g, cv::Size(3, 3), part, cv::CALIB_CB_LARGER);
            char buf[300];
            if (some)
                std::snprintf(buf, sizeof buf,
                              "checkerboard: a part or another size (%d corners) seen, not the "
                              "board's %d x %d inner corners whole: a checkerboard must be seen "
                              "whole (a charuco or aprilgrid board may be seen in part)",
                              static_cast<int>(part.size()), b.cols, b.rows);
            else
                std::snprintf(buf, sizeof buf,
                              "checkerboard: not found (%d x %d inner corners, the whole board "
                              "must be in view)",
                              b.cols, b.rows);
            *why = buf;
        }
        return out;
    }
    for (const cv::Point2f &p : c)
        if (!inside(p, g)) {
            if (why)
                *why = "checkerboard: a corner within 2 px of the image border: the whole "
                       "board must be in view";
            return out;
        }
    if (!(b.upright ? order_symmetric(b, &c, why) : order_checkerboard(b, g, &c, why))) {
        if (why && why->empty()) *why = "checkerboard: cannot tell its orientation";
        return out;
    }
    refine_saddles(g, MDQ_GRID_SUBPIX_CHECKER, &c);
    for (int i = 0; i < static_cast<int>(c.size()); i++) out.push_back(point_obs(i, c[i], K));
    set_contrast(g, &out);
    return out;
}

// grids.h CIRCLEGRID: of OpenCV's order and its turned / mirrored variants, the one whose
// points fit a homography of the board best among those facing the camera.
bool order_circlegrid(const mdq_board &b, std::vector<cv::Point2f> *c, std::string *why)
{
    const int C = b.cols, R = b.rows;
    std::vector<cv::Point2f> model;
    for (int r = 0; r < R; r++)
        for (int col = 0; col < C; col++) {
            double o[4][3];
            mdq_board_tag_corners(&b, r * C + col, o);
            model.emplace_back(static_cast<float>(o[0][0]), static_cast<float>(o[0][1]));
        }
    double best = HUGE_VAL, second = HUGE_VAL;
    std::vector<cv::Point2f> keep;
    for (int k = 0; k < 4; k++) {
        std::vector<cv::Point2f> v(c->size());
        for (int r = 0; r < R; r++)
            for (int col = 0; col < C; col++) {
                int rr = (k & 1) ? R - 1 - r : r, cc = (k & 2) ? C - 1 - col : col;
                v[r * C + col] = (*c)[rr * C + cc];
            }
        cv::Point2f ex = v[C - 1] - v[0], ey = v[(R - 1) * C] - v[0];
        if (ex.x * ey.y - ex.y * ey.x < 0) continue; // seen from behind
        cv::Mat H = cv::findHomography(model, v, 0);
        if (H.empty()) continue;
        std::vector<cv::Point2f> p;
        cv::perspectiveTransform(model, p, H);
        double e = 0;
        for (size_t i = 0; i < p.size(); i++) e += std::pow(cv::norm(p[i] - v[i]), 2);
        e = std::sqrt(e / p.size());
        if (e < best) {
            second = best;
            best = e;
            keep = v;
        } else if (e < second) {
            second = e;
        }
    }
    if (keep.empty() || !(best < MDQ_GRID_CIRCLE_ORDER_RATIO * second)) {
        if (why) *why = "circlegrid: found, but its orientation cannot be told";
        return false;
    }
    *c = keep;
    return true;
}

// grids.h CIRCLEGRID, symmetric: HANDEDNESS, then of the order and the order turned 180
// degrees the one whose rows run to the image's right; refused when the rows are within
// MDQ_GRID_SYMMETRIC_MAX_ROLL_DEG of vertical.
bool order_symmetric(const mdq_board &b, std::vector<cv::Point2f> *c, std::string *why)
{
    const char *what = b.target_type == MDQ_BOARD_CHECKERBOARD ? "checkerboard" : "circlegrid";
    const char *kind = b.target_type == MDQ_BOARD_CHECKERBOARD ? "an even x odd board"
                                                               : "an asymmetric grid";
    const int C = b.cols, R = b.rows;
    auto at = [&](int col, int row) -> cv::Point2f & { return (*c)[row * C + col]; };
    cv::Point2f ex = at(C - 1, 0) - at(0, 0), ey = at(0, R - 1) - at(0, 0);
    if (ex.x * ey.y - ex.y * ey.x < 0) // HANDEDNESS: mirrored rows
        for (int r = 0; r < R; r++) std::reverse(c->begin() + r * C, c->begin() + (r + 1) * C);
    ex = at(C - 1, 0) - at(0, 0);
    if (ex.x < 0) {
        std::reverse(c->begin(), c->end()); // turned 180 degrees
        ex = -ex;
    }
    double roll = std::atan2(ex.y, ex.x) * 180 / M_PI;
    if (std::fabs(roll) > MDQ_GRID_SYMMETRIC_MAX_ROLL_DEG) {
        if (why) {
            char buf[300];
            std::snprintf(buf, sizeof buf,
                          "%s: found, but a symmetric grid's rows at %.0f deg to the image's "
                          "rows (over %d): cannot tell its 180-degree orientation; keep its rows "
                          "within %d deg of horizontal or print %s",
                          what, std::fabs(roll), MDQ_GRID_SYMMETRIC_MAX_ROLL_DEG,
                          MDQ_GRID_SYMMETRIC_MAX_ROLL_DEG, kind);
            *why = buf;
        }
        return false;
    }
    return true;
}

std::vector<TagObs> detect_circlegrid(const mdq_board &b, const cv::Mat &g, const mdq_intrinsics &K,
                                      std::string *why)
{
    std::vector<TagObs> out;
    std::vector<cv::Point2f> c;
    const int flag = b.asymmetric_grid ? cv::CALIB_CB_ASYMMETRIC_GRID : cv::CALIB_CB_SYMMETRIC_GRID;
    bool found = cv::findCirclesGrid(g, cv::Size(b.cols, b.rows), c, flag);
    if (!found && !b.asymmetric_grid) { // rows near vertical: OpenCV finds it transposed
        std::vector<cv::Point2f> t;
        found = cv::findCirclesGrid(g, cv::Size(b.rows, b.cols), t, flag) &&
                static_cast<int>(t.size()) == b.cols * b.rows;
        if (found) {
            c.resize(t.size());
            for (int row = 0; row < b.rows; row++)
                for (int col = 0; col < b.cols; col++)
                    c[row * b.cols + col] = t[col * b.rows + row];
        }
    }
    if (!found || static_cast<int>(c.size()) != b.cols * b.rows) {
        if (why) {
            char buf[200];
            std::snprintf(buf, sizeof buf,
                          "circlegrid: not found (%d x %d %s, the whole grid must be in view)",
                          b.cols, b.rows, b.asymmetric_grid ? "asymmetric" : "symmetric");
            *why = buf;
        }
        return out;
    }
    for (const cv::Point2f &p : c)
        if (!inside(p, g)) {
            if (why)
                *why = "circlegrid: a circle within 2 px of the image border: the whole grid must "
                       "be in view";
            return out;
        }
    if (!(b.asymmetric_grid ? order_circlegrid(b, &c, why) : order_symmetric(b, &c, why)))
        return out;
    for (int i = 0; i < static_cast<int>(c.size()); i++) out.push_back(point_obs(i, c[i], K));
    set_contrast(g, &out);
    return out;
}

cv::Ptr<cv::aruco::CharucoBoard> charuco_board(const mdq_board &b)
{
    int d = mdq_board_dictionary(b.dictionary, nullptr, nullptr);
    if (d < 0) return nullptr;
    cv::Ptr<cv::aruco::Dictionary> dict = cv::aruco::getPredefinedDictionary(d);
    cv::Ptr<cv::aruco::CharucoBoard> board = cv::aruco::CharucoBoard::create(
        b.squares_x, b.squares_y, static_cast<float>(b.col_spacing_m),
        static_cast<float>(b.marker_size_m), dict);
    for (size_t i = 0; i < board->ids.size(); i++)
        board->ids[i] = b.marker_first_id + static_cast<int>(i);
    return board;
}

std::vector<TagObs> detect_charuco(const mdq_board &b, const cv::Mat &g, const mdq_intrinsics &K,
                                   std::string *why)
{
    std::vector<TagObs> out;
    cv::Ptr<cv::aruco::CharucoBoard> board = charuco_board(b);
    if (!board) {
        if (why) *why = std::string("charuco: unknown dictionary ") + b.dictionary;
        return out;
    }
    std::vector<std::vector<cv::Point2f>> mc, kept_c;
    std::vector<int> ids, kept_ids;
    cv::Ptr<cv::aruco::DetectorParameters> prm = cv::aruco::DetectorParameters::create();
    prm->cornerRefinementMethod = cv::aruco::CORNER_REFINE_NONE; // the corners are refined
    cv::aruco::detectMarkers(g, board->dictionary, mc, ids, prm);
    const int nm = static_cast<int>(board->ids.size());
    for (size_t i = 0; i < ids.size(); i++)
        if (ids[i] >= b.marker_first_id && ids[i] < b.marker_first_id + nm) {
            kept_c.push_back(mc[i]);
            kept_ids.push_back(ids[i]);
        }
    if (kept_ids.empty()) {
        if (why) {
            char buf[200];
            std::snprintf(buf, sizeof buf, "charuco: no marker of the board (%s ids %d-%d) found%s",
                          b.dictionary, b.marker_first_id, b.marker_first_id + nm - 1,
                          ids.empty() ? "" : " (other markers seen: wrong --board?)");
            *why = buf;
        }
        return out;
    }
    std::vector<cv::Point2f> cc;
    std::vector<int> cid;
    cv::aruco::interpolateCornersCharuco(kept_c, kept_ids, g, board, cc, cid);
    refine_charuco(b, paint_markers(g, kept_c, cc), cid, &cc);
    for (size_t i = 0; i < cc.size(); i++)
        if (inside(cc[i], g)) out.push_back(point_obs(cid[i], cc[i], K));
    std::sort(out.begin(), out.end(), [](const TagObs &a, const TagObs &c) { return a.id < c.id; });
    set_contrast(g, &out);
    if (static_cast<int>(out.size()) < MDQ_BOARD_MIN_POINTS) {
        if (why) {
            char buf[200];
            std::snprintf(buf, sizeof buf,
                          "charuco: %d corner(s) next to %d marker(s) found, a pose needs %d: "
                          "bring more of the board into view",
                          static_cast<int>(out.size()), static_cast<int>(kept_ids.size()),
                          MDQ_BOARD_MIN_POINTS);
            *why = buf;
        }
        out.clear();
    }
    return out;
}

} // namespace

std::vector<TagObs> detect_grid_points(const mdq_board &board, const cv::Mat &gray,
                                       const mdq_intrinsics &K, std::string *why)
{
    if (why) why->clear();
    if (gray.empty() || gray.type() != CV_8UC1) {
        if (why) *why = "not an 8-bit grey image";
        return {};
    }
    try {
        if (board.target_type == MDQ_BOARD_CHECKERBOARD)
            return detect_checkerboard(board, gray, K, why);
        if (board.target_type == MDQ_BOARD_CHARUCO) return detect_charuco(board, gray, K, why);
        if (board.target_type == MDQ_BOARD_CIRCLEGRID)
            return detect_circlegrid(board, gray, K, why);
        if (why) *why = "not a point-grid board";
    } catch (const cv::Exception &e) {
        if (why) *why = std::string("OpenCV: ") + e.msg;
    }
    return {};
}

// ------------------------------------------------------------------ GridPattern ----

bool GridPattern::init(const mdq_board &b, double margin_m, std::string *err)
{
    board_ = b;
    markers_.clear();
    bits_ = 0;
    if (b.target_type == MDQ_BOARD_CHECKERBOARD) {
        x0_ = -b.col_spacing_m; // point 0 is the top-left square's inner corner
        y0_ = -b.row_spacing_m;
    } else if (b.target_type == MDQ_BOARD_CHARUCO) {
        x0_ = y0_ = 0; // OpenCV's frame: the board's top-left corner
        cv::Ptr<cv::aruco::CharucoBoard> board = charuco_board(b);
        if (!board) {
            if (err) *err = std::string("unknown dictionary ") + b.dictionary;
            return false;
        }
        const cv::aruco::Dictionary &d = *board->dictionary;
        bits_ = d.markerSize + 2;
        for (int id : board->ids) {
            cv::Mat bits = cv::aruco::Dictionary::getBitsFromByteList(
                d.bytesList.rowRange(id, id + 1), d.markerSize);
            std::vector<uint8_t> m(static_cast<size_t>(bits_ * bits_), 0);
            for (int y = 0; y < d.markerSize; y++)
                for (int x = 0; x < d.markerSize; x++)
                    m[(y + 1) * bits_ + x + 1] = bits.at<uint8_t>(y, x) ? 1 : 0;
            markers_.insert(markers_.end(), m.begin(), m.end());
        }
    } else if (b.target_type == MDQ_BOARD_CIRCLEGRID) {
        const double r = MDQ_GRID_CIRCLE_DIAMETER * b.col_spacing_m / 2;
        extent_min[0] = extent_min[1] = -r;
        extent_max[0] = (b.asymmetric_grid ? 2 * (b.cols - 1) + (b.rows > 1 ? 1 : 0) : b.cols - 1) *
                            b.col_spacing_m +
                        r;
        extent_max[1] = (b.rows - 1) * b.row_spacing_m + r;
        for (int i = 0; i < 2; i++) {
            paper_min[i] = extent_min[i] - margin_m;
            paper_max[i] = extent_max[i] + margin_m;
        }
        return true;
    } else {
        if (err) *err = "not a point-grid board";
        return false;
    }
    extent_min[0] = x0_;
    extent_min[1] = y0_;
    extent_max[0] = x0_ + (b.cols + 1) * b.col_spacing_m;
    extent_max[1] = y0_ + (b.rows + 1) * b.row_spacing_m;
    for (int i = 0; i < 2; i++) {
        paper_min[i] = extent_min[i] - margin_m;
        paper_max[i] = extent_max[i] + margin_m;
    }
    return true;
}

int GridPattern::marker_at(int sx, int sy) const
{
    if ((sx + sy) % 2 == 0) return -1;   // black square
    int k = sy * (board_.cols + 1) + sx; // row-major over all squares; markers on the odd ones
    return k / 2;
}

double GridPattern::sample(double x, double y, double outside) const
{
    if (!(x >= paper_min[0] && x < paper_max[0] && y >= paper_min[1] && y < paper_max[1]))
        return outside;
    if (board_.target_type == MDQ_BOARD_CIRCLEGRID) { // the nearest circle's centre
        const double s = board_.col_spacing_m, r = MDQ_GRID_CIRCLE_DIAMETER * s / 2;
        int row = static_cast<int>(std::lround(y / s));
        row = std::min(std::max(row, 0), board_.rows - 1);
        const int step = board_.asymmetric_grid ? 2 : 1,
                  shift = board_.asymmetric_grid ? row % 2 : 0;
        int col = static_cast<int>(std::lround((x / s - shift) / step));
        col = std::min(std::max(col, 0), board_.cols - 1);
        double dx = x - (step * col + shift) * s, dy = y - row * s;
        return dx * dx + dy * dy < r * r ? 0.0 : 1.0;
    }
    double u = (x - x0_) / board_.col_spacing_m, v = (y - y0_) / board_.row_spacing_m;
    if (u < 0 || v < 0 || u >= board_.cols + 1 || v >= board_.rows + 1) return 1.0;
    int sx = static_cast<int>(u), sy = static_cast<int>(v);
    if ((sx + sy) % 2 == 0) return 0.0;
    if (board_.target_type != MDQ_BOARD_CHARUCO) return 1.0;
    double s = board_.col_spacing_m, m = board_.marker_size_m;
    double mx = (x - x0_ - sx * s - (s - m) / 2) / m * bits_,
           my = (y - y0_ - sy * s - (s - m) / 2) / m * bits_;
    if (mx < 0 || my < 0 || mx >= bits_ || my >= bits_) return 1.0;
    int k = marker_at(sx, sy);
    return markers_[static_cast<size_t>(k) * bits_ * bits_ + static_cast<int>(my) * bits_ +
                    static_cast<int>(mx)];
}

std::vector<GridPattern::Rect> GridPattern::black_rects() const
{
    std::vector<Rect> r;
    if (board_.target_type == MDQ_BOARD_CIRCLEGRID) { // each circle as horizontal strips
        const double s = board_.col_spacing_m, rad = MDQ_GRID_CIRCLE_DIAMETER * s / 2;
        const int n = MDQ_GRID_CIRCLE_STRIPS;
        for (int row = 0; row < board_.rows; row++)
            for (int col = 0; col < board_.cols; col++) {
                double cx = (board_.asymmetric_grid ? 2 * col + row % 2 : col) * s, cy = row * s;
                for (int k = 0; k < n; k++) {
                    double y0 = -rad + 2 * rad * k / n, y1 = -rad + 2 * rad * (k + 1) / n;
                    double ym = 0.5 * (y0 + y1), hw = std::sqrt(std::max(0.0, rad * rad - ym * ym));
                    r.push_back({cx - hw, cy + y0, cx + hw, cy + y1});
                }
            }
        return r;
    }
    const double cw = board_.col_spacing_m, ch = board_.row_spacing_m;
    for (int sy = 0; sy <= board_.rows; sy++)
        for (int sx = 0; sx <= board_.cols; sx++) {
            double X = x0_ + sx * cw, Y = y0_ + sy * ch;
            if ((sx + sy) % 2 == 0) {
                r.push_back({X, Y, X + cw, Y + ch});
                continue;
            }
            if (board_.target_type != MDQ_BOARD_CHARUCO) continue;
            double m = board_.marker_size_m, c = m / bits_, mx = X + (cw - m) / 2,
                   my = Y + (ch - m) / 2;
            const uint8_t *bits = &markers_[static_cast<size_t>(marker_at(sx, sy)) * bits_ * bits_];
            for (int y = 0; y < bits_; y++)
                for (int x = 0; x < bits_;) {
                    if (bits[y * bits_ + x]) {
                        x++;
                        continue;
                    }
                    int e = x;
                    while (e < bits_ && !bits[y * bits_ + e]) e++;
                    r.push_back({mx + x * c, my + y * c, mx + e * c, my + (y + 1) * c});
                    x = e;
                }
        }
    return r;
}

} // namespace mdq
