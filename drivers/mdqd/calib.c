/* calib.c - per-(camera, group) calibrations: accept, journal, solve, publish (calib.h). */
#define _POSIX_C_SOURCE 200809L
#include <stdint.h>
#include "calib.h"

#include <math.h>
#include <time.h>
#include <stdlib.h>
#include <string.h>

#include <mdq_calibration_t.h>
#include <mdq_sample_t.h>
#include <mdq_status_t.h>

#include "calib_axis.h"
#include "json.h"
#include "judge_json.h"

/* What calibration_t.dq holds when the status is not ok / weak: all zero, which is not a
   unit dual quaternion (no consumer can mistake it for a pose). */
static const double no_dq[8] = {0, 0, 0, 0, 0, 0, 0, 0};

int mdqd_cal_add(mdqd_cal *d, int cam, int group, mdq_setup setup, const char *plan, char *err,
                 size_t errlen)
{
    mdqd_calib *k = &d->calib[d->ncalib++];
    k->camera = cam;
    k->group = group;
    k->setup = setup;
    k->last_status = MDQ_E_TOO_FEW;
    k->last_utime = INT64_MIN;
    if (mdq_he_init(&k->st, setup) != MDQ_OK) {
        snprintf(err, errlen, "camera %s: bad setup", d->core->cameras[cam].name);
        return -1;
    }
    d->core->group_used[group] = 1;
    if (plan[0] && mdqd_plan_load(d, d->ncalib - 1, plan, err, errlen) != 0)
        return -1; /* guidance.c */
    return 0;
}

/* The judge's options of calibration c: its setup and its camera's four-axis keys
   (config.h: dof, fix_axis, touch_mm). */
static void judge_options(const mdqd_cal *d, const mdqd_calib *c, res_judge_options *o)
{
    const mdqd_config *cfg = &d->core->cfg;
    res_judge_options_default(o);
    o->setup = c->setup;
    o->scale = (res_judge_scale)c->scale; /* config scale */
    o->streamed = cfg->pairing == MDQD_PAIR_INTERPOLATE;
    for (int i = 0; i < cfg->ncameras; i++)
        if (cfg->cameras[i].group == c->group &&
            strcmp(cfg->cameras[i].name, d->core->cameras[c->camera].name) == 0) {
            o->dof = cfg->cameras[i].dof;
            o->gauge = cfg->cameras[i].gauge;
        }
}

/* Forget calibration k's fit (every sample, the subset, the estimates, the judgement; the
   camera, group, setup and the plan's progress stay). */
static void cal_forget(mdqd_cal *d, int k)
{
    mdqd_calib *c = &d->calib[k];
    int cam = c->camera, group = c->group, plan_n = c->plan_n, visited = c->plan_visited;
    int scale = c->scale;
    mdq_setup setup = c->setup;
    int64_t reseeds = c->reseeds;
    memset(c, 0, sizeof *c);
    c->camera = cam;
    c->group = group;
    c->setup = setup;
    c->scale = scale; /* config scale */
    c->plan_n = plan_n;
    c->plan_visited = visited;
    c->reseeds = reseeds;
    c->last_status = MDQ_E_TOO_FEW;
    c->last_utime = INT64_MIN;
    mdq_he_init(&c->st, setup);
    d->rp.c[k].valid = 0; /* reproj_live.h: its fit was of the forgotten subset */
    d->rp.c[k].solved_at = -1;
}

void mdqd_cal_final(mdqd_cal *d, int k)
{
    mdqd_refine(d, k);
    mdqd_reproj_final(d, k); /* reproj_live.h: always at flush */
}

/* ---------------------------------------------------------- publish ---- */

static void publish_one(mdqd_cal *d, int64_t utime, const char *camera, int group,
                        const char *setup, const char *status, int64_t samples, const double dq[8],
                        double res_rot, double res_trans, double sig_rot, double sig_trans)
{
    if (!d->core->pub) return;
    mdq_calibration_t m;
    m.utime = utime;
    m.camera = (char *)camera;
    m.group = (int16_t)group;
    m.setup = (char *)setup;
    m.status = (char *)status;
    m.samples = samples > INT32_MAX ? INT32_MAX : (int32_t)samples;
    memcpy(m.dq, dq, sizeof m.dq);
    m.sigma_rotation_rad = sig_rot; /* -1: unknown (no refined estimate) */
    m.sigma_translation_mm = sig_trans;
    m.residual_rotation_rad = res_rot;
    m.residual_translation_mm = res_trans;
    mdq_calibration_t_publish(d->core->pub, d->core->cfg.ch_calibration, &m);
}

