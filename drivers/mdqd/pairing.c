/* pairing.c - robot pose history, settle / interpolate pairing, clock offset (pairing.h). */
#include "pairing.h"

#include "clock.h"

#include <math.h>
#include <stdlib.h> /* llabs */
#include <string.h>

#define DEG (3.14159265358979323846 / 180.0)

/* ------------------------------------------------------------ helpers ---- */

static double qdot(const double a[4], const double b[4])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
}

/* -------------------------------------------------------- robot ring ---- */
/* The ring, settle and interpolation are lib/pair.c's (mdq_pair_*); mdqd keeps the storage
   in its state and hands the library a view of it. */

static mdq_pair_ring ring_of(const mdqd_robot_ring *r)
{
    mdq_pair_ring v;
    v.p = (mdq_pair_pose *)r->p;
    v.n = r->n;
    v.cap = MDQD_RING;
    return v;
}

static int reason_of(mdq_status s, mdq_pair_result res)
{
    if (s != MDQ_OK) return MDQD_R_NO_ROBOT;
    switch (res) {
    case MDQ_PAIR_OK: return 0;
    case MDQ_PAIR_GAP: return MDQD_R_GAP;
    case MDQ_PAIR_MOVING: return MDQD_R_MOVING;
    case MDQ_PAIR_DUPLICATE: return MDQD_R_DUPLICATE;
    default: return MDQD_R_NO_ROBOT;
    }
}

void mdqd_robot_insert(mdqd_pair *d, int group, const mdqd_robot_pose *p)
{
    mdqd_robot_ring *r = &d->robot[group];
    mdq_pair_ring v = ring_of(r);
    mdq_pair_result res;
    if (mdq_pair_ring_insert(&v, p->t, p->dq, &res) != MDQ_OK || res != MDQ_PAIR_OK) {
        r->n = v.n;
        mdqd_reject(d->core, MDQD_R_DUPLICATE);
        return;
    }
    r->n = v.n;
    if (p->t >= r->newest) {
        r->newest = p->t;
        memcpy(d->core->latest[group], p->dq, sizeof d->core->latest[group]);
        d->core->have_latest[group] = 1;
    }
    if (p->t > d->newest_any) d->newest_any = p->t;
    if (d->core->cfg.clock_auto) { /* history for the offset estimate, <= 100 Hz */
        mdqd_qhist *h = &d->hist_robot[group];
        int last = (h->head + h->n - 1) % MDQD_OFFSET_HIST;
        if (h->n == 0 || p->t - h->t[last] >= 9000) {
            int j = (h->head + h->n) % MDQD_OFFSET_HIST;
            if (h->n == MDQD_OFFSET_HIST) h->head = (h->head + 1) % MDQD_OFFSET_HIST;
            else h->n++;
            h->t[j] = p->t;
            memcpy(h->q[j], p->dq, 4 * sizeof(double));
        }
    }
}

int mdqd_robot_at(const mdqd_robot_ring *r, int64_t t, int64_t max_gap_us, double dq[8])
{
    mdq_pair_ring v = ring_of(r);
    mdq_pair_result res = MDQ_PAIR_NO_ROBOT;
    mdq_status s = mdq_pair_at(&v, t, max_gap_us, dq, &res);
    return reason_of(s, res);
}

int mdqd_robot_still(const mdqd_robot_ring *r, int64_t t, const mdqd_config *cfg, double dq[8])
{
    mdq_pair_ring v = ring_of(r);
    mdq_pair_result res = MDQ_PAIR_NO_ROBOT;
    mdq_status s = mdq_pair_still(&v, t, cfg->max_gap_us, cfg->settle_window_us, cfg->settle_mm,
                                  cfg->settle_deg, dq, &res);
    return reason_of(s, res);
}

/* ------------------------------------------------------ image queue ---- */

static void push_hist(mdqd_qhist *h, int64_t t, const double q[4])
{
    int j = (h->head + h->n) % MDQD_OFFSET_HIST;
    if (h->n == MDQD_OFFSET_HIST) h->head = (h->head + 1) % MDQD_OFFSET_HIST;
    else h->n++;
    h->t[j] = t;
    memcpy(h->q[j], q, 4 * sizeof(double));
}

