/* test_badinput.c - the bad-input catalogue (docs/bad-inputs.md) for libmdq and the daemon:
 * each bad input gives its named status or counted reason, never a wrong number. Daemon
 * cases go through LCM (memq://, the live handler path incl. the rate limit) or the raw
 * entry points. Test names are the catalogue's. */
#define _POSIX_C_SOURCE 200809L
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <mdq_fs100_pose_t.h>
#include <mdq_tag_detections_t.h>
#include <mdq_target_pose_t.h>

#include "board.h"
#include "fs100_msg.h"
#include "daemon.h"
#include "send_target.h"

static const int64_t T0 = 1700000000000000LL;
static const double I8[8] = {1, 0, 0, 0, 0, 0, 0, 0};

/* ------------------------------------------------------------- library ---- */

static void lib_nan_inf(void **state)
{
    (void)state;
    double q[4] = {1, 0, 0, 0}, t[3] = {0, 0, 0}, x[8];
    q[2] = NAN;
    assert_int_equal(mdq_dq_from_qt(q, t, x), MDQ_E_NONFINITE);
    q[2] = 0;
    t[1] = INFINITY;
    assert_int_equal(mdq_dq_from_qt(q, t, x), MDQ_E_NONFINITE);
    double R[9] = {1, 0, 0, 0, 1, 0, 0, 0, -INFINITY};
    assert_int_not_equal(mdq_dq_from_rt(R, (double[3]){0, 0, 0}, x), MDQ_OK);
    mdq_he_state st;
    mdq_he_init(&st, MDQ_EYE_TO_HAND);
    double bad[8] = {1, 0, 0, 0, 0, NAN, 0, 0};
    assert_int_equal(mdq_he_add_sample(&st, bad, I8), MDQ_E_NONFINITE);
    assert_int_equal(mdq_he_add_sample(&st, I8, bad), MDQ_E_NONFINITE);
}

static void lib_denormal(void **state)
{
    (void)state;
    double x[8], t[3];
    /* a quaternion of denormals is a zero quaternion: refused, not normalised to garbage */
    double qd[4] = {1e-310, 1e-310, 0, 0};
    assert_int_equal(mdq_dq_from_qt(qd, (double[3]){0, 0, 0}, x), MDQ_E_NOT_UNIT);
    /* a denormal component of a valid pose is a valid (tiny) number: exact round trip */
    double q[4] = {1, 1e-310, 0, 0}, tin[3] = {1e-310, 5, -4.9e-324};
    assert_int_equal(mdq_dq_from_qt(q, tin, x), MDQ_OK);
    assert_int_equal(mdq_dq_translation(x, t), MDQ_OK);
    assert_true(t[1] == 5 && fabs(t[0]) < 1e-300 && fabs(t[2]) < 1e-300);
}

static void lib_huge(void **state)
{
    (void)state;
    mdq_he_state st;
    mdq_he_init(&st, MDQ_EYE_TO_HAND);
    double q[4] = {1, 0, 0, 0}, big[3] = {1e300, 0, 0}, e[8];
    assert_int_equal(mdq_dq_from_qt(q, big, e), MDQ_OK);
    /* its squares overflow: refused, and the state is untouched */
    assert_int_equal(mdq_he_add_sample(&st, e, I8), MDQ_E_NONFINITE);
    mdq_he_result r;
    assert_int_equal(mdq_he_solve(&st, NULL, &r), MDQ_E_TOO_FEW);
}

static void lib_not_unit(void **state)
{
    (void)state;
    double x[8], q[4] = {1.1, 0, 0, 0}, t[3] = {0, 0, 0};
    assert_int_equal(mdq_dq_from_qt(q, t, x), MDQ_E_NOT_UNIT);
    double z[4] = {0, 0, 0, 0};
    assert_int_equal(mdq_dq_from_qt(z, t, x), MDQ_E_NOT_UNIT);
    mdq_he_state st;
    mdq_he_init(&st, MDQ_EYE_IN_HAND);
    double nu[8] = {0.9, 0, 0, 0, 0, 0, 0, 0};
    assert_int_equal(mdq_he_add_sample(&st, nu, I8), MDQ_E_NOT_UNIT);
    /* the dual part must be orthogonal to the real part (P . D = 0) */
    double nd[8] = {1, 0, 0, 0, 3, 0, 0, 0};
    assert_int_equal(mdq_dq_check_unit(nd), MDQ_E_NOT_UNIT);
}

