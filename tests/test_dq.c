/* test_dq.c - quaternion / dual-quaternion algebra over three regimes (identity, tiny,
   random), round trips, aliasing and error statuses. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <math.h>
#include <cmocka.h>

#include "mdq.h"

#define PI 3.14159265358979323846
#define NPER 60   /* elements per regime */

enum { R_IDENTITY, R_TINY, R_RANDOM, R_COUNT };
static const char *const regime_name[R_COUNT] = {"identity", "tiny", "random"};

/* xorshift64* PRNG, fixed seed per test. */
static double urand(uint64_t *s)
{
    *s ^= *s >> 12; *s ^= *s << 25; *s ^= *s >> 27;
    return (double)((*s * 2685821657736338717ULL) >> 11) / 9007199254740992.0;   /* [0,1) */
}
static double srand1(uint64_t *s) { return 2.0 * urand(s) - 1.0; }

static void rand_unit_q(uint64_t *s, double q[4])
{
    double n;
    do {
        int i;
        for (i = 0; i < 4; ++i) q[i] = srand1(s);
        n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    } while (n < 0.1 || n > 1.0);
    q[0] /= n; q[1] /= n; q[2] /= n; q[3] /= n;
}

static void rand_axis(uint64_t *s, double a[3])
{
    double n;
    do {
        a[0] = srand1(s); a[1] = srand1(s); a[2] = srand1(s);
        n = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    } while (n < 0.1 || n > 1.0);
    a[0] /= n; a[1] /= n; a[2] /= n;
}

/* A unit dual quaternion of the regime; the sign of q is left random (not canonical). */
static void make_pose(int regime, uint64_t *s, double x[8])
{
    double q[4] = {1, 0, 0, 0}, t[3] = {0, 0, 0}, axis[3];
    double tq[4], D[4];
    int i;
    if (regime == R_TINY) {
        rand_axis(s, axis);
        assert_int_equal(mdq_q_from_axis_angle(axis, 1e-8 * srand1(s), q), MDQ_OK);
        for (i = 0; i < 3; ++i) t[i] = 1e-8 * srand1(s);
    } else if (regime == R_RANDOM) {
        rand_unit_q(s, q);
        for (i = 0; i < 3; ++i) t[i] = 2000.0 * srand1(s);
    }
    /* D = 1/2 t P, written out here independently of the library */
    tq[0] = 0; tq[1] = t[0] / 2; tq[2] = t[1] / 2; tq[3] = t[2] / 2;
    D[0] = -tq[1] * q[1] - tq[2] * q[2] - tq[3] * q[3];
    D[1] = tq[0] * q[1] + tq[1] * q[0] + tq[2] * q[3] - tq[3] * q[2];
    D[2] = tq[0] * q[2] - tq[1] * q[3] + tq[2] * q[0] + tq[3] * q[1];
    D[3] = tq[0] * q[3] + tq[1] * q[2] - tq[2] * q[1] + tq[3] * q[0];
    for (i = 0; i < 4; ++i) { x[i] = q[i]; x[4 + i] = D[i]; }
}

static double maxabs(const double *a, int n)
{
    double m = 0;
    int i;
    for (i = 0; i < n; ++i) if (fabs(a[i]) > m) m = fabs(a[i]);
    return m;
}

/* |a - b|_inf <= tol * (1 + |b|_inf), with a message naming the check. */
static void near_(const double *a, const double *b, int n, double tol, const char *what,
                  const char *file, int line)
{
    double e = 0, lim = tol * (1.0 + maxabs(b, n));
    int i;
    for (i = 0; i < n; ++i) if (!(fabs(a[i] - b[i]) <= e)) e = fabs(a[i] - b[i]);
    if (!(e <= lim)) {
        print_error("%s:%d: %s: error %.3g > %.3g\n", file, line, what, e, lim);
        for (i = 0; i < n; ++i) print_error("  [%d] %.17g vs %.17g\n", i, a[i], b[i]);
        _fail(file, line);
    }
}
#define NEAR(a, b, n, tol, what) near_((a), (b), (n), (tol), (what), __FILE__, __LINE__)

/* a == b or a == -b (same rotation / pose). */
static void near_sign_(const double *a, const double *b, int n, double tol, const char *what,
                       const char *file, int line)
{
    double nb[8];
    int i;
    double ep = 0, em = 0;
    for (i = 0; i < n; ++i) {
        nb[i] = -b[i];
        if (fabs(a[i] - b[i]) > ep) ep = fabs(a[i] - b[i]);
        if (fabs(a[i] + b[i]) > em) em = fabs(a[i] + b[i]);
    }
    near_(a, ep <= em ? b : nb, n, tol, what, file, line);
}
#define NEAR_SIGN(a, b, n, tol, what) near_sign_((a), (b), (n), (tol), (what), __FILE__, __LINE__)