/* config.h corner_model edge: board.h EDGE BIAS of every edge of tags[n] from its cell size,
   as tagdetect.h's board_pose gives mdq-detect's poses. Which corners were refined the
   message does not say: taken as refined when the tag's cells (mdq_board_cell_px) are at
   least MDQ_BOARD_MIN_REFINE_CELL_PX, the size from which mdq-detect refines (a refinement it
   refused, or another detector, is not seen). The cells are measured on the corners as
   received (mdq-detect measures AprilTag's before refining: they differ by the refinement's
   shift, a fraction of a pixel). -1 when the family is unknown here or an edge degenerate
   (the radial model then). */
static int edge_bias(const mdq_board *b, const mdq_board_tag_obs *tags, int n, double bias[][4])
{
    int wab = mdq_board_family_width_at_border(b->family, b->black_border);
    if (wab <= 0) return -1;
    for (int i = 0; i < n; i++) {
        double across[4];
        mdq_board_cell_across((const double(*)[2])tags[i].corners, wab, across);
        int refined = mdq_board_cell_px((const double(*)[2])tags[i].corners, wab) >=
                      MDQ_BOARD_MIN_REFINE_CELL_PX;
        for (int e = 0; e < 4; e++) {
            if (!(across[e] > 0)) return -1;
            bias[i][e] = mdq_board_edge_bias_px(across[e], refined);
        }
    }
    return 0;
}

/* Board pose of an image through the camera's board and intrinsics; refine = 0 gives the
   closed-form IPPE pose only. cov (nullable): the pose's covariance (board.h POSE
   COVARIANCE), *has_cov 1 when there is one. 0 ok, -1 failed. */
static int board_pose(const mdqd_pair *d, const mdqd_image *im, int refine, double target[8],
                      mdqd_cov *cov, int *has_cov)
{
    const mdqd_camera *c = &d->core->cameras[im->camera];
    mdq_board_pose_options opt;
    mdq_board_pose_options_default(&opt);
    opt.max_ambiguity = d->core->cfg.max_ambiguity;
    opt.max_rms_px = d->core->cfg.max_rms_px;
    opt.skip_refine = !refine;
    opt.cov_radial_bias_px = d->core->cfg.corner_bias_px; /* the corners' origin (config.h) */
    double bias[MDQD_MAX_QUEUED_TAGS][4];
    if (!c->has_board) return -1;
    if (refine && !d->core->cfg.corner_model_radial &&
        edge_bias(&c->board, im->tags, im->ntags, bias) == 0)
        opt.cov_edge_bias_px = (const double(*)[4])bias;
    mdq_board_pose p;
    if (mdq_board_estimate_pose(&c->board, &c->K, im->tags, im->ntags, &opt, &p, NULL, 0) !=
        MDQ_BOARD_OK)
        return -1;
    double t_mm[3] = {p.t[0] * 1000.0, p.t[1] * 1000.0, p.t[2] * 1000.0};
    if (mdq_dq_from_qt(p.q, t_mm, target) != MDQ_OK) return -1;
    if (cov && has_cov) {
        *has_cov = p.has_cov;
        if (p.has_cov) {
            mdq_board_cov_upper((const double(*)[6])p.cov, cov->cov);
            cov->sigma_px = p.sigma_px;
            cov->images = 1;
        }
    }
    return 0;
}

/* Refined board pose of a queued image (lazily: only when a decision needs it). */
static int ensure_pose(mdqd_pair *d, mdqd_image *im)
{
    if (im->has_pose) return 0;
    if (im->pose_failed) return -1;
    if (board_pose(d, im, 1, im->target, &im->cov, &im->has_cov) != 0) {
        im->pose_failed = 1;
        return -1;
    }
    im->has_pose = 1;
    return 0;
}

static void maybe_estimate_offset(mdqd_pair *d);

