/* test_mdqd_scale.c - mdqd at scale: file:// replay is bit-identical between
 * runs, sigmas stay valid past 2048 samples, a long session lands on the truth within its
 * sigmas and within 1.05x of a full refine, and mdq_refine_inc's contract (mdq.h). */
#define _POSIX_C_SOURCE 200809L
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <mdq_calibration_t.h>
#include <mdq_fs100_pose_t.h>
#include <mdq_target_pose_t.h>
#include "fs100_msg.h"

#include "daemon.h"
#include "scale_synth.h"

static const int64_t T0 = 1700000000000000LL;

/* ------------------------------------------------ a generated 30 Hz log ---- */

static void write_event(lcm_eventlog_t *log, int64_t t, const char *ch, void *data, int len)
{
    lcm_eventlog_event_t ev;
    memset(&ev, 0, sizeof ev);
    ev.timestamp = t;
    ev.channel = (char *)ch;
    ev.channellen = (int32_t)strlen(ch);
    ev.data = data;
    ev.datalen = len;
    assert_int_equal(lcm_eventlog_write_event(log, &ev), 0);
}

/* The robot moves smoothly all the time (interpolate pairing): T_robot_ee(t). */
static void robot_at(int64_t t_us, double ee[8])
{
    double s = (double)(t_us - T0) * 1e-6;
    double w[3] = {0.6 * sin(0.7 * s), 0.6 * sin(0.53 * s + 1.0), 0.6 * sin(0.31 * s + 2.0)};
    double tr[3] = {600 + 200 * sin(0.4 * s), 200 * sin(0.45 * s + 0.5),
                    500 + 200 * sin(0.37 * s + 1.0)};
    mdqd_synth_pose(w, tr, ee);
}

/* seconds of robot poses at 100 Hz and target poses of camera ca_1 at 30 Hz (noise 1 mrad,
   0.5 mm), truth from mdqd_synth; returns the number of images */
static int make_log(const char *path, int seconds)
{
    mdqd_synth g;
    mdqd_synth_init(&g, 77, 1e-3, 0.5);
    lcm_eventlog_t *log = lcm_eventlog_create(path, "w");
    assert_non_null(log);
    unsigned char buf[1024];
    int64_t end = T0 + (int64_t)seconds * 1000000, tc = T0 + 100000;
    int images = 0;
    for (int64_t t = T0; t < end; t += 10000) {
        double ee[8];
        robot_at(t, ee);
        mdq_fs100_pose_t m;
        assert_int_equal(mdq_fs100_msg_from_dq(ee, t, 1, 16, -1, &m), MDQ_OK);
        int n = mdq_fs100_pose_t_encode(buf, 0, sizeof buf, &m);
        assert_true(n > 0);
        write_event(log, t, "FS100_POSE", buf, n);
        while (tc + 20000 <= t) { /* the image arrives 20 ms after it was taken */
            double e[8], c[8], noise[8], meas[8], w[3], tr[3];
            robot_at(tc, e);
            mdq_dq_mul(g.Xinv, e, c);
            mdq_dq_mul(c, g.Y, e);
            for (int i = 0; i < 3; i++) w[i] = g.noise_rad * mdqd_synth_gauss(&g);
            for (int i = 0; i < 3; i++) tr[i] = g.noise_mm * mdqd_synth_gauss(&g);
            mdqd_synth_pose(w, tr, noise);
            mdq_dq_mul(e, noise, meas);
            mdq_dq_normalize(meas, meas);
            mdq_target_pose_t tp;
            tp.utime = tc;
            tp.camera = (char *)"ca_1";
            mdq_dq_translation(meas, tp.position_mm);
            memcpy(tp.orientation, meas, 4 * sizeof(double));
            tp.reprojection_px = 0.1;
            n = mdq_target_pose_t_encode(buf, 0, sizeof buf, &tp);
            assert_true(n > 0);
            write_event(log, t, "MDQ_TARGET_POSE", buf, n);
            tc += 33333;
            images++;
        }
    }
    lcm_eventlog_destroy(log);
    return images;
}

typedef struct {
    uint64_t hash;           /* FNV-1a over every published calibration's values */
    int n, ok_past_2048, bad_sigma_past_2048;
} seen;

