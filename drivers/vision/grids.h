/*
 * grids.h - finding board.h's POINT GRIDS (target_type checkerboard, charuco, circlegrid)
 *           in an image, and their pattern for the renderer. C++17 on OpenCV 4.6 (calib3d;
 *           charuco: the contrib module aruco).
 *
 * OUTPUT: one TagObs per point found, as tagdetect.h's tags are (board.h POINT GRIDS):
 * id = the point's id, corners[0..3] = the point (distorted pixels, OpenCV's convention),
 * corners_ud[0..3] = the point undistorted (K, no distortion), center = the point,
 * refined = false, cell_across_px = 0, hamming 0, decision_margin = the grey-level contrast
 * around the point (the range of 8 samples on a circle of 0.25 x the distance to the
 * nearest other point: a saddle's circle crosses both colours), so a consumer's margin
 * threshold (mdqd's min_decision_margin, 20) keeps the points of a readable board. Sorted
 * by id. So the callers of
 * kalibrgrid.h's detect_board_tags and tagdetect.h's board_pose (mdq-detect, the tests)
 * take any board type the same way.
 *
 * CHECKERBOARD: cv::findChessboardCornersSB (the whole board, cols x rows inner corners:
 * a partial board is refused, *why names it), then the order fixed so that ids follow the
 * board, not the image: (1) HANDEDNESS: the board faces the camera, so the image of the
 * board's x (along a row) turned to its y (down the rows) turns clockwise in the image
 * (u right, v down); OpenCV may return the rows mirrored, then each row is reversed. (2)
 * COLOUR: the square inside corners (c, r), (c+1, r), (c, r+1), (c+1, r+1) is black when
 * c + r is even (board.h: top-left square black); the mean grey at the inner squares'
 * centres of either parity says whether the order is turned 180 degrees, then it is
 * reversed. The board being even x odd squares (board.h refuses the others), a 180-degree
 * turn swaps the two parities, so the test always decides (a contrast under
 * MDQ_GRID_MIN_CONTRAST grey levels is refused as unreadable).
 *
 * CHARUCO: cv::aruco::detectMarkers with the board's dictionary (markers not of the board
 * dropped), cv::aruco::interpolateCornersCharuco (local homographies, no camera model; its
 * cornerSubPix), corner ids as OpenCV's. A partial board gives the corners next to found
 * markers; fewer than board.h's MDQ_BOARD_MIN_POINTS are refused here (empty, *why).
 *
 * CHECKERBOARD, UPRIGHT (board.h orientation: upright): the order as CIRCLEGRID, SYMMETRIC
 * below (HANDEDNESS, then the way up whose first row runs right, refused past
 * MDQ_GRID_SYMMETRIC_MAX_ROLL_DEG), not the colours: for a board that is itself turned 180
 * degrees (12 x 10 squares, say).
 *
 * CIRCLEGRID, SYMMETRIC (asymmetricGrid false): cv::findCirclesGrid with
 * CALIB_CB_SYMMETRIC_GRID (the whole grid, else refused; OpenCV finds a grid whose rows are
 * near vertical only as rows x cols, then transposed), the rows un-mirrored (HANDEDNESS),
 * and of the order and the order turned 180 degrees (the two look the same) the one whose
 * first row runs to the image's right (u growing): the pose assumes the camera is within 90
 * degrees of upright about its axis to the board. When the first row is more than
 * MDQ_GRID_SYMMETRIC_MAX_ROLL_DEG from the image's horizontal the two cannot be told apart
 * reliably and the grid is refused with *why (docs/vision.md "Point grids").
 *
 * CIRCLEGRID (asymmetric, board.h): cv::findCirclesGrid with CALIB_CB_ASYMMETRIC_GRID
 * (the whole grid, else refused with *why), then of OpenCV's order, it turned 180 degrees
 * and either mirrored, the one facing the camera (HANDEDNESS) whose points fit a
 * homography of the board best, when its RMS is under MDQ_GRID_CIRCLE_ORDER_RATIO x the
 * next one's (else refused: orientation unknown). The centre is OpenCV's blob centre: the
 * centre of the circle's image, which is not the image of its centre under perspective
 * (docs/vision.md "Point grids" has what it costs). Not refined further. The pattern:
 * black circles of diameter MDQ_GRID_CIRCLE_DIAMETER x spacingMeters.
 *
 * SADDLE REFINEMENT (checkerboard, charuco): every point is refined again with cv::cornerSubPix, alone, in a
 * window of half-size ratio x (the distance to its nearest neighbour point), clamped to
 * [MDQ_GRID_SUBPIX_MIN_HALF, MDQ_GRID_SUBPIX_MAX_HALF] px; checkerboard ratio
 * MDQ_GRID_SUBPIX_CHECKER. Charuco: first every detected marker's quad, 1 px larger, is
 * painted the paper's white (the 90th percentile of grey over the corners' bounding box), so
 * the window sees only the two black squares meeting at the corner; the window's
 * half-size is MDQ_GRID_SUBPIX_CHECKER x squareSize times the board's least scale at the
 * corner (the smaller singular value of the Jacobian of the homography fitted to all the
 * view's corners, px/m: tilt and roll included), clamped likewise.
 * Measured on rendered images (tests/test_grids.cpp, docs/vision.md "Point grids"):
 * findChessboardCornersSB's own corners gave 5x the translation error of cornerSubPix's,
 * and OpenCV 4.6's interpolateCornersCharuco returned its corners 0.5 px off in u and v.
 *
 * Points closer than MDQ_GRID_BORDER_PX to the image border are dropped (checkerboard: the
 * board is then refused as partial).
 */
