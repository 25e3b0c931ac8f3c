/*
 * drift.h - the calibration layer's test of each calibration against its stored reference
 * (mdqd --reference CAMERA=FILE, config reference: FILE): the reference read by
 * drivers/result/calfile.h, every accepted sample (live and replayed from the journal, in
 * accepted-sample order) tested by lib/drift.h, drift_t on MDQ_DRIFT after every live one,
 * one stderr line when the test fires, and the "drift" object of --result. A calibration
 * without a reference has no "drift" object and publishes no drift_t.
 * After the alarm the calibration is fitted again from the change point on: the last
 * MDQD_DRIFT_KEEP tested samples are kept here, and at the alarm the calibration forgets its
 * fit (calib.c drift_refit) and is fed the kept samples from change_sample (or the oldest kept
 * one, when the change is older) to the one that fired; later samples go on into that fit.
 * The journal keeps every sample, so a replay fires at the same sample and refits the same.
 */
#ifndef MDQD_DRIFT_H
#define MDQD_DRIFT_H

#include <stdint.h>
#include <stdio.h>

#include "config.h"
#include "mdq.h"

#define MDQD_DRIFT_CHANNEL "MDQ_DRIFT"

#define MDQD_DRIFT_KEEP 512 /* tested samples kept for the refit at the alarm */

typedef struct {
    int64_t utime;
    double robot[8], target[8], cov[21];
    int has_cov;
} mdqd_drift_kept;

typedef struct {
    int on;                             /* a reference is configured */
    char path[MDQD_PATH_LEN];
    mdq_drift test;
    double camera_scale;                /* the reference's (calfile.h), on every tested pose */
    int announced;                      /* the stderr line of the alarm was printed */
    int64_t fit_from;                   /* the fit's first sample (tested-sample index) */
    mdqd_drift_kept keep[MDQD_DRIFT_KEEP]; /* tested sample i at keep[i % MDQD_DRIFT_KEEP] */
} mdqd_drift_slot;

struct mdqd_cal;
/* Read the reference of calibration k (its camera's entry of an mdqd --result, or an
   mdq-calibrate result) and check it against k's setup and mm. 0 / -1 with "FILE: reason". */
int mdqd_drift_attach(struct mdqd_cal *d, int k, const char *path, char *err, size_t errlen);
/* Test one accepted sample of k (cov nullable, as stored); publish when live. Returns 1 when
   the test fired at this sample (calib.c then fits k again from fit_from once the sample
   is in: drift_refit, reading keep[]), else 0; nothing for from_journal == MDQD_REFIT. */
int mdqd_drift_sample(struct mdqd_cal *d, int k, int64_t utime, const double robot[8],
                       const double target[8], const double *cov, int from_journal);
/* ",\n<indent>\"drift\": {...}" for k when it has a reference; 0 or -1 (write error). */
int mdqd_drift_write(const struct mdqd_cal *d, int k, FILE *f, const char *indent);

#endif /* MDQD_DRIFT_H */
