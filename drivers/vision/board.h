/*
 * board.h - AprilTag board model, camera intrinsics and board pose from tag corners
 *           (C-callable; implemented in C++17 on OpenCV in board.cpp).
 *
 * Shared by mdqd (drivers/mdqd), mdq-sim and the image detector (mdq-detect).
 *
 * BOARD YAML (Kalibr aprilgrid keys, OpenCV FileStorage or plain YAML 1.0):
 *     target_type: aprilgrid      # required, the only type
 *     tagCols: 6                  # 1..64
 *     tagRows: 6                  # 1..64
 *     tagSize: 0.04               # metres, black square edge, (0, 10]
 *     tagSpacing: 0.3             # gap / tagSize, [0, 10]
 *     family: tag36h11            # optional (default tag36h11)
 *     firstId: 0                  # optional (default 0), >= 0
 * Layout (fixed): tag id = firstId + row*tagCols + col, row 0 at the top of the printed
 * board, col 0 at the left; p = tagSize*(1 + tagSpacing); the black square of tag (row, col)
 * spans x in [col*p, col*p + tagSize], y in [row*p, row*p + tagSize]. Board frame: origin
 * at the top-left outer corner of tag firstId's black square, x right, y down, z into the
 * board. A single tag is a 1x1 grid.
 *
 * CORNER ORDER: AprilTag's (apriltag.h: "wrap counter-clock wise"; apriltag_pose.c object
 * points (-1,1), (1,1), (1,-1), (-1,-1) in the tag frame x right, y down):
 *     corner 0 = bottom-left  (x0,     y0 + s)      corner 1 = bottom-right (x0 + s, y0 + s)
 *     corner 2 = top-right    (x0 + s, y0)          corner 3 = top-left     (x0,     y0)
 * with (x0, y0) the tag's top-left corner and s = tagSize, board frame. This is also the
 * order SOLVEPNP_IPPE_SQUARE wants (relative to the tag centre: (-s/2, s/2), (s/2, s/2),
 * (s/2, -s/2), (-s/2, -s/2)).
 *
 * INTRINSICS YAML: OpenCV FileStorage as calibrateCamera samples write it:
 *     camera_matrix (3x3), distortion_coefficients (1xN or Nx1, N in {0,4,5,8,12,14}),
 *     image_width, image_height (ints > 0).
 Both files are read with miniyaml.h (a bounded parser of the flat subset above: top-level
 * scalars and !!opencv-matrix nodes), not cv::FileStorage; anything outside it is E_PARSE.
 *
 * Poses: T_cam_board as q {w,x,y,z} (w >= 0) and t in METRES (board units).
 * Errors: every function returns an mdq_board_status and, when err != NULL, writes a
 * one-line reason (no newline) into err[errlen]. Nothing is allocated that the caller
 * must free; no function keeps a pointer past the call. Thread-safe (no global state).
 */
#ifndef MDQ_BOARD_H
#define MDQ_BOARD_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#define MDQ_BOARD_MAX_SIDE 64                                   /* tagCols, tagRows <= */
#define MDQ_BOARD_MAX_TAGS (MDQ_BOARD_MAX_SIDE * MDQ_BOARD_MAX_SIDE)
#define MDQ_BOARD_FAMILY_LEN 32

typedef enum {
    MDQ_BOARD_OK = 0,
    MDQ_BOARD_E_ARG,        /* NULL or out-of-range argument */
    MDQ_BOARD_E_IO,         /* file missing or unreadable */
    MDQ_BOARD_E_PARSE,      /* a key missing or out of range */
    MDQ_BOARD_E_NO_TAGS,    /* no observed tag belongs to the board */
    MDQ_BOARD_E_AMBIGUOUS,  /* single tag: the two IPPE solutions are too close to call */
    MDQ_BOARD_E_PNP,        /* solvePnP failed or produced a non-finite / behind-camera pose */
    MDQ_BOARD_E_REPROJ      /* RMS reprojection error above the caller's bound */
} mdq_board_status;

const char *mdq_board_status_name(mdq_board_status s);

typedef struct {
    char family[MDQ_BOARD_FAMILY_LEN];
    int first_id, cols, rows;
    double tag_size;        /* m */
    double tag_spacing;     /* ratio */
} mdq_board;

typedef struct {
    double K[9];            /* row-major camera matrix */
    double dist[14];        /* OpenCV order k1 k2 p1 p2 [k3 [k4 k5 k6 [s1..s4 [tx ty]]]] */
    int ndist;
    int width, height;
} mdq_intrinsics;

mdq_board_status mdq_board_load(const char *path, mdq_board *board, char *err, size_t errlen);
mdq_board_status mdq_board_intrinsics_load(const char *path, mdq_intrinsics *K,
                                           char *err, size_t errlen);

/* Number of tags on the board, and the board-frame corners (m, z = 0) of tag `id` in
   AprilTag order. MDQ_BOARD_E_ARG when id is not on the board. */