/* 1 if camera c already had an image at utime (recently), else remembers it. */
static int seen_before(mdqd_camera *c, int64_t utime)
{
    int n = c->nseen < MDQD_SEEN_IMAGES ? c->nseen : MDQD_SEEN_IMAGES;
    for (int i = 0; i < n; i++)
        if (c->seen_utime[i] == utime) return 1;
    c->seen_utime[c->nseen++ % MDQD_SEEN_IMAGES] = utime;
    if (c->nseen >= 2 * MDQD_SEEN_IMAGES) c->nseen -= MDQD_SEEN_IMAGES; /* no overflow */
    return 0;
}

void mdqd_queue_image(mdqd_pair *d, mdqd_image *img)
{
    if (seen_before(&d->core->cameras[img->camera], img->image_utime)) {
        mdqd_reject(d->core, MDQD_R_DUPLICATE);
        return;
    }
    if (d->core->cfg.clock_auto && d->clock_stable < 5) {
        /* every image's orientation feeds the estimate (camera clock) until it is locked:
           five consecutive estimates within 1 ms (then no PnP for images nobody needs) */
        /* angular speed needs only the rotation: the closed-form pose, not the refined one */
        /* a target_pose_t image carries its pose: its rotation is the camera's stream */
        double rough[8];
        if (img->has_pose) memcpy(rough, img->target, sizeof rough);
        if (img->has_pose || board_pose(d, img, 0, rough, NULL, NULL) == 0) {
            push_hist(&d->hist_cam[img->camera], img->image_utime, rough);
            if (++d->images_since_estimate >= 30) maybe_estimate_offset(d);
        }
    }
    if (img->t_robot < d->newest_any - d->core->cfg.reorder_window_us) {
        mdqd_reject(d->core, MDQD_R_TOO_LATE);
        return;
    }
    if (d->nqueue == MDQD_QUEUE) {
        /* the oldest waits no longer: process it now to make room */
        mdqd_process_ready(d);
        if (d->nqueue == MDQD_QUEUE) {
            mdqd_reject(d->core, MDQD_R_QUEUE_FULL);
            return;
        }
    }
    int i = d->nqueue;
    while (i > 0 && d->queue[i - 1].t_robot > img->t_robot) i--;
    memmove(d->queue + i + 1, d->queue + i, (size_t)(d->nqueue - i) * sizeof d->queue[0]);
    d->queue[i] = *img;
    d->nqueue++;
    if (img->t_robot > d->newest_any) d->newest_any = img->t_robot;
    mdqd_process_ready(d);
}

static void commit_station(mdqd_pair *d, int k)
{
    mdqd_station *c = &d->station[k];
    if (c->station != 1 || c->nimg < 1) return;
    double q[4], t[3], target[8];
    for (int i = 0; i < 3; i++) t[i] = c->sum_t[i] / c->nimg;
    /* the covariance of the averaged pose: the MEAN of the images' (calib.h MDQD_COV_*),
       only when every image had one */
    mdqd_cov cov;
    int has_cov = c->station_ncov == c->nimg;
    if (has_cov) {
        for (int i = 0; i < 21; i++) cov.cov[i] = c->sum_cov[i] / c->nimg;
        cov.sigma_px = c->sum_sigma_px / c->nimg;
        cov.images = c->nimg;
    }
    if (mdq_q_normalize(c->sum_q, q) == MDQ_OK && mdq_dq_from_qt(q, t, target) == MDQ_OK) {
        mdqd_reproj_pending_station(d->cal, k, c->station_t); /* its mean corners */
        mdqd_accept(d->cal, k, c->station_t, c->station_img_utime, c->station_robot, target,
                    c->nimg, has_cov ? &cov : NULL, 0);
    } else {
        mdqd_reject(d->core, MDQD_R_BOARD_POSE);
    }
    c->station = 2;
}