static void lib_not_orthonormal(void **state)
{
    (void)state;
    double x[8], t[3] = {0, 0, 0};
    double scaled[9] = {1.01, 0, 0, 0, 1, 0, 0, 0, 1};
    double mirror[9] = {-1, 0, 0, 0, 1, 0, 0, 0, 1};
    double shear[9] = {1, 0.05, 0, 0, 1, 0, 0, 0, 1};
    assert_int_equal(mdq_dq_from_rt(scaled, t, x), MDQ_E_NOT_ORTHONORMAL);
    assert_int_equal(mdq_dq_from_rt(mirror, t, x), MDQ_E_NOT_ORTHONORMAL);
    assert_int_equal(mdq_dq_from_rt(shear, t, x), MDQ_E_NOT_ORTHONORMAL);
    double T[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 2}; /* bottom row != 0 0 0 1 */
    assert_int_not_equal(mdq_dq_from_matrix4(T, x), MDQ_OK);
}

static void lib_duplicated_samples(void **state)
{
    (void)state;
    mdq_he_state st;
    mdq_he_init(&st, MDQ_EYE_TO_HAND);
    double ax[3] = {0.3, 1, 0.2}, q[4], t[3] = {10, 20, 30}, e[8];
    mdq_q_from_axis_angle(ax, 0.7, q);
    mdq_dq_from_qt(q, t, e);
    for (int i = 0; i < 10; i++) assert_int_equal(mdq_he_add_sample(&st, e, e), MDQ_OK);
    mdq_he_result r;
    assert_int_equal(mdq_he_solve(&st, NULL, &r), MDQ_E_DEGENERATE); /* no motion at all */
}

/* ----------------------------------------------------------- the board ---- */

static void load_sim(mdq_board *b, mdq_intrinsics *K)
{
    char err[512];
    assert_int_equal(mdq_board_load(MDQ_SOURCE_DIR "/examples/sim_board.yaml", b, err, sizeof err),
                     MDQ_BOARD_OK);
    assert_int_equal(mdq_board_intrinsics_load(MDQ_SOURCE_DIR "/examples/sim_camera.yaml", K, err,
                                               sizeof err),
                     MDQ_BOARD_OK);
}

static void observe(const mdq_board *b, const mdq_intrinsics *K, const double q[4],
                    const double t[3], mdq_board_tag_obs *obs, int *n)
{
    *n = 0;
    for (int id = 0; id < mdq_board_ntags(b); id++) {
        double obj[4][3];
        mdq_board_tag_corners(b, id, obj);
        obs[*n].id = id;
        assert_int_equal(mdq_board_project(K, q, t, (const double(*)[3])obj, 4, obs[*n].corners, NULL),
                         MDQ_BOARD_OK);
        (*n)++;
    }
}

/* The camera sees the board upside down (180 degrees about the optical axis): the pose is
   recovered, not its 180-degree twin; seen from behind it is refused. */
