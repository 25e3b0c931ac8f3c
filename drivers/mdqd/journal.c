/* journal.c - the accepted-sample journal: an LCM event log, mode 0600 (mdqd.h).
 *
 * Record: one event on channel "MDQ_SAMPLE" holding an mdq_sample_t (lcm-gen encoded).
 * Written and flushed (fflush, and fsync unless disabled) BEFORE the sample is used, so
 * whatever was accepted survives a SIGKILL. On open every complete record is replayed into
 * its (camera, group) calibration in order; a torn tail (a record cut by a crash or a full
 * disk) is cut off so that appends start on a record boundary. The path is built from the
 * configured directory only, opened with O_NOFOLLOW (no symlink games).
 *
 * Sessions (issue 11.4): the first record of a journal is a session_t on "MDQ_SESSION"
 * (session number, wall-clock start). A journal written before sessions has none: it is
 * session 1, started at its first record's utime. --new-session renames the journal to
 * mdqd-journal.session-N.lcmlog (never over an existing file: link + unlink, then .2, .3
 * ...) and starts session N+1 with an empty journal. A missing directory is created 0700.
 */
#define _POSIX_C_SOURCE 200809L
#include "mdqd.h"

#include <errno.h>
#include <fcntl.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <mdq_sample_t.h>
#include <mdq_session_t.h>

#include <time.h>

#define JOURNAL_CHANNEL "MDQ_SAMPLE"
#define COV_CHANNEL "MDQ_SAMPLE_COV"      /* sample_cov_t, before its sample_t (cov.c) */
#define SESSION_CHANNEL "MDQ_SESSION"
#define JOURNAL_NAME "mdqd-journal.lcmlog"

#define JOURNAL_SYNC 0xEDA1DA01u   /* LCM event log sync word */
#define JOURNAL_MAX_DATA MDQD_CORNERS_MAX_DATA /* an mdq_sample_t is ~250 bytes, corners 4.5 KB */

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

