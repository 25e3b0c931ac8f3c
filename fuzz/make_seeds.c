/* make_seeds.c - writes the seed corpora fuzz/corpus/<target>/ (committed; rerun only when a
 * message type changes). Valid messages from the lcm-gen encoders and the HSES encoder, plus
 * a few near-misses. Build against the normal build tree, e.g.:
 *   cc -std=c99 -D_POSIX_C_SOURCE=200809L -Ilib -Idrivers/mdqd -Idrivers/fs100 -Idrivers/vision -Idrivers/result -Itools/common \
 *      -Ibuild/lcmtypes/gen fuzz/make_seeds.c build/libmdqboard.a build/libmdqhses.a \
 *      build/lcmtypes/libmdqlcm.a build/lib/libmdq.a -llcm -lopencv_calib3d -lopencv_core \
 *      -lstdc++ -lm -o /tmp/make_seeds && /tmp/make_seeds fuzz/corpus examples
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <lcm/eventlog.h>

#include <mdq_fs100_pose_t.h>
#include <mdq_sample_cov_t.h>
#include <mdq_sample_t.h>
#include <mdq_target_pose_cov_t.h>
#include <mdq_tag_detections_t.h>
#include <mdq_target_pose_t.h>

#include "board.h"
#include "hses.h"
#include "mdq.h"

static const char *root;
static const int64_t T0 = 1700000000000000LL;

static void put(const char *target, const char *name, const void *buf, size_t n)
{
    char p[1024];
    snprintf(p, sizeof p, "%s/%s", root, target);
    mkdir(p, 0755);
    snprintf(p, sizeof p, "%s/%s/%s", root, target, name);
    FILE *f = fopen(p, "wb");
    if (!f || fwrite(buf, 1, n, f) != n || fclose(f)) {
        perror(p);
        exit(1);
    }
}

static void put_text(const char *target, const char *name, const char *s)
{
    put(target, name, s, strlen(s));
}

static void copy_file(const char *target, const char *name, const char *src)
{
    static char buf[65536];
    FILE *f = fopen(src, "rb");
    if (!f) {
        perror(src);
        exit(1);
    }
    size_t n = fread(buf, 1, sizeof buf, f);
    fclose(f);
    put(target, name, buf, n);
}

/* A pose covariance (upper triangle, row-major): rotation sigma 1e-3 rad, translation 0.1 mm. */
static void diag_cov(double cov[21])
{
    for (int r = 0, k = 0; r < 6; r++)
        for (int c = r; c < 6; c++, k++) cov[k] = r == c ? (r < 3 ? 1e-6 : 0.01) : 0.0;
}

