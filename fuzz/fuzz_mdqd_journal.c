/* fuzz_mdqd_journal.c - the journal replay (mdqd_resume: LCM event log reader, wire
   check, decode, mdqd_accept, sample_corners_t records and the reprojection fit after the
   replay, torn-tail cut) on any file content, in a private directory. */
#include <sys/stat.h>
#include <unistd.h>

#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static char dir[256], path[512];
    static mdqd *d;
    if (!dir[0]) {
        const char *t = getenv("TMPDIR");
        snprintf(dir, sizeof dir, "%s/mdq-fuzz-journal-%ld", t ? t : "/tmp", (long)getpid());
        mkdir(dir, 0700);
        snprintf(path, sizeof path, "%s/mdqd-journal.lcmlog", dir);
        d = fuzz_daemon(MDQD_PAIR_SETTLE, 0);
        d->core.cfg.method_reprojection = 1; /* corners records attach and fit (reproj_live.h) */
        mdqd_reproj_init(&d->cal);
    }
    if (size > 1 << 16) return 0;
    FILE *f = fopen(path, "wb");
    if (!f || (size && fwrite(data, 1, size, f) != size) || fclose(f) != 0) abort();
    /* a fresh daemon state for each journal (the calibrations only; cheap) */
    for (int k = 0; k < d->cal.ncalib; k++) {
        mdq_he_init(&d->cal.calib[k].st, d->cal.calib[k].setup);
        d->cal.calib[k].samples = 0;
        d->cal.calib[k].last_utime = INT64_MIN;
        d->cal.calib[k].have_ok = 0;
    }
    char err[1024];
    if (mdqd_resume(d, dir, err, sizeof err) == 0) {
        struct stat st;
        if (stat(path, &st) != 0 || (st.st_mode & 0777) != 0600) abort();
        mdqd_journal_close(&d->journal);
    }
    return 0;
}