int mdqd_log_read(FILE *f, char chan[MDQD_NAME_LEN], unsigned char *data, int cap,
                  int *datalen, int64_t *timestamp)
{
    for (;;) {
        uint32_t sync = 0;
        int ch;
        while ((ch = getc(f)) != EOF && (sync = (sync << 8) | (unsigned)ch) != JOURNAL_SYNC) {
        }
        if (ch == EOF) return 0;
        long after_sync = ftell(f);
        uint64_t num, ts, cl, dl;
        if (read_be(f, 8, &num) || read_be(f, 8, &ts) || read_be(f, 4, &cl) ||
            read_be(f, 4, &dl))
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
    int has_session;        /* the first record is a session record */
    mdq_session_t session;
    int64_t first_utime;    /* first record's timestamp (journals without a session) */
    int records, samples;   /* complete records; of them MDQ_SAMPLE */
} journal_head;

/* Replay (d != NULL) or only scan (d == NULL) a journal: head, counts, good end. */
static int replay(mdqd *d, const char *path, journal_head *h, int *skipped, long *good_end,
                  char *err, size_t errlen)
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
    /* the covariance record of the sample that follows it (cov.c) */
    int have_cov = 0, cov_group = 0;
    int64_t cov_utime = 0;
    char cov_camera[MDQD_NAME_LEN];
    mdqd_cov cov;
    while (mdqd_log_read(log, chan, data, JOURNAL_MAX_DATA, &datalen, &ts) == 1) {
        long end = ftell(log);
        if (h->records++ == 0) h->first_utime = ts;
        *good_end = end;
        if (h->records == 1 && strcmp(chan, SESSION_CHANNEL) == 0 &&
            decode_session(data, datalen, &h->session) == 0) {
            h->has_session = 1;
            continue;
        }
        if (strcmp(chan, MDQD_CORNERS_CHANNEL) == 0) { /* reproj_live.c: after its sample */
            if (d) mdqd_reproj_replay(d, data, datalen);
            continue;
        }
        if (strcmp(chan, COV_CHANNEL) == 0) {
            have_cov = mdqd_cov_decode_record(data, datalen, &cov_utime, cov_camera, &cov_group,
                                              &cov) == 0;
            if (!have_cov) (*skipped)++;
            continue;
        }
        int cov_ok = have_cov; /* for this record only */
        have_cov = 0;
        mdq_sample_t s;
        int ok = strcmp(chan, JOURNAL_CHANNEL) == 0 && mdqd_wire_sample(data, datalen) == 0 &&
                 mdq_sample_t_decode(data, 0, datalen, &s) >= 0;
        if (!ok) {
            (*skipped)++;
            continue;
        }
        h->samples++;
        int k = d ? 0 : -1;
        if (d)
            for (k = 0; k < d->ncalib; k++) {
                const mdqd_calib *c = &d->calib[k];
                if (c->group == s.group && strcmp(d->cameras[c->camera].name, s.camera) == 0 &&
                    strcmp(mdq_setup_name(c->setup), s.setup) == 0)
                    break;
            }
        cov_ok = cov_ok && cov_utime == s.utime && cov_group == s.group &&
                 strcmp(cov_camera, s.camera) == 0;
        if (d && k < d->ncalib)
            mdqd_accept(d, k, s.utime, s.image_utime, s.robot_dq, s.target_dq, s.images,
                        cov_ok ? &cov : NULL, 1);
        else if (d)
            (*skipped)++;
        mdq_sample_t_decode_cleanup(&s);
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

static int write_event_sync(mdqd *d, const char *channel, const void *buf, int len,
                            int64_t utime, int sync)
{
    lcm_eventlog_event_t ev;
    memset(&ev, 0, sizeof ev);
    ev.timestamp = utime;
    ev.channellen = (int32_t)strlen(channel);
    ev.channel = (char *)channel;
    ev.datalen = len;
    ev.data = (void *)buf;
    FILE *f = d->journal->f;
    long start = ftell(f);
    if (lcm_eventlog_write_event(d->journal, &ev) == 0 && fflush(f) == 0 &&
        (!sync || !d->cfg.journal_fsync || fsync(fileno(f)) == 0))
        return 0;
    /* a partial record (full disk, I/O error): cut it so the next append starts clean */
    clearerr(f);
    if (start >= 0 && ftruncate(fileno(f), start) == 0) fseek(f, start, SEEK_SET);
    return -1;
}

static int write_event(mdqd *d, const char *channel, const void *buf, int len, int64_t utime)
{
    return write_event_sync(d, channel, buf, len, utime, 1);
}

static void session_msg(const mdqd *d, mdq_session_t *m, int64_t now_us)
{
    memset(m, 0, sizeof *m);
    m->utime = now_us;
    m->session = d->session;
    m->started_utime = d->session_started_us;
    m->started_from_sample = (int8_t)d->session_from_sample;
    m->journal_samples = d->journal_samples;
    m->archived_session = d->archived_session;
    m->archived_samples = d->archived_samples;
}

void mdqd_publish_session(mdqd *d, int64_t now_us)
{
    if (!d->pub || !d->session) return;
    mdq_session_t m;
    session_msg(d, &m, now_us);
    mdq_session_t_publish(d->pub, d->cfg.ch_session, &m);
}

/* --new-session: rename the journal to DIR/mdqd-journal.session-N[.K].lcmlog, never over an
   existing file. Sets d->archived_*; the next session number in *next. */
static int archive(mdqd *d, const char *dir, int *next, char *err, size_t errlen)
{
    struct stat st;
    *next = 1;
    if (lstat(d->journal_path, &st) != 0) return 0; /* nothing to archive */
    if (!S_ISREG(st.st_mode)) {
        snprintf(err, errlen, "%s: journal is not a regular file we own", d->journal_path);
        return -1;
    }
    if (st.st_size == 0) return 0;
    journal_head h;
    int skipped;
    long good_end;
    if (replay(NULL, d->journal_path, &h, &skipped, &good_end, err, errlen) != 0) return -1;
    int old = h.has_session ? h.session.session : 1;
    for (int k = 1; k < 1000; k++) {
        char suffix[24] = "";
        if (k > 1) snprintf(suffix, sizeof suffix, ".%d", k);
        if ((size_t)snprintf(d->archived_path, sizeof d->archived_path,
                             "%s/mdqd-journal.session-%d%s.lcmlog", dir, old, suffix) >=
            sizeof d->archived_path) {
            snprintf(err, errlen, "%s: journal path too long", dir);
            return -1;
        }
        if (link(d->journal_path, d->archived_path) == 0) {
            chmod(d->archived_path, 0600);
            if (unlink(d->journal_path) != 0) {
                snprintf(err, errlen, "%s: cannot remove after archiving as %s: %s",
                         d->journal_path, d->archived_path, strerror(errno));
                return -1;
            }
            d->archived_session = old;
            d->archived_samples = h.samples;
            *next = old + 1;
            return 0;
        }
        if (errno != EEXIST) {
            snprintf(err, errlen, "%s: cannot archive as %s: %s", d->journal_path,
                     d->archived_path, strerror(errno));
            return -1;
        }
    }
    snprintf(err, errlen, "%s: 1000 archives of session %d already", dir, old);
    return -1;
}

int mdqd_journal_open(mdqd *d, const char *dir, char *err, size_t errlen)
{
    struct stat st;
    if (make_dir(dir, err, errlen) != 0) return -1;
    if ((size_t)snprintf(d->journal_path, sizeof d->journal_path, "%s/%s", dir, JOURNAL_NAME) >=
        sizeof d->journal_path) {
        snprintf(err, errlen, "%s: journal path too long", dir);
        return -1;
    }
    int next_session = 1;
    d->archived_session = 0;
    d->archived_samples = 0;
    if (d->cfg.journal_new_session && archive(d, dir, &next_session, err, errlen) != 0)
        return -1;
    int fd = open(d->journal_path, O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0600);
    if (fd < 0) {
        snprintf(err, errlen, "%s: cannot open journal: %s", d->journal_path, strerror(errno));
        return -1;
    }
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode) || fchmod(fd, 0600) != 0) {
        close(fd);
        snprintf(err, errlen, "%s: journal is not a regular file we own", d->journal_path);
        return -1;
    }
    long good_end = 0;
    int skipped = 0;
    journal_head h;
    memset(&h, 0, sizeof h);
    if (st.st_size > 0 &&
        replay(d, d->journal_path, &h, &skipped, &good_end, err, errlen) != 0) {
        close(fd);
        return -1;
    }
    long torn = (long)st.st_size - good_end;
    if (torn > 0 && ftruncate(fd, good_end) != 0) {
        close(fd);
        snprintf(err, errlen, "%s: cannot truncate torn journal tail: %s", d->journal_path,
                 strerror(errno));
        return -1;
    }
    close(fd);
    d->journal = lcm_eventlog_create(d->journal_path, "a");
    if (!d->journal) {
        snprintf(err, errlen, "%s: cannot append to journal: %s", d->journal_path,
                 strerror(errno));
        return -1;
    }
    int fresh = good_end == 0; /* empty (new, or nothing whole in it): a new session */
    int64_t now = mdqd_wall_us();
    if (fresh) {
        d->session = next_session;
        d->session_started_us = now;
        d->session_from_sample = 0;
        mdq_session_t m;
        session_msg(d, &m, now);
        unsigned char buf[256];
        int n = mdq_session_t_encode(buf, 0, (int)sizeof buf, &m);
        if (n < 0 || write_event(d, SESSION_CHANNEL, buf, n, now) != 0) {
            snprintf(err, errlen, "%s: cannot write the session record: %s", d->journal_path,
                     strerror(errno));
            mdqd_journal_close(d);
            return -1;
        }
    } else if (h.has_session) {
        d->session = h.session.session;
        d->session_started_us = h.session.started_utime;
        d->session_from_sample = h.session.started_from_sample != 0;
    } else {
        d->session = 1;
        d->session_started_us = h.first_utime;
        d->session_from_sample = 1;
    }
    if (!d->quiet) { /* the first line: what this calibration starts from */
        char when[32];
        format_local(d->session_started_us, when);
        if (fresh && d->archived_session)
            fprintf(stderr, "mdqd: new session %d in %s; %lld samples of session %d archived "
                            "as %s\n", d->session, d->journal_path,
                    (long long)d->archived_samples, d->archived_session, d->archived_path);
        else if (fresh)
            fprintf(stderr, "mdqd: new session %d in %s\n", d->session, d->journal_path);
        else
            fprintf(stderr, "mdqd: resuming %lld samples recorded %s (session %d) from %s%s; "
                            "--new-session starts empty\n", (long long)d->journal_samples, when,
                    d->session, d->journal_path,
                    d->session_from_sample ? " (no session record: an older journal)" : "");
        if (skipped)
            fprintf(stderr, "mdqd: journal: %d records not for a configured calibration, "
                            "skipped\n", skipped);
        if (torn > 0)
            fprintf(stderr, "mdqd: journal: cutting a torn tail of %ld bytes\n", torn);
    }
    for (int k = 0; k < d->ncalib; k++) { /* the replayed samples, once */
        mdqd_refine(d, k);
        mdqd_reproj_final(d, k);
    }
    mdqd_publish_calibrations(d); /* and their estimate now, not at the next new sample */
    return 0;
}

int mdqd_journal_append(mdqd *d, const void *buf, int len, int64_t utime)
{
    return write_event(d, JOURNAL_CHANNEL, buf, len, utime);
}

int mdqd_journal_append_on(mdqd *d, const char *channel, const void *buf, int len,
                           int64_t utime)
{
    return write_event(d, channel, buf, len, utime);
}

int mdqd_journal_append_cov(mdqd *d, const void *buf, int len, int64_t utime)
{
    return write_event_sync(d, COV_CHANNEL, buf, len, utime, 0); /* the sample's sync covers it */
}

void mdqd_journal_close(mdqd *d)
{
    if (d->journal) lcm_eventlog_destroy(d->journal);
    d->journal = NULL;
}