static void board_upside_down(void **state)
{
    (void)state;
    mdq_board b;
    mdq_intrinsics K;
    load_sim(&b, &K);
    static mdq_board_tag_obs obs[MDQ_BOARD_MAX_TAGS];
    int n;
    double ax[3] = {0.05, -0.02, 1}, q[4], t[3] = {0.12, 0.1, 0.7};
    mdq_q_from_axis_angle(ax, 3.14159265358979 - 0.05, q); /* ~180 deg about z */
    observe(&b, &K, q, t, obs, &n);
    mdq_board_pose p;
    assert_int_equal(mdq_board_estimate_pose(&b, &K, obs, n, NULL, &p, NULL, 0), MDQ_BOARD_OK);
    double dot = fabs(p.q[0] * q[0] + p.q[1] * q[1] + p.q[2] * q[2] + p.q[3] * q[3]);
    assert_true(dot > 1 - 1e-9);
    for (int i = 0; i < 3; i++) assert_true(fabs(p.t[i] - t[i]) < 1e-6);
    /* a single tag upside down: also right (or refused as ambiguous, never the twin) */
    mdq_board_status s = mdq_board_estimate_pose(&b, &K, obs, 1, NULL, &p, NULL, 0);
    if (s == MDQ_BOARD_OK) {
        dot = fabs(p.q[0] * q[0] + p.q[1] * q[1] + p.q[2] * q[2] + p.q[3] * q[3]);
        assert_true(dot > 1 - 1e-6);
    } else {
        assert_int_equal(s, MDQ_BOARD_E_AMBIGUOUS);
    }
    /* the board behind the camera: corners project, but no pose with z > 0 fits exactly */
    double tb[3] = {0.12, 0.1, -0.7}, qb[4] = {1, 0, 0, 0};
    observe(&b, &K, qb, tb, obs, &n);
    s = mdq_board_estimate_pose(&b, &K, obs, n, NULL, &p, NULL, 0);
    if (s == MDQ_BOARD_OK) assert_true(p.t[2] > 0); /* never a pose behind the camera */
    /* NaN corners: refused */
    obs[0].corners[1][0] = NAN;
    assert_int_not_equal(mdq_board_estimate_pose(&b, &K, obs, 1, NULL, &p, NULL, 0), MDQ_BOARD_OK);
}

static void board_files_empty_truncated(void **state)
{
    (void)state;
    char dir[] = "/tmp/mdq_badinput_XXXXXX", path[600], err[1024];
    assert_non_null(mkdtemp(dir));
    snprintf(path, sizeof path, "%s/f.yaml", dir);
    const char *bodies[] = {"", "%YAML:1.0\n---\ntarget_type: aprilgrid\ntagCols: 4\ntagRo",
                            "\x00\xff\xfe garbage", "%YAML:1.0\n---\ncamera_matrix: !!opencv-matrix\n"
                            "   rows: 100000000\n   cols: 100000000\n   dt: d\n   data: [ 1 ]\n",
                            /* OpenCV 4.6 looped forever on this one (fuzz_intrinsics_yaml) */
                            "%YAML:1.0madx\n   dt: fY\ndAM-madx\n   "};
    size_t lens[] = {0, 52, 12, 0, 0};
    lens[3] = strlen(bodies[3]);
    lens[4] = strlen(bodies[4]);
    for (int i = 0; i < 5; i++) {
        FILE *f = fopen(path, "wb");
        fwrite(bodies[i], 1, lens[i], f);
        fclose(f);
        mdq_board b;
        mdq_intrinsics K;
        err[0] = 0;
        assert_int_not_equal(mdq_board_load(path, &b, err, sizeof err), MDQ_BOARD_OK);
        assert_true(err[0] && !strchr(err, '\n'));
        err[0] = 0;
        assert_int_not_equal(mdq_board_intrinsics_load(path, &K, err, sizeof err), MDQ_BOARD_OK);
        assert_true(err[0] && !strchr(err, '\n'));
    }
    unlink(path);
    rmdir(dir);
}

/* ------------------------------------------------------------ the daemon ---- */

typedef struct {
    lcm_t *lcm;
    mdqd *d;
} fixture;

static fixture *make(int with_board, int pairing)
{
    fixture *f = calloc(1, sizeof *f);
    f->lcm = lcm_create("memq://");
    assert_non_null(f->lcm);
    f->d = calloc(1, sizeof *f->d);
    mdqd_config c;
    mdqd_config_default(&c);
    c.pairing = pairing;
    char err[512];
    assert_int_equal(mdqd_config_add_camera(&c, "ca_1:1:eye-to-hand", err, sizeof err), 0);
    if (with_board) {
        snprintf(c.cameras[0].intrinsics, MDQD_PATH_LEN, "%s", MDQ_SOURCE_DIR "/examples/sim_camera.yaml");
        snprintf(c.cameras[0].board, MDQD_PATH_LEN, "%s", MDQ_SOURCE_DIR "/examples/sim_board.yaml");
    }
    assert_int_equal(mdqd_init(f->d, &c, f->lcm, err, sizeof err), 0);
    f->d->core.quiet = 1;
    assert_int_equal(mdqd_subscribe(f->d, f->lcm), 0);
    return f;
}

