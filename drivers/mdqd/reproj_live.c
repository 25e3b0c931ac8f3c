/* reproj_live.c - mdqd --method reprojection: corners of the judged subset, the fit on a
   sample-count schedule, its journal records (reproj_live.h). */
#define _POSIX_C_SOURCE 200809L
#include "calib.h"

#include <math.h>
#include <string.h>
#include <time.h>

#include <mdq_sample_corners_t.h>

#include "json.h"
#include "reproj_judge.h"

#if MDQD_REPROJ_SLOTS != MDQD_REFINE_CAP || MDQD_REPROJ_CALIB != MDQD_MAX_CALIB
#error "reproj_live.h: MDQD_REPROJ_SLOTS / _CALIB must equal MDQD_REFINE_CAP / MDQD_MAX_CALIB"
#endif
#if MDQD_CORNERS_MAX_DATA > MDQD_JOURNAL_MAX_DATA
#error "reproj_live.h: a corners record must fit MDQD_JOURNAL_MAX_DATA"
#endif


void mdqd_reproj_init(mdqd_cal *d)
{
    mdqd_reproj *r = &d->rp;
    r->pending_calib = -1;
    for (int k = 0; k < d->ncalib; k++) {
        mdqd_reproj_calib *rc = &r->c[k];
        const mdqd_calib *c = &d->calib[k];
        rc->solved_at = -1;
        rc->on = 0;
        rc->valid = 0;
        rc->why[0] = 0;
        if (!d->core->cfg.method_reprojection) continue;
        if (!d->core->cameras[c->camera].has_board) {
            snprintf(rc->why, sizeof rc->why,
                     "method reprojection needs tag corners: camera "
                     "%s has no intrinsics and board (target_pose_t input), so this "
                     "calibration is refined",
                     d->core->cameras[c->camera].name);
            if (!d->core->quiet)
                fprintf(stderr,
                        "mdqd: warning: camera %s group %d: method reprojection needs "
                        "tag_detections_t (intrinsics and board in the camera's entry); "
                        "without them this calibration stays refined\n",
                        d->core->cameras[c->camera].name, c->group);
            continue;
        }
        rc->on = 1;
        snprintf(rc->why, sizeof rc->why, "no reprojection fit yet: refined");
    }
}

/* ------------------------------------------------------------- corners ---- */

static void copy_corners(mdqd_corners *dst, const mdqd_corners *src)
{
    dst->ntags = src->ntags;
    dst->images = src->images;
    memcpy(dst->tags, src->tags, (size_t)src->ntags * sizeof src->tags[0]);
}

void mdqd_reproj_pending_image(mdqd_cal *d, int k, const mdq_board_tag_obs *tags, int ntags,
                               int64_t utime)
{
    mdqd_reproj *r = &d->rp;
    if (!r->c[k].on) return;
    int n = ntags < MDQD_REPROJ_TAGS ? ntags : MDQD_REPROJ_TAGS;
    r->pending.ntags = n > 0 ? n : 0;
    r->pending.images = 1;
    if (n > 0) memcpy(r->pending.tags, tags, (size_t)n * sizeof tags[0]);
    r->pending_calib = k;
    r->pending_utime = utime;
}

void mdqd_reproj_station_add(mdqd_cal *d, int k, const mdq_board_tag_obs *tags, int ntags,
                             int first)
{
    mdqd_reproj *r = &d->rp;
    if (!r->c[k].on) return;
    mdqd_corner_sum *s = &r->sum[k];
    if (first) s->ntags = s->images = 0;
    for (int t = 0; t < ntags; t++) {
        int i = 0;
        while (i < s->ntags && s->id[i] != tags[t].id) i++;
        if (i == s->ntags) {
            if (s->ntags == MDQD_REPROJ_TAGS) continue;
            s->ntags++;
            s->id[i] = tags[t].id;
            s->n[i] = 0;
            memset(s->sum[i], 0, sizeof s->sum[i]);
        }
        for (int c = 0; c < 4; c++) {
            s->sum[i][c][0] += tags[t].corners[c][0];
            s->sum[i][c][1] += tags[t].corners[c][1];
        }
        s->n[i]++;
    }
    s->images++;
}

