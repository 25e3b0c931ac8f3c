/* test_mdqd.c - mdqd's core on memq:// (in-process LCM): validation, pairing, calibration,
 * journal replay, clock offset. */
#define _POSIX_C_SOURCE 200809L
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <mdq_calibration_t.h>
#include <mdq_fs100_pose_t.h>
#include "fs100_msg.h"
#include <mdq_status_t.h>
#include <mdq_tag_detections_t.h>
#include <mdq_target_pose_t.h>

#include "daemon.h"
#include "send_target.h"

#define PI 3.14159265358979323846
static const int64_t T0 = 1700000000000000LL;

typedef struct {
    lcm_t *lcm;
    mdqd *d;
    int ncalib_msgs, nstatus;
    mdq_calibration_t last;   /* strings not valid after the handler: see last_status */
    char last_camera[64], last_status[64];
    mdq_calibration_t_subscription_t *sub_calib; /* unsubscribed in destroy (valgrind) */
    mdq_status_t_subscription_t *sub_status;
    int64_t status_tool;      /* count of reason "tool" in the last MDQ_STATUS */
} fixture;

static void on_calib(const lcm_recv_buf_t *rb, const char *ch, const mdq_calibration_t *m, void *u)
{
    (void)rb;
    (void)ch;
    fixture *f = u;
    if (strchr(m->camera, '>')) return; /* derived relations */
    f->ncalib_msgs++;
    f->last = *m;
    snprintf(f->last_camera, sizeof f->last_camera, "%s", m->camera);
    snprintf(f->last_status, sizeof f->last_status, "%s", m->status);
}

static void on_status(const lcm_recv_buf_t *rb, const char *ch, const mdq_status_t *m, void *u)
{
    (void)rb;
    (void)ch;
    fixture *f = u;
    f->nstatus++;
    f->status_tool = -1; /* the reason "tool" as MDQ_STATUS reports it (-1: not listed) */
    for (int i = 0; i < m->nreasons; i++)
        if (!strcmp(m->reasons[i], "tool")) f->status_tool = m->reason_counts[i];
}

static fixture *make_from(const mdqd_config *c)
{
    fixture *f = calloc(1, sizeof *f);
    f->lcm = lcm_create("memq://");
    assert_non_null(f->lcm);
    f->d = calloc(1, sizeof *f->d);
    char err[256];
    assert_int_equal(mdqd_init(f->d, c, f->lcm, err, sizeof err), 0);
    f->d->core.quiet = 1;
    assert_int_equal(mdqd_subscribe(f->d, f->lcm), 0);
    f->sub_calib = mdq_calibration_t_subscribe(f->lcm, "MDQ_CALIBRATION", on_calib, f);
    f->sub_status = mdq_status_t_subscribe(f->lcm, "MDQ_STATUS", on_status, f);
    return f;
}

static fixture *make(const char *cameras[], int n, int pairing)
{
    mdqd_config c;
    mdqd_config_default(&c);
    c.pairing = pairing;
    char err[256];
    for (int i = 0; i < n; i++) assert_int_equal(mdqd_config_add_camera(&c, cameras[i], err, sizeof err), 0);
    return make_from(&c);
}

static void destroy(fixture *f)
{
    mdqd_fini(f->d);
    mdq_calibration_t_unsubscribe(f->lcm, f->sub_calib);
    mdq_status_t_unsubscribe(f->lcm, f->sub_status);
    lcm_destroy(f->lcm);
    free(f->d);
    free(f);
}

static void pump(fixture *f)
{
    while (lcm_handle_timeout(f->lcm, 0) > 0) {
    }
}

static void send_pose(fixture *f, int64_t t, int group, const double ee[8], int frame)
{
    mdq_fs100_pose_t m;
    assert_int_equal(mdq_fs100_msg_from_dq(ee, t, group, frame, -1, &m), MDQ_OK);
    mdq_fs100_pose_t_publish(f->lcm, "FS100_POSE", &m);
}

/* A pose with the controller's running bit and tool number (send_pose: -1 and tool 0). */
static void send_pose_rt(fixture *f, int64_t t, int group, const double ee[8], int running,
                         int tool)
{
    mdq_fs100_pose_t m;
    assert_int_equal(mdq_fs100_msg_from_dq(ee, t, group, 16, running, &m), MDQ_OK);
    m.tool = tool;
    mdq_fs100_pose_t_publish(f->lcm, "FS100_POSE", &m);
}

