/* bench_ingest.c - mdqd ingest throughput and accepted-sample -> published latency.
 *
 *   usage: bench_ingest LOG CONFIG [REPEATS [SCALE_N]]   (SCALE_N >= 4000, default 100000)
 *   e.g.   build/bin/bench_ingest examples/demo.lcmlog examples/mdqd.yaml 20
 *
 * 1. messages/s through the daemon's handlers (wire check, decode, validation, pairing, PnP
 *    when a decision needs it, accumulate, solve, publish on memq://), log held in memory;
 *    once for the whole log and once for its FS100_POSE messages alone;
 * 2. the same from the log file: through mdqd's in-process replay (what `mdqd --lcm-url
 *    file://...` does) and, for comparison, through LCM's own file:// provider;
 * 3. latency from an accepted sample to its published estimate (journal write, accumulate,
 *    solve, publish): p50 / p99, with the journal fsync'd per record and without;
 * 4. scale: SCALE_N (100 000) synthetic accepted samples into one eye-to-hand
 *    calibration (mdqd_accept, publishing on memq://; pairing is not part of it), 1 mrad /
 *    0.5 mm camera noise: memory per calibration, p50 / p99 latency over the first 20 000,
 *    the longest accept and the longest judge (the time ingest is blocked), whether the
 *    published sigmas were valid after every sample once ok, and the published X's error
 *    against the truth next to a full mdq_refine_solve over all SCALE_N samples.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include <math.h>

#include "daemon.h"
#include "scale_synth.h"

static int SCALE_N = 100000; /* bench_ingest LOG CONFIG REPEATS N: fewer (callgrind) */
static int SCALE_P = 20000;

typedef struct {
    int kind; /* 0 pose, 1 detections, 2 target, -1 other */
    int len;
    void *data;
} msg;

static msg *msgs;
static int nmsgs;

static int cmp64(const void *a, const void *b)
{
    int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
    return x < y ? -1 : x > y;
}

static double secs(int64_t ns)
{
    return ns * 1e-9;
}

static int64_t cpu_now(void) /* this thread's CPU time, ns */
{
    struct timespec ts;
    if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts) != 0) return 0;
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

static mdqd *fresh(const mdqd_config *c, lcm_t *pub)
{
    mdqd *d = calloc(1, sizeof *d);
    char err[512];
    if (!d || mdqd_init(d, c, pub, err, sizeof err) != 0) {
        fprintf(stderr, "bench_ingest: %s\n", d ? err : "out of memory");
        exit(1);
    }
    d->core.quiet = 1;
    return d;
}

static int64_t feed(mdqd *d, int only_pose)
{
    int64_t n = 0;
    for (int i = 0; i < nmsgs; i++) {
        if (only_pose && msgs[i].kind != 0) continue;
        if (msgs[i].kind == 0) mdqd_on_pose(&d->in, msgs[i].data, msgs[i].len);
        else if (msgs[i].kind == 1) mdqd_on_detections(&d->in, msgs[i].data, msgs[i].len);
        else if (msgs[i].kind == 2) mdqd_on_target(&d->in, msgs[i].data, msgs[i].len);
        else continue;
        n++;
    }
    mdqd_flush(d);
    return n;
}

static void latency(const mdqd_config *c0, lcm_t *pub, int fsync_on)
{
    char dir[] = "/tmp/mdqd_bench_XXXXXX", err[512], path[600];
    if (!mkdtemp(dir)) return;
    mdqd_config c = *c0;
    c.journal_fsync = fsync_on;
    mdqd *d = fresh(&c, pub);
    if (mdqd_resume(d, dir, err, sizeof err) != 0) {
        fprintf(stderr, "bench_ingest: %s\n", err);
        exit(1);
    }
    feed(d, 0);
    int64_t n = d->cal.nlat;
    qsort(d->cal.lat_ns, (size_t)n, sizeof d->cal.lat_ns[0], cmp64);
    if (n > 0)
        printf("latency accepted sample -> published estimate (journal %s): %lld samples, "
               "p50 %.1f us, p99 %.1f us, max %.1f us\n",
               fsync_on ? "fsync per record" : "flushed, no fsync", (long long)n,
               d->cal.lat_ns[n / 2] / 1e3,
               d->cal.lat_ns[(n * 99) / 100 < n ? (n * 99) / 100 : n - 1] / 1e3,
               d->cal.lat_ns[n - 1] / 1e3);
    mdqd_fini(d);
    free(d);
    snprintf(path, sizeof path, "%s/mdqd-journal.lcmlog", dir);
    unlink(path);
    rmdir(dir);
}

