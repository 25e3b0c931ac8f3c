/* test_mdqd_cov.c - mdqd with pose covariances (drivers/mdqd/cov.c) on memq://:
 * target_pose_t + target_pose_cov_t in either order give weighted samples; a pose without
 * a covariance is still used (unweighted); malformed covariances are dropped with a reason,
 * never a crash; the journal keeps the covariances (sample_cov_t) and replays bit for bit;
 * a journal without them (an older mdqd) loads unchanged, unweighted. */
#define _POSIX_C_SOURCE 200809L
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <lcm/eventlog.h>
#include <mdq_fs100_pose_t.h>
#include <mdq_sample_cov_t.h>
#include <mdq_status_t.h>
#include <mdq_target_pose_cov_t.h>
#include <mdq_target_pose_t.h>
#include "fs100_msg.h"

#include "daemon.h"
#include "send_target.h"

static const int64_t T0 = 1700000000000000LL;

typedef struct {
    lcm_t *lcm;
    mdqd *d;
    int64_t status_cov;            /* reason "cov" in the last MDQ_STATUS (-1: not listed) */
    mdq_status_t_subscription_t *sub;
} fixture;

static void on_status(const lcm_recv_buf_t *rb, const char *ch, const mdq_status_t *m, void *u)
{
    (void)rb;
    (void)ch;
    fixture *f = u;
    f->status_cov = -1;
    for (int i = 0; i < m->nreasons; i++)
        if (!strcmp(m->reasons[i], "cov")) f->status_cov = m->reason_counts[i];
}

static fixture *make(int pose_covariance)
{
    mdqd_config c;
    mdqd_config_default(&c);
    c.pairing = MDQD_PAIR_SETTLE;
    c.pose_covariance = pose_covariance;
    char err[256];
    assert_int_equal(mdqd_config_add_camera(&c, "ca_1:1:eye-to-hand", err, sizeof err), 0);
    fixture *f = calloc(1, sizeof *f);
    f->lcm = lcm_create("memq://");
    assert_non_null(f->lcm);
    f->d = calloc(1, sizeof *f->d);
    assert_int_equal(mdqd_init(f->d, &c, f->lcm, err, sizeof err), 0);
    f->d->core.quiet = 1;
    assert_int_equal(mdqd_subscribe(f->d, f->lcm), 0);
    assert_string_equal(f->d->in.ch_target_cov, "MDQ_TARGET_POSE_COV");
    f->sub = mdq_status_t_subscribe(f->lcm, "MDQ_STATUS", on_status, f);
    return f;
}

static void destroy(fixture *f)
{
    mdqd_fini(f->d);
    mdq_status_t_unsubscribe(f->lcm, f->sub);
    lcm_destroy(f->lcm);
    free(f->d);
    free(f);
}

static void pump(fixture *f)
{
    while (lcm_handle_timeout(f->lcm, 0) > 0) {
    }
}

static double urand(unsigned *s)
{
    *s = *s * 1103515245u + 12345u;
    return ((*s >> 8) & 0xFFFFFF) / 16777216.0;
}

static double nrand(unsigned *s)
{
    double u = urand(s) + 1e-12, v = urand(s);
    return sqrt(-2.0 * log(u)) * cos(6.283185307179586 * v);
}

/* Station k's covariance: diagonal, rotation sigma 2e-4..2e-3 rad, translation 0.02..0.4
   mm (far stations much worse), and a little correlation to exercise the upper triangle. */
static void station_cov(int k, double cov[21])
{
    double f = 1.0 + 9.0 * (k % 4) / 3.0;
    double d[6] = {2e-4 * f, 2e-4 * f, 1e-4 * f, 0.02 * f, 0.02 * f, 0.04 * f};
    int n = 0;
    for (int i = 0; i < 6; i++)
        for (int j = i; j < 6; j++, n++)
            cov[n] = i == j ? d[i] * d[i] : (i == 0 && j == 4 ? 0.3 * d[0] * d[4] : 0.0);
}

/* The scene's truth X (returned as Xi = conj(X)) and Y, the same in every test. */
static void scene_truth(double Xi[8], double Y[8])
{
    double ax[3] = {0.2, -0.5, 0.8}, ay[3] = {1, 0.3, 0}, q[4], X[8];
    double tx[3] = {1200, -300, 500}, ty[3] = {10, -20, 80};
    mdq_q_from_axis_angle(ax, 2.0, q);
    mdq_dq_from_qt(q, tx, X);
    mdq_q_from_axis_angle(ay, 0.4, q);
    mdq_dq_from_qt(q, ty, Y);
    mdq_dq_conj(X, Xi);
}