static void publish_calib(mdqd_cal *d, int k, int64_t utime)
{
    const mdqd_calib *c = &d->calib[k];
    const res_judgement *j = mdqd_reproj_judgement(d, k); /* the judge's, or with the fit */
    int u = c->judged && c->usable, rf = u && j->have_refined;
    int sig = rf && j->rr.sigma_valid;
    publish_one(d, utime, d->core->cameras[c->camera].name, c->group, mdq_setup_name(c->setup),
                c->judged ? res_judge_status_name(j->status) : mdq_status_name(c->last_status),
                c->samples, u ? j->X : no_dq,
                !u   ? -1
                : rf ? j->rr.rms_rotation_rad
                     : j->he.residual_rotation_rad,
                !u   ? -1
                : rf ? j->rr.rms_translation
                     : j->he.residual_translation,
                sig ? j->rr.sigma_rotation_rad : -1, sig ? j->rr.sigma_translation : -1);
    res_judge_options o; /* four-axis: calibration_axis_t beside it (calib_axis.h) */
    judge_options(d, c, &o);
    mdqd_axis_publish(d, k, utime, &o, c->judged ? j : NULL);
}

/* Dual-arm relations (mdq.h): eq. (1) camera-to-camera for every pair of calibrated
   eye-to-hand cameras, published as camera "ca_1->ca_2" (= q_ca1_ca2, pose of ca_2 in ca_1),
   group 0, setup "camera-to-camera"; eqs. (15), (16) for every calibrated eye-to-hand camera
   and every OTHER group with a latest pose, camera "e2->ca_1" (= q_e2_ca1, pose of ca_1 in
   the flange of group 2), group = that group, setup "camera-to-flange". */
static void publish_derived(mdqd_cal *d, int64_t utime)
{
    if (!d->core->pub) return;
    char name[2 * MDQD_NAME_LEN + 8];
    for (int a = 0; a < d->ncalib; a++) {
        const mdqd_calib *ca = &d->calib[a];
        if (!ca->usable || ca->setup != MDQ_EYE_TO_HAND) continue;
        for (int b = a + 1; b < d->ncalib; b++) {
            const mdqd_calib *cb = &d->calib[b];
            if (!cb->usable || cb->setup != MDQ_EYE_TO_HAND || cb->camera == ca->camera) continue;
            double q[8];
            if (mdq_he_cam_to_cam(ca->res.dq, cb->res.dq, q) != MDQ_OK) continue;
            snprintf(name, sizeof name, "%s->%s", d->core->cameras[ca->camera].name,
                     d->core->cameras[cb->camera].name);
            publish_one(d, utime, name, 0, "camera-to-camera", "ok",
                        ca->samples < cb->samples ? ca->samples : cb->samples, q, -1, -1, -1, -1);
        }
        for (int g = 1; g <= MDQD_MAX_GROUPS; g++) {
            if (g == ca->group || !d->core->group_used[g] || !d->core->have_latest[g]) continue;
            double q[8];
            if (mdq_he_cam_to_flange(d->core->latest[g], ca->res.dq, q) != MDQ_OK) continue;
            snprintf(name, sizeof name, "e%d->%s", g, d->core->cameras[ca->camera].name);
            publish_one(d, utime, name, g, "camera-to-flange", "ok", ca->samples, q, -1, -1, -1,
                        -1);
        }
    }
}

/* ----------------------------------------------------------- accept ---- */

static void judge(mdqd_cal *d, int k, int scheduled);

static void inc_publish(mdqd_calib *c);

/* ------------------------------------------------- passes (calib.h) ---- */

#define CHI2_3_MEDIAN 2.3659738843753377 /* median of chi-square, 3 dof (as lib/refine.c) */

/* k-th smallest of a[0..n) (0-based), reordering a: Hoare's selection. */
static double select_kth(double *a, int32_t n, int32_t k)
{
    int32_t lo = 0, hi = n - 1;
    while (lo < hi) {
        double p = a[lo + (hi - lo) / 2];
        int32_t i = lo, j = hi;
        while (i <= j) {
            while (a[i] < p) i++;
            while (a[j] > p) j--;
            if (i <= j) {
                double t = a[i];
                a[i++] = a[j];
                a[j--] = t;
            }
        }
        if (k <= j) hi = j;
        else if (k >= i) lo = i;
        else break;
    }
    return a[k];
}

/* Median of the stored samples' residual magnitudes of the last pass (family 0 rotation,
   1 translation). */
static double pass_median(mdqd_cal *d, int k, int which)
{
    const mdqd_calib *c = &d->calib[k];
    int32_t n = c->fbuf.n;
    double *a = d->median_scratch;
    for (int32_t i = 0; i < n; i++)
        a[i] = which ? d->fdetail[k][i].translation : d->fdetail[k][i].rotation_rad;
    double lo = select_kth(a, n, (n - 1) / 2);
    return n % 2 ? lo : 0.5 * (lo + select_kth(a, n, n / 2));
}