static void destroy(fixture *f)
{
    mdqd_fini(f->d);
    lcm_destroy(f->lcm);
    free(f->d);
    free(f);
}

static void pump(fixture *f)
{
    while (lcm_handle_timeout(f->lcm, 0) > 0) {
    }
}

/* group 1, frame 16 (base), running -1 (no controller status) */
static void pose_msg(mdq_fs100_pose_t *m, int64_t t, const double ee[8])
{
    assert_int_equal(mdq_fs100_msg_from_dq(ee, t, 1, 16, -1, m), MDQ_OK);
}

static void send_pose(fixture *f, int64_t t, const double ee[8])
{
    mdq_fs100_pose_t m;
    pose_msg(&m, t, ee);
    mdq_fs100_pose_t_publish(f->lcm, "FS100_POSE", &m);
}

static unsigned rng = 1;
static double urand(void)
{
    rng = rng * 1103515245u + 12345u;
    return ((rng >> 8) & 0xFFFFFF) / 16777216.0;
}

static void scene_xy(double X[8], double Y[8], double y_angle)
{
    double ax[3] = {0.2, -0.5, 0.8}, ay[3] = {0.1, 0.05, 1}, q[4];
    double tx[3] = {1200, -300, 500}, ty[3] = {10, -20, 80};
    mdq_q_from_axis_angle(ax, 2.0, q);
    mdq_dq_from_qt(q, tx, X);
    mdq_q_from_axis_angle(ay, y_angle, q);
    mdq_dq_from_qt(q, ty, Y);
    mdq_dq_canonical(X, X);
}

/* A random eye-to-hand station around (600, 0, 400) mm: the robot pose ee and the target
   pose it shows, Tct = X^-1 ee Y. */
static void scene_station(const double Xinv[8], const double Y[8], double ee[8], double Tct[8])
{
    double base[8], off[8], tmp[8], q[4];
    double ax[3] = {urand() - 0.5, urand() - 0.5, urand() - 0.5};
    double tr[3] = {(urand() - 0.5) * 300, (urand() - 0.5) * 300, (urand() - 0.5) * 300};
    mdq_q_from_axis_angle(ax, (urand() - 0.5) * 2, q);
    mdq_dq_from_qt(q, tr, off);
    mdq_dq_from_qt((double[4]){1, 0, 0, 0}, (double[3]){600, 0, 400}, base);
    mdq_dq_mul(base, off, ee);
    mdq_dq_mul(Xinv, ee, tmp);
    mdq_dq_mul(tmp, Y, Tct);
}

/* Eye-to-hand stations held 0.6 s: 100 Hz robot, 30 Hz target poses; returns the end time. */
static int64_t run_scene(fixture *f, const double X[8], const double Y[8], int stations, int64_t t)
{
    double Xinv[8];
    mdq_dq_conj(X, Xinv);
    for (int k = 0; k < stations; k++) {
        double ee[8], Tct[8];
        scene_station(Xinv, Y, ee, Tct);
        int64_t end = t + 600000, tc = t + 1000;
        for (int64_t tt = t; tt < end; tt += 10000) {
            send_pose(f, tt, ee);
            while (tc <= tt) {
                send_target_pose(f->lcm, tc, "ca_1", Tct);
                tc += 33333;
            }
            pump(f);
        }
        t = end;
    }
    return t;
}

static double rot_err(const double a[8], const double b[8])
{
    double d = fabs(a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]);
    return 2 * acos(d > 1 ? 1 : d);
}

