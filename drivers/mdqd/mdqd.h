/*
 * mdqd.h - the calibration daemon's core (internal to drivers/mdqd, C99).
 *
 * Data flow: LCM handler (ingest.c: wire check, lcm-gen decode, validation, counters)
 *   (cov.c: target_pose_cov_t paired with its target pose; MDQD_COV_* below)
 *   -> robot ring per group / image queue (pairing.c: settle or interpolate, clock offset)
 *   -> accept: journal (journal.c, LCM event log, flushed BEFORE use)
 *   -> libmdq accumulator + solve per (camera, group) (calib.c) [-> with --method
 *   reprojection, X refitted to the tag corners (reproj_live.c)] -> calibration_t published.
 *
 * Times: every pairing decision uses the utimes INSIDE the messages, robot clock:
 *   t_robot = image utime + clock_offset_us.
 * Units: poses are unit dual quaternions in MILLIMETRES (libmdq convention, mdq.h).
 * Memory: one mdqd struct holds every buffer (fixed sizes below); nothing grows with the
 *   stream. Bounds are the security model's (issue 7): counts, string lengths, queue sizes.
 * Paths: only from the command line / config file, never from a message.
 */
#ifndef MDQD_H
#define MDQD_H

#include <stdint.h>
#include <stdio.h>

#include <lcm/lcm.h>
#include <signal.h>
#include <lcm/eventlog.h>

#include "mdq.h"
#include "board.h"
#include "judge.h"
#include "reproj_live.h"

#define MDQD_NAME_LEN        64     /* camera names, channel names (incl. NUL) */
#define MDQD_PATH_LEN        1024
#define MDQD_URL_LEN         512
#define MDQD_MAX_CALIB       16     /* (camera, group) calibrations */
#define MDQD_MAX_GROUPS      8      /* control groups 1..8 */
#define MDQD_MAX_DETECTIONS  1024   /* tag detections in one message (more: rejected) */
#define MDQD_MAX_QUEUED_TAGS 256    /* usable tags kept per queued image */
#define MDQD_QUEUE           64     /* images waiting for their robot poses */
#define MDQD_RING            4096   /* robot poses kept per group (41 s at 100 Hz) */
#define MDQD_HOLD            1024   /* interpolate + clock offset auto: images held until the
                                       offset is locked (34 s at 30 Hz), then paired with it */
#define MDQD_HOLD_RELEASE    4      /* held images paired per message once locked */
#define MDQD_OFFSET_HIST     8192   /* samples per stream kept for the clock-offset estimate */
#define MDQD_LATENCIES       65536  /* accepted-sample -> published latencies kept (bench) */
#define MDQD_MAX_PLAN        256    /* stations in one calibration's plan (guidance.c) */
#define MDQD_PLAN_TOL_MM     2.0    /* a plan station is visited by a sample this close ... */
#define MDQD_PLAN_TOL_DEG    0.5    /* ... and within this rotation (config plan_tolerance_*) */
#define MDQD_STRING_MAX      256    /* longest string accepted in a message (incl. NUL) */
#define MDQD_MAX_TOOL        255    /* largest tool number accepted in the config (a generous
                                       bound: controllers number their tool files from 0) */
/* The estimate at scale (issue 11.5). Per calibration:
   - every sample goes into the O(1) closed-form accumulator (mdq_he_state);
   - the first MDQD_STORE_CAP samples are stored in full (fstore); a deterministic, evenly
     spread subset of at most MDQD_REFINE_CAP samples is stored for the judge: every
     stride-th sample (stride 1, 2, 4, ...); when it is full, every other stored sample is
     dropped and the stride doubles;
   - the judge (judge.h: closed form, refinement, diagnosis, status) runs on that subset
     after every sample while samples <= MDQD_JUDGE_ALL, then whenever samples is a
     multiple of MDQD_JUDGE_PERIOD: a bounded cost (~1 ms at MDQD_REFINE_CAP) on a schedule
     that depends only on the sample count;
   - the published X, sigmas and residuals are Gauss-Newton over EVERY sample
     (mdq_refine_inc): `inc` holds the normal equations of all samples, the stored ones
     evaluated exactly at its linearisation point by the last completed pass, later ones
     linearised there when they arrive. A pass re-evaluates the stored samples at the newest
     estimate, MDQD_PASS_SLICE of them per accepted sample (bounded work in the ingest path),
     with the full refinement's robust outlier rule (|r|^2 > 3 k^2 median(|r|^2) /
     chi2_3 median, per family, from the previous pass); when it has covered every stored
     sample it replaces inc (plus the samples beyond the store, `tail`, moved to the new
     point on their linear model). So the estimate is a Gauss-Newton iteration every
     (stored / MDQD_PASS_SLICE) samples and converges to the full refinement over every
     stored sample; past the store, samples enter at an estimate already within the error
     of MDQD_STORE_CAP samples (second-order error). mdq_refine_inc_solve after every
     accepted sample (~20 us) gives the published estimate; status and diagnosis are the
     subset judge's. At flush / --result / the end of a journal replay, passes run to
     convergence (step < MDQD_CONVERGED of the sigmas). The first estimate is seeded at the
     judge's fit at MDQD_JUDGE_ALL samples with one pass at once; an estimate farther than
     MDQD_RESEED_SIGMAS of the subset's sigmas from the subset's fit starts again from it.
     Nothing depends on timing: a file:// replay publishes bit-identical values every run
     (tests/test_mdqd_scale.c). */
