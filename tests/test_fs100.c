/* test_fs100.c - FS100 pose (um, 1e-4 deg, R = Rz Ry Rx) <-> dual quaternion (mm). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <math.h>
#include <cmocka.h>

#include "mdq.h"

#define PI 3.14159265358979323846
#define D2R (PI / 180.0)

static double urand(uint64_t *s)
{
    *s ^= *s >> 12; *s ^= *s << 25; *s ^= *s >> 27;
    return (double)((*s * 2685821657736338717ULL) >> 11) / 9007199254740992.0;
}
/* uniform integer in [lo, hi] */
static int32_t irand(uint64_t *s, int32_t lo, int32_t hi)
{
    return lo + (int32_t)(urand(s) * ((double)hi - lo + 1));
}

static void Rx(double a, double R[9])
{
    double c = cos(a), s = sin(a);
    R[0] = 1; R[1] = 0; R[2] = 0;
    R[3] = 0; R[4] = c; R[5] = -s;
    R[6] = 0; R[7] = s; R[8] = c;
}
static void Ry(double a, double R[9])
{
    double c = cos(a), s = sin(a);
    R[0] = c;  R[1] = 0; R[2] = s;
    R[3] = 0;  R[4] = 1; R[5] = 0;
    R[6] = -s; R[7] = 0; R[8] = c;
}
static void Rz(double a, double R[9])
{
    double c = cos(a), s = sin(a);
    R[0] = c; R[1] = -s; R[2] = 0;
    R[3] = s; R[4] = c;  R[5] = 0;
    R[6] = 0; R[7] = 0;  R[8] = 1;
}
static void mm3(const double A[9], const double B[9], double C[9])
{
    int i, j, k;
    for (i = 0; i < 3; ++i)
        for (j = 0; j < 3; ++j) {
            C[3 * i + j] = 0;
            for (k = 0; k < 3; ++k) C[3 * i + j] += A[3 * i + k] * B[3 * k + j];
        }
}

static void near_(const double *a, const double *b, int n, double tol, const char *what,
                  const char *file, int line)
{
    int i;
    for (i = 0; i < n; ++i)
        if (!(fabs(a[i] - b[i]) <= tol)) {
            print_error("%s:%d: %s [%d]: %.17g vs %.17g\n", file, line, what, i, a[i], b[i]);
            _fail(file, line);
        }
}
#define NEAR(a, b, n, tol, what) near_((a), (b), (n), (tol), (what), __FILE__, __LINE__)

static void pose_R(const mdq_fs100_pose *p, double R[9], double t[3])
{
    double x[8];
    assert_int_equal(mdq_fs100_to_dq(p, x), MDQ_OK);
    assert_int_equal(mdq_dq_check_unit(x), MDQ_OK);
    assert_true(x[0] >= 0);
    assert_int_equal(mdq_dq_to_rt(x, R, t), MDQ_OK);
}

static void test_single_axes(void **state)
{
    /* each axis at +-90 deg and 30 deg vs the analytic elementary matrices */
    static const int32_t ang[] = {900000, -900000, 300000, 1799999};
    double R[9], W[9], t[3];
    int a, k;
    (void)state;
    for (a = 0; a < 3; ++a)
        for (k = 0; k < 4; ++k) {
            mdq_fs100_pose p = {0, 0, 0, 0, 0, 0};
            double rad = ang[k] / 1e4 * D2R;
            if (a == 0) { p.rx_e4deg = ang[k]; Rx(rad, W); }
            if (a == 1) { p.ry_e4deg = ang[k]; Ry(rad, W); }
            if (a == 2) { p.rz_e4deg = ang[k]; Rz(rad, W); }
            pose_R(&p, R, t);
            NEAR(R, W, 9, 1e-15, "elementary rotation");
        }
    {   /* Rx(90): y -> z, spelled out */
        mdq_fs100_pose p = {0, 0, 0, 900000, 0, 0};
        double want[9] = {1, 0, 0, 0, 0, -1, 0, 1, 0};
        pose_R(&p, R, t);
        NEAR(R, want, 9, 1e-15, "Rx(90)");
    }
    {   /* Rz(90): x -> y */
        mdq_fs100_pose p = {0, 0, 0, 0, 0, 900000};
        double want[9] = {0, -1, 0, 1, 0, 0, 0, 0, 1};
        pose_R(&p, R, t);
        NEAR(R, want, 9, 1e-15, "Rz(90)");
    }
    {   /* Ry(90): z -> x */
        mdq_fs100_pose p = {0, 0, 0, 0, 900000, 0};
        double want[9] = {0, 0, 1, 0, 1, 0, -1, 0, 0};
        pose_R(&p, R, t);
        NEAR(R, want, 9, 1e-15, "Ry(90)");
    }
}