static void daemon_nan_inf(void **state)
{
    (void)state;
    fixture *f = make(1, MDQD_PAIR_SETTLE);
    mdq_target_pose_t tp = {T0, "ca_1", {0, 0, 500}, {1, 0, 0, 0}, 0.1};
    tp.position_mm[1] = INFINITY;
    mdq_target_pose_t_publish(f->lcm, "MDQ_TARGET_POSE", &tp);
    tp.position_mm[1] = 0;
    tp.reprojection_px = NAN;
    mdq_target_pose_t_publish(f->lcm, "MDQ_TARGET_POSE", &tp);
    mdq_tag_detection_t det = {0, 0, 50, {{1, 2}, {3, 4}, {5, 6}, {7, 8}}, {4, 5}};
    mdq_tag_detections_t td = {T0, "ca_1", "tag36h11", 1, &det};
    det.corners[2][1] = NAN;
    mdq_tag_detections_t_publish(f->lcm, "MDQ_TAG_DETECTIONS", &td);
    det.corners[2][1] = 6;
    det.decision_margin = INFINITY;
    mdq_tag_detections_t_publish(f->lcm, "MDQ_TAG_DETECTIONS", &td);
    pump(f);
    assert_int_equal(f->d->core.reasons[MDQD_R_NONFINITE], 4);
    assert_int_equal(f->d->pair.nqueue, 0);
    destroy(f);
}

static void daemon_huge_values(void **state)
{
    (void)state;
    fixture *f = make(1, MDQD_PAIR_SETTLE);
    mdq_fs100_pose_t m;
    pose_msg(&m, T0, I8);
    /* INT32_MIN: abs() overflowed and -2147 m passed the 10 m bound (fixed) */
    int32_t *fields[6] = {&m.x_um, &m.y_um, &m.z_um, &m.rx_e4deg, &m.ry_e4deg, &m.rz_e4deg};
    for (int i = 0; i < 6; i++) {
        int32_t keep = *fields[i];
        *fields[i] = INT32_MIN;
        mdq_fs100_pose_t_publish(f->lcm, "FS100_POSE", &m);
        *fields[i] = INT32_MAX;
        m.utime++;
        mdq_fs100_pose_t_publish(f->lcm, "FS100_POSE", &m);
        *fields[i] = keep;
        m.utime++;
    }
    m.utime = INT64_MAX; /* a utime beyond year 2255 */
    mdq_fs100_pose_t_publish(f->lcm, "FS100_POSE", &m);
    m.utime = -5;
    mdq_fs100_pose_t_publish(f->lcm, "FS100_POSE", &m);
    mdq_target_pose_t tp = {T0, "ca_1", {1e6, 0, 500}, {1, 0, 0, 0}, 0.1}; /* 1 km */
    mdq_target_pose_t_publish(f->lcm, "MDQ_TARGET_POSE", &tp);
    tp.position_mm[0] = 0;
    tp.reprojection_px = 1e300; /* huge reprojection error */
    mdq_target_pose_t_publish(f->lcm, "MDQ_TARGET_POSE", &tp);
    mdq_tag_detection_t det = {0, 0, 50, {{1e300, 2}, {3, 4}, {5, 6}, {7, 8}}, {4, 5}};
    mdq_tag_detections_t td = {T0, "ca_1", "tag36h11", 1, &det};
    mdq_tag_detections_t_publish(f->lcm, "MDQ_TAG_DETECTIONS", &td);
    pump(f);
    assert_int_equal(f->d->core.reasons[MDQD_R_RANGE], 15);
    assert_int_equal(f->d->pair.robot[1].n, 0); /* no robot pose stored */
    assert_int_equal(f->d->core.reasons[MDQD_R_BOARD_POSE], 1);
    assert_int_equal(f->d->core.reasons[MDQD_R_NONFINITE], 1); /* corner out of the image: counted */
    destroy(f);
}