#define MDQD_STORE_CAP       2048   /* samples stored in full per calibration (the first) */
#define MDQD_PASS_SLICE      32     /* stored samples re-evaluated per accepted sample */
#define MDQD_CONVERGED       1e-3   /* converged: the last pass moved X by less than this many
                                       of its sigmas */
#define MDQD_REFINE_CAP      64     /* stored samples per calibration (the judged subset) */
#define MDQD_JUDGE_ALL       64     /* judge after every sample up to this many samples */
#define MDQD_JUDGE_PERIOD    256    /* then every this many samples */
/* Pose covariances (issue 14, cov.c). Each sample may carry the 6x6 covariance of its
   T_cam_target (board.h POSE COVARIANCE: rotation x y z rad, translation x y z mm, camera
   frame), from mdqd's own board pose (tag_detections_t) or from a target_pose_cov_t on
   "<target channel>_COV" beside a target_pose_t (same camera and utime, either first).
   Settle: a station's sample is the mean of its images' poses and its covariance the MEAN
   of their covariances (not the mean divided by the number of images: the images of a
   still station share the scene, blur and most of the corner error, so their errors do not
   average out; all images must have one, else the sample has none). Samples with a
   covariance are stored with mdq_refine_add_cov (weighted refinement, mdq.h "Weighted
   samples") and journaled as a sample_cov_t record before their sample_t. */
#define MDQD_COV_PENDING     64     /* target_pose_cov_t kept waiting for their target pose */
#define MDQD_COV_WAIT_US     100000 /* a target_pose_t image waits at most this long (robot
                                       clock, newest stream time past the image) for its
                                       covariance before it is paired without one */
#define MDQD_RESEED_SIGMAS   6.0    /* the estimate over every sample farther than this many
                                       of the judged subset's sigmas from the subset's X:
                                       mdq_refine_inc starts again from the subset */

/* ------------------------------------------------------------ reasons ---- */
/* Why a message or an observation was dropped. Names are the MDQ_STATUS reasons. */
typedef enum {
    MDQD_R_DECODE = 0,     /* fingerprint, truncated, bad string or count (decode_errors) */
    MDQD_R_NONFINITE,      /* NaN / Inf in a field */
    MDQD_R_RANGE,          /* a value outside its sane range (utime <= 0, |x| > 10 m, ...) */
    MDQD_R_UNKNOWN_CAMERA, /* camera not configured */
    MDQD_R_UNKNOWN_GROUP,  /* group not used by any configured calibration */
    MDQD_R_FRAME,          /* fs100 frame != 16 (base) */
    MDQD_R_NOT_UNIT,       /* target_pose_t quaternion not unit */
    MDQD_R_FAMILY,         /* tag family differs from the camera's board */
    MDQD_R_NO_BOARD,       /* detections for a camera without intrinsics/board */
    MDQD_R_NO_TAGS,        /* no usable tag (quality, not on the board) */
    MDQD_R_BOARD_POSE,     /* PnP failed, ambiguous single tag, reprojection too high */
    MDQD_R_TOO_LATE,       /* older than the reorder window */
    MDQD_R_DUPLICATE,      /* robot pose with a utime already held; journaled sample; a
                              second observation of one image (detections + target pose) */
    MDQD_R_QUEUE_FULL,     /* image queue full */
    MDQD_R_NO_ROBOT,       /* no robot poses bracketing the image */
    MDQD_R_GAP,            /* bracketing robot poses too far apart */
    MDQD_R_MOVING,         /* settle: robot moving at the image */
    MDQD_R_STATION_DONE,   /* settle: this station already gave its sample */
    MDQD_R_SAMPLE,         /* libmdq refused the sample (mdq_he_add_sample) */
    MDQD_R_JOURNAL,        /* the journal write failed: sample not used */
    MDQD_R_NO_CLOCK,       /* interpolate with clock_offset auto: offset not estimated yet */
    MDQD_R_RATE,           /* over the channel's rate limit (cfg.max_rate_hz, live input only) */
    MDQD_R_TOOL,           /* fs100 tool != the group's configured tool (cfg.tool): the pose is
                              another TCP, so it cannot be paired with this group's X */
    MDQD_R_COV,            /* target_pose_cov_t refused (cov.c): not positive definite or
                              numerically singular, or its pose differs from its
                              target_pose_t's (the pose is still used, unweighted) */
    MDQD_R_COV_UNMATCHED,  /* target_pose_cov_t without its target_pose_t in time (evicted
                              from MDQD_COV_PENDING, or its pose was already used) */
    MDQD_R_COUNT
} mdqd_reason;

