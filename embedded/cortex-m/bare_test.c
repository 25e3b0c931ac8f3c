/* bare_test.c - libmdq on a bare-metal Cortex-M (docs/embedded.md): a few exact and noisy
 * calibrations with known answers, each printing PASS / FAIL through semihosting, then
 * "RESULT: PASS" (or FAIL) and exit status 0 (1). Runs under qemu-system-arm -M mps2-an500
 * (Cortex-M7) / mps2-an386 (Cortex-M4), see embedded/cortex-m/Makefile. Built natively
 * (cc -I lib -I tests bare_test.c libmdq.a -lm) it is the same program on the host.
 * Also reports the stack each solve used, measured on the target by stack painting. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "mdq.h"

static int failures, current_ok;
#define assert_int_equal(a, b) \
    do {                                                                               \
        if ((long)(a) != (long)(b)) {                                                  \
            printf("  check failed: %s == %s (line %d)\n", #a, #b, __LINE__);          \
            current_ok = 0;                                                            \
        }                                                                              \
    } while (0)
#include "synth.h"

/* MEASURE(used, call): the call's stack in bytes (painting) and, in `insns`, the
   instructions it executed: SysTick ticks times the instructions per tick calibrated on a
   loop of known length - an instruction count only because the Makefile runs QEMU with
   -icount shift=0 (virtual time advances 1 ns per instruction); never cycles. */
static double insns, insn_per_tick;
#ifdef MDQ_BARE
#include "port.h"
#define MEASURE(used, call)                                      \
    do {                                                         \
        uintptr_t sp0_ = mdq_port_sp();                          \
        mdq_port_stack_paint();                                  \
        uint64_t t0_ = mdq_port_ticks();                         \
        call;                                                    \
        insns = (double)(mdq_port_ticks() - t0_) * insn_per_tick; \
        used = (long)(sp0_ - mdq_port_stack_low());              \
    } while (0)
static void calibrate(void)
{
    const uint32_t n = 5000000u;
    uint64_t t0 = mdq_port_ticks();
    mdq_port_spin(n);
    uint64_t dt = mdq_port_ticks() - t0;
    insn_per_tick = dt > 0 ? (2.0 * n + 2.0) / (double)dt : 0.0;
    printf("calibration: %lu SysTick ticks for %lu instructions (%.2f instructions per tick)\n",
           (unsigned long)dt, (unsigned long)(2u * n + 2u), insn_per_tick);
}
#else
#define MEASURE(used, call) do { call; used = -1; insns = -1; } while (0)
static void calibrate(void) {}
#endif

static void check(int cond, const char *what)
{
    if (!cond) {
        printf("  check failed: %s\n", what);
        current_ok = 0;
    }
}

static void report(const char *name)
{
    printf("%s %s\n", current_ok ? "PASS" : "FAIL", name);
    failures += !current_ok;
    current_ok = 1;
}

enum { NMAX = 24 };
static mdq_refine_sample storage[NMAX];
static mdq_refine_detail detail[NMAX];

/* Samples E_i, C_i of a known X, Y (noise sr rad, st mm per axis on the camera side). */
static void make_samples(mdq_setup setup, int n, double sr, double st, double X[8], double Y[8],
                         double E[][8], double C[][8])
{
    rand_pose(M_PI, 500.0, X);
    rand_pose(M_PI, 500.0, Y);
    for (int i = 0; i < n; i++) {
        rand_pose(1.5, 400.0, E[i]);
        camera_of(setup, X, Y, E[i], C[i]);
        if (sr > 0.0 || st > 0.0) add_noise(C[i], sr, st);
    }
}