static void fnv(uint64_t *h, const void *p, size_t n)
{
    const unsigned char *b = p;
    for (size_t i = 0; i < n; i++) *h = (*h ^ b[i]) * 1099511628211ull;
}

static void on_calib(const lcm_recv_buf_t *rb, const char *ch, const mdq_calibration_t *m,
                     void *u)
{
    (void)rb;
    (void)ch;
    seen *s = u;
    if (strchr(m->camera, '>')) return;
    s->n++;
    fnv(&s->hash, m->dq, sizeof m->dq);
    fnv(&s->hash, &m->samples, sizeof m->samples);
    fnv(&s->hash, &m->sigma_rotation_rad, sizeof m->sigma_rotation_rad);
    fnv(&s->hash, &m->sigma_translation_mm, sizeof m->sigma_translation_mm);
    fnv(&s->hash, &m->residual_rotation_rad, sizeof m->residual_rotation_rad);
    fnv(&s->hash, &m->residual_translation_mm, sizeof m->residual_translation_mm);
    fnv(&s->hash, m->status, strlen(m->status));
    if (m->samples > 2048 && !strcmp(m->status, "ok")) {
        s->ok_past_2048++;
        if (!(m->sigma_rotation_rad > 0 && m->sigma_translation_mm > 0 &&
              isfinite(m->sigma_rotation_rad) && isfinite(m->sigma_translation_mm)))
            s->bad_sigma_past_2048++;
    }
}

/* One file:// replay (mdqd_replay_log, what `mdqd --lcm-url file://...` does) publishing
   on memq://; the final X in X. */
static seen replay(const char *path, double X[8], int64_t *samples)
{
    mdqd_config c;
    char err[512];
    mdqd_config_default(&c);
    c.pairing = MDQD_PAIR_INTERPOLATE;
    c.clock_auto = 0;
    c.clock_offset_us = 0;
    assert_int_equal(mdqd_config_add_camera(&c, "ca_1:1:eye-to-hand", err, sizeof err), 0);
    lcm_t *pub = lcm_create("memq://");
    assert_non_null(pub);
    seen s = {14695981039346656037ull, 0, 0, 0};
    mdq_calibration_t_subscription_t *sub =
        mdq_calibration_t_subscribe(pub, "MDQ_CALIBRATION", on_calib, &s);
    mdqd *d = calloc(1, sizeof *d);
    assert_non_null(d);
    assert_int_equal(mdqd_init(d, &c, pub, err, sizeof err), 0);
    d->core.quiet = 1;
    assert_int_equal(mdqd_replay_log(d, path, 0.0, NULL, NULL, NULL, err, sizeof err), 0);
    mdqd_flush(d);
    while (lcm_handle_timeout(pub, 0) > 0) {
    }
    memcpy(X, d->cal.calib[0].res.dq, 8 * sizeof(double));
    *samples = d->cal.calib[0].samples;
    mdqd_fini(d);
    free(d);
    mdq_calibration_t_unsubscribe(pub, sub);
    lcm_destroy(pub);
    return s;
}

static void test_replay_bit_identical(void **state)
{
    (void)state;
    char path[] = "/tmp/mdqd_scale_XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    close(fd);
    int images = make_log(path, 90); /* 2700 images, 9000 robot poses */
    double X1[8], X2[8];
    int64_t n1, n2;
    seen a = replay(path, X1, &n1), b = replay(path, X2, &n2);
    unlink(path);
    assert_true(n1 > images - 10);   /* every image pairs (a few at the start lack poses) */
    assert_true(n1 > 2048);
    assert_int_equal(n1, n2);
    assert_int_equal(a.n, b.n);
    assert_true(a.hash == b.hash);   /* every published value, bit for bit */
    assert_memory_equal(X1, X2, sizeof X1);
    /* past 2048 samples every ok estimate carries its error bars */
    assert_true(a.ok_past_2048 > 500);
    assert_int_equal(a.bad_sigma_past_2048, 0);
    mdqd_synth g;
    mdqd_synth_init(&g, 77, 1e-3, 0.5);
    double er, et;
    mdqd_synth_error(g.X, X1, &er, &et);
    assert_true(er < 1e-3);          /* 0.06 deg: interpolation at 100 Hz adds a little */
    assert_true(et < 0.5);
}

/* ------------------------------------------------------------ fixtures ---- */