/* The per-axis noise behind a gate of mdq_refine_inc_init (gate = 3 k^2 noise^2). */
static double gate_noise(double gate)
{
    res_judge_options o;
    res_judge_options_default(&o);
    return o.outlier_threshold > 0.0
             ? sqrt(gate / (3.0 * o.outlier_threshold * o.outlier_threshold))
             : 1.0;
}

/* A new sample's robot pose into the runs of calibration c (calib.h; lib/mdq.h "Repeated
   robot poses"): the same station as the run's first, or a new run. */
static void track_runs(mdqd_calib *c, const double robot[8])
{
    double t[3], ext = 0.0;
    int same = 0;
    if (mdq_dq_translation(robot, t) != MDQ_OK) return;
    for (int k = 0; k < 3; k++) {
        c->tmin[k] = c->runs == 0 ? t[k] : fmin(c->tmin[k], t[k]);
        c->tmax[k] = c->runs == 0 ? t[k] : fmax(c->tmax[k], t[k]);
        ext = fmax(ext, c->tmax[k] - c->tmin[k]);
    }
    if (c->runs > 0 &&
        mdq_refine_same_pose(c->run_robot, robot, MDQ_REFINE_SAME_POSE_REL * ext, &same) ==
            MDQ_OK &&
        same) {
        c->run_len++;
        return;
    }
    if (c->runs > 0) c->run_m2 += (double)c->run_len * (double)c->run_len;
    memcpy(c->run_robot, robot, sizeof c->run_robot);
    c->run_len = 1;
    c->runs++;
}

/* Start a pass at (X, Y) gating with the per-axis noise nr, nt (k = the judge's outlier
   threshold, as the full refinement's: |r|^2 > 3 k^2 noise^2) and, for the samples with a
   covariance, |e|^2 > 3 k^2 max(1, cov_scale) on the whitened residual (cov_scale: the last
   fit's, 0 when none: stated covariances too small by a known factor do not gate inliers). */
static int pass_start(mdqd_calib *c, const double X[8], const double Y[8], double nr, double nt,
                      double cov_scale)
{
    res_judge_options o;
    res_judge_options_default(&o);
    c->pass_pos = 0;
    if (mdq_refine_inc_init(&c->pass, c->setup, X, Y, fmax(nr, MDQ_REFINE_NOISE_FLOOR),
                            fmax(nt, 1e-9), o.outlier_threshold) != MDQ_OK)
        return 0;
    if (cov_scale > 1.0 && isfinite(cov_scale)) c->pass.gate_white *= cov_scale;
    /* docs/lib/refine.md "Robot noise": the pass whitens the covariance samples with the common
       per-station variances and factor of the last judged fit (mdq_refine_solve over the subset),
       fixed for the whole pass */
    const mdq_refine_result *jr = &c->j.rr;
    if (c->judged && c->j.have_refined && jr->weighted && isfinite(jr->robot_noise_rotation_rad) &&
        isfinite(jr->robot_noise_translation)) {
        c->pass.robot_var_rotation = jr->robot_noise_rotation_rad * jr->robot_noise_rotation_rad;
        c->pass.robot_var_translation = jr->robot_noise_translation * jr->robot_noise_translation;
        if (jr->cov_factor >= 1.0 && isfinite(jr->cov_factor))
            c->pass.robot_cov_factor = jr->cov_factor;
    }
    return 1;
}

/* The whitened gate's scale of inc's last solve (pass_start). */
static double inc_cov_scale(const mdqd_calib *c)
{
    return c->inc_ok && c->incr.weighted ? c->incr.cov_scale : 0.0;
}

/* The pass covered every stored sample: it (plus the tail moved to its point) becomes inc;
   solve it, and start the next pass at that solution with the robust scale of this one. */
static void pass_finish(mdqd_cal *d, int k)
{
    mdqd_calib *c = &d->calib[k];
    mdq_refine_inc_relinearise(&c->tail, c->pass.X0, c->pass.Y0);
    c->tail.gate_rotation = c->pass.gate_rotation;
    c->tail.gate_translation = c->pass.gate_translation;
    c->tail.gate_white = c->pass.gate_white;
    c->tail.robot_var_rotation = c->pass.robot_var_rotation; /* for the tail's next adds */
    c->tail.robot_var_translation = c->pass.robot_var_translation;
    c->tail.robot_cov_factor = c->pass.robot_cov_factor;
    c->inc = c->pass;
    mdq_refine_inc_merge(&c->inc, &c->tail);
    c->passes++;
    c->reseeding = 0;
    c->inc_ok = mdq_refine_inc_solve(&c->inc, &c->incr) == MDQ_OK && c->incr.sigma_valid;
    if (!c->inc_ok) {
        c->pass_step = INFINITY;
        pass_start(c, c->pass.X0, c->pass.Y0, gate_noise(c->pass.gate_rotation),
                   gate_noise(c->pass.gate_translation), 0.0);
        return;
    }
    /* the step of this Gauss-Newton iteration, in sigmas */
    double xi[8], e[8], ang = 0.0, ta[3], tb[3], dt = 0.0;
    if (mdq_dq_inv(c->inc.X0, xi) == MDQ_OK && mdq_dq_mul(xi, c->incr.X, e) == MDQ_OK)
        mdq_dq_rotation_angle(e, &ang);
    mdq_dq_translation(c->inc.X0, ta);
    mdq_dq_translation(c->incr.X, tb);
    for (int i = 0; i < 3; i++) dt += (ta[i] - tb[i]) * (ta[i] - tb[i]);
    c->pass_step = fmax(fabs(ang) / c->incr.sigma_rotation_rad,
                        sqrt(dt) / c->incr.sigma_translation);
    double mr = pass_median(d, k, 0), mt = pass_median(d, k, 1);
    pass_start(c, c->incr.X, c->incr.Y, mr / sqrt(CHI2_3_MEDIAN), mt / sqrt(CHI2_3_MEDIAN),
               inc_cov_scale(c));
}

