/* ingest.c - LCM handlers: wire check, lcm-gen decode, validation, counters (ingest.h). */
#define _POSIX_C_SOURCE 200809L
#include "ingest.h"

#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <lcm/eventlog.h>
#include <stdint.h>
#include <stdio.h>

#include <mdq_fs100_pose_t.h>
#include <mdq_tag_detections_t.h>
#include <mdq_target_pose_t.h>

/* A utime we are willing to reason about: after 1970 + 1 s, before year ~2255. */
static int sane_utime(int64_t t)
{
    return t > 1000000 && t < (int64_t)9000000000000000LL;
}

/* |v| <= lim without abs(): abs(INT32_MIN) overflows (undefined; in practice it stays
   negative, so -2147 m passed the 10 m check: found by test_badinput). */
static int within(int32_t v, int32_t lim)
{
    return v >= -lim && v <= lim;
}

/* ------------------------------------------------------------ robot ---- */

void mdqd_on_pose(mdqd_ingest *d, const void *data, int len)
{
    d->core->received++;
    mdq_fs100_pose_t m;
    if (mdqd_wire_fs100_pose(data, len) != 0 || mdq_fs100_pose_t_decode(data, 0, len, &m) < 0) {
        mdqd_reject(d->core, MDQD_R_DECODE);
        return;
    }
    if (m.group < 1 || m.group > MDQD_MAX_GROUPS || !d->core->group_used[m.group]) {
        mdqd_reject(d->core, MDQD_R_UNKNOWN_GROUP);
        return;
    }
    if (m.frame != 16) {
        mdqd_reject(d->core, MDQD_R_FRAME);
        return;
    }
    if (m.tool != d->core->cfg.tool[m.group]) { /* another TCP: never mixed into this group's X */
        if (!d->core->quiet && !d->tool_warned[m.group])
            fprintf(stderr,
                    "mdqd: group %d reports tool %ld, configured tool %d: its poses "
                    "are rejected (reason tool); if X should be relative to that "
                    "tool's TCP, set tool: %ld for group %d (or --tool %d:%ld)\n",
                    m.group, (long)m.tool, d->core->cfg.tool[m.group], (long)m.tool, m.group,
                    m.group, (long)m.tool);
        d->tool_warned[m.group] = 1;
        mdqd_reject(d->core, MDQD_R_TOOL);
        return;
    }
    const int32_t lim_um = 10000000, lim_e4 = 3600000; /* 10 m, 360 degrees */
    if (!sane_utime(m.utime) || !within(m.x_um, lim_um) || !within(m.y_um, lim_um) ||
        !within(m.z_um, lim_um) || !within(m.rx_e4deg, lim_e4) || !within(m.ry_e4deg, lim_e4) ||
        !within(m.rz_e4deg, lim_e4) || m.running < -1 || m.running > 1) {
        mdqd_reject(d->core, MDQD_R_RANGE);
        return;
    }
    if (m.utime < d->pair->robot[m.group].newest - d->core->cfg.reorder_window_us) {
        mdqd_reject(d->core, MDQD_R_TOO_LATE);
        return;
    }
    mdq_fs100_pose fp = {m.x_um, m.y_um, m.z_um, m.rx_e4deg, m.ry_e4deg, m.rz_e4deg};
    mdqd_robot_pose p;
    p.t = m.utime;
    p.running = m.running;
    if (mdq_fs100_to_dq(&fp, p.dq) != MDQ_OK) {
        mdqd_reject(d->core, MDQD_R_RANGE);
        return;
    }
    mdqd_robot_insert(d->pair, m.group, &p);
    if (d->pair->nqueue) mdqd_process_ready(d->pair);
}

/* ------------------------------------------------------- detections ---- */

/* one scratch image: too big for the stack of a handler called from LCM */
static mdqd_image *scratch(mdqd_ingest *d)
{
    memset(&d->scratch, 0, offsetof(mdqd_image, tags));
    return &d->scratch;
}

