/* pair.h - which robot pose belongs to a camera image (mdqd live, mdq-calibrate offline).
 * Times: int64 us on the robot's clock; poses: unit T_robot_ee, caller's unit (mm in
 * mdqd). The caller owns the ring storage and the scratch. A query's outcome is an
 * mdq_pair_result out-parameter; the mdq_status says whether the call ran.
 * See docs/lib/pair.md. */
#ifndef MDQ_PAIR_H
#define MDQ_PAIR_H

#include "status.h"

#ifdef __cplusplus
extern "C" {
#endif

#define MDQ_PAIR_SPEED_BASELINE_US 100000  /* angular speed over >= this baseline (clock offset) */
#define MDQ_PAIR_SPEED_MAX_RAD_S   20.0    /* faster "motion" is a tracking glitch: dropped */
#define MDQ_PAIR_SPEED_SMOOTH      5       /* moving-average half width, grid steps */
#define MDQ_PAIR_CLOCK_MIN_OVERLAP 50      /* grid steps both speeds must share */

typedef enum {
    MDQ_PAIR_OK = 0,
    MDQ_PAIR_NO_ROBOT,   /* no robot poses bracketing t */
    MDQ_PAIR_GAP,        /* bracketing poses further apart than max_gap_us */
    MDQ_PAIR_MOVING,     /* settle: a pose in the window moved more than the limits */
    MDQ_PAIR_DUPLICATE   /* insert: a pose with this time is already held (not stored) */
} mdq_pair_result;

typedef struct {
    int64_t t_us;        /* robot clock */
    double dq[8];        /* T_robot_ee, unit */
} mdq_pair_pose;

/* Robot pose history over caller storage, sorted by t_us (oldest first). Full: the oldest
   half is dropped (amortised O(1)). Fields are read-only for the caller. */
typedef struct {
    mdq_pair_pose *p;
    int n, cap;
} mdq_pair_ring;

/* storage[cap] stays the caller's; cap >= 2. MDQ_E_NULL, MDQ_E_RANGE. */
mdq_status mdq_pair_ring_init(mdq_pair_ring *r, mdq_pair_pose *storage, int cap); /* stack: 8 B */
/* Insert in time order (late poses are sorted in). *result = MDQ_PAIR_OK or
   MDQ_PAIR_DUPLICATE. MDQ_E_NULL. */
mdq_status mdq_pair_ring_insert(mdq_pair_ring *r, int64_t t_us, const double dq[8],
                                mdq_pair_result *result); /* stack: 336 B */
/* Interpolation between a (u = 0) and b (u = 1): rotation slerp (shorter arc), translation
   linear; dest may alias a or b. MDQ_E_NULL, MDQ_E_NONFINITE. */
mdq_status mdq_pair_interp(const double a[8], const double b[8], double u, double dest[8]);
    /* stack: 920 B */
/* How far apart two poses are: |t_a - t_b| (caller's unit) and the rotation angle between
   them in [0, pi] (either quaternion sign). Either output may be NULL. */
mdq_status mdq_pair_pose_distance(const double a[8], const double b[8], double *translation,
                                  double *rotation_rad); /* stack: 608 B */
/* Pose at t: the held pose at exactly t, else interpolated between the bracketing poses.
   *result MDQ_PAIR_OK (dest set), MDQ_PAIR_NO_ROBOT, MDQ_PAIR_GAP. MDQ_E_NULL. */
mdq_status mdq_pair_at(const mdq_pair_ring *r, int64_t t_us, int64_t max_gap_us, double dest[8],
                       mdq_pair_result *result); /* stack: 960 B */
/* Settle: still when every pose from the last at or before t - window_us to the first at
   or after t lies within settle_mm (caller's unit) and settle_deg of the pose at t, no gap
   > max_gap_us. *result MDQ_PAIR_OK (dest = pose at t), MOVING, NO_ROBOT, GAP. */
mdq_status mdq_pair_still(const mdq_pair_ring *r, int64_t t_us, int64_t max_gap_us,
                          int64_t window_us, double settle_mm, double settle_deg,
                          double dest[8], mdq_pair_result *result); /* stack: 1152 B */
/* Scratch doubles mdq_pair_clock_offset needs for streams spanning span_us:
   3 * (span_us / step_us + 1) + 2 * (max_offset_us / step_us) + 1. MDQ_E_RANGE. */
mdq_status mdq_pair_clock_scratch_len(int64_t span_us, int64_t max_offset_us, int64_t step_us,
                                      long *dest); /* stack: 8 B */
/* Clock offset of two orientation streams (times strictly increasing) from their angular
   speeds: robot time = camera time + *offset_us, |offset| <= max_offset_us, grid step_us;
   *corr (nullable): correlation at the peak. scratch[scratch_len]: caller memory.
   MDQ_E_NULL; MDQ_E_RANGE (step/range, nr or nc < 10, span <= 0); MDQ_E_FULL (scratch);
   MDQ_E_DEGENERATE (too little overlap or motion). */
mdq_status mdq_pair_clock_offset(const int64_t *t_robot_us, const double (*q_robot)[4], int nr,
                                 const int64_t *t_cam_us, const double (*q_cam)[4], int nc,
                                 int64_t max_offset_us, int64_t step_us, double *scratch,
                                 long scratch_len, int64_t *offset_us, double *corr);
    /* stack: 560 B */

#ifdef __cplusplus
}
#endif
#endif /* MDQ_PAIR_H */