static void station_add(mdqd_station *c, const mdqd_image *im)
{
    double q[4] = {im->target[0], im->target[1], im->target[2], im->target[3]}, t[3];
    if (mdq_dq_translation(im->target, t) != MDQ_OK) t[0] = t[1] = t[2] = NAN;
    if (c->nimg == 0) {
        memcpy(c->first_q, q, sizeof q);
        memset(c->sum_q, 0, sizeof c->sum_q);
        memset(c->sum_t, 0, sizeof c->sum_t);
        memset(c->sum_cov, 0, sizeof c->sum_cov);
        c->sum_sigma_px = 0.0;
        c->station_ncov = 0;
    }
    if (im->has_cov) {
        for (int i = 0; i < 21; i++) c->sum_cov[i] += im->cov.cov[i];
        c->sum_sigma_px += im->cov.sigma_px;
        c->station_ncov++;
    }
    double s = qdot(q, c->first_q) < 0 ? -1.0 : 1.0;
    for (int i = 0; i < 4; i++) c->sum_q[i] += s * q[i];
    for (int i = 0; i < 3; i++) c->sum_t[i] += t[i];
    c->nimg++;
}

static void settle_one(mdqd_pair *d, int k, mdqd_image *im)
{
    const mdqd_calib *c = &d->cal->calib[k];
    mdqd_station *s = &d->station[k];
    double robot[8];
    int rc = mdqd_robot_still(&d->robot[c->group], im->t_robot, &d->core->cfg, robot);
    if (rc == MDQD_R_MOVING) {
        commit_station(d, k);
        s->station = 0;
        mdqd_reject(d->core, MDQD_R_MOVING);
        return;
    }
    if (rc) {
        mdqd_reject(d->core, (mdqd_reason)rc);
        return;
    }
    int same = 0;
    if (s->station != 0) {
        double dt = HUGE_VAL, da = HUGE_VAL;
        mdq_pair_pose_distance(robot, s->station_robot, &dt, &da);
        same = dt <= 2 * d->core->cfg.settle_mm && da <= 2 * d->core->cfg.settle_deg * DEG;
    }
    if (same && s->station == 2) {
        mdqd_reject(d->core, MDQD_R_STATION_DONE);
        return;
    }
    if (ensure_pose(d, im) != 0) {
        mdqd_reject(d->core, MDQD_R_BOARD_POSE);
        return;
    }
    if (!same) {
        commit_station(d, k);
        s->station = 1;
        s->nimg = 0;
        memcpy(s->station_robot, robot, sizeof robot);
        s->station_t = im->t_robot;
        s->station_img_utime = im->image_utime;
    }
    mdqd_reproj_station_add(d->cal, k, im->tags, im->ntags, s->nimg == 0); /* reproj_live.h */
    station_add(s, im);
    if (s->nimg >= d->core->cfg.settle_images) commit_station(d, k);
}

/* ---------------------------------------- images held for the clock offset ---- */
/* Interpolate pairing with --clock-offset auto: moving samples need the right offset, and
   it takes a few hundred images to lock (five consecutive estimates within 1 ms). Images
   until then are held (their pose computed, MDQD_HOLD of them, fixed memory) instead of
   dropped, and paired in order with the locked offset, MDQD_HOLD_RELEASE per message
   (bounded work per message); while any is held, later images queue behind them. A full
   hold pairs its oldest with the current offset if there is one, else drops it as
   no_clock; at flush the rest are paired (or dropped as no_clock without an offset). */
static int clock_locked(const mdqd_pair *d)
{
    return d->core->clock_valid && (!d->core->cfg.clock_auto || d->clock_stable >= 5);
}

/* Pair the oldest held image; 0 when it must wait for robot poses (unless forced). */
static int release_one(mdqd_pair *d, int force)
{
    const mdqd_held *h = &d->hold[d->hold_head];
    mdqd_calib *c = &d->cal->calib[h->calib];
    int64_t t = h->image_utime + d->core->clock_offset_us;
    if (!force && d->robot[c->group].newest < t) return 0;
    d->hold_head = (d->hold_head + 1) % MDQD_HOLD;
    d->nhold--;
    double robot[8];
    int rc = mdqd_robot_at(&d->robot[c->group], t, d->core->cfg.max_gap_us, robot);
    if (rc) mdqd_reject(d->core, (mdqd_reason)rc);
    else
        mdqd_accept(d->cal, h->calib, t, h->image_utime, robot, h->target, 1,
                    h->has_cov ? &h->cov : NULL, 0);
    return 1;
}

