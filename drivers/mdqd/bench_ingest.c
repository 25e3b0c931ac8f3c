/* bench_ingest.c - mdqd ingest throughput and accepted-sample -> published latency.
 *
 *   usage: bench_ingest LOG CONFIG [REPEATS]
 *   e.g.   build/bin/bench_ingest examples/demo.lcmlog examples/mdqd.yaml 20
 *
 * 1. messages/s through the daemon's handlers (wire check, decode, validation, pairing, PnP
 *    when a decision needs it, accumulate, solve, publish on memq://), log held in memory;
 *    once for the whole log and once for its FS100_POSE messages alone;
 * 2. the same from the log file: through mdqd's in-process replay (what `mdqd --lcm-url
 *    file://...` does) and, for comparison, through LCM's own file:// provider;
 * 3. latency from an accepted sample to its published estimate (journal write, accumulate,
 *    solve, publish): p50 / p99, with the journal fsync'd per record and without.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "mdqd.h"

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

static double secs(int64_t ns) { return ns * 1e-9; }

static mdqd *fresh(const mdqd_config *c, lcm_t *pub)
{
    mdqd *d = calloc(1, sizeof *d);
    char err[512];
    if (!d || mdqd_init(d, c, pub, err, sizeof err) != 0) {
        fprintf(stderr, "bench_ingest: %s\n", d ? err : "out of memory");
        exit(1);
    }
    d->quiet = 1;
    return d;
}

static int64_t feed(mdqd *d, int only_pose)
{
    int64_t n = 0;
    for (int i = 0; i < nmsgs; i++) {
        if (only_pose && msgs[i].kind != 0) continue;
        if (msgs[i].kind == 0) mdqd_on_pose(d, msgs[i].data, msgs[i].len);
        else if (msgs[i].kind == 1) mdqd_on_detections(d, msgs[i].data, msgs[i].len);
        else if (msgs[i].kind == 2) mdqd_on_target(d, msgs[i].data, msgs[i].len);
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
    if (mdqd_journal_open(d, dir, err, sizeof err) != 0) {
        fprintf(stderr, "bench_ingest: %s\n", err);
        exit(1);
    }
    feed(d, 0);
    int64_t n = d->nlat;
    qsort(d->lat_ns, (size_t)n, sizeof d->lat_ns[0], cmp64);
    if (n > 0)
        printf("latency accepted sample -> published estimate (journal %s): %lld samples, "
               "p50 %.1f us, p99 %.1f us, max %.1f us\n",
               fsync_on ? "fsync per record" : "flushed, no fsync", (long long)n,
               d->lat_ns[n / 2] / 1e3, d->lat_ns[(n * 99) / 100 < n ? (n * 99) / 100 : n - 1] / 1e3,
               d->lat_ns[n - 1] / 1e3);
    mdqd_fini(d);
    free(d);
    snprintf(path, sizeof path, "%s/mdqd-journal.lcmlog", dir);
    unlink(path);
    rmdir(dir);
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: bench_ingest LOG CONFIG [REPEATS]\n");
        return 2;
    }
    int repeats = argc > 3 ? atoi(argv[3]) : 10;
    if (repeats < 1) repeats = 1;
    mdqd_config c;
    char err[512];
    mdqd_config_default(&c);
    if (mdqd_config_load(argv[2], &c, err, sizeof err) != 0) {
        fprintf(stderr, "bench_ingest: %s\n", err);
        return 2;
    }
    lcm_eventlog_t *log = lcm_eventlog_create(argv[1], "r");
    if (!log) {
        fprintf(stderr, "bench_ingest: %s: cannot read log\n", argv[1]);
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
        m->kind = !strcmp(ev->channel, c.ch_pose) ? 0 : !strcmp(ev->channel, c.ch_detections) ? 1
                  : !strcmp(ev->channel, c.ch_target) ? 2 : -1;
        m->len = ev->datalen;
        m->data = malloc((size_t)ev->datalen);
        memcpy(m->data, ev->data, (size_t)ev->datalen);
        lcm_eventlog_free_event(ev);
    }
    lcm_eventlog_destroy(log);
    lcm_t *pub = lcm_create("memq://");

    for (int only_pose = 0; only_pose < 2; only_pose++) {
        int64_t total = 0, ns = 0;
        for (int r = 0; r < repeats; r++) {
            mdqd *d = fresh(&c, pub);
            int64_t t0 = mdqd_mono_ns();
            total += feed(d, only_pose);
            ns += mdqd_mono_ns() - t0;
            if (r == 0 && !only_pose)
                printf("log: %d messages, %lld samples accepted per pass\n", nmsgs,
                       (long long)d->accepted);
            mdqd_fini(d);
            free(d);
            while (lcm_handle_timeout(pub, 0) > 0) {
            }
        }
        printf("ingest (handlers, %s): %.0f messages/s (%lld messages in %.3f s)\n",
               only_pose ? "FS100_POSE only" : "whole log", total / secs(ns), (long long)total,
               secs(ns));
    }
    /* through LCM's file:// provider, as mdqd replays a log */
    {
        char url[2048];
        snprintf(url, sizeof url, "file://%s?speed=0", argv[1]);
        int64_t total = 0, ns = 0;
        for (int r = 0; r < repeats; r++) {
            lcm_t *in = lcm_create(url);
            mdqd *d = fresh(&c, pub);
            mdqd_subscribe(d, in);
            int64_t t0 = mdqd_mono_ns();
            while (lcm_handle_timeout(in, 1000) >= 0) {
            }
            mdqd_flush(d);
            ns += mdqd_mono_ns() - t0;
            total += d->received;
            mdqd_fini(d);
            free(d);
            lcm_destroy(in);
            while (lcm_handle_timeout(pub, 0) > 0) {
            }
        }
        printf("ingest (LCM's own file:// provider, whole log, for comparison): %.0f messages/s\n",
               total / secs(ns));
    }
    /* what `mdqd --lcm-url file://LOG` does: the log read in-process (mdqd_replay_log) */
    {
        int64_t total = 0, ns = 0;
        char err[512];
        for (int r = 0; r < repeats; r++) {
            mdqd *d = fresh(&c, pub);
            int64_t t0 = mdqd_mono_ns();
            if (mdqd_replay_log(d, argv[1], 0.0, NULL, NULL, NULL, err, sizeof err) != 0) {
                fprintf(stderr, "bench_ingest: %s\n", err);
                return 1;
            }
            mdqd_flush(d);
            ns += mdqd_mono_ns() - t0;
            total += d->received;
            mdqd_fini(d);
            free(d);
            while (lcm_handle_timeout(pub, 0) > 0) {
            }
        }
        printf("ingest (mdqd file:// replay: log read in-process, whole log): %.0f messages/s\n",
               total / secs(ns));
    }
    latency(&c, pub, 1);
    latency(&c, pub, 0);
    lcm_destroy(pub);
    for (int i = 0; i < nmsgs; i++) free(msgs[i].data);
    free(msgs);
    return 0;
}