void mdqd_on_detections(mdqd_ingest *d, const void *data, int len)
{
    d->core->received++;
    mdq_tag_detections_t m;
    if (mdqd_wire_tag_detections(data, len, MDQD_MAX_DETECTIONS) != 0 ||
        mdq_tag_detections_t_decode(data, 0, len, &m) < 0) {
        mdqd_reject(d->core, MDQD_R_DECODE);
        return;
    }
    mdqd_reason why = MDQD_R_COUNT;
    int cam = mdqd_find_camera(d->core, m.camera);
    if (cam < 0) why = MDQD_R_UNKNOWN_CAMERA;
    else if (!sane_utime(m.utime)) why = MDQD_R_RANGE;
    else if (!d->core->cameras[cam].has_board) why = MDQD_R_NO_BOARD;
    else if (strcmp(m.family, d->core->cameras[cam].board.family) != 0) why = MDQD_R_FAMILY;
    if (why != MDQD_R_COUNT) {
        mdq_tag_detections_t_decode_cleanup(&m);
        mdqd_reject(d->core, why);
        return;
    }
    const mdqd_camera *c = &d->core->cameras[cam];
    mdqd_image *im = scratch(d);
    im->camera = cam;
    im->image_utime = m.utime;
    im->t_robot = m.utime + d->core->clock_offset_us;
    double wlim = 2.0 * c->K.width + 1000, hlim = 2.0 * c->K.height + 1000;
    int nonfinite = 0;
    for (int i = 0; i < m.ndetections; i++) {
        const mdq_tag_detection_t *t = &m.detections[i];
        int ok = isfinite(t->decision_margin) && isfinite(t->center[0]) && isfinite(t->center[1]);
        for (int j = 0; j < 4 && ok; j++)
            ok = isfinite(t->corners[j][0]) && isfinite(t->corners[j][1]) &&
                 fabs(t->corners[j][0]) < wlim && fabs(t->corners[j][1]) < hlim;
        if (!ok) {
            nonfinite = 1;
            break;
        }
        double obj[4][3];
        if (t->hamming < 0 || t->hamming > d->core->cfg.max_hamming ||
            t->decision_margin < d->core->cfg.min_decision_margin ||
            mdq_board_tag_corners(&c->board, t->id, obj) != MDQ_BOARD_OK ||
            im->ntags == MDQD_MAX_QUEUED_TAGS) {
            d->core->tags_dropped++;
            continue;
        }
        mdq_board_tag_obs *o = &im->tags[im->ntags++];
        o->id = t->id;
        memcpy(o->corners, t->corners, sizeof o->corners);
    }
    mdq_tag_detections_t_decode_cleanup(&m);
    if (nonfinite) {
        mdqd_reject(d->core, MDQD_R_NONFINITE);
        return;
    }
    if (im->ntags == 0) {
        mdqd_reject(d->core, MDQD_R_NO_TAGS);
        return;
    }
    mdqd_queue_image(d->pair, im);
}

/* ------------------------------------------------------ target pose ---- */

void mdqd_on_target(mdqd_ingest *d, const void *data, int len)
{
    d->core->received++;
    mdq_target_pose_t m;
    if (mdqd_wire_target_pose(data, len) != 0 || mdq_target_pose_t_decode(data, 0, len, &m) < 0) {
        mdqd_reject(d->core, MDQD_R_DECODE);
        return;
    }
    int cam = mdqd_find_camera(d->core, m.camera);
    mdqd_reason why = MDQD_R_COUNT;
    double v[8] = {m.position_mm[0], m.position_mm[1], m.position_mm[2], m.orientation[0],
                   m.orientation[1], m.orientation[2], m.orientation[3], m.reprojection_px};
    if (cam < 0) why = MDQD_R_UNKNOWN_CAMERA;
    else {
        for (int i = 0; i < 8 && why == MDQD_R_COUNT; i++)
            if (!isfinite(v[i])) why = MDQD_R_NONFINITE;
    }
    if (why == MDQD_R_COUNT &&
        (!sane_utime(m.utime) || fabs(v[0]) > 1e5 || fabs(v[1]) > 1e5 || fabs(v[2]) > 1e5))
        why = MDQD_R_RANGE;
    if (why == MDQD_R_COUNT && m.reprojection_px >= 0 &&
        m.reprojection_px > d->core->cfg.max_rms_px)
        why = MDQD_R_BOARD_POSE;
    mdqd_image *im = scratch(d);
    if (why == MDQD_R_COUNT) {
        mdq_status s = mdq_dq_from_qt(m.orientation, m.position_mm, im->target);
        if (s == MDQ_E_NOT_UNIT) why = MDQD_R_NOT_UNIT;
        else if (s != MDQ_OK) why = MDQD_R_RANGE;
    }
    mdq_target_pose_t_decode_cleanup(&m);
    if (why != MDQD_R_COUNT) {
        mdqd_reject(d->core, why);
        return;
    }
    im->camera = cam;
    im->image_utime = m.utime;
    im->t_robot = m.utime + d->core->clock_offset_us;
    im->has_pose = 1;
    im->ntags = 0;
    mdqd_cov_attach_pending(d, im); /* cov.c: its target_pose_cov_t, or wait for it */
    mdqd_queue_image(d->pair, im);
}