static double urand(unsigned *s)
{
    *s = *s * 1103515245u + 12345u;
    return ((*s >> 8) & 0xFFFFFF) / 16777216.0;
}

static void random_pose(unsigned *s, double rot, double trans, double x[8])
{
    double ax[3] = {urand(s) - 0.5, urand(s) - 0.5, urand(s) - 0.5}, q[4];
    double t[3] = {(urand(s) - 0.5) * trans, (urand(s) - 0.5) * trans, (urand(s) - 0.5) * trans};
    mdq_q_from_axis_angle(ax, (urand(s) - 0.5) * 2 * rot, q);
    mdq_dq_from_qt(q, t, x);
}

/* Eye-to-hand scene: stations held 0.6 s, 100 Hz robot, 30 Hz target poses. */
static void run_scene(fixture *f, const double X[8], const double Y[8], int stations,
                      int64_t cam_offset, unsigned seed)
{
    unsigned s = seed;
    double Yinv[8];
    mdq_dq_conj(Y, Yinv);
    int64_t t = T0;
    for (int k = 0; k < stations; k++) {
        double ee[8], base[8] = {1, 0, 0, 0, 0, 0, 0, 0}, off[8], Xinv[8], tmp[8], Tct[8];
        random_pose(&s, 1.0, 300, off);
        double tr[3] = {600, 0, 400};
        mdq_dq_from_qt(base, tr, base);
        mdq_dq_mul(base, off, ee);
        /* T_cam_target = X^-1 ee Y */
        mdq_dq_conj(X, Xinv);
        mdq_dq_mul(Xinv, ee, tmp);
        mdq_dq_mul(tmp, Y, Tct);
        int64_t end = t + 600000;
        int64_t tc = t + 1000;
        for (int64_t tt = t; tt < end; tt += 10000) {
            send_pose(f, tt, 1, ee, 16);
            while (tc <= tt) {
                send_target_pose(f->lcm, tc - cam_offset, "ca_1", Tct);
                tc += 33333;
            }
            pump(f);
        }
        t = end;
    }
    mdqd_flush(f->d);
    pump(f);
}

static void scene_xy(double X[8], double Y[8])
{
    double ax[3] = {0.2, -0.5, 0.8}, ay[3] = {1, 0.3, 0}, q[4];
    double tx[3] = {1200, -300, 500}, ty[3] = {10, -20, 80};
    mdq_q_from_axis_angle(ax, 2.0, q);
    mdq_dq_from_qt(q, tx, X);
    mdq_q_from_axis_angle(ay, 0.4, q);
    mdq_dq_from_qt(q, ty, Y);
    mdq_dq_canonical(X, X);
}

static double trans_err(const double a[8], const double b[8])
{
    double ta[3], tb[3];
    mdq_dq_translation(a, ta);
    mdq_dq_translation(b, tb);
    return sqrt((ta[0] - tb[0]) * (ta[0] - tb[0]) + (ta[1] - tb[1]) * (ta[1] - tb[1]) +
                (ta[2] - tb[2]) * (ta[2] - tb[2]));
}

static void test_settle_calibrates(void **state)
{
    (void)state;
    const char *cams[] = {"ca_1:1:eye-to-hand"};
    fixture *f = make(cams, 1, MDQD_PAIR_SETTLE);
    double X[8], Y[8];
    scene_xy(X, Y);
    run_scene(f, X, Y, 10, 0, 7);
    assert_int_equal(f->d->cal.calib[0].samples, 10); /* one per station */
    assert_int_equal(f->ncalib_msgs, 10);         /* published after every accepted sample */
    assert_string_equal(f->last_status, "ok");
    assert_true(trans_err(f->last.dq, X) < 0.05);
    /* the refined estimate's error bars are published with it */
    assert_true(f->last.sigma_rotation_rad > 0 && f->last.sigma_rotation_rad < 0.01);
    assert_true(f->last.sigma_translation_mm > 0 && f->last.sigma_translation_mm < 1.0);
    mdqd_publish_status(f->d, mdqd_wall_us());
    pump(f);
    assert_true(f->nstatus >= 1);
    destroy(f);
}

/* One image sent twice (as a vision system may send tag_detections_t and target_pose_t
   of the same image) is one observation: the copy is counted as a duplicate. */
