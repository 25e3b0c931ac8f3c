/* cov.c - pose covariances in mdqd's ingest (rules in calib.h MDQD_COV_*).
 *
 * Two sources: mdqd's own board pose from tag_detections_t (pairing.c board_pose keeps the
 * covariance board.h computes), and target_pose_cov_t on "<target channel>_COV" beside a
 * target_pose_t from another vision pipeline (mdq-detect publishes both, the pose first).
 * They are paired by (camera, utime): a covariance that comes first waits in a fixed ring
 * (MDQD_COV_PENDING) for its pose; a pose that comes first waits in the image queue at most
 * MDQD_COV_WAIT_US (robot clock) for its covariance, then goes on without one. Memory is
 * fixed; every message is checked on the wire (wire.c) before lcm-gen's decode.
 * Journal: a sample with a covariance is written as a sample_cov_t record on MDQ_SAMPLE_COV
 * right before its sample_t (journal.c replays the pair; a journal without such records
 * loads as before).
 */
#include "ingest.h"

#include <math.h>
#include <string.h>

#include <mdq_target_pose_cov_t.h>

/* The covariance's pose is its target pose's (MDQD_COV_POSE_TOL_*). */
static int same_pose(const double p[3], const double q[4], const double target[8])
{
    double t[3];
    if (mdq_dq_translation(target, t) != MDQ_OK) return 0;
    for (int i = 0; i < 3; i++)
        if (!(fabs(p[i] - t[i]) <= MDQD_COV_POSE_TOL_MM)) return 0;
    double dp = 0.0, dm = 0.0;
    for (int i = 0; i < 4; i++) {
        dp = fmax(dp, fabs(q[i] - target[i]));
        dm = fmax(dm, fabs(q[i] + target[i]));
    }
    return fmin(dp, dm) <= MDQD_COV_POSE_TOL_Q;
}

/* The identity robot pose: the check of a covariance does not depend on it. */
static const double identity[8] = {1, 0, 0, 0, 0, 0, 0, 0};

void mdqd_on_target_cov(mdqd_ingest *d, const void *data, int len)
{
    d->core->received++;
    mdq_target_pose_cov_t m;
    if (mdqd_wire_target_pose_cov(data, len) != 0 ||
        mdq_target_pose_cov_t_decode(data, 0, len, &m) < 0) {
        mdqd_reject(d->core, MDQD_R_DECODE);
        return;
    }
    int cam = mdqd_find_camera(d->core, m.camera);
    mdq_target_pose_cov_t_decode_cleanup(&m); /* fixed-size fields from here */
    mdqd_reason why = MDQD_R_COUNT;
    int finite = isfinite(m.sigma_px);
    for (int i = 0; i < 3; i++) finite = finite && isfinite(m.position_mm[i]);
    for (int i = 0; i < 4; i++) finite = finite && isfinite(m.orientation[i]);
    for (int i = 0; i < 21; i++) finite = finite && isfinite(m.cov[i]);
    if (cam < 0) why = MDQD_R_UNKNOWN_CAMERA;
    else if (!finite) why = MDQD_R_NONFINITE;
    else if (m.utime <= 1000000 || m.utime >= (int64_t)9000000000000000LL) why = MDQD_R_RANGE;
    else if (mdqd_cov_check(MDQ_EYE_TO_HAND, identity, identity, m.cov) != 0) why = MDQD_R_COV;
    if (why != MDQD_R_COUNT) {
        mdqd_reject(d->core, why);
        return;
    }
    mdqd_cov c;
    memcpy(c.cov, m.cov, sizeof c.cov);
    c.sigma_px = m.sigma_px;
    c.images = 1;
    /* its pose came first: the queued image waiting for it */
    for (int i = 0; i < d->pair->nqueue; i++) {
        mdqd_image *im = &d->pair->queue[i];
        if (im->camera != cam || im->image_utime != m.utime || !im->wait_cov) continue;
        im->wait_cov = 0;
        if (!same_pose(m.position_mm, m.orientation, im->target)) {
            mdqd_reject(d->core, MDQD_R_COV);
        } else {
            im->cov = c;
            im->has_cov = 1;
        }
        mdqd_process_ready(d->pair);
        return;
    }
    /* an image already observed (its tag_detections_t, or its target pose paired without
       waiting for this): a second observation of it */
    const mdqd_camera *cc = &d->core->cameras[cam];
    int nseen = cc->nseen < MDQD_SEEN_IMAGES ? cc->nseen : MDQD_SEEN_IMAGES;
    for (int i = 0; i < nseen; i++)
        if (cc->seen_utime[i] == m.utime) {
            mdqd_reject(d->core, MDQD_R_DUPLICATE);
            return;
        }
    /* else it waits for its pose (replacing an older one of the same image) */
    mdqd_pending_cov *slot = NULL;
    for (int i = 0; i < MDQD_COV_PENDING && !slot; i++)
        if (d->cov_pending[i].camera == cam && d->cov_pending[i].utime == m.utime) {
            slot = &d->cov_pending[i];
            mdqd_reject(d->core, MDQD_R_DUPLICATE);
        }
    if (!slot) {
        slot = &d->cov_pending[d->cov_pending_next];
        d->cov_pending_next = (d->cov_pending_next + 1) % MDQD_COV_PENDING;
        if (slot->camera >= 0) mdqd_reject(d->core, MDQD_R_COV_UNMATCHED); /* evicted */
    }
    slot->camera = cam;
    slot->utime = m.utime;
    memcpy(slot->position_mm, m.position_mm, sizeof slot->position_mm);
    memcpy(slot->orientation, m.orientation, sizeof slot->orientation);
    slot->cov = c;
}

void mdqd_cov_attach_pending(mdqd_ingest *d, mdqd_image *im)
{
    im->has_cov = 0;
    im->wait_cov = 1;
    for (int i = 0; i < MDQD_COV_PENDING; i++) {
        mdqd_pending_cov *p = &d->cov_pending[i];
        if (p->camera != im->camera || p->utime != im->image_utime) continue;
        p->camera = -1;
        im->wait_cov = 0;
        if (same_pose(p->position_mm, p->orientation, im->target)) {
            im->cov = p->cov;
            im->has_cov = 1;
        } else {
            mdqd_reject(d->core, MDQD_R_COV);
        }
        return;
    }
}
