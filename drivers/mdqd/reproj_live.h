/*
 * reproj_live.h - mdqd --method reprojection: X, Y refitted to the tag corners
 * of the judged subset, live (C99; the solver is drivers/vision/reproj.h, the result
 * drivers/vision/reproj_judge.h, both shared with mdq-calibrate --method reprojection).
 *
 * Which calibrations. cfg.method_reprojection (config `method: reprojection`, --method) on
 * a calibration whose camera has intrinsics and a board (it receives tag_detections_t).
 * A camera without them (target_pose_t only) has no corners: it stays refined, warned at
 * start and named in --result ("method": "refined", "method_note" says why).
 *
 * Which corners (fixed memory). Corners are kept for the judged subset only (calib.h: at most
 * MDQD_REFINE_CAP stations, every stride-th sample, evenly spread), in slots parallel to the
 * subset's samples: a slot is filled when its sample is stored and compacted with it. A
 * station keeps at most MDQD_REPROJ_TAGS tags: the first ones of its (first) image in
 * message order that are on the board; more are dropped (counted in tags_dropped).
 * Interpolate: a sample's corners are its image's. Settle: a station averages its images'
 * board poses; its corners are, per (tag, corner), the mean pixel over the station's images
 * that saw that tag (a tag first seen in a later image is not added once the station holds
 * MDQD_REPROJ_TAGS). Images held for the clock offset (interpolate, clock_offset auto) and
 * target_pose_t images carry no corners: their stations are in the fit as "no corners".
 *
 * When it solves (depends on the sample count only). After a scheduled judge (calib.h) at
 * samples <= MDQD_REPROJ_ALL or a multiple of MDQD_REPROJ_PERIOD (1..16, 32, 48, 64, then
 * every MDQD_JUDGE_PERIOD), and always at flush, --result and the end of a journal replay;
 * never per replayed journal sample (their corners records follow them). The fit starts
 * from the judge's refined X, Y (what calibration_t publishes without reprojection) over
 * the subset's stations: at most MDQD_REFINE_CAP x MDQD_REPROJ_TAGS x 4 corners, a bounded
 * solve in the ingest path (docs/benchmarks.md: measured cost). Status and message stay the
 * judge's (reproj_judge.h: ok becomes weak without error bars); calibration_t carries the
 * fit's X and sigmas (and the dual-arm relations use its X); the residuals stay the
 * pose-level ones.
 *
 * Journal. After a stored sample's sample_t, its corners go to the journal as a
 * sample_corners_t on MDQD_CORNERS_CHANNEL; replay attaches a record to the subset's slot
 * with that utime (dropped when none). Journals without corners load, and then their
 * samples have none.
 */
#ifndef MDQD_REPROJ_LIVE_H
#define MDQD_REPROJ_LIVE_H

#include <stdint.h>
#include <stdio.h>

#include "board.h"
#include "judge.h"
#include "reproj.h"

#define MDQD_REPROJ_TAGS    64     /* tags kept per station */
#define MDQD_REPROJ_ALL     16     /* solve after every scheduled judge up to this many */
#define MDQD_REPROJ_PERIOD  16     /* then when the sample count is a multiple of this */
#define MDQD_REPROJ_SLOTS   64     /* = MDQD_REFINE_CAP (checked in reproj_live.c) */
#define MDQD_REPROJ_CALIB   16     /* = MDQD_MAX_CALIB (checked in reproj_live.c) */
#define MDQD_CORNERS_CHANNEL "MDQ_SAMPLE_CORNERS"
#define MDQD_CORNERS_MAX_DATA 8192 /* a sample_corners_t of MDQD_REPROJ_TAGS tags: 4.5 KB */

/* One station's corners (pixels as mdq_board_tag_obs: distorted, board corner order). */
typedef struct {
    int ntags, images;
    mdq_board_tag_obs tags[MDQD_REPROJ_TAGS];
} mdqd_corners;

/* Settle: sums over the images of the station being collected. */
typedef struct {
    int ntags, images;
    int id[MDQD_REPROJ_TAGS];
    int n[MDQD_REPROJ_TAGS];
    double sum[MDQD_REPROJ_TAGS][4][2];
} mdqd_corner_sum;

