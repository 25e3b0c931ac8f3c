/*
 * reproj.h - hand-eye refinement on the tag corners themselves (issue 14.3, --method
 *            reprojection). C-callable; implemented in C++17 on OpenCV in reproj.cpp.
 *
 * Model. Station i: robot pose E_i = T_robot_ee,i (exact, mm), tag corners p_k (board frame,
 * mm, drivers/vision/board.h corner order) observed at distorted pixels u_ik (OpenCV's
 * pixel-centre convention) through the intrinsics K (OpenCV model). The board pose is not a
 * free parameter of the station; it follows from the chain (lib/mdq.h conventions):
 *     eye-to-hand: C_i = T_cam_target,i = X^-1 E_i Y     (X = T_robot_cam, Y = T_ee_target)
 *     eye-in-hand: C_i = T_cam_target,i = X^-1 E_i^-1 Y  (X = T_ee_cam,   Y = T_robot_target)
 * and the predicted corner is project(K, C_i p_k). Cost: sum of the squared pixel residuals
 * of every corner of every inlier station, minimised by Levenberg-Marquardt over the 12
 * parameters of X and Y (right perturbations as mdq_refine_solve: R <- R Exp(phi),
 * t <- t + R rho), optionally also fx, fy, cx, cy and the distortion coefficients
 * (refine_intrinsics). Jacobians are analytic: d(p_cam)/d(X, Y) in closed form, times
 * cv::projectPoints' derivative with respect to the camera-frame point (its tvec block at a
 * zero pose) and, for the intrinsics, its f, c and distortion blocks.
 * Loop (mdq_reproj_solve):
 *   1. start at X0, Y0 (the tools pass mdq_refine_solve's result);
 *   2. rounds (at most 8): robust corner scale sigma_rob = 1.4826 x median |residual
 *      component| over the inlier stations; LM with Cauchy weights (c = 2.385 sigma_rob, 95 %
 *      efficiency, iteratively reweighted) so a bad corner pulls little; then stations are
 *      flagged: a station is an outlier when the median over its corners of
 *      |r|^2 / sigma_rob^2 exceeds 1.386 k (1.386 = the median of chi-square(2); k =
 *      outlier_threshold, 4 by default: a station whose corners are typically > ~2.4 sigma
 *      off, i.e. a wrong robot pose or a moved board, not a few bad corners). A flagged
 *      station comes back when it fits again; a new set is kept only with >= 3 stations and
 *      more than half of them. Stops when the set is stable;
 *   3. final: corners with |r|^2 > 2 k^2 sigma_rob^2 (k = 4: 5.7 sigma, chi-square(2) tail
 *      1e-7) are left out ("rejected corners"), the rest solved by plain Gauss-Newton/LM
 *      (unit weights: the maximum-likelihood fit under iid Gaussian corner noise).
 * Error bars. sigma_px^2 = sum r^2 / (2 m - p) over the m corners used (p = 12, or 12 + the
 * intrinsics), floored at MDQ_REPROJ_SIGMA_FLOOR_PX; cov = sigma_px^2 (J^T J)^-1 times the
 * Student factor dof / (dof - 2); cov_X = its 6x6 (phi_x, rho_x) block, sigma_rotation_rad =
 * sqrt(trace cov_phi), sigma_translation = sqrt(trace cov_rho) (as mdq_refine_result).
 * sigma_valid = 1 iff >= 4 inlier stations and dof >= 3.
 * This is the iid-corner rule: calibrated on corners with independent Gaussian noise (RMS
 * err/sigma 0.82-1.06 in the bench), conservative on rendered images (0.67-0.82; numbers in
 * docs/benchmarks.md "Reprojection refinement"). Diagnostic beside it, NOT used for cov_X:
 * the tag-clustered sandwich sigma_*_sandwich = the square roots of the traces of the
 * (phi_x) and (rho_x) blocks of
 *     CR1 C (sum_c s_c s_c^T) C,  C = (J^T J)^-1,  s_c = sum over the used corners k of
 *     cluster c of J_k^T r_k,  CR1 = G / (G - 1) (2m - 1) / (2m - p),
 * clusters = (station, tag) (mdq_reproj_obs.tag; a corner with tag < 0 is its own
 * cluster), NaN below MDQ_REPROJ_MIN_CLUSTERS clusters. It is robust to heavy tails and to
 * the correlation of a tag's four corners (they come from four fitted edges and move
 * oppositely along an edge, which the fit averages out), and it matches the iid rule on
 * independent corners (0.83-1.08). On rendered images it is 1.6-2.1x smaller than the iid
 * rule, and X's error is then 1.1-1.6x it: part of the error is common to the tags of an
 * image and to the images of a cell (the bench's corners against the truth: the per-image
 * mean radial error at 1.2-2 m is 4.5-5.5x what independent corners give), which residuals cannot
 * show (clustering by station did not recover it either: err/sigma 1.05-1.96 on 8 rendered
 * cells, and 1.3-1.5 at N = 8 even on independent corners, too few clusters; adding to
 * the sandwich a radial corner bias of 0.01 px (tagdetect.h's value for refined corners)
 * common to all corners over-covered the translation 1.6-2.7x, and one independent per
 * image brought the translation to 1.03-1.36 but left the rotation at 1.10-1.50).
 * An error bar that is too small is the worse failure, so cov_X stays the iid rule.
 * Intrinsics (refine_intrinsics = 1): when the stations do not constrain them (relative
 * sigma of fx or fy > MDQ_REPROJ_INTRINSICS_MAX_REL, or sigma of cx, cy > ..._MAX_C_PX),
 * the fit with the given intrinsics is kept, intrinsics_refined = 0 and `warning` says so.
 * Errors: a one-line reason in err; nothing is allocated that the caller frees.
 */
