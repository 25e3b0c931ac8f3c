/*
 * mdq-sim - simulate the paper's dual-arm SDA5F calibration run and write an LCM log.
 *
 * Two arms (FS100 control groups 1 and 2) share one base frame. Camera ca_k is fixed near
 * the base (eye-to-hand) and watches the board on arm k's flange (four-axis robots, --robot
 * scara|delta, may also be eye-in-hand: camera ca_k on arm k's flange, its board fixed in the
 * cell). Each arm visits --stations stations: it moves for --move-s (smooth start and stop)
 * and stands still for --stop-s. FS100_POSE messages at 100 Hz per group (stamped on
 * receipt, with jitter; quantised to um / 0.0001 deg by mdq_fs100_from_dq);
 * MDQ_TAG_DETECTIONS at 30 Hz per camera:
 * every tag corner of the board rendered through the camera's pinhole + distortion model
 * (mdq_board_project) with Gaussian pixel noise. The robot's reported pose differs from the
 * true flange pose by a small per-station error (kinematic repeatability). The camera clock
 * is offset: camera utime = true time - clock offset (robot time = camera time + offset), and
 * detections arrive --latency-us after exposure, so the log is out of order across streams.
 *
 * Output: the log (events sorted by arrival) and a truth JSON beside it (--truth).
 * Units: mm and the conventions of lib/mdq.h; T_robot_cam (eye-in-hand T_ee_cam) is X of
 * each camera.
 */
#define _POSIX_C_SOURCE 200809L
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <lcm/eventlog.h>

#include <mdq_fs100_pose_t.h>
#include "fs100_msg.h"
#include <mdq_tag_detections_t.h>

#include "board.h"
#include "json.h"
#include "mdq.h"
#include "opt.h"
#include "eventlog.h"
#include "plan_cell.h"
#include "stations.h"

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)
#define MAX_STATIONS 200

typedef struct {
    const char *out, *truth, *board, *intrinsics;
    uint64_t seed;
    int stations, running;
    double stop_s, move_s, pixel_noise, robot_err_mm, robot_err_deg, jitter_us;
    long long clock_offset_us, latency_us;
    double robot_hz, camera_hz;
    /* a planned path for one arm (--stations FILE.csv or --job FILE.JBI) and that
       arm's true X, Y (--x, --y) */
    const char *stations_file, *job;
    double plan_X[8], plan_Y[8];
    int have_plan_x, have_plan_y;
    /* --robot (ROBOT_SIX: the SDA5F arms) and --axis-tilt-deg (four-axis robots only) */
    int robot;
    double axis_tilt_deg;
    /* --setup eye-in-hand (four-axis robots only): each arm carries its camera, the boards
       are fixed in the cell */
    int eye_in_hand;
    /* --bump "AFTER DEG MM": camera 1 moved in its own frame (X B) from station AFTER on */
    int bump_after; /* -1: no bump */
    double bump[8];
} options;

enum { ROBOT_SIX = 0, ROBOT_SCARA = 1, ROBOT_DELTA = 2 };
static const char *const robot_names[] = {"six", "scara", "delta"};

/* ------------------------------------------------------------ random ---- */
static mdq_plan_rng rng; /* plan_cell.h's splitmix64, seeded with --seed */
static double urand(void)
{
    return mdq_plan_urand(&rng);
} /* [0, 1) */
static double nrand(void)
{
    return mdq_plan_nrand(&rng);
} /* N(0, 1) */
static double srand1(double a)
{
    return (2 * urand() - 1) * a;
}

/* ---------------------------------------------------------- geometry ---- */
static void pose(const double axis[3], double angle, double tx, double ty, double tz, double x[8])
{
    double q[4], t[3] = {tx, ty, tz};
    mdq_q_from_axis_angle(axis, angle, q);
    mdq_dq_from_qt(q, t, x);
}

static void small_error(double mm, double deg, double e[8])
{
    double ax[3] = {nrand(), nrand(), nrand()};
    if (ax[0] == 0 && ax[1] == 0 && ax[2] == 0) ax[0] = 1;
    pose(ax, nrand() * deg * DEG, nrand() * mm, nrand() * mm, nrand() * mm, e);
}

/* ---------------------------------------------------------- the scene ---- */
typedef struct {
    double X[8];                         /* T_robot_cam */
    double Y[8];                         /* T_ee_board */
    double station_ee[MAX_STATIONS][8];  /* true T_robot_ee at each stop */
    double station_err[MAX_STATIONS][8]; /* reported = true * err */
    double home_ee[8];
} arm;

static mdq_board board;
static mdq_intrinsics K;

