/* guidance.c - live guidance_t for each calibration (calib.h, docs/plan.md).
   After every accepted sample: X's predicted sigma now (lib/plan.c's information model at the
   refined estimate, over the stored samples) and the best next station, with the sigma after
   it: among the plan's stations not yet visited when the calibration has a plan (mdqd --plan,
   plan: in the config), else among rotations of the current robot pose about the board
   centre.
   Four-axis calibrations (config dof: 4 or detected: the judge's four-axis solve) can only
   turn the tool about their one rotation axis: the candidates around the current pose are
   rotations about that axis through the board centre (x, y, z and the tool angle about that
   axis change, nothing else), plan stations that need a rotation about another axis are passed
   over, and the information model holds the unobservable length as measured (the configured
   measurement's sigma, at least GUIDE_4DOF_GAUGE_MM; that floor without one), so the sigmas
   are those of the observable part plus the measurement's. */
#define _POSIX_C_SOURCE 200809L
#include "calib.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <mdq_guidance_t.h>

#include "stations.h"

#define GUIDE_CHANNEL "MDQ_GUIDANCE" /* when cfg.ch_guidance is empty */
#define GUIDE_NOISE_ROT_RAD 0.0005   /* assumed noise without error bars (mdq-plan's default) */
#define GUIDE_NOISE_MM 0.05
#define GUIDE_MARGIN_PX 20.0
#define GUIDE_PI 3.14159265358979323846
#define GUIDE_4DOF_GAUGE_MM 0.01 /* four-axis: the measured length's least sigma in the model */

/* the board centre (mm) in the board frame; the origin for a camera without a board */
static void board_centre(const mdqd_camera *cam, double c[3])
{
    c[0] = c[1] = c[2] = 0.0;
    if (!cam->has_board) return;
    const mdq_board *b = &cam->board;
    double w = (b->cols * (1 + b->tag_spacing) - b->tag_spacing) * b->tag_size * 1000.0;
    double h = (b->rows * (1 + b->tag_spacing) - b->tag_spacing) * b->tag_size * 1000.0;
    c[0] = w / 2;
    c[1] = h / 2;
}

static void predict_c(mdq_setup setup, const double X[8], const double Y[8], const double E[8],
                      double C[8])
{
    double Xi[8], t[8], Ei[8];
    mdq_dq_conj(X, Xi);
    if (setup == MDQ_EYE_TO_HAND) {
        mdq_dq_mul(Xi, E, t);
    } else {
        mdq_dq_conj(E, Ei);
        mdq_dq_mul(Xi, Ei, t);
    }
    mdq_dq_mul(t, Y, C);
    mdq_dq_normalize(C, C);
}

/* the board's outer corners in front of the camera and inside the image with the margin */
static int in_view(const mdqd_camera *cam, const double C[8])
{
    double q[4], t[3];
    mdq_dq_rotation(C, q);
    mdq_dq_translation(C, t);
    if (!cam->has_board) return t[2] > 0;
    double c[3], pts[4][3], px[4][2], z[4], tm[3] = {t[0] / 1000, t[1] / 1000, t[2] / 1000};
    board_centre(cam, c);
    for (int k = 0; k < 4; k++) {
        pts[k][0] = (k & 1) ? 2 * c[0] / 1000 : 0;
        pts[k][1] = (k & 2) ? 2 * c[1] / 1000 : 0;
        pts[k][2] = 0;
    }
    if (mdq_board_project(&cam->K, q, tm, (const double(*)[3])pts, 4, px, z) != MDQ_BOARD_OK)
        return 0;
    for (int k = 0; k < 4; k++)
        if (!(z[k] > 0) || px[k][0] < GUIDE_MARGIN_PX ||
            px[k][0] > cam->K.width - GUIDE_MARGIN_PX || px[k][1] < GUIDE_MARGIN_PX ||
            px[k][1] > cam->K.height - GUIDE_MARGIN_PX)
            return 0;
    return 1;
}

/* Four-axis: 1 with the rotation axis (robot base frame) in a when calibration c's judge ran
   the four-axis solve (config dof: 4, or every rotation about one axis), else 0. */
static int four_axis(const mdqd_calib *c, double a[3])
{
    if (!c->judged || !c->j.four_axis || c->j.refine_status != MDQ_OK) return 0;
    memcpy(a, c->j.rr.rotation_axis, sizeof(double) * 3);
    return a[0] * a[0] + a[1] * a[1] + a[2] * a[2] > 0.5;
}

/* Four-axis: the sigma (mm) of the measurement configured for calibration c (fix_axis_sigma_mm,
   touch_sigma_mm), at least GUIDE_4DOF_GAUGE_MM; that floor when none is configured. */