static void test_same_image_twice(void **state)
{
    (void)state;
    const char *cams[] = {"ca_1:1:eye-to-hand"};
    fixture *f = make(cams, 1, MDQD_PAIR_SETTLE);
    double X[8], Y[8], Xinv[8], tmp[8], Tct[8], ee[8] = {1, 0, 0, 0, 0, 0, 0, 0};
    double tr[3] = {600, 0, 400};
    scene_xy(X, Y);
    mdq_dq_from_qt(ee, tr, ee);
    mdq_dq_conj(X, Xinv);
    mdq_dq_mul(Xinv, ee, tmp);
    mdq_dq_mul(tmp, Y, Tct);
    int sent = 0;
    for (int64_t tt = T0; tt < T0 + 600000; tt += 10000) {
        send_pose(f, tt, 1, ee, 16);
        if (tt > T0 + 250000 && (tt - T0) % 40000 == 0) {
            send_target_pose(f->lcm, tt - 5000, "ca_1", Tct);
            send_target_pose(f->lcm, tt - 5000, "ca_1", Tct);
            sent++;
        }
        pump(f);
    }
    mdqd_flush(f->d);
    pump(f);
    assert_true(sent >= 5);
    assert_int_equal(f->d->core.reasons[MDQD_R_DUPLICATE], sent);
    destroy(f);
}

static void test_interpolate_with_offset(void **state)
{
    (void)state;
    const char *cams[] = {"ca_1:1:eye-to-hand"};
    fixture *f = make(cams, 1, MDQD_PAIR_INTERPOLATE);
    f->d->core.clock_offset_us = 40000; /* known offset: camera stamps 40 ms early */
    double X[8], Y[8];
    scene_xy(X, Y);
    run_scene(f, X, Y, 6, 40000, 9);
    assert_true(f->d->cal.calib[0].samples > 50);
    assert_string_equal(f->last_status, "ok");
    assert_true(trans_err(f->last.dq, X) < 0.05);
    destroy(f);
}

static void test_bad_messages_counted(void **state)
{
    (void)state;
    const char *cams[] = {"ca_1:1:eye-to-hand"};
    fixture *f = make(cams, 1, MDQD_PAIR_SETTLE);
    double ee[8] = {1, 0, 0, 0, 0, 0, 0, 0};
    /* wrong fingerprint / garbage / truncated */
    unsigned char junk[63];
    memset(junk, 0xAB, sizeof junk);
    lcm_publish(f->lcm, "FS100_POSE", junk, sizeof junk);
    lcm_publish(f->lcm, "MDQ_TAG_DETECTIONS", junk, 5);
    lcm_publish(f->lcm, "MDQ_TARGET_POSE", junk, 0);
    /* valid pose truncated by one byte */
    mdq_fs100_pose_t m;
    memset(&m, 0, sizeof m);
    m.utime = T0;
    m.group = 1;
    m.frame = 16;
    unsigned char buf[256];
    int n = mdq_fs100_pose_t_encode(buf, 0, sizeof buf, &m);
    assert_true(n > 0);
    lcm_publish(f->lcm, "FS100_POSE", buf, n - 1);
    pump(f);
    assert_int_equal(f->d->core.decode_errors, 4);
    /* absurd count: a detections message claiming 2^30 detections */
    mdq_tag_detections_t td;
    memset(&td, 0, sizeof td);
    td.utime = T0;
    td.camera = "ca_1";
    td.family = "tag36h11";
    n = mdq_tag_detections_t_encode(buf, 0, sizeof buf, &td);
    assert_true(n > 4);
    buf[n - 4] = 0x40; /* ndetections is the last field */
    lcm_publish(f->lcm, "MDQ_TAG_DETECTIONS", buf, n);
    /* a string without its NUL */
    n = mdq_tag_detections_t_encode(buf, 0, sizeof buf, &td);
    buf[8 + 8 + 4 + 4] = 'x'; /* camera "ca_1\0" -> "ca_1x" */
    lcm_publish(f->lcm, "MDQ_TAG_DETECTIONS", buf, n);
    pump(f);
    assert_int_equal(f->d->core.decode_errors, 6);
    /* semantic rejections */
    send_pose(f, T0, 3, ee, 16); /* unknown group */
    send_pose(f, T0, 1, ee, 17); /* frame != 16 */
    double T[8] = {1, 0, 0, 0, 0, 0, 0, 0};
    send_target_pose(f->lcm, T0, "nobody", T);
    mdq_target_pose_t tp;
    memset(&tp, 0, sizeof tp);
    tp.utime = T0;
    tp.camera = "ca_1";
    tp.orientation[0] = NAN;
    mdq_target_pose_t_publish(f->lcm, "MDQ_TARGET_POSE", &tp);
    tp.orientation[0] = 0.5; /* not unit */
    mdq_target_pose_t_publish(f->lcm, "MDQ_TARGET_POSE", &tp);
    td.camera = "ca_1";
    mdq_tag_detections_t_publish(f->lcm, "MDQ_TAG_DETECTIONS", &td); /* no board for ca_1 */
    pump(f);
    assert_int_equal(f->d->core.reasons[MDQD_R_UNKNOWN_GROUP], 1);
    assert_int_equal(f->d->core.reasons[MDQD_R_FRAME], 1);
    assert_int_equal(f->d->core.reasons[MDQD_R_UNKNOWN_CAMERA], 1);
    assert_int_equal(f->d->core.reasons[MDQD_R_NONFINITE], 1);
    assert_int_equal(f->d->core.reasons[MDQD_R_NOT_UNIT], 1);
    assert_int_equal(f->d->core.reasons[MDQD_R_NO_BOARD], 1);
    assert_int_equal(f->d->core.received, 12);
    /* and it still calibrates afterwards */
    double X[8], Y[8];
    scene_xy(X, Y);
    run_scene(f, X, Y, 8, 0, 3);
    assert_string_equal(f->last_status, "ok");
    destroy(f);
}