static void make_arm(int k, const options *o, arm *a)
{
    /* SDA5F: base at the origin, z up, arms reaching forward (+x), arm 1 on +y.
       Cameras near the base, in front of the torso, looking at their arm's workspace. */
    double side = k == 1 ? 1.0 : -1.0;
    double C[3] = {150, side * 450, 250}, P[3] = {750, side * 250, 550};
    mdq_plan_look_at(C, P, 0, a->X);
    double ay[3] = {0.3, -0.2, 1.0};
    pose(ay, (k == 1 ? 25 : -35) * DEG, 20 * side, -35, 95, a->Y);
    double W = board.cols * board.tag_size * (1 + board.tag_spacing) * 1000 -
               board.tag_spacing * board.tag_size * 1000;
    double Hh = board.rows * board.tag_size * (1 + board.tag_spacing) * 1000 -
                board.tag_spacing * board.tag_size * 1000;
    double Yinv[8];
    mdq_dq_conj(a->Y, Yinv);
    for (int s = 0; s <= o->stations; s++) {
        /* board pose in the camera: centre 600..900 mm ahead, +-80 mm aside, facing the
           camera within 35 degrees, rolled up to +-90 degrees */
        double tilt_ax[3] = {srand1(1), srand1(1), 0};
        if (fabs(tilt_ax[0]) + fabs(tilt_ax[1]) < 1e-3) tilt_ax[0] = 1;
        double qt[4], qr[4], q[4], zax[3] = {0, 0, 1};
        mdq_q_from_axis_angle(tilt_ax, (10 + urand() * 25) * DEG, qt);
        mdq_q_from_axis_angle(zax, srand1(90) * DEG, qr);
        mdq_q_mul(qt, qr, q);
        double pc[3] = {srand1(80), srand1(60), 600 + urand() * 300};
        double cb[3] = {W / 2, Hh / 2, 0}, rc[3];
        mdq_q_rotate(q, cb, rc);
        double t[3] = {pc[0] - rc[0], pc[1] - rc[1], pc[2] - rc[2]};
        double T_cam_board[8], tmp[8];
        mdq_dq_from_qt(q, t, T_cam_board);
        /* T_robot_ee = X * T_cam_board * Y^-1 */
        mdq_dq_mul(a->X, T_cam_board, tmp);
        mdq_dq_mul(tmp, Yinv, s == 0 ? a->home_ee : a->station_ee[s - 1]);
        small_error(o->robot_err_mm, o->robot_err_deg, a->station_err[s == 0 ? 0 : s - 1]);
    }
    /* home has no separate error slot: reuse station 0's for the approach */
}

/* ------------------------------------------------ four-axis robots ---- */
/* The rotation axis of a four-axis cell: base z tilted by --axis-tilt-deg about base x (a
   tilted mounting seen from a level base frame), signed as mdq reports it (its largest-
   magnitude component positive). */
static void cell_axis(const options *o, double a[3])
{
    double t = o->axis_tilt_deg * DEG;
    a[0] = 0;
    a[1] = -sin(t);
    a[2] = cos(t);
    if (fabs(a[1]) > fabs(a[2]))
        for (int k = 0; k < 3; k++) a[k] = -a[k];
}

/* Robot error of a four-axis robot: a translation error, and a rotation error about the tool
   axis only (ee z): the reported pose is computed from four joints, so it rotates about the
   same axis as the true one. */
static void small_error_4dof(double mm, double deg, double e[8])
{
    double z[3] = {0, 0, 1};
    pose(z, nrand() * deg * DEG, nrand() * mm, nrand() * mm, nrand() * mm, e);
}

/* A SCARA or delta cell (arm k), built level and then tilted: the flange points down (ee z =
   -base z) and turns only about base z by the tool angle; the board sits on the flange facing
   the camera. SCARA: camera above the workspace looking down, the board 600..900 mm away;
   delta (base at the top, workspace at z ~ -800 mm): camera below looking up, a small working
   height (the board 700..780 mm away). Stations vary x, y, z and the tool angle (+-90 deg). */
static void make_arm_4dof(int k, const options *o, arm *a)
{
    int delta = o->robot == ROBOT_DELTA;
    double side = k == 1 ? 1.0 : -1.0, up = delta ? -1.0 : 1.0;
    double P[3] = {450, side * 300, delta ? -800 : 200};
    double C[3] = {P[0] - 150, P[1] + side * 60, P[2] + up * 750};
    double X0[8], xa[3] = {1, 0, 0}, za[3] = {0, 0, 1}, tilt[8], flip[8], Yl[8];
    mdq_plan_look_at(C, P, 0, X0);
    pose(xa, o->axis_tilt_deg * DEG, 0, 0, 0, tilt);
    pose(xa, PI, 0, 0, 0, flip); /* the tool pointing down */
    double ay[3] = {0.15, -0.1, 1.0};
    pose(ay, (k == 1 ? 25 : -35) * DEG, 20 * side, -35, delta ? 40 : 60, Yl);
    if (delta) mdq_dq_mul(Yl, flip, a->Y); /* the board under the tool, facing down */
    else memcpy(a->Y, Yl, sizeof Yl);
    mdq_dq_mul(tilt, X0, a->X);
    double W = board.cols * board.tag_size * (1 + board.tag_spacing) * 1000 -
               board.tag_spacing * board.tag_size * 1000;
    double Hh = board.rows * board.tag_size * (1 + board.tag_spacing) * 1000 -
                board.tag_spacing * board.tag_size * 1000;
    double cb[3] = {W / 2, Hh / 2, 0}, qy[4], ty[3], c_ee[3];
    mdq_dq_rotation(a->Y, qy);
    mdq_dq_translation(a->Y, ty);
    mdq_q_rotate(qy, cb, c_ee);
    for (int i = 0; i < 3; i++) c_ee[i] += ty[i]; /* board centre in the ee frame */
    double lo = delta ? 700 : 600, span = delta ? 80 : 300, qx[4], tx[3];
    mdq_dq_rotation(X0, qx);
    mdq_dq_translation(X0, tx);
    for (int s = 0; s <= o->stations; s++) {
        double pc[3] = {srand1(80), srand1(60), lo + urand() * span}, pb[3], qz[4], qe[4], re[3];
        mdq_q_rotate(qx, pc, pb);
        mdq_q_from_axis_angle(za, srand1(90) * DEG, qz);
        mdq_q_mul(qz, flip, qe);
        mdq_q_rotate(qe, c_ee, re);
        double p[3] = {pb[0] + tx[0] - re[0], pb[1] + tx[1] - re[1], pb[2] + tx[2] - re[2]}, E0[8];
        mdq_dq_from_qt(qe, p, E0);
        mdq_dq_mul(tilt, E0, s == 0 ? a->home_ee : a->station_ee[s - 1]);
        small_error_4dof(o->robot_err_mm, o->robot_err_deg, a->station_err[s == 0 ? 0 : s - 1]);
    }
}