/* A random station: the flange pose ee and the board's true pose T in the camera frame. */
static void station_pose(unsigned *s, const double Xi[8], const double Y[8], double ee[8],
                         double T[8])
{
    double a[3] = {urand(s) - 0.5, urand(s) - 0.5, urand(s) - 0.5}, q[4], tmp[8];
    double tr[3] = {600 + 300 * (urand(s) - 0.5), 300 * (urand(s) - 0.5),
                    400 + 300 * (urand(s) - 0.5)};
    mdq_q_from_axis_angle(a, 2.0 * (urand(s) - 0.5), q);
    mdq_dq_from_qt(q, tr, ee);
    mdq_dq_mul(Xi, ee, tmp);
    mdq_dq_mul(tmp, Y, T);
}

/* P: T with the error e (rotation vector, then translation, camera frame):
   R = Exp(dtheta) R_hat, t = t_hat + dt. */
static void perturb(const double T[8], const double e[6], double P[8])
{
    double qe[4], pt[3], qn[4];
    mdq_q_from_axis_angle(e, sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]), qe);
    mdq_dq_translation(T, pt);
    mdq_q_mul(qe, T, qn);
    for (int i = 0; i < 3; i++) pt[i] += e[3 + i];
    mdq_dq_from_qt(qn, pt, P);
}

typedef enum { COV_AFTER, COV_BEFORE, COV_NONE } cov_order;

static void send_cov(fixture *f, int64_t t, const double T[8], const double cov[21])
{
    mdq_target_pose_cov_t m;
    m.utime = t;
    m.camera = "ca_1";
    mdq_dq_translation(T, m.position_mm);
    memcpy(m.orientation, T, 4 * sizeof(double));
    memcpy(m.cov, cov, sizeof m.cov);
    m.sigma_px = 0.1;
    mdq_target_pose_cov_t_publish(f->lcm, "MDQ_TARGET_POSE_COV", &m);
}

/* Eye-to-hand scene of `stations` stations (0.6 s still each, robot 100 Hz, camera 30 Hz);
   each station's camera pose carries noise drawn from station_cov; order(k) says how
   station k's covariances travel. */
static void run_scene(fixture *f, int stations, unsigned seed, cov_order (*order)(int k))
{
    unsigned s = seed;
    double Y[8], Xi[8];
    scene_truth(Xi, Y);
    int64_t t = T0;
    for (int k = 0; k < stations; k++) {
        double ee[8], T[8];
        station_pose(&s, Xi, Y, ee, T);
        /* noise from the covariance's diagonal (and the 0-4 correlation) */
        double cov[21], sd[6];
        station_cov(k, cov);
        int idx[6] = {0, 6, 11, 15, 18, 20};
        for (int i = 0; i < 6; i++) sd[i] = sqrt(cov[idx[i]]);
        double z0 = nrand(&s), e[6];
        e[0] = sd[0] * z0;
        e[1] = sd[1] * nrand(&s);
        e[2] = sd[2] * nrand(&s);
        e[3] = sd[3] * nrand(&s);
        e[4] = sd[4] * (0.3 * z0 + sqrt(1 - 0.09) * nrand(&s));
        e[5] = sd[5] * nrand(&s);
        double P[8];
        perturb(T, e, P);
        cov_order o = order(k);
        int64_t end = t + 600000, tc = t + 1000;
        for (int64_t tt = t; tt < end; tt += 10000) {
            mdq_fs100_pose_t m;
            assert_int_equal(mdq_fs100_msg_from_dq(ee, tt, 1, 16, -1, &m), MDQ_OK);
            mdq_fs100_pose_t_publish(f->lcm, "FS100_POSE", &m);
            while (tc <= tt) {
                if (o == COV_BEFORE) send_cov(f, tc, P, cov);
                send_target_pose(f->lcm, tc, "ca_1", P);
                if (o == COV_AFTER) send_cov(f, tc, P, cov);
                tc += 33333;
            }
            pump(f);
        }
        t = end;
    }
    mdqd_flush(f->d);
    pump(f);
}

static cov_order alternate(int k) { return k % 2 ? COV_BEFORE : COV_AFTER; }
static cov_order after(int k) { (void)k; return COV_AFTER; }
static cov_order none(int k) { (void)k; return COV_NONE; }
static cov_order third_none(int k) { return k == 3 ? COV_NONE : COV_AFTER; }