#ifndef MDQ_GRIDS_H
#define MDQ_GRIDS_H

#include "board.h"
#include "tagdetect.h"

#include <opencv2/core.hpp>

#include <string>
#include <vector>

#define MDQ_GRID_MIN_CONTRAST 10.0
#define MDQ_GRID_BORDER_PX 2.0
#define MDQ_GRID_SUBPIX_CHECKER 0.35
#define MDQ_GRID_SUBPIX_MIN_HALF 2
#define MDQ_GRID_SUBPIX_MAX_HALF 8
#define MDQ_GRID_CIRCLE_ORDER_RATIO 0.5
#define MDQ_GRID_SYMMETRIC_MAX_ROLL_DEG 60   /* symmetric circle grid: rows' angle, deg */
#define MDQ_GRID_CIRCLE_DIAMETER MDQ_BOARD_CIRCLE_DIAMETER   /* x spacingMeters (board.h) */
#define MDQ_GRID_CIRCLE_STRIPS 48      /* black_rects: strips per circle */

namespace mdq {

/* The board's points in the 8-bit grey image (OUTPUT above). Empty, with the reason in *why
   (nullable; one line, e.g. "checkerboard: not found (7 x 6 inner corners, the whole board
   must be in view)"), when none can be used. */
std::vector<TagObs> detect_grid_points(const mdq_board &board, const cv::Mat &gray,
                                       const mdq_intrinsics &K, std::string *why);

/* The printed pattern of a point-grid board at board-frame point (x, y) m (board.h): 0 black,
   1 white, `outside` beyond the paper (the squares plus `margin_m` of white). */
class GridPattern {
public:
    bool init(const mdq_board &board, double margin_m, std::string *err);
    double sample(double x, double y, double outside) const;
    double paper_min[2] = {0, 0}, paper_max[2] = {0, 0};    /* m, board frame */
    double extent_min[2] = {0, 0}, extent_max[2] = {0, 0};  /* the squares */
    /* Black squares and marker cells as rectangles (board frame, m), for sheets. */
    struct Rect { double x0, y0, x1, y1; };
    std::vector<Rect> black_rects() const;

private:
    mdq_board board_{};
    double x0_ = 0, y0_ = 0;        /* board-frame position of the top-left square's corner */
    int bits_ = 0;                  /* charuco: marker bits across (plus a 1-cell border) */
    std::vector<uint8_t> markers_;  /* charuco: per marker bits_ * bits_, 1 = white */
    int marker_at(int sx, int sy) const;   /* marker index of square (sx, sy) or -1 */
};

}  // namespace mdq

#endif /* MDQ_GRIDS_H */