static double gauge_sigma_mm(const mdqd_cal *d, const mdqd_calib *c)
{
    const mdqd_config *cfg = &d->core->cfg;
    double s = 0.0;
    for (int i = 0; i < cfg->ncameras; i++)
        if (cfg->cameras[i].group == c->group &&
            strcmp(cfg->cameras[i].name, d->core->cameras[c->camera].name) == 0 &&
            cfg->cameras[i].gauge.fix != MDQ_REFINE_FIX_NONE)
            s = cfg->cameras[i].gauge.sigma;
    return s > GUIDE_4DOF_GAUGE_MM ? s : GUIDE_4DOF_GAUGE_MM;
}

/* Four-axis: the unobservable length as a measurement of sigma sigma_mm in I's
   rho_x block (X = X exp(xi): t_X moves by R_X rho_x), along v = R_X^T d; d is the rotation
   axis (eye-to-hand, base frame) or the tool axis (eye-in-hand, ee frame). */
static void gauge_4dof(const mdqd_calib *c, const double X[8], double sigma_mm, double *I)
{
    double q[4], qc[4], v[3], w = 1.0 / (sigma_mm * sigma_mm);
    const double *d = c->setup == MDQ_EYE_IN_HAND ? c->j.tool_axis : c->j.rr.rotation_axis;
    mdq_dq_rotation(X, q);
    mdq_q_conj(q, qc);
    mdq_q_rotate(qc, d, v);
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < 3; k++) I[MDQ_PLAN_NP * (3 + i) + 3 + k] += w * v[i] * v[k];
}

/* ------------------------------------------------------------- the plan ---- */

/* the stations CSV reader is drivers/plan/stations.c (shared with mdq-sim --stations) */
int mdqd_plan_load(mdqd_cal *d, int k, const char *path, char *err, size_t errlen)
{
    mdqd_calib *c = &d->calib[k];
    const char *cam = d->core->cameras[c->camera].name, *why;
    int n, ln;
    mdq_stations_status st = mdq_stations_read_csv(path, d->plan[k], d->plan_station[k],
                                                   MDQD_MAX_PLAN, &n, &ln, &why);
    if (st == MDQ_STATIONS_E_OPEN) {
        snprintf(err, errlen, "%s: cannot open plan (camera %s group %d)", path, cam, c->group);
        return -1;
    }
    if (st == MDQ_STATIONS_E_FULL) why = "more stations than MDQD_MAX_PLAN (256)";
    if (st != MDQ_STATIONS_OK) {
        if (ln) snprintf(err, errlen, "%s:%d: plan: %s", path, ln, why);
        else snprintf(err, errlen, "%s: plan: %s", path, why);
        return -1;
    }
    memset(d->plan_done[k], 0, (size_t)n);
    c->plan_n = n;
    c->plan_visited = 0;
    return 0;
}

void mdqd_plan_visit(mdqd_cal *d, int k, const double robot[8])
{
    mdqd_calib *c = &d->calib[k];
    double tol_mm = d->core->cfg.plan_tol_mm > 0 ? d->core->cfg.plan_tol_mm : MDQD_PLAN_TOL_MM;
    double tol_deg = d->core->cfg.plan_tol_deg > 0 ? d->core->cfg.plan_tol_deg : MDQD_PLAN_TOL_DEG;
    for (int i = 0; i < c->plan_n; i++) {
        double dt, dr;
        if (d->plan_done[k][i] || mdq_pair_pose_distance(robot, d->plan[k][i], &dt, &dr) != MDQ_OK)
            continue;
        if (dt <= tol_mm && dr * 180.0 / GUIDE_PI <= tol_deg) {
            d->plan_done[k][i] = 1;
            c->plan_visited++;
        }
    }
}

/* The rotation from the current pose E to the station S, in the base frame:
   q_S q_E* = exp(angle/2 axis) with angle in [0, pi]. */
static void rotation_to(const double E[8], const double S[8], double axis[3], double *angle)
{
    double qe[4], qs[4], qi[4], qr[4];
    mdq_dq_rotation(E, qe);
    mdq_dq_rotation(S, qs);
    mdq_q_conj(qe, qi);
    mdq_q_mul(qs, qi, qr);
    if (mdq_q_axis_angle(qr, axis, angle) != MDQ_OK || *angle < 1e-12) {
        axis[0] = axis[1] = axis[2] = 0;
        *angle = 0;
    }
}

/* Four-axis: 1 when the rotation from the current pose E to the station S is about the
   axis a (its part about any other axis within the plan's visit tolerance in degrees). */
