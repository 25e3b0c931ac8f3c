/*
 * reproj.h - hand-eye refinement on the tag corners themselves (--method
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
 * intrinsics), floored at MDQ_REPROJ_SIGMA_FLOOR_PX. Two parts of X's error are modelled:
 * the corners' own noise, correlated within a tag (its four corners come from four fitted
 * edges), and an error common to the corners of one image (blur, the edge bias: on rendered
 * images the per-image mean radial corner error at 1.2-2 m is 4.5-5.5x what independent
 * corners give), which moves that station's board pose as a whole. With C = (J^T J)^-1:
 *     cov = C (M + tau^2 sigma_px^2 S) C,   M = CR1 sum_c s_c s_c^T,   S = sum_i H_i[:, X]
 *     Hxx,i^-1 H_i[X, :],
 * M the tag-clustered meat (clusters c = (station, tag) of the used corners, s_c = sum of
 * their scores J_k^T r_k, mdq_reproj_obs.tag < 0: the corner alone; CR1 = G / (G - 1) (2m -
 * 1) / (2m - p)), H_i station i's part of J^T J and Hxx,i its X block (a perturbation of X
 * moves the board pose in the camera frame, all six ways), and the station term from the
 * residuals: per station, q_i = g_X^T Hxx^-1 g_X / sigma_px^2 (g = the sum of its corners'
 * scores: its pose-level residual) against t_i = sum over its tags of s_X^T Hxx^-1 s_X /
 * sigma_px^2 (what independent tags give), tau^2 = max(0, sum q / (1 - 12 / 6n) - sum t) /
 * (6n) over the n inlier stations (the station effect delta_i ~ N(0, tau^2 sigma_px^2
 * Hxx,i^-1); 1 - 12 / 6n: the share of the stations' pose residuals the 12 parameters do not
 * absorb). cov_X = its 6x6 (phi_x, rho_x) block, sigma_rotation_rad = sqrt(trace cov_phi),
 * sigma_translation = sqrt(trace cov_rho) (as mdq_refine_result); station_effect = tau^2,
 * sigma_rule = 1. Needs >= MDQ_REPROJ_MIN_CLUSTERS clusters and >= MDQ_REPROJ_MIN_STATIONS_
 * EFFECT inlier stations; else (sigma_rule = 0) the iid rule cov = sigma_px^2 C dof / (dof -
 * 2). sigma_valid = 1 iff >= 4 inlier stations and dof >= 3.
 * Measured (docs/benchmarks.md "Reprojection refinement", 24-30 cells, N = 8-30): RMS
 * err/sigma 0.84-1.05 / 0.81-0.88 (rotation / translation) on independent Gaussian corners
 * (tau^2 ~ 0: the rule is then the iid one) and 0.96-1.09 / 1.02-1.27 on rendered images,
 * where the iid rule (still reported: sigma_*_iid) is conservative, 0.67-0.82, and the tag
 * part alone (sigma_*_sandwich) optimistic, 1.14-1.61 (corners of one tag move oppositely
 * along an edge, which the fit averages out: the tag part is ~0.4 of the iid one in pose
 * space, tau^2 ~0.1-0.25). Not modelled: an error common to every image of a cell (wrong
 * intrinsics, one edge bias at one distance): residuals cannot show it (--refine-intrinsics
 * for the first). Before 2026-12-15 the iid rule was the reported one.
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
#define MDQ_REPROJ_MIN_CLUSTERS 24            /* fewer (station, tag) clusters: the iid rule */
#define MDQ_REPROJ_MIN_STATIONS_EFFECT 4      /* fewer inlier stations: the iid rule */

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
    /* the error bars' parts (see Error bars above) */
    int n_clusters;             /* (station, tag) clusters of the used corners */
    double sigma_rotation_rad_sandwich; /* the tag part alone, C M C (rad, mm); NaN if */
    double sigma_translation_sandwich;  /* !sigma_valid or n_clusters < MIN_CLUSTERS */
    int sigma_rule;             /* 1: sigma_*, cov_X from the tag + station rule; 0: iid */
    double station_effect;      /* tau^2 (sigma_rule 1), else NaN */
    double sigma_rotation_rad_iid;   /* the iid rule's sigmas (rad, mm), NaN if !sigma_valid; */
    double sigma_translation_iid;    /* = sigma_* when sigma_rule = 0 */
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