/* mdqd with one eye-to-hand camera (group 1), no LCM, quiet */
static mdqd *new_daemon(void)
{
    mdqd_config c;
    char err[512];
    mdqd_config_default(&c);
    assert_int_equal(mdqd_config_add_camera(&c, "cam:1:eye-to-hand", err, sizeof err), 0);
    mdqd *d = calloc(1, sizeof *d);
    assert_non_null(d);
    assert_int_equal(mdqd_init(d, &c, NULL, err, sizeof err), 0);
    d->core.quiet = 1;
    return d;
}

/* sample i (1/30 s apart) into the reference buffer and into mdqd's calibration 0 */
static void accept_sample(mdqd *d, mdq_refine_buffer *buf, int i, const double robot[8],
                          const double target[8])
{
    assert_int_equal(mdq_refine_add(buf, robot, target), MDQ_OK);
    assert_int_equal(mdqd_accept(&d->cal, 0, T0 + 33333LL * i, T0 + 33333LL * i, robot, target, 1,
                                 NULL, 0), 0);
}

/* what --result does at the end of a session (the estimate over every stored sample) */
static void write_result(mdqd *d)
{
    FILE *f = tmpfile();
    assert_non_null(f);
    assert_int_equal(mdqd_write_result(d, f), 0);
    fclose(f);
}

/* n samples of g into buf (over st), and their poses */
static void fill(mdqd_synth *g, mdq_refine_buffer *buf, mdq_refine_sample *st, int n,
                 double (*robot)[8], double (*target)[8])
{
    assert_int_equal(mdq_refine_init(buf, MDQ_EYE_TO_HAND, st, n), MDQ_OK);
    for (int i = 0; i < n; i++) {
        mdqd_synth_next(g, robot[i], target[i]);
        assert_int_equal(mdq_refine_add(buf, robot[i], target[i]), MDQ_OK);
    }
}

/* ------------------------------------------------------- a long session ---- */

#define LONG_N 8000

static void test_long_session(void **state)
{
    (void)state;
    mdqd *d = new_daemon();
    mdqd_synth g;
    mdqd_synth_init(&g, 4242, 2e-3, 0.8);
    mdq_refine_sample *all = malloc(LONG_N * sizeof *all);
    mdq_refine_detail *det = malloc(LONG_N * sizeof *det);
    assert_non_null(all);
    assert_non_null(det);
    mdq_refine_buffer buf;
    assert_int_equal(mdq_refine_init(&buf, MDQ_EYE_TO_HAND, all, LONG_N), MDQ_OK);
    int ok_seen = 0, missing = 0;
    double robot[8], target[8];
    const mdqd_calib *k = &d->cal.calib[0];
    for (int i = 0; i < LONG_N; i++) {
        mdqd_synth_next(&g, robot, target);
        accept_sample(d, &buf, i, robot, target);
        if (k->usable && k->j.status == RES_JUDGE_OK) ok_seen = 1;
        if (ok_seen && !(k->usable && k->j.have_refined && k->j.rr.sigma_valid &&
                         k->j.rr.sigma_rotation_rad > 0 && k->j.rr.sigma_translation > 0))
            missing++;
    }
    assert_true(ok_seen);
    assert_int_equal(missing, 0);
    assert_int_equal(k->inc_on, 1);
    assert_int_equal(k->inc.n + k->inc.n_outliers, LONG_N);
    assert_true(k->inc.n_outliers <= 2);
    /* the stored subset: bounded, evenly spread over the session, in order */
    assert_true(k->rbuf.n <= MDQD_REFINE_CAP && k->rbuf.n >= MDQD_REFINE_CAP / 2);
    assert_true(k->stride >= LONG_N / MDQD_REFINE_CAP && (k->stride & (k->stride - 1)) == 0);
    for (int i = 1; i < k->rbuf.n; i++)
        assert_true(d->cal.sample_utime[0][i] - d->cal.sample_utime[0][i - 1] == 33333LL * k->stride);
    /* published X against the truth, within its sigmas */
    double er, et;
    mdqd_synth_error(g.X, k->j.X, &er, &et);
    assert_true(er < 3.0 * k->j.rr.sigma_rotation_rad);
    assert_true(et < 3.0 * k->j.rr.sigma_translation);
    /* and within 1.05x of a full refine over every sample (or 0.05 sigma of it) */
    mdq_refine_result rr;
    assert_int_equal(mdq_refine_solve(&buf, NULL, &rr, det), MDQ_OK);
    double fr, ft, pr, pt;
    mdqd_synth_error(g.X, rr.X, &fr, &ft);
    mdqd_synth_error(rr.X, k->j.X, &pr, &pt);
    assert_true(er <= 1.05 * fr || pr < 0.05 * rr.sigma_rotation_rad);
    assert_true(et <= 1.05 * ft || pt < 0.05 * rr.sigma_translation);
    assert_true(fabs(k->j.rr.sigma_rotation_rad / rr.sigma_rotation_rad - 1) < 0.05);
    assert_true(fabs(k->j.rr.sigma_translation / rr.sigma_translation - 1) < 0.05);
    /* --result carries the estimate over every sample too */
    write_result(d);
    mdqd_synth_error(g.X, k->j.X, &er, &et);
    assert_true(er < 3.0 * k->j.rr.sigma_rotation_rad);
    free(all);
    free(det);
    mdqd_fini(d);
    free(d);
}

