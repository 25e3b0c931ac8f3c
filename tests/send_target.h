/* send_target.h - the camera side of the mdqd tests on memq:// (test_mdqd, test_badinput,
   test_mdqd_cov): one target_pose_t on MDQ_TARGET_POSE. */
#ifndef MDQ_TESTS_SEND_TARGET_H
#define MDQ_TESTS_SEND_TARGET_H

#include <string.h>

#include <lcm/lcm.h>
#include <mdq_target_pose_t.h>

#include "mdq.h"

/* Camera `camera` saw the board at pose T (unit dual quaternion, mm) at time t
   (reprojection 0.1 px). */
static inline void send_target_pose(lcm_t *lcm, int64_t t, const char *camera, const double T[8])
{
    mdq_target_pose_t m;
    m.utime = t;
    m.camera = (char *)camera;
    mdq_dq_translation(T, m.position_mm);
    memcpy(m.orientation, T, 4 * sizeof(double));
    m.reprojection_px = 0.1;
    mdq_target_pose_t_publish(lcm, "MDQ_TARGET_POSE", &m);
}

#endif