/* Journal record i: a sample_t (MDQ_SAMPLE) of 5 images, robot pose i, target orientation q. */
static void write_sample(lcm_eventlog_t *log, int i, int64_t utime, const char *camera, int group,
                         const char *setup, const double q[4])
{
    static unsigned char buf[65536];
    mdq_sample_t s;
    memset(&s, 0, sizeof s);
    s.utime = utime;
    s.image_utime = s.utime;
    s.camera = (char *)camera;
    s.group = (int16_t)group;
    s.setup = (char *)setup;
    double ax[3] = {0.3 * i, 1, -0.2 * i}, rq[4], tr[3] = {500 + 10 * i, 20 * i, 300};
    mdq_q_from_axis_angle(ax, 0.3 + 0.4 * i, rq);
    mdq_dq_from_qt(rq, tr, s.robot_dq);
    mdq_dq_from_qt(q, tr, s.target_dq);
    s.images = 5;
    int n = mdq_sample_t_encode(buf, 0, sizeof buf, &s);
    lcm_eventlog_event_t ev = {0, s.utime, 10, n, "MDQ_SAMPLE", buf};
    lcm_eventlog_write_event(log, &ev);
}

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: make_seeds CORPUS_DIR EXAMPLES_DIR\n");
        return 2;
    }
    root = argv[1];
    mkdir(root, 0755);
    unsigned char buf[65536];
    int n;
    char name[64];

    /* fs100_pose_t: still, running, both groups, a wrong frame */
    for (int i = 0; i < 4; i++) {
        mdq_fs100_pose_t m;
        memset(&m, 0, sizeof m);
        m.utime = T0 + i * 10000;
        m.group = (int16_t)(1 + (i & 1));
        m.frame = i == 3 ? 0 : 16;
        m.x_um = 600000 + i;
        m.y_um = -20000;
        m.z_um = 400000;
        m.rx_e4deg = 1800000;
        m.ry_e4deg = -45000;
        m.rz_e4deg = 900000;
        m.running = (int8_t)(i == 2 ? 1 : -1);
        n = mdq_fs100_pose_t_encode(buf, 0, sizeof buf, &m);
        snprintf(name, sizeof name, "pose%d", i);
        put("fuzz_mdqd_pose", name, buf, (size_t)n);
    }

    /* tag_detections_t: the sim board seen by the sim camera, 1 tag and 16 tags */
    mdq_board b;
    mdq_intrinsics K;
    char err[512], path[1024];
    snprintf(path, sizeof path, "%s/sim_board.yaml", argv[2]);
    if (mdq_board_load(path, &b, err, sizeof err) != MDQ_BOARD_OK) return fprintf(stderr, "%s\n", err), 1;
    snprintf(path, sizeof path, "%s/sim_camera.yaml", argv[2]);
    if (mdq_board_intrinsics_load(path, &K, err, sizeof err) != MDQ_BOARD_OK) return fprintf(stderr, "%s\n", err), 1;
    static mdq_tag_detection_t det[16];
    double q[4] = {0.99, 0.1, -0.05, 0.02}, t[3] = {-0.1, -0.08, 0.6};
    mdq_q_normalize(q, q);
    for (int id = 0; id < 16; id++) {
        double obj[4][3], px[4][2];
        mdq_board_tag_corners(&b, id, obj);
        mdq_board_project(&K, q, t, (const double(*)[3])obj, 4, px, NULL);
        det[id].id = id;
        det[id].hamming = 0;
        det[id].decision_margin = 80;
        memcpy(det[id].corners, px, sizeof px);
        det[id].center[0] = (px[0][0] + px[2][0]) / 2;
        det[id].center[1] = (px[0][1] + px[2][1]) / 2;
    }
    const int counts[3] = {1, 16, 0};
    const char *cams[3] = {"ca_1", "ca_2", "ca_1"};
    for (int i = 0; i < 3; i++) {
        mdq_tag_detections_t m = {T0 + 1000 + i, (char *)cams[i], "tag36h11", counts[i], det};
        n = mdq_tag_detections_t_encode(buf, 0, sizeof buf, &m);
        snprintf(name, sizeof name, "det%d", i);
        put("fuzz_mdqd_detections", name, buf, (size_t)n);
    }

    /* target_pose_t: valid, unknown reprojection, not unit */
    for (int i = 0; i < 3; i++) {
        mdq_target_pose_t m;
        m.utime = T0 + 2000 + i;
        m.camera = (char *)(i == 1 ? "ca_2" : "ca_1");
        m.position_mm[0] = -100;
        m.position_mm[1] = -80;
        m.position_mm[2] = 600;
        memcpy(m.orientation, q, sizeof q);
        if (i == 2) m.orientation[0] = 0.5;
        m.reprojection_px = i == 1 ? -1 : 0.3;
        n = mdq_target_pose_t_encode(buf, 0, sizeof buf, &m);
        snprintf(name, sizeof name, "target%d", i);
        put("fuzz_mdqd_target", name, buf, (size_t)n);
    }

    /* target_pose_cov_t beside target1: valid, not positive definite */
    for (int i = 0; i < 2; i++) {
        mdq_target_pose_cov_t m;
        memset(&m, 0, sizeof m);
        m.utime = T0 + 2001;
        m.camera = (char *)"ca_2";
        m.position_mm[0] = -100;
        m.position_mm[1] = -80;
        m.position_mm[2] = 600;
        memcpy(m.orientation, q, sizeof q);
        diag_cov(m.cov);
        if (i == 1) m.cov[20] = -0.01;
        m.sigma_px = 0.1;
        n = mdq_target_pose_cov_t_encode(buf, 0, sizeof buf, &m);
        snprintf(name, sizeof name, "targetcov%d", i);
        put("fuzz_mdqd_target", name, buf, (size_t)n);
    }

    /* journal with covariances: sample_cov_t (MDQ_SAMPLE_COV) before each sample_t */
    {
        char jp[1024];
        snprintf(jp, sizeof jp, "%s/journalcov.tmp", root);
        lcm_eventlog_t *log = lcm_eventlog_create(jp, "w");
        for (int i = 0; i < 4; i++) {
            mdq_sample_cov_t c;
            memset(&c, 0, sizeof c);
            c.utime = T0 + i * 1000000;
            c.camera = (char *)"ca_1";
            c.group = 1;
            diag_cov(c.cov);
            c.sigma_px = 0.1;
            c.images = 5;
            n = mdq_sample_cov_t_encode(buf, 0, sizeof buf, &c);
            lcm_eventlog_event_t ce = {0, c.utime, 14, n, "MDQ_SAMPLE_COV", buf};
            lcm_eventlog_write_event(log, &ce);
            write_sample(log, i, c.utime, "ca_1", 1, "eye-to-hand", q);
        }
        lcm_eventlog_destroy(log);
        copy_file("fuzz_mdqd_journal", "journalcov4", jp);
        remove(jp);
    }

    /* journal: an LCM event log of sample_t records (what mdqd writes) */
    {
        char jp[1024];
        snprintf(jp, sizeof jp, "%s/journal.tmp", root);
        lcm_eventlog_t *log = lcm_eventlog_create(jp, "w");
        for (int i = 0; i < 4; i++)
            write_sample(log, i, T0 + i * 1000000, i == 3 ? "ca_2" : "ca_1", i == 3 ? 2 : 1,
                         i == 3 ? "eye-in-hand" : "eye-to-hand", q);
        lcm_eventlog_destroy(log);
        copy_file("fuzz_mdqd_journal", "journal4", jp);
        remove(jp);
    }

    /* HSES replies: position (44 and 52 bytes of data), status, an error status */
    {
        mdq_hses_position p = {16, 0, 0, 0, 0, 600000, -20000, 400000, 1800000, -45000, 900000};
        uint8_t d[MDQ_HSES_POSITION_SIZE];
        mdq_hses_encode_position_data(&p, d);
        mdq_hses_reply r;
        memset(&r, 0, sizeof r);
        r.request_id = 5;
        r.service = MDQ_HSES_SVC_GET_ALL + MDQ_HSES_SVC_REPLY;
        r.block = MDQ_HSES_BLOCK_LAST;
        size_t len;
        mdq_hses_encode_reply(&r, d, MDQ_HSES_POSITION_SIZE, buf, sizeof buf, &len);
        put("fuzz_hses", "position52", buf, len);
        mdq_hses_encode_reply(&r, d, MDQ_HSES_POSITION_MIN, buf, sizeof buf, &len);
        put("fuzz_hses", "position44", buf, len);
        uint8_t s[8] = {0x08 | 0x40, 0, 0, 0, 0x40, 0, 0, 0};
        mdq_hses_encode_reply(&r, s, 8, buf, sizeof buf, &len);
        put("fuzz_hses", "status", buf, len);
        r.status = 0x1F;
        r.added_status_size = 1;
        r.added_status = 0xA001;
        mdq_hses_encode_reply(&r, NULL, 0, buf, sizeof buf, &len);
        put("fuzz_hses", "error", buf, len);
        mdq_hses_encode_position_read(9, 2, buf, sizeof buf, &len);
        put("fuzz_hses", "request", buf, len);
    }

    /* CSV for mdq-calibrate: quaternion and FS100-angle forms, comments, CRLF */
    put_text("fuzz_csv", "quat.csv",
             "# comment\nstamp_us,robot_x,robot_y,robot_z,robot_qw,robot_qx,robot_qy,robot_qz,"
             "cam_x,cam_y,cam_z,cam_qw,cam_qx,cam_qy,cam_qz\n"
             "1,600,0,400,1,0,0,0,10,20,500,1,0,0,0\n"
             "2,610,5,420,0.9950042,0.0998334,0,0,12,25,480,0.9950042,0,0.0998334,0\n"
             "3,590,-5,380,0.9950042,0,0,0.0998334,8,15,520,0.9800666,0.1986693,0,0\n"
             "4,620,10,390,0.9800666,0,0.1986693,0,5,30,510,0.9950042,0,0,0.0998334\n");
    put_text("fuzz_csv", "euler.csv",
             "robot_x, robot_y, robot_z, robot_rx_deg, robot_ry_deg, robot_rz_deg, cam_x, cam_y,"
             " cam_z, cam_qw, cam_qx, cam_qy, cam_qz\r\n"
             "0.6,0,0.4,180,0,0,0.01,0.02,0.5,1,0,0,0\r\n"
             "0.61,0,0.4,170,5,-3,0.012,0.02,0.48,0.9950042,0.0998334,0,0\r\n"
             "0.6,0.01,0.41,175,-10,20,0.011,0.021,0.49,0.9800666,0,0.1986693,0\r\n");

    /* YAML */
    snprintf(path, sizeof path, "%s/sim_board.yaml", argv[2]);
    copy_file("fuzz_board_yaml", "sim_board.yaml", path);
    put_text("fuzz_board_yaml", "single.yaml",
             "%YAML:1.0\n---\ntarget_type: aprilgrid\ntagCols: 1\ntagRows: 1\ntagSize: 0.1\n"
             "tagSpacing: 0\nfirstId: 7\nfamily: tag25h9\n");
    put_text("fuzz_board_yaml", "plain.yaml",
             "target_type: 'aprilgrid'\ntagCols: 6\ntagRows: 6\ntagSize: 0.088\ntagSpacing: 0.3\n");
    snprintf(path, sizeof path, "%s/sim_camera.yaml", argv[2]);
    copy_file("fuzz_intrinsics_yaml", "sim_camera.yaml", path);
    put_text("fuzz_intrinsics_yaml", "nodist.yaml",
             "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n"
             "   rows: 3\n   cols: 3\n   dt: f\n   data: [ 500., 0., 320., 0., 500., 240., 0., 0., 1. ]\n");
    put_text("fuzz_intrinsics_yaml", "dist8.yaml",
             "%YAML:1.0\n---\nimage_width: 1920\nimage_height: 1080\ncamera_matrix: !!opencv-matrix\n"
             "   rows: 3\n   cols: 3\n   dt: d\n   data: [ 1400., 0.5, 960., 0., 1400., 540., 0., 0., 1. ]\n"
             "distortion_coefficients: !!opencv-matrix\n   rows: 8\n   cols: 1\n   dt: d\n"
             "   data: [ -0.1, 0.05, 0.001, -0.001, 0.01, 0., 0., 0. ]\n");
    return 0;
}