static void test_wire_fuzz(void **state)
{
    (void)state;
    /* random bytes and every truncation of valid messages never crash and are refused */
    mdq_tag_detection_t det[3];
    memset(det, 0, sizeof det);
    mdq_tag_detections_t td = {T0, "ca_1", "tag36h11", 3, det};
    unsigned char buf[1024], tmp[1024];
    int n = mdq_tag_detections_t_encode(buf, 0, sizeof buf, &td);
    assert_int_equal(mdqd_wire_tag_detections(buf, n, MDQD_MAX_DETECTIONS), 0);
    for (int k = 0; k < n; k++) assert_int_equal(mdqd_wire_tag_detections(buf, k, 1024), -1);
    unsigned s = 1;
    for (int it = 0; it < 20000; it++) {
        memcpy(tmp, buf, (size_t)n);
        int flips = 1 + (int)(urand(&s) * 4);
        for (int j = 0; j < flips; j++) tmp[(int)(urand(&s) * n)] = (unsigned char)(urand(&s) * 256);
        if (mdqd_wire_tag_detections(tmp, n, MDQD_MAX_DETECTIONS) == 0) {
            mdq_tag_detections_t m;
            if (mdq_tag_detections_t_decode(tmp, 0, n, &m) >= 0) {
                assert_true(strlen(m.camera) < MDQD_STRING_MAX);
                mdq_tag_detections_t_decode_cleanup(&m);
            }
        }
    }
}

static void test_journal_replay(void **state)
{
    (void)state;
    char dir[] = "/tmp/mdqd_test_XXXXXX";
    assert_non_null(mkdtemp(dir));
    double X[8], Y[8];
    scene_xy(X, Y);
    const char *cams[] = {"ca_1:1:eye-to-hand"};
    char err[512];
    fixture *f = make(cams, 1, MDQD_PAIR_SETTLE);
    assert_int_equal(mdqd_resume(f->d, dir, err, sizeof err), 0);
    run_scene(f, X, Y, 7, 0, 11);
    double first[8];
    memcpy(first, f->d->cal.calib[0].res.dq, sizeof first);
    assert_int_equal(f->d->cal.calib[0].samples, 7);
    char path[600];
    snprintf(path, sizeof path, "%s/mdqd-journal.lcmlog", dir);
    struct stat st;
    assert_int_equal(stat(path, &st), 0);
    assert_int_equal(st.st_mode & 0777, 0600);
    destroy(f);
    /* a torn tail (crash mid-record) is cut, every complete record replayed */
    FILE *j = fopen(path, "ab");
    fwrite("\xED\xA1\xDA\x01garbage", 1, 11, j);
    fclose(j);
    f = make(cams, 1, MDQD_PAIR_SETTLE);
    assert_int_equal(mdqd_resume(f->d, dir, err, sizeof err), 0);
    assert_int_equal(f->d->core.journal_samples, 7);
    assert_memory_equal(f->d->cal.calib[0].res.dq, first, sizeof first);
    /* a restart with no new samples publishes the estimate of the replayed ones at once */
    pump(f);
    assert_int_equal(f->ncalib_msgs, 1);
    assert_string_equal(f->last_camera, "ca_1");
    assert_int_equal(f->last.samples, 7);
    assert_memory_equal(f->last.dq, first, sizeof first);
    /* the same stream again: every station is already journaled */
    run_scene(f, X, Y, 7, 0, 11);
    assert_int_equal(f->d->cal.calib[0].samples, 7);
    assert_int_equal(f->d->core.reasons[MDQD_R_DUPLICATE], 7);
    assert_memory_equal(f->d->cal.calib[0].res.dq, first, sizeof first);
    destroy(f);
    unlink(path);
    rmdir(dir);
}

