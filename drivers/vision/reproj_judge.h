/*
 * reproj_judge.h - a reprojection fit (reproj.h) as part of a judged result (judge.h): the
 * one implementation of --method reprojection's result, shared by mdq-calibrate and mdqd. C99.
 *
 * The stations of the fit are the judge's stored samples, in their order (station i =
 * buf->samples[i] of res_judge_run): the tools pass every stored sample, stations without
 * corners included (flagged "no corners").
 */
#ifndef MDQ_REPROJ_JUDGE_H
#define MDQ_REPROJ_JUDGE_H

#include <stdint.h>
#include <stdio.h>

#include "judge.h"
#include "reproj.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The judgement j (of the refined method, j->have_refined) takes the reprojection fit:
   X, Y, sigma_valid, sigmas and cov_X of rr; n_inliers, n_outliers; rr's iterations are
   added to j's; detail[i].outlier = st[i].outlier for the rr->n_stations stations. Status
   and message stay the judge's, except that an ok result whose fit has no error bars
   (!rr->sigma_valid: fewer than 4 stations with corners) becomes weak, "too few stations
   with corners for error bars (N in the fit): add stations". The residuals (rms_*) and
   noise estimates stay the pose-level ones. */
void mdq_reproj_judge_apply(const mdq_reproj_result *rr, const mdq_reproj_station *st,
                            res_judgement *j, mdq_refine_detail *detail);

/* The "reprojection" JSON member, written after res_json_write_judgement' members:
   ",\n<indent>\"reprojection\": {sigma_px, rms_px, corners, corners_used, corners_rejected,
   stations_in_fit, iterations, intrinsics_refined, camera_matrix, distortion_coefficients,
   warning, refined_dual_quaternion (the refined X the fit started from), stations: [{line |
   utime | index, corners, tags, rms_px (null: none), outlier, reason}]}" (continuation lines
   indented by indent + 2 and + 4 spaces). lines / utimes (nullable, one per station) label
   the stations as res_json_write_judgement labels samples_detail. 0, or -1 on a write error. */
int mdq_reproj_judge_write(FILE *f, const char *indent, const mdq_reproj_result *rr,
                           const mdq_reproj_station *st, const long *lines,
                           const int64_t *utimes, const double refined_X[8]);

#ifdef __cplusplus
}
#endif
#endif /* MDQ_REPROJ_JUDGE_H */
