/* fs100_msg.h - fill an mdq_fs100_pose_t (lcm-gen) from a pose: the one place that maps
 * libmdq's FS100 conversion onto the message's fields (used by mdq-sim and the tests). */
#ifndef MDQ_FS100_MSG_H
#define MDQ_FS100_MSG_H

#include <stdint.h>

#include <mdq_fs100_pose_t.h>

#include "mdq.h"

#ifdef __cplusplus
extern "C" {
#endif

/* m = the FS100 message of T_robot_ee (dual quaternion in mm, mdq_fs100_from_dq: um and
   0.0001 deg, R = Rz*Ry*Rx) stamped utime, for group and frame (16 = base); form, tool and
   user_frame 0; running 1 / 0 / -1 (unknown). MDQ_E_RANGE when the pose does not fit. */
mdq_status mdq_fs100_msg_from_dq(const double T_robot_ee_mm[8], int64_t utime, int group,
                                 int frame, int running, mdq_fs100_pose_t *m);

#ifdef __cplusplus
}
#endif
#endif /* MDQ_FS100_MSG_H */
