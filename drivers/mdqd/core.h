/*
 * core.h - the leaf of mdqd (core.c, wire.c, security.c): the configuration, the cameras
 * and their lookup, counters, rejection reasons, clocks, and what every layer reads of
 * the others' results (the camera-to-robot clock offset, each group's newest robot pose).
 * Includes no other layer.
 *
 * Times: every pairing decision uses the utimes INSIDE the messages, robot clock:
 *   t_robot = image utime + clock_offset_us.
 * Units: poses are unit dual quaternions in MILLIMETRES (libmdq convention, mdq.h).
 */
#ifndef MDQD_CORE_H
#define MDQD_CORE_H

#include <stdint.h>
#include <stdio.h>

#include <lcm/lcm.h>

#include "mdq.h"
#include "board.h"
#include "config.h"
#include "security.h"
#include "wire.h"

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
    mdqd_config cfg;
    lcm_t *pub;                         /* nullable: nothing published */
    int quiet;                          /* 1: no stderr lines */
    int ncameras;
    mdqd_camera cameras[MDQD_MAX_CALIB];
    int group_used[MDQD_MAX_GROUPS + 1];  /* a configured calibration uses the group */
    /* counters */
    int64_t received, accepted, rejected, decode_errors, tags_dropped, journal_samples;
    int64_t reasons[MDQD_R_COUNT];
    /* the camera-to-robot clock offset (pairing.c estimates it with clock_offset auto) */
    int64_t clock_offset_us;
    int clock_valid;
    double clock_corr;
    /* the newest robot pose of each group (index = group; pairing.c writes it, the
       dual-arm relations eqs. 15, 16 and guidance read it) */
    int have_latest[MDQD_MAX_GROUPS + 1];
    double latest[MDQD_MAX_GROUPS + 1][8];  /* T_robot_ee, mm */
} mdqd_core;

/* Count a rejection: reasons[r], and decode_errors (MDQD_R_DECODE) or rejected. */
void mdqd_reject(mdqd_core *c, mdqd_reason r);
/* Index of the camera called name, or -1. */
int mdqd_find_camera(const mdqd_core *c, const char *name);
int64_t mdqd_wall_us(void);             /* CLOCK_REALTIME, us since the epoch */
int64_t mdqd_mono_ns(void);             /* CLOCK_MONOTONIC, ns */
int64_t mdqd_cpu_ns(void);              /* this thread's CPU time, ns */

#endif /* MDQD_CORE_H */