static void test_either_order_weighted(void **state)
{
    (void)state;
    fixture *f = make(1);
    run_scene(f, 12, 5, alternate);
    const mdqd_calib *c = &f->d->cal.calib[0];
    assert_int_equal(c->samples, 12);
    assert_int_equal(f->d->cal.samples_with_cov, 12);
    assert_true(c->judged && c->j.have_refined);
    assert_int_equal(c->j.rr.weighted, 1);
    assert_int_equal(c->j.rr.n_cov, 12);
    /* the noise was drawn from the covariances: the whitened chi-square per dof near 1 */
    assert_true(c->j.rr.cov_scale > 0.3 && c->j.rr.cov_scale < 3.0);
    assert_string_equal(res_judge_status_name(c->j.status), "ok");
    assert_int_equal(f->d->core.reasons[MDQD_R_COV], 0);
    assert_int_equal(f->d->core.reasons[MDQD_R_COV_UNMATCHED], 0);
    destroy(f);
}

/* Poses without covariances: still used, unweighted; one station without: a mixed set
   (the library's rule for mixed buffers decides, docs/lib/refine.md "Weighted samples"). */
static void test_pose_without_cov(void **state)
{
    (void)state;
    fixture *f = make(1);
    run_scene(f, 10, 7, none);
    const mdqd_calib *c = &f->d->cal.calib[0];
    assert_int_equal(c->samples, 10);
    assert_int_equal(c->j.rr.weighted, 0);
    assert_int_equal(c->j.rr.n_cov, 0);
    assert_string_equal(res_judge_status_name(c->j.status), "ok");
    destroy(f);
    f = make(1);
    run_scene(f, 10, 7, third_none);
    c = &f->d->cal.calib[0];
    assert_int_equal(c->samples, 10);
    assert_int_equal(c->j.rr.n_cov, 9);
    assert_int_equal(f->d->cal.samples_with_cov, 9);
    /* mixed: the library's rule uses both kinds (docs/lib/refine.md "Weighted samples") */
    assert_int_equal(c->j.rr.weighted, 1);
    assert_string_equal(res_judge_status_name(c->j.status), "ok");
    destroy(f);
    /* --no-pose-covariance: every covariance received, none used */
    f = make(0);
    run_scene(f, 10, 7, after);
    c = &f->d->cal.calib[0];
    assert_int_equal(c->samples, 10);
    assert_int_equal(c->j.rr.weighted, 0);
    assert_int_equal(c->j.rr.n_cov, 0);
    destroy(f);
}

static int encode_cov(const mdq_target_pose_cov_t *m, unsigned char *buf, int cap)
{
    int n = mdq_target_pose_cov_t_encoded_size(m);
    assert_true(n <= cap);
    assert_int_equal(mdq_target_pose_cov_t_encode(buf, 0, cap, m), n);
    return n;
}