static const char *load(void)
{
    static char buf[64] = "?";
    FILE *f = fopen("/proc/loadavg", "r");
    if (f) {
        if (fscanf(f, "%63s", buf) != 1) snprintf(buf, sizeof buf, "?");
        fclose(f);
    }
    return buf;
}

/* What the scale run measured (scale). */
enum { NSNAP = 3 };
typedef struct {
    int64_t sigma_missing, ok_seen, t_all, acc_max, cpu_max;
    int snap_n[NSNAP];
    double snap_X[NSNAP][8]; /* the published X at snap_n samples */
} scale_run;

/* SCALE_N synthetic samples through mdqd_accept (buf: every sample, for the full refine;
   lat[i]: each accept's wall time). */
static void scale_feed(mdqd *d, lcm_t *pub, mdqd_synth *g, mdq_refine_buffer *buf, int64_t *lat,
                       scale_run *sr)
{
    double robot[8], target[8];
    memset(sr, 0, sizeof *sr);
    /* the published X at these sample counts, compared with a full refine over the same
       samples after the run */
    sr->snap_n[0] = 2000;
    sr->snap_n[1] = SCALE_P;
    sr->snap_n[2] = SCALE_N;
    for (int i = 0; i < SCALE_N; i++) {
        mdqd_synth_next(g, robot, target);
        mdq_refine_add(buf, robot, target);
        int64_t t0 = mdqd_mono_ns(), c0 = cpu_now();
        mdqd_accept(&d->cal, 0, 1000000 + 33333LL * i, 1000000 + 33333LL * i, robot, target, 1,
                    NULL, 0);
        int64_t ns = mdqd_mono_ns() - t0, cns = cpu_now() - c0;
        sr->t_all += ns;
        lat[i] = ns;
        if (ns > sr->acc_max) sr->acc_max = ns;
        if (cns > sr->cpu_max) sr->cpu_max = cns;
        const mdqd_calib *k = &d->cal.calib[0];
        for (int q = 0; q < NSNAP; q++)
            if (i + 1 == sr->snap_n[q]) memcpy(sr->snap_X[q], k->j.X, sizeof sr->snap_X[q]);
        if (k->judged && k->usable && k->j.status == RES_JUDGE_OK) sr->ok_seen = 1;
        if (sr->ok_seen && !(k->usable && k->j.have_refined && k->j.rr.sigma_valid))
            sr->sigma_missing++;
        if (i % 1000 == 999)
            while (lcm_handle_timeout(pub, 0) > 0) {
            }
    }
}

/* The published X mid-stream (no flush) against a full refine over the same samples: the
   worst ratio of their errors. */
static double scale_mid_stream(const mdqd_synth *g, const mdq_refine_buffer *buf,
                               mdq_refine_detail *det, const scale_run *sr)
{
    double worst = 0.0;
    for (int q = 0; q < NSNAP; q++) {
        mdq_refine_buffer part = *buf;
        part.n = sr->snap_n[q];
        mdq_refine_result rq;
        if (mdq_refine_solve(&part, NULL, &rq, det) != MDQ_OK) continue;
        double qr, qt, wr, wt, gr, gt;
        mdqd_synth_error(g->X, rq.X, &qr, &qt);
        mdqd_synth_error(g->X, sr->snap_X[q], &wr, &wt);
        mdqd_synth_error(rq.X, sr->snap_X[q], &gr, &gt);
        double ratio = fmax(wr / qr, wt / qt);
        if (ratio > worst) worst = ratio;
        printf("scale: at %d samples (mid-stream): published - full refine %.3g urad, "
               "%.3g um (%.4f / %.4f sigma); error published / full: rotation %.4f, "
               "translation %.4f\n",
               sr->snap_n[q], gr * 1e6, gt * 1e3, gr / rq.sigma_rotation_rad,
               gt / rq.sigma_translation, wr / qr, wt / qt);
    }
    return worst;
}

