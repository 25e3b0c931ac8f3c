/* reproj_judge.c - a reprojection fit as part of a judged result (reproj_judge.h). */
#include "reproj_judge.h"

#include <math.h>
#include <string.h>

#include "json.h"

void mdq_reproj_judge_apply(const mdq_reproj_result *rr, const mdq_reproj_station *st,
                            res_judgement *j, mdq_refine_detail *detail)
{
    memcpy(j->X, rr->X, sizeof j->X);
    memcpy(j->Y, rr->Y, sizeof j->Y);
    memcpy(j->rr.X, rr->X, sizeof j->rr.X);
    memcpy(j->rr.Y, rr->Y, sizeof j->rr.Y);
    j->rr.sigma_valid = rr->sigma_valid;
    j->rr.sigma_rotation_rad = rr->sigma_rotation_rad;
    j->rr.sigma_translation = rr->sigma_translation;
    memcpy(j->rr.cov_X, rr->cov_X, sizeof j->rr.cov_X);
    j->rr.n_inliers = rr->n_inliers;
    j->rr.n_outliers = rr->n_outliers;
    j->rr.iterations += rr->iterations;
    if (detail)
        for (int i = 0; i < rr->n_stations; i++) detail[i].outlier = st[i].outlier;
    if (j->status == RES_JUDGE_OK && !rr->sigma_valid) {
        j->status = RES_JUDGE_WEAK;
        snprintf(j->message, sizeof j->message,
                 "too few stations with corners for error bars "
                 "(%d in the fit): add stations",
                 rr->n_inliers);
    }
}

int mdq_reproj_judge_write(FILE *m, const char *indent, const mdq_reproj_result *rr,
                           const mdq_reproj_station *st, const long *lines, const int64_t *utimes,
                           const double refined_X[8])
{
    fprintf(m, ",\n%s\"reprojection\": {\"sigma_px\": ", indent);
    res_json_number(m, rr->sigma_px);
    fputs(", \"rms_px\": ", m);
    res_json_number(m, rr->rms_px);
    /* reproj.h Error bars: which rule gave the sigmas, its station term, the iid rule's */
    fprintf(m, ", \"sigma_rule\": \"%s\", \"station_effect\": ",
            rr->sigma_rule ? "tag+station" : "iid");
    if (isfinite(rr->station_effect)) res_json_number(m, rr->station_effect);
    else fputs("null", m);
    fputs(", \"sigma_rotation_rad_iid\": ", m);
    if (isfinite(rr->sigma_rotation_rad_iid)) res_json_number(m, rr->sigma_rotation_rad_iid);
    else fputs("null", m);
    fputs(", \"sigma_translation_mm_iid\": ", m);
    if (isfinite(rr->sigma_translation_iid)) res_json_number(m, rr->sigma_translation_iid);
    else fputs("null", m);
    fprintf(m,
            ", \"corners\": %d, \"corners_used\": %d, \"corners_rejected\": %d, "
            "\"stations_in_fit\": %d, \"iterations\": %d, \"intrinsics_refined\": %s,\n"
            "%s  \"camera_matrix\": ",
            rr->n_corners, rr->n_corners_used, rr->n_corners_rejected, rr->n_inliers,
            rr->iterations, rr->intrinsics_refined ? "true" : "false", indent);
    res_json_array(m, rr->K, 9);
    fputs(", \"distortion_coefficients\": ", m);
    if (rr->ndist > 0) res_json_array(m, rr->dist, rr->ndist);
    else fputs("[]", m);
    fprintf(m, ",\n%s  \"warning\": ", indent);
    res_json_string(m, rr->warning);
    fputs(", \"refined_dual_quaternion\": ", m);
    res_json_array(m, refined_X, 8);
    fprintf(m, ",\n%s  \"stations\": [", indent);
    for (int i = 0; i < rr->n_stations; i++) {
        fprintf(m, "%s\n%s    {", i ? "," : "", indent);
        if (lines) fprintf(m, "\"line\": %ld", lines[i]);
        else if (utimes) fprintf(m, "\"utime\": %lld", (long long)utimes[i]);
        else fprintf(m, "\"index\": %d", i);
        fprintf(m, ", \"corners\": %d, \"tags\": %d, \"rms_px\": ", st[i].corners, st[i].tags);
        if (isfinite(st[i].rms_px)) res_json_number(m, st[i].rms_px);
        else fputs("null", m);
        fprintf(m, ", \"outlier\": %s, \"reason\": ", st[i].outlier ? "true" : "false");
        res_json_string(m, st[i].reason);
        fputc('}', m);
    }
    fputs("]}", m);
    return ferror(m) ? -1 : 0;
}
