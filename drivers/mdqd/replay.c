/* replay.c - the journal's records back into the calibrations: the callback that feeds
   every replayed sample through mdqd_accept, the entry point of the live path (calib.h). */
#include "calib.h"

#include <string.h>

#include <mdq_sample_t.h>

/* What one replay carries from record to record: the covariance record of the sample that
   follows it. */
typedef struct {
    mdqd_cal *d;
    int have_cov, cov_group;
    int64_t cov_utime;
    char cov_camera[MDQD_NAME_LEN];
    mdqd_cov cov;
} replay_ctx;

/* The calibration of a journaled (camera, group, setup), or -1. */
static int find_calib(const mdqd_cal *d, const char *camera, int group, const char *setup)
{
    for (int k = 0; k < d->ncalib; k++) {
        const mdqd_calib *c = &d->calib[k];
        if (c->group == group && strcmp(d->core->cameras[c->camera].name, camera) == 0 &&
            strcmp(mdq_setup_name(c->setup), setup) == 0)
            return k;
    }
    return -1;
}

/* mdqd_journal_fn: 1 when the record is skipped (bad, or not for a configured
   calibration). */
static int on_record(void *ctx, const char *chan, const unsigned char *data, int len)
{
    replay_ctx *r = (replay_ctx *)ctx;
    mdqd_cal *d = r->d;
    if (strcmp(chan, MDQD_CORNERS_CHANNEL) == 0) { /* reproj_live.c: after its sample */
        mdqd_reproj_replay(d, data, len);
        return 0;
    }
    if (strcmp(chan, MDQD_JOURNAL_COV) == 0) {
        r->have_cov = mdqd_cov_decode_record(data, len, &r->cov_utime, r->cov_camera, &r->cov_group,
                                             &r->cov) == 0;
        return !r->have_cov;
    }
    int cov_ok = r->have_cov; /* for this record only */
    r->have_cov = 0;
    mdq_sample_t s;
    if (strcmp(chan, MDQD_JOURNAL_SAMPLE) != 0 || mdqd_wire_sample(data, len) != 0 ||
        mdq_sample_t_decode(data, 0, len, &s) < 0)
        return 1;
    int k = find_calib(d, s.camera, s.group, s.setup);
    cov_ok = cov_ok && r->cov_utime == s.utime && r->cov_group == s.group &&
             strcmp(r->cov_camera, s.camera) == 0;
    if (k >= 0)
        mdqd_accept(d, k, s.utime, s.image_utime, s.robot_dq, s.target_dq, s.images,
                    cov_ok ? &r->cov : NULL, 1);
    mdq_sample_t_decode_cleanup(&s);
    return k < 0;
}

/* The first stderr line: what this calibration starts from. */
static void say_resumed(const mdqd_cal *d, const mdqd_journal_opened *o)
{
    const mdqd_journal *j = d->journal;
    char when[32];
    mdqd_journal_format_local(j->session_started_us, when);
    if (o->fresh && j->archived_session)
        fprintf(stderr,
                "mdqd: new session %d in %s; %lld samples of session %d archived "
                "as %s\n",
                j->session, j->path, (long long)j->archived_samples, j->archived_session,
                j->archived_path);
    else if (o->fresh) fprintf(stderr, "mdqd: new session %d in %s\n", j->session, j->path);
    else
        fprintf(stderr,
                "mdqd: resuming %lld samples recorded %s (session %d) from %s%s; "
                "--new-session starts empty\n",
                (long long)d->core->journal_samples, when, j->session, j->path,
                j->session_from_sample ? " (no session record: an older journal)" : "");
    if (o->skipped)
        fprintf(stderr,
                "mdqd: journal: %d records not for a configured calibration, "
                "skipped\n",
                o->skipped);
    if (o->torn > 0) fprintf(stderr, "mdqd: journal: cutting a torn tail of %ld bytes\n", o->torn);
}

int mdqd_cal_resume(mdqd_cal *d, const char *dir, char *err, size_t errlen)
{
    replay_ctx r;
    memset(&r, 0, sizeof r);
    r.d = d;
    mdqd_journal_opened o;
    if (mdqd_journal_open(d->journal, dir, d->core->cfg.journal_new_session,
                          d->core->cfg.journal_fsync, on_record, &r, &d->core->journal_samples, &o,
                          err, errlen) != 0)
        return -1;
    if (!d->core->quiet) say_resumed(d, &o);
    for (int k = 0; k < d->ncalib; k++) mdqd_cal_final(d, k); /* the replayed samples, once */
    mdqd_publish_calibrations(d); /* and their estimate now, not at the next new sample */
    return 0;
}

void mdqd_cal_publish_session(mdqd_cal *d, int64_t now_us)
{
    mdqd_journal_publish_session(d->journal, d->core->pub, d->core->cfg.ch_session,
                                 d->core->journal_samples, now_us);
}