static const double ID8[8] = {1, 0, 0, 0, 0, 0, 0, 0};

static void matvec(const double *H, const double *v, int n, double *out)
{
    int i, j;
    for (i = 0; i < n; ++i) {
        out[i] = 0;
        for (j = 0; j < n; ++j) out[i] += H[n * i + j] * v[j];
    }
}

/* ------------------------------------------------------------------ algebra ---- */

static void test_associativity(void **state)
{
    uint64_t s = 0x1234567ULL;
    int r, k;
    (void)state;
    for (r = 0; r < R_COUNT; ++r)
        for (k = 0; k < NPER; ++k) {
            double a[8], b[8], c[8], ab[8], bc[8], l[8], rr[8];
            make_pose(r, &s, a); make_pose(r, &s, b); make_pose(r, &s, c);
            assert_int_equal(mdq_dq_mul(a, b, ab), MDQ_OK);
            assert_int_equal(mdq_dq_mul(ab, c, l), MDQ_OK);
            assert_int_equal(mdq_dq_mul(b, c, bc), MDQ_OK);
            assert_int_equal(mdq_dq_mul(a, bc, rr), MDQ_OK);
            NEAR(l, rr, 8, 1e-13, regime_name[r]);
            assert_int_equal(mdq_dq_check_unit(l), MDQ_OK);   /* products stay unit */
        }
}

static void test_conj_inv_identity(void **state)
{
    uint64_t s = 0xabcdefULL;
    int r, k;
    (void)state;
    for (r = 0; r < R_COUNT; ++r)
        for (k = 0; k < NPER; ++k) {
            double a[8], ai[8], ac[8], p[8];
            make_pose(r, &s, a);
            assert_int_equal(mdq_dq_inv(a, ai), MDQ_OK);
            assert_int_equal(mdq_dq_conj(a, ac), MDQ_OK);
            NEAR(ai, ac, 8, 1e-15, "inv == conj for unit");
            assert_int_equal(mdq_dq_mul(a, ai, p), MDQ_OK);
            NEAR(p, ID8, 8, 1e-12, "a inv(a)");
            assert_int_equal(mdq_dq_mul(ai, a, p), MDQ_OK);
            NEAR(p, ID8, 8, 1e-12, "inv(a) a");
            /* conj is an anti-automorphism: (ab)* = b* a* */
            {
                double b[8], ab[8], abc[8], bc[8], cc[8];
                make_pose(r, &s, b);
                mdq_dq_mul(a, b, ab); mdq_dq_conj(ab, abc);
                mdq_dq_conj(b, bc); mdq_dq_mul(bc, ac, cc);
                NEAR(abc, cc, 8, 1e-13, "(ab)* = b* a*");
            }
        }
}

static void test_hamilton_matrices(void **state)
{
    uint64_t s = 0x5151ULL;
    int r, k;
    (void)state;
    for (r = 0; r < R_COUNT; ++r)
        for (k = 0; k < NPER; ++k) {
            double a[8], b[8], ab[8], H[64], v[8], H4[16], q[4], v4[4];
            make_pose(r, &s, a); make_pose(r, &s, b);
            if (k % 2) { a[0] = srand1(&s) * 3; b[5] = srand1(&s) * 3; }   /* non-unit too */
            assert_int_equal(mdq_dq_mul(a, b, ab), MDQ_OK);
            assert_int_equal(mdq_dq_hamiplus8(a, H), MDQ_OK);
            matvec(H, b, 8, v);
            NEAR(v, ab, 8, 1e-13, "H+8(a) b");
            assert_int_equal(mdq_dq_haminus8(b, H), MDQ_OK);
            matvec(H, a, 8, v);
            NEAR(v, ab, 8, 1e-13, "H-8(b) a");
            assert_int_equal(mdq_q_mul(a, b, q), MDQ_OK);
            assert_int_equal(mdq_q_hamiplus4(a, H4), MDQ_OK);
            matvec(H4, b, 4, v4);
            NEAR(v4, q, 4, 1e-14, "H+4(a) b");
            assert_int_equal(mdq_q_haminus4(b, H4), MDQ_OK);
            matvec(H4, a, 4, v4);
            NEAR(v4, q, 4, 1e-14, "H-4(b) a");
            /* the dual part of a*b via 4x4 blocks: H+(Pa) Db + H-(Pb) Da */
            {
                double Hp[16], Hm[16], d1[4], d2[4];
                int i;
                mdq_q_hamiplus4(a, Hp); mdq_q_haminus4(b, Hm);
                matvec(Hp, b + 4, 4, d1); matvec(Hm, a + 4, 4, d2);
                for (i = 0; i < 4; ++i) d1[i] += d2[i];
                NEAR(d1, ab + 4, 4, 1e-13, "dual part via H4");
            }
        }
    /* explicit basis products: i*j = k, j*i = -k */
    {
        double i_[4] = {0, 1, 0, 0}, j_[4] = {0, 0, 1, 0}, kk[4] = {0, 0, 0, 1}, mk[4] = {0, 0, 0, -1};
        double o[4];
        mdq_q_mul(i_, j_, o); NEAR(o, kk, 4, 0, "i*j = k");
        mdq_q_mul(j_, i_, o); NEAR(o, mk, 4, 0, "j*i = -k");
    }
}