/* The eye-in-hand cell of a SCARA or delta robot (--setup eye-in-hand; arm k), level, then
   tilted as make_arm_4dof's: the camera on the flange looks down along the tool axis
   (X = T_ee_cam: 90 mm (delta 60 mm) out along it, 25 mm aside, tilted 6-8 deg); the board
   lies fixed in the cell below, facing up and turned about base z (Y = T_robot_target:
   SCARA on a fixture 60 mm above the base plane, delta on a conveyor at z = -1550 mm).
   Stations: the board centre 600..900 mm (delta 700..780 mm) ahead of the camera, +-80 /
   +-60 mm aside, the tool angle +-90 deg. */
static void make_arm_4dof_eih(int k, const options *o, arm *a)
{
    int delta = o->robot == ROBOT_DELTA;
    double side = k == 1 ? 1.0 : -1.0;
    double xa[3] = {1, 0, 0}, za[3] = {0, 0, 1}, ax[3] = {0.2, 1.0, 0.1};
    double tilt[8], flip[8], turn[8], Yl[8];
    pose(xa, o->axis_tilt_deg * DEG, 0, 0, 0, tilt);
    pose(xa, PI, 0, 0, 0, flip);
    pose(ax, (k == 1 ? 8 : -6) * DEG, 25 * side, -30, delta ? 60 : 90, a->X);
    double W = board.cols * board.tag_size * (1 + board.tag_spacing) * 1000 -
               board.tag_spacing * board.tag_size * 1000;
    double Hh = board.rows * board.tag_size * (1 + board.tag_spacing) * 1000 -
                board.tag_spacing * board.tag_size * 1000;
    double cb[3] = {W / 2, Hh / 2, 0}, P[3] = {450, side * 300, delta ? -1550 : 60}, qb[4], rb[3];
    pose(za, (k == 1 ? 30 : -20) * DEG, 0, 0, 0, turn);
    mdq_dq_mul(turn, flip, Yl); /* the board's z down, away from the camera */
    mdq_dq_rotation(Yl, qb);
    mdq_q_rotate(qb, cb, rb);
    double org[3] = {P[0] - rb[0], P[1] - rb[1], P[2] - rb[2]}, Yc[8], Xinv[8];
    mdq_dq_from_qt(qb, org, Yc);
    mdq_dq_mul(tilt, Yc, a->Y);
    mdq_dq_conj(a->X, Xinv);
    double lo = delta ? 700 : 600, span = delta ? 80 : 300, qx[4];
    mdq_dq_rotation(a->X, qx);
    for (int s = 0; s <= o->stations; s++) {
        double pc[3] = {srand1(80), srand1(60), lo + urand() * span}, qz[4], qe[4], qc[4], rc[3];
        mdq_q_from_axis_angle(za, srand1(90) * DEG, qz);
        mdq_q_mul(qz, flip, qe);
        mdq_q_mul(qe, qx, qc); /* the camera's rotation in the (level) base frame */
        mdq_q_rotate(qc, pc, rc);
        double p[3] = {P[0] - rc[0], P[1] - rc[1], P[2] - rc[2]}, C0[8], E0[8];
        mdq_dq_from_qt(qc, p, C0);
        mdq_dq_mul(C0, Xinv, E0); /* T_robot_ee = T_robot_cam X^-1 */
        mdq_dq_mul(tilt, E0, s == 0 ? a->home_ee : a->station_ee[s - 1]);
        small_error_4dof(o->robot_err_mm, o->robot_err_deg, a->station_err[s == 0 ? 0 : s - 1]);
    }
}

/* True and reported flange pose of an arm at time t (s since start), and whether moving. */
static void arm_at(const arm *a, const options *o, double t, double true_ee[8], double reported[8],
                   int *moving)
{
    double period = o->move_s + o->stop_s;
    int i = (int)floor(t / period);
    double in = t - i * period;
    const double *from, *to, *ef, *et;
    if (i >= o->stations) { /* parked at the last station */
        memcpy(true_ee, a->station_ee[o->stations - 1], 8 * sizeof(double));
        mdq_dq_mul(true_ee, a->station_err[o->stations - 1], reported);
        *moving = 0;
        return;
    }
    from = i == 0 ? a->home_ee : a->station_ee[i - 1];
    ef = i == 0 ? a->station_err[0] : a->station_err[i - 1];
    to = a->station_ee[i];
    et = a->station_err[i];
    if (in >= o->move_s) {
        memcpy(true_ee, to, 8 * sizeof(double));
        mdq_dq_mul(true_ee, et, reported);
        *moving = 0;
        return;
    }
    double u = in / o->move_s;
    u = u * u * (3 - 2 * u);
    /* interpolate rotation (slerp) and translation (linear) */
    double qa[4] = {from[0], from[1], from[2], from[3]}, qb[4] = {to[0], to[1], to[2], to[3]};
    double ta[3], tb[3], tt[3], q[4], e[8];
    mdq_dq_translation(from, ta);
    mdq_dq_translation(to, tb);
    double c = qa[0] * qb[0] + qa[1] * qb[1] + qa[2] * qb[2] + qa[3] * qb[3];
    if (c < 0) {
        for (int k = 0; k < 4; k++) qb[k] = -qb[k];
        c = -c;
    }
    double th = acos(c > 1 ? 1 : c), wa = 1 - u, wb = u;
    if (th > 1e-9) {
        wa = sin((1 - u) * th) / sin(th);
        wb = sin(u * th) / sin(th);
    }
    for (int k = 0; k < 4; k++) q[k] = wa * qa[k] + wb * qb[k];
    for (int k = 0; k < 3; k++) tt[k] = (1 - u) * ta[k] + u * tb[k];
    mdq_q_normalize(q, q);
    mdq_dq_from_qt(q, tt, true_ee);
    /* error blends from the old station's to the new one's */
    for (int k = 0; k < 8; k++) e[k] = (1 - u) * ef[k] + u * et[k];
    mdq_dq_normalize(e, e);
    mdq_dq_mul(true_ee, e, reported);
    *moving = 1;
}

