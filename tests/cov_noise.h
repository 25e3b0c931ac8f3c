/* cov_noise.h - a camera pose perturbed by noise drawn from a stated 6x6 covariance, in
 * mdq-detect's convention (rotation x y z rad, then translation x y z; R_C <- Exp(dtheta) R_C,
 * t_C <- t_C + dt, both in the camera frame). Shared by tests/test_refine_weighted.c and
 * bench/weighted_bench.c; no CMocka, no RNG of its own: the caller passes six standard normal
 * draws z, so each keeps its own generator and sequence. */
#ifndef MDQ_TESTS_COV_NOISE_H
#define MDQ_TESTS_COV_NOISE_H

#include <math.h>

#include "mdq.h"

/* C <- C perturbed by n = L z, L the Cholesky factor of S (row-major 6x6). 0, or -1 when S is
   not positive definite or the pose cannot be rebuilt (C unchanged then). */
static int cov_noise_apply(const double S[36], const double z[6], double C[8])
{
    double L[36] = {0}, n[6] = {0};
    for (int j = 0; j < 6; j++) {
        double a = S[7 * j];
        for (int k = 0; k < j; k++) a -= L[6 * j + k] * L[6 * j + k];
        if (!(a > 0.0)) return -1;
        L[7 * j] = sqrt(a);
        for (int i = j + 1; i < 6; i++) {
            double b = S[6 * i + j];
            for (int k = 0; k < j; k++) b -= L[6 * i + k] * L[6 * j + k];
            L[6 * i + j] = b / L[7 * j];
        }
    }
    for (int i = 0; i < 6; i++)
        for (int k = 0; k <= i; k++) n[i] += L[6 * i + k] * z[k];
    double th = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]), zt[3] = {0, 0, 0};
    double D[8], y[8], q[4], t[3], Cn[8];
    if (mdq_q_from_axis_angle(n, th, q) != MDQ_OK || mdq_dq_from_qt(q, zt, D) != MDQ_OK ||
        mdq_dq_mul(D, C, y) != MDQ_OK || mdq_dq_rotation(y, q) != MDQ_OK ||
        mdq_dq_translation(C, t) != MDQ_OK)
        return -1;
    for (int k = 0; k < 3; k++) t[k] += n[3 + k];
    if (mdq_dq_from_qt(q, t, Cn) != MDQ_OK) return -1;
    for (int k = 0; k < 8; k++) C[k] = Cn[k];
    return 0;
}

#endif