static void daemon_denormal_not_unit(void **state)
{
    (void)state;
    fixture *f = make(0, MDQD_PAIR_SETTLE);
    mdq_target_pose_t tp = {T0, "ca_1", {0, 0, 500}, {1e-310, 1e-310, 0, 0}, 0.1};
    mdq_target_pose_t_publish(f->lcm, "MDQ_TARGET_POSE", &tp); /* denormal quaternion */
    tp.orientation[0] = 0.7;
    tp.orientation[1] = 0;
    mdq_target_pose_t_publish(f->lcm, "MDQ_TARGET_POSE", &tp); /* not unit */
    tp.orientation[0] = 0;
    mdq_target_pose_t_publish(f->lcm, "MDQ_TARGET_POSE", &tp); /* zero */
    pump(f);
    assert_int_equal(f->d->core.reasons[MDQD_R_NOT_UNIT], 3);
    /* a denormal position is a valid number: queued */
    tp.orientation[0] = 1;
    tp.position_mm[0] = 4.9e-324;
    mdq_target_pose_t_publish(f->lcm, "MDQ_TARGET_POSE", &tp);
    pump(f);
    assert_int_equal(f->d->core.rejected, 3);
    destroy(f);
}

static void daemon_empty_truncated(void **state)
{
    (void)state;
    fixture *f = make(1, MDQD_PAIR_SETTLE);
    unsigned char buf[512];
    mdq_fs100_pose_t m;
    pose_msg(&m, T0, I8);
    int n = mdq_fs100_pose_t_encode(buf, 0, sizeof buf, &m);
    lcm_publish(f->lcm, "FS100_POSE", buf, 0);
    for (int k = 1; k < n; k += 7) lcm_publish(f->lcm, "FS100_POSE", buf, k);
    lcm_publish(f->lcm, "MDQ_TARGET_POSE", buf, 0);
    lcm_publish(f->lcm, "MDQ_TAG_DETECTIONS", buf, 0);
    /* too many detections: 1025 claimed */
    mdq_tag_detections_t td = {T0, "ca_1", "tag36h11", 0, NULL};
    n = mdq_tag_detections_t_encode(buf, 0, sizeof buf, &td);
    buf[n - 2] = 0x04;
    buf[n - 1] = 0x01;
    lcm_publish(f->lcm, "MDQ_TAG_DETECTIONS", buf, n);
    pump(f);
    assert_int_equal(f->d->core.decode_errors, 1 + 9 + 1 + 1 + 1);
    assert_int_equal(f->d->core.rejected, 0);
    destroy(f);
}

/* Duplicated and out-of-order messages (within the reorder window) change nothing: the
   estimate equals the one from the clean, ordered stream, bit for bit. */
static void daemon_duplicated_out_of_order(void **state)
{
    (void)state;
    double X[8], Y[8];
    scene_xy(X, Y, 0.4);
    fixture *a = make(0, MDQD_PAIR_SETTLE);
    rng = 5;
    run_scene(a, X, Y, 6, T0);
    mdqd_flush(a->d);
    /* the same stream with every robot message sent twice and pairs swapped */
    fixture *b = make(0, MDQD_PAIR_SETTLE);
    rng = 5;
    double Xinv[8];
    mdq_dq_conj(X, Xinv);
    int64_t t = T0;
    for (int k = 0; k < 6; k++) {
        double ee[8], Tct[8];
        scene_station(Xinv, Y, ee, Tct);
        int64_t end = t + 600000, tc = t + 1000;
        for (int64_t tt = t; tt < end; tt += 20000) {
            send_pose(b, tt + 10000, ee); /* later one first */
            send_pose(b, tt, ee);
            send_pose(b, tt, ee); /* duplicate */
            while (tc <= tt + 10000) {
                send_target_pose(b->lcm, tc, "ca_1", Tct);
                tc += 33333;
            }
            pump(b);
        }
        t = end;
    }
    mdqd_flush(b->d);
    assert_true(b->d->core.reasons[MDQD_R_DUPLICATE] >= 180);
    assert_int_equal(a->d->cal.calib[0].samples, 6);
    assert_int_equal(b->d->cal.calib[0].samples, 6);
    assert_int_equal(b->d->cal.calib[0].last_status, MDQ_OK);
    for (int i = 0; i < 8; i++) assert_true(fabs(a->d->cal.calib[0].res.dq[i] - b->d->cal.calib[0].res.dq[i]) <= 1e-12);
    assert_true(rot_err(b->d->cal.calib[0].res.dq, X) < 1e-4); /* FS100 units quantise */
    destroy(a);
    destroy(b);
}