static int about_axis(const mdqd_cal *d, const double E[8], const double S[8], const double a[3])
{
    double axis[3], angle,
        tol_deg = d->core->cfg.plan_tol_deg > 0 ? d->core->cfg.plan_tol_deg : MDQD_PLAN_TOL_DEG;
    rotation_to(E, S, axis, &angle);
    if (angle == 0) return 1;
    double v[3] = {axis[0] * sin(angle / 2), axis[1] * sin(angle / 2), axis[2] * sin(angle / 2)};
    double along = v[0] * a[0] + v[1] * a[1] + v[2] * a[2], off2 = 0;
    for (int i = 0; i < 3; i++) off2 += (v[i] - along * a[i]) * (v[i] - along * a[i]);
    /* the swing (the rotation left after the twist about a) is 2 asin of |v's part off a| */
    return 2 * asin(fmin(1.0, sqrt(off2))) * 180.0 / GUIDE_PI <= tol_deg;
}

/* The message's fields before any station is picked: no sigma, no next station, the
   noise the calibration estimated (else the defaults). */
static void guidance_init(const mdqd_cal *d, int k, int64_t utime, mdq_guidance_t *m)
{
    static const double zero8[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    static const double no_axis[3] = {0, 0, 0};
    const mdqd_calib *c = &d->calib[k];
    memset(m, 0, sizeof *m);
    m->utime = utime;
    m->camera = (char *)d->core->cameras[c->camera].name;
    m->group = (int16_t)c->group;
    m->setup = (char *)mdq_setup_name(c->setup);
    m->samples = c->samples > INT32_MAX ? INT32_MAX : (int32_t)c->samples;
    m->sigma_rotation_rad = m->sigma_translation_mm = -1;
    m->next_sigma_rotation_rad = m->next_sigma_translation_mm = -1;
    m->next_source = (char *)"none";
    memcpy(m->rotate_axis, no_axis, sizeof m->rotate_axis);
    memcpy(m->next_robot_dq, zero8, sizeof m->next_robot_dq);
    m->noise_rotation_rad = GUIDE_NOISE_ROT_RAD;
    m->noise_translation_mm = GUIDE_NOISE_MM;
    if (c->have_refined && c->rres.sigma_valid && c->rres.noise_rotation_rad > 0 &&
        c->rres.noise_translation > 0) {
        m->noise_estimated = 1;
        m->noise_rotation_rad = c->rres.noise_rotation_rad;
        m->noise_translation_mm = c->rres.noise_translation;
    }
}

/* The information of the stored subset (I) and the sigma it gives now: 1 when known. */
static int sigma_now(const mdqd_cal *d, const mdqd_calib *c, mdq_guidance_t *m,
                     double I[MDQ_PLAN_NP * MDQ_PLAN_NP])
{
    mdq_plan_sigma now;
    if (!c->have_refined) return 0;
    memset(I, 0, sizeof(double) * MDQ_PLAN_NP * MDQ_PLAN_NP);
    for (int32_t i = 0; i < c->rbuf.n; i++)
        mdq_plan_info_add(c->rbuf.samples[i].T_cam_target, m->noise_rotation_rad,
                          m->noise_translation_mm, I);
    double a[3];
    if (four_axis(c, a)) gauge_4dof(c, c->rres.X, gauge_sigma_mm(d, c), I);
    if (mdq_plan_x_sigma(I, &now) != MDQ_OK) return 0;
    m->sigma_rotation_rad = now.sigma_rotation_rad;
    m->sigma_translation_mm = now.sigma_translation;
    return 1;
}

/* The sigma after adding a sample with camera pose C to I, if C is in view and better
   than *best (then *best and *after are updated): 1, else 0. */
static int better(const mdqd_camera *cam, const double C[8], const mdq_guidance_t *m,
                  const double *I, double *best, mdq_plan_sigma *after)
{
    double I2[MDQ_PLAN_NP * MDQ_PLAN_NP];
    if (!in_view(cam, C)) return 0;
    memcpy(I2, I, sizeof I2);
    if (mdq_plan_info_add(C, m->noise_rotation_rad, m->noise_translation_mm, I2) != MDQ_OK ||
        mdq_plan_x_sigma(I2, after) != MDQ_OK || !(after->logdet_info_X > *best))
        return 0;
    *best = after->logdet_info_X;
    return 1;
}

/* The plan's remaining stations: the most informative one in view, else the first. */
static void pick_plan(const mdqd_cal *d, int k, int have_now, const double *I, mdq_guidance_t *m)
{
    const mdqd_calib *c = &d->calib[k];
    const mdqd_camera *cam = &d->core->cameras[c->camera];
    double best = -HUGE_VAL, a[3];
    int pick = -1, first = -1, four = four_axis(c, a) && d->core->have_latest[c->group];
    int passed = 0; /* four-axis: stations it cannot reach from the current pose */
    for (int i = 0; i < c->plan_n; i++) {
        if (d->plan_done[k][i]) continue;
        if (four && !about_axis(d, d->core->latest[c->group], d->plan[k][i], a)) {
            passed++;
            continue;
        }
        if (first < 0) first = i;
        if (!have_now) break;
        double C[8];
        mdq_plan_sigma after;
        predict_c(c->setup, c->rres.X, c->rres.Y, d->plan[k][i], C);
        if (!better(cam, C, m, I, &best, &after)) continue;
        pick = i;
        m->next_sigma_rotation_rad = after.sigma_rotation_rad;
        m->next_sigma_translation_mm = after.sigma_translation;
    }
    if (pick < 0) pick = first;
    if (pick < 0) {
        m->next_source = (char *)(passed ? "none" : "plan-complete");
        return;
    }
    m->next_source = (char *)"plan";
    m->next_station = d->plan_station[k][pick];
    mdq_dq_canonical(d->plan[k][pick], m->next_robot_dq);
    if (d->core->have_latest[c->group])
        rotation_to(d->core->latest[c->group], d->plan[k][pick], m->rotate_axis,
                    &m->rotate_angle_rad);
}

/* Without a plan: the best of +-15, +-30 degree rotations of the flange about the board
   centre around each base axis, from the newest robot pose E. */
static void pick_around(const mdqd_cal *d, int k, const double E[8], const double *I,
                        mdq_guidance_t *m)
{
    const mdqd_calib *c = &d->calib[k];
    const mdqd_camera *cam = &d->core->cameras[c->camera];
    const double *X = c->rres.X, *Y = c->rres.Y;
    double cb[3], p[3], EY[8], qb[4], tb[3];
    board_centre(cam, cb);
    if (c->setup == MDQ_EYE_TO_HAND) mdq_dq_mul(E, Y, EY); /* board in the base */
    else memcpy(EY, Y, sizeof EY);
    mdq_dq_rotation(EY, qb);
    mdq_dq_translation(EY, tb);
    mdq_q_rotate(qb, cb, p);
    for (int a = 0; a < 3; a++) p[a] += tb[a];
    double best = -HUGE_VAL, a4[3];
    static const double angles_deg[4] = {-30, -15, 15, 30};
    int four = four_axis(c, a4); /* four-axis: about its rotation axis only */
    for (int ax = 0; ax < (four ? 1 : 3); ax++)
        for (int s = 0; s < 4; s++) {
            /* E' = T(p) R T(-p) E: rotate the flange about the board centre */
            double axis[3] = {0, 0, 0}, q[4], pr[3], T[8], Ec[8], C[8];
            axis[ax] = 1;
            if (four) memcpy(axis, a4, sizeof axis);
            double ang = angles_deg[s] * GUIDE_PI / 180.0;
            mdq_q_from_axis_angle(axis, ang, q);
            mdq_q_rotate(q, p, pr);
            double tt[3] = {p[0] - pr[0], p[1] - pr[1], p[2] - pr[2]};
            mdq_dq_from_qt(q, tt, T);
            mdq_dq_mul(T, E, Ec);
            predict_c(c->setup, X, Y, Ec, C);
            mdq_plan_sigma after;
            if (!better(cam, C, m, I, &best, &after)) continue;
            memcpy(m->rotate_axis, axis, sizeof m->rotate_axis);
            m->rotate_angle_rad = ang;
            mdq_dq_canonical(Ec, m->next_robot_dq);
            m->next_sigma_rotation_rad = after.sigma_rotation_rad;
            m->next_sigma_translation_mm = after.sigma_translation;
            m->next_source = (char *)"around-current";
        }
}

void mdqd_guidance_publish(mdqd_cal *d, int k, int64_t utime)
{
    if (!d->core->pub) return;
    const mdqd_calib *c = &d->calib[k];
    mdq_guidance_t m;
    guidance_init(d, k, utime, &m);
    double I[MDQ_PLAN_NP * MDQ_PLAN_NP];
    int have_now = sigma_now(d, c, &m, I);
    m.plan_stations = c->plan_n;
    m.plan_visited = c->plan_visited;
    if (c->plan_n > 0) pick_plan(d, k, have_now, I, &m);
    else if (have_now && d->core->have_latest[c->group])
        pick_around(d, k, d->core->latest[c->group], I, &m);
    mdq_guidance_t_publish(
        d->core->pub, d->core->cfg.ch_guidance[0] ? d->core->cfg.ch_guidance : GUIDE_CHANNEL, &m);
}