/* Up to `slice` stored samples into the pass; finishes it when all are in. */
static void pass_run(mdqd_cal *d, int k, int32_t slice)
{
    mdqd_calib *c = &d->calib[k];
    int32_t m = c->fbuf.n - c->pass_pos;
    if (m > slice) m = slice;
    if (m > 0 && mdq_refine_inc_add_stored(&c->pass, &c->fbuf, c->pass_pos, m,
                                           &d->fdetail[k][c->pass_pos]) == MDQ_OK)
        c->pass_pos += m;
    else if (m > 0) /* not finite at this point: start the pass again from inc's */
        pass_start(c, c->inc.X0, c->inc.Y0, gate_noise(c->inc.gate_rotation),
                   gate_noise(c->inc.gate_translation), inc_cov_scale(c));
    if (c->pass_pos == c->fbuf.n) pass_finish(d, k);
}

/* Seed (or start again): the estimate at the judge's fit, one whole pass at once (fbuf
   holds MDQD_JUDGE_ALL samples when seeding; a reseed later starts a pass that runs in
   slices, the subset's fit published meanwhile). */
static void inc_seed(mdqd_cal *d, int k, const mdq_refine_result *rr, int at_once)
{
    mdqd_calib *c = &d->calib[k];
    if (!pass_start(c, rr->X, rr->Y, rr->noise_rotation_rad, rr->noise_translation,
                    rr->weighted ? rr->cov_scale : 0.0))
        return;
    if (!c->inc_on) {
        c->tail = c->pass; /* empty, at the same point and gates */
        c->inc = c->pass;
    }
    c->inc_on = 1;
    c->inc_ok = 0;
    c->reseeding = !at_once;
    if (at_once) pass_run(d, k, c->fbuf.n);
}

/* Passes until one moves X by less than MDQD_CONVERGED sigmas (at most 20 passes): flush,
   --result, the end of a journal replay. */
static void inc_converge(mdqd_cal *d, int k)
{
    mdqd_calib *c = &d->calib[k];
    if (!c->inc_on || c->converged_at == c->samples) return;
    for (int it = 0; it < 20; it++) {
        pass_run(d, k, c->fbuf.n);
        if (c->inc_ok && c->pass_step < MDQD_CONVERGED) break;
    }
    c->converged_at = c->samples;
}

/* Keep every stride-th sample (sample index = c->samples before it is counted); when the
   store is full, drop every other stored sample and double the stride (calib.h). */
static void store_sample(mdqd_cal *d, int k, int64_t utime, const double robot[8],
                         const double target[8], const double *cov)
{
    mdqd_calib *c = &d->calib[k];
    if (c->stride < 1 || c->rbuf.capacity < 2) return; /* no usable store (never bound) */
    if (c->samples % c->stride != 0) return;
    if (c->rbuf.n >= c->rbuf.capacity) {
        if (c->stride > INT64_MAX / 2) return; /* 2^62 samples: keep what is stored */
        int32_t m = 0;
        for (int32_t i = 0; i < c->rbuf.n; i += 2, m++) {
            c->rbuf.samples[m] = c->rbuf.samples[i];
            d->sample_utime[k][m] = d->sample_utime[k][i];
            mdqd_reproj_move(d, k, m, i); /* its corners (reproj_live.h) */
        }
        c->rbuf.n = m;
        c->stride *= 2;
        if (c->samples % c->stride != 0) return;
    }
    if (mdq_refine_add_cov(&c->rbuf, robot, target, cov) == MDQ_OK) {
        d->sample_utime[k][c->rbuf.n - 1] = utime;
        mdqd_reproj_store(d, k, c->rbuf.n - 1, utime);
    }
}

static void drift_refit(mdqd_cal *d, int k);

