/* mdq_internal.h - what the .c files of lib/ share and nothing else. Internal: not installed,
   not part of the API in mdq.h; may change with any commit.

   1. The small kernels every module uses (3x3 and 4-vector algebra, SO(3), the Cholesky
      factorisation): static functions, one copy of the code, each file compiles its own.
      Matrices row-major; quaternions {w, x, y, z}, Hamilton. No output may alias an input
      unless the comment says so.
   2. What the files of one module share (handeye*.c, refine*.c): types, constants and
      functions prefixed mdq_i_, hidden from the shared library. */
#ifndef MDQ_INTERNAL_H
#define MDQ_INTERNAL_H

#include "mdq.h"

#include <math.h>
#include <string.h>

#if defined(__GNUC__)
/* Keeps a helper's arrays in its own frame, off the stack of its caller's other calls (the
   stack budget, docs/embedded.md); a no-op for compilers without the attribute. */
#define MDQ_NOINLINE __attribute__((noinline))
#define MDQ_UNUSED   __attribute__((unused))
#define MDQ_HIDDEN   __attribute__((visibility("hidden")))
#else
#define MDQ_NOINLINE
#define MDQ_UNUSED
#define MDQ_HIDDEN
#endif

/* ---------------------------------------------------------- 3x3, 4-vectors -- */

