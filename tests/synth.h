/* synth.h - synthetic hand-eye fixtures shared by the CMocka tests (include after cmocka.h).
 * A fixed-seed xorshift generator (define SYNTH_SEED before including to change it), random
 * axes and poses, and the camera side of a sample through a true X and Y (chains in mdq.h). */
#ifndef MDQ_TEST_SYNTH_H
#define MDQ_TEST_SYNTH_H

#include <math.h>
#include <stdint.h>
#include <string.h>

#include "mdq.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif
#ifndef SYNTH_SEED
#define SYNTH_SEED 88172645463325252ull
#endif

static uint64_t rng_state = SYNTH_SEED;
static double urand(void) /* [0, 1) */
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return (double)(rng_state >> 11) / 9007199254740992.0;
}
static double srand1(void) { return 2.0 * urand() - 1.0; }
static double gauss(void)
{
    double u = urand() + 1e-300, v = urand();
    return sqrt(-2.0 * log(u)) * cos(2.0 * M_PI * v);
}

static void rand_axis(double a[3])
{
    double n;
    do {
        a[0] = srand1(); a[1] = srand1(); a[2] = srand1();
        n = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    } while (n < 0.1 || n > 1.0);
    a[0] /= n; a[1] /= n; a[2] /= n;
}

static void pose(const double axis[3], double angle, const double t[3], double x[8])
{
    double q[4];
    assert_int_equal(mdq_q_from_axis_angle(axis, angle, q), MDQ_OK);
    assert_int_equal(mdq_dq_from_qt(q, t, x), MDQ_OK);
}

static void rand_pose(double max_angle, double max_t, double x[8])
{
    double a[3], t[3] = {max_t * srand1(), max_t * srand1(), max_t * srand1()};
    rand_axis(a);
    pose(a, max_angle * urand(), t, x);
}

static void mul(const double a[8], const double b[8], double c[8])
{
    assert_int_equal(mdq_dq_mul(a, b, c), MDQ_OK);
}
static void inv(const double a[8], double c[8]) { assert_int_equal(mdq_dq_inv(a, c), MDQ_OK); }

/* Camera side through the true X, Y: eye-to-hand C = X^-1 E Y, eye-in-hand C = X^-1 E^-1 Y. */
static void camera_of(mdq_setup setup, const double X[8], const double Y[8],
                      const double E[8], double C[8])
{
    double xi[8], t[8], ei[8];
    inv(X, xi);
    if (setup == MDQ_EYE_TO_HAND) {
        mul(xi, E, t);
    } else {
        inv(E, ei);
        mul(xi, ei, t);
    }
    mul(t, Y, C);
}

/* C <- C (Exp(n_r), 0), then t <- t + n_t: per-axis Gaussian noise sr (rad), st (unit). */
static inline void add_noise(double C[8], double sr, double st)
{
    double w[3] = {sr * gauss(), sr * gauss(), sr * gauss()}, z[3] = {0, 0, 0}, n[8], y[8];
    double th = sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]), q[4], t[3];
    if (th > 0.0) {
        pose(w, th, z, n);
        mul(C, n, y);
    } else {
        memcpy(y, C, sizeof y);
    }
    mdq_dq_rotation(y, q);
    mdq_dq_translation(y, t);
    for (int k = 0; k < 3; k++) t[k] += st * gauss();
    assert_int_equal(mdq_dq_from_qt(q, t, C), MDQ_OK);
}

/* Gross corruption: rotate by `ang` about a random axis and shift by `dist`. */
static inline void corrupt(double C[8], double ang, double dist)
{
    double a[3], d[3], z[3] = {0, 0, 0}, n[8], y[8], q[4], t[3];
    rand_axis(a);
    rand_axis(d);
    pose(a, ang, z, n);
    mul(C, n, y);
    mdq_dq_rotation(y, q);
    mdq_dq_translation(y, t);
    for (int k = 0; k < 3; k++) t[k] += dist * d[k];
    assert_int_equal(mdq_dq_from_qt(q, t, C), MDQ_OK);
}

/* Rotation (rad, angle of a^-1 b) and translation (|t_b - t_a|) error between two poses. */
static inline void pose_error(const double a[8], const double b[8], double *rot, double *trans)
{
    double ai[8], d[8], ta[3], tb[3];
    inv(a, ai);
    mul(ai, b, d);
    assert_int_equal(mdq_dq_rotation_angle(d, rot), MDQ_OK);
    mdq_dq_translation(a, ta);
    mdq_dq_translation(b, tb);
    *trans = sqrt((ta[0] - tb[0]) * (ta[0] - tb[0]) + (ta[1] - tb[1]) * (ta[1] - tb[1]) +
                  (ta[2] - tb[2]) * (ta[2] - tb[2]));
}

#endif /* MDQ_TEST_SYNTH_H */