int mdqd_accept(mdqd_cal *d, int k, int64_t utime, int64_t image_utime, const double robot[8],
                const double target[8], int images, const mdqd_cov *cov, int from_journal)
{
    mdqd_calib *c = &d->calib[k];
    if (utime <= c->last_utime) { /* already in (journal replay then the same stream) */
        if (!from_journal) mdqd_reject(d->core, MDQD_R_DUPLICATE);
        return -1;
    }
    int64_t t0 = mdqd_mono_ns();
    /* a covariance the weighted refinement would refuse: the sample goes in without it */
    if (cov && mdqd_cov_check(c->setup, robot, target, cov->cov) != 0) {
        if (!from_journal) mdqd_reject(d->core, MDQD_R_COV);
        cov = NULL;
    }
    /* the covariance record first, then the sample (the commit; cov.c) */
    if (!from_journal && d->journal->log && cov && mdqd_cov_journal(d, k, utime, cov) != 0) {
        mdqd_reject(d->core, MDQD_R_JOURNAL);
        return -1;
    }
    if (!from_journal && d->journal->log) {
        mdq_sample_t s;
        s.utime = utime;
        s.image_utime = image_utime;
        s.camera = d->core->cameras[c->camera].name;
        s.group = (int16_t)c->group;
        s.setup = (char *)mdq_setup_name(c->setup);
        memcpy(s.robot_dq, robot, sizeof s.robot_dq);
        memcpy(s.target_dq, target, sizeof s.target_dq);
        s.images = images;
        unsigned char buf[512];
        int n = mdq_sample_t_encoded_size(&s);
        if (n > (int)sizeof buf || mdq_sample_t_encode(buf, 0, n, &s) < 0 ||
            mdqd_journal_append(d->journal, MDQD_JOURNAL_SAMPLE, buf, n, utime, 1) != 0) {
            mdqd_reject(d->core, MDQD_R_JOURNAL);
            return -1;
        }
    }
    mdq_status s = mdq_he_add_sample(&c->st, robot, target);
    if (s != MDQ_OK) {
        if (!from_journal) mdqd_reject(d->core, MDQD_R_SAMPLE);
        return -1;
    }
    if (c->rbuf.samples == NULL) { /* bind the calibration's stored-subset store */
        mdq_refine_init(&c->rbuf, c->setup, d->refine_store[k], MDQD_REFINE_CAP);
        c->stride = 1;
    }
    /* weighted (docs/lib/refine.md "Weighted samples") unless --no-pose-covariance */
    const double *cv = cov && d->core->cfg.pose_covariance ? cov->cov : NULL;
    store_sample(d, k, utime, robot, target, cv);
    if (!from_journal) mdqd_reproj_journal(d, k, utime); /* its corners, if stored */
    if (c->fbuf.samples == NULL) mdq_refine_init(&c->fbuf, c->setup, d->fstore[k], MDQD_STORE_CAP);
    int stored = c->fbuf.n < c->fbuf.capacity &&
                 mdq_refine_add_cov(&c->fbuf, robot, target, cv) == MDQ_OK;
    /* the schedule depends on the sample count only (journal replay included) */
    int judge_now = c->samples + 1 <= MDQD_JUDGE_ALL || (c->samples + 1) % MDQD_JUDGE_PERIOD == 0;
    if (c->inc_on) {
        mdq_refine_inc_add_cov(&c->inc, robot, target, cv); /* gated outliers: counted */
        if (!stored) mdq_refine_inc_add_cov(&c->tail, robot, target, cv);
        if (!judge_now) pass_run(d, k, MDQD_PASS_SLICE); /* one bounded job per sample */
    }
    track_runs(c, robot);
    c->refine_dirty = 1;
    c->samples++;
    c->last_utime = utime;
    mdqd_plan_visit(d, k, robot); /* guidance.c: the plan's stations this sample visits */
    int refit = mdqd_drift_sample(d, k, utime, robot, target, cv, from_journal); /* drift.h */
    if (from_journal == 1) d->core->journal_samples++;
    else if (!from_journal) d->core->accepted++;
    if (cov && !from_journal) d->samples_with_cov++;
    mdq_he_result res;
    s = mdq_he_solve(&c->st, NULL, &res);
    c->last_status = s;
    if (s == MDQ_OK) {
        c->res = res;
        c->have_ok = 1;
    }
    if (judge_now) judge(d, k, 1);
    else if (c->inc_on) inc_publish(c);
    mdqd_reproj_after_sample(d, k, judge_now, from_journal); /* reproj_live.h schedule */
    if (refit) drift_refit(d, k); /* drift.h: the fit again from the change point */
    if (!from_journal) {
        publish_calib(d, k, utime);
        publish_derived(d, utime);
        if (d->nlat < MDQD_LATENCIES) d->lat_ns[d->nlat++] = mdqd_mono_ns() - t0;
        mdqd_guidance_publish(d, k, utime); /* guidance.c (after the latency) */
    }
    return 0;
}

/* drift.h, at the alarm: calibration k forgets its fit and is fed the samples the drift test
   kept from fit_from to the one that fired (MDQD_REFIT: not journaled, published, counted or
   tested again). */