typedef struct {
    int on;                             /* method reprojection and the camera has a board */
    int valid;                          /* res, st: a fit of the subset as at solved_at */
    int64_t solved_at;                  /* samples at the last fit (-1 none) */
    double start_X[8];                  /* the refined X it started from */
    mdq_reproj_result res;
    mdq_reproj_station st[MDQD_REPROJ_SLOTS];
    int64_t solves, corners_journal_failed;
    int64_t cpu_ns_max, cpu_ns_last;    /* a fit's cost, this thread's CPU time */
    char why[240];                      /* "" or why the fit is not used (result, warning) */
    res_judgement view;                 /* the judgement with the fit applied (publish) */
} mdqd_reproj_calib;

typedef struct {
    mdqd_corners slot[MDQD_REPROJ_CALIB][MDQD_REPROJ_SLOTS]; /* parallel to the subset */
    mdqd_corner_sum sum[MDQD_REPROJ_CALIB];                  /* settle station */
    mdqd_corners pending;               /* the sample being accepted */
    int pending_calib;                  /* its calibration (-1 none) */
    int64_t pending_utime;
    mdqd_reproj_calib c[MDQD_REPROJ_CALIB];
    mdq_reproj_obs obs[MDQD_REPROJ_SLOTS * MDQD_REPROJ_TAGS * 4];  /* solver input */
    double E[MDQD_REPROJ_SLOTS][8];
    mdq_refine_detail detail[MDQD_REPROJ_SLOTS];
} mdqd_reproj;

struct mdqd_cal;

/* mdqd_init: which calibrations fit corners; a warning on stderr per calibration that
   cannot (unless quiet). */
void mdqd_reproj_init(struct mdqd_cal *d);
/* pairing.c, right before mdqd_accept: the corners of calibration k's sample at utime, an
   image's (interpolate) or the settle station's means. */
void mdqd_reproj_pending_image(struct mdqd_cal *d, int k, const mdq_board_tag_obs *tags, int ntags,
                               int64_t utime);
void mdqd_reproj_pending_station(struct mdqd_cal *d, int k, int64_t utime);
/* pairing.c settle: an image into the station's sums (first: the station's first image). */
void mdqd_reproj_station_add(struct mdqd_cal *d, int k, const mdq_board_tag_obs *tags, int ntags,
                             int first);
/* calib.c store_sample: the subset's slot i takes the pending corners of the sample at
   utime (none unless they are pending for k at utime); slot dst takes slot src. */
void mdqd_reproj_store(struct mdqd_cal *d, int k, int32_t i, int64_t utime);
void mdqd_reproj_move(struct mdqd_cal *d, int k, int32_t dst, int32_t src);
/* calib.c, after a live sample is journaled and stored: its corners record when it went
   into the subset (else nothing: it can never be in the subset later). A failed write is counted; the
   sample stays (it only has no corners after a restart). */
void mdqd_reproj_journal(struct mdqd_cal *d, int k, int64_t utime);
/* journal.c replay: one MDQD_CORNERS_CHANNEL record (a bad one is skipped). */
void mdqd_reproj_replay(struct mdqd_cal *d, const void *data, int len);
/* calib.c, after a sample's judge: the fit on the schedule above (judged: the judge ran on
   its schedule for this sample). */
void mdqd_reproj_after_sample(struct mdqd_cal *d, int k, int judged, int from_journal);
/* flush, --result, end of a journal replay: the fit now (unless it is of this subset and
   start already). */
void mdqd_reproj_final(struct mdqd_cal *d, int k);
/* calibration_t: the judgement to publish (the judge's with the fit applied, or the
   judge's own). */
const res_judgement *mdqd_reproj_judgement(struct mdqd_cal *d, int k);
/* --result, after mdqd_refine(d, k) filled d->refine_detail: the fit now; *j, *detail
   become the judgement and samples_detail to write. Returns the JSON "method"
   ("reprojection", or NULL: the judge's own). */
const char *mdqd_reproj_for_result(struct mdqd_cal *d, int k, const res_judgement **j,
                                   const mdq_refine_detail **detail);
/* --result, after res_json_write_judgement: the "reprojection" member (reproj_judge.h,
   stations labelled by "utime"), or "method_note" when method reprojection was asked for
   and is not used (why), or nothing. 0 / -1. */
int mdqd_reproj_write(struct mdqd_cal *d, int k, FILE *f, const char *indent);
/* main.c summary (not quiet): per calibration with method reprojection, the last fit
   (stations, corners, RMS px) and its cost, or why there is none. */
void mdqd_reproj_summary(const struct mdqd_cal *d);

#endif /* MDQD_REPROJ_LIVE_H */