static void closed_form_exact(mdq_setup setup)
{
    double X[8], Y[8], E[8][8], C[8][8], er, et;
    mdq_he_state st;
    mdq_he_result res;
    long used;
    make_samples(setup, 8, 0.0, 0.0, X, Y, E, C);
    check(mdq_he_init(&st, setup) == MDQ_OK, "init");
    long add_used = 0;
    double add_insns = 0.0;
    for (int i = 0; i < 8; i++) {
        mdq_status s;
        MEASURE(used, s = mdq_he_add_sample(&st, E[i], C[i]));
        if (used > add_used) add_used = used;
        add_insns += insns / 8.0;
        check(s == MDQ_OK, "add_sample");
    }
    mdq_status s;
    MEASURE(used, s = mdq_he_solve(&st, NULL, &res));
    check(s == MDQ_OK, "mdq_he_solve status");
    pose_error(X, res.dq, &er, &et);
    printf("  %s closed form, 8 exact samples: X error %.2e rad, %.2e mm; stack: "
           "add_sample %ld B, solve %ld B; instructions: add_sample %.0f (mean), solve %.0f\n",
           mdq_setup_name(setup), er, et, add_used, used, add_insns, insns);
    check(er < 1e-9 && et < 1e-6, "exact X");
    check(add_used <= 4096 && used <= 4096, "stack budget 4 KB (add_sample, solve)");
}

static void refine_case(mdq_setup setup, int n, double sr, double st_mm, double tol_rad,
                        double tol_mm)
{
    double X[8], Y[8], E[NMAX][8], C[NMAX][8], er, et;
    mdq_refine_buffer buf;
    mdq_refine_result res;
    long used;
    make_samples(setup, n, sr, st_mm, X, Y, E, C);
    check(mdq_refine_init(&buf, setup, storage, NMAX) == MDQ_OK, "refine_init");
    for (int i = 0; i < n; i++) check(mdq_refine_add(&buf, E[i], C[i]) == MDQ_OK, "refine_add");
    mdq_status s;
    MEASURE(used, s = mdq_refine_solve(&buf, NULL, &res, detail));
    check(s == MDQ_OK, "mdq_refine_solve status");
    pose_error(X, res.X, &er, &et);
    printf("  %s refine, %d samples, noise %g rad %g mm: X error %.2e rad, %.2e mm "
           "(sigma %.2e rad, %.2e mm, valid %d, outliers %d); stack %ld B; instructions %.0f\n",
           mdq_setup_name(setup), n, sr, st_mm, er, et, res.sigma_rotation_rad,
           res.sigma_translation, res.sigma_valid, (int)res.n_outliers, used, insns);
    check(er < tol_rad && et < tol_mm, "X within tolerance of the truth");
    check(used <= 8192, "stack budget 8 KB (refine_solve)");
    if (sr > 0.0) {
        check(res.sigma_valid == 1, "sigma_valid");
        check(er < 5.0 * res.sigma_rotation_rad && et < 5.0 * res.sigma_translation,
              "error within 5 sigma");
    }
}

static void eigen_known(void)
{
    /* eigenvalues of [[2,1,0],[1,2,0],[0,0,5]]: 1, 3, 5 */
    const double A[9] = {2, 1, 0, 1, 2, 0, 0, 0, 5};
    double w[3], V[9];
    check(mdq_eig_sym(A, 3, w, V) == MDQ_OK, "eig status");
    check(fabs(w[0] - 1) < 1e-14 && fabs(w[1] - 3) < 1e-14 && fabs(w[2] - 5) < 1e-14,
          "eigenvalues 1 3 5");
    check(fabs(V[0] - sqrt(0.5)) < 1e-14 && fabs(V[3] + sqrt(0.5)) < 1e-14, "eigenvector");
}

int main(void)
{
    current_ok = 1;
    printf("libmdq %s bare-metal test (sizeof mdq_he_state %u B)\n", MDQ_VERSION,
           (unsigned)sizeof(mdq_he_state));
    calibrate();
    eigen_known();
    report("eig_sym known eigenvalues");
    closed_form_exact(MDQ_EYE_TO_HAND);
    report("closed form exact eye-to-hand");
    closed_form_exact(MDQ_EYE_IN_HAND);
    report("closed form exact eye-in-hand");
    refine_case(MDQ_EYE_TO_HAND, 6, 0.0, 0.0, 1e-9, 1e-6);
    report("refine exact eye-to-hand");
    refine_case(MDQ_EYE_TO_HAND, 20, 0.002, 0.5, 5e-3, 5.0);
    report("refine noisy eye-to-hand");
    refine_case(MDQ_EYE_IN_HAND, 20, 0.002, 0.5, 5e-3, 5.0);
    report("refine noisy eye-in-hand");
    printf("RESULT: %s (%d failed)\n", failures ? "FAIL" : "PASS", failures);
    return failures ? 1 : 0;
}