/* ------------------------------------------------------------- events ---- */
static mdq_evlist events; /* by arrival (the log's timestamp), written sorted */

static int emit_robot(int64_t t_recv, int group, const double reported[8], int running,
                      int with_running)
{
    mdq_fs100_pose_t m;
    if (mdq_fs100_msg_from_dq(reported, t_recv, group, 16, with_running ? running : -1, &m) !=
        MDQ_OK)
        return -1;
    int n = mdq_fs100_pose_t_encoded_size(&m);
    unsigned char *buf = malloc((size_t)n);
    if (!buf || mdq_fs100_pose_t_encode(buf, 0, n, &m) < 0) return -1;
    return mdq_evlist_add(&events, t_recv, "FS100_POSE", buf, n);
}

static int emit_detections(int64_t t_arrive, int64_t cam_utime, const char *camera,
                           const double T_cam_board[8], double noise)
{
    int ntags = mdq_board_ntags(&board);
    mdq_tag_detection_t *det = calloc((size_t)ntags, sizeof *det);
    if (!det) return -1;
    double q[4], t[3];
    mdq_dq_rotation(T_cam_board, q);
    mdq_dq_translation(T_cam_board, t);
    double t_m[3] = {t[0] / 1000, t[1] / 1000, t[2] / 1000};
    int nd = 0;
    for (int i = 0; i < ntags; i++) {
        double obj[5][3], px[5][2], z[5];
        mdq_board_tag_corners(&board, board.first_id + i, obj);
        for (int k = 0; k < 3; k++) obj[4][k] = (obj[0][k] + obj[2][k]) / 2;
        if (mdq_board_project(&K, q, t_m, (const double(*)[3])obj, 5, px, z) != MDQ_BOARD_OK)
            continue;
        int ok = 1;
        for (int k = 0; k < 5; k++)
            ok = ok && z[k] > 0 && px[k][0] > 5 && px[k][0] < K.width - 5 && px[k][1] > 5 &&
                 px[k][1] < K.height - 5;
        if (!ok) continue;
        mdq_tag_detection_t *d = &det[nd++];
        d->id = board.first_id + i;
        d->hamming = 0;
        d->decision_margin = (float)(80 + 10 * nrand());
        for (int k = 0; k < 4; k++) {
            d->corners[k][0] = px[k][0] + noise * nrand();
            d->corners[k][1] = px[k][1] + noise * nrand();
        }
        d->center[0] = px[4][0];
        d->center[1] = px[4][1];
    }
    mdq_tag_detections_t m;
    m.utime = cam_utime;
    m.camera = (char *)camera;
    m.family = board.family;
    m.ndetections = nd;
    m.detections = det;
    int n = mdq_tag_detections_t_encoded_size(&m);
    unsigned char *buf = malloc((size_t)n);
    int rc = (!buf || mdq_tag_detections_t_encode(buf, 0, n, &m) < 0) ? -1 : 0;
    free(det);
    if (rc) return -1;
    if (nd == 0) {
        free(buf);
        return 0;
    }
    return mdq_evlist_add(&events, t_arrive, "MDQ_TAG_DETECTIONS", buf, n);
}

/* ------------------------------------------------------------- truth ---- */
static void write_dq(FILE *f, const char *key, const double x[8])
{
    double t[3];
    mdq_dq_translation(x, t);
    fprintf(f, "\"%s\": {\"dual_quaternion\": ", key);
    res_json_array(f, x, 8);
    fputs(", \"rotation_quaternion\": ", f);
    res_json_array(f, x, 4);
    fputs(", \"translation_mm\": ", f);
    res_json_array(f, t, 3);
    fputs("}", f);
}

/* Four-axis truth: X's translation along the rotation axis (base frame) and Y's along the
   tool axis R_ee^T a (the same at every station), the one length the data cannot fix. */
static void write_axis_components(FILE *f, const double axis[3], const arm *a, int eye_in_hand)
{
    double tx[3], ty[3], q[4], qc[4], b[3];
    mdq_dq_translation(a->X, tx);
    mdq_dq_translation(a->Y, ty);
    mdq_dq_rotation(a->home_ee, q);
    mdq_q_conj(q, qc);
    mdq_q_rotate(qc, axis, b);
    if (!eye_in_hand) {
        fprintf(f, "\"x_along_rotation_axis_mm\": %.6f, \"y_along_tool_axis_mm\": %.6f,\n     ",
                tx[0] * axis[0] + tx[1] * axis[1] + tx[2] * axis[2],
                ty[0] * b[0] + ty[1] * b[1] + ty[2] * b[2]);
        return;
    }
    /* eye-in-hand: X's along the tool axis against Y's along the rotation axis; the board's
       origin in the base frame is what a touch (--touch, mdqd touch_mm) measures */
    fprintf(f, "\"x_along_tool_axis_mm\": %.6f, \"y_along_rotation_axis_mm\": %.6f,\n     ",
            tx[0] * b[0] + tx[1] * b[1] + tx[2] * b[2],
            ty[0] * axis[0] + ty[1] * axis[1] + ty[2] * axis[2]);
    fputs("\"target_origin_mm\": ", f);
    res_json_array(f, ty, 3);
    fputs(",\n     ", f);
}