/* ---------------------------------------------------------------- round trips ---- */

static void test_rt_matrix_round_trips(void **state)
{
    uint64_t s = 0x77ULL;
    int r, k;
    (void)state;
    for (r = 0; r < R_COUNT; ++r)
        for (k = 0; k < NPER; ++k) {
            double x[8], xc[8], nx[8], y[8], R[9], t[3], T[16], T2[16], q[4], Rq[9];
            int i;
            make_pose(r, &s, x);
            assert_int_equal(mdq_dq_canonical(x, xc), MDQ_OK);
            assert_true(xc[0] >= 0);
            assert_int_equal(mdq_dq_to_rt(x, R, t), MDQ_OK);
            assert_int_equal(mdq_dq_from_rt(R, t, y), MDQ_OK);
            assert_true(y[0] >= 0);
            NEAR(y, xc, 8, 1e-14, "from_rt(to_rt(x))");
            /* R agrees with q_to_matrix and with rotating basis vectors */
            assert_int_equal(mdq_q_to_matrix(x, Rq), MDQ_OK);
            NEAR(R, Rq, 9, 1e-15, "to_rt R vs q_to_matrix");
            for (i = 0; i < 3; ++i) {
                double e[3] = {0, 0, 0}, v[3], col[3];
                e[i] = 1;
                assert_int_equal(mdq_q_rotate(x, e, v), MDQ_OK);
                col[0] = R[i]; col[1] = R[3 + i]; col[2] = R[6 + i];
                NEAR(v, col, 3, 1e-15, "q e_i q* = column i of R");
            }
            assert_int_equal(mdq_dq_to_matrix4(x, T), MDQ_OK);
            assert_true(T[12] == 0 && T[13] == 0 && T[14] == 0 && T[15] == 1);
            assert_int_equal(mdq_dq_from_matrix4(T, y), MDQ_OK);
            NEAR(y, xc, 8, 1e-14, "from_matrix4(to_matrix4(x))");
            for (i = 0; i < 8; ++i) nx[i] = -x[i];
            assert_int_equal(mdq_dq_to_matrix4(nx, T2), MDQ_OK);
            NEAR(T2, T, 16, 1e-15, "x and -x give the same T");
            /* q and -q: same rotation matrix; from_matrix gives w >= 0 */
            assert_int_equal(mdq_q_to_matrix(nx, Rq), MDQ_OK);
            NEAR(Rq, R, 9, 1e-15, "q and -q give the same R");
            assert_int_equal(mdq_q_from_matrix(R, q), MDQ_OK);
            assert_true(q[0] >= 0);
            NEAR(q, xc, 4, 1e-14, "from_matrix(to_matrix(q))");
        }
}

static void test_translation_from_qt(void **state)
{
    uint64_t s = 0x99ULL;
    int r, k;
    (void)state;
    for (r = 0; r < R_COUNT; ++r)
        for (k = 0; k < NPER; ++k) {
            double q[4], t[3], x[8], t2[3], q2[4], p[3], xp[8], pt[8];
            int i;
            make_pose(r, &s, x);
            for (i = 0; i < 4; ++i) q[i] = x[i];
            for (i = 0; i < 3; ++i) t[i] = (r == R_TINY ? 1e-8 : 2000.0) * srand1(&s);
            assert_int_equal(mdq_dq_from_qt(q, t, x), MDQ_OK);
            assert_int_equal(mdq_dq_check_unit(x), MDQ_OK);
            assert_true(x[0] >= 0);
            assert_int_equal(mdq_dq_translation(x, t2), MDQ_OK);
            NEAR(t2, t, 3, 1e-15, regime_name[r]);
            assert_int_equal(mdq_dq_rotation(x, q2), MDQ_OK);
            NEAR_SIGN(q2, q, 4, 1e-15, "rotation() is P");
            /* x maps a point p to R p + t: x (1 + eps p) x* = 1 + eps (R p + t) */
            for (i = 0; i < 3; ++i) p[i] = 100.0 * srand1(&s);
            {
                double pp[8] = {1, 0, 0, 0, 0, 0, 0, 0}, xc[8], Rp[3], want[3];
                pp[5] = p[0]; pp[6] = p[1]; pp[7] = p[2];
                mdq_dq_mul(x, pp, xp);
                mdq_dq_conj(x, xc);
                /* for points the dual conjugate flips the dual sign: use x* with -D* */
                for (i = 4; i < 8; ++i) xc[i] = -xc[i];
                mdq_dq_mul(xp, xc, pt);
                mdq_q_rotate(q, p, Rp);
                for (i = 0; i < 3; ++i) want[i] = Rp[i] + t[i];
                NEAR(pt + 5, want, 3, 1e-13, "point transform");
            }
        }
}

