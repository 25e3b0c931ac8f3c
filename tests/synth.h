/* synth.h - synthetic hand-eye fixtures shared by the CMocka tests (include after cmocka.h).
 * A fixed-seed xorshift generator (define SYNTH_SEED before including to change it), random
 * axes and poses, and the camera side of a sample through a true X and Y (chains in mdq.h). */
#ifndef MDQ_TEST_SYNTH_H
#define MDQ_TEST_SYNTH_H

#include <math.h>
#include <stdint.h>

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

#endif /* MDQ_TEST_SYNTH_H */
