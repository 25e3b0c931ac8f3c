/* fs100_msg.c - see fs100_msg.h. */
#include "fs100_msg.h"

#include <string.h>

mdq_status mdq_fs100_msg_from_dq(const double T_robot_ee_mm[8], int64_t utime, int group,
                                 int frame, int running, mdq_fs100_pose_t *m)
{
    mdq_fs100_pose p;
    if (!m) return MDQ_E_NULL;
    mdq_status s = mdq_fs100_from_dq(T_robot_ee_mm, &p);
    if (s != MDQ_OK) return s;
    memset(m, 0, sizeof *m);
    m->utime = utime;
    m->group = (int16_t)group;
    m->frame = frame;
    m->x_um = p.x_um;
    m->y_um = p.y_um;
    m->z_um = p.z_um;
    m->rx_e4deg = p.rx_e4deg;
    m->ry_e4deg = p.ry_e4deg;
    m->rz_e4deg = p.rz_e4deg;
    m->running = (int8_t)running;
    return MDQ_OK;
}
