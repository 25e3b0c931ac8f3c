/* journal.c - the accepted-sample journal as storage: an LCM event log, mode 0600
 * (journal.h). It appends records and replays them through a callback; what a record means
 * is the caller's.
 *
 * Records are flushed (fflush, and fsync unless disabled) when appended. On open every
 * complete record is handed to the caller's callback in order; a torn tail (a record cut by
 * a crash or a full disk) is cut off so that appends start on a record boundary. The path
 * is built from the configured directory only, opened with O_NOFOLLOW (no symlink games).
 *
 * Sessions: the first record of a journal is a session_t on "MDQ_SESSION" (session number,
 * wall-clock start). A journal without one is session 1, started at its first record's
 * utime. --new-session renames the journal to mdqd-journal.session-N.lcmlog (never over an
 * existing file: link + unlink, then .2, .3 ...) and starts session N+1 with an empty
 * journal. A missing directory is created 0700.
 */
#define _POSIX_C_SOURCE 200809L
#include "journal.h"

#include <errno.h>
#include <fcntl.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <mdq_sample_t.h>
#include <mdq_session_t.h>

#include <time.h>

#define JOURNAL_CHANNEL MDQD_JOURNAL_SAMPLE
#define SESSION_CHANNEL "MDQ_SESSION"
#define JOURNAL_NAME "mdqd-journal.lcmlog"

#define JOURNAL_SYNC 0xEDA1DA01u /* LCM event log sync word */
#define JOURNAL_MAX_DATA MDQD_JOURNAL_MAX_DATA

static int read_be(FILE *f, int n, uint64_t *v)
{
    *v = 0;
    for (int i = 0; i < n; i++) {
        int ch = getc(f);
        if (ch == EOF) return -1;
        *v = (*v << 8) | (unsigned)ch;
    }
    return 0;
}

int mdqd_log_read(FILE *f, char chan[MDQD_NAME_LEN], unsigned char *data, int cap, int *datalen,
                  int64_t *timestamp)
{
    for (;;) {
        uint32_t sync = 0;
        int ch;
        while ((ch = getc(f)) != EOF && (sync = (sync << 8) | (unsigned)ch) != JOURNAL_SYNC) {
        }
        if (ch == EOF) return 0;
        long after_sync = ftell(f);
        uint64_t num, ts, cl, dl;
        if (read_be(f, 8, &num) || read_be(f, 8, &ts) || read_be(f, 4, &cl) || read_be(f, 4, &dl))
            return 0;
        if (cl >= 1 && cl < MDQD_NAME_LEN && dl <= (uint64_t)cap) {
            if (fread(chan, 1, (size_t)cl, f) != (size_t)cl) return 0;
            chan[cl] = 0;
            if (fread(data, 1, (size_t)dl, f) != (size_t)dl) return 0;
            *datalen = (int)dl;
            if (timestamp) *timestamp = (int64_t)ts;
            return 1;
        }
        if (after_sync < 0 || fseek(f, after_sync, SEEK_SET) != 0) return 0;
    }
}

/* The session record: only fixed-size fields, so a bounded decode is the whole check. */
static int decode_session(const unsigned char *data, int len, mdq_session_t *m)
{
    return mdq_session_t_decode(data, 0, len, m) == len && m->session >= 1 ? 0 : -1;
}

typedef struct {
    int has_session; /* the first record is a session record */
    mdq_session_t session;
    int64_t first_utime;  /* first record's timestamp (journals without a session) */
    int records, samples; /* complete records; of them MDQ_SAMPLE */
} journal_head;

/* Read a journal: its head and counts, its good end; every record but the session record
   through fn (nullable: only scan). *skipped counts what fn skipped. */
static int replay(const char *path, mdqd_journal_fn fn, void *ctx, journal_head *h, int *skipped,
                  long *good_end, char *err, size_t errlen)
{
    FILE *log = fopen(path, "rb");
    if (!log) {
        snprintf(err, errlen, "%s: cannot read journal: %s", path, strerror(errno));
        return -1;
    }
    memset(h, 0, sizeof *h);
    *good_end = 0;
    *skipped = 0;
    unsigned char data[JOURNAL_MAX_DATA];
    char chan[MDQD_NAME_LEN];
    int datalen;
    int64_t ts;
    while (mdqd_log_read(log, chan, data, JOURNAL_MAX_DATA, &datalen, &ts) == 1) {
        long end = ftell(log);
        if (h->records++ == 0) h->first_utime = ts;
        *good_end = end;
        if (h->records == 1 && strcmp(chan, SESSION_CHANNEL) == 0 &&
            decode_session(data, datalen, &h->session) == 0) {
            h->has_session = 1;
            continue;
        }
        mdq_sample_t s;
        if (strcmp(chan, JOURNAL_CHANNEL) == 0 && mdqd_wire_sample(data, datalen) == 0 &&
            mdq_sample_t_decode(data, 0, datalen, &s) >= 0) {
            h->samples++;
            mdq_sample_t_decode_cleanup(&s);
        }
        if (fn) *skipped += fn(ctx, chan, data, datalen);
    }
    fclose(log);
    return 0;
}