/* ------------------------------------------------ mdq_refine_inc (lib) ---- */

static void test_refine_inc_contract(void **state)
{
    (void)state;
    enum { N = 400 };
    static mdq_refine_sample st[N];
    static mdq_refine_detail det[N];
    mdqd_synth g;
    mdqd_synth_init(&g, 99, 1e-3, 0.5);
    mdq_refine_buffer buf;
    double robot[N][8], target[N][8];
    fill(&g, &buf, st, N, robot, target);
    mdq_refine_options o;
    mdq_refine_options_default(&o);
    o.outlier_threshold = 0; /* the plain ML fit: what inc without gates computes */
    mdq_refine_result full, r1, r2;
    assert_int_equal(mdq_refine_solve(&buf, &o, &full, det), MDQ_OK);
    /* seed 2 mrad / 1 mm off the truth */
    double w[3] = {2e-3, -1e-3, 1e-3}, t[3] = {1, 0, -0.5}, d[8], X0[8];
    mdqd_synth_pose(w, t, d);
    mdq_dq_mul(g.X, d, X0);
    mdq_refine_inc inc;
    double one[8] = {1, 0, 0, 0, 0, 0, 0, 0};
    assert_int_equal(mdq_refine_inc_init(NULL, MDQ_EYE_TO_HAND, X0, g.Y, 1e-3, 0.5, 0), MDQ_E_NULL);
    assert_int_equal(mdq_refine_inc_init(&inc, MDQ_EYE_TO_HAND, X0, g.Y, 0.0, 0.5, 0), MDQ_E_RANGE);
    assert_int_equal(mdq_refine_inc_init(&inc, MDQ_EYE_TO_HAND, X0, g.Y, 1e-3, 0.5, -1), MDQ_E_RANGE);
    assert_int_equal(mdq_refine_inc_init(&inc, MDQ_EYE_TO_HAND, X0, g.Y, 1e-3, 0.5, 0), MDQ_OK);
    assert_int_equal(mdq_refine_inc_solve(&inc, &r1), MDQ_E_TOO_FEW);
    double bad[8] = {2, 0, 0, 0, 0, 0, 0, 0};
    assert_int_equal(mdq_refine_inc_add(&inc, bad, one), MDQ_E_NOT_UNIT);
    assert_int_equal(inc.n, 0);
    for (int i = 0; i < N; i++)
        assert_int_equal(mdq_refine_inc_add(&inc, robot[i], target[i]), MDQ_OK);
    assert_int_equal(mdq_refine_inc_solve(&inc, &r1), MDQ_OK);
    assert_int_equal(r1.sigma_valid, 1);
    assert_int_equal(r1.n_inliers, N);
    double pr, pt;
    mdqd_synth_error(full.X, r1.X, &pr, &pt);
    assert_true(pr < 0.05 * full.sigma_rotation_rad);   /* one GN step from 2 mrad off */
    assert_true(pt < 0.05 * full.sigma_translation);
    assert_true(fabs(r1.sigma_rotation_rad / full.sigma_rotation_rad - 1) < 0.05);
    assert_true(fabs(r1.sigma_translation / full.sigma_translation - 1) < 0.05);
    assert_true(fabs(r1.noise_rotation_rad / full.noise_rotation_rad - 1) < 0.05);
    /* relinearised at its own solution: the same estimate (the linear model moved) */
    assert_int_equal(mdq_refine_inc_relinearise(&inc, r1.X, r1.Y), MDQ_OK);
    assert_int_equal(mdq_refine_inc_solve(&inc, &r2), MDQ_OK);
    mdqd_synth_error(r1.X, r2.X, &pr, &pt);
    assert_true(pr < 1e-3 * full.sigma_rotation_rad);
    assert_true(pt < 1e-3 * full.sigma_translation);
    /* a gate: a gross outlier is counted, not added */
    mdq_refine_inc gated;
    assert_int_equal(mdq_refine_inc_init(&gated, MDQ_EYE_TO_HAND, r1.X, r1.Y, 1e-3, 0.5, 4.0),
                     MDQ_OK);
    for (int i = 0; i < N; i++)
        assert_int_equal(mdq_refine_inc_add(&gated, robot[i], target[i]), MDQ_OK);
    double far[8];
    w[0] = 0.1;
    mdqd_synth_pose(w, t, d);
    mdq_dq_mul(target[0], d, far);
    assert_int_equal(mdq_refine_inc_add(&gated, robot[0], far), MDQ_OK);
    assert_int_equal(gated.n, N);
    assert_int_equal(gated.n_outliers, 1);
}


