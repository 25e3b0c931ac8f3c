// kalibrgrid.cpp - tags of a Kalibr aprilgrid despite its corner squares; the contract is
// in kalibrgrid.h.
#include "kalibrgrid.h"

#include "grids.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <map>

namespace mdq
{

namespace
{

// Board-plane point -> distorted pixel through the homography H (board -> undistorted px).
cv::Point2d to_pixel(const cv::Matx33d &H, const mdq_intrinsics &K, double x, double y)
{
    cv::Vec3d p = H * cv::Vec3d(x, y, 1);
    double u = p[0] / p[2], v = p[1] / p[2];
    double yn = (v - K.K[5]) / K.K[4], xn = (u - K.K[2] - K.K[1] * yn) / K.K[0];
    double ud, vd;
    distort_normalized(K, xn, yn, &ud, &vd);
    return {ud, vd};
}

// Number of observed tags that are on the board.
int on_board(const mdq_board &b, const std::vector<TagObs> &obs)
{
    int n = 0;
    for (const auto &o : obs) {
        double c[4][3];
        n += mdq_board_tag_corners(&b, o.id, c) == MDQ_BOARD_OK;
    }
    return n;
}

// The homography board plane -> undistorted pixels fitted to every corner of the observed
// board tags (n_used: how many tags went in); empty when no tag is on the board.
cv::Mat board_homography(const mdq_board &b, const std::vector<TagObs> &obs, double *side_px,
                         int *n_used)
{
    std::vector<cv::Point2d> bp, ip;
    double side = 0;
    int n = 0;
    for (const auto &o : obs) {
        double c[4][3];
        if (mdq_board_tag_corners(&b, o.id, c) != MDQ_BOARD_OK) continue;
        for (int j = 0; j < 4; j++) {
            bp.emplace_back(c[j][0], c[j][1]);
            ip.emplace_back(o.corners_ud[j][0], o.corners_ud[j][1]);
            side += std::hypot(o.corners_ud[j][0] - o.corners_ud[(j + 1) % 4][0],
                               o.corners_ud[j][1] - o.corners_ud[(j + 1) % 4][1]);
        }
        n++;
    }
    if (side_px) *side_px = n ? side / (4.0 * n) : 0;
    if (n_used) *n_used = n;
    return n ? cv::findHomography(bp, ip, 0) : cv::Mat();
}

// Every tag of either pass, sorted by id; a tag both found keeps `later`'s corners.
std::vector<TagObs> merge_passes(const std::vector<TagObs> &first, const std::vector<TagObs> &later)
{
    std::map<int, TagObs> by_id;
    for (const auto &o : first) by_id[o.id] = o;
    for (const auto &o : later) by_id[o.id] = o;
    std::vector<TagObs> merged;
    merged.reserve(by_id.size());
    for (const auto &kv : by_id) merged.push_back(kv.second);
    return merged;
}

} // namespace

int missing_board_tags(const TagDetector &det, const mdq_board &b, const std::vector<TagObs> &obs,
                       const mdq_intrinsics &K)
{
    cv::Mat Hm = board_homography(b, obs, nullptr, nullptr);
    if (Hm.empty()) return 0;
    cv::Matx33d H(reinterpret_cast<const double *>(Hm.data));
    std::vector<char> found(static_cast<size_t>(mdq_board_ntags(&b)), 0);
    for (const auto &o : obs) {
        int k = o.id - b.first_id;
        if (k >= 0 && k < static_cast<int>(found.size())) found[static_cast<size_t>(k)] = 1;
    }
    int missing = 0;
    for (size_t k = 0; k < found.size(); k++) {
        double c[4][3];
        if (found[k] ||
            mdq_board_tag_corners(&b, b.first_id + static_cast<int>(k), c) != MDQ_BOARD_OK)
            continue;
        cv::Point2d px[4];
        double per = 0;
        for (int j = 0; j < 4; j++) px[j] = to_pixel(H, K, c[j][0], c[j][1]);
        for (int j = 0; j < 4; j++) per += cv::norm(px[(j + 1) % 4] - px[j]);
        double margin = std::max(2.0, det.options().border_margin_cells * per / 4 /
                                          std::max(1, det.width_at_border()));
        bool inside = std::isfinite(per);
        for (int j = 0; j < 4; j++)
            inside = inside && px[j].x >= margin && px[j].y >= margin &&
                     px[j].x <= K.width - 1 - margin && px[j].y <= K.height - 1 - margin;
        missing += inside;
    }
    return missing;
}

std::vector<TagObs> detect_board_tags(const TagDetector &det, const mdq_board &b,
                                      const cv::Mat &gray, const mdq_intrinsics &K,
                                      std::string *why)
{
    if (b.target_type != MDQ_BOARD_APRILGRID) return detect_grid_points(b, gray, K, why);
    std::vector<TagObs> obs = detect_board_tags(det, b, gray, K);
    if (why) {
        why->clear();
        if (obs.empty()) *why = std::string("no tags detected (looking for ") + b.family + ")";
    }
    return obs;
}

std::vector<TagObs> detect_board_tags(const TagDetector &det, const mdq_board &b,
                                      const cv::Mat &gray, const mdq_intrinsics &K)
{
    if (b.target_type != MDQ_BOARD_APRILGRID) return detect_grid_points(b, gray, K, nullptr);
    bool full = true;
    std::vector<TagObs> obs = det.detect(gray, K, &full);
    if (b.layout != MDQ_BOARD_LAYOUT_KALIBR || gray.empty()) {
        if (!full && missing_board_tags(det, b, obs, K) > 0) // MISSING TAGS
            obs = merge_passes(obs, det.detect_full(gray, K));
        return obs;
    }
    const int ntags = mdq_board_ntags(&b);
    std::vector<TagObs> seed = obs;
    if (on_board(b, seed) == 0) {
        cv::Mat grown;
        cv::dilate(gray, grown, cv::Mat::ones(3, 3, CV_8U));
        seed = det.detect(grown, K);
        if (on_board(b, seed) == 0) return obs;
    }
    const double s = b.tag_size, g = b.tag_spacing * s, p = s * (1 + b.tag_spacing);
    for (int pass = 0; pass < MDQ_KALIBR_PASSES; pass++) {
        double side_px = 0;
        int n = 0;
        cv::Mat Hm = board_homography(b, seed, &side_px, &n);
        if (n == 0 || Hm.empty()) break;
        cv::Matx33d H(reinterpret_cast<const double *>(Hm.data));
        // One pixel in board units, from the tags' mean side.
        double grow = s / std::max(1.0, side_px);
        cv::Mat painted = gray.clone();
        for (int j = 0; j <= b.rows; j++)
            for (int i = 0; i <= b.cols; i++) {
                double x0 = i * p - g - grow, x1 = i * p + grow;
                double y0 = j * p - g - grow, y1 = j * p + grow;
                cv::Point2d q[4] = {to_pixel(H, K, x0, y0), to_pixel(H, K, x1, y0),
                                    to_pixel(H, K, x1, y1), to_pixel(H, K, x0, y1)};
                std::vector<cv::Point> poly;
                bool finite = true;
                for (const auto &pt : q) {
                    finite = finite && std::isfinite(pt.x) && std::isfinite(pt.y) &&
                             std::fabs(pt.x) < 1e6 && std::fabs(pt.y) < 1e6;
                    poly.emplace_back(static_cast<int>(std::lround(pt.x * 16)),
                                      static_cast<int>(std::lround(pt.y * 16)));
                }
                if (finite) cv::fillConvexPoly(painted, poly, cv::Scalar(255), cv::LINE_8, 4);
            }
        // Keep every tag either pass found (the later pass's corners when both did).
        std::vector<TagObs> merged = merge_passes(obs, det.detect(painted, K));
        bool more = on_board(b, merged) > on_board(b, obs);
        obs = merged;
        seed = obs;
        if (!more || on_board(b, obs) == ntags) break;
    }
    return obs;
}

} // namespace mdq