const char *mdqd_reason_name(mdqd_reason r);

/* ------------------------------------------------------------- config ---- */
typedef enum { MDQD_PAIR_SETTLE = 0, MDQD_PAIR_INTERPOLATE = 1 } mdqd_pairing;

typedef struct {
    char name[MDQD_NAME_LEN];
    int group;                          /* 1..MDQD_MAX_GROUPS */
    mdq_setup setup;
    char intrinsics[MDQD_PATH_LEN];     /* "" = none (target_pose_t only) */
    char board[MDQD_PATH_LEN];
    char plan[MDQD_PATH_LEN];           /* "" = no plan; else mdq-plan's --out-csv stations of
                                           this calibration's arm (guidance.c) */
} mdqd_camera_cfg;

typedef struct {
    char lcm_url[MDQD_URL_LEN];         /* "" = LCM's default */
    char publish_url[MDQD_URL_LEN];     /* "" = same as lcm_url (none for file:// input) */
    char ch_pose[MDQD_NAME_LEN], ch_detections[MDQD_NAME_LEN], ch_target[MDQD_NAME_LEN];
    char ch_calibration[MDQD_NAME_LEN], ch_status[MDQD_NAME_LEN];
    int ncameras;
    mdqd_camera_cfg cameras[MDQD_MAX_CALIB];
    mdqd_pairing pairing;
    int64_t settle_window_us;           /* 200000 */
    double settle_mm, settle_deg;       /* 0.1 mm, 0.01 deg */
    int settle_images;                  /* images averaged per station (5) */
    int64_t max_gap_us;                 /* bracketing robot poses at most this apart (50 ms) */
    int64_t reorder_window_us;          /* late / out-of-order tolerance (500 ms) */
    int max_hamming;                    /* 1 */
    double min_decision_margin;         /* 20 */
    double max_rms_px;                  /* 2.0 */
    double max_ambiguity;               /* MDQ_BOARD_MAX_AMBIGUITY (0.5) */
    int clock_auto;                     /* 1: estimate the offset from the streams */
    int64_t clock_offset_us;            /* fixed offset (or the start value in auto) */
    int64_t max_clock_offset_us;        /* auto search range +- (1 s) */
    char journal_dir[MDQD_PATH_LEN];    /* "" = no journal */
    int journal_fsync;                  /* 1: fsync after every record (default) */
    int pose_covariance;                /* 1 (default): samples with a pose covariance are
                                           stored weighted (MDQD_COV_*); 0: unweighted
                                           (--no-pose-covariance; still journaled) */
    int corner_model_radial;            /* tag_detections_t: the corner bias model of mdqd's
                                           own board pose covariance (corner_model):
                                           0 edge (default): board.h EDGE BIAS per edge from
                                           its cell size, as mdq-detect's, the corners taken
                                           as refined when their cells are at least
                                           MDQ_BOARD_MIN_REFINE_CELL_PX (what mdq-detect does;
                                           the message does not say); 1 radial: every corner
                                           corner_bias_px from its tag's centre (the model
                                           before; also when a config sets corner_bias_px
                                           and not corner_model) */
    double corner_bias_px;              /* corner_model radial: the common radial bias
                                           (board.h cov_radial_bias_px; default its 0.1);
                                           mdq-detect's refined corners 0.01, plain AprilTag
                                           corners 0.15 */
    char result[MDQD_PATH_LEN];
    int64_t status_period_us;           /* 1 s */
    double max_rate_hz;                 /* live input, per channel, burst of 1 s (2000); 0 = off */
    /* The tool each group's poses must carry (index = group, 0..MDQD_MAX_TOOL; default 0).
       HSES 0x75 reports the TCP of the tool number in its reply, not the flange: X is
       relative to this tool's TCP (eye-in-hand X = T_tcp_cam, eye-to-hand Y = T_tcp_target).
       Tool 0 is the flange unless its tool file was edited. Poses carrying another tool are
       rejected as MDQD_R_TOOL (a tool change mid-session would otherwise mix two frames). */
    int tool[MDQD_MAX_GROUPS + 1];
    /* Journal sessions (journal.c, issue 11.4). journal_new_session: at open, archive the
       journal (renamed DIR/mdqd-journal.session-N.lcmlog, kept, 0600) and start session N+1
       empty (--new-session). The session is published on ch_session ("MDQ_SESSION"). */
    int journal_new_session;
    char ch_session[MDQD_NAME_LEN];
    /* Live guidance (guidance.c, issue 13): guidance_t on ch_guidance ("MDQ_GUIDANCE");
       a plan's station is visited when an accepted sample's robot pose is within both
       tolerances of it (mdq_pair_pose_distance; defaults MDQD_PLAN_TOL_MM / _DEG). */
    char ch_guidance[MDQD_NAME_LEN];
    double plan_tol_mm, plan_tol_deg;
    /* method (config `method: refined|reprojection`, --method; default refined): 1 =
       reprojection, X refitted to the tag corners where a camera has a board
       (reproj_live.h) */
    int method_reprojection;
} mdqd_config;