static int write_truth(const options *o, const arm arms[2], int64_t t0)
{
    FILE *f = fopen(o->truth, "w");
    if (!f) return -1;
    double X[2][8], c2c[8];
    for (int k = 0; k < 2; k++) mdq_dq_canonical(arms[k].X, X[k]);
    mdq_he_cam_to_cam(X[0], X[1], c2c);
    fprintf(f, "{\n  \"generator\": \"mdq-sim %s\",\n  \"seed\": %llu,\n  \"start_utime\": %lld,\n",
            MDQ_VERSION, (unsigned long long)o->seed, (long long)t0);
    fprintf(f, "  \"clock_offset_us\": %lld,\n  \"latency_us\": %lld,\n  \"stations\": %d,\n",
            o->clock_offset_us, o->latency_us, o->stations);
    fprintf(f, "  \"pixel_noise_px\": %g,\n  \"robot_error_mm\": %g,\n  \"robot_error_deg\": %g,\n",
            o->pixel_noise, o->robot_err_mm, o->robot_err_deg);
    double axis[3];
    if (o->robot != ROBOT_SIX) {
        cell_axis(o, axis);
        fprintf(f, "  \"robot\": \"%s\",\n  \"axis_tilt_deg\": %g,\n  \"rotation_axis\": ",
                robot_names[o->robot], o->axis_tilt_deg);
        res_json_array(f, axis, 3);
        fputs(",\n", f);
    }
    fputs("  \"cameras\": [\n", f);
    for (int k = 0; k < 2; k++) {
        double Y[8];
        mdq_dq_canonical(arms[k].Y, Y);
        fprintf(f, "    {\"camera\": \"ca_%d\", \"group\": %d, \"setup\": \"%s\",\n     ", k + 1,
                k + 1, o->eye_in_hand ? "eye-in-hand" : "eye-to-hand");
        if (o->robot != ROBOT_SIX) write_axis_components(f, axis, &arms[k], o->eye_in_hand);
        write_dq(f, o->eye_in_hand ? "T_ee_cam" : "T_robot_cam", X[k]);
        fputs(",\n     ", f);
        write_dq(f, o->eye_in_hand ? "T_robot_target" : "T_ee_target", Y);
        fputs(k == 0 ? "},\n" : "}\n", f);
    }
    if (o->eye_in_hand) { /* the cameras ride on different arms: no fixed camera-to-camera */
        fputs("  ]\n}\n", f);
        return fclose(f) == 0 ? 0 : -1;
    }
    fputs("  ],\n  ", f);
    write_dq(f, "T_ca_1_ca_2", c2c);
    fputs("\n}\n", f);
    return fclose(f) == 0 ? 0 : -1;
}

/* ------------------------------------------------------------- options ---- */
static int num(const char *s, double *v)
{
    char *e;
    *v = strtod(s, &e);
    return (*s && !*e && isfinite(*v)) ? 0 : -1;
}

/* The numbers as given (converted into options by parse_args). */
typedef struct {
    double seed, stations, clock_offset_us, latency_us;
} sim_numbers;

#define V_POS 5e-324 /* the smallest positive double: [V_POS, hi] is (0, hi] */

/* A finite number in [lo, hi]. */
static int opt_num(const opt *e, const char *v, char *why, size_t n)
{
    double x;
    if (num(v, &x) != 0) return snprintf(why, n, "--%s %s: not a number", e->name, v), 1;
    if (!(x >= e->lo && x <= e->hi))
        return snprintf(why, n, "--%s %s: unknown option or out of range (see --help)", e->name, v),
               1;
    *(double *)e->dest = x;
    return 0;
}

/* --stations N (a number) or FILE.csv (anything else: mdq-plan's stations CSV). */
static int opt_stations(const opt *e, const char *v, char *why, size_t n)
{
    double x;
    options *o = e->dest;
    if (num(v, &x) != 0) {
        o->stations_file = v;
        return 0;
    }
    if (!(x >= 1 && x <= MAX_STATIONS))
        return snprintf(why, n, "--stations %s: unknown option or out of range (see --help)", v), 1;
    o->stations = (int)x;
    return 0;
}

/* --bump "AFTER DEG MM": B = DEG about (0.6, 0.8, 0) and MM along (0, 0.6, 0.8). */
static int opt_bump(const opt *e, const char *v, char *why, size_t n)
{
    options *o = e->dest;
    double a, deg, mm, ax[3] = {0.6, 0.8, 0.0}, q[4], t[3];
    char c;
    if (sscanf(v, "%lf %lf %lf %c", &a, &deg, &mm, &c) != 3 || !(a >= 0 && a <= MAX_STATIONS) ||
        !isfinite(deg) || !isfinite(mm) || mdq_q_from_axis_angle(ax, deg * DEG, q) != MDQ_OK)
        return snprintf(why, n, "--bump %s: expected \"AFTER DEG MM\"", v), 1;
    t[0] = 0.0, t[1] = 0.6 * mm, t[2] = 0.8 * mm;
    o->bump_after = (int)a;
    return mdq_dq_from_qt(q, t, o->bump) == MDQ_OK ? 0 : (snprintf(why, n, "--bump %s", v), 1);
}

