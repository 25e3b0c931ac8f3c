/*
 * tagdetect.h - the image side of mdq-detect, shared with its tests and bench_detect so
 *               they measure exactly what the tool runs: AprilTag detection, edge-based
 *               corner refinement, and the board pose through board.h.
 *               C++17 on OpenCV and libapriltag.
 *
 * PIXELS: OpenCV's convention (pixel (u, v) centred on integer (u, v)). libapriltag 3.x
 * reports corners with pixel centres at half-integers (its refine_edges samples pixel i at
 * i + 1/2), so detect() subtracts 1/2 from every AprilTag coordinate. bench_detect measured
 * the offset on rendered images (docs/vision.md).
 *
 * CORNER REFINEMENT (refine_corners): each of the four outer edges of a tag's black square
 * is located again on the full-resolution image: at points along the edge (inside the
 * data columns, the corner columns left out) the grey-level profile across the edge is
 * sampled, and the edge point is the centroid of the signed derivative within +-w px of
 * the current estimate (two passes), w = 0.8 cell where the tag's code says the cell
 * inside the border is black, 0.4 cell where it is white, clamped to [1, 4] px
 * (distance-adaptive: the window never reaches the next edge). The edge points are undistorted exactly
 * (undistort_exact in tagrender.h) and a straight line is fitted to them in normalised
 * coordinates (where a straight edge of the board is straight), with one pass of outlier
 * rejection; the corners are the intersections of neighbouring lines. Reversed-border
 * families (cells == NULL) sample the whole edge with w = 0.4 cell. A tag whose cells are
 * smaller than min_cell_px, or whose refit moves a corner by more than max_shift_px, keeps
 * its AprilTag corners (undistorted the same way).
 *
 * Distortion: refined corners are produced UNDISTORTED (pinhole pixels of the same K), and
 * the pose is computed from them with zero distortion; `corners` keeps the distorted
 * pixel positions (for drawing and for tag_detections_t).
 */
#ifndef MDQ_TAGDETECT_H
#define MDQ_TAGDETECT_H

#include "board.h"

#include <opencv2/core.hpp>

#include <string>
#include <vector>

struct apriltag_detector;
struct apriltag_family;

namespace mdq {

struct TagObs {
    int id = -1;
    int hamming = 0;
    float decision_margin = 0;
    double corners[4][2] = {};      /* distorted pixels, AprilTag order (board.h) */
    double center[2] = {};          /* distorted pixels */
    double corners_ud[4][2] = {};   /* undistorted pixels (K, no distortion) */
    bool refined = false;           /* corners came from refine_corners */
    double cell_across_px[4] = {};  /* the cell size across edge e (corner e -> e + 1), px,
                                       from AprilTag's corners (as refine_corners measures
                                       it); 0 = unknown. board.h EDGE BIAS. */
};

struct DetectOptions {
    float quad_decimate = 2.0f;     /* libapriltag quad_decimate (docs/vision.md: why 2) */
    float quad_sigma = 0.0f;
    int nthreads = 1;
    int max_hamming = 1;            /* detections with more corrected bits are dropped */
    double border_margin_cells = 1.0; /* drop tags with a corner closer to the image border
                                       than this many cells (at least 2 px): a tag cut by
                                       the border is decoded with a corner on the border */
    bool refine = true;             /* edge-based corner refinement */
    double min_cell_px = MDQ_BOARD_MIN_REFINE_CELL_PX; /* refine only tags with cells
                                       (board.h mdq_board_cell_px) at least this big:
                                       smaller ones measured better unrefined (vision.md) */
    double max_shift_px = 1.5;      /* refuse a refinement moving a corner further */
    double wide_cell_px = 0.0;      /* cells at least this big: also sample edges with a
                                       white cell inside (see refine_corners) */
    int black_border = 0;           /* tags' black border in cells: 0 = the family's own;
                                       board.h's black_border (Kalibr boards: 2) */
    double redetect_cell_px = 3.0;  /* REDETECT: with quad_decimate > 1, detect again at 1
                                       when no tag or the median tag's cells are under
                                       this (px); 0 = never (docs/vision.md) */
    int debias_edges = 0;           /* DEBIAS (experimental, off): refine() moves every edge
                                       of a tag left with AprilTag's corners (1), or of every
                                       tag (2), inward by edge_bias_px (board.h EDGE
                                       BIAS): the bias measured at the renderer's blur
                                       0.7 px, so right only
                                       for a camera that blurs as much (docs/vision.md
                                       "Rotation at distance"); the covariance still carries
                                       the whole bias */
};

class TagDetector {
public:
    TagDetector() = default;
    ~TagDetector();
    TagDetector(const TagDetector &) = delete;
    TagDetector &operator=(const TagDetector &) = delete;

