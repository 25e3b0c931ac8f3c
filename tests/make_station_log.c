/* make_station_log - the robot side of the mdqd end-to-end test (test_detect_mdqd.sh).
 *
 * The stations and the truth come from test_detect_gen (robot.csv: one image and one
 * T_robot_ee per station). This program only puts them on a time line:
 *   station i: the robot is still at T_robot_ee_i over [S_i, S_i + STILL_US], and the
 *   camera takes K images at S_i + FIRST_US + k * IMAGE_DT_US (k < K), inside the still
 *   span; between stations it moves (linear in translation, normalized lerp in rotation,
 *   smooth-step in time) to the next one.
 *
 *   make_station_log stage ROBOT.CSV K OUTDIR
 *       copy each station's image K times into OUTDIR as <stamp_us>.png (mdq-detect takes
 *       the image time from an integer file name)
 *   make_station_log merge ROBOT.CSV K DETECTIONS.lcmlog GROUP OUT.lcmlog [targets]
 *       write OUT.lcmlog in time order: fs100_pose_t for GROUP at 100 Hz on FS100_POSE
 *       (frame 16, running = -1: no controller status, like a simulator) and the
 *       MDQ_TAG_DETECTIONS events of DETECTIONS.lcmlog (event time = image utime + 20 ms
 *       of transport); other channels of DETECTIONS.lcmlog (MDQ_TARGET_POSE) are left out
 *       so every image reaches mdqd once. Fails unless every staged image has exactly one
 *       detections message. With "targets": the MDQ_TARGET_POSE and MDQ_TARGET_POSE_COV
 *       events instead (mdq-detect's order: the pose, then its covariance), one pose per
 *       staged image.
 */
#include "mdq.h"
#include "mdq_fs100_pose_t.h"
#include "fs100_msg.h"
#include "mdq_tag_detections_t.h"

#include <lcm/eventlog.h>

#include "eventlog.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define T0_US 1700000000000000LL /* fixed epoch: the log is reproducible */
#define LEAD_US 1000000LL        /* robot poses before the first station */
#define PERIOD_US 2500000LL      /* station to station */
#define STILL_US 1200000LL       /* still at each station (>= 1 s, spans the images) */
#define FIRST_US 300000LL        /* first image after the robot stopped */
#define IMAGE_DT_US 100000LL     /* between the images of a station */
#define ROBOT_DT_US 10000LL      /* 100 Hz */
#define TAIL_US 600000LL         /* robot poses after the last station (> reorder window) */
#define LATENCY_US 20000LL       /* image time -> detections message arrival */
#define MAX_STATIONS 256
#define MAX_K 20

typedef struct {
    char image[1024];
    double q[4], t[3]; /* T_robot_ee, mm */
} station;

static station st[MAX_STATIONS];
static int nst;

static int64_t station_start(int i) { return T0_US + LEAD_US + (int64_t)i * PERIOD_US; }
static int64_t image_stamp(int i, int k) { return station_start(i) + FIRST_US + k * IMAGE_DT_US; }

static int read_robot_csv(const char *path)
{
    FILE *f = fopen(path, "r");
    if (!f) {
        fprintf(stderr, "make_station_log: %s: cannot read\n", path);
        return -1;
    }
    char line[4096];
    if (!fgets(line, sizeof line, f)) { /* header */
        fclose(f);
        return -1;
    }
    while (fgets(line, sizeof line, f)) {
        if (nst == MAX_STATIONS) break;
        char *c = strchr(line, ',');
        if (!c || (size_t)(c - line) >= sizeof st[nst].image) continue;
        station *s = &st[nst];
        memcpy(s->image, line, (size_t)(c - line));
        s->image[c - line] = 0;
        long long stamp;
        if (sscanf(c + 1, "%lld,%lf,%lf,%lf,%lf,%lf,%lf,%lf", &stamp, &s->t[0], &s->t[1], &s->t[2],
                   &s->q[0], &s->q[1], &s->q[2], &s->q[3]) != 8) {
            fprintf(stderr, "make_station_log: %s: bad row: %s", path, line);
            fclose(f);
            return -1;
        }
        nst++;
    }
    fclose(f);
    if (nst < 2) {
        fprintf(stderr, "make_station_log: %s: fewer than 2 stations\n", path);
        return -1;
    }
    return 0;
}