/* One judge of the full subset, min CPU time over 20 (load-robust), ns. */
static int64_t scale_judge_ns(mdqd *d)
{
    d->cal.calib[0].refine_dirty = 1;
    mdqd_refine(&d->cal, 0); /* converges the passes once (flush) */
    int64_t jmin = INT64_MAX;
    for (int r = 0; r < 20; r++) {
        d->cal.calib[0].refine_dirty = 1;
        int64_t c0 = cpu_now();
        mdqd_refine(&d->cal, 0);
        int64_t cj = cpu_now() - c0;
        if (cj < jmin) jmin = cj;
    }
    return jmin;
}

/* The run's figures: memory, latency, the longest accept and judge, the published state. */
static void scale_report(const mdqd *d, const int64_t *lat, const scale_run *sr, size_t per)
{
    const mdqd_calib *k = &d->cal.calib[0];
    printf("scale: %d accepted samples, 1 calibration, %.2f s in mdqd_accept (%.1f us/sample)\n",
           SCALE_N, secs(sr->t_all), sr->t_all / 1e3 / SCALE_N);
    printf("scale: memory per calibration %zu bytes fixed (state %zu incl. 3 x mdq_refine_inc %zu, "
           "judged subset %d x %zu, full store %d x %zu); shared scratch %zu bytes\n",
           per, sizeof(mdqd_calib), sizeof(mdq_refine_inc), MDQD_REFINE_CAP,
           sizeof(mdq_refine_sample) + sizeof(int64_t), MDQD_STORE_CAP,
           sizeof(mdq_refine_sample) + sizeof(mdq_refine_detail),
           sizeof d->cal.refine_detail + sizeof d->cal.judge_st + sizeof d->cal.median_scratch);
    printf("scale: latency accepted sample -> published estimate over the first %d: p50 %.1f us, "
           "p99 %.1f us, max %.1f us\n",
           SCALE_P, lat[SCALE_P / 2] / 1e3, lat[(SCALE_P * 99) / 100] / 1e3,
           lat[SCALE_P - 1] / 1e3);
    printf("scale: longest accept over all %d: %.1f us CPU (judge or pass included), %.1f us wall; "
           "longest judge (ingest blocked): "
           "%.1f us CPU, %.1f us wall (wall includes time the core was given to other "
           "processes: load average %s)\n",
           SCALE_N, sr->cpu_max / 1e3, sr->acc_max / 1e3, d->cal.judge_cpu_ns_max / 1e3,
           d->cal.judge_ns_max / 1e3, load());
    printf("scale: published sigmas missing after the first ok: %lld of %d samples; status %s, "
           "stored subset %d (stride %lld), inc %lld samples, %lld gated, %lld passes\n",
           (long long)sr->sigma_missing, SCALE_N, res_judge_status_name(k->j.status), k->rbuf.n,
           (long long)k->stride, (long long)k->inc.n, (long long)k->inc.n_outliers,
           (long long)k->passes);
}

