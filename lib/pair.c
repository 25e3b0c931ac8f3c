/* pair.c - the pairing engine (docs/lib/pair.md "Pairing engine"): robot pose ring, interpolation,
 * settle, clock offset. Fixed memory: caller-owned storage and scratch, no heap. */
#include "mdq_internal.h"

#include <math.h>
#include <string.h>

#define PAIR_PI 3.14159265358979323846

/* rotation angle between two unit quaternions (either sign), rad */
static double angle_between(const double a[4], const double b[4])
{
    double c = fabs(dot4(a, b));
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

mdq_status mdq_pair_pose_distance(const double a[8], const double b[8], double *translation,
                                  double *rotation_rad)
{
    double ta[3], tb[3];
    if (!a || !b) return MDQ_E_NULL;
    translation_of(a, ta);
    translation_of(b, tb);
    if (translation) *translation = dist3(ta, tb);
    if (rotation_rad) *rotation_rad = angle_between(a, b);
    return MDQ_OK;
}

mdq_status mdq_pair_interp(const double a[8], const double b[8], double u, double dest[8])
{
    if (!a || !b || !dest) return MDQ_E_NULL;
    if (!isfinite(u)) return MDQ_E_NONFINITE;
    double qa[4] = {a[0], a[1], a[2], a[3]}, qb[4] = {b[0], b[1], b[2], b[3]};
    double ta[3], tb[3], t[3], q[4];
    translation_of(a, ta);
    translation_of(b, tb);
    double c = dot4(qa, qb);
    if (c < 0) { /* shorter arc */
        for (int i = 0; i < 4; i++) qb[i] = -qb[i];
        c = -c;
    }
    double wa, wb;
    if (c > 0.9995) { /* nearly equal: linear, then normalised */
        wa = 1.0 - u;
        wb = u;
    } else { /* slerp: q = sin((1-u)th)/sin th qa + sin(u th)/sin th qb */
        double th = acos(c), s = sin(th);
        wa = sin((1.0 - u) * th) / s;
        wb = sin(u * th) / s;
    }
    for (int i = 0; i < 4; i++) q[i] = wa * qa[i] + wb * qb[i];
    for (int i = 0; i < 3; i++) t[i] = (1.0 - u) * ta[i] + u * tb[i];
    double out[8];
    mdq_status s = mdq_q_normalize(q, q);
    if (s == MDQ_OK) s = mdq_dq_from_qt(q, t, out);
    if (s != MDQ_OK) return s;
    memcpy(dest, out, sizeof out);
    return MDQ_OK;
}

mdq_status mdq_pair_ring_init(mdq_pair_ring *r, mdq_pair_pose *storage, int cap)
{
    if (!r || !storage) return MDQ_E_NULL;
    if (cap < 2) return MDQ_E_RANGE;
    r->p = storage;
    r->n = 0;
    r->cap = cap;
    return MDQ_OK;
}

/* first index with p[i].t_us >= t */
static int lower_bound(const mdq_pair_ring *r, int64_t t)
{
    int lo = 0, hi = r->n;
    while (lo < hi) {
        int mid = lo + (hi - lo) / 2;
        if (r->p[mid].t_us < t) lo = mid + 1;
        else hi = mid;
    }
    return lo;
}

mdq_status mdq_pair_ring_insert(mdq_pair_ring *r, int64_t t_us, const double dq[8],
                                mdq_pair_result *result)
{
    if (!r || !r->p || !dq || !result) return MDQ_E_NULL;
    if (r->n >= r->cap) { /* drop the oldest half */
        int keep = r->cap - r->cap / 2;
        memmove(r->p, r->p + (r->n - keep), (size_t)keep * sizeof r->p[0]);
        r->n = keep;
    }
    int i = r->n;
    while (i > 0 && r->p[i - 1].t_us > t_us) i--;
    if (i > 0 && r->p[i - 1].t_us == t_us) {
        *result = MDQ_PAIR_DUPLICATE;
        return MDQ_OK;
    }
    memmove(r->p + i + 1, r->p + i, (size_t)(r->n - i) * sizeof r->p[0]);
    r->p[i].t_us = t_us;
    memcpy(r->p[i].dq, dq, 8 * sizeof(double));
    r->n++;
    *result = MDQ_PAIR_OK;
    return MDQ_OK;
}

mdq_status mdq_pair_at(const mdq_pair_ring *r, int64_t t_us, int64_t max_gap_us, double dest[8],
                       mdq_pair_result *result)
{
    if (!r || !dest || !result) return MDQ_E_NULL;
    int i = lower_bound(r, t_us);
    if (i < r->n && r->p[i].t_us == t_us) {
        memcpy(dest, r->p[i].dq, 8 * sizeof(double));
        *result = MDQ_PAIR_OK;
        return MDQ_OK;
    }
    if (i == 0 || i == r->n) {
        *result = MDQ_PAIR_NO_ROBOT;
        return MDQ_OK;
    }
    const mdq_pair_pose *a = &r->p[i - 1], *b = &r->p[i];
    if (b->t_us - a->t_us > max_gap_us) {
        *result = MDQ_PAIR_GAP;
        return MDQ_OK;
    }
    if (mdq_pair_interp(a->dq, b->dq, (double)(t_us - a->t_us) / (double)(b->t_us - a->t_us),
                        dest) != MDQ_OK)
        memcpy(dest, a->dq, 8 * sizeof(double));
    *result = MDQ_PAIR_OK;
    return MDQ_OK;
}

mdq_status mdq_pair_still(const mdq_pair_ring *r, int64_t t_us, int64_t max_gap_us,
                          int64_t window_us, double settle_mm, double settle_deg, double dest[8],
                          mdq_pair_result *result)
{
    if (!r || !dest || !result) return MDQ_E_NULL;
    mdq_status s = mdq_pair_at(r, t_us, max_gap_us, dest, result);
    if (s != MDQ_OK || *result != MDQ_PAIR_OK) return s;
    int64_t t0 = t_us - window_us;
    int j = lower_bound(r, t0);
    if (j < r->n && r->p[j].t_us > t0) j--; /* the pose at or before the window start */
    int end = lower_bound(r, t_us);         /* the pose at or after t */
    if (j < 0 || end >= r->n) {
        *result = MDQ_PAIR_NO_ROBOT;
        return MDQ_OK;
    }
    double t_ref[3];
    translation_of(dest, t_ref);
    double lim_rad = settle_deg * PAIR_PI / 180.0;
    for (int i = j; i <= end; i++) {
        const mdq_pair_pose *p = &r->p[i];
        if (i > j && p->t_us - r->p[i - 1].t_us > max_gap_us) {
            *result = MDQ_PAIR_GAP;
            return MDQ_OK;
        }
        double tp[3];
        translation_of(p->dq, tp);
        if (!(dist3(tp, t_ref) <= settle_mm) || !(angle_between(p->dq, dest) <= lim_rad)) {
            *result = MDQ_PAIR_MOVING;
            return MDQ_OK;
        }
    }
    *result = MDQ_PAIR_OK;
    return MDQ_OK;
}

/* ------------------------------------------------------------ clock offset ---- */

mdq_status mdq_pair_clock_scratch_len(int64_t span_us, int64_t max_offset_us, int64_t step_us,
                                      long *dest)
{
    if (!dest) return MDQ_E_NULL;
    if (step_us <= 0 || span_us <= 0 || max_offset_us < 0 || span_us / step_us > 2000000 ||
        max_offset_us / step_us > 2000000)
        return MDQ_E_RANGE;
    *dest = 3 * (long)(span_us / step_us + 1) + 2 * (long)(max_offset_us / step_us) + 1;
    return MDQ_OK;
}

/* Angular speed (rad/s) of an orientation stream on the grid t0 + k*h (NAN = unknown): the
   rotation between each pose and the first one >= MDQ_PAIR_SPEED_BASELINE_US later (a long
   baseline averages out per-frame noise), at the midpoint time, linear between midpoints,
   then a moving average (tmp[ng] scratch). */
static void speed_grid(const int64_t *t, const double (*q)[4], int n, int64_t t0, int64_t h, int ng,
                       double *g, double *tmp)
{
    for (int k = 0; k < ng; k++) g[k] = NAN;
    double prev_w = NAN;
    int64_t prev_t = 0;
    int j = 0;
    for (int i = 0; i < n; i++) {
        if (j <= i) j = i + 1;
        while (j < n && t[j] - t[i] < MDQ_PAIR_SPEED_BASELINE_US) j++;
        if (j >= n) break;
        int64_t dt = t[j] - t[i];
        if (dt > 3 * MDQ_PAIR_SPEED_BASELINE_US) { /* a gap in the stream */
            prev_w = NAN;
            continue;
        }
        double w = angle_between(q[i], q[j]) / ((double)dt * 1e-6);
        int64_t tm = t[i] + dt / 2;
        if (!(w <= MDQ_PAIR_SPEED_MAX_RAD_S)) {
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
    for (int k = 0; k < ng; k++) {
        double s = 0;
        int c = 0;
        for (int m = k - MDQ_PAIR_SPEED_SMOOTH; m <= k + MDQ_PAIR_SPEED_SMOOTH; m++)
            if (m >= 0 && m < ng && isfinite(g[m])) {
                s += g[m];
                c++;
            }
        tmp[k] = (isfinite(g[k]) && c) ? s / c : NAN;
    }
    memcpy(g, tmp, (size_t)ng * sizeof *g);
}

/* Pearson correlation of r[k] and c[k - m] over the overlap (-2: too little overlap) */
static double ncc_at(const double *r, const double *c, int ng, int m)
{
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
    if (n < MDQ_PAIR_CLOCK_MIN_OVERLAP) return -2;
    double vr = srr - sr * sr / n, vc = scc - sc * sc / n;
    if (!(vr > 0) || !(vc > 0)) return -2;
    return (src - sr * sc / n) / sqrt(vr * vc);
}

mdq_status mdq_pair_clock_offset(const int64_t *t_robot_us, const double (*q_robot)[4], int nr,
                                 const int64_t *t_cam_us, const double (*q_cam)[4], int nc,
                                 int64_t max_offset_us, int64_t step_us, double *scratch,
                                 long scratch_len, int64_t *offset_us, double *corr)
{
    if (!t_robot_us || !q_robot || !t_cam_us || !q_cam || !scratch || !offset_us) return MDQ_E_NULL;
    if (nr < 10 || nc < 10) return MDQ_E_RANGE;
    int64_t t0 = t_robot_us[0] < t_cam_us[0] ? t_robot_us[0] : t_cam_us[0];
    int64_t t1 = t_robot_us[nr - 1] > t_cam_us[nc - 1] ? t_robot_us[nr - 1] : t_cam_us[nc - 1];
    long need;
    mdq_status st = mdq_pair_clock_scratch_len(t1 - t0, max_offset_us, step_us, &need);
    if (st != MDQ_OK) return st;
    if (scratch_len < need) return MDQ_E_FULL;
    int ng = (int)((t1 - t0) / step_us) + 1;
    int M = (int)(max_offset_us / step_us);
    double *r = scratch, *c = scratch + ng, *tmp = scratch + 2 * ng, *vals = scratch + 3 * ng;
    speed_grid(t_robot_us, q_robot, nr, t0, step_us, ng, r, tmp);
    speed_grid(t_cam_us, q_cam, nc, t0, step_us, ng, c, tmp);
    double best = -3;
    int bm = 0;
    for (int m = -M; m <= M; m++) {
        double v = ncc_at(r, c, ng, m);
        vals[m + M] = v;
        if (v > best) {
            best = v;
            bm = m;
        }
    }
    if (best <= -1.5) return MDQ_E_DEGENERATE;
    double frac = 0; /* parabola through the peak and its neighbours */
    if (bm > -M && bm < M && vals[bm + M - 1] > -2 && vals[bm + M + 1] > -2) {
        double a = vals[bm + M - 1], b = vals[bm + M], e = vals[bm + M + 1];
        double den = a - 2 * b + e;
        if (den < 0) frac = 0.5 * (a - e) / den;
        if (frac > 0.5) frac = 0.5;
        if (frac < -0.5) frac = -0.5;
    }
    /* r[k] ~ c[k - m]: robot at grid time T matches camera at T - m*h, so
       robot time = camera time + m*h */
    *offset_us = (int64_t)llround((bm + frac) * (double)step_us);
    if (corr) *corr = best;
    return MDQ_OK;
}