/* Interpolate + --clock-offset auto before the offset locks: images are held (bounded,
   MDQD_HOLD), not dropped; a full hold without an offset drops its oldest as no_clock, and
   at flush without an offset the rest go as no_clock too: nothing accepted at the wrong
   time, memory fixed. */
static void test_hold_until_clock(void **state)
{
    (void)state;
    mdqd_config c;
    mdqd_config_default(&c);
    c.pairing = MDQD_PAIR_INTERPOLATE;
    c.clock_auto = 1;
    char err[256];
    assert_int_equal(mdqd_config_add_camera(&c, "ca_1:1:eye-to-hand", err, sizeof err), 0);
    fixture *f = make_from(&c);
    double T[8] = {1, 0, 0, 0, 0, 0, 0, 0};
    const int extra = 100, n = MDQD_HOLD + MDQD_QUEUE + extra;
    for (int i = 0; i < n; i++) {     /* no robot poses: the offset cannot be estimated */
        send_target_pose(f->lcm, T0 + 33333LL * i, "ca_1", T);
        pump(f);
        assert_true(f->d->pair.nhold <= MDQD_HOLD);
    }
    assert_int_equal(f->d->core.clock_valid, 0);
    assert_int_equal(f->d->pair.nhold, MDQD_HOLD);
    /* the rest wait in the reorder queue */
    assert_true(f->d->pair.nqueue > 0 && f->d->pair.nqueue < MDQD_QUEUE);
    assert_int_equal(f->d->core.reasons[MDQD_R_NO_CLOCK], n - MDQD_HOLD - f->d->pair.nqueue);
    assert_true(f->d->core.reasons[MDQD_R_NO_CLOCK] >= extra);
    assert_int_equal(f->d->cal.calib[0].samples, 0);
    mdqd_flush(f->d);
    assert_int_equal(f->d->pair.nhold, 0);
    assert_int_equal(f->d->core.reasons[MDQD_R_NO_CLOCK], n);
    assert_int_equal(f->d->core.accepted, 0);
    destroy(f);
}

static void test_clock_offset_synthetic(void **state)
{
    (void)state;
    /* two orientation streams with a varying angular speed, camera 37.5 ms early */
    enum { NR = 3000, NC = 1800 };
    static int64_t tr[NR], tc[NC];
    static double qr[NR][4], qc[NC][4];
    double ax[3] = {0.3, 1, 0.2};
    for (int i = 0; i < NR; i++) {
        tr[i] = T0 + i * 20000;
        double s = i * 0.02, ang = sin(s) + 0.5 * sin(2.7 * s) + 0.3 * s;
        mdq_q_from_axis_angle(ax, ang, qr[i]);
    }
    for (int i = 0; i < NC; i++) {
        tc[i] = T0 + i * 33333;
        double s = (tc[i] - T0 + 37500) * 1e-6, ang = sin(s) + 0.5 * sin(2.7 * s) + 0.3 * s;
        mdq_q_from_axis_angle(ax, ang, qc[i]);
    }
    int64_t off;
    double corr;
    static double scratch[MDQD_CLOCK_SCRATCH];
    assert_int_equal(mdqd_estimate_clock_offset(tr, (const double(*)[4])qr, NR, tc,
                                                (const double(*)[4])qc, NC, 500000, 5000,
                                                scratch, MDQD_CLOCK_SCRATCH, &off, &corr),
                     0);
    assert_true(llabs(off - 37500) < 3000);
    assert_true(corr > 0.9);
}

/* ---------------------------------------------------- FS100 semantics ---- */