/* ------------------------------------------------------ subscribing ---- */

int mdqd_ingest_dispatch(mdqd_ingest *d, const char *channel, const void *data, int len)
{
    if (!strcmp(channel, d->core->cfg.ch_pose)) mdqd_on_pose(d, data, len);
    else if (!strcmp(channel, d->core->cfg.ch_detections)) mdqd_on_detections(d, data, len);
    else if (!strcmp(channel, d->core->cfg.ch_target)) mdqd_on_target(d, data, len);
    else if (d->ch_target_cov[0] && !strcmp(channel, d->ch_target_cov))
        mdqd_on_target_cov(d, data, len);
    else return 0;
    return 1;
}

int mdqd_rate_take(mdqd_ingest *d, int ch, int64_t now_ns)
{
    double rate = d->core->cfg.max_rate_hz;
    if (!(rate > 0) || ch < 0 || ch > 3) return 0;
    if (d->rate_last_ns[ch] == 0 || now_ns < d->rate_last_ns[ch]) { /* first, or clock reset */
        d->rate_tokens[ch] = rate;
    } else {
        d->rate_tokens[ch] += (double)(now_ns - d->rate_last_ns[ch]) * 1e-9 * rate;
        if (d->rate_tokens[ch] > rate) d->rate_tokens[ch] = rate; /* burst: 1 s worth */
    }
    d->rate_last_ns[ch] = now_ns;
    if (d->rate_tokens[ch] < 1.0) return -1;
    d->rate_tokens[ch] -= 1.0;
    return 0;
}

/* Live LCM input: rate-limited per channel (a flood is counted and dropped before any
   decoding), then dispatched. Logs replayed in-process (mdqd_replay_log) are not limited. */
static void h_any(const lcm_recv_buf_t *rb, const char *ch, void *u)
{
    mdqd_ingest *d = (mdqd_ingest *)u;
    int k = !strcmp(ch, d->core->cfg.ch_pose)       ? 0
          : !strcmp(ch, d->core->cfg.ch_detections) ? 1
          : !strcmp(ch, d->core->cfg.ch_target)     ? 2
                                                    : 3;
    if (mdqd_rate_take(d, k, mdqd_mono_ns()) != 0) {
        d->core->received++;
        mdqd_reject(d->core, MDQD_R_RATE);
        return;
    }
    mdqd_ingest_dispatch(d, ch, rb->data, (int)rb->data_size);
}

/* LCM channel names are regular expressions: subscribe to the literal name only. */
static int literal(const char *ch, char *out, size_t n)
{
    size_t j = 0;
    for (const char *p = ch; *p; p++) {
        if (j + 3 >= n) return -1;
        if (strchr(".[]{}()\\*+?^$|", *p)) out[j++] = '\\';
        out[j++] = *p;
    }
    out[j] = 0;
    return 0;
}

int mdqd_ingest_subscribe(mdqd_ingest *d, lcm_t *in)
{
    char re[3 * MDQD_NAME_LEN];
    const char *chs[4] = {d->core->cfg.ch_pose, d->core->cfg.ch_detections, d->core->cfg.ch_target,
                          d->ch_target_cov};
    for (int i = 0; i < 4; i++) {
        if (!chs[i][0]) continue;
        if (literal(chs[i], re, sizeof re) != 0 || !lcm_subscribe(in, re, h_any, d)) return -1;
    }
    return 0;
}

int mdqd_ingest_init(mdqd_ingest *d, char *err, size_t errlen)
{
    const mdqd_config *cfg = &d->core->cfg;
    /* pose covariances beside target poses (cov.c): "<target channel>_COV" */
    if (snprintf(d->ch_target_cov, sizeof d->ch_target_cov, "%s_COV", cfg->ch_target) >=
        (int)sizeof d->ch_target_cov) {
        snprintf(err, errlen,
                 "target pose channel %s: too long for its _COV channel (at most "
                 "%d characters)",
                 cfg->ch_target, MDQD_NAME_LEN - 5);
        return -1;
    }
    for (int i = 0; i < MDQD_COV_PENDING; i++) d->cov_pending[i].camera = -1;
    return 0;
}
