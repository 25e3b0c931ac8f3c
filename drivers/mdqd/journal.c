/* journal.c - the accepted-sample journal: an LCM event log, mode 0600 (mdqd.h).
 *
 * Record: one event on channel "MDQ_SAMPLE" holding an mdq_sample_t (lcm-gen encoded).
 * Written and flushed (fflush, and fsync unless disabled) BEFORE the sample is used, so
 * whatever was accepted survives a SIGKILL. On open every complete record is replayed into
 * its (camera, group) calibration in order; a torn tail (a record cut by a crash or a full
 * disk) is cut off so that appends start on a record boundary. The path is built from the
 * configured directory only, opened with O_NOFOLLOW (no symlink games).
 */
#define _POSIX_C_SOURCE 200809L
#include "mdqd.h"

#include <errno.h>
#include <fcntl.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <mdq_sample_t.h>

#define JOURNAL_CHANNEL "MDQ_SAMPLE"
#define JOURNAL_NAME "mdqd-journal.lcmlog"

#define JOURNAL_SYNC 0xEDA1DA01u   /* LCM event log sync word */
#define JOURNAL_MAX_DATA 4096       /* an mdq_sample_t is ~250 bytes */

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

static int replay(mdqd *d, char *err, size_t errlen, long *good_end)
{
    FILE *log = fopen(d->journal_path, "rb");
    if (!log) {
        snprintf(err, errlen, "%s: cannot read journal: %s", d->journal_path, strerror(errno));
        return -1;
    }
    *good_end = 0;
    int skipped = 0;
    unsigned char data[JOURNAL_MAX_DATA];
    char chan[MDQD_NAME_LEN];
    int datalen;
    while (mdqd_log_read(log, chan, data, JOURNAL_MAX_DATA, &datalen, NULL) == 1) {
        long end = ftell(log);
        mdq_sample_t s;
        int ok = strcmp(chan, JOURNAL_CHANNEL) == 0 && mdqd_wire_sample(data, datalen) == 0 &&
                 mdq_sample_t_decode(data, 0, datalen, &s) >= 0;
        if (!ok) {
            skipped++;
            *good_end = end;
            continue;
        }
        int k;
        for (k = 0; k < d->ncalib; k++) {
            const mdqd_calib *c = &d->calib[k];
            if (c->group == s.group && strcmp(d->cameras[c->camera].name, s.camera) == 0 &&
                strcmp(mdq_setup_name(c->setup), s.setup) == 0)
                break;
        }
        if (k < d->ncalib)
            mdqd_accept(d, k, s.utime, s.image_utime, s.robot_dq, s.target_dq, s.images, 1);
        else
            skipped++;
        mdq_sample_t_decode_cleanup(&s);
        *good_end = end;
    }
    fclose(log);
    if (skipped && !d->quiet)
        fprintf(stderr, "mdqd: journal: %d records not for a configured calibration, skipped\n",
                skipped);
    return 0;
}

int mdqd_journal_open(mdqd *d, const char *dir, char *err, size_t errlen)
{
    struct stat st;
    if (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode)) {
        snprintf(err, errlen, "%s: journal directory missing", dir);
        return -1;
    }
    if ((size_t)snprintf(d->journal_path, sizeof d->journal_path, "%s/%s", dir, JOURNAL_NAME) >=
        sizeof d->journal_path) {
        snprintf(err, errlen, "%s: journal path too long", dir);
        return -1;
    }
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
    if (st.st_size > 0 && replay(d, err, errlen, &good_end) != 0) {
        close(fd);
        return -1;
    }
    if (st.st_size > good_end) {
        if (!d->quiet)
            fprintf(stderr, "mdqd: journal: cutting a torn tail of %lld bytes\n",
                    (long long)(st.st_size - good_end));
        if (ftruncate(fd, good_end) != 0) {
            close(fd);
            snprintf(err, errlen, "%s: cannot truncate torn journal tail: %s", d->journal_path,
                     strerror(errno));
            return -1;
        }
    }
    close(fd);
    d->journal = lcm_eventlog_create(d->journal_path, "a");
    if (!d->journal) {
        snprintf(err, errlen, "%s: cannot append to journal: %s", d->journal_path,
                 strerror(errno));
        return -1;
    }
    for (int k = 0; k < d->ncalib; k++) mdqd_refine(d, k); /* the replayed samples, once */
    return 0;
}

int mdqd_journal_append(mdqd *d, const void *buf, int len, int64_t utime)
{
    lcm_eventlog_event_t ev;
    memset(&ev, 0, sizeof ev);
    ev.timestamp = utime;
    ev.channellen = (int32_t)strlen(JOURNAL_CHANNEL);
    ev.channel = (char *)JOURNAL_CHANNEL;
    ev.datalen = len;
    ev.data = (void *)buf;
    FILE *f = d->journal->f;
    long start = ftell(f);
    if (lcm_eventlog_write_event(d->journal, &ev) == 0 && fflush(f) == 0 &&
        (!d->cfg.journal_fsync || fsync(fileno(f)) == 0))
        return 0;
    /* a partial record (full disk, I/O error): cut it so the next append starts clean */
    clearerr(f);
    if (start >= 0 && ftruncate(fileno(f), start) == 0) fseek(f, start, SEEK_SET);
    return -1;
}

void mdqd_journal_close(mdqd *d)
{
    if (d->journal) lcm_eventlog_destroy(d->journal);
    d->journal = NULL;
}