static MDQ_UNUSED double dot3(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static MDQ_UNUSED double dot4(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
}

static MDQ_UNUSED void mm3(const double *a, const double *b, double *c) /* c = a b */
{
    for (int r = 0; r < 3; r++)
        for (int k = 0; k < 3; k++)
            c[3 * r + k] = a[3 * r] * b[k] + a[3 * r + 1] * b[3 + k] + a[3 * r + 2] * b[6 + k];
}

static MDQ_UNUSED void mtm3(const double *a, const double *b, double *c) /* c = a^T b */
{
    for (int r = 0; r < 3; r++)
        for (int k = 0; k < 3; k++)
            c[3 * r + k] = a[r] * b[k] + a[3 + r] * b[3 + k] + a[6 + r] * b[6 + k];
}

static MDQ_UNUSED void mv3(const double *a, const double *v, double *o) /* o = a v */
{
    for (int r = 0; r < 3; r++) o[r] = a[3 * r] * v[0] + a[3 * r + 1] * v[1] + a[3 * r + 2] * v[2];
}

static MDQ_UNUSED void mtv3(const double *a, const double *v, double *o) /* o = a^T v */
{
    for (int r = 0; r < 3; r++) o[r] = a[r] * v[0] + a[3 + r] * v[1] + a[6 + r] * v[2];
}

/* 1 when the n entries of v are finite. */
static MDQ_UNUSED int finite_n(const double *v, int n)
{
    for (int i = 0; i < n; i++)
        if (!isfinite(v[i])) return 0;
    return 1;
}

/* ------------------------------------------------------------ quaternions -- */

/* d = a b = (a0 b0 - a.b, a0 b + b0 a + a x b); d may alias a or b. */
static MDQ_UNUSED void qmul(const double *a, const double *b, double *d)
{
    double w = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
    double x = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
    double y = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
    double z = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
    d[0] = w; d[1] = x; d[2] = y; d[3] = z;
}

/* R(q) = I + 2w[v]x + 2[v]x^2 for unit q. */
static MDQ_UNUSED void q_to_R(const double *q, double *R)
{
    double w = q[0], x = q[1], y = q[2], z = q[3];
    R[0] = 1 - 2 * (y * y + z * z); R[1] = 2 * (x * y - w * z);     R[2] = 2 * (x * z + w * y);
    R[3] = 2 * (x * y + w * z);     R[4] = 1 - 2 * (x * x + z * z); R[5] = 2 * (y * z - w * x);
    R[6] = 2 * (x * z - w * y);     R[7] = 2 * (y * z + w * x);     R[8] = 1 - 2 * (x * x + y * y);
}

/* Unit quaternion {w,x,y,z}, w >= 0, of a rotation matrix (Shepperd: largest pivot). */
static MDQ_UNUSED void R_to_q(const double *R, double *q)
{
    double tr = R[0] + R[4] + R[8], s;
    if (tr >= R[0] && tr >= R[4] && tr >= R[8]) {
        s = 2.0 * sqrt(1.0 + tr);
        q[0] = 0.25 * s; q[1] = (R[7] - R[5]) / s; q[2] = (R[2] - R[6]) / s; q[3] = (R[3] - R[1]) / s;
    } else if (R[0] >= R[4] && R[0] >= R[8]) {
        s = 2.0 * sqrt(1.0 + R[0] - R[4] - R[8]);
        q[0] = (R[7] - R[5]) / s; q[1] = 0.25 * s; q[2] = (R[1] + R[3]) / s; q[3] = (R[2] + R[6]) / s;
    } else if (R[4] >= R[8]) {
        s = 2.0 * sqrt(1.0 + R[4] - R[0] - R[8]);
        q[0] = (R[2] - R[6]) / s; q[1] = (R[1] + R[3]) / s; q[2] = 0.25 * s; q[3] = (R[5] + R[7]) / s;
    } else {
        s = 2.0 * sqrt(1.0 + R[8] - R[0] - R[4]);
        q[0] = (R[3] - R[1]) / s; q[1] = (R[2] + R[6]) / s; q[2] = (R[5] + R[7]) / s; q[3] = 0.25 * s;
    }
    double n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (q[0] < 0.0) n = -n;
    for (int i = 0; i < 4; i++) q[i] /= n;
}

/* ------------------------------------------------------------------ SO(3) -- */

/* w = Log(R) in rad via the quaternion: theta = 2 atan2(|v|, qw), qw >= 0. */
static MDQ_UNUSED void so3_log(const double *R, double *w)
{
    double q[4];
    R_to_q(R, q);
    double vn = sqrt(q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    double f = vn < 1e-12 ? 2.0 / q[0] : 2.0 * atan2(vn, q[0]) / vn;
    w[0] = f * q[1]; w[1] = f * q[2]; w[2] = f * q[3];
}

/* R = Exp(w) through the quaternion (exactly orthonormal). */
static MDQ_UNUSED void so3_exp(const double *w, double *R)
{
    double th = sqrt(dot3(w, w)), q[4], s;
    s = th < 1e-12 ? 0.5 : sin(0.5 * th) / th;
    q[0] = cos(0.5 * th); q[1] = s * w[0]; q[2] = s * w[1]; q[3] = s * w[2];
    q_to_R(q, R);
}

/* ------------------------------------------------------------- Cholesky -- */

/* A = L L^T in place (L in the lower triangle), n x n row-major; 0 when A is not positive
   definite. Out of line: a caller's frame does not grow by its loops (the stack budget). */
static MDQ_UNUSED MDQ_NOINLINE int mdq_chol(double *A, int n)
{
    for (int j = 0; j < n; j++) {
        double d = A[n * j + j];
        for (int k = 0; k < j; k++) d -= A[n * j + k] * A[n * j + k];
        if (!(d > 0.0)) return 0;
        d = sqrt(d);
        A[n * j + j] = d;
        for (int i = j + 1; i < n; i++) {
            double s = A[n * i + j];
            for (int k = 0; k < j; k++) s -= A[n * i + k] * A[n * j + k];
            A[n * i + j] = s / d;
        }
    }
    return 1;
}

/* b <- (L L^T)^-1 b, L from mdq_chol. */
static MDQ_UNUSED void mdq_chol_solve(const double *L, int n, double *b)
{
    for (int i = 0; i < n; i++) {
        for (int k = 0; k < i; k++) b[i] -= L[n * i + k] * b[k];
        b[i] /= L[n * i + i];
    }
    for (int i = n - 1; i >= 0; i--) {
        for (int k = i + 1; k < n; k++) b[i] -= L[n * k + i] * b[k];
        b[i] /= L[n * i + i];
    }
}

/* ------------------------------------------------------------ input poses -- */

/* One input pose checked (finite, unit within MDQ_UNIT_TOL) and normalised into out. */
static MDQ_UNUSED mdq_status clean_dq(const double in[8], double out[8])
{
    for (int i = 0; i < 8; i++)
        if (!isfinite(in[i])) return MDQ_E_NONFINITE;
    mdq_status s = mdq_dq_check_unit(in);
    return s != MDQ_OK ? s : mdq_dq_normalize(in, out);
}

/* ------------------------------------------------------- the MDQ solve -- */

/* Degeneracy of the closed form: l1 <= MDQ_I_HE_DEGEN_REL * l3 (handeye.c's provisional
   rotation, handeye_solve.c's solve and mdq_observability_classify). */
#define MDQ_I_HE_DEGEN_REL 1e-12

/* handeye.c, shared with handeye_solve.c: add s * the normal matrix of the 8x8 block-lower
   [[x0, 0], [x1, x0]] to n; the real and dual 4x4 blocks of a sample's matrix M_i and of a
   motion's Q (paper eqs. 6, 7). */
MDQ_HIDDEN void mdq_i_he_add_ntn(double n[64], const double x0[16], const double x1[16],
                                 double s);
MDQ_HIDDEN void mdq_i_he_sample_blocks(mdq_setup setup, const double e[8], const double c[8],
                                       double m[16], double md[16]);
MDQ_HIDDEN void mdq_i_he_motion_blocks(const double a[8], const double b[8], double q11[16],
                                       double q21[16]);

/* ------------------------------------------------------- the refinement -- */

#define MDQ_I_NP 12 /* parameters of a fit: phi_x, rho_x, phi_y, rho_y (right perturbations) */

/* A pose as rotation matrix and translation: x = R x' + t. cs: X only, the scale it
   applies to the camera translations first (x = R cs x' + t; mdq_refine_options.camera_scale);
   1 for every other pose (mdq_i_dq_to_rt sets it). */
typedef struct {
    double R[9], t[3];
    double cs;
} mdq_i_rt;

/* How a pass weighs the samples (refine_robust.c all_cov picks it for a buffer). */
typedef enum {
    MDQ_I_UNWEIGHTED = 0, /* no sample has a covariance: per-family weights wr, wt */
    MDQ_I_WHITENED = 1,   /* every sample has one: its residual whitened by it, weight 1 */
    MDQ_I_MIXED = 2       /* some have one: those whitened, the others weighted by wr, wt
                             (docs/lib/refine.md, Mixed buffers) */
} mdq_i_weighting;

/* The weights of one pass over a buffer. */
typedef struct {
    double wr, wt;      /* 1 / per-axis variances (MIXED: of the samples without one) */
    double c2;          /* > 0: Cauchy cost c2 log(1 + s / c2) of each s = w |r|^2 */
    mdq_i_weighting mode;
    double sr, st;      /* MIXED: common factors on every sample's weights (1, or the
                           M-estimate's robust scale) */
    double vr0, vt0;    /* per-axis common ("robot") variances added to every covariance
                           sample's residual covariance (docs/lib/refine.md, Robot noise); 0: none */
    double kc;          /* common factor on every stated covariance (docs/lib/refine.md, Robot noise);
                           <= 0 or 1: none */
    const struct mdq_i_prior *prior; /* nullable: a gauge row added to J^T W J, J^T W r */
} mdq_i_weights;

/* A gauge row (docs/lib/refine.md, Four-axis): r = u . t_P - value on X's (on_y = 0) or Y's
   translation, d r / d rho_P = (R_P^T u)^T, weight rel times the largest rho diagonal of the
   pass's J^T W J. It fixes a direction the samples do not see; it is not part of the cost. */
typedef struct mdq_i_prior {
    int on_y;
    double u[3];
    double value;
    double rel;
} mdq_i_prior;

/* The family weights of sample s under w. */
static MDQ_UNUSED void sample_w(const mdq_i_weights *w, const mdq_refine_sample *s, double *wr,
                                double *wt)
{
    *wr = w->wr;
    *wt = w->wt;
    if (w->mode != MDQ_I_MIXED) return;
    if (s->has_cov) {
        *wr = w->sr;
        *wt = w->st;
    } else {
        *wr *= w->sr;
        *wt *= w->st;
    }
}

/* What stats (refine_robust.c) measures at a fit. */
typedef struct {
    double ssr, sst;   /* sums over the inliers of |r_rot|^2, |r_trans|^2 */
    double rvr, rvt;   /* robust per-axis variances, median z / chi2_3 median (NaN: none
                          testable, or not asked for) */
    int32_t n_in;
    double ssr_u, sst_u; /* the same over the inliers without a covariance (raw) */
    int32_t n_u;
} mdq_i_fitstat;

/* One fit of X, Y from a start (mdq_i_refine_from) with what its error bars need. */
typedef struct {
    mdq_i_rt X, Y;
    double vr, vt;      /* per-axis variances of the fit's weights: the joint ML values over
                           the final inliers (floored) */
    mdq_i_fitstat fs;   /* at X, Y */
    int iterations, reweights;
    mdq_i_weighting mode; /* WHITENED: weights = the covariances, vr = vt = 1; MIXED: vr, vt
                           those of the samples without one */
    int own;            /* MIXED: vr, vt estimated from their residuals (else assigned) */
    double rv[2];       /* WHITENED: the common ("robot") per-axis variances of the
                           rotation, translation families (docs/lib/refine.md, Robot noise); else 0 */
    double kc;          /* WHITENED: the common factor on the stated covariances (>= 1;
                           docs/lib/refine.md, Robot noise); 1 otherwise */
    const mdq_i_prior *prior; /* the gauge row of every pass (nullable) */
} mdq_i_fit;

/* refine_lm.c: poses, the residual r = (Log R_D, t_D) of D = Y^-1 A X C and its Jacobian
   (J: 6 x MDQ_I_NP, nullable), whitening, one pass (cost; with H, g the normal equations;
   with Hr the rotation rows' part) and the Levenberg-Marquardt solve. */
MDQ_HIDDEN void mdq_i_dq_to_rt(const double x[8], mdq_i_rt *p);
MDQ_HIDDEN mdq_status mdq_i_rt_to_dq(const mdq_i_rt *p, double x[8]);
MDQ_HIDDEN void mdq_i_retract(mdq_i_rt *p, const double *phi, const double *rho);
MDQ_HIDDEN void mdq_i_residual(const mdq_refine_sample *s, const mdq_i_rt *X, const mdq_i_rt *Y,
                               double r[6], double J[6 * MDQ_I_NP]);
MDQ_HIDDEN int mdq_i_white_factor(const mdq_refine_sample *s, double kc, double vr0, double vt0,
                                  double W[21]);
MDQ_HIDDEN void mdq_i_whiten(const mdq_refine_sample *s, double kc, double vr0, double vt0,
                             double r[6], double *J);
MDQ_HIDDEN double mdq_i_evaluate(const mdq_refine_buffer *b, const mdq_i_rt *X,
                                 const mdq_i_rt *Y, const mdq_refine_detail *det,
                                 mdq_i_weights w, double *H, double *g, double *Hr);
MDQ_HIDDEN int mdq_i_lm(const mdq_refine_buffer *b, mdq_i_rt *X, mdq_i_rt *Y,
                        const mdq_refine_detail *det, mdq_i_weights w, int max_it, double tol,
                        double Hout[MDQ_I_NP * MDQ_I_NP]);
/* refine.c: tr of the rotation and translation blocks of a sample's stated covariance. */
MDQ_HIDDEN void mdq_i_stated_var(const mdq_refine_sample *s, double *vr, double *vt);
/* The weights of the final pass of the fit that produced res (the ones its error bars use):
   per-family 1 / noise^2; every sample with a covariance: whitened with the common terms;
   some: mixed. */
MDQ_HIDDEN mdq_i_weights mdq_i_result_weights(const mdq_refine_result *res);
/* refine_robust.c: residual magnitudes into det; one fit from the start x0. */
MDQ_HIDDEN void mdq_i_all_residuals(const mdq_refine_buffer *b, const mdq_i_rt *X,
                                    const mdq_i_rt *Y, mdq_refine_detail *det);
MDQ_HIDDEN mdq_status mdq_i_refine_from(const mdq_refine_buffer *b,
                                        const mdq_refine_options *opt, const double x0[8],
                                        double floor_t, mdq_refine_detail *det, mdq_i_fit *f);
/* mdq_i_refine_from with a gauge row in every pass (prior nullable). */
MDQ_HIDDEN mdq_status mdq_i_refine_from_prior(const mdq_refine_buffer *b,
                                              const mdq_refine_options *opt, const double x0[8],
                                              double floor_t, const mdq_i_prior *prior,
                                              mdq_refine_detail *det, mdq_i_fit *f);
/* refine_noise.c: one scoring step of the common terms; the error bars of a fit. */
MDQ_HIDDEN int mdq_i_robot_step(const mdq_refine_buffer *b, const mdq_i_rt *X, const mdq_i_rt *Y,
                                const mdq_refine_detail *det, mdq_i_weights w, double th[3]);
MDQ_HIDDEN mdq_status mdq_i_error_bars(const mdq_refine_buffer *b, const mdq_i_fit *f,
                                       const mdq_refine_detail *det, double floor_t,
                                       mdq_refine_result *res);
/* refine.c: observability (mdq_refine_solve's step 0) into res; axis = least excited. */
MDQ_HIDDEN mdq_status mdq_i_observe(const mdq_refine_buffer *b, mdq_refine_result *res,
                                    double axis[3]);
/* refine_axis.c: 1 when the rotation scatter's eigenvalues e (ascending, rad^2) are of one
   axis (docs/lib/refine.md, Four-axis: the detection line); the axis fields of res. */
MDQ_HIDDEN int mdq_i_one_axis(const double e[3]);
MDQ_HIDDEN mdq_status mdq_i_axis_fields(const mdq_refine_buffer *b, mdq_refine_result *res);
/* refine_4dof.c: the gauge row of a four-axis fit about axis (the result's rotation_axis)
   under gauge (nullable: FIX_NONE) and gv, the variance it adds to the trace of cov_X's
   translation block. MDQ_E_RANGE: a bad gauge or axis. */
MDQ_HIDDEN mdq_status mdq_i_4dof_prior(const mdq_refine_buffer *b, const mdq_refine_gauge *gauge,
                                       const double axis[3], mdq_i_prior *pr, double *gv);
/* refine_station.c: the stations (refine.h, before mdq_refine_holdout): the robot-pose
   tolerance of det's inliers; the end (exclusive) of the station starting at inlier a. */
MDQ_HIDDEN double mdq_i_station_tol(const mdq_refine_buffer *b, const mdq_refine_detail *det);
MDQ_HIDDEN int32_t mdq_i_station_end(const mdq_refine_buffer *b, const mdq_refine_detail *det,
                                     int32_t a, double tol);
/* refine_station.c: the stations of the repeated robot poses and their widened cov_X. */
MDQ_HIDDEN mdq_status mdq_i_repeat_bars(const mdq_refine_buffer *b, const mdq_i_fit *f,
                                        const mdq_refine_detail *det, mdq_refine_result *res);

#endif
