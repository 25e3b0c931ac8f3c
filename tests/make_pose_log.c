/* make_pose_log - an LCM log of two recorded pose streams, for mdqd replay tests.
 *
 *   make_pose_log ROBOT.csv CAMERA.csv CAMERA_NAME GROUP OUT.lcmlog
 *
 * ROBOT.csv: stamp_us,robot_x,robot_y,robot_z,robot_qw,robot_qx,robot_qy,robot_qz (T_robot_ee,
 * mm) -> fs100_pose_t on FS100_POSE (frame 16, tool 0, running -1; event time = stamp).
 * CAMERA.csv: stamp_us,cam_x,...,cam_qz (T_cam_target, mm) -> target_pose_t on
 * MDQ_TARGET_POSE (reprojection -1; event time = stamp + 30 ms of transport). Columns in
 * that order; the header line is skipped. Output in event-time order.
 */
#include "mdq.h"
#include "fs100_msg.h"
#include "mdq_fs100_pose_t.h"
#include "mdq_target_pose_t.h"

#include "eventlog.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static mdq_evlist events;   /* both streams, written in event-time order */

/* calls row(t, q, p) per data line; returns the row count or -1 */
static long read_csv(const char *path, int robot, const char *cam, int group)
{
    FILE *f = fopen(path, "r");
    if (!f) return -1;
    char line[512];
    long n = 0;
    while (fgets(line, sizeof line, f)) {
        long long t;
        double p[3], q[4];
        if (sscanf(line, "%lld,%lf,%lf,%lf,%lf,%lf,%lf,%lf", &t, &p[0], &p[1], &p[2], &q[0], &q[1],
                   &q[2], &q[3]) != 8)
            continue;
        void *buf = NULL;
        int len = -1;
        if (robot) {
            double dq[8];
            mdq_fs100_pose_t m;
            if (mdq_q_normalize(q, q) != MDQ_OK || mdq_dq_from_qt(q, p, dq) != MDQ_OK ||
                mdq_fs100_msg_from_dq(dq, (int64_t)t, group, 16, -1, &m) != MDQ_OK)
                continue;
            len = mdq_fs100_pose_t_encoded_size(&m);
            buf = malloc((size_t)len);
            if (!buf || mdq_fs100_pose_t_encode(buf, 0, len, &m) < 0) return -1;
            if (mdq_evlist_add(&events, (int64_t)t, "FS100_POSE", buf, len) != 0) return -1;
        } else {
            mdq_target_pose_t m;
            memset(&m, 0, sizeof m);
            m.utime = (int64_t)t;
            m.camera = (char *)cam;
            memcpy(m.position_mm, p, sizeof p);
            memcpy(m.orientation, q, sizeof q);
            m.reprojection_px = -1;
            len = mdq_target_pose_t_encoded_size(&m);
            buf = malloc((size_t)len);
            if (!buf || mdq_target_pose_t_encode(buf, 0, len, &m) < 0) return -1;
            if (mdq_evlist_add(&events, (int64_t)t + 30000, "MDQ_TARGET_POSE", buf, len) != 0) return -1;
        }
        n++;
    }
    fclose(f);
    return n;
}

int main(int argc, char **argv)
{
    if (argc != 6) {
        fprintf(stderr, "usage: make_pose_log ROBOT.csv CAMERA.csv CAMERA_NAME GROUP OUT.lcmlog\n");
        return 2;
    }
    long nr = read_csv(argv[1], 1, NULL, atoi(argv[4]));
    long nc = read_csv(argv[2], 0, argv[3], 0);
    if (nr < 1 || nc < 1) {
        fprintf(stderr, "make_pose_log: cannot read %s or %s\n", argv[1], argv[2]);
        return 1;
    }
    int wr = mdq_evlist_write(&events, argv[5]);
    if (wr == -1) {
        fprintf(stderr, "make_pose_log: %s: cannot write\n", argv[5]);
        return 1;
    }
    if (wr != 0) return 1;
    fprintf(stderr, "make_pose_log: %ld robot poses, %ld camera poses -> %s\n", nr, nc, argv[5]);
    return 0;
}
