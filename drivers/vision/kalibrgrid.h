/*
 * kalibrgrid.h - finding the tags of a board in an image, Kalibr's aprilgrid included
 *                (board.h layout kalibr). C++17 on OpenCV and libapriltag.
 *
 * WHY: Kalibr's corner squares touch every tag at its four corners. After the optics' blur
 * the thresholded image joins them through the touching points, and libapriltag (black
 * regions 4-connected) then sees one black blob for a tag and its squares and fits no quad:
 * measured on images rendered from Kalibr's drawing (tests/test_board_kalibr.cpp), a single
 * pass found 2 to 17 of 20 tags.
 *
 * HOW (layout kalibr): detect; if no tag of the board is found, detect on a copy whose white
 * is grown by one pixel (a 3x3 grey dilation, which cuts the joins) for a seed. Fit the
 * homography board plane -> undistorted pixels to every corner found so far, paint every
 * corner square (board.h), grown by one pixel, white in a copy of the image, and detect
 * again; repeat while new tags appear (at most MDQ_KALIBR_PASSES detections after the
 * first). The squares are painted at their own size, so the tags' edges are untouched
 * except for about a pixel at each corner; the corners are still refined on the caller's
 * original image (TagDetector::refine). Layout mdq: one plain detection, and MISSING TAGS.
 *
 * MISSING TAGS (layout mdq; a detection that was not at quad_decimate 1): when a board tag
 * was not found although its four corners, predicted through the homography of the tags
 * found, fall inside the image by the detector's border margin, the image is searched
 * again at quad_decimate 1 (TagDetector::detect_full) and every tag of either pass kept,
 * the full-resolution corners where both found it. The decimated quad search loses the
 * tags of a far, steep board, not only of one with small cells (REDETECT): at 1.2 m, tilt
 * 51 deg (tests/test_detect_far.cpp) it found 2 of 36, quad_decimate 1 all 36, and the
 * pose error fell from 0.148 to under 0.03 deg (docs/vision.md "One far AprilTag board").
 * A tag hidden by something in front of the board costs that second pass on every image.
 */
#ifndef MDQ_KALIBRGRID_H
#define MDQ_KALIBRGRID_H

#include "board.h"
#include "tagdetect.h"

#include <opencv2/core.hpp>

#include <string>
#include <vector>

#define MDQ_KALIBR_PASSES 3

namespace mdq {

/* The board's tags in the 8-bit grey image (TagDetector::detect's output, sorted by id:
   corners from the painted copy, not yet refined). det must have been initialised with the
   board's family and black_border. Tags not on the board are kept (as detect keeps them). */
std::vector<TagObs> detect_board_tags(const TagDetector &det, const mdq_board &board,
                                      const cv::Mat &gray, const mdq_intrinsics &K);
/* The same, and when nothing usable is found the reason in *why (nullable; "" otherwise):
   aprilgrid "no tags detected (looking for FAMILY)". POINT GRIDS (board.h target_type
   checkerboard, charuco, circlegrid): both forms return grids.h's detect_grid_points (det
   unused, but initialised with the board's family: TagDetector::init takes those three
   names as families without tags). */
std::vector<TagObs> detect_board_tags(const TagDetector &det, const mdq_board &board,
                                      const cv::Mat &gray, const mdq_intrinsics &K,
                                      std::string *why);

/* MISSING TAGS: how many of the board's tags are not in obs although their four corners,
   predicted through the homography (board plane -> undistorted pixels) fitted to every
   corner of the board tags in obs, lie inside K's image by det's border margin
   (DetectOptions border_margin_cells cells of the predicted tag, at least 2 px). 0 when obs
   holds no board tag. */
int missing_board_tags(const TagDetector &det, const mdq_board &board,
                       const std::vector<TagObs> &obs, const mdq_intrinsics &K);

}  // namespace mdq

#endif /* MDQ_KALIBRGRID_H */