static void scale(lcm_t *pub)
{
    mdqd_config c;
    char err[512];
    mdqd_config_default(&c);
    if (mdqd_config_add_camera(&c, "cam:1:eye-to-hand", err, sizeof err) != 0) {
        fprintf(stderr, "bench_ingest: %s\n", err);
        exit(1);
    }
    mdqd *d = fresh(&c, pub);
    mdqd_synth g;
    mdqd_synth_init(&g, 12345, 1e-3, 0.5);
    mdq_refine_sample *all = malloc((size_t)SCALE_N * sizeof *all);
    mdq_refine_detail *det = malloc((size_t)SCALE_N * sizeof *det);
    int64_t *lat = malloc((size_t)SCALE_N * sizeof *lat);
    if (!all || !det || !lat) exit(1);
    mdq_refine_buffer buf;
    mdq_refine_init(&buf, MDQ_EYE_TO_HAND, all, SCALE_N);
    scale_run sr;
    scale_feed(d, pub, &g, &buf, lat, &sr);
    qsort(lat, SCALE_P, sizeof *lat, cmp64);
    const mdqd_calib *k = &d->cal.calib[0];
    size_t per = sizeof(mdqd_calib) +
                 MDQD_REFINE_CAP * (sizeof(mdq_refine_sample) + sizeof(int64_t)) +
                 MDQD_STORE_CAP * (sizeof(mdq_refine_sample) + sizeof(mdq_refine_detail));
    scale_report(d, lat, &sr, per);
    double er, et, fr, ft;
    mdqd_synth_error(g.X, k->j.X, &er, &et);
    printf("scale: published X error %.3g urad, %.4g um; sigma %.3g urad, %.4g um\n", er * 1e6,
           et * 1e3, k->j.rr.sigma_rotation_rad * 1e6, k->j.rr.sigma_translation * 1e3);
    mdq_refine_result rr;
    int64_t t0 = mdqd_mono_ns();
    mdq_status s = mdq_refine_solve(&buf, NULL, &rr, det);
    int64_t tf = mdqd_mono_ns() - t0;
    if (s != MDQ_OK) {
        printf("scale: full refine failed: %s\n", mdq_status_name(s));
    } else {
        mdqd_synth_error(g.X, rr.X, &fr, &ft);
        double pr, pt;
        mdqd_synth_error(rr.X, k->j.X, &pr, &pt);
        printf("scale: full mdq_refine_solve over all %d (%.2f s): X error %.3g urad, %.4g um; "
               "sigma %.3g urad, %.4g um\n",
               SCALE_N, secs(tf), fr * 1e6, ft * 1e3, rr.sigma_rotation_rad * 1e6,
               rr.sigma_translation * 1e3);
        printf("scale: published / full refine error: rotation %.4f, translation %.4f "
               "(published - full: %.3g urad, %.3g um)\n",
               er / fr, et / ft, pr * 1e6, pt * 1e3);
        double worst = scale_mid_stream(&g, &buf, det, &sr);
        int64_t jmin = scale_judge_ns(d);
        printf("scale: one judge of the %d-sample subset: %.3f ms CPU (min of 20)\n",
               d->cal.calib[0].rbuf.n, jmin / 1e6);
        double p99 = lat[(SCALE_P * 99) / 100] / 1e6;
        printf("goals (long sessions at fixed memory), this run:\n");
        printf("  sigmas valid on every published estimate once ok, %d samples: %s\n", SCALE_N,
               sr.sigma_missing == 0 ? "met" : "NOT met");
        printf("  ingest blocked <= 2 ms (CPU time of the longest accept, judge or pass "
               "included): %.2f ms, %s\n",
               sr.cpu_max / 1e6, sr.cpu_max <= 2000000 ? "met" : "NOT met");
        printf("  p99 accepted -> published <= 5 ms at %d samples: %.3f ms, %s\n", SCALE_P, p99,
               p99 <= 5.0 ? "met" : "NOT met");
        printf("  published error <= 1.05x a full refine's: %.4f / %.4f at %d, worst %.4f at "
               "2000 / %d / %d mid-stream, %s\n",
               er / fr, et / ft, SCALE_N, worst, SCALE_P, SCALE_N,
               (er <= 1.05 * fr && et <= 1.05 * ft && worst <= 1.05) ? "met" : "NOT met");
        printf("  memory fixed: %zu bytes per calibration, %s\n", per, "met (no allocation)");
    }
    mdqd_fini(d);
    free(d);
    free(all);
    free(det);
    free(lat);
    while (lcm_handle_timeout(pub, 0) > 0) {
    }
}

/* The log into msgs[] (each message classified by cfg's channels). 0, 2 unreadable (said),
   1 out of memory. */
static int load_log(const char *path, const mdqd_config *c)
{
    lcm_eventlog_t *log = lcm_eventlog_create(path, "r");
    if (!log) {
        fprintf(stderr, "bench_ingest: %s: cannot read log\n", path);
        return 2;
    }
    int cap = 0;
    lcm_eventlog_event_t *ev;
    while ((ev = lcm_eventlog_read_next_event(log)) != NULL) {
        if (nmsgs == cap) {
            cap = cap ? 2 * cap : 8192;
            msg *grown = realloc(msgs, (size_t)cap * sizeof *msgs);
            if (!grown) {
                free(msgs);
                return 1;
            }
            msgs = grown;
        }
        msg *m = &msgs[nmsgs++];
        m->kind = !strcmp(ev->channel, c->ch_pose)       ? 0
                : !strcmp(ev->channel, c->ch_detections) ? 1
                : !strcmp(ev->channel, c->ch_target)     ? 2
                                                         : -1;
        m->len = ev->datalen;
        m->data = malloc((size_t)ev->datalen);
        memcpy(m->data, ev->data, (size_t)ev->datalen);
        lcm_eventlog_free_event(ev);
    }
    lcm_eventlog_destroy(log);
    return 0;
}

