/*
 * clock.h - the camera-to-robot clock offset of two recorded orientation streams, shared by
 * mdqd (its first calibration with data) and mdq-calibrate --robot/--camera
 * (--clock-offset auto): one call over lib/'s mdq_pair_clock_offset that sizes and owns
 * its scratch memory, and one rule for when the estimate is usable.
 *
 * Offset     robot time = camera time + *offset_us (microseconds).
 * Streams    times strictly increasing, one unit quaternion [w x y z] per time (T_robot_ee's
 *            rotation, T_cam_target's); any rates; at least MDQ_CLOCK_MIN_ROWS rows each.
 * Usable     MDQ_CLOCK_OK only when the correlation at the peak is > MDQ_CLOCK_MIN_CORR.
 * Memory     mdq_clock_estimate allocates the scratch (3 * (span / step + 1) + 2 *
 *            (max_offset / step) + 1 doubles) and frees it before returning;
 *            mdq_clock_estimate_buf takes the caller's (mdqd: fixed at start-up).
 */
#ifndef MDQ_CLOCK_H
#define MDQ_CLOCK_H

#include <stdint.h>

#include "mdq.h"

#ifdef __cplusplus
extern "C" {
#endif

#define MDQ_CLOCK_MIN_ROWS 10    /* rows each stream needs (lib/pair.c's own minimum) */
#define MDQ_CLOCK_MIN_CORR 0.5   /* a correlation at or below this is no estimate */
#define MDQ_CLOCK_STEP_US 5000   /* the grid mdqd and mdq-calibrate search on */

typedef enum {
    MDQ_CLOCK_OK = 0,      /* *offset_us and *corr hold the estimate */
    MDQ_CLOCK_FEW_ROWS,    /* nr or nc < MDQ_CLOCK_MIN_ROWS (or a NULL time array) */
    MDQ_CLOCK_NO_MEMORY,   /* the scratch could not be allocated */
    MDQ_CLOCK_FAILED,      /* libmdq refused (*lib says why: range, too little overlap or
                              motion); *corr as mdq_pair_clock_offset left it */
    MDQ_CLOCK_WEAK         /* *offset_us, *corr written, but corr <= MDQ_CLOCK_MIN_CORR */
} mdq_clock_status;

/* Estimates the offset of the camera stream (t_cam_us, q_cam, nc) against the robot
   stream (t_robot_us, q_robot, nr), searching |offset| <= max_offset_us on a grid of
   step_us. offset_us, corr: written on OK and WEAK (corr nullable). lib (nullable): libmdq's
   status of the sizing and search (MDQ_OK unless MDQ_CLOCK_FAILED). */
mdq_clock_status mdq_clock_estimate(const int64_t *t_robot_us, const double (*q_robot)[4],
                                    int nr, const int64_t *t_cam_us, const double (*q_cam)[4],
                                    int nc, int64_t max_offset_us, int64_t step_us,
                                    int64_t *offset_us, double *corr, mdq_status *lib);

/* The same with the caller's scratch[0..scratch_len): MDQ_CLOCK_NO_MEMORY when the streams'
   span needs more (no estimate; nothing allocated). */
mdq_clock_status mdq_clock_estimate_buf(const int64_t *t_robot_us, const double (*q_robot)[4],
                                        int nr, const int64_t *t_cam_us,
                                        const double (*q_cam)[4], int nc, int64_t max_offset_us,
                                        int64_t step_us, double *scratch, long scratch_len,
                                        int64_t *offset_us, double *corr, mdq_status *lib);

#ifdef __cplusplus
}
#endif

#endif