static void test_composite(void **state)
{
    mdq_fs100_pose p = {1000, -2000, 3000, 100000, 200000, 300000};
    double A[9], B[9], C[9], RyRx[9], W[9], R[9], t[3], tw[3] = {1, -2, 3}, q[4], e[3];
    double c1 = cos(10 * D2R), s1 = sin(10 * D2R), c2 = cos(20 * D2R), s2 = sin(20 * D2R);
    double c3 = cos(30 * D2R), s3 = sin(30 * D2R);
    (void)state;
    Rx(10 * D2R, A); Ry(20 * D2R, B); Rz(30 * D2R, C);
    mm3(B, A, RyRx);
    mm3(C, RyRx, W);
    pose_R(&p, R, t);
    NEAR(R, W, 9, 1e-15, "Rz*Ry*Rx");
    NEAR(t, tw, 3, 1e-15, "um -> mm");
    {   /* the same product written out entry by entry */
        double X[9];
        X[0] = c3 * c2; X[1] = c3 * s2 * s1 - s3 * c1; X[2] = c3 * s2 * c1 + s3 * s1;
        X[3] = s3 * c2; X[4] = s3 * s2 * s1 + c3 * c1; X[5] = s3 * s2 * c1 - c3 * s1;
        X[6] = -s2;     X[7] = c2 * s1;                X[8] = c2 * c1;
        NEAR(R, X, 9, 1e-15, "Rz*Ry*Rx written out");
    }
    /* not the other order */
    mm3(A, B, RyRx);
    mm3(RyRx, C, B);
    {
        double d = 0;
        int i;
        for (i = 0; i < 9; ++i) d = fmax(d, fabs(B[i] - R[i]));
        assert_true(d > 0.05);
    }
    /* euler deg <-> q */
    assert_int_equal(mdq_fs100_euler_deg_to_q(10, 20, 30, q), MDQ_OK);
    assert_int_equal(mdq_q_to_matrix(q, R), MDQ_OK);
    NEAR(R, W, 9, 1e-15, "euler_deg_to_q");
    assert_int_equal(mdq_fs100_q_to_euler_deg(q, e), MDQ_OK);
    {
        double we[3] = {10, 20, 30};
        NEAR(e, we, 3, 1e-12, "q_to_euler_deg");
    }
    /* angles beyond 360 wrap */
    {
        double q2[4];
        assert_int_equal(mdq_fs100_euler_deg_to_q(10 + 720, 20 - 360, 30 + 3600, q2), MDQ_OK);
        NEAR(q2, q, 4, 1e-12, "wrapped angles");
    }
}

static void test_mm_conversion(void **state)
{
    mdq_fs100_pose p = {1234567, -7654321, 1, 0, 0, 0}, back;
    double x[8], t[3], want[3] = {1234.567, -7654.321, 0.001};
    (void)state;
    assert_int_equal(mdq_fs100_to_dq(&p, x), MDQ_OK);
    assert_int_equal(mdq_dq_translation(x, t), MDQ_OK);
    NEAR(t, want, 3, 1e-12, "um -> mm");
    assert_int_equal(mdq_fs100_from_dq(x, &back), MDQ_OK);
    assert_int_equal(back.x_um, 1234567);
    assert_int_equal(back.y_um, -7654321);
    assert_int_equal(back.z_um, 1);
    /* rounding to nearest um */
    {
        double q[4] = {1, 0, 0, 0}, tt[3] = {0.0004, -0.0006, 2.0004999};
        assert_int_equal(mdq_dq_from_qt(q, tt, x), MDQ_OK);
        assert_int_equal(mdq_fs100_from_dq(x, &back), MDQ_OK);
        assert_int_equal(back.x_um, 0);
        assert_int_equal(back.y_um, -1);
        assert_int_equal(back.z_um, 2000);
    }
}

static void test_range_edges(void **state)
{
    /* rx, rz just above -180 deg round to -180.0000 and must come back as +180 */
    double q[4], x[8], t[3] = {0, 0, 0};
    mdq_fs100_pose b;
    (void)state;
    assert_int_equal(mdq_fs100_euler_deg_to_q(-179.99999999, 10, -179.99999999, q), MDQ_OK);
    assert_int_equal(mdq_dq_from_qt(q, t, x), MDQ_OK);
    assert_int_equal(mdq_fs100_from_dq(x, &b), MDQ_OK);
    assert_int_equal(b.rx_e4deg, 1800000);
    assert_int_equal(b.ry_e4deg, 100000);
    assert_int_equal(b.rz_e4deg, 1800000);
}

