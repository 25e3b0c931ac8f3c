/*
 * emit_watch.h - mdq-emit's live terminal view (--watch) and its report of mdqd's status
 * counters (status_t on MDQ_STATUS). mdq-emit.c only parses the options and
 * calls these; everything the view and the report know is here.
 *
 * What the view shows and where each value comes from (nothing is invented):
 *   per (camera, group), from calibration_t (MDQ_CALIBRATION or --channel):
 *     samples, judged status, the last EMIT_WATCH_SIGMA_HISTORY sigma_rotation values
 *     (one per published sample count, degrees, newest last) and their trend, the
 *     translation of X in mm and sigma_translation_mm;
 *     observability: from mdqd's guidance_t (on the guidance channel, default
 *     MDQ_GUIDANCE) once one arrived: "sigma R deg T mm", X's predicted sigma now (or "no
 *     estimate yet"), the suggested axis = its rotate_axis (robot base frame; "-" when it
 *     names no next station or no axis), and under the row its next station ("next: plan
 *     station 6 (plan: 5 of 8 visited) -> x y z mm; sigma after ...", "next:
 *     around-current, rotate -30 deg -> ...", "plan complete: 8 of 8 stations visited");
 *     before any guidance_t the view derives it from the judged status where the status
 *     decides it (ok: "observable", weak: "weak", degenerate: "NOT observable", too-few:
 *     "unknown, too few"; otherwise "?"), marked "(status)";
 *   daemon-wide, from status_t (MDQ_STATUS): received / accepted / rejected / decode
 *     errors, the clock offset, the rejection totals by reason, and the last rejections:
 *     the reasons whose counts grew at the newest status message that showed growth.
 *     status_t counts rejections for the whole daemon, not per camera: the view says so.
 *   the newest session_t (MDQ_SESSION), when mdqd runs with a journal.
 *
 * Terminal: when stdin is a tty it is put in non-canonical, no-echo mode (signals stay on:
 * Ctrl-C is SIGINT) and restored on every exit path (q, Ctrl-C / SIGTERM / SIGHUP, end of
 * input, LCM error, and atexit); Ctrl-Z restores it while stopped and fg takes it again.
 * When stdout is a tty the view draws on the alternate screen (cursor home, each line
 * cleared, rest of screen cleared: no flicker, no scrolling) and the last view is printed
 * on the normal screen at exit; otherwise each refresh is printed as
 * plain text, separated by a blank line. When stdin is not a tty the view ends at its EOF
 * (or on a 'q' read from it, or a signal).
 */
#ifndef MDQ_EMIT_WATCH_H
#define MDQ_EMIT_WATCH_H

#include <stdio.h>

#include <lcm/lcm.h>

#define EMIT_WATCH_SIGMA_HISTORY 6  /* sigma values kept per calibration for the trend */
#define EMIT_WATCH_REFRESH_MS 250   /* at most one redraw per this, and one per second */

/* The live view: subscribes to cal_channel (calibration_t), "MDQ_STATUS" (status_t),
   "MDQ_SESSION" (session_t) and the guidance channel (guidance_t) on lcm (messages are recognised by fingerprint, so any of them
   may arrive on any of these channels), draws until q / Ctrl-C / a signal / EOF of a
   non-tty stdin. is_file: lcm reads a log; at its end the view stays (marked "log ended")
   until q. The caller still owns lcm. Returns the exit code: 0 on a user stop (q, signal,
   EOF), 1 when LCM fails while live, 2 when the terminal cannot be set up. */
int emit_watch_run(lcm_t *lcm, const char *cal_channel, int is_file);

/* The channel emit_watch_run takes guidance_t from (default "MDQ_GUIDANCE"; mdq-emit
   --guidance-channel). Before emit_watch_run; NULL, "" or a name >= MDQD_NAME_LEN: unchanged. */
void emit_watch_guidance_channel(const char *channel);

/* Guidance for the view: the observability text and the robot-frame axis to rotate about
   next of one (camera, group); what each guidance_t received by emit_watch_run sets. axis
   may be NULL (no axis). Before emit_watch_run or from a handler it runs. */
void emit_watch_set_guidance(const char *camera, int group, const char *observability,
                             const double axis[3]);

/* --channel MDQ_STATUS (or any channel carrying status_t): mdq-emit's calibration handler
   offers every message it cannot decode as calibration_t here first. Returns 1 when buf
   is a status_t (kept: the newest, and the one before it for "since the previous"), 0 if
   not. */
int emit_status_take(const void *buf, int len);
/* Number of status_t messages taken. */
int emit_status_count(void);
/* The newest status_t as a readable report (fmt 0 text, 1 JSON, 2 YAML) on f: totals,
   every reason with a non-zero count (largest first; JSON / YAML list every reason), the
   growth since the previous status message. 0 when written, -1 when no status was taken
   or f failed. */
int emit_status_print(FILE *f, int fmt, const char *channel);

#endif /* MDQ_EMIT_WATCH_H */