    /* false + *err when the family is unknown. "checkerboard", "charuco" and "circlegrid"
       (board.h POINT GRIDS' family) make a detector that finds no tag (detect empty,
       refine false). */
    bool init(const std::string &family, const DetectOptions &opt, std::string *err);
    /* AprilTag detections of an 8-bit grey image (continuous or not), OpenCV pixels,
       corners_ud filled by undistorting the corners (no refinement). Sorted by id.
       REDETECT: when quad_decimate > 1 found no tag, or tags whose median cell is under
       redetect_cell_px, the image is searched again at quad_decimate 1, and that pass is
       returned unless it found fewer tags (the decimated quad search loses far tags: at 2 m the 6x6
       board of 40 mm tags gave 17 of 36 and 3x the rotation error). Not thread-safe (one
       detector per thread). full_resolution (nullable): true when the image was searched
       at quad_decimate 1 (quad_decimate <= 1, or REDETECT's pass ran). */
    std::vector<TagObs> detect(const cv::Mat &gray, const mdq_intrinsics &K,
                               bool *full_resolution = nullptr) const;
    /* The same detections at quad_decimate 1 whatever the options say (no REDETECT): for a
       caller that knows tags are missing (kalibrgrid.h MISSING TAGS). */
    std::vector<TagObs> detect_full(const cv::Mat &gray, const mdq_intrinsics &K) const;
    /* The tag's cells (tagrender.h's layout, 1 = white), total_width^2 values; false when
       id is not in the family. */
    bool cells(int id, std::vector<uint8_t> *out) const;
    /* refine_corners with this family's cells for obs->id, then DEBIAS when asked (also for
       a tag that keeps AprilTag's corners, whose return is false). */
    bool refine(const cv::Mat &gray, const mdq_intrinsics &K, TagObs *obs) const;
    const DetectOptions &options() const { return opt_; }
    int total_width() const { return total_; }
    int width_at_border() const { return wab_; }

private:
    std::vector<TagObs> detect_at(const cv::Mat &gray, const mdq_intrinsics &K,
                                  float decimate) const;
    DetectOptions opt_;
    std::string family_;
    apriltag_family *fam_ = nullptr;
    apriltag_detector *td_ = nullptr;
    int wab_ = 0, total_ = 0;
};

/* Refines obs->corners_ud (and obs->corners, re-distorted) in place as described above;
   returns true when the refined corners were taken. */
bool refine_corners(const cv::Mat &gray, const mdq_intrinsics &K, int width_at_border,
                    int total_width, const uint8_t *cells, const DetectOptions &opt,
                    TagObs *obs);

/* DEBIAS: every edge e of obs moved inward by b[e] px in the undistorted corners (each
   corner solves n_a . d = -b_a, n_b . d = -b_b for its two edges); obs->corners follows
   (re-distorted). False (obs unchanged) for a degenerate quad. */
bool move_edges_inward(const mdq_intrinsics &K, const double b[4], TagObs *obs);

/* Distorted pixel of a normalised camera point (OpenCV model, up to 8 coefficients). */
void distort_normalized(const mdq_intrinsics &K, double x, double y, double *u, double *v);

/* Board pose from the observations: use_undistorted picks corners_ud with a distortion-free
   copy of K (the refined pipeline) or corners with K's distortion (the plain pipeline).
   Tags not on the board are ignored. reject_outlier_tags (3 or more tags): a first solve,
   then tags whose own RMS reprojection error exceeds max(1 px, 5 x the median tag's) are
   dropped and the pose solved again. used (nullable) receives the ids that went in.
   COVARIANCE EDGE BIAS: the pose's covariance (board.h POSE COVARIANCE) gets every used
   edge's outward bias edge_bias_px(cell_across_px[e], refined) (board.h cov_edge_bias_px),
   when every used tag's cell_across_px is known; else opt's cov_radial_bias_px. */
mdq_board_status board_pose(const mdq_board &board, const mdq_intrinsics &K,
                            const std::vector<TagObs> &obs, bool use_undistorted,
                            bool reject_outlier_tags, const mdq_board_pose_options *opt,
                            mdq_board_pose *pose, std::vector<int> *used, char *err,
                            size_t errlen);

/* EDGE BIAS: board.h's mdq_board_edge_bias_px (the table is there, shared with
   mdqd, which does not link libapriltag). */
double edge_bias_px(double cell_across_px, bool refined);

}  // namespace mdq

#endif /* MDQ_TAGDETECT_H */