/* mkdir -p DIR with mode 0700 for every directory it creates. */
static int make_dir(const char *dir, char *err, size_t errlen)
{
    char p[MDQD_PATH_LEN];
    if (snprintf(p, sizeof p, "%s", dir) >= (int)sizeof p) {
        snprintf(err, errlen, "%s: journal path too long", dir);
        return -1;
    }
    for (char *c = p + 1;; c++) {
        if (*c != '/' && *c != 0) continue;
        char keep = *c;
        *c = 0;
        struct stat st;
        if (stat(p, &st) != 0) {
            if (mkdir(p, 0700) != 0 && errno != EEXIST) {
                snprintf(err, errlen, "%s: cannot create journal directory %s: %s", dir, p,
                         strerror(errno));
                return -1;
            }
            chmod(p, 0700); /* whatever the umask */
        } else if (!S_ISDIR(st.st_mode)) {
            snprintf(err, errlen, "%s: %s is not a directory", dir, p);
            return -1;
        }
        *c = keep;
        if (!keep) return 0;
    }
}

static void format_local(int64_t utime, char out[32])
{
    time_t t = (time_t)(utime / 1000000);
    struct tm tm;
    if (!localtime_r(&t, &tm) || !strftime(out, 32, "%Y-%m-%d %H:%M", &tm))
        snprintf(out, 32, "@%lld us", (long long)utime);
}

int mdqd_journal_append(mdqd_journal *j, const char *channel, const void *buf, int len,
                        int64_t utime, int sync)
{
    lcm_eventlog_event_t ev;
    memset(&ev, 0, sizeof ev);
    ev.timestamp = utime;
    ev.channellen = (int32_t)strlen(channel);
    ev.channel = (char *)channel;
    ev.datalen = len;
    ev.data = (void *)buf;
    FILE *f = j->log->f;
    long start = ftell(f);
    if (lcm_eventlog_write_event(j->log, &ev) == 0 && fflush(f) == 0 &&
        (!sync || !j->fsync || fsync(fileno(f)) == 0))
        return 0;
    /* a partial record (full disk, I/O error): cut it so the next append starts clean */
    clearerr(f);
    if (start >= 0 && ftruncate(fileno(f), start) == 0) fseek(f, start, SEEK_SET);
    return -1;
}

static void session_msg(const mdqd_journal *j, mdq_session_t *m, int64_t journal_samples,
                        int64_t now_us)
{
    memset(m, 0, sizeof *m);
    m->utime = now_us;
    m->session = j->session;
    m->started_utime = j->session_started_us;
    m->started_from_sample = (int8_t)j->session_from_sample;
    m->journal_samples = journal_samples;
    m->archived_session = j->archived_session;
    m->archived_samples = j->archived_samples;
}

void mdqd_journal_publish_session(const mdqd_journal *j, lcm_t *pub, const char *channel,
                                  int64_t journal_samples, int64_t now_us)
{
    if (!pub || !j->session) return;
    mdq_session_t m;
    session_msg(j, &m, journal_samples, now_us);
    mdq_session_t_publish(pub, channel, &m);
}

/* --new-session: rename the journal to DIR/mdqd-journal.session-N[.K].lcmlog, never over an
   existing file. Sets j->archived_*; the next session number in *next. */