int mdq_board_ntags(const mdq_board *board);
mdq_board_status mdq_board_tag_corners(const mdq_board *board, int id, double obj[4][3]);

/* Project board-frame points (m) through T_cam_board and the intrinsics (with distortion).
   z_cam[i] (nullable) receives the camera-frame depth of each point. */
mdq_board_status mdq_board_project(const mdq_intrinsics *K, const double q_cam_board[4],
                                   const double t_cam_board[3], const double (*pts)[3],
                                   int n, double (*px)[2], double *z_cam);

typedef struct {
    int id;
    double corners[4][2];   /* pixels, AprilTag order, distorted (as detected) */
} mdq_board_tag_obs;

/* SINGLE-TAG AMBIGUITY. IPPE-square gives two poses for one square, mirror images about
 * the line of sight; the wrong one reprojects worse the more the tag is tilted and the more
 * of the image it covers. Both are compared as IPPE gives them, before any refinement
 * (refined, both usually descend into the same minimum and the ratio says ~1 on good
 * photos):
 *     ambiguity = max(rms_best, ambiguity_floor_px) / rms_second
 * and the pose is refused when ambiguity > max_ambiguity. The floor is the corner noise a
 * fit cannot honestly beat: with 4 corners and 6 unknowns the best RMS rests on 2 degrees
 * of freedom and is sometimes near 0 by chance, which made a plain ratio accept fronto-
 * parallel views of small tags. With the defaults a second solution fitting within
 * 0.12 / 0.5 = 0.24 px RMS is refused whatever the best's RMS. Only the winner is refined.
 * Measured on rendered tags (tests/test_detect_single.cpp, docs/vision.md). */
#define MDQ_BOARD_MAX_AMBIGUITY 0.5
#define MDQ_BOARD_AMBIGUITY_FLOOR_PX 0.12

typedef struct {
    double max_ambiguity;   /* single tag: refuse when ambiguity > this (0.5) */
    double max_rms_px;      /* refuse when the RMS reprojection error exceeds this (2.0) */
    int skip_refine;        /* 1: the closed-form IPPE pose without solvePnPRefineLM, ~3x
                               faster, for uses that need only a rough pose (mdqd's clock
                               offset track); 0 (default) refines */
    double ambiguity_floor_px; /* single tag: the ratio's numerator is at least this, px
                               (0.12; 0 = a plain ratio) */
} mdq_board_pose_options;

typedef struct {
    double q[4];            /* T_cam_board rotation, w >= 0 */
    double t[3];            /* T_cam_board translation, m */
    double rms_px;          /* RMS reprojection error over all used corners (px) */
    int ntags;              /* tags used */
    double ambiguity;       /* single tag: SINGLE-TAG AMBIGUITY above (0..1); grids: 0 */
    double alt_q[4], alt_t[3]; /* single tag: the other IPPE solution (unrefined); grids:
                                  copy of q, t */
    double best_rms_px;     /* single tag: RMS of the winner before refinement; grids: rms_px */
    double alt_rms_px;      /* single tag: RMS of the other solution; grids: rms_px */
} mdq_board_pose;

/* The defaults above. Fill options with this before changing fields: a struct filled by
   hand field by field has ambiguity_floor_px = 0 (a plain ratio) unless set. */
void mdq_board_pose_options_default(mdq_board_pose_options *opt);

/* Board pose from observed tags: tags not on the board are ignored (duplicated ids: the
   first is used). One tag: SOLVEPNP_IPPE_SQUARE through solvePnPGeneric (both solutions,
   ambiguity as above, refused when ambiguous), the winner refined with solvePnPRefineLM.
   Two or more: all corners in one SOLVEPNP_IPPE solve, refined with solvePnPRefineLM.
   Distortion is handled by passing the coefficients to OpenCV. opt may be NULL (defaults).
   MDQ_BOARD_E_NO_TAGS when no observed tag is on the board: err then names the ids seen
   and the board's ("tags 16-35 seen, board has ids 0-15"). On MDQ_BOARD_E_AMBIGUOUS and
   MDQ_BOARD_E_REPROJ *pose holds the refused pose (for diagnostics); on other errors it
   is left as it was. */
mdq_board_status mdq_board_estimate_pose(const mdq_board *board, const mdq_intrinsics *K,
                                         const mdq_board_tag_obs *obs, int nobs,
                                         const mdq_board_pose_options *opt,
                                         mdq_board_pose *pose, char *err, size_t errlen);

/* The distinct ids of ids[n] as sorted ranges into out[outlen]: "7", "16-35", "3, 7, 16-20"
   (after 8 ranges ", ..."); always NUL-terminated when outlen > 0. Returns the number of
   distinct ids. For messages such as E_NO_TAGS's. */
int mdq_board_format_ids(const int *ids, int n, char *out, size_t outlen);

#ifdef __cplusplus
}
#endif
#endif /* MDQ_BOARD_H */
