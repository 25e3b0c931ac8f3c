/*
 * mdqd.h - the calibration daemon's public API (C99): what main.c and the tests call.
 *
 * Data flow, one way (daemon.h has the layers):
 *   LCM message -> ingest (wire check, decode, validation, counters)
 *   -> pairing (robot ring per group, image queue, settle or interpolate, clock offset)
 *   -> calibration (accept: journal first, then the libmdq accumulator, the judge, and
 *      with --method reprojection the fit to the tag corners) -> calibration_t published.
 *   The journal only stores; on start its records are replayed through the same accept.
 *
 * Times: every pairing decision uses the utimes inside the messages, robot clock:
 *   t_robot = image utime + clock_offset_us.
 * Units: poses are unit dual quaternions in millimetres (libmdq convention, mdq.h).
 * Memory: the mdqd object holds every buffer (fixed sizes, config.h); mdqd_create is mdqd's
 *   only allocation (daemon.h says what the libraries below allocate). Bounds are the
 *   security model's: counts, string lengths, queue sizes.
 * Paths: only from the command line / config file, never from a message.
 */
#ifndef MDQD_H
#define MDQD_H

#include <signal.h>
#include <stdint.h>
#include <stdio.h>

#include <lcm/lcm.h>

#include "config.h"
#include "security.h"
#include "wire.h"

typedef struct mdqd mdqd;

/* A zeroed daemon (calloc; NULL when out of memory), destroyed with mdqd_destroy (which
   calls mdqd_fini). */
mdqd *mdqd_create(void);
void mdqd_destroy(mdqd *d);
/* 1: no stderr lines (before mdqd_init). */
void mdqd_set_quiet(mdqd *d, int quiet);
/* Sets up cameras (loads intrinsics / boards) and calibrations; pub may be NULL (nothing
   published). d must be zeroed (mdqd_create). 0 / -1 with reason. */
int mdqd_init(mdqd *d, const mdqd_config *cfg, lcm_t *pub, char *err, size_t errlen);
/* Closes the journal. */
void mdqd_fini(mdqd *d);
/* Open the journal in dir and resume from it (calib.h mdqd_cal_resume). 0 / -1. */
int mdqd_resume(mdqd *d, const char *dir, char *err, size_t errlen);
/* Subscribes the raw handlers to cfg's channels on `in` (live input is rate-limited per
   channel, cfg.max_rate_hz). 0 / -1. */
int mdqd_subscribe(mdqd *d, lcm_t *in);
/* One raw message by channel name (exact match against cfg's channels): what both the LCM
   subscription and the log replay call. 1 handled, 0 not one of ours (ignored). */
int mdqd_dispatch(mdqd *d, const char *channel, const void *data, int len);
/* Replay an LCM event log (the path of a file:// URL): every event through mdqd_dispatch,
   in log order, read with mdqd_log_read (bounded) rather than LCM's file provider (whose
   reader thread and per-message wake-up cost more than the handlers). speed 0: as fast as
   it can; speed s > 0: paced at s times the log's own timestamps (as the URL's speed=s
   asks). *stop is polled between events; on_tick(d) (nullable) runs about every 1000
   events, and while paced before each event. Events seen in *events (nullable). 0 at the
   end of the log, -1 when it cannot be opened (reason in err). */
int mdqd_replay_log(mdqd *d, const char *path, double speed, volatile sig_atomic_t *stop,
                    void (*on_tick)(mdqd *d), int64_t *events, char *err, size_t errlen);
/* Process every queued image now (end of a log, shutdown), and bring every judged estimate
   up to date (a judge outside the schedule: it never seeds or relinearises the incremental
   estimate, so the published values stay those of the sample-count schedule). */
void mdqd_flush(mdqd *d);
/* Publish MDQ_STATUS and the dual-arm relations; now = wall clock us. */
void mdqd_publish_status(mdqd *d, int64_t now_us);
/* MDQ_SESSION (session_t) now: nothing without a journal or a publisher. */
void mdqd_publish_session(mdqd *d, int64_t now_us);
/* Write --result (calib.h mdqd_cal_write_result). 0 / -1. */
int mdqd_write_result(mdqd *d, FILE *f);
/* stderr: the counters, every rejection reason with its count, the clock offset, and
   with --method reprojection each fit and its cost. */
void mdqd_print_summary(const mdqd *d);
/* stderr: the first calibration not usable (status, samples, why). 1 if there is one,
   else 0. */
int mdqd_report_uncalibrated(const mdqd *d);
/* Wall clock (CLOCK_REALTIME), us since the epoch: the now of the publish calls. */
int64_t mdqd_wall_us(void);

#endif /* MDQD_H */