/* One stretch of robot motion from ee_a to ee_b (the flange, T_robot_ee) over dur_us, as the
   controller reports it: running bit, tool number, and the TCP it reports (T_ee_tcp; NULL =
   the flange). send_poses = 0 leaves the robot silent (a reference run). The camera sees
   the board on the flange whatever the tool, at 30 Hz. */
typedef struct {
    double ee_a[8], ee_b[8];
    int64_t dur_us;
    int running, tool;
    const double *tcp;
    int send_poses;
} stretch;

static int64_t play(fixture *f, const double X[8], const double Y[8], const stretch *s, int n)
{
    double Xinv[8];
    mdq_dq_conj(X, Xinv);
    int64_t t = T0, tc = T0 + 1000, poses = 0;
    for (int k = 0; k < n; k++) {
        int64_t end = t + s[k].dur_us;
        for (int64_t tt = t; tt < end; tt += 10000) {
            double ee[8], rep[8], tmp[8], Tct[8];
            if (mdq_pair_interp(s[k].ee_a, s[k].ee_b, (double)(tt - t) / (double)s[k].dur_us,
                                ee) != MDQ_OK)
                memcpy(ee, s[k].ee_a, sizeof ee);
            if (s[k].tcp) mdq_dq_mul(ee, s[k].tcp, rep);
            else memcpy(rep, ee, sizeof rep);
            if (s[k].send_poses) {
                send_pose_rt(f, tt, 1, rep, s[k].running, s[k].tool);
                poses++;
            }
            while (tc <= tt) { /* T_cam_target = X^-1 ee Y (of the flange at tc ~ tt) */
                mdq_dq_mul(Xinv, ee, tmp);
                mdq_dq_mul(tmp, Y, Tct);
                send_target_pose(f->lcm, tc, "ca_1", Tct);
                tc += 33333;
            }
            pump(f);
        }
        t = end;
    }
    mdqd_flush(f->d);
    mdqd_publish_status(f->d, mdqd_wall_us());
    pump(f);
    return poses;
}

/* n stations held hold_us (random poses about (600, 0, 400) mm), joined by moves of move_us
   (0: jumps), all with one running bit and tool. Returns the stretches written. */
static int stations(stretch *s, int n, int64_t hold_us, int64_t move_us, int running,
                    int tool, unsigned seed)
{
    unsigned r = seed;
    double prev[8];
    int k = 0;
    for (int i = 0; i < n; i++) {
        double off[8], base[8] = {1, 0, 0, 0, 0, 0, 0, 0}, ee[8], tr[3] = {600, 0, 400};
        random_pose(&r, 1.0, 300, off);
        mdq_dq_from_qt(base, tr, base);
        mdq_dq_mul(base, off, ee);
        if (i > 0 && move_us > 0) {
            stretch mv = {{0}, {0}, move_us, running, tool, NULL, 1};
            memcpy(mv.ee_a, prev, sizeof prev);
            memcpy(mv.ee_b, ee, sizeof ee);
            s[k++] = mv;
        }
        stretch st = {{0}, {0}, hold_us, running, tool, NULL, 1};
        memcpy(st.ee_a, ee, sizeof ee);
        memcpy(st.ee_b, ee, sizeof ee);
        s[k++] = st;
        memcpy(prev, ee, sizeof ee);
    }
    return k;
}

/* Jogging in teach mode: no job runs (running 0) while the arm moves. Three stations
   joined by 2 s jogs of 50 mm and 5 degrees (25 mm/s, a medium jog speed), every pose with
   running 0: one sample per still station, none from an image taken during a jog. */
static void test_settle_jogging(void **state)
{
    (void)state;
    const char *cams[] = {"ca_1:1:eye-to-hand"};
    fixture *f = make(cams, 1, MDQD_PAIR_SETTLE);
    double X[8], Y[8], ee[3][8], q[4], ax[3] = {0, 0, 1};
    scene_xy(X, Y);
    for (int i = 0; i < 3; i++) {
        double t[3] = {600 + 50.0 * i, 0, 400};
        mdq_q_from_axis_angle(ax, (20.0 + 5.0 * i) * PI / 180.0, q);
        mdq_dq_from_qt(q, t, ee[i]);
    }
    stretch s[5];
    for (int k = 0; k < 5; k++) {
        stretch x = {{0}, {0}, k % 2 ? 2000000 : 600000, 0, 0, NULL, 1};
        memcpy(x.ee_a, ee[k / 2], sizeof x.ee_a);
        memcpy(x.ee_b, ee[(k + 1) / 2], sizeof x.ee_b);
        s[k] = x;
    }
    play(f, X, Y, s, 5);
    assert_int_equal(f->d->cal.calib[0].samples, 3);
    assert_true(f->d->core.reasons[MDQD_R_MOVING] >= 2 * 55); /* ~60 images per jog */
    destroy(f);
}