void mdqd_reproj_pending_station(mdqd_cal *d, int k, int64_t utime)
{
    mdqd_reproj *r = &d->rp;
    if (!r->c[k].on) return;
    const mdqd_corner_sum *s = &r->sum[k];
    r->pending.ntags = s->ntags;
    r->pending.images = s->images;
    for (int i = 0; i < s->ntags; i++) { /* per (tag, corner): the mean pixel */
        r->pending.tags[i].id = s->id[i];
        for (int c = 0; c < 4; c++) {
            r->pending.tags[i].corners[c][0] = s->sum[i][c][0] / s->n[i];
            r->pending.tags[i].corners[c][1] = s->sum[i][c][1] / s->n[i];
        }
    }
    r->pending_calib = k;
    r->pending_utime = utime;
}

void mdqd_reproj_store(mdqd_cal *d, int k, int32_t i, int64_t utime)
{
    mdqd_reproj *r = &d->rp;
    if (!r->c[k].on || i < 0 || i >= MDQD_REPROJ_SLOTS) return;
    if (r->pending_calib == k && r->pending_utime == utime) {
        copy_corners(&r->slot[k][i], &r->pending);
        r->pending_calib = -1;
    } else {
        r->slot[k][i].ntags = 0; /* none, or (journal replay) its record follows */
        r->slot[k][i].images = 0;
    }
}

void mdqd_reproj_move(mdqd_cal *d, int k, int32_t dst, int32_t src)
{
    if (!d->rp.c[k].on || dst == src) return;
    copy_corners(&d->rp.slot[k][dst], &d->rp.slot[k][src]);
}

/* ------------------------------------------------------------- journal ---- */

void mdqd_reproj_journal(mdqd_cal *d, int k, int64_t utime)
{
    mdqd_reproj_calib *rc = &d->rp.c[k];
    const mdqd_calib *c = &d->calib[k];
    if (!rc->on || !d->journal->log || c->rbuf.n < 1 || d->sample_utime[k][c->rbuf.n - 1] != utime)
        return; /* not stored in the subset: its corners never count */
    const mdqd_corners *s = &d->rp.slot[k][c->rbuf.n - 1];
    if (s->ntags < 1) return;
    int32_t ids[MDQD_REPROJ_TAGS];
    double px[MDQD_REPROJ_TAGS][8], *rows[MDQD_REPROJ_TAGS];
    for (int t = 0; t < s->ntags; t++) {
        ids[t] = s->tags[t].id;
        for (int j = 0; j < 4; j++) {
            px[t][2 * j] = s->tags[t].corners[j][0];
            px[t][2 * j + 1] = s->tags[t].corners[j][1];
        }
        rows[t] = px[t];
    }
    mdq_sample_corners_t m;
    m.utime = utime;
    m.camera = (char *)d->core->cameras[c->camera].name;
    m.group = (int16_t)c->group;
    m.setup = (char *)mdq_setup_name(c->setup);
    m.images = s->images;
    m.ntags = s->ntags;
    m.tag_id = ids;
    m.corners_px = rows;
    unsigned char buf[MDQD_CORNERS_MAX_DATA];
    int n = mdq_sample_corners_t_encoded_size(&m);
    if (n > (int)sizeof buf || mdq_sample_corners_t_encode(buf, 0, n, &m) < 0 ||
        mdqd_journal_append(d->journal, MDQD_CORNERS_CHANNEL, buf, n, utime, 1) != 0)
        rc->corners_journal_failed++; /* the sample stays; after a restart it has none */
}