void mdqd_config_default(mdqd_config *c);
/* OpenCV FileStorage YAML (config.cpp); see examples/mdqd.yaml for the keys. Relative
   intrinsics / board paths are resolved against the config file's directory.
   0 on success, -1 with a one-line reason in err. */
int mdqd_config_load(const char *path, mdqd_config *c, char *err, size_t errlen);
/* "NAME:GROUP:SETUP" -> appended camera. 0 / -1 with reason. */
int mdqd_config_add_camera(mdqd_config *c, const char *spec, char *err, size_t errlen);
/* "GROUP:TOOL" -> c->tool[GROUP] = TOOL (the config's groups: - group: G, tool: T).
   0 / -1 with reason. */
int mdqd_config_set_tool(mdqd_config *c, const char *spec, char *err, size_t errlen);
/* "[CAMERA:GROUP=]FILE" -> the plan of that calibration (cameras[i].plan); without
   CAMERA:GROUP, of every calibration (refused when they are on more than one group).
   Call after the cameras are configured. 0 / -1 with reason. */
int mdqd_config_set_plan(mdqd_config *c, const char *spec, char *err, size_t errlen);

/* --------------------------------------------------------------- state ---- */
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
    int64_t newest;                     /* largest t ever inserted (0 = none) */
    int have_latest;
    double latest[8];                   /* the most recent pose (for eqs. 15, 16) */
} mdqd_robot_ring;

#define MDQD_SEEN_IMAGES 32   /* recent image times kept per camera (duplicate check) */

typedef struct {
    char name[MDQD_NAME_LEN];
    int has_board;
    mdq_board board;
    mdq_intrinsics K;
    /* one observation per image: a vision system may send the same image as both
       tag_detections_t and target_pose_t (mdq-detect does); the second is a duplicate */
    int64_t seen_utime[MDQD_SEEN_IMAGES];
    int nseen;
} mdqd_camera;