static void release_held(mdqd_pair *d, int max, int force)
{
    if (!d->core->clock_valid) return;
    if (!force && !clock_locked(d)) return;
    for (int i = 0; i < max && d->nhold > 0; i++)
        if (!release_one(d, force)) break;
}

static void interpolate_one(mdqd_pair *d, int k, mdqd_image *im)
{
    mdqd_calib *c = &d->cal->calib[k];
    double robot[8];
    if (d->core->cfg.clock_auto && (d->nhold > 0 || !clock_locked(d))) {
        if (ensure_pose(d, im) != 0) {
            mdqd_reject(d->core, MDQD_R_BOARD_POSE);
            return;
        }
        if (d->nhold == MDQD_HOLD) { /* full: the oldest goes now */
            if (d->core->clock_valid) {
                release_one(d, 1);
            } else {
                d->hold_head = (d->hold_head + 1) % MDQD_HOLD;
                d->nhold--;
                mdqd_reject(d->core, MDQD_R_NO_CLOCK);
            }
        }
        mdqd_held *h = &d->hold[(d->hold_head + d->nhold) % MDQD_HOLD];
        h->calib = k;
        h->image_utime = im->image_utime;
        memcpy(h->target, im->target, sizeof h->target);
        h->has_cov = im->has_cov;
        h->cov = im->cov;
        d->nhold++;
        d->held_total++;
        release_held(d, MDQD_HOLD_RELEASE, 0);
        return;
    }
    if (!d->core->clock_valid) { /* moving samples need the right offset: wait for it */
        mdqd_reject(d->core, MDQD_R_NO_CLOCK);
        return;
    }
    int rc = mdqd_robot_at(&d->robot[c->group], im->t_robot, d->core->cfg.max_gap_us, robot);
    if (rc) {
        mdqd_reject(d->core, (mdqd_reason)rc);
        return;
    }
    if (ensure_pose(d, im) != 0) {
        mdqd_reject(d->core, MDQD_R_BOARD_POSE);
        return;
    }
    mdqd_reproj_pending_image(d->cal, k, im->tags, im->ntags, im->t_robot); /* reproj_live.h */
    mdqd_accept(d->cal, k, im->t_robot, im->image_utime, robot, im->target, 1,
                im->has_cov ? &im->cov : NULL, 0);
}

static void process_image(mdqd_pair *d, mdqd_image *im)
{
    for (int k = 0; k < d->cal->ncalib; k++) {
        if (d->cal->calib[k].camera != im->camera) continue;
        if (d->core->cfg.pairing == MDQD_PAIR_SETTLE) settle_one(d, k, im);
        else interpolate_one(d, k, im);
    }
}

static int image_ready(const mdqd_pair *d, const mdqd_image *im)
{
    if (d->newest_any - im->t_robot > d->core->cfg.reorder_window_us) return 1;
    /* a target pose whose covariance may still come (cov.c) */
    if (im->wait_cov && d->newest_any - im->t_robot <= MDQD_COV_WAIT_US) return 0;
    for (int k = 0; k < d->cal->ncalib; k++) {
        const mdqd_calib *c = &d->cal->calib[k];
        if (c->camera == im->camera && d->robot[c->group].newest < im->t_robot) return 0;
    }
    return 1;
}

void mdqd_process_ready(mdqd_pair *d)
{
    release_held(d, MDQD_HOLD_RELEASE, 0);
    int full = d->nqueue == MDQD_QUEUE;
    while (d->nqueue > 0 && (full || image_ready(d, &d->queue[0]))) {
        mdqd_image *im = &d->queue[0];
        process_image(d, im);
        d->nqueue--;
        memmove(d->queue, d->queue + 1, (size_t)d->nqueue * sizeof d->queue[0]);
        full = 0;
    }
}

