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

#include <lcm/eventlog.h>

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
    int64_t t;
    long seq;
    const char *channel;
    void *data;
    int len;
} event;

static event *ev;
static long nev, cap;

static int add_event(int64_t t, const char *channel, void *data, int len)
{
    if (nev == cap) {
        cap = cap ? 2 * cap : 4096;
        event *e = realloc(ev, (size_t)cap * sizeof *ev);
        if (!e) return -1;
        ev = e;
    }
    ev[nev] = (event){t, nev, channel, data, len};
    nev++;
    return 0;
}

static int cmp_event(const void *x, const void *y)
{
    const event *a = x, *b = y;
    if (a->t != b->t) return a->t < b->t ? -1 : 1;
    return (a->seq > b->seq) - (a->seq < b->seq);
}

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
            if (add_event((int64_t)t, "FS100_POSE", buf, len) != 0) return -1;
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
            if (add_event((int64_t)t + 30000, "MDQ_TARGET_POSE", buf, len) != 0) return -1;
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
    qsort(ev, (size_t)nev, sizeof *ev, cmp_event);
    lcm_eventlog_t *log = lcm_eventlog_create(argv[5], "w");
    if (!log) {
        fprintf(stderr, "make_pose_log: %s: cannot write\n", argv[5]);
        return 1;
    }
    for (long i = 0; i < nev; i++) {
        lcm_eventlog_event_t w;
        memset(&w, 0, sizeof w);
        w.timestamp = ev[i].t;
        w.channellen = (int32_t)strlen(ev[i].channel);
        w.channel = (char *)ev[i].channel;
        w.datalen = ev[i].len;
        w.data = ev[i].data;
        if (lcm_eventlog_write_event(log, &w) != 0) return 1;
        free(ev[i].data);
    }
    lcm_eventlog_destroy(log);
    free(ev);
    fprintf(stderr, "make_pose_log: %ld robot poses, %ld camera poses -> %s\n", nr, nc, argv[5]);
    return 0;
}