typedef struct {
    int camera;                         /* index into mdqd.cameras */
    int group;
    mdq_setup setup;
    mdq_he_state st;
    int64_t samples;
    int64_t last_utime;                 /* newest sample utime used (journal dedupe) */
    int have_ok;
    mdq_status last_status;
    mdq_he_result res;                  /* the last successful solve; res.dq is the refined
                                           X when have_refined, else the closed form's */
    mdq_refine_buffer rbuf;             /* view over mdqd.refine_store[this calibration] */
    int have_refined, refine_dirty;     /* refined result valid / samples added since */
    mdq_refine_result rres;             /* the last refined result (when have_refined) */
    int64_t stride;                     /* store every stride-th sample (MDQD_REFINE_CAP) */
    int inc_on;                         /* inc seeded: the published estimate is inc's */
    mdq_refine_inc inc;                 /* normal equations over every sample (above) */
    mdq_refine_result incr;             /* inc's last solve (inc_ok) */
    int inc_ok;
    int64_t reseeds;                    /* times inc was started again (MDQD_RESEED_SIGMAS) */
    mdq_refine_buffer fbuf;             /* view over mdqd.fstore[this calibration] */
    mdq_refine_inc pass;                /* the pass in progress: fbuf[0, pass_pos) */
    int32_t pass_pos;
    mdq_refine_inc tail;                /* the samples past the store (not re-evaluable) */
    int64_t passes;                     /* passes completed */
    double pass_step;                   /* the last pass's step, in sigmas (max of both) */
    int64_t converged_at;               /* samples when passes last ran to convergence */
    int reseeding;                      /* a pass from the subset's fit is under way: the
                                           subset's fit is published until it is in */
    /* the plan (guidance.c): plan_n stations in mdqd.plan[this calibration], plan_visited
       of them visited (mdqd.plan_done) */
    int plan_n, plan_visited;
    /* the judged result (drivers/result/judge.h, the same as mdq-calibrate's): what is
       published. usable = status ok or weak; then res.dq is the judged X. */
    int judged, usable;
    res_judgement j;
    /* settle station */
    int station;                        /* 0 none, 1 collecting, 2 done */
    double station_robot[8];
    int64_t station_t, station_img_utime;
    int nimg;
    int station_ncov;                   /* images of the station with a covariance */
    double sum_q[4], sum_t[3], first_q[4];
    double sum_cov[21], sum_sigma_px;   /* their sums (the sample's: the mean, MDQD_COV_*) */
    /* repeated robot poses (lib/mdq.h "Repeated robot poses") over every accepted sample:
       runs of samples at one robot pose (the run's first, run_robot), within
       MDQ_REFINE_SAME_POSE_REL of the robot translations' extent so far (tmin, tmax) */
    int64_t runs, run_len;
    double run_m2;                      /* sum of the closed runs' squared lengths */
    double run_robot[8], tmin[3], tmax[3];
    double judged_rho[2];               /* the last judged fit's repeat_rho_* (rotation,
                                           translation); NaN: its subset had no station with
                                           more than one sample, so it could not tell */
} mdqd_calib;

/* The covariance of one board pose or sample (MDQD_COV_PENDING above). */
typedef struct {
    double cov[21];                     /* upper triangle, target_pose_cov_t.cov's order */
    double sigma_px;                    /* corner noise behind it, px (-1 unknown) */
    int32_t images;                     /* per-image covariances averaged into cov */
} mdqd_cov;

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

/* A target_pose_cov_t waiting for its target_pose_t (cov.c). */
typedef struct {
    int camera;                         /* -1: free slot */
    int64_t utime;
    double position_mm[3], orientation[4];
    mdqd_cov cov;
} mdqd_pending_cov;

typedef struct {
    int n, head;
    int64_t t[MDQD_OFFSET_HIST];
    double q[MDQD_OFFSET_HIST][4];
} mdqd_qhist;