static void drift_refit(mdqd_cal *d, int k)
{
    const mdqd_drift_slot *s = &d->drift[k];
    cal_forget(d, k);
    for (int64_t i = s->fit_from; i < s->test.n; i++) {
        const mdqd_drift_kept *kp = &s->keep[i % MDQD_DRIFT_KEEP];
        mdqd_cov cv;
        memcpy(cv.cov, kp->cov, sizeof cv.cov);
        cv.sigma_px = -1.0;
        cv.images = 1;
        mdqd_accept(d, k, kp->utime, kp->utime, kp->robot, kp->target, 1, kp->has_cov ? &cv : NULL,
                    MDQD_REFIT);
    }
}

/* The factors d_f of docs/lib/refine.md "Repeated robot poses" for every sample of c, with the
   judged fit's rho_f (c->judged_rho, kept at the judge: rr's own repeat fields are
   overwritten here for the published estimate), into rr's repeat fields; returns max(d_r,
   d_t). The judged subset cannot tell rho when its stations are all single samples while
   the full set repeats poses (a stride as long as a station's run): then rho = 1, a
   station counts as one. */
static double full_repeat(const mdqd_calib *c, mdq_refine_result *rr)
{
    double n = (double)c->samples, m2 = c->run_m2 + (double)c->run_len * (double)c->run_len;
    if (c->runs <= 0 || c->runs == c->samples || !(n > 0.0)) return 1.0;
    double rho_r = isnan(c->judged_rho[0]) ? 1.0 : c->judged_rho[0];
    double rho_t = isnan(c->judged_rho[1]) ? 1.0 : c->judged_rho[1];
    rr->n_stations = (int32_t)(c->runs > INT32_MAX ? INT32_MAX : c->runs);
    rr->repeat_factor_rotation = 1.0 + rho_r * (m2 / n - 1.0);
    rr->repeat_factor_translation = 1.0 + rho_t * (m2 / n - 1.0);
    return fmax(rr->repeat_factor_rotation, rr->repeat_factor_translation);
}

/* The incremental estimate over every sample (mdq_refine_inc_solve) replaces the judged
   subset's X, Y, error bars and residuals; the status and diagnosis stay the judge's. Its
   sigmas count every sample as independent: repeated robot poses widen them by the largest
   factor of full_repeat (the families' split needs the per-sample Jacobians inc does not
   keep). */
static void inc_publish(mdqd_calib *c)
{
    if (c->reseeding) return; /* the subset's fit until the new pass is in */
    c->inc_ok = mdq_refine_inc_solve(&c->inc, &c->incr) == MDQ_OK && c->incr.sigma_valid;
    if (!c->inc_ok || !c->usable || c->j.four_axis) return;
    res_judgement *j = &c->j;
    mdq_refine_result *rr = &j->rr;
    memcpy(j->X, c->incr.X, sizeof j->X);
    memcpy(j->Y, c->incr.Y, sizeof j->Y);
    memcpy(rr->X, c->incr.X, sizeof rr->X);
    memcpy(rr->Y, c->incr.Y, sizeof rr->Y);
    memcpy(rr->cov_X, c->incr.cov_X, sizeof rr->cov_X);
    double dmax = full_repeat(c, rr);
    for (int i = 0; i < 36; i++) rr->cov_X[i] *= dmax;
    rr->sigma_rotation_rad = c->incr.sigma_rotation_rad * sqrt(dmax);
    rr->sigma_translation = c->incr.sigma_translation * sqrt(dmax);
    rr->noise_rotation_rad = c->incr.noise_rotation_rad;
    rr->noise_translation = c->incr.noise_translation;
    rr->rms_rotation_rad = c->incr.rms_rotation_rad;
    rr->rms_translation = c->incr.rms_translation;
    rr->dof_rotation = c->incr.dof_rotation;
    rr->dof_translation = c->incr.dof_translation;
    rr->sigma_valid = 1;
    rr->stations_needed = 0;
    rr->weighted = c->incr.weighted; /* the covariances as the fit used them */
    rr->n_cov = c->incr.n_cov;
    rr->cov_scale = c->incr.cov_scale;
    rr->cov_scale_model = c->incr.cov_scale_model; /* robot_noise_*: the judged fit's, */
    j->have_refined = 1;                           /* which inc's passes whiten with */
    j->samples = c->samples;
    c->have_refined = 1;
    c->rres = *rr;
    memcpy(c->res.dq, j->X, sizeof j->X);
}

/* Judge calibration k on its stored subset (with a closed form over that subset, so the
   judge can refine it); scheduled = 1 on the sample-count schedule (may seed and
   relinearise the incremental estimate), 0 at flush / --result (never changes inc). */
/* The X of a (over every sample) and b (the judged subset) differ by more than
   MDQD_RESEED_SIGMAS of b's error bars, in rotation or translation. */