static int archive(mdqd_journal *j, const char *dir, int *next, char *err, size_t errlen)
{
    struct stat st;
    *next = 1;
    if (lstat(j->path, &st) != 0) return 0; /* nothing to archive */
    if (!S_ISREG(st.st_mode)) {
        snprintf(err, errlen, "%s: journal is not a regular file we own", j->path);
        return -1;
    }
    if (st.st_size == 0) return 0;
    journal_head h;
    int skipped;
    long good_end;
    if (replay(j->path, NULL, NULL, &h, &skipped, &good_end, err, errlen) != 0) return -1;
    int old = h.has_session ? h.session.session : 1;
    for (int k = 1; k < 1000; k++) {
        char suffix[24] = "";
        if (k > 1) snprintf(suffix, sizeof suffix, ".%d", k);
        if ((size_t)snprintf(j->archived_path, sizeof j->archived_path,
                             "%s/mdqd-journal.session-%d%s.lcmlog", dir, old,
                             suffix) >= sizeof j->archived_path) {
            snprintf(err, errlen, "%s: journal path too long", dir);
            return -1;
        }
        if (link(j->path, j->archived_path) == 0) {
            chmod(j->archived_path, 0600);
            if (unlink(j->path) != 0) {
                snprintf(err, errlen, "%s: cannot remove after archiving as %s: %s", j->path,
                         j->archived_path, strerror(errno));
                return -1;
            }
            j->archived_session = old;
            j->archived_samples = h.samples;
            *next = old + 1;
            return 0;
        }
        if (errno != EEXIST) {
            snprintf(err, errlen, "%s: cannot archive as %s: %s", j->path, j->archived_path,
                     strerror(errno));
            return -1;
        }
    }
    snprintf(err, errlen, "%s: 1000 archives of session %d already", dir, old);
    return -1;
}

int mdqd_journal_open(mdqd_journal *j, const char *dir, int new_session, int sync,
                      mdqd_journal_fn fn, void *ctx, const int64_t *journal_samples,
                      mdqd_journal_opened *out, char *err, size_t errlen)
{
    struct stat st;
    if (make_dir(dir, err, errlen) != 0) return -1;
    if ((size_t)snprintf(j->path, sizeof j->path, "%s/%s", dir, JOURNAL_NAME) >= sizeof j->path) {
        snprintf(err, errlen, "%s: journal path too long", dir);
        return -1;
    }
    int next_session = 1;
    j->archived_session = 0;
    j->archived_samples = 0;
    if (new_session && archive(j, dir, &next_session, err, errlen) != 0) return -1;
    int fd = open(j->path, O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0600);
    if (fd < 0) {
        snprintf(err, errlen, "%s: cannot open journal: %s", j->path, strerror(errno));
        return -1;
    }
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode) || fchmod(fd, 0600) != 0) {
        close(fd);
        snprintf(err, errlen, "%s: journal is not a regular file we own", j->path);
        return -1;
    }
    long good_end = 0;
    int skipped = 0;
    journal_head h;
    memset(&h, 0, sizeof h);
    if (st.st_size > 0 && replay(j->path, fn, ctx, &h, &skipped, &good_end, err, errlen) != 0) {
        close(fd);
        return -1;
    }
    long torn = (long)st.st_size - good_end;
    if (torn > 0 && ftruncate(fd, good_end) != 0) {
        close(fd);
        snprintf(err, errlen, "%s: cannot truncate torn journal tail: %s", j->path,
                 strerror(errno));
        return -1;
    }
    close(fd);
    j->fsync = sync;
    j->log = lcm_eventlog_create(j->path, "a");
    if (!j->log) {
        snprintf(err, errlen, "%s: cannot append to journal: %s", j->path, strerror(errno));
        return -1;
    }
    int fresh = good_end == 0; /* empty (new, or nothing whole in it): a new session */
    int64_t now = mdqd_wall_us();
    if (fresh) {
        j->session = next_session;
        j->session_started_us = now;
        j->session_from_sample = 0;
        mdq_session_t m;
        session_msg(j, &m, *journal_samples, now);
        unsigned char buf[256];
        int n = mdq_session_t_encode(buf, 0, (int)sizeof buf, &m);
        if (n < 0 || mdqd_journal_append(j, SESSION_CHANNEL, buf, n, now, 1) != 0) {
            snprintf(err, errlen, "%s: cannot write the session record: %s", j->path,
                     strerror(errno));
            mdqd_journal_close(j);
            return -1;
        }
    } else if (h.has_session) {
        j->session = h.session.session;
        j->session_started_us = h.session.started_utime;
        j->session_from_sample = h.session.started_from_sample != 0;
    } else {
        j->session = 1;
        j->session_started_us = h.first_utime;
        j->session_from_sample = 1;
    }
    out->fresh = fresh;
    out->skipped = skipped;
    out->torn = torn;
    return 0;
}

void mdqd_journal_close(mdqd_journal *j)
{
    if (j->log) lcm_eventlog_destroy(j->log);
    j->log = NULL;
}

void mdqd_journal_format_local(int64_t utime, char out[32])
{
    format_local(utime, out);
}