typedef struct mdqd {
    mdqd_config cfg;
    lcm_t *pub;                         /* nullable: nothing published */
    int ncameras, ncalib;
    mdqd_camera cameras[MDQD_MAX_CALIB];
    mdqd_calib calib[MDQD_MAX_CALIB];
    mdq_refine_sample refine_store[MDQD_MAX_CALIB][MDQD_REFINE_CAP];
    int64_t sample_utime[MDQD_MAX_CALIB][MDQD_REFINE_CAP];  /* robot utime of each stored
                                                              sample (samples_detail) */
    mdq_refine_detail refine_detail[MDQD_REFINE_CAP];   /* scratch of mdq_refine_solve */
    mdq_refine_sample fstore[MDQD_MAX_CALIB][MDQD_STORE_CAP];  /* the first samples, in full */
    mdq_refine_detail fdetail[MDQD_MAX_CALIB][MDQD_STORE_CAP]; /* their residuals (passes) */
    double median_scratch[MDQD_STORE_CAP];
    double plan[MDQD_MAX_CALIB][MDQD_MAX_PLAN][8];      /* T_robot_ee of each station, mm */
    int plan_station[MDQD_MAX_CALIB][MDQD_MAX_PLAN];    /* its number (the CSV's station) */
    unsigned char plan_done[MDQD_MAX_CALIB][MDQD_MAX_PLAN];  /* 1: visited */
    mdqd_robot_ring robot[MDQD_MAX_GROUPS + 1];   /* index = group */
    int group_used[MDQD_MAX_GROUPS + 1];
    int nqueue;
    mdqd_image queue[MDQD_QUEUE];       /* sorted by t_robot */
    mdqd_image scratch;                 /* the message being ingested */
    int64_t newest_any;                 /* newest robot-clock time of any stream */
    /* counters */
    int64_t received, accepted, rejected, decode_errors, tags_dropped, journal_samples;
    int64_t reasons[MDQD_R_COUNT];
    /* clock offset */
    int64_t clock_offset_us;
    int clock_valid;
    double clock_corr;
    int64_t images_since_estimate;
    int clock_stable;                   /* consecutive estimates within 1 ms of each other */
    /* images held until the offset is locked (pairing.c): a FIFO ring, in robot-time order */
    mdqd_held hold[MDQD_HOLD];
    int nhold, hold_head;
    int64_t held_total;                 /* images ever held */
    mdqd_qhist hist_robot[MDQD_MAX_GROUPS + 1], hist_cam[MDQD_MAX_CALIB];
    /* journal */
    lcm_eventlog_t *journal;
    char journal_path[MDQD_PATH_LEN];
    /* latency of accepted sample -> published estimate, ns */
    int64_t nlat;
    int64_t lat_ns[MDQD_LATENCIES];
    int64_t judge_ns_max;               /* longest judge so far, wall clock ns */
    int64_t judge_cpu_ns_max;           /* ... and in this thread's CPU time, ns */
    mdq_he_state judge_st;              /* scratch: the closed form over the stored subset */
    int quiet;
    int tool_warned[MDQD_MAX_GROUPS + 1];  /* a tool mismatch of this group was logged */
    /* rate limit per input channel (pose, detections, target, target cov): token buckets,
       wall clock */
    double rate_tokens[4];
    int64_t rate_last_ns[4];
    /* pose covariances (cov.c): the channel ("<ch_target>_COV") and the covariances that
       came before their target pose (a ring; an unmatched one evicted is cov_unmatched) */
    char ch_target_cov[MDQD_NAME_LEN];
    mdqd_pending_cov cov_pending[MDQD_COV_PENDING];
    int cov_pending_next;
    int64_t samples_with_cov;           /* accepted samples (live) carrying a covariance */
    /* journal session (journal.c): 0 = no journal. A journal without a session record
       (written before sessions) is session 1, started at its first record's utime. */
    int session;
    int64_t session_started_us;          /* wall clock, us since the epoch */
    int session_from_sample;             /* 1: started_us is the first record's utime */
    int archived_session;                /* --new-session: the session archived, else 0 */
    int64_t archived_samples;
    char archived_path[MDQD_PATH_LEN];
    mdqd_reproj rp;                     /* --method reprojection (reproj_live.h) */
} mdqd;

/* Sets up cameras (loads intrinsics / boards) and calibrations; pub may be NULL.
   d must be zeroed (calloc). 0 / -1 with reason. */
int mdqd_init(mdqd *d, const mdqd_config *cfg, lcm_t *pub, char *err, size_t errlen);
void mdqd_fini(mdqd *d);
/* Subscribes the raw handlers to cfg's channels on `in`. */
int mdqd_subscribe(mdqd *d, lcm_t *in);

/* One raw message by channel name (exact match against cfg's channels): what both the LCM
   subscription and the log replay call. 1 handled, 0 not one of ours (ignored). */
int mdqd_dispatch(mdqd *d, const char *channel, const void *data, int len);
/* Replay an LCM event log (the path of a file:// URL): every event through mdqd_dispatch,
   in log order, read with mdqd_log_read (bounded) rather than LCM's file provider (whose
   reader thread and per-message wake-up cost more than the handlers). speed 0: as fast as it can; speed s > 0: paced at s times the
   log's own timestamps (as the URL's speed=s asks). *stop is polled between events;
   on_tick(d) (nullable) runs about every 1000 events, and while paced before each event.
   Events seen in *events (nullable). 0 at the end of the log, -1 when it cannot be opened
   (reason in err). */
int mdqd_replay_log(mdqd *d, const char *path, double speed, volatile sig_atomic_t *stop,
                    void (*on_tick)(mdqd *d), int64_t *events, char *err, size_t errlen);

/* Raw message entry points (what the LCM handlers call; tests call them directly). */
void mdqd_on_pose(mdqd *d, const void *data, int len);
void mdqd_on_detections(mdqd *d, const void *data, int len);
void mdqd_on_target(mdqd *d, const void *data, int len);
/* cov.c: target_pose_cov_t on d->ch_target_cov: wire check, decode, finite, camera, utime,
   positive definite (the test mdq_refine_add_cov applies), then attached to its target
   pose (queued image with the same camera and utime) or kept in cov_pending for it. */
void mdqd_on_target_cov(mdqd *d, const void *data, int len);
/* cov.c: a target_pose_t image (its pose in im->target) takes its covariance from
   cov_pending when it came first (pose matched within MDQD_COV_POSE_TOL_*); else it waits
   for it (im->wait_cov, at most MDQD_COV_WAIT_US). */
