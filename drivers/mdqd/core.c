/* core.c - counters, rejection reasons, clocks, camera lookup (core.h). */
#define _POSIX_C_SOURCE 200809L
#include "core.h"

#include <string.h>
#include <time.h>

static const char *const reason_names[MDQD_R_COUNT] = {
    "decode",        "nonfinite",    "range",      "unknown_camera",
    "unknown_group", "frame",        "not_unit",   "family",
    "no_board",      "no_tags",      "board_pose", "too_late",
    "duplicate",     "queue_full",   "no_robot",   "gap",
    "moving",        "station_done", "sample",     "journal",
    "no_clock",      "rate",         "tool",       "cov",
    "cov_unmatched"};

const char *mdqd_reason_name(mdqd_reason r)
{
    return (r >= 0 && r < MDQD_R_COUNT) ? reason_names[r] : "unknown";
}

void mdqd_reject(mdqd_core *d, mdqd_reason r)
{
    if (r < 0 || r >= MDQD_R_COUNT) r = MDQD_R_RANGE;
    d->reasons[r]++;
    if (r == MDQD_R_DECODE) d->decode_errors++;
    else d->rejected++;
}

int64_t mdqd_wall_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

int64_t mdqd_mono_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

int64_t mdqd_cpu_ns(void)
{
    struct timespec ts;
    if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts) != 0) return 0;
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

int mdqd_find_camera(const mdqd_core *d, const char *name)
{
    for (int i = 0; i < d->ncameras; i++)
        if (strcmp(d->cameras[i].name, name) == 0) return i;
    return -1;
}