static int far_apart(const mdq_refine_result *a, const mdq_refine_result *b)
{
    double ai[8], e[8], ang, ta[3], tb[3], dt = 0.0;
    if (mdq_dq_inv(a->X, ai) != MDQ_OK || mdq_dq_mul(ai, b->X, e) != MDQ_OK ||
        mdq_dq_rotation_angle(e, &ang) != MDQ_OK)
        return 1;
    mdq_dq_translation(a->X, ta);
    mdq_dq_translation(b->X, tb);
    for (int i = 0; i < 3; i++) dt += (ta[i] - tb[i]) * (ta[i] - tb[i]);
    return fabs(ang) > MDQD_RESEED_SIGMAS * b->sigma_rotation_rad ||
           sqrt(dt) > MDQD_RESEED_SIGMAS * b->sigma_translation;
}

static void judge(mdqd_cal *d, int k, int scheduled)
{
    mdqd_calib *c = &d->calib[k];
    int64_t t0 = mdqd_mono_ns(), c0 = mdqd_cpu_ns();
    c->refine_dirty = 0;
    res_judge_options o;
    judge_options(d, c, &o);
    const mdq_he_state *st = &c->st;
    if (c->rbuf.samples && c->rbuf.n < c->samples) { /* a decimated subset */
        mdq_he_init(&d->judge_st, c->setup);
        for (int32_t i = 0; i < c->rbuf.n; i++)
            mdq_he_add_sample(&d->judge_st, c->rbuf.samples[i].T_robot_ee,
                              c->rbuf.samples[i].T_cam_target);
        st = &d->judge_st;
    }
    res_judge_run(&o, st, c->rbuf.samples ? &c->rbuf : NULL, d->refine_detail, &c->j);
    c->j.samples = c->samples;
    { /* its subset's rho (full_repeat), before inc_publish writes the whole set's fields */
        const mdq_refine_result *jr = &c->j.rr;
        int known = c->j.have_refined && jr->n_stations > 0 && jr->n_stations < jr->n_inliers;
        c->judged_rho[0] = known ? jr->repeat_rho_rotation : NAN;
        c->judged_rho[1] = known ? jr->repeat_rho_translation : NAN;
    }
    c->judged = 1;
    c->usable = res_judge_usable(c->j.status);
    c->have_refined = c->j.have_refined;
    if (c->have_refined) c->rres = c->j.rr;
    if (c->usable) memcpy(c->res.dq, c->j.X, sizeof c->j.X);
    /* four-axis: the incremental estimate (six-axis) does not replace the judge's */
    int good = c->usable && c->j.have_refined && c->j.rr.sigma_valid && !c->j.four_axis;
    if (scheduled && good && c->inc_on && c->inc_ok && !c->reseeding &&
        far_apart(&c->incr, &c->j.rr)) {
        /* the estimate over every sample left the subset's by more than MDQD_RESEED_SIGMAS
           of the subset's error bars (a start outside the linear range, or a change in
           the data): a pass from the subset's fit; the subset's fit is published until it
           has covered the stored samples */
        inc_seed(d, k, &c->j.rr, 0);
        c->reseeds++;
    }
    if (scheduled && good && !c->inc_on && c->samples >= MDQD_JUDGE_ALL)
        inc_seed(d, k, &c->j.rr, 1);
    if (!scheduled) inc_converge(d, k);
    if (c->inc_on) inc_publish(c);
    int64_t ns = mdqd_mono_ns() - t0;
    if (ns > d->judge_ns_max) d->judge_ns_max = ns;
    ns = mdqd_cpu_ns() - c0;
    if (ns > d->judge_cpu_ns_max) d->judge_cpu_ns_max = ns;
}

void mdqd_refine(mdqd_cal *d, int k)
{
    if (d->calib[k].refine_dirty) judge(d, k, 0);
}

void mdqd_publish_calibrations(mdqd_cal *d)
{
    int64_t utime = INT64_MIN;
    for (int k = 0; k < d->ncalib; k++) {
        const mdqd_calib *c = &d->calib[k];
        if (c->samples < 1) continue;
        publish_calib(d, k, c->last_utime);
        mdqd_guidance_publish(d, k, c->last_utime); /* a resumed plan's progress at once */
        if (c->last_utime > utime) utime = c->last_utime;
    }
    if (utime != INT64_MIN) publish_derived(d, utime);
}

/* ----------------------------------------------------------- status ---- */