void mdqd_reproj_replay(mdqd_cal *d, const void *data, int len)
{
    mdq_sample_corners_t m;
    if (mdqd_wire_sample_corners(data, len, MDQD_REPROJ_TAGS) != 0 ||
        mdq_sample_corners_t_decode(data, 0, len, &m) < 0)
        return;
    int k = 0;
    for (; k < d->ncalib; k++) {
        const mdqd_calib *c = &d->calib[k];
        if (c->group == m.group && strcmp(d->core->cameras[c->camera].name, m.camera) == 0 &&
            strcmp(mdq_setup_name(c->setup), m.setup) == 0)
            break;
    }
    const mdqd_calib *c = k < d->ncalib ? &d->calib[k] : NULL;
    int32_t i = c ? c->rbuf.n - 1 : -1;
    while (i >= 0 && d->sample_utime[k][i] != m.utime) i--;
    if (c && i >= 0 && d->rp.c[k].on && m.ntags >= 1 && m.ntags <= MDQD_REPROJ_TAGS) {
        const mdqd_camera *cam = &d->core->cameras[c->camera];
        double wlim = 2.0 * cam->K.width + 1000, hlim = 2.0 * cam->K.height + 1000, obj[4][3];
        mdqd_corners *s = &d->rp.slot[k][i];
        int ok = 1;
        for (int t = 0; t < m.ntags && ok; t++) {
            ok = mdq_board_tag_corners(&cam->board, m.tag_id[t], obj) == MDQ_BOARD_OK;
            for (int j = 0; j < 8 && ok; j++)
                ok = isfinite(m.corners_px[t][j]) &&
                     fabs(m.corners_px[t][j]) < (j % 2 ? hlim : wlim);
            if (!ok) break;
            s->tags[t].id = m.tag_id[t];
            for (int j = 0; j < 4; j++) {
                s->tags[t].corners[j][0] = m.corners_px[t][2 * j];
                s->tags[t].corners[j][1] = m.corners_px[t][2 * j + 1];
            }
        }
        s->ntags = ok ? m.ntags : 0; /* a bad record: the station has no corners */
        s->images = ok ? m.images : 0;
    }
    mdq_sample_corners_t_decode_cleanup(&m);
}

/* ----------------------------------------------------------------- fit ---- */

static void solve(mdqd_cal *d, int k)
{
    mdqd_calib *c = &d->calib[k];
    mdqd_reproj *r = &d->rp;
    mdqd_reproj_calib *rc = &r->c[k];
    const mdqd_camera *cam = &d->core->cameras[c->camera];
    rc->valid = 0;
    rc->solved_at = c->samples;
    if (!c->judged || !c->j.have_refined || !c->rbuf.samples) {
        snprintf(rc->why, sizeof rc->why,
                 "no refined result to start the reprojection fit "
                 "from (status %s): refined",
                 c->judged ? res_judge_status_name(c->j.status) : mdq_status_name(c->last_status));
        return;
    }
    int32_t ns = c->rbuf.n;
    int nobs = 0, with = 0;
    const int per_id = mdq_board_corners_per_id(&cam->board); /* 4, or 1 for a point grid */
    for (int32_t i = 0; i < ns; i++) {
        memcpy(r->E[i], c->rbuf.samples[i].T_robot_ee, sizeof r->E[i]);
        const mdqd_corners *s = &r->slot[k][i];
        with += s->ntags > 0;
        for (int t = 0; t < s->ntags; t++) {
            double obj[4][3];
            if (mdq_board_tag_corners(&cam->board, s->tags[t].id, obj) != MDQ_BOARD_OK) continue;
            for (int j = 0; j < per_id; j++) { /* a point grid's 4 "corners" are one point */
                mdq_reproj_obs *o = &r->obs[nobs++];
                o->station = i;
                o->tag = s->tags[t].id;
                for (int a = 0; a < 3; a++) o->obj[a] = obj[j][a] * 1000.0; /* m -> mm */
                o->px[0] = s->tags[t].corners[j][0];
                o->px[1] = s->tags[t].corners[j][1];
            }
        }
    }
    if (with < 3) {
        snprintf(rc->why, sizeof rc->why,
                 "only %d of the %d judged stations have tag corners "
                 "(target_pose_t input or images held for the clock offset): refined",
                 with, (int)ns);
        return;
    }
    mdq_reproj_options ro;
    mdq_reproj_options_default(&ro);
    char err[192];
    int64_t t0 = mdqd_cpu_ns();
    int rcode = mdq_reproj_solve(c->setup, (const double(*)[8])r->E, ns, &cam->K, r->obs, nobs,
                                 c->j.rr.X, c->j.rr.Y, &ro, &rc->res, rc->st, err, sizeof err);
    rc->cpu_ns_last = mdqd_cpu_ns() - t0;
    if (rc->cpu_ns_last > rc->cpu_ns_max) rc->cpu_ns_max = rc->cpu_ns_last;
    rc->solves++;
    if (rcode != 0) {
        snprintf(rc->why, sizeof rc->why, "reprojection fit failed (%s): refined", err);
        return;
    }
    memcpy(rc->start_X, c->j.rr.X, sizeof rc->start_X);
    rc->valid = 1;
    rc->why[0] = 0;
}

