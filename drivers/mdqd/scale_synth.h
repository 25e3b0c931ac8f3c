/* scale_synth.h - a long synthetic eye-to-hand session for bench_ingest and the scale tests:
 * truth X = T_robot_cam, Y = T_ee_target, robot poses spread over +-50 deg and
 * +-300 mm, camera poses C = X^-1 E Y with per-axis Gaussian noise in the camera's own frame
 * (right perturbation: rotation noise_rad, translation noise_mm). Fixed-seed xorshift: the
 * same seed gives the same session. Header-only, static. */
#ifndef MDQD_SCALE_SYNTH_H
#define MDQD_SCALE_SYNTH_H

#include <math.h>
#include <stdint.h>

#include "mdq.h"

typedef struct {
    uint64_t s;
    double X[8], Y[8], Xinv[8];
    double noise_rad, noise_mm;
} mdqd_synth;

static double mdqd_synth_u(mdqd_synth *g) /* [0, 1) */
{
    g->s ^= g->s << 13;
    g->s ^= g->s >> 7;
    g->s ^= g->s << 17;
    return (double)(g->s >> 11) / 9007199254740992.0;
}

static double mdqd_synth_gauss(mdqd_synth *g)
{
    double u = mdqd_synth_u(g) + 1e-300, v = mdqd_synth_u(g);
    return sqrt(-2.0 * log(u)) * cos(6.283185307179586 * v);
}

/* pose from a rotation vector (rad) and a translation (mm) */
static void mdqd_synth_pose(const double w[3], const double t[3], double x[8])
{
    double th = sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]), q[4] = {1, 0, 0, 0};
    if (th > 0) {
        double s = sin(th / 2) / th;
        q[0] = cos(th / 2); q[1] = w[0] * s; q[2] = w[1] * s; q[3] = w[2] * s;
    }
    mdq_dq_from_qt(q, t, x);
}

static void mdqd_synth_init(mdqd_synth *g, uint64_t seed, double noise_rad, double noise_mm)
{
    g->s = seed ? seed : 88172645463325252ull;
    g->noise_rad = noise_rad;
    g->noise_mm = noise_mm;
    const double wx[3] = {0.3, -1.2, 0.5}, tx[3] = {1200.0, -300.0, 800.0};
    const double wy[3] = {-0.4, 0.2, 0.9}, ty[3] = {20.0, 40.0, 120.0};
    mdqd_synth_pose(wx, tx, g->X);
    mdqd_synth_pose(wy, ty, g->Y);
    mdq_dq_inv(g->X, g->Xinv);
}

/* The next sample: robot T_robot_ee and measured T_cam_target. */
static void mdqd_synth_next(mdqd_synth *g, double robot[8], double target[8])
{
    double w[3], t[3], c[8], e[8], n[8];
    for (int i = 0; i < 3; i++) w[i] = (2 * mdqd_synth_u(g) - 1) * 0.5;
    t[0] = 600 + 300 * (2 * mdqd_synth_u(g) - 1);
    t[1] = 300 * (2 * mdqd_synth_u(g) - 1);
    t[2] = 500 + 300 * (2 * mdqd_synth_u(g) - 1);
    mdqd_synth_pose(w, t, robot);
    mdq_dq_mul(g->Xinv, robot, e);
    mdq_dq_mul(e, g->Y, c);
    for (int i = 0; i < 3; i++) w[i] = g->noise_rad * mdqd_synth_gauss(g);
    for (int i = 0; i < 3; i++) t[i] = g->noise_mm * mdqd_synth_gauss(g);
    mdqd_synth_pose(w, t, n);
    mdq_dq_mul(c, n, e);
    mdq_dq_normalize(e, target);
}

/* Rotation (rad) and translation (mm) distance between two poses. */
static void mdqd_synth_error(const double a[8], const double b[8], double *rot, double *mm)
{
    double ai[8], d[8], t[3], ang;
    mdq_dq_inv(a, ai);
    mdq_dq_mul(ai, b, d);
    mdq_dq_rotation_angle(d, &ang);
    *rot = fabs(ang);
    double ta[3], tb[3];
    mdq_dq_translation(a, ta);
    mdq_dq_translation(b, tb);
    for (int i = 0; i < 3; i++) t[i] = ta[i] - tb[i];
    *mm = sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
}

#endif /* MDQD_SCALE_SYNTH_H */