static void check_axis_angle(const double axis[3], double angle, double tol_angle,
                             double tol_axis)
{
    double q[4], x[8], a2[3], ang, ang2, ax2[3], zero[3] = {0, 0, 0};
    assert_int_equal(mdq_q_from_axis_angle(axis, angle, q), MDQ_OK);
    assert_int_equal(mdq_q_axis_angle(q, a2, &ang), MDQ_OK);
    assert_int_equal(mdq_dq_from_qt(q, zero, x), MDQ_OK);
    assert_int_equal(mdq_dq_rotation_angle(x, &ang2), MDQ_OK);
    assert_int_equal(mdq_dq_rotation_axis(x, ax2), MDQ_OK);
    if (fabs(ang - fabs(angle)) > tol_angle || fabs(ang2 - fabs(angle)) > tol_angle) {
        print_error("angle %.17g -> %.17g / %.17g\n", angle, ang, ang2);
        fail();
    }
    if (angle != 0) {
        double want[3];
        int i;
        for (i = 0; i < 3; ++i) want[i] = angle < 0 ? -axis[i] : axis[i];
        NEAR(a2, want, 3, tol_axis, "q_axis_angle axis");
        NEAR(ax2, want, 3, tol_axis, "dq_rotation_axis");
    } else {
        double ex[3] = {1, 0, 0};
        NEAR(a2, ex, 3, 0, "zero angle axis");
        NEAR(ax2, ex, 3, 0, "zero angle axis (dq)");
    }
}

static void test_axis_angle(void **state)
{
    uint64_t s = 0x4242ULL;
    int k;
    (void)state;
    for (k = 0; k < 200; ++k) {
        double axis[3], angle;
        rand_axis(&s, axis);
        angle = PI * urand(&s);
        check_axis_angle(axis, angle, 1e-14, 1e-14);
        check_axis_angle(axis, PI - 1e-9, 1e-14, 1e-14);
        check_axis_angle(axis, 1e-8, 1e-22, 1e-8);
        check_axis_angle(axis, 1e-8 * urand(&s) + 1e-10, 1e-22, 1e-6);
        check_axis_angle(axis, -0.5, 1e-14, 1e-14);   /* negative angle: axis flips */
    }
    {
        double axis[3] = {0, 0, 3}, q[4], want[4] = {0, 0, 0, 1};
        check_axis_angle(axis, 0, 0, 0);
        /* non-unit axis accepted; pi about z is (0,0,0,1) */
        assert_int_equal(mdq_q_from_axis_angle(axis, PI, q), MDQ_OK);
        NEAR(q, want, 4, 1e-16, "pi about z");
    }
}

static void test_normalize(void **state)
{
    uint64_t s = 0x31ULL;
    int r, k;
    (void)state;
    for (r = 0; r < R_COUNT; ++r)
        for (k = 0; k < NPER; ++k) {
            double x[8], y[8], n1[8], n2[8], n0[8], sc = 0.5 + 2 * urand(&s), along = srand1(&s);
            int i;
            make_pose(r, &s, x);
            assert_int_equal(mdq_dq_normalize(x, n0), MDQ_OK);
            NEAR(n0, x, 8, 1e-15, "normalize(unit) ~ unit");
            for (i = 0; i < 8; ++i) y[i] = sc * x[i];
            for (i = 0; i < 4; ++i) y[4 + i] += along * y[i];   /* D gets a part along P */
            if (sc < 0.99 || sc > 1.01) assert_int_equal(mdq_dq_check_unit(y), MDQ_E_NOT_UNIT);
            assert_int_equal(mdq_dq_normalize(y, n1), MDQ_OK);
            assert_int_equal(mdq_dq_check_unit(n1), MDQ_OK);
            NEAR(n1, x, 8, 1e-13, "normalize recovers the pose");
            assert_int_equal(mdq_dq_normalize(n1, n2), MDQ_OK);
            NEAR(n2, n1, 8, 1e-15, "idempotent");
            /* sign kept */
            for (i = 0; i < 8; ++i) y[i] = -y[i];
            assert_int_equal(mdq_dq_normalize(y, n2), MDQ_OK);
            for (i = 0; i < 8; ++i) n2[i] = -n2[i];
            NEAR(n2, n1, 8, 1e-15, "normalize keeps the sign");
        }
    {
        double q[4] = {0, 3, 0, 4}, u[4], want[4] = {0, 0.6, 0, 0.8};
        assert_int_equal(mdq_q_normalize(q, u), MDQ_OK);
        NEAR(u, want, 4, 1e-16, "q_normalize");
    }
}

