/*
 * journal.h - the accepted-sample journal as plain storage (journal.c): an LCM event log,
 * DIR/mdqd-journal.lcmlog, mode 0600. It appends records and hands them back in order
 * through the caller's callback; what a record means is the caller's (replay.c).
 * Also the bounded LCM event-log reader used for the journal and for file:// input.
 */
#ifndef MDQD_JOURNAL_H
#define MDQD_JOURNAL_H

#include <stdint.h>
#include <stdio.h>

#include <lcm/eventlog.h>
#include <lcm/lcm.h>

#include "core.h"

#define MDQD_JOURNAL_SAMPLE "MDQ_SAMPLE"         /* sample_t records */
#define MDQD_JOURNAL_COV "MDQ_SAMPLE_COV"        /* sample_cov_t, right before its sample_t */
#define MDQD_JOURNAL_MAX_DATA 8192               /* longest record read back (bytes) */
typedef struct {
    lcm_eventlog_t *log;                /* NULL: no journal */
    char path[MDQD_PATH_LEN];
    int fsync;                          /* 1: fsync after every synced append */
    /* session: 0 = no journal. A journal without a session record is session 1, started
       at its first record's utime. */
    int session;
    int64_t session_started_us;         /* wall clock, us since the epoch */
    int session_from_sample;            /* 1: started_us is the first record's utime */
    int archived_session;               /* --new-session: the session archived, else 0 */
    int64_t archived_samples;
    char archived_path[MDQD_PATH_LEN];
} mdqd_journal;

/* One replayed record (every record but the session record, in journal order): returns 1
   when the caller skipped it (counted in mdqd_journal_opened.skipped), else 0. */
typedef int (*mdqd_journal_fn)(void *ctx, const char *channel, const unsigned char *data,
                               int len);

typedef struct {
    int fresh;                          /* empty journal: a new session was started */
    int skipped;                        /* records the callback skipped */
    long torn;                          /* bytes of a torn tail cut off */
} mdqd_journal_opened;

/* Open DIR/mdqd-journal.lcmlog (DIR created 0700 with its missing parents, the
   file 0600, created if missing), hand every complete record to fn(ctx, ...) in order
   (nullable fn: none), cut off a torn tail, reopen for append. With new_session the old
   journal is archived first (renamed DIR/mdqd-journal.session-N[.K].lcmlog, kept, 0600)
   and the new one starts empty as session N+1 (archived_samples: its MDQD_JOURNAL_SAMPLE
   records that decode, the one record type the storage reads); an empty journal gets a
   session record (journal_samples: the counter it carries). sync: fsync synced appends.
   0 / -1 with a reason in err. Nothing printed: *out says what happened. */
int mdqd_journal_open(mdqd_journal *j, const char *dir, int new_session, int sync,
                      mdqd_journal_fn fn, void *ctx, const int64_t *journal_samples,
                      mdqd_journal_opened *out, char *err, size_t errlen);
/* Append one record on channel, flushed; sync: also fsync (unless disabled at open).
   A partial record is cut off. 0 / -1. */
int mdqd_journal_append(mdqd_journal *j, const char *channel, const void *buf, int len,
                        int64_t utime, int sync);
void mdqd_journal_close(mdqd_journal *j);
/* session_t on channel (nothing without a session or a publisher). */
void mdqd_journal_publish_session(const mdqd_journal *j, lcm_t *pub, const char *channel,
                                  int64_t journal_samples, int64_t now_us);
/* utime (us since the epoch) as local "YYYY-MM-DD HH:MM". */
void mdqd_journal_format_local(int64_t utime, char out[32]);

/* The next record of an LCM event log (sync word, event number, timestamp, channel length,
   data length, channel, data; big-endian), read with bounds: LCM's own reader allocates
   whatever length a corrupt file claims (up to 2 GB). Scans
   forward to the next sync word like LCM's; a sync word followed by impossible lengths
   (channel >= MDQD_NAME_LEN, data > cap) is not a record. 1 = record (channel
   NUL-terminated, data[0..*datalen), *timestamp in us when non-NULL), 0 = end of file or a
   record cut by it. Used for the journal and for file:// input. */
int mdqd_log_read(FILE *f, char chan[MDQD_NAME_LEN], unsigned char *data, int cap,
                  int *datalen, int64_t *timestamp);
#define MDQD_MAX_MESSAGE (1 << 20)   /* largest input message read from a log (bytes) */

#endif /* MDQD_JOURNAL_H */
