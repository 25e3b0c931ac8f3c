/* judge_holdout.c - held-out error and change point of a judged fit (contract:
   judge_holdout.h). */
#include "judge_holdout.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define DEG (180.0 / 3.14159265358979323846)

/* RES_HOLDOUT_K(n): the chi-square quantile by Wilson-Hilferty (within 1 % from 3 dof on). */
static double holdout_limit(int32_t n)
{
    double nu = 3.0 * n, z = 3.090232306167813; /* the normal quantile at 1 - 1e-3 */
    double a = 2.0 / (9.0 * nu), c = 1.0 - a + z * sqrt(a);
    return sqrt(c * c * c) * RES_HOLDOUT_MARGIN;
}

void res_holdout_none(const mdq_refine_buffer *buf, mdq_refine_holdout_sample *per)
{
    const mdq_refine_holdout_sample none = {NAN, NAN, NAN, NAN, -1};
    for (int32_t i = 0; buf && per && i < buf->n; i++) per[i] = none;
}

void res_holdout_run(const mdq_refine_buffer *buf, const mdq_refine_detail *detail,
                     const mdq_refine_result *rr, mdq_refine_holdout_sample *per, res_holdout *h)
{
    memset(h, 0, sizeof *h);
    res_holdout_none(buf, per); /* what mdq_refine_holdout does not write stays NaN */
    if (!buf || !detail || !rr) return;
    if (mdq_refine_holdout(buf, rr, detail, &h->ho, per) == MDQ_OK && h->ho.n_samples > 0) {
        h->valid = 1;
        h->limit = holdout_limit(h->ho.n_samples);
        h->ratio_translation = h->ho.rms_translation / h->ho.predicted_rms_translation;
        h->ratio_rotation = h->ho.rms_rotation_rad / h->ho.predicted_rms_rotation_rad;
    }
    h->change_valid = mdq_refine_change_point(buf, rr, detail, &h->cp) == MDQ_OK;
}

int res_holdout_change_verdict(const res_holdout *h, const long *lines, char *msg, size_t n)
{
    if (!h->change_valid || !h->cp.found) return 0;
    const char *what = h->cp.which ? "the board (Y)" : "the camera (X)";
    char at[48];
    if (lines) snprintf(at, sizeof at, "at input line %ld", lines[h->cp.index]);
    else snprintf(at, sizeof at, "at stored sample %ld", (long)h->cp.index);
    snprintf(msg, n,
             "the residuals change %s: %s moved by %.3g deg / %.3g mm partway through the "
             "set (change_point; statistic %.0f > %.0f), so X is an average of two setups; "
             "calibrate from the samples after it (or before it) only",
             at, what, h->cp.rotation_rad * DEG, h->cp.translation, h->cp.statistic,
             h->cp.threshold);
    return 1;
}

int res_holdout_weak_verdict(const res_holdout *h, char *msg, size_t n)
{
    if (!h->valid || h->ho.n_samples < RES_HOLDOUT_MIN_SAMPLES) return 0;
    int t = h->ratio_translation > h->limit, r = h->ratio_rotation > h->limit;
    if (!t && !r) return 0;
    /* the numbers of the family that is beyond the limit (translation when both are) */
    const double d = 180.0 / 3.14159265358979323846;
    snprintf(msg, n,
             "the held-out error (each station predicted by a fit without it) is %.2gx what "
             "sigma and the noise model predict (holdout_rms_%s %.3g, predicted %.3g; limit "
             "%.2gx): the fit bends to the data; check for moved or mislabelled stations "
             "and add stations",
             t ? h->ratio_translation : h->ratio_rotation, t ? "mm" : "deg",
             t ? h->ho.rms_translation : h->ho.rms_rotation_rad * d,
             t ? h->ho.predicted_rms_translation : h->ho.predicted_rms_rotation_rad * d, h->limit);
    return 1;
}
