/*
 * eventlog.h - LCM events gathered in memory, then written as one log in event-time order
 * (events with the same time keep the order they were added). For the programs that make
 * logs out of order: mdq-sim (robot and camera streams with latency and jitter) and the test
 * log makers tests/make_pose_log.c and tests/make_station_log.c.
 *
 * The list owns each added event's data (from malloc, by the caller): mdq_evlist_write and
 * mdq_evlist_free free it. channel must outlive the list (a literal or the caller's).
 */
#ifndef MDQ_EVENTLOG_H
#define MDQ_EVENTLOG_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    int64_t t;               /* event time: the log's timestamp (us) */
    size_t seq;              /* order added (ties) */
    const char *channel;
    void *data;
    int len;
} mdq_event;

typedef struct {
    mdq_event *ev;
    size_t n, cap;
} mdq_evlist;                /* zero-initialise before the first add */

/* Append an event. 0, or -1 when out of memory (then data is still the caller's). */
int mdq_evlist_add(mdq_evlist *l, int64_t t, const char *channel, void *data, int len);

/* Sort by (t, order added), write every event to a new log at path, free everything (the list
   is empty after, whatever the outcome). 0, -1 when path cannot be created, -2 when a write
   fails. */
int mdq_evlist_write(mdq_evlist *l, const char *path);

/* Free every event's data and the list. */
void mdq_evlist_free(mdq_evlist *l);

#ifdef __cplusplus
}
#endif
#endif