static void test_malformed_cov(void **state)
{
    (void)state;
    fixture *f = make(1);
    mdqd *d = f->d;
    double cov[21];
    station_cov(0, cov);
    mdq_target_pose_cov_t m;
    m.utime = T0;
    m.camera = "ca_1";
    double p[3] = {10, 20, 600}, q[4] = {1, 0, 0, 0};
    memcpy(m.position_mm, p, sizeof p);
    memcpy(m.orientation, q, sizeof q);
    memcpy(m.cov, cov, sizeof cov);
    m.sigma_px = 0.1;
    unsigned char buf[1024], tmp[1024];
    int n = encode_cov(&m, buf, sizeof buf);
    assert_int_equal(mdqd_wire_target_pose_cov(buf, n), 0);
    /* wrong sizes: every truncation, and extra bytes */
    for (int k = 0; k < n; k++) assert_int_equal(mdqd_wire_target_pose_cov(buf, k), -1);
    memcpy(tmp, buf, (size_t)n);
    tmp[n] = 0;
    assert_int_equal(mdqd_wire_target_pose_cov(tmp, n + 1), -1);
    int64_t dec0 = d->core.decode_errors;
    mdqd_dispatch(d, "MDQ_TARGET_POSE_COV", buf, n - 3);
    mdqd_dispatch(d, "MDQ_TARGET_POSE_COV", tmp, n + 1);
    assert_int_equal(d->core.decode_errors, dec0 + 2);
    /* a string length that runs past the end */
    memcpy(tmp, buf, (size_t)n);
    tmp[16] = 0x7f;
    mdqd_dispatch(d, "MDQ_TARGET_POSE_COV", tmp, n);
    assert_int_equal(d->core.decode_errors, dec0 + 3);
    /* NaN */
    mdq_target_pose_cov_t b = m;
    b.cov[7] = NAN;
    n = encode_cov(&b, buf, sizeof buf);
    mdqd_dispatch(d, "MDQ_TARGET_POSE_COV", buf, n);
    assert_int_equal(d->core.reasons[MDQD_R_NONFINITE], 1);
    b = m;
    b.sigma_px = INFINITY;
    n = encode_cov(&b, buf, sizeof buf);
    mdqd_dispatch(d, "MDQ_TARGET_POSE_COV", buf, n);
    assert_int_equal(d->core.reasons[MDQD_R_NONFINITE], 2);
    /* not positive definite: a negative variance; a correlation > 1; all zero */
    b = m;
    b.cov[15] = -1e-4;
    n = encode_cov(&b, buf, sizeof buf);
    mdqd_dispatch(d, "MDQ_TARGET_POSE_COV", buf, n);
    b = m;
    b.cov[1] = 2.0 * sqrt(cov[0] * cov[6]);
    n = encode_cov(&b, buf, sizeof buf);
    mdqd_dispatch(d, "MDQ_TARGET_POSE_COV", buf, n);
    b = m;
    memset(b.cov, 0, sizeof b.cov);
    n = encode_cov(&b, buf, sizeof buf);
    mdqd_dispatch(d, "MDQ_TARGET_POSE_COV", buf, n);
    assert_int_equal(d->core.reasons[MDQD_R_COV], 3);
    /* unknown camera */
    b = m;
    b.camera = "nope";
    n = encode_cov(&b, buf, sizeof buf);
    mdqd_dispatch(d, "MDQ_TARGET_POSE_COV", buf, n);
    assert_int_equal(d->core.reasons[MDQD_R_UNKNOWN_CAMERA], 1);
    /* a good covariance whose pose differs from its target pose: refused, pose still used */
    b = m;
    b.position_mm[0] += 1.0;
    n = encode_cov(&b, buf, sizeof buf);
    mdqd_dispatch(d, "MDQ_TARGET_POSE_COV", buf, n);
    mdq_target_pose_t t = {T0, "ca_1", {p[0], p[1], p[2]}, {1, 0, 0, 0}, 0.1};
    int tn = mdq_target_pose_t_encoded_size(&t);
    assert_int_equal(mdq_target_pose_t_encode(tmp, 0, sizeof tmp, &t), tn);
    mdqd_dispatch(d, "MDQ_TARGET_POSE", tmp, tn);
    assert_int_equal(d->core.reasons[MDQD_R_COV], 4);
    assert_int_equal(d->pair.nqueue, 1);
    assert_int_equal(d->pair.queue[0].has_cov, 0);
    assert_int_equal(d->pair.queue[0].wait_cov, 0);
    /* random bytes on the channel never crash */
    unsigned s = 3;
    n = encode_cov(&m, buf, sizeof buf);
    for (int it = 0; it < 20000; it++) {
        memcpy(tmp, buf, (size_t)n);
        int flips = 1 + (int)(urand(&s) * 4);
        for (int j = 0; j < flips; j++)
            tmp[(int)(urand(&s) * n)] = (unsigned char)(urand(&s) * 256);
        mdqd_dispatch(d, "MDQ_TARGET_POSE_COV", tmp, n);
    }
    /* evicted unmatched covariances are counted; memory stays MDQD_COV_PENDING */
    int64_t um0 = d->core.reasons[MDQD_R_COV_UNMATCHED];
    for (int i = 0; i < MDQD_COV_PENDING + 5; i++) {
        b = m;
        b.utime = T0 + 1000000 + i;
        n = encode_cov(&b, buf, sizeof buf);
        mdqd_dispatch(d, "MDQ_TARGET_POSE_COV", buf, n);
    }
    assert_true(d->core.reasons[MDQD_R_COV_UNMATCHED] >= um0 + 5);
    mdqd_publish_status(d, mdqd_wall_us());
    pump(f);
    assert_true(f->status_cov >= 4);
    destroy(f);
}

static int count_channel(const char *path, const char *channel)
{
    FILE *fp = fopen(path, "rb");
    assert_non_null(fp);
    static unsigned char data[1 << 16];
    char chan[MDQD_NAME_LEN];
    int len, n = 0;
    while (mdqd_log_read(fp, chan, data, (int)sizeof data, &len, NULL) == 1)
        n += strcmp(chan, channel) == 0;
    fclose(fp);
    return n;
}

