/* test_pair.c - the pairing engine of libmdq (lib/pair.c, docs/lib/pair.md "Pairing engine"). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>
#include "mdq.h"

static void pose(double angle_rad, double x_mm, double dq[8])
{
    double q[4] = {cos(angle_rad / 2), 0, 0, sin(angle_rad / 2)}, t[3] = {x_mm, 0, 0};
    assert_int_equal(mdq_dq_from_qt(q, t, dq), MDQ_OK);
}

static void test_interp(void **state)
{
    (void)state;
    double a[8], b[8], m[8], e[8], t[3];
    pose(0, 0, a);
    pose(1.0, 10, b);
    assert_int_equal(mdq_pair_interp(a, b, 0.5, m), MDQ_OK);
    pose(0.5, 5, e);
    for (int i = 0; i < 4; i++) assert_true(fabs(m[i] - e[i]) < 1e-12);
    mdq_dq_translation(m, t);
    assert_true(fabs(t[0] - 5) < 1e-9);
    assert_int_equal(mdq_pair_interp(a, b, 0.25, a), MDQ_OK); /* dest aliases a */
    assert_int_equal(mdq_pair_interp(a, b, NAN, m), MDQ_E_NONFINITE);
    assert_int_equal(mdq_pair_interp(NULL, b, 0.5, m), MDQ_E_NULL);
}

static void test_ring(void **state)
{
    (void)state;
    mdq_pair_pose store[8];
    mdq_pair_ring r;
    mdq_pair_result res;
    double x[8], out[8];
    assert_int_equal(mdq_pair_ring_init(&r, store, 1), MDQ_E_RANGE);
    assert_int_equal(mdq_pair_ring_init(&r, store, 8), MDQ_OK);
    for (int i = 0; i < 5; i++) {
        pose(0, i, x);
        assert_int_equal(mdq_pair_ring_insert(&r, (i == 4 ? 15 : i * 10), x, &res), MDQ_OK);
        assert_int_equal(res, MDQ_PAIR_OK);
    }
    /* late pose sorted in; duplicate time refused */
    assert_int_equal(r.p[2].t_us, 15);
    assert_int_equal(mdq_pair_ring_insert(&r, 20, x, &res), MDQ_OK);
    assert_int_equal(res, MDQ_PAIR_DUPLICATE);
    assert_int_equal(r.n, 5);
    /* at: exact, interpolated, outside, gap */
    assert_int_equal(mdq_pair_at(&r, 5, 100, out, &res), MDQ_OK);
    assert_int_equal(res, MDQ_PAIR_OK);
    assert_int_equal(mdq_pair_at(&r, -1, 100, out, &res), MDQ_OK);
    assert_int_equal(res, MDQ_PAIR_NO_ROBOT);
    assert_int_equal(mdq_pair_at(&r, 31, 100, out, &res), MDQ_OK);
    assert_int_equal(res, MDQ_PAIR_NO_ROBOT);
    assert_int_equal(mdq_pair_at(&r, 5, 9, out, &res), MDQ_OK);
    assert_int_equal(res, MDQ_PAIR_GAP);
    /* full: the oldest half goes */
    for (int i = 0; i < 4; i++) mdq_pair_ring_insert(&r, 100 + i, x, &res);
    assert_int_equal(r.n, 5);
    assert_int_equal(r.p[0].t_us, 30); /* the newest half (30, 100..102) kept, 103 added */
}

static void test_still(void **state)
{
    (void)state;
    mdq_pair_pose store[64];
    mdq_pair_ring r;
    mdq_pair_result res;
    double x[8], out[8];
    mdq_pair_ring_init(&r, store, 64);
    /* still from 0 to 300 ms, then moving 1 mm per 10 ms */
    for (int i = 0; i < 50; i++) {
        pose(0, i < 30 ? 0 : (i - 30) * 1.0, x);
        mdq_pair_ring_insert(&r, i * 10000, x, &res);
    }
    assert_int_equal(mdq_pair_still(&r, 250000, 50000, 200000, 0.1, 0.01, out, &res), MDQ_OK);
    assert_int_equal(res, MDQ_PAIR_OK);
    mdq_pair_still(&r, 350000, 50000, 200000, 0.1, 0.01, out, &res);
    assert_int_equal(res, MDQ_PAIR_MOVING);
    mdq_pair_still(&r, 100000, 50000, 200000, 0.1, 0.01, out, &res); /* window before data */
    assert_int_equal(res, MDQ_PAIR_NO_ROBOT);
}

#define NR 3000
#define NC 1800
static int64_t tr[NR], tc[NC];
static double qr[NR][4], qc[NC][4], scratch[40000];

static double angle_at(double t_s) { return 0.8 * sin(1.3 * t_s) + 0.3 * sin(3.1 * t_s + 1); }

static void test_clock_offset(void **state)
{
    (void)state;
    const int64_t offset = -15000; /* robot time = camera time + offset */
    for (int i = 0; i < NR; i++) { /* robot at 50 Hz */
        tr[i] = 1000000 + i * 20000LL;
        double a = angle_at(tr[i] * 1e-6);
        double q[4] = {cos(a / 2), sin(a / 2), 0, 0};
        memcpy(qr[i], q, sizeof q);
    }
    for (int i = 0; i < NC; i++) { /* camera at 30 Hz on its own clock */
        tc[i] = 1000000 + i * 33333LL;
        double a = angle_at((tc[i] + offset) * 1e-6);
        double q[4] = {cos(a / 2), 0, sin(a / 2), 0};
        memcpy(qc[i], q, sizeof q);
    }
    long need;
    assert_int_equal(mdq_pair_clock_scratch_len(tr[NR - 1] - tr[0], 1000000, 5000, &need),
                     MDQ_OK);
    assert_true(need <= 40000);
    int64_t off;
    double corr;
    assert_int_equal(mdq_pair_clock_offset(tr, (const double(*)[4])qr, NR, tc,
                                           (const double(*)[4])qc, NC, 1000000, 5000, scratch,
                                           10, &off, &corr),
                     MDQ_E_FULL);
    assert_int_equal(mdq_pair_clock_offset(tr, (const double(*)[4])qr, NR, tc,
                                           (const double(*)[4])qc, NC, 1000000, 5000, scratch,
                                           40000, &off, &corr),
                     MDQ_OK);
    printf("synthetic clock offset -15.0 ms: estimated %+.2f ms (corr %.3f)\n", off / 1000.0, corr);
    assert_true(llabs(off - offset) <= 2000);
    assert_true(corr > 0.9);
    /* no motion: no estimate */
    for (int i = 0; i < NC; i++) qc[i][0] = 1, qc[i][1] = qc[i][2] = qc[i][3] = 0;
    assert_int_equal(mdq_pair_clock_offset(tr, (const double(*)[4])qr, NR, tc,
                                           (const double(*)[4])qc, NC, 1000000, 5000, scratch,
                                           40000, &off, &corr),
                     MDQ_E_DEGENERATE);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_interp),
        cmocka_unit_test(test_ring),
        cmocka_unit_test(test_still),
        cmocka_unit_test(test_clock_offset),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