static int copy_file(const char *from, const char *to)
{
    FILE *a = fopen(from, "rb"), *b = a ? fopen(to, "wb") : NULL;
    int rc = (a && b) ? 0 : -1;
    char buf[65536];
    size_t n;
    while (!rc && (n = fread(buf, 1, sizeof buf, a)) > 0)
        if (fwrite(buf, 1, n, b) != n) rc = -1;
    if (a && ferror(a)) rc = -1;
    if (a) fclose(a);
    if (b && fclose(b) != 0) rc = -1;
    return rc;
}

/* T_robot_ee at time t (us). */
static void robot_at(int64_t t, double dq[8])
{
    int i = 0;
    while (i + 1 < nst && t >= station_start(i + 1)) i++;
    double s = 0;
    int64_t move0 = station_start(i) + STILL_US;
    if (i + 1 < nst && t > move0) {
        double u = (double)(t - move0) / (double)(PERIOD_US - STILL_US);
        s = u * u * (3 - 2 * u);
    }
    const station *a = &st[i], *b = &st[i + 1 < nst ? i + 1 : i];
    double sg = a->q[0] * b->q[0] + a->q[1] * b->q[1] + a->q[2] * b->q[2] + a->q[3] * b->q[3] < 0
                    ? -1.0
                    : 1.0;
    double q[4], qn[4], tr[3];
    for (int k = 0; k < 4; k++) q[k] = (1 - s) * a->q[k] + s * sg * b->q[k];
    for (int k = 0; k < 3; k++) tr[k] = (1 - s) * a->t[k] + s * b->t[k];
    mdq_q_normalize(q, qn);
    mdq_dq_from_qt(qn, tr, dq);
}

static mdq_evlist events;   /* robot poses and detections, written in time order */