static void test_journal_keeps_cov(void **state)
{
    (void)state;
    char dir[] = "/tmp/mdqd_cov_XXXXXX", path[600], err[512];
    assert_non_null(mkdtemp(dir));
    snprintf(path, sizeof path, "%s/mdqd-journal.lcmlog", dir);
    fixture *f = make(1);
    assert_int_equal(mdqd_resume(f->d, dir, err, sizeof err), 0);
    run_scene(f, 12, 9, third_none);
    res_judgement live = f->d->cal.calib[0].j;
    assert_int_equal(live.rr.n_cov, 11);
    destroy(f);
    assert_int_equal(count_channel(path, "MDQ_SAMPLE"), 12);
    assert_int_equal(count_channel(path, "MDQ_SAMPLE_COV"), 11);
    /* replayed twice: the same judgement, bit for bit, with the covariances */
    for (int run = 0; run < 2; run++) {
        f = make(1);
        assert_int_equal(mdqd_resume(f->d, dir, err, sizeof err), 0);
        const mdqd_calib *c = &f->d->cal.calib[0];
        assert_int_equal(f->d->core.journal_samples, 12);
        assert_int_equal(c->j.rr.n_cov, 11);
        assert_memory_equal(c->j.X, live.X, sizeof live.X);
        assert_memory_equal(&c->j.rr.sigma_translation, &live.rr.sigma_translation,
                            sizeof(double));
        destroy(f);
    }
    /* a covariance record whose sample never came (a crash between the two): ignored */
    {
        mdq_sample_cov_t r;
        memset(&r, 0, sizeof r);
        r.utime = T0 + 999000000LL;
        r.camera = "ca_1";
        r.group = 1;
        station_cov(0, r.cov);
        r.sigma_px = 0.1;
        r.images = 1;
        unsigned char b[512];
        int n = mdq_sample_cov_t_encode(b, 0, sizeof b, &r);
        assert_true(n > 0);
        lcm_eventlog_t *log = lcm_eventlog_create(path, "a");
        assert_non_null(log);
        lcm_eventlog_event_t ev = {0, r.utime, 14, n, "MDQ_SAMPLE_COV", b};
        assert_int_equal(lcm_eventlog_write_event(log, &ev), 0);
        lcm_eventlog_destroy(log);
        f = make(1);
        assert_int_equal(mdqd_resume(f->d, dir, err, sizeof err), 0);
        assert_int_equal(f->d->core.journal_samples, 12);
        assert_memory_equal(f->d->cal.calib[0].j.X, live.X, sizeof live.X);
        destroy(f);
    }
    unlink(path);
    /* a journal written before covariances (sample_t only): loads unchanged, unweighted */
    f = make(1);
    assert_int_equal(mdqd_resume(f->d, dir, err, sizeof err), 0);
    run_scene(f, 10, 9, none);
    res_judgement old = f->d->cal.calib[0].j;
    destroy(f);
    assert_int_equal(count_channel(path, "MDQ_SAMPLE_COV"), 0);
    f = make(1);
    assert_int_equal(mdqd_resume(f->d, dir, err, sizeof err), 0);
    assert_int_equal(f->d->core.journal_samples, 10);
    assert_int_equal(f->d->cal.calib[0].j.rr.n_cov, 0);
    assert_int_equal(f->d->cal.calib[0].j.rr.weighted, 0);
    assert_memory_equal(f->d->cal.calib[0].j.X, old.X, sizeof old.X);
    destroy(f);
    unlink(path);
    rmdir(dir);
}

/* Past MDQD_JUDGE_ALL samples the published estimate is the incremental one over every
   sample (mdq_refine_inc_add_cov): weighted, and at convergence the full weighted
   refinement over the same samples. */