static void test_round_trip_exact(void **state)
{
    uint64_t s = 0xf5100ULL;
    int k;
    (void)state;
    for (k = 0; k < 20000; ++k) {
        mdq_fs100_pose p, b;
        double x[8];
        p.x_um = irand(&s, -2000000, 2000000);
        p.y_um = irand(&s, -2000000, 2000000);
        p.z_um = irand(&s, -2000000, 2000000);
        p.rx_e4deg = irand(&s, -1799999, 1800000);
        p.ry_e4deg = irand(&s, -899900, 899900);     /* |ry| <= 89.99 deg */
        p.rz_e4deg = irand(&s, -1799999, 1800000);
        if (k < 8) {                                  /* edges: +-180 and 0 */
            p.rx_e4deg = (k & 1) ? 1800000 : 0;
            p.rz_e4deg = (k & 2) ? 1800000 : -1799999;
            p.ry_e4deg = (k & 4) ? 899900 : 0;
        }
        assert_int_equal(mdq_fs100_to_dq(&p, x), MDQ_OK);
        assert_int_equal(mdq_fs100_from_dq(x, &b), MDQ_OK);
        if (p.x_um != b.x_um || p.y_um != b.y_um || p.z_um != b.z_um
            || p.rx_e4deg != b.rx_e4deg || p.ry_e4deg != b.ry_e4deg || p.rz_e4deg != b.rz_e4deg) {
            print_error("in  %d %d %d %d %d %d\nout %d %d %d %d %d %d\n", (int)p.x_um, (int)p.y_um,
                        (int)p.z_um, (int)p.rx_e4deg, (int)p.ry_e4deg, (int)p.rz_e4deg,
                        (int)b.x_um, (int)b.y_um, (int)b.z_um, (int)b.rx_e4deg,
                        (int)b.ry_e4deg, (int)b.rz_e4deg);
            fail();
        }
    }
}

/* |ry| up to 180 deg: the Euler triple may change, the pose may not. */
static void test_round_trip_any_ry(void **state)
{
    uint64_t s = 0xbeefULL;
    int k;
    (void)state;
    for (k = 0; k < 5000; ++k) {
        mdq_fs100_pose p, b;
        double x[8], y[8], e;
        int i;
        p.x_um = irand(&s, -2000000, 2000000);
        p.y_um = irand(&s, -2000000, 2000000);
        p.z_um = irand(&s, -2000000, 2000000);
        p.rx_e4deg = irand(&s, -1800000, 1800000);
        p.ry_e4deg = irand(&s, -1800000, 1800000);
        p.rz_e4deg = irand(&s, -1800000, 1800000);
        assert_int_equal(mdq_fs100_to_dq(&p, x), MDQ_OK);
        assert_int_equal(mdq_fs100_from_dq(x, &b), MDQ_OK);
        assert_true(b.ry_e4deg >= -900000 && b.ry_e4deg <= 900000);
        assert_true(b.rx_e4deg > -1800000 && b.rx_e4deg <= 1800000);
        assert_true(b.rz_e4deg > -1800000 && b.rz_e4deg <= 1800000);
        assert_int_equal(b.x_um, p.x_um);
        assert_int_equal(b.y_um, p.y_um);
        assert_int_equal(b.z_um, p.z_um);
        assert_int_equal(mdq_fs100_to_dq(&b, y), MDQ_OK);
        for (i = 0, e = 0; i < 4; ++i) e = fmax(e, fabs(x[i] - y[i]));
        if (!(e < 1e-6)) {   /* rounding to 1e-4 deg can move q by ~1e-6 near ry = 90 */
            print_error("rotation changed by %.3g (ry %d -> %d)\n", e, (int)p.ry_e4deg,
                        (int)b.ry_e4deg);
            fail();
        }
    }
}

static void test_gimbal_lock(void **state)
{
    uint64_t s = 0x91bULL;
    int k;
    (void)state;
    for (k = 0; k < 2000; ++k) {
        mdq_fs100_pose p = {0, 0, 0, 0, 0, 0}, b;
        double x[8], y[8], R1[9], R2[9], t[3], q[4], e[3];
        p.rx_e4deg = irand(&s, -1799999, 1800000);
        p.ry_e4deg = (k & 1) ? 900000 : -900000;
        p.rz_e4deg = irand(&s, -1799999, 1800000);
        assert_int_equal(mdq_fs100_to_dq(&p, x), MDQ_OK);
        assert_int_equal(mdq_fs100_from_dq(x, &b), MDQ_OK);
        assert_int_equal(b.rx_e4deg, 0);
        assert_int_equal(b.ry_e4deg, p.ry_e4deg);
        assert_int_equal(mdq_fs100_to_dq(&b, y), MDQ_OK);
        assert_int_equal(mdq_dq_to_rt(x, R1, t), MDQ_OK);
        assert_int_equal(mdq_dq_to_rt(y, R2, t), MDQ_OK);
        NEAR(R2, R1, 9, 1e-9, "gimbal-lock rotation round trip");
        /* the double-valued inverse gives rx = 0 and a finite rz carrying the rotation */
        assert_int_equal(mdq_dq_rotation(x, q), MDQ_OK);
        assert_int_equal(mdq_fs100_q_to_euler_deg(q, e), MDQ_OK);
        assert_true(e[0] == 0);
        assert_true(fabs(fabs(e[1]) - 90) < 1e-6);
    }
}