static int merge(int K, const char *det_path, int group, const char *out, int targets)
{
    const char *want = targets ? "MDQ_TARGET_POSE" : "MDQ_TAG_DETECTIONS";
    /* the robot */
    int64_t t_end = station_start(nst - 1) + STILL_US + TAIL_US;
    for (int64_t t = T0_US; t <= t_end; t += ROBOT_DT_US) {
        double dq[8];
        robot_at(t, dq);
        mdq_fs100_pose_t m;
        if (mdq_fs100_msg_from_dq(dq, t, group, 16, -1, &m) != MDQ_OK) {
            fprintf(stderr, "make_station_log: robot pose out of FS100 range\n");
            return 1;
        }
        int n = mdq_fs100_pose_t_encoded_size(&m);
        void *buf = malloc((size_t)n);
        if (!buf || mdq_fs100_pose_t_encode(buf, 0, n, &m) < 0 ||
            mdq_evlist_add(&events, t, "FS100_POSE", buf, n) != 0)
            return 1;
    }
    /* the camera: mdq-detect's messages, re-timed to their image time */
    static int seen[MAX_STATIONS][MAX_K];
    lcm_eventlog_t *in = lcm_eventlog_create(det_path, "r");
    if (!in) {
        fprintf(stderr, "make_station_log: %s: cannot read\n", det_path);
        return 1;
    }
    lcm_eventlog_event_t *e;
    int ndet = 0;
    while ((e = lcm_eventlog_read_next_event(in)) != NULL) {
        int is_cov = targets && strcmp(e->channel, "MDQ_TARGET_POSE_COV") == 0;
        if (strcmp(e->channel, want) != 0 && !is_cov) {
            lcm_eventlog_free_event(e);
            continue;
        }
        int64_t u;
        if (targets) { /* both types start with the fingerprint, then int64 utime */
            if (e->datalen < 16) {
                fprintf(stderr, "make_station_log: %s: short target message\n", det_path);
                return 1;
            }
            const unsigned char *p = e->data;
            uint64_t v = 0;
            for (int i = 8; i < 16; i++) v = (v << 8) | p[i];
            u = (int64_t)v;
        } else {
            mdq_tag_detections_t m;
            if (mdq_tag_detections_t_decode(e->data, 0, (int)e->datalen, &m) < 0) {
                fprintf(stderr, "make_station_log: %s: undecodable detections\n", det_path);
                return 1;
            }
            u = m.utime;
            mdq_tag_detections_t_decode_cleanup(&m);
        }
        int found = 0;
        for (int i = 0; i < nst && !found; i++)
            for (int k = 0; k < K && !found; k++)
                if (image_stamp(i, k) == u) {
                    if (!is_cov) seen[i][k]++;
                    found = 1;
                }
        if (!found) {
            fprintf(stderr, "make_station_log: detections at %lld: no such image\n", (long long)u);
            return 1;
        }
        void *buf = malloc((size_t)e->datalen);
        if (!buf) return 1;
        memcpy(buf, e->data, (size_t)e->datalen);
        if (mdq_evlist_add(&events, u + LATENCY_US, is_cov ? "MDQ_TARGET_POSE_COV" : want, buf,
                           (int)e->datalen) != 0)
            return 1;
        ndet += !is_cov;
        lcm_eventlog_free_event(e);
    }
    lcm_eventlog_destroy(in);
    for (int i = 0; i < nst; i++)
        for (int k = 0; k < K; k++)
            if (seen[i][k] != 1) {
                fprintf(stderr, "make_station_log: station %d image %d: %d detections messages\n",
                        i, k, seen[i][k]);
                return 1;
            }
    size_t nev = events.n;
    int wr = mdq_evlist_write(&events, out);
    if (wr != 0) {
        fprintf(stderr, "make_station_log: %s: %s\n", out, wr == -1 ? "cannot write" : "write failed");
        return 1;
    }
    fprintf(stderr, "make_station_log: %d stations, %d detections messages, %zu events, %.1f s -> %s\n",
            nst, ndet, nev, (double)(t_end - T0_US) / 1e6, out);
    return 0;
}

int main(int argc, char **argv)
{
    int stage = argc == 5 && !strcmp(argv[1], "stage");
    int mrg = (argc == 7 || (argc == 8 && !strcmp(argv[7], "targets"))) &&
              !strcmp(argv[1], "merge");
    if (!stage && !mrg) {
        fprintf(stderr, "usage: make_station_log stage ROBOT.CSV K OUTDIR\n"
                        "       make_station_log merge ROBOT.CSV K DETECTIONS.lcmlog GROUP OUT.lcmlog"
                        " [targets]\n");
        return 2;
    }
    int K = atoi(argv[3]);
    if (K < 1 || K > MAX_K || (K - 1) * IMAGE_DT_US + FIRST_US >= STILL_US) {
        fprintf(stderr, "make_station_log: K must be 1..%d and fit the still span\n", MAX_K);
        return 2;
    }
    if (read_robot_csv(argv[2]) != 0) return 1;
    if (stage) {
        for (int i = 0; i < nst; i++)
            for (int k = 0; k < K; k++) {
                char to[2048];
                snprintf(to, sizeof to, "%s/%lld.png", argv[4], (long long)image_stamp(i, k));
                if (copy_file(st[i].image, to) != 0) {
                    fprintf(stderr, "make_station_log: %s -> %s: copy failed\n", st[i].image, to);
                    return 1;
                }
            }
        return 0;
    }
    int group = atoi(argv[5]);
    if (group < 1 || group > 2) {
        fprintf(stderr, "make_station_log: GROUP must be 1 or 2\n");
        return 2;
    }
    return merge(K, argv[4], group, argv[6], argc == 8);
}