/* A job waiting on a TIMER: running 1 while the arm is still. Each still station gives its
   sample, and the calibration is right. */
static void test_settle_job_waiting(void **state)
{
    (void)state;
    const char *cams[] = {"ca_1:1:eye-to-hand"};
    fixture *f = make(cams, 1, MDQD_PAIR_SETTLE);
    double X[8], Y[8];
    scene_xy(X, Y);
    stretch s[32];
    int n = stations(s, 8, 600000, 400000, 1, 0, 23); /* running 1 throughout */
    play(f, X, Y, s, n);
    assert_int_equal(f->d->cal.calib[0].samples, 8);
    assert_string_equal(f->last_status, "ok");
    assert_true(trans_err(f->last.dq, X) < 0.05);
    destroy(f);
}

/* T_ee_tcp of a tool: 150 mm along the flange's z, tilted 30 degrees about x. */
static void tool_tcp(double tcp[8])
{
    double ax[3] = {1, 0, 0}, q[4], t[3] = {0, 0, 150};
    mdq_q_from_axis_angle(ax, 30.0 * PI / 180.0, q);
    mdq_dq_from_qt(q, t, tcp);
}

static fixture *make_from_yaml(const char *yaml, char *dir, size_t dirlen)
{
    snprintf(dir, dirlen, "/tmp/mdqd_tool_XXXXXX");
    assert_non_null(mkdtemp(dir));
    char path[128], err[512];
    snprintf(path, sizeof path, "%s/mdqd.yaml", dir);
    FILE *y = fopen(path, "w");
    assert_non_null(y);
    fputs(yaml, y);
    fclose(y);
    mdqd_config c;
    mdqd_config_default(&c);
    assert_int_equal(mdqd_config_load(path, &c, err, sizeof err), 0);
    unlink(path);
    rmdir(dir);
    return make_from(&c);
}

/* Config `tool: 2` for group 1: poses carrying tool 0 are another TCP, rejected and counted
   as "tool" (also in MDQ_STATUS); then poses with tool 2 calibrate. */
static void test_tool_mismatch(void **state)
{
    (void)state;
    char dir[64];
    fixture *f = make_from_yaml("%YAML:1.0\n---\n"
                                "groups:\n  - group: 1\n    tool: 2\n"
                                "cameras:\n  - name: ca_1\n    group: 1\n"
                                "    setup: eye-to-hand\n",
                                dir, sizeof dir);
    double X[8], Y[8];
    scene_xy(X, Y);
    stretch s[16];
    int n = stations(s, 11, 600000, 0, 0, 2, 33); /* tool 2: the configured one ... */
    for (int k = 0; k < 3; k++) s[k].tool = 0;     /* ... but tool 0 for the first three */
    play(f, X, Y, s, n);
    assert_int_equal(f->status_tool, 3 * 60);
    assert_int_equal(f->d->cal.calib[0].samples, 8);
    assert_string_equal(f->last_status, "ok");
    assert_true(trans_err(f->last.dq, X) < 0.05);
    /* --result says which TCP X is relative to */
    FILE *r = tmpfile();
    assert_non_null(r);
    assert_int_equal(mdqd_write_result(f->d, r), 0);
    char json[8192];
    rewind(r);
    json[fread(json, 1, sizeof json - 1, r)] = 0;
    fclose(r);
    assert_non_null(strstr(json, "\"group\": 1,\n    \"tool\": 2,"));
    destroy(f);
}

/* A tool change mid-session (default tool 0): for three stations the controller reports the
   TCP of tool 1, then tool 0 again. Those poses are rejected as "tool", and the calibration
   is bit for bit what it is when the robot said nothing during those stations. */