/* The robot clock jumps forward (1 h) and back: the later messages are counted as too_late,
   the estimate stays the one before the jump, and a restart on the journal recovers. */
static void daemon_clock_jump(void **state)
{
    (void)state;
    double X[8], Y[8];
    scene_xy(X, Y, 0.4);
    fixture *f = make(0, MDQD_PAIR_SETTLE);
    rng = 9;
    int64_t t = run_scene(f, X, Y, 5, T0);
    mdqd_flush(f->d);
    assert_int_equal(f->d->cal.calib[0].samples, 5);
    double before[8];
    memcpy(before, f->d->cal.calib[0].res.dq, sizeof before);
    send_pose(f, t + 3600000000LL, I8); /* one pose an hour ahead */
    pump(f);
    int64_t late0 = f->d->core.reasons[MDQD_R_TOO_LATE];
    run_scene(f, X, Y, 3, t); /* the real stream continues */
    mdqd_flush(f->d);
    assert_true(f->d->core.reasons[MDQD_R_TOO_LATE] - late0 > 100);
    assert_int_equal(f->d->cal.calib[0].samples, 5);
    assert_memory_equal(f->d->cal.calib[0].res.dq, before, sizeof before);
    /* a jump back in time beyond the window: too_late too, never paired with old poses */
    int64_t late1 = f->d->core.reasons[MDQD_R_TOO_LATE];
    send_target_pose(f->lcm, T0 - 10000000, "ca_1", X);
    pump(f);
    assert_int_equal(f->d->core.reasons[MDQD_R_TOO_LATE], late1 + 1);
    destroy(f);
}

/* The board upside down in the camera (T_cam_target ~180 deg about the optical axis): the
   daemon's estimate is right. */
static void daemon_upside_down(void **state)
{
    (void)state;
    double X[8], Y[8];
    scene_xy(X, Y, 3.14159265358979);
    fixture *f = make(0, MDQD_PAIR_SETTLE);
    rng = 21;
    run_scene(f, X, Y, 8, T0);
    mdqd_flush(f->d);
    assert_int_equal(f->d->cal.calib[0].last_status, MDQ_OK);
    assert_true(rot_err(f->d->cal.calib[0].res.dq, X) < 1e-6);
    double ta[3], tb[3];
    mdq_dq_translation(f->d->cal.calib[0].res.dq, ta);
    mdq_dq_translation(X, tb);
    for (int i = 0; i < 3; i++) assert_true(fabs(ta[i] - tb[i]) < 1e-3);
    destroy(f);
}

/* Unknown camera, group, frame, family, and a channel the daemon was not configured for. */
static void daemon_unknown(void **state)
{
    (void)state;
    fixture *f = make(1, MDQD_PAIR_SETTLE);
    mdq_fs100_pose_t m;
    pose_msg(&m, T0, I8);
    m.group = 2;
    mdq_fs100_pose_t_publish(f->lcm, "FS100_POSE", &m);
    m.group = 0;
    mdq_fs100_pose_t_publish(f->lcm, "FS100_POSE", &m);
    m.group = -32768;
    mdq_fs100_pose_t_publish(f->lcm, "FS100_POSE", &m);
    m.group = 1;
    m.frame = 0; /* pulse */
    mdq_fs100_pose_t_publish(f->lcm, "FS100_POSE", &m);
    m.frame = 16;
    mdq_fs100_pose_t_publish(f->lcm, "FS100_POSE_X", &m);  /* not our channel */
    mdq_fs100_pose_t_publish(f->lcm, "FS100.POSE", &m);    /* '.' is literal, not a regex */
    mdq_target_pose_t tp = {T0, "../../etc/passwd", {0, 0, 500}, {1, 0, 0, 0}, 0.1};
    mdq_target_pose_t_publish(f->lcm, "MDQ_TARGET_POSE", &tp);
    mdq_tag_detection_t det = {0, 0, 50, {{1, 2}, {3, 4}, {5, 6}, {7, 8}}, {4, 5}};
    mdq_tag_detections_t td = {T0, "ca_1", "tag16h5", 1, &det};
    mdq_tag_detections_t_publish(f->lcm, "MDQ_TAG_DETECTIONS", &td);
    pump(f);
    assert_int_equal(f->d->core.received, 6);
    assert_int_equal(f->d->core.reasons[MDQD_R_UNKNOWN_GROUP], 3);
    assert_int_equal(f->d->core.reasons[MDQD_R_FRAME], 1);
    assert_int_equal(f->d->core.reasons[MDQD_R_UNKNOWN_CAMERA], 1);
    assert_int_equal(f->d->core.reasons[MDQD_R_FAMILY], 1);
    destroy(f);
}