static void test_incremental_weighted(void **state)
{
    (void)state;
    fixture *f = make(1);
    static mdq_refine_sample store[400];
    mdq_refine_buffer buf;
    assert_int_equal(mdq_refine_init(&buf, MDQ_EYE_TO_HAND, store, 400), MDQ_OK);
    unsigned s = 21;
    double Y[8], Xi[8];
    scene_truth(Xi, Y);
    const int n = 300;
    for (int k = 0; k < n; k++) {
        double ee[8], T[8];
        station_pose(&s, Xi, Y, ee, T);
        mdqd_cov c;
        station_cov(k, c.cov);
        c.sigma_px = 0.1;
        c.images = 1;
        int idx[6] = {0, 6, 11, 15, 18, 20};
        double e[6], P[8];
        for (int i = 0; i < 6; i++) e[i] = sqrt(c.cov[idx[i]]) * nrand(&s);
        e[4] = sqrt(c.cov[18]) * (0.3 * e[0] / sqrt(c.cov[0]) + sqrt(0.91) * nrand(&s));
        perturb(T, e, P);
        int64_t t = T0 + 33333LL * k;
        assert_int_equal(mdqd_accept(&f->d->cal, 0, t, t, ee, P, 1, &c, 0), 0);
        assert_int_equal(mdq_refine_add_cov(&buf, ee, P, c.cov), MDQ_OK);
    }
    mdqd_flush(f->d);
    const mdqd_calib *c = &f->d->cal.calib[0];
    assert_true(c->inc_on && c->inc_ok);
    assert_int_equal(c->j.rr.weighted, 1);
    assert_int_equal(c->j.rr.n_cov, n);
    static mdq_refine_detail det[400];
    mdq_refine_result full;
    assert_int_equal(mdq_refine_solve(&buf, NULL, &full, det), MDQ_OK);
    assert_int_equal(full.weighted, 1);
    double xi[8], e8[8], ang, ta[3], tb[3], dt = 0;
    mdq_dq_inv(full.X, xi);
    mdq_dq_mul(xi, c->j.X, e8);
    mdq_dq_rotation_angle(e8, &ang);
    mdq_dq_translation(full.X, ta);
    mdq_dq_translation(c->j.X, tb);
    for (int i = 0; i < 3; i++) dt += (ta[i] - tb[i]) * (ta[i] - tb[i]);
    print_message("incremental vs full weighted refinement over %d samples: %.2g of sigma_rot, "
                  "%.2g of sigma_trans; sigma %.4g vs %.4g mm\n", n,
                  fabs(ang) / full.sigma_rotation_rad, sqrt(dt) / full.sigma_translation,
                  c->j.rr.sigma_translation, full.sigma_translation);
    assert_true(fabs(ang) < 0.05 * full.sigma_rotation_rad);
    assert_true(sqrt(dt) < 0.05 * full.sigma_translation);
    assert_true(fabs(c->j.rr.sigma_translation / full.sigma_translation - 1) < 0.05);
    destroy(f);
}

/* corner_model (mdqd.h): edge by default; radial when asked, or when a config from before
   sets corner_bias_px alone (its meaning kept); anything else refused with a reason. */
static void test_corner_model_config(void **state)
{
    (void)state;
    const struct {
        const char *yaml;
        int rc, radial;
        double bias;
    } cases[] = {
        {"pose_covariance: 1\n", 0, 0, MDQ_BOARD_COV_RADIAL_BIAS_PX},
        {"corner_model: edge\n", 0, 0, MDQ_BOARD_COV_RADIAL_BIAS_PX},
        {"corner_model: radial\n", 0, 1, MDQ_BOARD_COV_RADIAL_BIAS_PX},
        {"corner_bias_px: 0.01\n", 0, 1, 0.01},
        {"corner_model: radial\ncorner_bias_px: 0.15\n", 0, 1, 0.15},
        {"corner_model: edge\ncorner_bias_px: 0.15\n", 0, 0, 0.15},
        {"corner_model: cells\n", -1, 0, 0},
        {"corner_model: 1\n", -1, 0, 0},
    };
    char dir[] = "/tmp/mdqd_cm_XXXXXX", path[64], err[512];
    assert_non_null(mkdtemp(dir));
    snprintf(path, sizeof path, "%s/c.yaml", dir);
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        FILE *y = fopen(path, "w");
        assert_non_null(y);
        fprintf(y, "%%YAML:1.0\n---\n%s", cases[i].yaml);
        fclose(y);
        mdqd_config c;
        mdqd_config_default(&c);
        err[0] = 0;
        assert_int_equal(mdqd_config_load(path, &c, err, sizeof err), cases[i].rc);
        if (cases[i].rc == 0) {
            assert_int_equal(c.corner_model_radial, cases[i].radial);
            assert_true(c.corner_bias_px == cases[i].bias);
        } else {
            assert_non_null(strstr(err, "corner_model must be edge or radial"));
        }
    }
    unlink(path);
    rmdir(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_either_order_weighted),
        cmocka_unit_test(test_pose_without_cov),
        cmocka_unit_test(test_malformed_cov),
        cmocka_unit_test(test_journal_keeps_cov),
        cmocka_unit_test(test_incremental_weighted),
        cmocka_unit_test(test_corner_model_config),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
