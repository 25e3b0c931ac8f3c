/*
 * pairing.h - the pairing layer of mdqd (pairing.c): robot pose history per group, the
 * image queue, settle or interpolate pairing, the camera-to-robot clock offset. Each
 * paired sample goes down to the calibration layer's mdqd_accept.
 *
 * Memory: mdqd_pair holds every buffer of this layer (fixed sizes, config.h bounds),
 * including the clock-offset estimate's scratch: nothing is allocated after start-up.
 */
#ifndef MDQD_PAIRING_H
#define MDQD_PAIRING_H

#include <stdint.h>

#include "calib.h"
#include "core.h"

typedef struct {
    int64_t t;                          /* robot utime */
    double dq[8];                       /* T_robot_ee, mm (ee = the TCP of the group's tool) */
    int8_t running;                     /* fs100_pose_t.running, advisory only: "a job is
                                           running", not "the arm moves"; never decides
                                           stillness (mdqd_robot_still) */
} mdqd_robot_pose;

typedef struct {
    int n;
    mdq_pair_pose p[MDQD_RING];         /* sorted by t_us, oldest first (lib/pair.c's ring
                                           over this storage: pairing.c ring_of) */
    int64_t newest;                     /* largest t ever inserted (0 = none); its pose is
                                           core.latest[group] */
} mdqd_robot_ring;

typedef struct {
    int camera;
    int64_t t_robot, image_utime;
    int has_cov;                        /* 1: cov is the target pose's covariance */
    int wait_cov;                       /* 1: a target_pose_t waiting for its covariance */
    mdqd_cov cov;
    int has_pose;                       /* 1: target pose known (target_pose_t or computed) */
    int pose_failed;
    double target[8];                   /* T_cam_target, mm */
    int ntags;
    mdq_board_tag_obs tags[MDQD_MAX_QUEUED_TAGS];
} mdqd_image;

/* An image held until the clock offset is locked (its pose known, robot time not yet). */
typedef struct {
    int calib;                          /* the calibration it is for */
    int64_t image_utime;                /* camera clock */
    double target[8];                   /* T_cam_target, mm */
    int has_cov;
    mdqd_cov cov;
} mdqd_held;

/* A settle station being collected for one calibration. */
typedef struct {
    int station;                        /* 0 none, 1 collecting, 2 done */
    double station_robot[8];
    int64_t station_t, station_img_utime;
    int nimg;
    int station_ncov;                   /* images of the station with a covariance */
    double sum_q[4], sum_t[3], first_q[4];
    double sum_cov[21], sum_sigma_px;   /* their sums (the sample's: the mean, MDQD_COV_*) */
} mdqd_station;

typedef struct {
    int n, head;
    int64_t t[MDQD_OFFSET_HIST];
    double q[MDQD_OFFSET_HIST][4];
} mdqd_qhist;

/* The clock-offset estimate's scratch: the histories unrolled, and lib's correlation
   scratch of MDQD_CLOCK_SCRATCH doubles (8 MB). mdq_pair_clock_scratch_len grows with the
   time the two histories span: this covers 3 * span / 5 ms + 2 * max_clock_offset / 5 ms
   < 2^20, about 29 minutes at the default 1 s range. Histories spanning more (streams with
   long gaps before the offset locks) give no estimate at that try (as too little data). */
#define MDQD_CLOCK_SCRATCH (1 << 20)
typedef struct {
    int64_t t_robot[MDQD_OFFSET_HIST], t_cam[MDQD_OFFSET_HIST];
    double q_robot[MDQD_OFFSET_HIST][4], q_cam[MDQD_OFFSET_HIST][4];
    double corr[MDQD_CLOCK_SCRATCH];
} mdqd_clock_scratch;

typedef struct {
    mdqd_core *core;                    /* the leaf (set by the owner) */
    mdqd_cal *cal;                      /* where paired samples go (set by the owner) */
    mdqd_robot_ring robot[MDQD_MAX_GROUPS + 1];   /* index = group */
    int nqueue;
    mdqd_image queue[MDQD_QUEUE];       /* sorted by t_robot */
    int64_t newest_any;                 /* newest robot-clock time of any stream */
    mdqd_station station[MDQD_MAX_CALIB];  /* settle: per calibration */
    /* clock offset estimate (the offset itself is core.clock_offset_us) */
    int64_t images_since_estimate;
    int clock_stable;                   /* consecutive estimates within 1 ms of each other */
    /* images held until the offset is locked: a FIFO ring, in robot-time order */
    mdqd_held hold[MDQD_HOLD];
    int nhold, hold_head;
    int64_t held_total;                 /* images ever held */
    mdqd_qhist hist_robot[MDQD_MAX_GROUPS + 1], hist_cam[MDQD_MAX_CALIB];
    mdqd_clock_scratch clk;
} mdqd_pair;

/* A robot pose of group into its ring (a utime already held: MDQD_R_DUPLICATE); updates
   core.latest and the offset history. */
void mdqd_robot_insert(mdqd_pair *d, int group, const mdqd_robot_pose *p);
/* An image into the queue (img: caller scratch, may be modified), then mdqd_process_ready. */
void mdqd_queue_image(mdqd_pair *d, mdqd_image *img);
/* Pair every queued image whose robot poses are in (or that waited past the reorder
   window), and release held images once the offset is locked. */
void mdqd_process_ready(mdqd_pair *d);
/* Process every queued and held image now, and commit every settle station (end of a
   log, shutdown). */
void mdqd_pair_flush(mdqd_pair *d);
/* Pose of group at time t by interpolation between its bracketing poses (translation
   linear, rotation slerp). 0 ok, MDQD_R_NO_ROBOT, MDQD_R_GAP. */
int mdqd_robot_at(const mdqd_robot_ring *r, int64_t t, int64_t max_gap_us, double dq[8]);
/* Settle test at t: 0 still (pose at t in dq), MDQD_R_MOVING, MDQD_R_NO_ROBOT, MDQD_R_GAP.
   Still = every pose in [t - settle_window_us, t] within settle_mm / settle_deg of the pose
   at t. Decided from the poses alone: the controller's running bit (HSES 0x72 bit 3) means
   "a job is running" (0 while jogging in teach mode, 1 while a job waits on a TIMER), so it
   is never used. */
int mdqd_robot_still(const mdqd_robot_ring *r, int64_t t, const mdqd_config *cfg, double dq[8]);

/* Constant clock offset between two orientation streams by correlating their angular-speed
   profiles: robot time = camera time + offset. Streams need not be at the same rate; times
   in us, strictly increasing; q {w,x,y,z}. Searches |offset| <= max_offset_us on a grid of
   step_us (e.g. 5000), refined to sub-step by a parabola. corr (nullable) receives the
   normalised correlation at the peak. scratch[scratch_len]: the caller's, at least
   mdq_pair_clock_scratch_len(span of both streams, max_offset_us, step_us) doubles.
   0 ok, -1 too little data or motion, or scratch too short. */
int mdqd_estimate_clock_offset(const int64_t *t_robot, const double (*q_robot)[4], int nr,
                               const int64_t *t_cam, const double (*q_cam)[4], int nc,
                               int64_t max_offset_us, int64_t step_us, double *scratch,
                               long scratch_len, int64_t *offset_us, double *corr);

#endif /* MDQD_PAIRING_H */