/* --x, --y: that arm's true X or Y. */
static int opt_pose(const opt *e, const char *v, char *why, size_t n)
{
    options *o = e->dest;
    int isx = e->name[0] == 'x';
    if (mdq_plan_parse_pose7(v, isx ? o->plan_X : o->plan_Y) != 0)
        return snprintf(why, n, "--%s %s: expected \"x y z qw qx qy qz\" (mm)", e->name, v), 1;
    if (isx) o->have_plan_x = 1;
    else o->have_plan_y = 1;
    return 0;
}

/* --setup eye-to-hand|eye-in-hand */
static int opt_setup(const opt *e, const char *v, char *why, size_t n)
{
    mdq_setup s;
    if (mdq_setup_parse(v, &s) != MDQ_OK)
        return snprintf(why, n, "--setup %s: eye-to-hand or eye-in-hand", v), 1;
    *(int *)e->dest = s == MDQ_EYE_IN_HAND;
    return 0;
}

/* --robot six|scara|delta */
static int opt_robot(const opt *e, const char *v, char *why, size_t n)
{
    for (int k = 0; k < 3; k++)
        if (!strcmp(v, robot_names[k])) {
            *(int *)e->dest = k;
            return 0;
        }
    return snprintf(why, n, "--robot %s: six, scara or delta", v), 1;
}

#define NUM(long_name, field, low, high, text)                                        \
    {                                                                                 \
        .name = long_name, .kind = OPT_CUSTOM, .dest = &field, .lo = low, .hi = high, \
        .fn = opt_num, .help = text                                                   \
    }
#define STR(long_name, field, text)                                            \
    {                                                                          \
        .name = long_name, .kind = OPT_STRING, .dest = &o->field, .help = text \
    }

/* 0 = run, 1 = help printed, 2 = usage error printed. */
static int parse_args(int argc, char **argv, options *o)
{
    const options def = {NULL, NULL,  NULL, NULL,      1,     12,  0,  -1,   -1,   0.2,
                         0.02, 0.002, 500,  20000,     30000, 100, 30, NULL, NULL, {0},
                         {0},  0,     0,    ROBOT_SIX, 0,     0,   -1, {0}};
    sim_numbers v = {1, 12, 20000, 30000};
    *o = def;
    const opt table[] = {
        STR("out", out, "--out LOG "),
        STR("truth", truth, "--truth JSON "),
        STR("board", board, "--board YAML "),
        STR("intrinsics", intrinsics, "--intrinsics YAML [options]\n"),
        NUM("seed", v.seed, 0, DBL_MAX, "  --seed N (1)"),
        {.name = "stations",
         .kind = OPT_CUSTOM,
         .dest = o,
         .fn = opt_stations,
         .help = "  --stations N (12)"},
        NUM("stop-s", o->stop_s, V_POS, 60, "  --stop-s S (1.2; delta 0.6)"),
        NUM("move-s", o->move_s, V_POS, 60, "  --move-s S (0.8; delta 0.3)\n"),
        NUM("pixel-noise", o->pixel_noise, 0, 10, "  --pixel-noise PX (0.2)"),
        NUM("robot-error-mm", o->robot_err_mm, 0, 10, "  --robot-error-mm MM (0.02)"),
        NUM("robot-error-deg", o->robot_err_deg, 0, 1, "  --robot-error-deg D (0.002)\n"),
        NUM("clock-offset-us", v.clock_offset_us, -1e7, 1e7,
            "  --clock-offset-us US (20000: robot time = camera time + US)"),
        NUM("latency-us", v.latency_us, 0, 1e6, "  --latency-us US (30000)\n"),
        NUM("jitter-us", o->jitter_us, 0, 5000, "  --jitter-us US (500)"),
        {.name = "running",
         .kind = OPT_FLAG,
         .dest = &o->running,
         .help = "  --running (fill fs100_pose_t.running; default -1 unknown)\n"},
        STR("job", job,
            "  --stations FILE.csv | --job FILE.JBI: arm 1 (or the job's ///GROUP1 "
            "RB2: arm 2) visits\n    mdq-plan's stations in order instead of its own (the other "
            "arm as many of its own)\n"),
        {.name = "x",
         .kind = OPT_CUSTOM,
         .dest = o,
         .fn = opt_pose,
         .help = "  --x \"x y z qw qx qy qz\" / --y \"...\": that arm's true T_robot_cam / "
                 "T_ee_target (mm;\n    eye-in-hand T_ee_cam / T_robot_target)\n"},
        {.name = "y", .kind = OPT_CUSTOM, .dest = o, .fn = opt_pose},
        {.name = "robot",
         .kind = OPT_CUSTOM,
         .dest = &o->robot,
         .fn = opt_robot,
         .help = "  --robot six|scara|delta (six: the SDA5F arms; scara, delta: four axes, every "
                 "rotation\n    about one axis, the tool pointing down)\n"},
        NUM("axis-tilt-deg", o->axis_tilt_deg, 0, 60,
            "  --axis-tilt-deg D (scara, delta: that axis tilted D deg from base z, about base x; "
            "0)\n"),
        {.name = "setup",
         .kind = OPT_CUSTOM,
         .dest = &o->eye_in_hand,
         .fn = opt_setup,
         .help = "  --setup eye-to-hand|eye-in-hand (scara, delta: eye-in-hand puts each camera on "
                 "its arm's\n    flange looking down, the board fixed in the cell; "
                 "eye-to-hand)\n"},
        {.name = "bump",
         .kind = OPT_CUSTOM,
         .dest = o,
         .fn = opt_bump,
         .help = "  --bump \"AFTER DEG MM\": camera 1 moved by DEG and MM in its own frame from "
                 "station AFTER (0-based) on\n"},
        {.name = "help", .short_name = 'h', .kind = OPT_HELP},
        OPT_END};
    const opt_table t = {"usage: mdq-sim ",
                         table,
                         0,
                         NULL,
                         OPT_UNKNOWN_NEEDS_VALUE | OPT_POSITIONAL_IS_OPTION,
                         NULL};
    opt_error e;
    double x;
    switch (opt_parse(&t, argc, argv, NULL, &e)) {
    case OPT_OK: break;
    case OPT_HELP_REQUESTED: opt_usage(&t, stdout); return 1;
    case OPT_E_NO_VALUE:
        fprintf(stderr, "mdq-sim: %s needs a value (see --help)\n", e.arg);
        return 2;
    case OPT_E_BAD_VALUE: fprintf(stderr, "mdq-sim: %s\n", e.why); return 2;
    default: { /* an unknown option: its value is judged first, as a number */
        const char *s = argv[e.index + 1];
        fprintf(stderr, "mdq-sim: %s %s: %s\n", e.arg, s,
                num(s, &x) != 0 ? "not a number" : "unknown option or out of range (see --help)");
        return 2;
    }
    }
    if (o->robot == ROBOT_SIX && o->axis_tilt_deg != 0) {
        fprintf(stderr, "mdq-sim: --axis-tilt-deg: only with --robot scara|delta\n");
        return 2;
    }
    if (o->robot == ROBOT_SIX && o->eye_in_hand) {
        fprintf(stderr, "mdq-sim: --setup eye-in-hand: only with --robot scara|delta (the "
                        "SDA5F run is eye-to-hand)\n");
        return 2;
    }
    if (o->stop_s < 0) o->stop_s = o->robot == ROBOT_DELTA ? 0.6 : 1.2;
    if (o->move_s < 0) o->move_s = o->robot == ROBOT_DELTA ? 0.3 : 0.8;
    o->seed = (uint64_t)v.seed;
    o->clock_offset_us = (long long)v.clock_offset_us;
    o->latency_us = (long long)v.latency_us;
    return 0;
}
#undef NUM
#undef STR