static void test_tool_change_mid_session(void **state)
{
    (void)state;
    const char *cams[] = {"ca_1:1:eye-to-hand"};
    double X[8], Y[8], tcp[8];
    scene_xy(X, Y);
    tool_tcp(tcp);
    stretch s[16];
    int n = stations(s, 12, 600000, 0, 0, 0, 41);
    assert_int_equal(n, 12);
    for (int k = 5; k < 8; k++) { /* stations 5, 6, 7: tool 1's TCP */
        s[k].tool = 1;
        s[k].tcp = tcp;
    }
    fixture *f = make(cams, 1, MDQD_PAIR_SETTLE);
    play(f, X, Y, s, n);
    assert_int_equal(f->status_tool, 3 * 60);
    assert_int_equal(f->d->cal.calib[0].samples, 9);
    assert_string_equal(f->last_status, "ok");
    assert_true(trans_err(f->last.dq, X) < 0.05);
    double got[8];
    memcpy(got, f->d->cal.calib[0].res.dq, sizeof got);
    destroy(f);
    /* the reference: the same images, the robot silent during stations 5..7 */
    for (int k = 5; k < 8; k++) s[k].send_poses = 0;
    f = make(cams, 1, MDQD_PAIR_SETTLE);
    play(f, X, Y, s, n);
    assert_int_equal(f->d->cal.calib[0].samples, 9);
    assert_memory_equal(f->d->cal.calib[0].res.dq, got, sizeof got);
    destroy(f);
}

static void test_config_errors(void **state)
{
    (void)state;
    mdqd_config c;
    mdqd_config_default(&c);
    char err[256];
    assert_int_equal(mdqd_config_add_camera(&c, "ca_1:9:eye-to-hand", err, sizeof err), -1);
    assert_int_equal(mdqd_config_add_camera(&c, "ca_1:1:sideways", err, sizeof err), -1);
    assert_int_equal(mdqd_config_add_camera(&c, "bad name:1:eye-to-hand", err, sizeof err), -1);
    assert_int_equal(mdqd_config_add_camera(&c, "ca_1", err, sizeof err), -1);
    assert_int_equal(mdqd_config_load("/nonexistent.yaml", &c, err, sizeof err), -1);
    assert_null(strchr(err, '\n'));
    /* --tool GROUP:N (the config's groups: entries) */
    assert_int_equal(c.tool[1], 0); /* default: tool 0 */
    assert_int_equal(mdqd_config_set_tool(&c, "1:3", err, sizeof err), 0);
    assert_int_equal(c.tool[1], 3);
    const char *bad[] = {"1", "1:", ":3", "0:1", "9:1", "1:-1", "1:256", "1:2.5", "1:x", "a:1"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        assert_int_equal(mdqd_config_set_tool(&c, bad[i], err, sizeof err), -1);
        assert_non_null(strstr(err, "--tool"));
    }
    assert_int_equal(c.tool[1], 3);
    const char *yaml[] = {"groups: 3\n", "groups:\n  - tool: 1\n", "groups:\n  - group: 1\n",
                          "groups:\n  - group: 1\n    tool: 300\n",
                          "groups:\n  - group: 1\n    tool: one\n",
                          "groups:\n  - group: 1\n    tool: 1\n  - group: 1\n    tool: 2\n"};
    char dir[] = "/tmp/mdqd_cfg_XXXXXX", path[64];
    assert_non_null(mkdtemp(dir));
    snprintf(path, sizeof path, "%s/c.yaml", dir);
    for (size_t i = 0; i < sizeof yaml / sizeof yaml[0]; i++) {
        FILE *y = fopen(path, "w");
        assert_non_null(y);
        fprintf(y, "%%YAML:1.0\n---\n%s", yaml[i]);
        fclose(y);
        mdqd_config_default(&c);
        assert_int_equal(mdqd_config_load(path, &c, err, sizeof err), -1);
        assert_non_null(strstr(err, "group"));
        assert_null(strchr(err, '\n'));
    }
    unlink(path);
    rmdir(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_settle_calibrates),
        cmocka_unit_test(test_same_image_twice),
        cmocka_unit_test(test_interpolate_with_offset),
        cmocka_unit_test(test_bad_messages_counted),
        cmocka_unit_test(test_wire_fuzz),
        cmocka_unit_test(test_journal_replay),
        cmocka_unit_test(test_hold_until_clock),
        cmocka_unit_test(test_clock_offset_synthetic),
        cmocka_unit_test(test_config_errors),
        cmocka_unit_test(test_settle_jogging),
        cmocka_unit_test(test_settle_job_waiting),
        cmocka_unit_test(test_tool_mismatch),
        cmocka_unit_test(test_tool_change_mid_session),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