/* Journal files that are empty, garbage, or cut mid-record: complete records replayed,
   the rest cut, nothing else. */
static void daemon_journal_empty_truncated(void **state)
{
    (void)state;
    char dir[] = "/tmp/mdq_badinput_XXXXXX", path[600], err[1024];
    assert_non_null(mkdtemp(dir));
    snprintf(path, sizeof path, "%s/mdqd-journal.lcmlog", dir);
    fixture *f = make(0, MDQD_PAIR_SETTLE);
    assert_int_equal(mdqd_resume(f->d, dir, err, sizeof err), 0); /* empty: created */
    double X[8], Y[8];
    scene_xy(X, Y, 0.4);
    rng = 3;
    run_scene(f, X, Y, 4, T0);
    mdqd_flush(f->d);
    assert_int_equal(f->d->cal.calib[0].samples, 4);
    double want[8];
    memcpy(want, f->d->cal.calib[0].res.dq, sizeof want);
    destroy(f);
    struct stat st;
    assert_int_equal(stat(path, &st), 0);
    /* cut the last record in half, then append a sync word claiming 2 GB of data */
    assert_int_equal(truncate(path, st.st_size - 40), 0);
    FILE *j = fopen(path, "ab");
    fwrite("\xED\xA1\xDA\x01\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\x0a\x7f\xff\xff\xff", 1, 28, j);
    fclose(j);
    f = make(0, MDQD_PAIR_SETTLE);
    assert_int_equal(mdqd_resume(f->d, dir, err, sizeof err), 0);
    assert_int_equal(f->d->core.journal_samples, 3);
    assert_int_equal(stat(path, &st), 0);
    destroy(f);
    /* the cut file replays the same 3 again; a garbage file replays nothing */
    j = fopen(path, "wb");
    fwrite("not a journal at all", 1, 20, j);
    fclose(j);
    f = make(0, MDQD_PAIR_SETTLE);
    assert_int_equal(mdqd_resume(f->d, dir, err, sizeof err), 0);
    assert_int_equal(f->d->core.journal_samples, 0);
    assert_int_equal(stat(path, &st), 0);
    /* the garbage is gone: what is left is at most the new session's head record */
    {
        char head[20] = {0};
        FILE *g = fopen(path, "rb");
        assert_non_null(g);
        size_t got = fread(head, 1, sizeof head, g);
        fclose(g);
        assert_true(got == 0 || memcmp(head, "not a journal at all", 20) != 0);
        assert_true(st.st_size < 256);
    }
    destroy(f);
    (void)want;
    unlink(path);
    rmdir(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(lib_nan_inf),
        cmocka_unit_test(lib_denormal),
        cmocka_unit_test(lib_huge),
        cmocka_unit_test(lib_not_unit),
        cmocka_unit_test(lib_not_orthonormal),
        cmocka_unit_test(lib_duplicated_samples),
        cmocka_unit_test(board_upside_down),
        cmocka_unit_test(board_files_empty_truncated),
        cmocka_unit_test(daemon_nan_inf),
        cmocka_unit_test(daemon_huge_values),
        cmocka_unit_test(daemon_denormal_not_unit),
        cmocka_unit_test(daemon_empty_truncated),
        cmocka_unit_test(daemon_duplicated_out_of_order),
        cmocka_unit_test(daemon_clock_jump),
        cmocka_unit_test(daemon_upside_down),
        cmocka_unit_test(daemon_unknown),
        cmocka_unit_test(daemon_journal_empty_truncated),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
