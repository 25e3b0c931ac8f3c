/* pairing.c - robot pose history, settle / interpolate pairing, clock offset (mdqd.h). */
#include "mdqd.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define DEG (3.14159265358979323846 / 180.0)

/* ------------------------------------------------------------ helpers ---- */

static double qdot(const double a[4], const double b[4])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
}

static double rot_angle_between(const double a[4], const double b[4])
{
    double c = fabs(qdot(a, b));
    if (c > 1.0) c = 1.0;
    return 2.0 * acos(c);
}

static void translation_of(const double x[8], double t[3])
{
    if (mdq_dq_translation(x, t) != MDQ_OK) t[0] = t[1] = t[2] = NAN;
}

static double dist3(const double a[3], const double b[3])
{
    double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
    return sqrt(dx * dx + dy * dy + dz * dz);
}

void mdqd_dq_interp(const double a[8], const double b[8], double u, double dest[8])
{
    double qa[4] = {a[0], a[1], a[2], a[3]}, qb[4] = {b[0], b[1], b[2], b[3]};
    double ta[3], tb[3], t[3], q[4];
    translation_of(a, ta);
    translation_of(b, tb);
    double c = qdot(qa, qb);
    if (c < 0) {
        for (int i = 0; i < 4; i++) qb[i] = -qb[i];
        c = -c;
    }
    double wa, wb;
    if (c > 0.9995) {
        wa = 1.0 - u;
        wb = u;
    } else {
        double th = acos(c), s = sin(th);
        wa = sin((1.0 - u) * th) / s;
        wb = sin(u * th) / s;
    }
    for (int i = 0; i < 4; i++) q[i] = wa * qa[i] + wb * qb[i];
    for (int i = 0; i < 3; i++) t[i] = (1.0 - u) * ta[i] + u * tb[i];
    if (mdq_q_normalize(q, q) != MDQ_OK || mdq_dq_from_qt(q, t, dest) != MDQ_OK)
        memcpy(dest, a, 8 * sizeof(double));
}

/* -------------------------------------------------------- robot ring ---- */

/* first index with p[i].t >= t */
static int lower_bound(const mdqd_robot_ring *r, int64_t t)
{
    int lo = 0, hi = r->n;
    while (lo < hi) {
        int mid = lo + (hi - lo) / 2;
        if (r->p[mid].t < t) lo = mid + 1;
        else hi = mid;
    }
    return lo;
}