static void test_canonical(void **state)
{
    double a[8] = {-0.6, 0, 0, 0.8, 1, 2, 3, 4}, b[8] = {0, 0, -1, 0, 5, 6, 7, 8};
    double c[8] = {0, 0, 1, 0, 5, 6, 7, 8}, d[8];
    int i;
    (void)state;
    assert_int_equal(mdq_dq_canonical(a, d), MDQ_OK);
    for (i = 0; i < 8; ++i) assert_true(d[i] == -a[i]);
    assert_int_equal(mdq_dq_canonical(b, d), MDQ_OK);   /* w == 0: first non-zero is y */
    for (i = 0; i < 8; ++i) assert_true(d[i] == -b[i]);
    assert_int_equal(mdq_dq_canonical(c, d), MDQ_OK);
    for (i = 0; i < 8; ++i) assert_true(d[i] == c[i]);
}

/* ------------------------------------------------------------------ aliasing ---- */

static void test_aliasing(void **state)
{
    uint64_t s = 0xa11a5ULL;
    int k, i;
    (void)state;
    for (k = 0; k < 40; ++k) {
        double a[8], b[8], ref[8], al[8], ref4[4], al4[4], v[3], vr[3];
        make_pose(R_RANDOM, &s, a); make_pose(R_RANDOM, &s, b);
        a[4] += 0.1;   /* slightly off-unit D for normalize */

#define ALIAS8(call_sep, call_alias, what) do { \
            for (i = 0; i < 8; ++i) al[i] = a[i]; \
            assert_int_equal(call_sep, MDQ_OK); \
            assert_int_equal(call_alias, MDQ_OK); \
            NEAR(al, ref, 8, 0, what); } while (0)
        ALIAS8(mdq_dq_mul(a, b, ref), mdq_dq_mul(al, b, al), "dq_mul dest==a");
        ALIAS8(mdq_dq_mul(b, a, ref), mdq_dq_mul(b, al, al), "dq_mul dest==b");
        ALIAS8(mdq_dq_mul(a, a, ref), mdq_dq_mul(al, al, al), "dq_mul dest==a==b");
        ALIAS8(mdq_dq_conj(a, ref), mdq_dq_conj(al, al), "dq_conj");
        ALIAS8(mdq_dq_normalize(a, ref), mdq_dq_normalize(al, al), "dq_normalize");
        ALIAS8(mdq_dq_canonical(a, ref), mdq_dq_canonical(al, al), "dq_canonical");
        a[4] -= 0.1;
        ALIAS8(mdq_dq_inv(a, ref), mdq_dq_inv(al, al), "dq_inv");
#undef ALIAS8
#define ALIAS4(call_sep, call_alias, what) do { \
            for (i = 0; i < 4; ++i) al4[i] = a[i]; \
            assert_int_equal(call_sep, MDQ_OK); \
            assert_int_equal(call_alias, MDQ_OK); \
            NEAR(al4, ref4, 4, 0, what); } while (0)
        ALIAS4(mdq_q_mul(a, b, ref4), mdq_q_mul(al4, b, al4), "q_mul dest==a");
        ALIAS4(mdq_q_mul(b, a, ref4), mdq_q_mul(b, al4, al4), "q_mul dest==b");
        ALIAS4(mdq_q_conj(a, ref4), mdq_q_conj(al4, al4), "q_conj");
        ALIAS4(mdq_q_normalize(a, ref4), mdq_q_normalize(al4, al4), "q_normalize");
#undef ALIAS4
        for (i = 0; i < 8; ++i) al[i] = a[i];
        assert_int_equal(mdq_dq_rotation(a, ref4), MDQ_OK);
        assert_int_equal(mdq_dq_rotation(al, al), MDQ_OK);
        NEAR(al, ref4, 4, 0, "dq_rotation dest==x");
        for (i = 0; i < 3; ++i) v[i] = vr[i] = 100 * srand1(&s);
        assert_int_equal(mdq_q_rotate(a, v, ref), MDQ_OK);
        assert_int_equal(mdq_q_rotate(a, vr, vr), MDQ_OK);
        NEAR(vr, ref, 3, 0, "q_rotate dest==v");
        for (i = 0; i < 8; ++i) al[i] = a[i];
        assert_int_equal(mdq_dq_translation(a, ref), MDQ_OK);
        assert_int_equal(mdq_dq_translation(al, al), MDQ_OK);
        NEAR(al, ref, 3, 0, "dq_translation dest==x");
    }
}