/* The dual-arm relations (calib.c: eqs. 1, 15, 16 from c->res.dq) use the fit's X too. */
static void use_fit_x(mdqd_cal *d, int k)
{
    mdqd_calib *c = &d->calib[k];
    const mdqd_reproj_calib *rc = &d->rp.c[k];
    if (rc->on && rc->valid && c->usable && c->j.have_refined)
        memcpy(c->res.dq, rc->res.X, sizeof c->res.dq);
}

void mdqd_reproj_after_sample(mdqd_cal *d, int k, int judged, int from_journal)
{
    int64_t n = d->calib[k].samples;
    if (!d->rp.c[k].on) return;
    if (!from_journal && judged && (n <= MDQD_REPROJ_ALL || n % MDQD_REPROJ_PERIOD == 0))
        solve(d, k);
    use_fit_x(d, k);
}

void mdqd_reproj_final(mdqd_cal *d, int k)
{
    mdqd_reproj_calib *rc = &d->rp.c[k];
    const mdqd_calib *c = &d->calib[k];
    if (!rc->on) return;
    int same = rc->valid && rc->solved_at == c->samples && c->j.have_refined;
    for (int i = 0; i < 8 && same; i++) same = rc->start_X[i] == c->j.rr.X[i];
    if (same) {
        use_fit_x(d, k); /* this subset, from this start: the same fit */
        return;
    }
    solve(d, k);
    use_fit_x(d, k);
}

const res_judgement *mdqd_reproj_judgement(mdqd_cal *d, int k)
{
    mdqd_reproj_calib *rc = &d->rp.c[k];
    if (!rc->on || !rc->valid || !d->calib[k].j.have_refined) return &d->calib[k].j;
    rc->view = d->calib[k].j;
    mdq_reproj_judge_apply(&rc->res, rc->st, &rc->view, NULL);
    return &rc->view;
}

const char *mdqd_reproj_for_result(mdqd_cal *d, int k, const res_judgement **j,
                                   const mdq_refine_detail **detail)
{
    mdqd_reproj_calib *rc = &d->rp.c[k];
    const mdqd_calib *c = &d->calib[k];
    mdqd_reproj_final(d, k);
    if (!rc->on || !rc->valid || !c->j.have_refined || rc->res.n_stations != c->rbuf.n) return NULL;
    rc->view = c->j;
    memcpy(d->rp.detail, d->refine_detail, (size_t)c->rbuf.n * sizeof d->rp.detail[0]);
    mdq_reproj_judge_apply(&rc->res, rc->st, &rc->view, d->rp.detail);
    *j = &rc->view;
    *detail = d->rp.detail;
    return "reprojection";
}

int mdqd_reproj_write(mdqd_cal *d, int k, FILE *f, const char *indent)
{
    const mdqd_reproj_calib *rc = &d->rp.c[k];
    if (rc->on && rc->valid && rc->res.n_stations == d->calib[k].rbuf.n)
        return mdq_reproj_judge_write(f, indent, &rc->res, rc->st, NULL, d->sample_utime[k],
                                      rc->start_X);
    if (!d->core->cfg.method_reprojection) return 0;
    fprintf(f, ",\n%s\"method_note\": ", indent);
    return res_json_string(f, rc->why);
}

void mdqd_reproj_summary(const mdqd_cal *d)
{
    for (int k = 0; k < d->ncalib; k++) {
        const mdqd_reproj_calib *rc = &d->rp.c[k];
        const mdqd_calib *c = &d->calib[k];
        if (!d->core->cfg.method_reprojection) return;
        if (!rc->valid) {
            fprintf(stderr, "mdqd: camera %s group %d: %s\n", d->core->cameras[c->camera].name,
                    c->group, rc->why);
            continue;
        }
        fprintf(stderr,
                "mdqd: camera %s group %d: reprojection fit over %d stations, %d "
                "corners, %.3f px RMS; %lld fits, the last %.1f ms CPU, the longest %.1f ms\n",
                d->core->cameras[c->camera].name, c->group, rc->res.n_inliers,
                rc->res.n_corners_used, rc->res.rms_px, (long long)rc->solves,
                rc->cpu_ns_last * 1e-6, rc->cpu_ns_max * 1e-6);
    }
}