void mdqd_robot_insert(mdqd *d, int group, const mdqd_robot_pose *p)
{
    mdqd_robot_ring *r = &d->robot[group];
    if (r->n == MDQD_RING) { /* drop the oldest half: amortised O(1) */
        memmove(r->p, r->p + MDQD_RING / 2, (MDQD_RING / 2) * sizeof r->p[0]);
        r->n = MDQD_RING / 2;
    }
    int i = r->n;
    while (i > 0 && r->p[i - 1].t > p->t) i--;
    if (i > 0 && r->p[i - 1].t == p->t) {
        mdqd_reject(d, MDQD_R_DUPLICATE);
        return;
    }
    memmove(r->p + i + 1, r->p + i, (size_t)(r->n - i) * sizeof r->p[0]);
    r->p[i] = *p;
    r->n++;
    if (p->t >= r->newest) {
        r->newest = p->t;
        memcpy(r->latest, p->dq, sizeof r->latest);
        r->have_latest = 1;
    }
    if (p->t > d->newest_any) d->newest_any = p->t;
    if (d->cfg.clock_auto) { /* history for the offset estimate, <= 100 Hz */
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
    int i = lower_bound(r, t);
    if (i < r->n && r->p[i].t == t) {
        memcpy(dq, r->p[i].dq, 8 * sizeof(double));
        return 0;
    }
    if (i == 0 || i == r->n) return MDQD_R_NO_ROBOT;
    const mdqd_robot_pose *a = &r->p[i - 1], *b = &r->p[i];
    if (b->t - a->t > max_gap_us) return MDQD_R_GAP;
    mdqd_dq_interp(a->dq, b->dq, (double)(t - a->t) / (double)(b->t - a->t), dq);
    return 0;
}

int mdqd_robot_still(const mdqd_robot_ring *r, int64_t t, const mdqd_config *cfg, double dq[8])
{
    int rc = mdqd_robot_at(r, t, cfg->max_gap_us, dq);
    if (rc) return rc;
    int64_t t0 = t - cfg->settle_window_us;
    int j = lower_bound(r, t0);
    if (j < r->n && r->p[j].t > t0) j--; /* the pose at or before the window start */
    if (j < 0) return MDQD_R_NO_ROBOT;
    int end = lower_bound(r, t); /* the pose at or after t */
    if (end >= r->n) return MDQD_R_NO_ROBOT;
    double t_ref[3];
    translation_of(dq, t_ref);
    double lim_mm = cfg->settle_mm, lim_rad = cfg->settle_deg * DEG;
    for (int i = j; i <= end; i++) {
        const mdqd_robot_pose *p = &r->p[i];
        if (i > j && p->t - r->p[i - 1].t > cfg->max_gap_us) return MDQD_R_GAP;
        double tp[3];
        translation_of(p->dq, tp);
        if (dist3(tp, t_ref) > lim_mm || rot_angle_between(p->dq, dq) > lim_rad)
            return MDQD_R_MOVING;
    }
    return 0;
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

/* Board pose of an image through the camera's board and intrinsics; refine = 0 gives the
   closed-form IPPE pose only. 0 ok, -1 failed. */
static int board_pose(const mdqd *d, const mdqd_image *im, int refine, double target[8])
{
    const mdqd_camera *c = &d->cameras[im->camera];
    mdq_board_pose_options opt;
    mdq_board_pose_options_default(&opt);
    opt.max_ambiguity = d->cfg.max_ambiguity;
    opt.max_rms_px = d->cfg.max_rms_px;
    opt.skip_refine = !refine;
    mdq_board_pose p;
    if (!c->has_board ||
        mdq_board_estimate_pose(&c->board, &c->K, im->tags, im->ntags, &opt, &p, NULL, 0) !=
            MDQ_BOARD_OK)
        return -1;
    double t_mm[3] = {p.t[0] * 1000.0, p.t[1] * 1000.0, p.t[2] * 1000.0};
    return mdq_dq_from_qt(p.q, t_mm, target) == MDQ_OK ? 0 : -1;
}

/* Refined board pose of a queued image (lazily: only when a decision needs it). */
static int ensure_pose(mdqd *d, mdqd_image *im)
{
    if (im->has_pose) return 0;
    if (im->pose_failed) return -1;
    if (board_pose(d, im, 1, im->target) != 0) {
        im->pose_failed = 1;
        return -1;
    }
    im->has_pose = 1;
    return 0;
}

static void maybe_estimate_offset(mdqd *d);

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

void mdqd_queue_image(mdqd *d, mdqd_image *img)
{
    if (seen_before(&d->cameras[img->camera], img->image_utime)) {
        mdqd_reject(d, MDQD_R_DUPLICATE);
        return;
    }
    if (d->cfg.clock_auto && d->clock_stable < 5) {
        /* every image's orientation feeds the estimate (camera clock) until it is locked:
           five consecutive estimates within 1 ms (then no PnP for images nobody needs) */
        /* angular speed needs only the rotation: the closed-form pose, not the refined one */
        double rough[8];
        if (board_pose(d, img, 0, rough) == 0) {
            push_hist(&d->hist_cam[img->camera], img->image_utime, rough);
            if (++d->images_since_estimate >= 30) maybe_estimate_offset(d);
        }
    }
    if (img->t_robot < d->newest_any - d->cfg.reorder_window_us) {
        mdqd_reject(d, MDQD_R_TOO_LATE);
        return;
    }
    if (d->nqueue == MDQD_QUEUE) {
        /* the oldest waits no longer: process it now to make room */
        mdqd_process_ready(d);
        if (d->nqueue == MDQD_QUEUE) {
            mdqd_reject(d, MDQD_R_QUEUE_FULL);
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

static void commit_station(mdqd *d, int k)
{
    mdqd_calib *c = &d->calib[k];
    if (c->station != 1 || c->nimg < 1) return;
    double q[4], t[3], target[8];
    for (int i = 0; i < 3; i++) t[i] = c->sum_t[i] / c->nimg;
    if (mdq_q_normalize(c->sum_q, q) == MDQ_OK && mdq_dq_from_qt(q, t, target) == MDQ_OK)
        mdqd_accept(d, k, c->station_t, c->station_img_utime, c->station_robot, target,
                    c->nimg, 0);
    else
        mdqd_reject(d, MDQD_R_BOARD_POSE);
    c->station = 2;
}

static void station_add(mdqd_calib *c, const mdqd_image *im)
{
    double q[4] = {im->target[0], im->target[1], im->target[2], im->target[3]}, t[3];
    translation_of(im->target, t);
    if (c->nimg == 0) {
        memcpy(c->first_q, q, sizeof q);
        memset(c->sum_q, 0, sizeof c->sum_q);
        memset(c->sum_t, 0, sizeof c->sum_t);
    }
    double s = qdot(q, c->first_q) < 0 ? -1.0 : 1.0;
    for (int i = 0; i < 4; i++) c->sum_q[i] += s * q[i];
    for (int i = 0; i < 3; i++) c->sum_t[i] += t[i];
    c->nimg++;
}

static void settle_one(mdqd *d, int k, mdqd_image *im)
{
    mdqd_calib *c = &d->calib[k];
    double robot[8];
    int rc = mdqd_robot_still(&d->robot[c->group], im->t_robot, &d->cfg, robot);
    if (rc == MDQD_R_MOVING) {
        commit_station(d, k);
        c->station = 0;
        mdqd_reject(d, MDQD_R_MOVING);
        return;
    }
    if (rc) {
        mdqd_reject(d, (mdqd_reason)rc);
        return;
    }
    int same = 0;
    if (c->station != 0) {
        double a[3], b[3];
        translation_of(robot, a);
        translation_of(c->station_robot, b);
        same = dist3(a, b) <= 2 * d->cfg.settle_mm &&
               rot_angle_between(robot, c->station_robot) <= 2 * d->cfg.settle_deg * DEG;
    }
    if (same && c->station == 2) {
        mdqd_reject(d, MDQD_R_STATION_DONE);
        return;
    }
    if (ensure_pose(d, im) != 0) {
        mdqd_reject(d, MDQD_R_BOARD_POSE);
        return;
    }
    if (!same) {
        commit_station(d, k);
        c->station = 1;
        c->nimg = 0;
        memcpy(c->station_robot, robot, sizeof robot);
        c->station_t = im->t_robot;
        c->station_img_utime = im->image_utime;
    }
    station_add(c, im);
    if (c->nimg >= d->cfg.settle_images) commit_station(d, k);
}

static void interpolate_one(mdqd *d, int k, mdqd_image *im)
{
    mdqd_calib *c = &d->calib[k];
    double robot[8];
    if (!d->clock_valid) { /* moving samples need the right offset: wait for it */
        mdqd_reject(d, MDQD_R_NO_CLOCK);
        return;
    }
    int rc = mdqd_robot_at(&d->robot[c->group], im->t_robot, d->cfg.max_gap_us, robot);
    if (rc) {
        mdqd_reject(d, (mdqd_reason)rc);
        return;
    }
    if (ensure_pose(d, im) != 0) {
        mdqd_reject(d, MDQD_R_BOARD_POSE);
        return;
    }
    mdqd_accept(d, k, im->t_robot, im->image_utime, robot, im->target, 1, 0);
}

static void process_image(mdqd *d, mdqd_image *im)
{
    for (int k = 0; k < d->ncalib; k++) {
        if (d->calib[k].camera != im->camera) continue;
        if (d->cfg.pairing == MDQD_PAIR_SETTLE) settle_one(d, k, im);
        else interpolate_one(d, k, im);
    }
}

static int image_ready(const mdqd *d, const mdqd_image *im)
{
    if (d->newest_any - im->t_robot > d->cfg.reorder_window_us) return 1;
    for (int k = 0; k < d->ncalib; k++) {
        const mdqd_calib *c = &d->calib[k];
        if (c->camera == im->camera && d->robot[c->group].newest < im->t_robot) return 0;
    }
    return 1;
}

void mdqd_process_ready(mdqd *d)
{
    int full = d->nqueue == MDQD_QUEUE;
    while (d->nqueue > 0 && (full || image_ready(d, &d->queue[0]))) {
        mdqd_image *im = &d->queue[0];
        process_image(d, im);
        d->nqueue--;
        memmove(d->queue, d->queue + 1, (size_t)d->nqueue * sizeof d->queue[0]);
        full = 0;
    }
}

void mdqd_flush(mdqd *d)
{
    while (d->nqueue > 0) {
        process_image(d, &d->queue[0]);
        d->nqueue--;
        memmove(d->queue, d->queue + 1, (size_t)d->nqueue * sizeof d->queue[0]);
    }
    for (int k = 0; k < d->ncalib; k++) {
        commit_station(d, k);
        d->calib[k].station = 0;
        mdqd_refine(d, k);
    }
}

/* ------------------------------------------------------ clock offset ---- */

static void maybe_estimate_offset(mdqd *d)
{
    d->images_since_estimate = 0;
    for (int k = 0; k < d->ncalib; k++) {
        const mdqd_qhist *hc = &d->hist_cam[d->calib[k].camera];
        const mdqd_qhist *hr = &d->hist_robot[d->calib[k].group];
        if (hc->n < 150 || hr->n < 300) continue;
        /* unroll the rings into linear arrays */
        int64_t *tr = malloc((size_t)hr->n * sizeof *tr), *tc = malloc((size_t)hc->n * sizeof *tc);
        double(*qr)[4] = malloc((size_t)hr->n * sizeof *qr), (*qc)[4] = malloc((size_t)hc->n * sizeof *qc);
        int ok = tr && tc && qr && qc;
        int nr = 0, nc = 0;
        for (int i = 0; ok && i < hr->n; i++) {
            int j = (hr->head + i) % MDQD_OFFSET_HIST;
            if (nr > 0 && hr->t[j] <= tr[nr - 1]) continue;
            tr[nr] = hr->t[j];
            memcpy(qr[nr++], hr->q[j], sizeof qr[0]);
        }
        for (int i = 0; ok && i < hc->n; i++) {
            int j = (hc->head + i) % MDQD_OFFSET_HIST;
            if (nc > 0 && hc->t[j] <= tc[nc - 1]) continue;
            tc[nc] = hc->t[j];
            memcpy(qc[nc++], hc->q[j], sizeof qc[0]);
        }
        int64_t off;
        double corr;
        if (ok && mdqd_estimate_clock_offset(tr, (const double(*)[4])qr, nr, tc,
                                             (const double(*)[4])qc, nc,
                                             d->cfg.max_clock_offset_us, 5000, &off,
                                             &corr) == 0 &&
            corr > 0.5) {
            int64_t delta = off - d->clock_offset_us;
            d->clock_stable = (d->clock_valid && llabs(delta) <= 1000) ? d->clock_stable + 1 : 0;
            d->clock_offset_us = off;
            d->clock_corr = corr;
            d->clock_valid = 1;
            for (int i = 0; i < d->nqueue; i++) d->queue[i].t_robot += delta;
        }
        free(tr);
        free(tc);
        free(qr);
        free(qc);
        return; /* one camera-to-robot offset: from the first calibration with data */
    }
}

/* Angular speed (rad/s) of an orientation stream on a grid (NAN = unknown): the rotation
   between each pose and the first one >= SPEED_BASELINE_US later (a long baseline averages
   out per-frame orientation noise), at the midpoint time, linear between midpoints, then a
   moving average; speeds above SPEED_MAX (tracking glitches) are dropped. */
#define SPEED_BASELINE_US 100000
#define SPEED_MAX 20.0
#define SPEED_SMOOTH 5
static void speed_grid(const int64_t *t, const double (*q)[4], int n, int64_t t0, int64_t h,
                       int ng, double *g)
{
    for (int k = 0; k < ng; k++) g[k] = NAN;
    double prev_w = NAN;
    int64_t prev_t = 0;
    int j = 0;
    for (int i = 0; i < n; i++) {
        if (j <= i) j = i + 1;
        while (j < n && t[j] - t[i] < SPEED_BASELINE_US) j++;
        if (j >= n) break;
        int64_t dt = t[j] - t[i];
        if (dt > 3 * SPEED_BASELINE_US) { /* a gap in the stream */
            prev_w = NAN;
            continue;
        }
        double w = rot_angle_between(q[i], q[j]) / (dt * 1e-6);
        int64_t tm = t[i] + dt / 2;
        if (!(w <= SPEED_MAX)) {
            prev_w = NAN;
            continue;
        }
        if (isfinite(prev_w) && tm > prev_t) {
            int64_t ka = (prev_t - t0 + h - 1) / h, kb = (tm - t0) / h;
            if (ka < 0) ka = 0;
            if (kb >= ng) kb = ng - 1;
            for (int64_t k = ka; k <= kb; k++) {
                double u = (double)(t0 + k * h - prev_t) / (double)(tm - prev_t);
                g[k] = (1 - u) * prev_w + u * w;
            }
        }
        prev_w = w;
        prev_t = tm;
    }
    double *tmp = malloc((size_t)ng * sizeof *tmp);
    if (!tmp) return;
    for (int k = 0; k < ng; k++) {
        double s = 0;
        int c = 0;
        for (int m = k - SPEED_SMOOTH; m <= k + SPEED_SMOOTH; m++)
            if (m >= 0 && m < ng && isfinite(g[m])) {
                s += g[m];
                c++;
            }
        tmp[k] = (isfinite(g[k]) && c) ? s / c : NAN;
    }
    memcpy(g, tmp, (size_t)ng * sizeof *g);
    free(tmp);
}

static double ncc_at(const double *r, const double *c, int ng, int m, int *count)
{
    /* Pearson correlation of r[k] and c[k - m] over the overlap */
    double sr = 0, sc = 0, srr = 0, scc = 0, src = 0;
    int n = 0;
    for (int k = 0; k < ng; k++) {
        int j = k - m;
        if (j < 0 || j >= ng || !isfinite(r[k]) || !isfinite(c[j])) continue;
        sr += r[k];
        sc += c[j];
        srr += r[k] * r[k];
        scc += c[j] * c[j];
        src += r[k] * c[j];
        n++;
    }
    *count = n;
    if (n < 50) return -2;
    double vr = srr - sr * sr / n, vc = scc - sc * sc / n;
    if (!(vr > 0) || !(vc > 0)) return -2;
    return (src - sr * sc / n) / sqrt(vr * vc);
}

int mdqd_estimate_clock_offset(const int64_t *t_robot, const double (*q_robot)[4], int nr,
                               const int64_t *t_cam, const double (*q_cam)[4], int nc,
                               int64_t max_offset_us, int64_t step_us, int64_t *offset_us,
                               double *corr)
{
    if (!t_robot || !q_robot || !t_cam || !q_cam || !offset_us || nr < 10 || nc < 10 ||
        step_us <= 0 || max_offset_us < 0)
        return -1;
    int64_t t0 = t_robot[0] < t_cam[0] ? t_robot[0] : t_cam[0];
    int64_t t1 = t_robot[nr - 1] > t_cam[nc - 1] ? t_robot[nr - 1] : t_cam[nc - 1];
    int64_t span = t1 - t0;
    if (span <= 0 || span / step_us > 2000000) return -1;
    int ng = (int)(span / step_us) + 1;
    double *r = malloc((size_t)ng * sizeof *r), *c = malloc((size_t)ng * sizeof *c);
    if (!r || !c) {
        free(r);
        free(c);
        return -1;
    }
    speed_grid(t_robot, q_robot, nr, t0, step_us, ng, r);
    speed_grid(t_cam, q_cam, nc, t0, step_us, ng, c);
    int M = (int)(max_offset_us / step_us);
    double best = -3;
    int bm = 0;
    double *vals = malloc((size_t)(2 * M + 1) * sizeof *vals);
    if (!vals) {
        free(r);
        free(c);
        return -1;
    }
    for (int m = -M; m <= M; m++) {
        int cnt;
        double v = ncc_at(r, c, ng, m, &cnt);
        vals[m + M] = v;
        if (v > best) {
            best = v;
            bm = m;
        }
    }
    double frac = 0;
    if (bm > -M && bm < M && vals[bm + M - 1] > -2 && vals[bm + M + 1] > -2) {
        double a = vals[bm + M - 1], b = vals[bm + M], e = vals[bm + M + 1];
        double den = a - 2 * b + e;
        if (den < 0) frac = 0.5 * (a - e) / den;
        if (frac > 0.5) frac = 0.5;
        if (frac < -0.5) frac = -0.5;
    }
    free(vals);
    free(r);
    free(c);
    if (best <= -1.5) return -1;
    /* r[k] ~ c[k - m]: robot at grid time T matches camera at T - m*h, so
       robot time = camera time + m*h. */
    *offset_us = (int64_t)llround((bm + frac) * (double)step_us);
    if (corr) *corr = best;
    return 0;
}