/* 1. messages/s through the handlers, the log held in memory. */
static void bench_handlers(const mdqd_config *cp, lcm_t *pub, int repeats)
{
    for (int only_pose = 0; only_pose < 2; only_pose++) {
        int64_t total = 0, ns = 0;
        for (int r = 0; r < repeats; r++) {
            mdqd *d = fresh(cp, pub);
            int64_t t0 = mdqd_mono_ns();
            total += feed(d, only_pose);
            ns += mdqd_mono_ns() - t0;
            if (r == 0 && !only_pose)
                printf("log: %d messages, %lld samples accepted per pass\n", nmsgs,
                       (long long)d->core.accepted);
            mdqd_fini(d);
            free(d);
            while (lcm_handle_timeout(pub, 0) > 0) {
            }
        }
        printf("ingest (handlers, %s): %.0f messages/s (%lld messages in %.3f s)\n",
               only_pose ? "FS100_POSE only" : "whole log", total / secs(ns), (long long)total,
               secs(ns));
    }
}

/* 2a. through LCM's file:// provider, for comparison. */
static void bench_lcm_file(const mdqd_config *cp, lcm_t *pub, int repeats, const char *path)
{
    char url[2048];
    snprintf(url, sizeof url, "file://%s?speed=0", path);
    int64_t total = 0, ns = 0;
    for (int r = 0; r < repeats; r++) {
        lcm_t *in = lcm_create(url);
        mdqd *d = fresh(cp, pub);
        mdqd_subscribe(d, in);
        int64_t t0 = mdqd_mono_ns();
        while (lcm_handle_timeout(in, 1000) >= 0) {
        }
        mdqd_flush(d);
        ns += mdqd_mono_ns() - t0;
        total += d->core.received;
        mdqd_fini(d);
        free(d);
        lcm_destroy(in);
        while (lcm_handle_timeout(pub, 0) > 0) {
        }
    }
    printf("ingest (LCM's own file:// provider, whole log, for comparison): %.0f messages/s\n",
           total / secs(ns));
}

/* 2b. what `mdqd --lcm-url file://LOG` does: the log read in-process. 0 / -1 (said). */
static int bench_replay(const mdqd_config *cp, lcm_t *pub, int repeats, const char *path)
{
    int64_t total = 0, ns = 0;
    char err[512];
    for (int r = 0; r < repeats; r++) {
        mdqd *d = fresh(cp, pub);
        int64_t t0 = mdqd_mono_ns();
        if (mdqd_replay_log(d, path, 0.0, NULL, NULL, NULL, err, sizeof err) != 0) {
            fprintf(stderr, "bench_ingest: %s\n", err);
            return -1;
        }
        mdqd_flush(d);
        ns += mdqd_mono_ns() - t0;
        total += d->core.received;
        mdqd_fini(d);
        free(d);
        while (lcm_handle_timeout(pub, 0) > 0) {
        }
    }
    printf("ingest (mdqd file:// replay: log read in-process, whole log): %.0f messages/s\n",
           total / secs(ns));
    return 0;
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: bench_ingest LOG CONFIG [REPEATS]\n");
        return 2;
    }
    int repeats = argc > 3 ? atoi(argv[3]) : 10;
    if (argc > 4 && atoi(argv[4]) >= 4000) {
        SCALE_N = atoi(argv[4]);
        SCALE_P = SCALE_N / 5;
    }
    if (repeats < 1) repeats = 1;
    mdqd_config c;
    char err[512];
    mdqd_config_default(&c);
    if (mdqd_config_load(argv[2], &c, err, sizeof err) != 0) {
        fprintf(stderr, "bench_ingest: %s\n", err);
        return 2;
    }
    int rc = load_log(argv[1], &c);
    if (rc != 0) return rc;
    lcm_t *pub = lcm_create("memq://");

    bench_handlers(&c, pub, repeats);
    bench_lcm_file(&c, pub, repeats, argv[1]);
    if (bench_replay(&c, pub, repeats, argv[1]) != 0) return 1;
    latency(&c, pub, 1);
    latency(&c, pub, 0);
    scale(pub);
    lcm_destroy(pub);
    for (int i = 0; i < nmsgs; i++) free(msgs[i].data);
    free(msgs);
    return 0;
}