void mdqd_cov_attach_pending(mdqd *d, mdqd_image *im);
#define MDQD_COV_POSE_TOL_MM 1e-3   /* a covariance's pose equals its target pose within */
#define MDQD_COV_POSE_TOL_Q  1e-6   /* these (mm; quaternion components, up to sign) */
/* cov.c: 0 when cov is usable for a sample (robot, target) of setup (the test of
   mdq_refine_add_cov: finite, positive definite, not numerically singular), else -1. */
int mdqd_cov_check(mdq_setup setup, const double robot[8], const double target[8],
                   const double cov[21]);
/* cov.c: the sample_cov_t journal record of a sample (written before its sample_t, not
   synced: the sample_t's sync covers both). 0 / -1. */
int mdqd_cov_journal(mdqd *d, int k, int64_t utime, const mdqd_cov *cov);
/* cov.c: decode a sample_cov_t journal record (wire check first). 0 / -1; on 0 *utime,
   camera (NUL-terminated, MDQD_NAME_LEN), *group and *cov are set. */
int mdqd_cov_decode_record(const void *data, int len, int64_t *utime,
                           char camera[MDQD_NAME_LEN], int *group, mdqd_cov *cov);

/* Process every queued image now (end of a log, shutdown), and bring every judged estimate
   up to date (a judge outside the schedule: it never seeds or relinearises the incremental
   estimate, so the published values stay those of the sample-count schedule). */
void mdqd_flush(mdqd *d);
/* Judge calibration k (closed form, refinement, diagnosis: res_judge_run on the stored
   subset; then the incremental estimate over every sample, see MDQD_REFINE_CAP) if samples
   were added since the last judge. */
void mdqd_refine(mdqd *d, int k);
/* Publish MDQ_STATUS and the dual-arm relations; now = wall clock us. */
void mdqd_publish_status(mdqd *d, int64_t now_us);
/* Write --result: a JSON array with one object per calibration: camera, group, pairing,
   clock_offset_us, clock_offset_estimated, then every field of mdq-calibrate's JSON
   (res_json_write_judgement; samples_detail entries labelled by "utime"), then the dual-arm
   relations. Uses d->refine_detail as scratch. 0 / -1. */
int mdqd_write_result(mdqd *d, FILE *f);
/* Publish every calibration with samples as it stands (stamped with its newest sample's
   utime), its guidance_t and the dual-arm relations: after a journal replay. */
void mdqd_publish_calibrations(mdqd *d);

/* internal, across files */
void mdqd_reject(mdqd *d, mdqd_reason r);
void mdqd_robot_insert(mdqd *d, int group, const mdqd_robot_pose *p);
void mdqd_queue_image(mdqd *d, mdqd_image *img); /* img: caller scratch, may be modified */
void mdqd_process_ready(mdqd *d);
/* Accept one sample into calibration k: dedupe, journal, add, solve, publish. 0 / -1. */
/* cov (nullable): the target pose's covariance (MDQD_COV_* above); one that fails
   mdqd_cov_check is dropped (the sample is used without it). */
int mdqd_accept(mdqd *d, int k, int64_t utime, int64_t image_utime, const double robot[8],
                const double target[8], int images, const mdqd_cov *cov, int from_journal);
int mdqd_find_camera(const mdqd *d, const char *name);

/* journal.c: open DIR/mdqd-journal.lcmlog (DIR created 0700 with its missing parents, the
   file 0600, created if missing), replay every complete record into the calibrations, cut
   off a torn tail, reopen for append. The first record of a journal is its session
   (session_t on MDQ_SESSION: number, start time); a journal without one (older mdqd) loads
   as session 1 started at its first record's utime. With cfg.journal_new_session the old
   journal is archived first (renamed DIR/mdqd-journal.session-N[.K].lcmlog, kept, 0600)
   and the new one starts empty as session N+1. Unless quiet, the first stderr line says
   what was resumed: "mdqd: resuming 24 samples recorded 2026-12-12 10:31 (session 3) ..."
   (local time) or "mdqd: new session 4 in PATH[; 24 samples of session 3 archived as P]". */
int mdqd_journal_open(mdqd *d, const char *dir, char *err, size_t errlen);
/* MDQ_SESSION (session_t) now: nothing without a journal or a publisher. */
void mdqd_publish_session(mdqd *d, int64_t now_us);
int mdqd_journal_append(mdqd *d, const void *buf, int len, int64_t utime);
/* The same on another channel (reproj_live.c: MDQD_CORNERS_CHANNEL). */
int mdqd_journal_append_on(mdqd *d, const char *channel, const void *buf, int len,
                           int64_t utime);
/* A sample_cov_t record (channel MDQ_SAMPLE_COV), flushed but not synced: the sample_t
   written after it syncs both. */