void mdqd_pair_flush(mdqd_pair *d)
{
    while (d->nqueue > 0) {
        process_image(d, &d->queue[0]);
        d->nqueue--;
        memmove(d->queue, d->queue + 1, (size_t)d->nqueue * sizeof d->queue[0]);
    }
    release_held(d, MDQD_HOLD, 1); /* with the offset there is, or none */
    while (d->nhold > 0) {         /* never an offset: no_clock */
        d->hold_head = (d->hold_head + 1) % MDQD_HOLD;
        d->nhold--;
        mdqd_reject(d->core, MDQD_R_NO_CLOCK);
    }
    for (int k = 0; k < d->cal->ncalib; k++) {
        commit_station(d, k);
        d->station[k].station = 0;
        mdqd_cal_final(d->cal, k); /* judge, and the reprojection fit: always at flush */
    }
}

/* ------------------------------------------------------ clock offset ---- */

static void maybe_estimate_offset(mdqd_pair *d)
{
    d->images_since_estimate = 0;
    for (int k = 0; k < d->cal->ncalib; k++) {
        const mdqd_qhist *hc = &d->hist_cam[d->cal->calib[k].camera];
        const mdqd_qhist *hr = &d->hist_robot[d->cal->calib[k].group];
        if (hc->n < 150 || hr->n < 300) continue;
        /* unroll the rings into linear arrays (fixed scratch, d->clk) */
        int64_t *tr = d->clk.t_robot, *tc = d->clk.t_cam;
        double(*qr)[4] = d->clk.q_robot, (*qc)[4] = d->clk.q_cam;
        int ok = 1;
        int nr = 0, nc = 0;
        for (int i = 0; i < hr->n; i++) {
            int j = (hr->head + i) % MDQD_OFFSET_HIST;
            if (nr > 0 && hr->t[j] <= tr[nr - 1]) continue;
            tr[nr] = hr->t[j];
            memcpy(qr[nr++], hr->q[j], sizeof qr[0]);
        }
        for (int i = 0; i < hc->n; i++) {
            int j = (hc->head + i) % MDQD_OFFSET_HIST;
            if (nc > 0 && hc->t[j] <= tc[nc - 1]) continue;
            tc[nc] = hc->t[j];
            memcpy(qc[nc++], hc->q[j], sizeof qc[0]);
        }
        int64_t off;
        double corr;
        if (ok &&
            mdq_clock_estimate_buf(tr, (const double(*)[4])qr, nr, tc, (const double(*)[4])qc, nc,
                                   d->core->cfg.max_clock_offset_us, MDQ_CLOCK_STEP_US, d->clk.corr,
                                   MDQD_CLOCK_SCRATCH, &off, &corr, NULL) == MDQ_CLOCK_OK) {
            int64_t delta = off - d->core->clock_offset_us;
            d->clock_stable = (d->core->clock_valid && llabs(delta) <= 1000) ? d->clock_stable + 1
                                                                             : 0;
            d->core->clock_offset_us = off;
            d->core->clock_corr = corr;
            d->core->clock_valid = 1;
            for (int i = 0; i < d->nqueue; i++) d->queue[i].t_robot += delta;
        }
        return; /* one camera-to-robot offset: from the first calibration with data */
    }
}

int mdqd_estimate_clock_offset(const int64_t *t_robot, const double (*q_robot)[4], int nr,
                               const int64_t *t_cam, const double (*q_cam)[4], int nc,
                               int64_t max_offset_us, int64_t step_us, double *scratch,
                               long scratch_len, int64_t *offset_us, double *corr)
{
    mdq_clock_status s = mdq_clock_estimate_buf(t_robot, q_robot, nr, t_cam, q_cam, nc,
                                                max_offset_us, step_us, scratch, scratch_len,
                                                offset_us, corr, NULL);
    return s == MDQ_CLOCK_OK || s == MDQ_CLOCK_WEAK ? 0 : -1;
}