void mdqd_cal_publish_status(mdqd_cal *d, int64_t now_us)
{
    if (!d->core->pub) return;
    mdq_status_t m;
    char *names[MDQD_R_COUNT];
    int64_t counts[MDQD_R_COUNT];
    for (int i = 0; i < MDQD_R_COUNT; i++) {
        names[i] = (char *)mdqd_reason_name((mdqd_reason)i);
        counts[i] = d->core->reasons[i];
    }
    m.utime = now_us;
    m.received = d->core->received;
    m.accepted = d->core->accepted;
    m.rejected = d->core->rejected;
    m.decode_errors = d->core->decode_errors;
    m.nreasons = MDQD_R_COUNT;
    m.reasons = names;
    m.reason_counts = counts;
    m.journal_samples = d->core->journal_samples;
    m.clock_offset_valid = (int8_t)d->core->clock_valid;
    m.clock_offset_us = d->core->clock_offset_us;
    m.ncalibrations = d->ncalib;
    mdq_status_t_publish(d->core->pub, d->core->cfg.ch_status, &m);
    publish_derived(d, now_us);
}

/* ----------------------------------------------------------- result ---- */

static void write_pose(FILE *f, const double dq[8], const char *indent)
{
    double t[3], T[16];
    mdq_dq_translation(dq, t);
    mdq_dq_to_matrix4(dq, T);
    fprintf(f, "%s\"dual_quaternion\": ", indent);
    res_json_array(f, dq, 8);
    fprintf(f, ",\n%s\"rotation_quaternion\": ", indent);
    res_json_array(f, dq, 4);
    fprintf(f, ",\n%s\"translation_mm\": ", indent);
    res_json_array(f, t, 3);
    fprintf(f, ",\n%s\"matrix\": [", indent);
    for (int r = 0; r < 4; r++) {
        res_json_array(f, T + 4 * r, 4);
        if (r < 3) fputs(", ", f);
    }
    fputs("]", f);
}

int mdqd_cal_write_result(mdqd_cal *d, FILE *f)
{
    fputs("[\n", f);
    for (int k = 0; k < d->ncalib; k++) {
        mdqd_calib *c = &d->calib[k];
        res_judge_options o;
        judge_options(d, c, &o);
        c->refine_dirty = 1; /* re-judge: d->refine_detail holds its samples */
        mdqd_refine(d, k);
        fputs("  {\n    \"camera\": ", f);
        res_json_string(f, d->core->cameras[c->camera].name);
        fprintf(f,
                ",\n    \"group\": %d,\n    \"tool\": %d,\n    \"pairing\": \"%s\",\n"
                "    \"clock_offset_us\": %lld,\n    \"clock_offset_estimated\": %s,\n",
                c->group, d->core->cfg.tool[c->group], /* X is relative to this tool's TCP */
                d->core->cfg.pairing == MDQD_PAIR_SETTLE ? "settle" : "interpolate",
                (long long)d->core->clock_offset_us,
                (d->core->cfg.clock_auto && d->core->clock_valid) ? "true" : "false");
        const res_judgement *jw = &c->j;
        const mdq_refine_detail *dw = d->refine_detail;
        o.method = mdqd_reproj_for_result(d, k, &jw, &dw); /* reproj_live.h (NULL: refined) */
        res_json_write_judgement(f, "    ", &o, jw, dw, NULL, d->sample_utime[k]);
        mdqd_reproj_write(d, k, f, "    ");
        mdqd_drift_write(d, k, f, "    ");
        /* dual-arm: eq. (1) to the other usable eye-to-hand cameras, eqs. (15)/(16) */
        if (c->usable && c->setup == MDQ_EYE_TO_HAND) {
            fputs(",\n    \"camera_to_camera\": [", f);
            int first = 1;
            for (int b = 0; b < d->ncalib; b++) {
                const mdqd_calib *cb = &d->calib[b];
                double q[8];
                if (b == k || !cb->usable || cb->setup != MDQ_EYE_TO_HAND ||
                    cb->camera == c->camera ||
                    mdq_he_cam_to_cam(c->res.dq, cb->res.dq, q) != MDQ_OK)
                    continue;
                fputs(first ? "\n      {\"to\": " : ",\n      {\"to\": ", f);
                first = 0;
                res_json_string(f, d->core->cameras[cb->camera].name);
                fputs(",\n       ", f);
                write_pose(f, q, "");
                fputs("}", f);
            }
            fputs(first ? "]" : "\n    ]", f);
            fputs(",\n    \"flange_to_camera\": [", f);
            first = 1;
            for (int g = 1; g <= MDQD_MAX_GROUPS; g++) {
                double q[8];
                if (g == c->group || !d->core->group_used[g] || !d->core->have_latest[g] ||
                    mdq_he_cam_to_flange(d->core->latest[g], c->res.dq, q) != MDQ_OK)
                    continue;
                fprintf(f, "%s      {\"group\": %d,\n       ", first ? "\n" : ",\n", g);
                first = 0;
                write_pose(f, q, "");
                fputs("}", f);
            }
            fputs(first ? "]" : "\n    ]", f);
        }
        fputs(k + 1 < d->ncalib ? "\n  },\n" : "\n  }\n", f);
    }
    fputs("]\n", f);
    return ferror(f) ? -1 : 0;
}
