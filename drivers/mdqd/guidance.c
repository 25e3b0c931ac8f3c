/* guidance.c - live guidance_t for each calibration (issue 13; mdqd.h, docs/plan.md).
   After an accepted sample with a refined estimate: X's predicted sigma now (lib/plan.c's
   information model at the estimate, over the stored samples), and the best next station among
   rotations of the current robot pose about the board centre, with the sigma after it. */
#include "mdqd.h"

#include <math.h>
#include <string.h>

#include <mdq_guidance_t.h>

#define GUIDE_CHANNEL "MDQ_GUIDANCE"
#define GUIDE_NOISE_ROT_RAD 0.0005   /* assumed noise without error bars (mdq-plan's default) */
#define GUIDE_NOISE_MM 0.05
#define GUIDE_MARGIN_PX 20.0
#define GUIDE_PI 3.14159265358979323846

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
        if (!(z[k] > 0) || px[k][0] < GUIDE_MARGIN_PX || px[k][0] > cam->K.width - GUIDE_MARGIN_PX ||
            px[k][1] < GUIDE_MARGIN_PX || px[k][1] > cam->K.height - GUIDE_MARGIN_PX)
            return 0;
    return 1;
}

void mdqd_guidance_publish(mdqd *d, int k, int64_t utime)
{
    static const double zero8[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    static const double no_axis[3] = {0, 0, 0};
    if (!d->pub) return;
    const mdqd_calib *c = &d->calib[k];
    const mdqd_camera *cam = &d->cameras[c->camera];
    mdq_guidance_t m;
    memset(&m, 0, sizeof m);
    m.utime = utime;
    m.camera = (char *)cam->name;
    m.group = (int16_t)c->group;
    m.setup = (char *)mdq_setup_name(c->setup);
    m.samples = c->samples > INT32_MAX ? INT32_MAX : (int32_t)c->samples;
    m.sigma_rotation_rad = m.sigma_translation_mm = -1;
    m.next_sigma_rotation_rad = m.next_sigma_translation_mm = -1;
    m.next_source = (char *)"none";
    memcpy(m.rotate_axis, no_axis, sizeof m.rotate_axis);
    memcpy(m.next_robot_dq, zero8, sizeof m.next_robot_dq);
    m.noise_rotation_rad = GUIDE_NOISE_ROT_RAD;
    m.noise_translation_mm = GUIDE_NOISE_MM;
    if (c->have_refined && c->rres.sigma_valid && c->rres.noise_rotation_rad > 0 &&
        c->rres.noise_translation > 0) {
        m.noise_estimated = 1;
        m.noise_rotation_rad = c->rres.noise_rotation_rad;
        m.noise_translation_mm = c->rres.noise_translation;
    }
    double I[MDQ_PLAN_NP * MDQ_PLAN_NP];
    mdq_plan_sigma now;
    int have_now = 0;
    if (c->have_refined) {
        memset(I, 0, sizeof I);
        for (int32_t i = 0; i < c->rbuf.n; i++)
            mdq_plan_info_add(c->rbuf.samples[i].T_cam_target, m.noise_rotation_rad,
                              m.noise_translation_mm, I);
        if (mdq_plan_x_sigma(I, &now) == MDQ_OK) {
            have_now = 1;
            m.sigma_rotation_rad = now.sigma_rotation_rad;
            m.sigma_translation_mm = now.sigma_translation;
        }
    }
    const mdqd_robot_ring *rr = &d->robot[c->group];
    if (have_now && rr->have_latest) {
        const double *E = rr->latest, *X = c->rres.X, *Y = c->rres.Y;
        double cb[3], p[3], EY[8], qb[4], tb[3];
        board_centre(cam, cb);
        if (c->setup == MDQ_EYE_TO_HAND) mdq_dq_mul(E, Y, EY);   /* board in the base */
        else memcpy(EY, Y, sizeof EY);
        mdq_dq_rotation(EY, qb);
        mdq_dq_translation(EY, tb);
        mdq_q_rotate(qb, cb, p);
        for (int a = 0; a < 3; a++) p[a] += tb[a];
        double best = -HUGE_VAL;
        static const double angles_deg[4] = {-30, -15, 15, 30};
        for (int ax = 0; ax < 3; ax++)
            for (int s = 0; s < 4; s++) {
                /* E' = T(p) R T(-p) E: rotate the flange about the board centre */
                double axis[3] = {0, 0, 0}, q[4], pr[3], T[8], Ec[8], C[8], I2[MDQ_PLAN_NP * MDQ_PLAN_NP];
                axis[ax] = 1;
                double ang = angles_deg[s] * GUIDE_PI / 180.0;
                mdq_q_from_axis_angle(axis, ang, q);
                mdq_q_rotate(q, p, pr);
                double tt[3] = {p[0] - pr[0], p[1] - pr[1], p[2] - pr[2]};
                mdq_dq_from_qt(q, tt, T);
                mdq_dq_mul(T, E, Ec);
                predict_c(c->setup, X, Y, Ec, C);
                if (!in_view(cam, C)) continue;
                memcpy(I2, I, sizeof I2);
                mdq_plan_sigma after;
                if (mdq_plan_info_add(C, m.noise_rotation_rad, m.noise_translation_mm, I2) != MDQ_OK ||
                    mdq_plan_x_sigma(I2, &after) != MDQ_OK || !(after.logdet_info_X > best))
                    continue;
                best = after.logdet_info_X;
                memcpy(m.rotate_axis, axis, sizeof m.rotate_axis);
                m.rotate_angle_rad = ang;
                mdq_dq_canonical(Ec, m.next_robot_dq);
                m.next_sigma_rotation_rad = after.sigma_rotation_rad;
                m.next_sigma_translation_mm = after.sigma_translation;
                m.next_source = (char *)"around-current";
            }
    }
    mdq_guidance_t_publish(d->pub, GUIDE_CHANNEL, &m);
}