/* add_stored is inc_add over a buffer, bit for bit; merge adds two halves at one point */
static void test_refine_inc_stored_merge(void **state)
{
    (void)state;
    enum { N = 300 };
    static mdq_refine_sample st[N];
    static mdq_refine_detail det[N];
    static double robot[N][8], target[N][8];
    mdqd_synth g;
    mdqd_synth_init(&g, 5, 2e-3, 1.0);
    mdq_refine_buffer buf;
    fill(&g, &buf, st, N, robot, target);
    double w[3] = {0.2, 0, 0}, t[3] = {0, 0, 0}, dd[8];
    mdqd_synth_pose(w, t, dd);
    mdq_dq_mul(target[7], dd, target[7]);          /* one gross outlier (0.2 rad) */
    mdq_refine_init(&buf, MDQ_EYE_TO_HAND, st, N);
    for (int i = 0; i < N; i++) assert_int_equal(mdq_refine_add(&buf, robot[i], target[i]), MDQ_OK);
    mdq_refine_inc a, b, h1, h2, other;
    assert_int_equal(mdq_refine_inc_init(&a, MDQ_EYE_TO_HAND, g.X, g.Y, 2e-3, 1.0, 4.0), MDQ_OK);
    b = h1 = h2 = a;
    for (int i = 0; i < N; i++) assert_int_equal(mdq_refine_inc_add(&a, robot[i], target[i]), MDQ_OK);
    assert_int_equal(mdq_refine_inc_add_stored(&b, &buf, 0, N, det), MDQ_OK);
    assert_int_equal(b.n, a.n);
    assert_int_equal(b.n_outliers, 1);
    assert_int_equal(a.n_outliers, 1);
    assert_memory_equal(a.H_rotation, b.H_rotation, sizeof a.H_rotation);
    assert_memory_equal(a.g_translation, b.g_translation, sizeof a.g_translation);
    assert_true(a.ss_rotation == b.ss_rotation);
    assert_int_equal(det[7].outlier, 1);
    assert_int_equal(det[8].outlier, 0);
    assert_true(det[7].rotation_rad > 0.1 && det[8].rotation_rad < 0.02);
    /* two slices, merged */
    assert_int_equal(mdq_refine_inc_add_stored(&h1, &buf, 0, 100, NULL), MDQ_OK);
    assert_int_equal(mdq_refine_inc_add_stored(&h2, &buf, 100, N - 100, NULL), MDQ_OK);
    assert_int_equal(mdq_refine_inc_merge(&h1, &h2), MDQ_OK);
    assert_int_equal(h1.n + h1.n_outliers, N);
    for (int i = 0; i < 144; i++)
        assert_true(fabs(h1.H_translation[i] - a.H_translation[i]) <=
                    1e-9 * (1.0 + fabs(a.H_translation[i])));
    assert_true(fabs(h1.ss_translation / a.ss_translation - 1.0) < 1e-12);
    /* errors: out of range, wrong setup, another point */
    assert_int_equal(mdq_refine_inc_add_stored(&h2, &buf, 10, N, NULL), MDQ_E_RANGE);
    assert_int_equal(mdq_refine_inc_add_stored(&h2, &buf, -1, 1, NULL), MDQ_E_RANGE);
    assert_int_equal(mdq_refine_inc_add_stored(NULL, &buf, 0, 1, NULL), MDQ_E_NULL);
    assert_int_equal(mdq_refine_inc_init(&other, MDQ_EYE_TO_HAND, target[0], g.Y, 2e-3, 1.0, 4.0),
                     MDQ_OK);
    assert_int_equal(mdq_refine_inc_merge(&h1, &other), MDQ_E_RANGE);
    assert_int_equal(mdq_refine_inc_merge(&h1, NULL), MDQ_E_NULL);
    mdq_refine_buffer eih;
    mdq_refine_init(&eih, MDQ_EYE_IN_HAND, st, N);
    assert_int_equal(mdq_refine_inc_add_stored(&h2, &eih, 0, 0, NULL), MDQ_E_RANGE);
}