/* ------------------------------------------------------------- the plan ---- */

/* One arm's planned path (--stations FILE.csv or --job FILE.JBI). */
typedef struct {
    int n;     /* moves read; 0 = no plan */
    int group; /* the arm that follows it (1 or 2) */
    double home[8], st[MAX_STATIONS][8];
    int ns; /* stations */
} sim_plan;

/* Reads --stations FILE / --job FILE into p; 0 or 2 (line printed). */
static int read_plan(const options *o, sim_plan *p)
{
    static double plan_ee[MAX_STATIONS + 2][8];
    int plan_stop[MAX_STATIONS + 2];
    char err[512];
    p->n = 0;
    p->group = 1;
    if (o->stations_file && o->job) {
        fprintf(stderr, "mdq-sim: give one of --stations FILE and --job FILE\n");
        return 2;
    }
    if (o->stations_file) {
        const char *why;
        int ln;
        mdq_stations_status st = mdq_stations_read_csv(o->stations_file, plan_ee, NULL,
                                                       MAX_STATIONS, &p->n, &ln, &why);
        if (st == MDQ_STATIONS_E_OPEN)
            snprintf(err, sizeof err, "%s: cannot open", o->stations_file);
        else if (st == MDQ_STATIONS_E_FULL)
            snprintf(err, sizeof err, "%s:%d: more than %d stations", o->stations_file, ln,
                     MAX_STATIONS);
        else if (st != MDQ_STATIONS_OK && ln)
            snprintf(err, sizeof err, "%s:%d: %s", o->stations_file, ln, why);
        else if (st != MDQ_STATIONS_OK) snprintf(err, sizeof err, "%s: %s", o->stations_file, why);
        if (st != MDQ_STATIONS_OK) p->n = -1;
        for (int k = 0; k < p->n; k++) plan_stop[k] = 1;
    } else if (o->job) {
        p->n = mdq_plan_read_jbi(o->job, plan_ee, plan_stop, MAX_STATIONS + 2, &p->group, err,
                                 sizeof err);
    }
    if (p->n < 0) {
        fprintf(stderr, "mdq-sim: %s\n", err);
        return 2;
    }
    if (p->group != 1 && p->group != 2) {
        fprintf(stderr, "mdq-sim: %s: ///GROUP1 RB%d: only groups 1 and 2 are simulated\n", o->job,
                p->group);
        return 2;
    }
    /* the planned path: the first move without a TIMER is home, every move with one a station */
    int have_home = 0;
    p->ns = 0;
    for (int k = 0; k < p->n; k++) {
        if (plan_stop[k] && p->ns < MAX_STATIONS)
            memcpy(p->st[p->ns++], plan_ee[k], sizeof plan_ee[k]);
        else if (!plan_stop[k] && !have_home) {
            memcpy(p->home, plan_ee[k], sizeof p->home);
            have_home = 1;
        }
    }
    if (p->n > 0 && p->ns == 0) {
        fprintf(stderr, "mdq-sim: %s: no station (a move followed by TIMER)\n", o->job);
        return 2;
    }
    if (p->n > 0 && !have_home) memcpy(p->home, p->st[0], sizeof p->home);
    return 0;
}

