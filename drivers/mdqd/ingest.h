/*
 * ingest.h - the ingest layer of mdqd (ingest.c, cov.c): LCM handlers that check each raw
 * message on the wire, decode it with lcm-gen, validate it, count it, and hand robot
 * poses and images down to the pairing layer.
 */
#ifndef MDQD_INGEST_H
#define MDQD_INGEST_H

#include <stdint.h>

#include <lcm/lcm.h>

#include "core.h"
#include "pairing.h"

/* A target_pose_cov_t waiting for its target_pose_t (cov.c). */
typedef struct {
    int camera;                         /* -1: free slot */
    int64_t utime;
    double position_mm[3], orientation[4];
    mdqd_cov cov;
} mdqd_pending_cov;

typedef struct {
    mdqd_core *core;                    /* the leaf (set by the owner) */
    mdqd_pair *pair;                    /* where poses and images go (set by the owner) */
    mdqd_image scratch;                 /* the message being ingested */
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
} mdqd_ingest;

/* The channels and buffers (cfg read from core): 0 / -1 with reason (a target channel too
   long for its _COV channel). */
int mdqd_ingest_init(mdqd_ingest *d, char *err, size_t errlen);
/* One raw message by channel name (exact match against cfg's channels): what both the LCM
   subscription and the log replay call. 1 handled, 0 not one of ours (ignored). */
int mdqd_ingest_dispatch(mdqd_ingest *d, const char *channel, const void *data, int len);
/* Subscribes the raw handlers (rate-limited, then mdqd_ingest_dispatch) to cfg's channels
   on `in`. 0 / -1. */
int mdqd_ingest_subscribe(mdqd_ingest *d, lcm_t *in);
/* Raw message entry points (what the dispatch calls; tests and fuzzers call them
   directly). */
void mdqd_on_pose(mdqd_ingest *d, const void *data, int len);
void mdqd_on_detections(mdqd_ingest *d, const void *data, int len);
void mdqd_on_target(mdqd_ingest *d, const void *data, int len);
/* cov.c: target_pose_cov_t on d->ch_target_cov: wire check, decode, finite, camera, utime,
   positive definite (the test mdq_refine_add_cov applies), then attached to its target
   pose (queued image with the same camera and utime) or kept in cov_pending for it. */
void mdqd_on_target_cov(mdqd_ingest *d, const void *data, int len);
/* cov.c: a target_pose_t image (its pose in im->target) takes its covariance from
   cov_pending when it came first (pose matched within MDQD_COV_POSE_TOL_*); else it waits
   for it (im->wait_cov, at most MDQD_COV_WAIT_US). */
void mdqd_cov_attach_pending(mdqd_ingest *d, mdqd_image *im);
#define MDQD_COV_POSE_TOL_MM 1e-3   /* a covariance's pose equals its target pose within */
#define MDQD_COV_POSE_TOL_Q  1e-6   /* these (mm; quaternion components, up to sign) */
/* Token bucket of input channel ch (0 pose, 1 detections, 2 target, 3 target cov) at
   now_ns: 0 take one message, -1 over cfg.max_rate_hz (counted as MDQD_R_RATE by the
   caller). */
int mdqd_rate_take(mdqd_ingest *d, int ch, int64_t now_ns);

#endif /* MDQD_INGEST_H */