#ifndef MDQ_REPROJ_H
#define MDQ_REPROJ_H

#include <stddef.h>

#include "board.h"
#include "mdq.h"

#ifdef __cplusplus
extern "C" {
#endif

#define MDQ_REPROJ_SIGMA_FLOOR_PX 1e-6
#define MDQ_REPROJ_INTRINSICS_MAX_REL 0.01    /* sigma_f / f above this: not constrained */
#define MDQ_REPROJ_INTRINSICS_MAX_C_PX 5.0    /* sigma of cx or cy above this (px): same */
#define MDQ_REPROJ_MIN_TAGS 2                 /* a station with fewer tags is flagged */
#define MDQ_REPROJ_MIN_CLUSTERS 24            /* fewer (station, tag) clusters: no sandwich */

/* One observed corner. */
typedef struct {
    int station;        /* 0 .. n_stations-1 */
    double obj[3];      /* board frame, mm */
    double px[2];       /* distorted pixels (OpenCV pixel centres) */
    int tag;            /* tag id: the corners of one (station, tag) are one cluster of the
                           error bars (see Error bars); < 0: unknown, the corner alone */
} mdq_reproj_obs;

typedef struct {
    int max_iterations;         /* LM iterations per solve (default 50) */
    double outlier_threshold;   /* k above (default 4); 0 = keep every station and corner,
                                   no Cauchy weights: the plain ML fit */
    int refine_intrinsics;      /* 1: also fx, fy, cx, cy and the distortion (default 0) */
} mdq_reproj_options;

void mdq_reproj_options_default(mdq_reproj_options *opt);

typedef struct {
    double X[8], Y[8];          /* unit dual quaternions, mm, P.w >= 0 */
    int sigma_valid;
    double sigma_rotation_rad;  /* expected RMS rotation error of X (rad), NaN if !valid */
    double sigma_translation;   /* the same for its translation (mm) */
    double cov_X[36];           /* (phi_x, rho_x), row-major */
    double sigma_px;            /* estimated corner noise (px, per axis) */
    double rms_px;              /* RMS corner residual |r| over the corners used */
    double dof;                 /* 2 m - p */
    int n_stations, n_inliers, n_outliers; /* outliers: stations flagged for any reason */
    int n_corners, n_corners_used, n_corners_rejected;
    int iterations, rounds;
    int intrinsics_refined;     /* 1 when the returned K, dist are refined */
    double K[9], dist[14];      /* the intrinsics the result used */
    int ndist;
    char warning[240];          /* "" or one sentence (intrinsics not constrained) */
    /* diagnostic error bars (see Error bars above; NOT the sigmas above) */
    int n_clusters;             /* (station, tag) clusters of the used corners */
    double sigma_rotation_rad_sandwich; /* the tag-clustered sandwich's sigmas (rad, mm); */
    double sigma_translation_sandwich;  /* NaN if !sigma_valid or n_clusters < MIN_CLUSTERS */
} mdq_reproj_result;

/* Per-station output. */
typedef struct {
    int corners;                /* corners observed */
    int tags;                   /* distinct tags observed */
    double rms_px;              /* RMS |r| of its corners at the solution (NaN: none) */
    int outlier;                /* 1: not in the fit (see reason) */
    const char *reason;         /* static: "", "no corners", "fewer than 2 tags", "outlier" */
} mdq_reproj_station;

/* Solve. E: n_stations robot poses (unit dual quaternions, mm); obs: n_obs corners (any
   order); X0, Y0 the start. st: n_stations entries. 0 on success, -1 with err. */
int mdq_reproj_solve(mdq_setup setup, const double (*E)[8], int n_stations,
                     const mdq_intrinsics *K, const mdq_reproj_obs *obs, int n_obs,
                     const double X0[8], const double Y0[8], const mdq_reproj_options *opt,
                     mdq_reproj_result *res, mdq_reproj_station *st, char *err, size_t errlen);

/* Reads a corners CSV (mdq-detect --corners: header with at least image, tag_id, corner,
   u_px, v_px; stamp_us optional and not used) and maps its rows onto the stations by
   `image` (the exact string, else the file name part alone). Rows of images that are no
   station are skipped (*skipped counts them). Errors (-1, "FILE:LINE: reason"): unreadable
   file, missing column, a non-numeric / NaN / Inf value, corner not 0..3, a tag id not on
   the board, a corner outside the image (K->width x K->height, -0.5 .. size - 0.5), a
   duplicated (image, tag, corner). *obs is malloc'ed (free() it), *n_obs set; each
   corner's tag is its tag_id. */
int mdq_reproj_read_corners(const char *path, const mdq_board *board, const mdq_intrinsics *K,
                            const char *const *images, int n_stations, mdq_reproj_obs **obs,
                            int *n_obs, int *skipped, char *err, size_t errlen);

#ifdef __cplusplus
}
#endif
#endif /* MDQ_REPROJ_H */