int mdqd_journal_append_cov(mdqd *d, const void *buf, int len, int64_t utime);
/* The next record of an LCM event log (sync word, event number, timestamp, channel length,
   data length, channel, data; big-endian), read with bounds: LCM's own reader allocates
   whatever length a corrupt file claims (up to 2 GB; found by fuzz_mdqd_journal). Scans
   forward to the next sync word like LCM's; a sync word followed by impossible lengths
   (channel >= MDQD_NAME_LEN, data > cap) is not a record. 1 = record (channel
   NUL-terminated, data[0..*datalen), *timestamp in us when non-NULL), 0 = end of file or a
   record cut by it. Used for the journal and for file:// input. */
int mdqd_log_read(FILE *f, char chan[MDQD_NAME_LEN], unsigned char *data, int cap,
                  int *datalen, int64_t *timestamp);
#define MDQD_MAX_MESSAGE (1 << 20)   /* largest input message read from a log (bytes) */
void mdqd_journal_close(mdqd *d);

/* pairing.c */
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
   normalised correlation at the peak. 0 ok, -1 too little data or motion. */
int mdqd_estimate_clock_offset(const int64_t *t_robot, const double (*q_robot)[4], int nr,
                               const int64_t *t_cam, const double (*q_cam)[4], int nc,
                               int64_t max_offset_us, int64_t step_us, int64_t *offset_us,
                               double *corr);

/* Slerp-interpolated unit dual quaternion between a (u = 0) and b (u = 1): rotation slerp,
   translation linear. */
void mdqd_dq_interp(const double a[8], const double b[8], double u, double dest[8]);

/* wire.c: structural checks of raw LCM buffers before the lcm-gen decode (bounded string
   lengths with a terminating NUL, bounded counts, exact size). 0 ok, -1 bad. */
int mdqd_wire_fs100_pose(const void *buf, int len);
int mdqd_wire_tag_detections(const void *buf, int len, int max_detections);
int mdqd_wire_target_pose(const void *buf, int len);
int mdqd_wire_calibration(const void *buf, int len);
int mdqd_wire_sample(const void *buf, int len);
int mdqd_wire_sample_corners(const void *buf, int len, int max_tags); /* reproj_live.c */
int mdqd_wire_guidance(const void *buf, int len); /* mdq-emit reads it */
int mdqd_wire_target_pose_cov(const void *buf, int len);
int mdqd_wire_sample_cov(const void *buf, int len);

/* security.c (docs/security.md). LCM has no authentication: an input or publish URL that
   reaches beyond this host (udpm with ttl > 0, tcpq to a non-loopback host) is refused
   unless allow_network (--allow-ttl), and then warned about on stderr. NULL / "" is the
   default, MDQD_DEFAULT_URL. 0 ok, -1 with a one-line reason in err. */
#define MDQD_DEFAULT_URL "udpm://239.255.76.67:7667?ttl=0"
int mdqd_check_url(const char *url, int allow_network, char *err, size_t errlen);
/* Token bucket of input channel ch (0 pose, 1 detections, 2 target, 3 target cov) at now_ns: 0 take one
   message, -1 over cfg.max_rate_hz (counted as MDQD_R_RATE by the caller). */
int mdqd_rate_take(mdqd *d, int ch, int64_t now_ns);

/* guidance.c (issue 13, docs/plan.md): publish guidance_t on cfg.ch_guidance for
   calibration k: predicted sigma now, the best next station (among the plan's stations not
   yet visited when calibration k has a plan, else around the current robot pose) and the
   sigma after it; "plan-complete" when every station of the plan was visited. */
void mdqd_guidance_publish(mdqd *d, int k, int64_t utime);
/* Load calibration k's plan from mdq-plan's stations CSV (header naming at least robot_x,
   robot_y, robot_z, robot_qw, robot_qx, robot_qy, robot_qz; station optional, else the row
   number; other columns ignored; at most MDQD_MAX_PLAN rows, unit quaternions). Read with
   bounded lines, nothing allocated. 0 / -1 with "PATH:LINE: reason" in err. */
int mdqd_plan_load(mdqd *d, int k, const char *path, char *err, size_t errlen);
/* An accepted sample of calibration k at T_robot_ee `robot` (live or from the journal):
   every unvisited station within cfg.plan_tol_mm and plan_tol_deg of it becomes visited. */
void mdqd_plan_visit(mdqd *d, int k, const double robot[8]);

int64_t mdqd_wall_us(void);
int64_t mdqd_mono_ns(void);

#endif /* MDQD_H */