/* ---------------------------------- the published estimate = a full refine ---- */

/* Noisy (ETH-like: 10 mrad / 3 mm, gross outliers): with one Gauss-Newton step from a
   subset's fit, the published estimate sat ~0.2 deg from a full refine on the real ETH
   streams (test_mdqd_pair_eth). Passes re-evaluate every stored sample: mid
   stream within 0.1 sigma of mdq_refine_solve over the same samples, after --result within
   0.01 sigma and with the same outliers. */
#define CONV_N 1500
static void test_converges_to_full_refine(void **state)
{
    (void)state;
    mdqd *d = new_daemon();
    mdqd_synth g;
    mdqd_synth_init(&g, 2026, 10e-3, 3.0);
    static mdq_refine_sample all[CONV_N];
    static mdq_refine_detail det[CONV_N];
    mdq_refine_buffer buf;
    assert_int_equal(mdq_refine_init(&buf, MDQ_EYE_TO_HAND, all, CONV_N), MDQ_OK);
    const mdqd_calib *k = &d->cal.calib[0];
    double robot[8], target[8], pr, pt;
    mdq_refine_result rr;
    int checked = 0;
    for (int i = 0; i < CONV_N; i++) {
        mdqd_synth_next(&g, robot, target);
        if (i % 97 == 50) { /* ~1 %: a gross outlier (0.15 rad, 40 mm) */
            double w[3] = {0.15, 0.0, 0.05}, t[3] = {40.0, 0.0, 0.0}, dd[8];
            mdqd_synth_pose(w, t, dd);
            mdq_dq_mul(target, dd, target);
        }
        accept_sample(d, &buf, i, robot, target);
        if (i + 1 == 1000 || i + 1 == 600) {
            assert_int_equal(mdq_refine_solve(&buf, NULL, &rr, det), MDQ_OK);
            mdqd_synth_error(rr.X, k->j.X, &pr, &pt);
            assert_true(pr < 0.1 * rr.sigma_rotation_rad);
            assert_true(pt < 0.1 * rr.sigma_translation);
            checked++;
        }
    }
    assert_int_equal(checked, 2);
    write_result(d);
    assert_int_equal(mdq_refine_solve(&buf, NULL, &rr, det), MDQ_OK);
    mdqd_synth_error(rr.X, k->j.X, &pr, &pt);
    assert_true(pr < 0.01 * rr.sigma_rotation_rad);
    assert_true(pt < 0.01 * rr.sigma_translation);
    assert_int_equal(k->inc.n_outliers, rr.n_outliers);
    assert_true(rr.n_outliers >= CONV_N / 97);
    assert_true(fabs(k->j.rr.sigma_rotation_rad / rr.sigma_rotation_rad - 1) < 0.05);
    mdqd_fini(d);
    free(d);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_refine_inc_contract),
        cmocka_unit_test(test_refine_inc_stored_merge),
        cmocka_unit_test(test_converges_to_full_refine),
        cmocka_unit_test(test_long_session),
        cmocka_unit_test(test_replay_bit_identical),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