static void test_errors(void **state)
{
    mdq_fs100_pose p = {0, 0, 0, 0, 0, 0}, b;
    double x[8] = {1, 0, 0, 0, 0, 0, 0, 0}, q[4] = {1, 0, 0, 0}, e[3];
    (void)state;
    assert_int_equal(mdq_fs100_to_dq(NULL, x), MDQ_E_NULL);
    assert_int_equal(mdq_fs100_to_dq(&p, NULL), MDQ_E_NULL);
    assert_int_equal(mdq_fs100_from_dq(NULL, &b), MDQ_E_NULL);
    assert_int_equal(mdq_fs100_from_dq(x, NULL), MDQ_E_NULL);
    assert_int_equal(mdq_fs100_euler_deg_to_q(0, 0, 0, NULL), MDQ_E_NULL);
    assert_int_equal(mdq_fs100_q_to_euler_deg(NULL, e), MDQ_E_NULL);
    assert_int_equal(mdq_fs100_q_to_euler_deg(q, NULL), MDQ_E_NULL);
    assert_int_equal(mdq_fs100_euler_deg_to_q(NAN, 0, 0, q), MDQ_E_NONFINITE);
    assert_int_equal(mdq_fs100_euler_deg_to_q(0, INFINITY, 0, q), MDQ_E_NONFINITE);
    assert_int_equal(mdq_fs100_euler_deg_to_q(0, 0, 2e6, q), MDQ_E_RANGE);
    {
        double qn[4] = {1, NAN, 0, 0}, qb[4] = {1.1, 0, 0, 0};
        assert_int_equal(mdq_fs100_q_to_euler_deg(qn, e), MDQ_E_NONFINITE);
        assert_int_equal(mdq_fs100_q_to_euler_deg(qb, e), MDQ_E_NOT_UNIT);
    }
    {
        double xn[8] = {1, 0, 0, 0, 0, NAN, 0, 0}, xb[8] = {2, 0, 0, 0, 0, 0, 0, 0};
        assert_int_equal(mdq_fs100_from_dq(xn, &b), MDQ_E_NONFINITE);
        assert_int_equal(mdq_fs100_from_dq(xb, &b), MDQ_E_NOT_UNIT);
    }
    {   /* translations that do not fit int32 um */
        double xt[8], t[3] = {0, 0, 0}, qi[4] = {1, 0, 0, 0};
        t[1] = 2147483.648 * 1.001;                  /* 2149.6 m */
        assert_int_equal(mdq_dq_from_qt(qi, t, xt), MDQ_OK);
        assert_int_equal(mdq_fs100_from_dq(xt, &b), MDQ_E_RANGE);
        t[1] = 0; t[2] = -3e6;
        assert_int_equal(mdq_dq_from_qt(qi, t, xt), MDQ_OK);
        assert_int_equal(mdq_fs100_from_dq(xt, &b), MDQ_E_RANGE);
        t[2] = 2147483.0;                            /* 2147483000 um: fits */
        assert_int_equal(mdq_dq_from_qt(qi, t, xt), MDQ_OK);
        assert_int_equal(mdq_fs100_from_dq(xt, &b), MDQ_OK);
        assert_int_equal(b.z_um, 2147483000);
    }
    {   /* int32 extremes are accepted on the way in */
        mdq_fs100_pose big = {INT32_MAX, INT32_MIN, 0, INT32_MAX, INT32_MIN, 0};
        assert_int_equal(mdq_fs100_to_dq(&big, x), MDQ_OK);
        assert_int_equal(mdq_dq_check_unit(x), MDQ_OK);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_single_axes),
        cmocka_unit_test(test_composite),
        cmocka_unit_test(test_mm_conversion),
        cmocka_unit_test(test_range_edges),
        cmocka_unit_test(test_round_trip_exact),
        cmocka_unit_test(test_round_trip_any_ry),
        cmocka_unit_test(test_gimbal_lock),
        cmocka_unit_test(test_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