/* -------------------------------------------------------------------- errors ---- */

static void test_errors(void **state)
{
    double x[8] = {1, 0, 0, 0, 0, 0, 0, 0}, y[8], H[64], R[9], t[3] = {1, 2, 3}, T[16];
    double q[4] = {1, 0, 0, 0}, v[3] = {1, 2, 3}, ang, ax[3];
    double zq[4] = {0, 0, 0, 0}, bigq[4] = {1.1, 0, 0, 0};
    double Rid[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    double Rrefl[9] = {1, 0, 0, 0, 1, 0, 0, 0, -1};
    double Rskew[9] = {1, 0.01, 0, 0, 1, 0, 0, 0, 1};
    double Rscale[9] = {1.01, 0, 0, 0, 1, 0, 0, 0, 1};
    double nan_ = NAN, inf_ = INFINITY;
    (void)state;

    /* NULL */
    assert_int_equal(mdq_q_mul(NULL, q, y), MDQ_E_NULL);
    assert_int_equal(mdq_q_mul(q, NULL, y), MDQ_E_NULL);
    assert_int_equal(mdq_q_mul(q, q, NULL), MDQ_E_NULL);
    assert_int_equal(mdq_q_conj(NULL, y), MDQ_E_NULL);
    assert_int_equal(mdq_q_normalize(q, NULL), MDQ_E_NULL);
    assert_int_equal(mdq_q_rotate(q, NULL, y), MDQ_E_NULL);
    assert_int_equal(mdq_q_from_matrix(NULL, y), MDQ_E_NULL);
    assert_int_equal(mdq_q_to_matrix(q, NULL), MDQ_E_NULL);
    assert_int_equal(mdq_q_from_axis_angle(NULL, 1, y), MDQ_E_NULL);
    assert_int_equal(mdq_q_axis_angle(q, ax, NULL), MDQ_E_NULL);
    assert_int_equal(mdq_q_hamiplus4(NULL, H), MDQ_E_NULL);
    assert_int_equal(mdq_q_haminus4(q, NULL), MDQ_E_NULL);
    assert_int_equal(mdq_dq_mul(x, NULL, y), MDQ_E_NULL);
    assert_int_equal(mdq_dq_conj(NULL, y), MDQ_E_NULL);
    assert_int_equal(mdq_dq_inv(x, NULL), MDQ_E_NULL);
    assert_int_equal(mdq_dq_normalize(NULL, y), MDQ_E_NULL);
    assert_int_equal(mdq_dq_check_unit(NULL), MDQ_E_NULL);
    assert_int_equal(mdq_dq_from_rt(Rid, NULL, y), MDQ_E_NULL);
    assert_int_equal(mdq_dq_from_qt(NULL, t, y), MDQ_E_NULL);
    assert_int_equal(mdq_dq_to_rt(x, R, NULL), MDQ_E_NULL);
    assert_int_equal(mdq_dq_from_matrix4(NULL, y), MDQ_E_NULL);
    assert_int_equal(mdq_dq_to_matrix4(x, NULL), MDQ_E_NULL);
    assert_int_equal(mdq_dq_rotation(NULL, q), MDQ_E_NULL);
    assert_int_equal(mdq_dq_translation(x, NULL), MDQ_E_NULL);
    assert_int_equal(mdq_dq_rotation_angle(x, NULL), MDQ_E_NULL);
    assert_int_equal(mdq_dq_rotation_axis(NULL, ax), MDQ_E_NULL);
    assert_int_equal(mdq_dq_hamiplus8(x, NULL), MDQ_E_NULL);
    assert_int_equal(mdq_dq_haminus8(NULL, H), MDQ_E_NULL);
    assert_int_equal(mdq_dq_canonical(x, NULL), MDQ_E_NULL);

    /* NaN / Inf */
    {
        double xn[8] = {1, 0, 0, 0, 0, 0, 0, 0}, qn[4] = {1, 0, 0, 0}, tn[3] = {0, 0, 0};
        double Rn[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, Tn[16];
        int i;
        xn[6] = nan_; qn[2] = inf_; tn[1] = nan_; Rn[4] = inf_;
        assert_int_equal(mdq_q_mul(qn, q, y), MDQ_E_NONFINITE);
        assert_int_equal(mdq_q_normalize(qn, y), MDQ_E_NONFINITE);
        assert_int_equal(mdq_q_rotate(q, tn, y), MDQ_E_NONFINITE);
        assert_int_equal(mdq_q_to_matrix(qn, R), MDQ_E_NONFINITE);
        assert_int_equal(mdq_q_from_matrix(Rn, y), MDQ_E_NONFINITE);
        assert_int_equal(mdq_q_from_axis_angle(v, nan_, y), MDQ_E_NONFINITE);
        assert_int_equal(mdq_q_from_axis_angle(v, inf_, y), MDQ_E_NONFINITE);
        assert_int_equal(mdq_q_hamiplus4(qn, H), MDQ_E_NONFINITE);
        assert_int_equal(mdq_dq_mul(x, xn, y), MDQ_E_NONFINITE);
        assert_int_equal(mdq_dq_inv(xn, y), MDQ_E_NONFINITE);
        assert_int_equal(mdq_dq_normalize(xn, y), MDQ_E_NONFINITE);
        assert_int_equal(mdq_dq_check_unit(xn), MDQ_E_NONFINITE);
        assert_int_equal(mdq_dq_from_qt(q, tn, y), MDQ_E_NONFINITE);
        assert_int_equal(mdq_dq_from_qt(qn, t, y), MDQ_E_NONFINITE);
        assert_int_equal(mdq_dq_from_rt(Rn, t, y), MDQ_E_NONFINITE);
        assert_int_equal(mdq_dq_to_rt(xn, R, t), MDQ_E_NONFINITE);
        assert_int_equal(mdq_dq_translation(xn, t), MDQ_E_NONFINITE);
        assert_int_equal(mdq_dq_haminus8(xn, H), MDQ_E_NONFINITE);
        assert_int_equal(mdq_dq_canonical(xn, y), MDQ_E_NONFINITE);
        for (i = 0; i < 16; ++i) Tn[i] = (i % 5 == 0);
        Tn[7] = inf_;
        assert_int_equal(mdq_dq_from_matrix4(Tn, y), MDQ_E_NONFINITE);
    }

    /* zero and non-unit quaternions */
    assert_int_equal(mdq_q_normalize(zq, y), MDQ_E_NOT_UNIT);
    assert_int_equal(mdq_q_to_matrix(zq, R), MDQ_E_NOT_UNIT);
    assert_int_equal(mdq_q_to_matrix(bigq, R), MDQ_E_NOT_UNIT);
    assert_int_equal(mdq_q_rotate(bigq, v, y), MDQ_E_NOT_UNIT);
    assert_int_equal(mdq_q_axis_angle(bigq, ax, &ang), MDQ_E_NOT_UNIT);
    assert_int_equal(mdq_dq_from_qt(zq, t, y), MDQ_E_NOT_UNIT);
    assert_int_equal(mdq_dq_from_qt(bigq, t, y), MDQ_E_NOT_UNIT);
    assert_int_equal(mdq_q_normalize(bigq, y), MDQ_OK);   /* any non-zero accepted */
    {
        double xz[8] = {0, 0, 0, 0, 1, 0, 0, 0}, xb[8] = {1.1, 0, 0, 0, 0, 0, 0, 0};
        double xpd[8] = {1, 0, 0, 0, 0.5, 0, 0, 0};          /* P.D = 0.5 */
        double xok[8] = {1.0005, 0, 0, 0, 0, 0, 0, 0};        /* within MDQ_UNIT_TOL */
        double zax[3] = {0, 0, 0};
        assert_int_equal(mdq_dq_normalize(xz, y), MDQ_E_NOT_UNIT);
        assert_int_equal(mdq_dq_check_unit(xz), MDQ_E_NOT_UNIT);
        assert_int_equal(mdq_dq_check_unit(xb), MDQ_E_NOT_UNIT);
        assert_int_equal(mdq_dq_check_unit(xpd), MDQ_E_NOT_UNIT);
        assert_int_equal(mdq_dq_inv(xb, y), MDQ_E_NOT_UNIT);
        assert_int_equal(mdq_dq_to_rt(xpd, R, t), MDQ_E_NOT_UNIT);
        assert_int_equal(mdq_dq_to_matrix4(xb, T), MDQ_E_NOT_UNIT);
        assert_int_equal(mdq_dq_translation(xb, t), MDQ_E_NOT_UNIT);
        assert_int_equal(mdq_dq_rotation_angle(xz, &ang), MDQ_E_NOT_UNIT);
        assert_int_equal(mdq_dq_check_unit(xok), MDQ_OK);
        assert_int_equal(mdq_dq_inv(xok, y), MDQ_OK);
        assert_true(fabs(y[0] - 1.0) < 1e-15);                /* normalised on the way */
        assert_int_equal(mdq_q_from_axis_angle(zax, 1.0, y), MDQ_E_RANGE);
    }

    /* matrices */
    assert_int_equal(mdq_q_from_matrix(Rrefl, y), MDQ_E_NOT_ORTHONORMAL);
    assert_int_equal(mdq_q_from_matrix(Rskew, y), MDQ_E_NOT_ORTHONORMAL);
    assert_int_equal(mdq_q_from_matrix(Rscale, y), MDQ_E_NOT_ORTHONORMAL);
    assert_int_equal(mdq_dq_from_rt(Rrefl, t, y), MDQ_E_NOT_ORTHONORMAL);
    assert_int_equal(mdq_dq_from_rt(Rskew, t, y), MDQ_E_NOT_ORTHONORMAL);
    {
        double Rm[9] = {-1, 0, 0, 0, -1, 0, 0, 0, -1};       /* -I: det -1 */
        double Rnear[9] = {1, 1e-4, 0, -1e-4, 1, 0, 0, 0, 1}; /* accepted, projected */
        double qq[4], Rb[9];
        int i, j, k;
        assert_int_equal(mdq_q_from_matrix(Rm, y), MDQ_E_NOT_ORTHONORMAL);
        assert_int_equal(mdq_q_from_matrix(Rnear, qq), MDQ_OK);
        assert_true(fabs(qq[0] * qq[0] + qq[1] * qq[1] + qq[2] * qq[2] + qq[3] * qq[3] - 1) < 1e-15);
        mdq_q_to_matrix(qq, Rb);
        for (i = 0; i < 3; ++i)
            for (j = 0; j < 3; ++j) {
                double g = 0;
                for (k = 0; k < 3; ++k) g += Rb[3 * k + i] * Rb[3 * k + j];
                assert_true(fabs(g - (i == j)) < 1e-15);
            }
    }
    {
        double T4[16] = {1, 0, 0, 1, 0, 1, 0, 2, 0, 0, 1, 3, 0, 0, 0, 1};
        assert_int_equal(mdq_dq_from_matrix4(T4, y), MDQ_OK);
        T4[15] = 2;
        assert_int_equal(mdq_dq_from_matrix4(T4, y), MDQ_E_NOT_ORTHONORMAL);
        T4[15] = 1; T4[13] = 0.5;
        assert_int_equal(mdq_dq_from_matrix4(T4, y), MDQ_E_NOT_ORTHONORMAL);
        T4[13] = 0; T4[10] = -1;
        assert_int_equal(mdq_dq_from_matrix4(T4, y), MDQ_E_NOT_ORTHONORMAL);
    }
}

static void test_status_names(void **state)
{
    static const char *const names[] = {"ok", "null", "nonfinite", "not-unit",
        "not-orthonormal", "range", "too-few", "degenerate", "sign-ambiguous", "no-convergence", "full"};
    mdq_setup su;
    int i;
    (void)state;
    assert_int_equal(MDQ_STATUS_COUNT, (int)(sizeof names / sizeof names[0]));
    for (i = 0; i < MDQ_STATUS_COUNT; ++i) {
        int j;
        assert_string_equal(mdq_status_name((mdq_status)i), names[i]);
        assert_non_null(mdq_status_str((mdq_status)i));
        for (j = 0; j < i; ++j)
            assert_string_not_equal(mdq_status_str((mdq_status)i), mdq_status_str((mdq_status)j));
    }
    assert_string_equal(mdq_status_str(MDQ_STATUS_COUNT), "unknown status");
    assert_string_equal(mdq_status_str((mdq_status)-1), "unknown status");
    assert_string_equal(mdq_setup_name(MDQ_EYE_TO_HAND), "eye-to-hand");
    assert_string_equal(mdq_setup_name(MDQ_EYE_IN_HAND), "eye-in-hand");
    assert_int_equal(mdq_setup_parse("eye-in-hand", &su), MDQ_OK);
    assert_int_equal(su, MDQ_EYE_IN_HAND);
    assert_int_equal(mdq_setup_parse("eye-to-hand", &su), MDQ_OK);
    assert_int_equal(su, MDQ_EYE_TO_HAND);
    assert_int_equal(mdq_setup_parse("eye_in_hand", &su), MDQ_E_RANGE);
    assert_int_equal(mdq_setup_parse("", &su), MDQ_E_RANGE);
    assert_int_equal(mdq_setup_parse(NULL, &su), MDQ_E_NULL);
    assert_int_equal(mdq_setup_parse("eye-in-hand", NULL), MDQ_E_NULL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_associativity),
        cmocka_unit_test(test_conj_inv_identity),
        cmocka_unit_test(test_hamilton_matrices),
        cmocka_unit_test(test_rt_matrix_round_trips),
        cmocka_unit_test(test_translation_from_qt),
        cmocka_unit_test(test_axis_angle),
        cmocka_unit_test(test_normalize),
        cmocka_unit_test(test_canonical),
        cmocka_unit_test(test_aliasing),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_status_names),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