/* The two arms, the planned one following p and taking --x / --y. */
static void make_arms(options *o, const sim_plan *p, arm arms[2])
{
    if (p->n > 0) o->stations = p->ns;
    mdq_plan_rng_seed(&rng, o->seed);
    for (int k = 1; k <= 2; k++) {
        if (o->robot == ROBOT_SIX) make_arm(k, o, &arms[k - 1]);
        else if (o->eye_in_hand) make_arm_4dof_eih(k, o, &arms[k - 1]);
        else make_arm_4dof(k, o, &arms[k - 1]);
    }
    if (p->n > 0 || o->have_plan_x || o->have_plan_y) {
        arm *pa = &arms[p->group - 1];
        if (o->have_plan_x) mdq_dq_normalize(o->plan_X, pa->X);
        if (o->have_plan_y) mdq_dq_normalize(o->plan_Y, pa->Y);
        if (p->n > 0) {
            memcpy(pa->home_ee, p->home, sizeof p->home);
            for (int k = 0; k < p->ns; k++) memcpy(pa->station_ee[k], p->st[k], sizeof p->st[k]);
        }
    }
}

/* ------------------------------------------------------------- the run ---- */

#define T0_US 1700000000000000LL /* fixed epoch: the log is reproducible */

/* Both arms' FS100_POSE messages; 0 or 1 (line printed). */
static int simulate_robots(const options *o, const arm arms[2], double duration)
{
    int64_t robot_dt = (int64_t)llround(1e6 / o->robot_hz);
    for (int64_t k = 0; k * robot_dt <= (int64_t)(duration * 1e6); k++) {
        for (int g = 1; g <= 2; g++) {
            double tt = (double)(k * robot_dt) / 1e6, te[8], rep[8];
            int moving;
            arm_at(&arms[g - 1], o, tt, te, rep, &moving);
            int64_t recv = T0_US + k * robot_dt + (int64_t)llround(urand() * o->jitter_us) + g;
            if (emit_robot(recv, g, rep, moving, o->running) != 0) {
                fprintf(stderr, "mdq-sim: robot pose out of FS100 range\n");
                return 1;
            }
        }
    }
    return 0;
}

/* Both cameras' MDQ_TAG_DETECTIONS; 0 or 1 (line printed). */
static int simulate_cameras(const options *o, const arm arms[2], double duration)
{
    static char names[2][8];
    int64_t cam_dt = (int64_t)llround(1e6 / o->camera_hz);
    for (int k = 0; k * cam_dt <= (int64_t)(duration * 1e6); k++) {
        for (int c = 0; c < 2; c++) {
            int64_t expo = k * cam_dt + 7000 * c + 3000; /* the cameras are not in phase */
            double tt = (double)expo / 1e6, te[8], rep[8], Xinv[8], tmp[8], Tcb[8];
            int moving;
            arm_at(&arms[c], o, tt, te, rep, &moving);
            /* T_cam_board = X^-1 * T_robot_ee(true) * Y, eye-in-hand X^-1 * T_robot_ee^-1 * Y
               (camera 1 bumped: X B) */
            double Xc[8];
            memcpy(Xc, arms[c].X, sizeof Xc);
            if (c == 0 && o->bump_after >= 0 && tt >= o->bump_after * (o->move_s + o->stop_s))
                mdq_dq_mul(arms[c].X, o->bump, Xc);
            mdq_dq_conj(Xc, Xinv);
            if (o->eye_in_hand) mdq_dq_conj(te, te);
            mdq_dq_mul(Xinv, te, tmp);
            mdq_dq_mul(tmp, arms[c].Y, Tcb);
            snprintf(names[c], sizeof names[c], "ca_%d", c + 1);
            int64_t cam_utime = T0_US + expo - o->clock_offset_us;
            int64_t arrive = T0_US + expo + o->latency_us + (int64_t)llround(urand() * 5000);
            if (emit_detections(arrive, cam_utime, names[c], Tcb, o->pixel_noise) != 0) {
                fprintf(stderr, "mdq-sim: out of memory\n");
                return 1;
            }
        }
    }
    return 0;
}

int main(int argc, char **argv)
{
    options o;
    static sim_plan plan;
    static arm arms[2];
    char err[512];
    int rc = parse_args(argc, argv, &o);
    if (rc) return rc == 1 ? 0 : rc;
    if (!o.out || !o.truth || !o.board || !o.intrinsics) {
        fprintf(stderr, "mdq-sim: --out, --truth, --board and --intrinsics are required\n");
        return 2;
    }
    if (mdq_board_load(o.board, &board, err, sizeof err) != MDQ_BOARD_OK ||
        mdq_board_intrinsics_load(o.intrinsics, &K, err, sizeof err) != MDQ_BOARD_OK) {
        fprintf(stderr, "mdq-sim: %s\n", err);
        return 2;
    }
    if ((rc = read_plan(&o, &plan))) return rc;
    make_arms(&o, &plan, arms);
    double duration = o.stations * (o.move_s + o.stop_s) + 0.5;
    if ((rc = simulate_robots(&o, arms, duration)) || (rc = simulate_cameras(&o, arms, duration)))
        return rc;
    size_t nevents = events.n;
    int wr = mdq_evlist_write(&events, o.out);
    if (wr != 0) {
        fprintf(stderr, "mdq-sim: %s: %s\n", o.out, wr == -1 ? "cannot write" : "write failed");
        return 1;
    }
    if (write_truth(&o, arms, T0_US) != 0) {
        fprintf(stderr, "mdq-sim: %s: cannot write truth\n", o.truth);
        return 1;
    }
    fprintf(stderr, "mdq-sim: %zu messages, %.1f s, %d stations per arm -> %s, %s\n", nevents,
            duration, o.stations, o.out, o.truth);
    return 0;
}
