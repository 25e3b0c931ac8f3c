/*
 * judge_holdout.h - the judge's accuracy from data the fit did not see (lib refine.h
 * mdq_refine_holdout) and its change point inside one set (mdq_refine_change_point), with
 * the two verdicts they can give (docs/mdq-calibrate.md "Held-out error and change point"):
 *   weak          the held-out error is far above what sigma and the noise model predict:
 *                 holdout_rms > RES_HOLDOUT_K(n) x holdout_predicted_rms in mm or deg, with
 *                 RES_HOLDOUT_K(n) = sqrt(chi2_{1 - RES_HOLDOUT_ALPHA}(3 n) / (3 n)) x
 *                 RES_HOLDOUT_MARGIN over the n held-out samples (the fit bends to the data)
 *   inconsistent  the residuals change inside the set (a camera or board that moved):
 *                 change_point, advice to calibrate from the lines after it (or before)
 * Lengths in mm, angles in rad (the JSON writes degrees where the name says _deg).
 */
#ifndef RES_JUDGE_HOLDOUT_H
#define RES_JUDGE_HOLDOUT_H

#include <stddef.h>

#include "mdq.h"

#ifdef __cplusplus
extern "C" {
#endif

#define RES_HOLDOUT_ALPHA  1e-3 /* per set: the weak test's false-alarm rate ... */
#define RES_HOLDOUT_MARGIN 1.1  /* ... and a margin for the linearised prediction */
#define RES_HOLDOUT_MIN_SAMPLES 6 /* fewer held-out samples: no weak verdict from it */

typedef struct {
    int valid;                    /* mdq_refine_holdout ran (refined method, a fit) */
    mdq_refine_holdout_result ho;
    double limit;                 /* RES_HOLDOUT_K(n); the ratio beyond it is weak */
    double ratio_translation;     /* holdout_rms / holdout_predicted_rms, mm */
    double ratio_rotation;        /* and rad */
    int change_valid;             /* mdq_refine_change_point ran */
    mdq_refine_change cp;
} res_holdout;

/* Both computations over the refined fit (rr, detail of buf) into h (zeroed first; valid
   flags 0 when they cannot run). per[buf->n] nullable: the per-sample held-out errors
   (res_holdout_none's NaN where mdq_refine_holdout wrote none, e.g. the four-axis fit's
   gauge freedom leaves J^T W J singular). */
/* No held-out error: per[0..buf->n) NaN (JSON null), station -1; nullable buf, per. */
void res_holdout_none(const mdq_refine_buffer *buf, mdq_refine_holdout_sample *per);

void res_holdout_run(const mdq_refine_buffer *buf, const mdq_refine_detail *detail,
                     const mdq_refine_result *rr, mdq_refine_holdout_sample *per,
                     res_holdout *h);

/* The change-point verdict: 1 when h has a change point; then msg (size n) says where, in
   input lines when lines (nullable, one per stored sample), and what to do. */
int res_holdout_change_verdict(const res_holdout *h, const long *lines, char *msg, size_t n);

/* The weak verdict above: 1 when it applies; then msg says so. */
int res_holdout_weak_verdict(const res_holdout *h, char *msg, size_t n);

#ifdef __cplusplus
}
#endif
#endif /* RES_JUDGE_HOLDOUT_H */
