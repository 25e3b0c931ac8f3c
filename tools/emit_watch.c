/* emit_watch.c - mdq-emit --watch and the status_t report (contract in emit_watch.h). */
#define _POSIX_C_SOURCE 200809L
#include "emit_watch.h"

#include <errno.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include <mdq_calibration_t.h>
#include <mdq_guidance_t.h>

#include "emit_axis.h"
#include "emit_drift.h"
#include <mdq_session_t.h>
#include <mdq_status_t.h>

#include "json.h"
#include "mdq.h"
#include "mdqd.h"

#define MAX_ENTRIES 64
#define MAX_REASONS 128 /* mdqd has 23; a status_t with more is refused */
#define REASON_LEN 40
#define MAX_LINES 120
#define LINE_LEN 512

/* ------------------------------------------------------------ status_t ---- */

typedef struct {
    int64_t utime, received, accepted, rejected, decode_errors, journal_samples;
    int64_t clock_offset_us;
    int clock_valid, ncalibrations, nreasons;
    char reasons[MAX_REASONS][REASON_LEN];
    int64_t counts[MAX_REASONS];
} wstatus;

static wstatus st_new, st_prev;
static int nstatus;
/* the reasons that grew at the newest status message showing growth (the view) */
static char growth[LINE_LEN];
static int64_t growth_utime;

static int64_t count_of(const wstatus *s, const char *name)
{
    for (int i = 0; i < s->nreasons; i++)
        if (!strcmp(s->reasons[i], name)) return s->counts[i];
    return 0;
}

/* "moving +3, station_done +2" from prev to cur ("" when nothing grew) */
static void growth_text(const wstatus *cur, const wstatus *prev, char *out, size_t n)
{
    size_t k = 0;
    out[0] = 0;
    for (int i = 0; i < cur->nreasons && k < n; i++) {
        int64_t d = cur->counts[i] - count_of(prev, cur->reasons[i]);
        if (d <= 0) continue;
        int w = snprintf(out + k, n - k, "%s%s +%lld", k ? ", " : "", cur->reasons[i],
                         (long long)d);
        if (w < 0) break;
        k += (size_t)w;
    }
}

static uint32_t be32(const unsigned char *p)
{
    return ((uint32_t)p[0] << 24) | ((uint32_t)p[1] << 16) | ((uint32_t)p[2] << 8) | p[3];
}

/* The layout of a status_t before lcm-gen's decode, which trusts string lengths and array
   counts (it mallocs them, and leaks on a truncated buffer; drivers/mdqd/wire.c does the
   same for the types mdqd reads): the exact size, nreasons 0..MAX_REASONS, every string
   1..MDQD_STRING_MAX bytes ending in its only NUL. 0 when well-formed. */
static int wire_status(const unsigned char *b, int len)
{
    long pos = 8 + 5 * 8; /* fingerprint (checked by the decode), utime .. decode_errors */
    if (!b || len < pos + 4) return -1;
    int32_t n = (int32_t)be32(b + pos);
    pos += 4;
    if (n < 0 || n > MAX_REASONS) return -1;
    for (int i = 0; i < n; i++) {
        if (len - pos < 4) return -1;
        int32_t k = (int32_t)be32(b + pos);
        pos += 4;
        if (k < 1 || k > MDQD_STRING_MAX || k > len - pos) return -1;
        if (b[pos + k - 1] != 0 || memchr(b + pos, 0, (size_t)k - 1)) return -1;
        pos += k;
    }
    pos += 8L * n + 8 + 1 + 8 + 4; /* reason_counts, journal_samples, clock_offset_*, ncal */
    return pos == len ? 0 : -1;
}

int emit_status_take(const void *buf, int len)
{
    mdq_status_t m;
    if (len <= 0 || wire_status(buf, len) != 0 || mdq_status_t_decode(buf, 0, len, &m) != len)
        return 0;
    int bad = m.nreasons < 0 || m.received < 0 || m.accepted < 0 || m.rejected < 0 ||
              m.decode_errors < 0;
    for (int i = 0; !bad && i < m.nreasons; i++) bad = m.reason_counts[i] < 0 || !m.reasons[i];
    if (bad) {
        mdq_status_t_decode_cleanup(&m);
        return 0;
    }
    if (nstatus == 0 || m.utime >= st_new.utime) {
        wstatus s;
        memset(&s, 0, sizeof s);
        s.utime = m.utime;
        s.received = m.received;
        s.accepted = m.accepted;
        s.rejected = m.rejected;
        s.decode_errors = m.decode_errors;
        s.journal_samples = m.journal_samples;
        s.clock_offset_us = m.clock_offset_us;
        s.clock_valid = m.clock_offset_valid != 0;
        s.ncalibrations = m.ncalibrations;
        s.nreasons = m.nreasons < MAX_REASONS ? m.nreasons : MAX_REASONS;
        for (int i = 0; i < s.nreasons; i++) {
            snprintf(s.reasons[i], REASON_LEN, "%s", m.reasons[i]);
            s.counts[i] = m.reason_counts[i];
        }
        if (nstatus > 0) {
            char g[LINE_LEN];
            growth_text(&s, &st_new, g, sizeof g);
            if (g[0]) {
                memcpy(growth, g, sizeof growth);
                growth_utime = s.utime;
            }
            st_prev = st_new;
        }
        st_new = s;
    }
    nstatus++;
    mdq_status_t_decode_cleanup(&m);
    return 1;
}

int emit_status_count(void)
{
    return nstatus;
}

static void local_time(int64_t utime, const char *fmt, char *out, size_t n)
{
    time_t t = (time_t)(utime / 1000000);
    struct tm tm;
    if (!localtime_r(&t, &tm) || !strftime(out, n, fmt, &tm))
        snprintf(out, n, "@%lld us", (long long)utime);
}

/* indices of the reasons with a count > 0, largest count first (stable by name order) */
static int sorted_reasons(const wstatus *s, int idx[MAX_REASONS])
{
    int n = 0;
    for (int i = 0; i < s->nreasons; i++)
        if (s->counts[i] > 0) idx[n++] = i;
    for (int i = 1; i < n; i++)
        for (int j = i; j > 0 && s->counts[idx[j]] > s->counts[idx[j - 1]]; j--) {
            int t = idx[j];
            idx[j] = idx[j - 1];
            idx[j - 1] = t;
        }
    return n;
}

int emit_status_print(FILE *f, int fmt, const char *channel)
{
    if (nstatus == 0) return -1;
    const wstatus *s = &st_new;
    char when[40], g[LINE_LEN] = "";
    int idx[MAX_REASONS], n = sorted_reasons(s, idx);
    local_time(s->utime, "%Y-%m-%d %H:%M:%S", when, sizeof when);
    if (nstatus > 1) growth_text(s, &st_prev, g, sizeof g);
    if (fmt == 0) {
        fprintf(f, "mdqd status on %s: the newest of %d message%s (%s)\n", channel, nstatus,
                nstatus == 1 ? "" : "s", when);
        fprintf(f,
                "  received %lld messages: %lld samples accepted into a calibration, %lld "
                "rejected, %lld decode errors\n",
                (long long)s->received, (long long)s->accepted, (long long)s->rejected,
                (long long)s->decode_errors);
        if (s->clock_valid)
            fprintf(f, "  clock offset %lld us (robot time = camera time + offset)",
                    (long long)s->clock_offset_us);
        else fputs("  clock offset: none yet (not estimated, not configured)", f);
        fprintf(f, "; %d calibration%s configured; %lld samples replayed from the journal\n",
                s->ncalibrations, s->ncalibrations == 1 ? "" : "s", (long long)s->journal_samples);
        fputs("  rejected by reason (totals since mdqd started; status_t counts the whole "
              "daemon, not per camera or group):\n",
              f);
        for (int i = 0; i < n; i++)
            fprintf(f, "    %-16s %lld\n", s->reasons[idx[i]], (long long)s->counts[idx[i]]);
        if (n == 0) fputs("    (none)\n", f);
        if (s->nreasons > n)
            fprintf(f, "    (%d other reason%s: 0)\n", s->nreasons - n,
                    s->nreasons - n == 1 ? "" : "s");
        if (nstatus > 1)
            fprintf(f, "  since the previous status message (%.1f s before): %s\n",
                    (double)(s->utime - st_prev.utime) * 1e-6, g[0] ? g : "no new rejections");
    } else if (fmt == 1) {
        fputs("{\n  \"channel\": ", f);
        res_json_string(f, channel);
        fprintf(f,
                ",\n  \"messages\": %d,\n  \"utime\": %lld,\n  \"time\": \"%s\",\n"
                "  \"received\": %lld,\n  \"accepted\": %lld,\n  \"rejected\": %lld,\n"
                "  \"decode_errors\": %lld,\n  \"journal_samples\": %lld,\n"
                "  \"clock_offset_us\": ",
                nstatus, (long long)s->utime, when, (long long)s->received, (long long)s->accepted,
                (long long)s->rejected, (long long)s->decode_errors, (long long)s->journal_samples);
        if (s->clock_valid) fprintf(f, "%lld", (long long)s->clock_offset_us);
        else fputs("null", f);
        fprintf(f,
                ",\n  \"calibrations_configured\": %d,\n  \"per_camera\": false,\n"
                "  \"reasons\": {",
                s->ncalibrations);
        for (int i = 0; i < s->nreasons; i++) {
            fputs(i ? ", " : "", f);
            res_json_string(f, s->reasons[i]);
            fprintf(f, ": %lld", (long long)s->counts[i]);
        }
        fputs("},\n  \"since_previous\": ", f);
        if (nstatus > 1) {
            fputs("{", f);
            for (int i = 0, k = 0; i < s->nreasons; i++) {
                int64_t d = s->counts[i] - count_of(&st_prev, s->reasons[i]);
                if (d <= 0) continue;
                fputs(k++ ? ", " : "", f);
                res_json_string(f, s->reasons[i]);
                fprintf(f, ": %lld", (long long)d);
            }
            fputs("}", f);
        } else {
            fputs("null", f);
        }
        fputs("\n}\n", f);
    } else {
        fprintf(f,
                "channel: \"%s\"\nmessages: %d\nutime: %lld\ntime: \"%s\"\nreceived: %lld\n"
                "accepted: %lld\nrejected: %lld\ndecode_errors: %lld\njournal_samples: %lld\n",
                channel, nstatus, (long long)s->utime, when, (long long)s->received,
                (long long)s->accepted, (long long)s->rejected, (long long)s->decode_errors,
                (long long)s->journal_samples);
        if (s->clock_valid) fprintf(f, "clock_offset_us: %lld\n", (long long)s->clock_offset_us);
        else fputs("clock_offset_us: null\n", f);
        fprintf(f, "calibrations_configured: %d\nper_camera: false\nreasons:\n", s->ncalibrations);
        for (int i = 0; i < s->nreasons; i++)
            fprintf(f, "  %s: %lld\n", s->reasons[i], (long long)s->counts[i]);
    }
    return ferror(f) ? -1 : 0;
}

/* ------------------------------------------------------ the view's model ---- */

typedef struct {
    char camera[MDQD_STRING_MAX], setup[32], status[32];
    int group, samples, have_cal, usable;
    int64_t utime;
    double dq[8], sig_rot, sig_trans, res_rot, res_trans;
    double hist_deg[EMIT_WATCH_SIGMA_HISTORY];
    int nhist, hist_samples;
    char guid_obs[48];
    int have_guid, have_axis;
    double axis[3];
    /* from guidance_t itself (take_guidance): its time and the next-station line */
    int have_guid_msg;
    int64_t guid_utime;
    char guid_next[200];
} wentry;

static wentry ent[MAX_ENTRIES];
static int nent, ncal_msgs, nbad_msgs, nsession_msgs;
static mdq_session_t session;
static int have_session;
static int dirty;

static wentry *find_entry(const char *camera, int group, int add)
{
    for (int i = 0; i < nent; i++)
        if (ent[i].group == group && !strcmp(ent[i].camera, camera)) return &ent[i];
    if (!add || nent >= MAX_ENTRIES) return NULL;
    wentry *e = &ent[nent++];
    memset(e, 0, sizeof *e);
    snprintf(e->camera, sizeof e->camera, "%s", camera);
    e->group = group;
    e->hist_samples = -1;
    return e;
}

void emit_watch_set_guidance(const char *camera, int group, const char *observability,
                             const double axis[3])
{
    wentry *e = find_entry(camera ? camera : "", group, 1);
    if (!e) return;
    e->have_guid = 1;
    snprintf(e->guid_obs, sizeof e->guid_obs, "%s", observability ? observability : "?");
    e->have_axis = axis && res_json_all_finite(axis, 3);
    if (e->have_axis) memcpy(e->axis, axis, sizeof e->axis);
    dirty = 1;
}

static int usable_status(const char *s)
{
    return !strcmp(s, "ok") || !strcmp(s, "weak");
}

static char guid_channel[MDQD_NAME_LEN] = "MDQ_GUIDANCE";

void emit_watch_guidance_channel(const char *channel)
{
    if (channel && *channel && strlen(channel) < sizeof guid_channel)
        snprintf(guid_channel, sizeof guid_channel, "%s", channel);
}

/* guidance_t: 1 taken (the newest per calibration sets its observability, axis and next
   line), 0 not a guidance_t */
static int take_guidance(const void *buf, int len)
{
    mdq_guidance_t m;
    if (len <= 0 || mdqd_wire_guidance(buf, len) != 0 ||
        mdq_guidance_t_decode(buf, 0, len, &m) != len)
        return 0;
    wentry *e = find_entry(m.camera, m.group, 1);
    if (e && (!e->have_guid_msg || e->guid_utime <= m.utime)) {
        char obs[48];
        const double *ax = m.rotate_axis;
        double n2 = ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2];
        int plan_done = !strcmp(m.next_source, "plan-complete"),
            has_next = !plan_done && strcmp(m.next_source, "none") &&
                       mdq_dq_check_unit(m.next_robot_dq) == MDQ_OK;
        if (isfinite(m.sigma_rotation_rad) && m.sigma_rotation_rad >= 0 &&
            isfinite(m.sigma_translation_mm))
            snprintf(obs, sizeof obs, "sigma %.4f deg %.3f mm",
                     m.sigma_rotation_rad * 57.29577951308232, m.sigma_translation_mm);
        else snprintf(obs, sizeof obs, "no estimate yet");
        emit_watch_set_guidance(m.camera, m.group, obs,
                                has_next && res_json_all_finite(ax, 3) && n2 > 0.5 ? ax : NULL);
        e->have_guid_msg = 1;
        e->guid_utime = m.utime;
        char plan[64] = "", after[64] = "";
        if (m.plan_stations > 0)
            snprintf(plan, sizeof plan, " (plan: %d of %d visited)", m.plan_visited,
                     m.plan_stations);
        if (isfinite(m.next_sigma_rotation_rad) && m.next_sigma_rotation_rad >= 0)
            snprintf(after, sizeof after, "; sigma after %.4f deg %.3f mm",
                     m.next_sigma_rotation_rad * 57.29577951308232, m.next_sigma_translation_mm);
        if (plan_done) {
            snprintf(e->guid_next, sizeof e->guid_next,
                     "  plan complete: %d of %d stations "
                     "visited",
                     m.plan_visited, m.plan_stations);
        } else if (has_next) {
            double c[8], t[3];
            mdq_dq_canonical(m.next_robot_dq, c);
            mdq_dq_translation(c, t);
            if (!strcmp(m.next_source, "plan"))
                snprintf(e->guid_next, sizeof e->guid_next,
                         "  next: plan station %d%s -> %.1f "
                         "%.1f %.1f mm%s",
                         m.next_station, plan, t[0], t[1], t[2], after);
            else
                snprintf(e->guid_next, sizeof e->guid_next,
                         "  next: %.32s, rotate %.0f deg -> "
                         "%.1f %.1f %.1f mm%s",
                         m.next_source, m.rotate_angle_rad * 57.29577951308232, t[0], t[1], t[2],
                         after);
        } else {
            snprintf(e->guid_next, sizeof e->guid_next, "  next: none yet%s", plan);
        }
    }
    mdq_guidance_t_decode_cleanup(&m);
    return 1;
}

static int take_calibration(const void *buf, int len)
{
    mdq_calibration_t m;
    if (mdqd_wire_calibration(buf, len) != 0 || mdq_calibration_t_decode(buf, 0, len, &m) != len)
        return 0;
    int has_pose = res_json_all_finite(m.dq, 8) && mdq_dq_check_unit(m.dq) == MDQ_OK;
    if (usable_status(m.status) && !has_pose) {
        mdq_calibration_t_decode_cleanup(&m);
        return -1; /* a calibration_t, but a usable status without a pose: bad */
    }
    wentry *e = find_entry(m.camera, m.group, 1);
    if (e && (!e->have_cal || e->utime <= m.utime)) {
        e->have_cal = 1;
        snprintf(e->setup, sizeof e->setup, "%s", m.setup);
        snprintf(e->status, sizeof e->status, "%s", m.status);
        e->utime = m.utime;
        e->usable = usable_status(m.status) && has_pose;
        memcpy(e->dq, m.dq, sizeof e->dq);
        e->sig_rot = m.sigma_rotation_rad;
        e->sig_trans = m.sigma_translation_mm;
        e->res_rot = m.residual_rotation_rad;
        e->res_trans = m.residual_translation_mm;
        /* one sigma per sample count: mdqd republishes an estimate without a new sample */
        if (m.samples != e->hist_samples && e->usable && isfinite(m.sigma_rotation_rad) &&
            m.sigma_rotation_rad >= 0) {
            if (e->nhist == EMIT_WATCH_SIGMA_HISTORY) {
                memmove(e->hist_deg, e->hist_deg + 1, sizeof e->hist_deg - sizeof e->hist_deg[0]);
                e->nhist--;
            }
            e->hist_deg[e->nhist++] = m.sigma_rotation_rad * 57.29577951308232;
            e->hist_samples = m.samples;
        }
        e->samples = m.samples;
    }
    mdq_calibration_t_decode_cleanup(&m);
    return 1;
}

static int take_session(const void *buf, int len)
{
    mdq_session_t m;
    if (mdq_session_t_decode(buf, 0, len, &m) != len) return 0;
    if (m.session >= 1 && (!have_session || m.utime >= session.utime)) {
        session = m;
        have_session = 1;
    }
    return 1;
}

static struct timespec last_msg_ts;

static void on_message(const lcm_recv_buf_t *rb, const char *ch, void *u)
{
    (void)ch;
    (void)u;
    int len = (int)rb->data_size, r;
    if ((r = take_calibration(rb->data, len)) != 0) {
        if (r > 0) ncal_msgs++;
        else nbad_msgs++;
    } else if (emit_status_take(rb->data, len)) {
    } else if (take_session(rb->data, len)) {
        nsession_msgs++;
    } else if (take_guidance(rb->data, len)) {
    } else {
        nbad_msgs++;
    }
    clock_gettime(CLOCK_MONOTONIC, &last_msg_ts);
    dirty = 1;
}

/* ----------------------------------------------------------- drawing ---- */

static char lines[MAX_LINES][LINE_LEN];
static int nlines;

static void addl(const char *fmt, ...)
{
    if (nlines >= MAX_LINES) return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(lines[nlines++], LINE_LEN, fmt, ap);
    va_end(ap);
}

static int is_camera(const wentry *e)
{
    return !strcmp(e->setup, "eye-to-hand") || !strcmp(e->setup, "eye-in-hand");
}

/* observability shown: the guidance's, else what the judged status decides */
static const char *observability(const wentry *e, char *out, size_t n)
{
    if (e->have_guid) return e->guid_obs;
    const char *s = e->status, *v = "?";
    if (!strcmp(s, "ok")) v = "observable";
    else if (!strcmp(s, "weak")) v = "weak";
    else if (!strcmp(s, "degenerate")) v = "NOT observable";
    else if (!strcmp(s, "too-few")) v = "unknown, too few";
    snprintf(out, n, "%s (status)", v);
    return out;
}

static const char *trend(const wentry *e)
{
    if (e->nhist < 2) return "";
    double a = e->hist_deg[0], b = e->hist_deg[e->nhist - 1];
    if (b < 0.95 * a) return "falling";
    if (b > 1.05 * a) return "RISING";
    return "steady";
}

static double since_s(const struct timespec *t)
{
    struct timespec now;
    clock_gettime(CLOCK_MONOTONIC, &now);
    return (double)(now.tv_sec - t->tv_sec) + 1e-9 * (double)(now.tv_nsec - t->tv_nsec);
}

/* The frame's mdqd status lines (MDQ_STATUS: counters, clock, rejections). */
static void frame_status(void)
{
    char now[16], buf[LINE_LEN];
    size_t k;
    if (nstatus == 0) {
        addl("mdqd status: none received yet on MDQ_STATUS (mdqd sends one a second)");
    } else {
        const wstatus *s = &st_new;
        addl("mdqd (daemon-wide, not per camera): received %lld, accepted %lld, rejected "
             "%lld, decode errors %lld",
             (long long)s->received, (long long)s->accepted, (long long)s->rejected,
             (long long)s->decode_errors);
        if (s->clock_valid)
            addl("  clock offset %lld us; %d calibrations configured; journal %lld samples",
                 (long long)s->clock_offset_us, s->ncalibrations, (long long)s->journal_samples);
        else
            addl("  clock offset: none yet; %d calibrations configured; journal %lld samples",
                 s->ncalibrations, (long long)s->journal_samples);
        int idx[MAX_REASONS], n = sorted_reasons(s, idx);
        k = 0;
        buf[0] = 0;
        for (int i = 0; i < n && k < sizeof buf; i++) {
            int w = snprintf(buf + k, sizeof buf - k, "%s%s %lld", i ? ", " : "",
                             s->reasons[idx[i]], (long long)s->counts[idx[i]]);
            if (w > 0) k += (size_t)w;
        }
        addl("  rejected by reason (totals): %s", n ? buf : "none");
        if (growth[0]) {
            local_time(growth_utime, "%H:%M:%S", now, sizeof now);
            addl("  last rejections (%s): %s", now, growth);
        } else {
            addl("  last rejections: none since the view started");
        }
    }
}

static void build_frame(const char *cal_channel, int log_ended)
{
    char now[16], buf[LINE_LEN], obs[64];
    nlines = 0;
    struct timespec rt;
    clock_gettime(CLOCK_REALTIME, &rt);
    local_time((int64_t)rt.tv_sec * 1000000, "%H:%M:%S", now, sizeof now);
    addl("mdq-emit --watch  %s + MDQ_STATUS + %s  %s  q or Ctrl-C: quit", cal_channel, guid_channel,
         now);
    if (have_session) {
        local_time(session.started_utime, "%Y-%m-%d %H:%M", buf, sizeof buf);
        addl("session %d (started %s, %lld samples resumed from the journal)", session.session, buf,
             (long long)session.journal_samples);
    }
    addl("%s", "");
    int ncam = 0;
    for (int i = 0; i < nent; i++) ncam += is_camera(&ent[i]) || !ent[i].have_cal;
    if (ncam == 0) addl("no calibration received yet on %s", cal_channel);
    else
        addl("%-12s %3s %-12s %-12s %7s  %-26s %s", "CAMERA", "GRP", "SETUP", "STATUS", "SAMPLES",
             "OBSERVABILITY", "SUGGESTED AXIS (robot)");
    for (int i = 0; i < nent; i++) {
        const wentry *e = &ent[i];
        if (e->have_cal && !is_camera(e)) continue;
        char axis[64] = "-";
        if (e->have_axis)
            snprintf(axis, sizeof axis, "%.2f %.2f %.2f", e->axis[0], e->axis[1], e->axis[2]);
        addl("%-12s %3d %-12s %-12s %7d  %-26s %s", e->camera, e->group,
             e->have_cal ? e->setup : "-", e->have_cal ? e->status : "-", e->samples,
             observability(e, obs, sizeof obs), axis);
        if (e->have_guid_msg) addl("%s", e->guid_next);
        if (!e->have_cal) continue;
        size_t k = (size_t)snprintf(buf, sizeof buf, "  sigma rot deg (oldest..newest):");
        for (int h = 0; h < e->nhist && k < sizeof buf; h++)
            k += (size_t)snprintf(buf + k, sizeof buf - k, " %.4f", e->hist_deg[h]);
        if (e->nhist == 0) snprintf(buf + k, sizeof buf - k, " none yet (no error bars)");
        else snprintf(buf + k, sizeof buf - k, "  %s", trend(e));
        addl("%s", buf);
        if (e->usable) {
            double c[8], t[3];
            mdq_dq_canonical(e->dq, c);
            mdq_dq_translation(c, t);
            k = (size_t)snprintf(buf, sizeof buf, "  %s translation mm: %.2f %.2f %.2f",
                                 !strcmp(e->setup, "eye-in-hand") ? "T_ee_cam" : "T_robot_cam",
                                 t[0], t[1], t[2]);
            if (e->sig_rot >= 0 && k < sizeof buf)
                k += (size_t)snprintf(buf + k, sizeof buf - k, "  sigma %.3g mm", e->sig_trans);
            if (e->res_rot >= 0 && k < sizeof buf)
                snprintf(buf + k, sizeof buf - k, "  residual %.3g rad %.3g mm", e->res_rot,
                         e->res_trans);
            addl("%s", buf);
        } else {
            addl("  no transform (%s)", e->status);
        }
        const emit_axis *ax = emit_axis_find(e->camera, e->group); /* four-axis: emit_axis.h */
        if (ax) {
            emit_axis_line(ax, buf, sizeof buf);
            addl("  %s", buf);
        }
    }
    int nrel = 0;
    size_t k = 0;
    buf[0] = 0;
    for (int i = 0; i < nent && k < sizeof buf; i++)
        if (ent[i].have_cal && !is_camera(&ent[i])) {
            int w = snprintf(buf + k, sizeof buf - k, "%s%s (%s)", nrel++ ? ", " : "",
                             ent[i].camera, ent[i].status);
            if (w > 0) k += (size_t)w;
        }
    if (nrel) addl("relations: %s", buf);
    int ndrift; /* mdqd --reference: drift_t (emit_drift.h) */
    const emit_drift *dr = emit_drift_entries(&ndrift, NULL);
    for (int i = 0; i < ndrift; i++) {
        emit_drift_line(&dr[i], buf, sizeof buf);
        addl("%s", buf);
    }
    addl("%s", "");
    frame_status();
    if (ncal_msgs + nstatus + nsession_msgs + nbad_msgs == 0)
        snprintf(buf, sizeof buf, "no message yet");
    else snprintf(buf, sizeof buf, "last message %.1f s ago", since_s(&last_msg_ts));
    addl("%s%s | %d calibration, %d status messages%s", log_ended ? "log ended | " : "", buf,
         ncal_msgs, nstatus, nbad_msgs ? "" : "");
    if (nbad_msgs) addl("%d messages not understood (bad or unknown type) dropped", nbad_msgs);
}

/* ---------------------------------------------------------- terminal ---- */

static volatile sig_atomic_t stop_sig, winch, tstp;
static struct termios saved_tio;
static int raw_on, alt_on;

static void on_stop(int s)
{
    stop_sig = s;
}
static void on_winch(int s)
{
    (void)s;
    winch = 1;
}
static void on_tstp(int s)
{
    (void)s;
    tstp = 1;
}

static void restore_terminal(void)
{
    if (alt_on) {
        fputs("\033[?25h\033[?1049l", stdout);
        fflush(stdout);
        alt_on = 0;
    }
    if (raw_on) {
        tcsetattr(STDIN_FILENO, TCSAFLUSH, &saved_tio);
        raw_on = 0;
    }
}

static void screen_size(int *rows, int *cols)
{
    struct winsize ws;
    *rows = 40;
    *cols = 100;
    if (ioctl(STDOUT_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_row > 0 && ws.ws_col > 0) {
        *rows = ws.ws_row;
        *cols = ws.ws_col;
    }
}

static void draw(int tty_out)
{
    if (!tty_out) {
        for (int i = 0; i < nlines; i++) printf("%s\n", lines[i]);
        putchar('\n');
        fflush(stdout);
        return;
    }
    int rows, cols;
    screen_size(&rows, &cols);
    if (winch) {
        fputs("\033[2J", stdout);
        winch = 0;
    }
    fputs("\033[H", stdout);
    for (int i = 0; i < nlines && i < rows; i++) {
        /* one screen line each: cut at the width (the view is ASCII) so nothing wraps */
        printf("%.*s\033[K%s", cols > 1 ? cols - 1 : 1, lines[i],
               i + 1 < nlines && i + 1 < rows ? "\n" : "");
    }
    fputs("\033[J", stdout);
    fflush(stdout);
}

/* 1: quit (q, Ctrl-C / Ctrl-D as bytes, or end of input), 0: go on */
static int read_keys(int timeout_ms)
{
    struct pollfd p = {STDIN_FILENO, POLLIN, 0};
    int r = poll(&p, 1, timeout_ms);
    if (r <= 0 || (p.revents & POLLNVAL)) {
        if (r > 0 || timeout_ms <= 0) return 0;
        return 0;
    }
    char b[64];
    ssize_t n = read(STDIN_FILENO, b, sizeof b);
    if (n == 0) return 1; /* end of input */
    if (n < 0) return errno == EINTR || errno == EAGAIN ? 0 : 1;
    for (ssize_t i = 0; i < n; i++)
        if (b[i] == 'q' || b[i] == 'Q' || b[i] == 3 || b[i] == 4) return 1;
    return 0;
}

/* non-canonical, no echo (stdin a tty), alternate screen (stdout a tty); 0 or -1 */
static int setup_terminal(int tty_in, int tty_out)
{
    if (tty_in) {
        struct termios t;
        if (tcgetattr(STDIN_FILENO, &saved_tio) != 0) {
            fprintf(stderr, "mdq-emit: --watch: cannot read the terminal settings\n");
            return -1;
        }
        t = saved_tio;
        t.c_lflag &= ~(tcflag_t)(ICANON | ECHO); /* ISIG stays: Ctrl-C is SIGINT */
        t.c_cc[VMIN] = 0;
        t.c_cc[VTIME] = 0;
        if (tcsetattr(STDIN_FILENO, TCSANOW, &t) != 0) {
            fprintf(stderr, "mdq-emit: --watch: cannot set the terminal mode\n");
            return -1;
        }
        raw_on = 1;
    }
    if (tty_out) {
        fputs("\033[?1049h\033[?25l\033[2J", stdout);
        fflush(stdout);
        alt_on = 1;
    }
    return 0;
}

/* Ctrl-Z: the shell gets its terminal back as it was; on fg the view takes it again */
static int suspend(int tty_in, int tty_out)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    tstp = 0;
    restore_terminal();
    sa.sa_handler = SIG_DFL;
    sigaction(SIGTSTP, &sa, NULL);
    raise(SIGTSTP); /* stopped here until SIGCONT */
    sa.sa_handler = on_tstp;
    sigaction(SIGTSTP, &sa, NULL);
    winch = 1; /* a full redraw */
    return setup_terminal(tty_in, tty_out);
}

int emit_watch_run(lcm_t *lcm, const char *cal_channel, int is_file)
{
    int tty_in = isatty(STDIN_FILENO), tty_out = isatty(STDOUT_FILENO);
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_stop;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGHUP, &sa, NULL);
    sigaction(SIGQUIT, &sa, NULL);
    sa.sa_handler = on_winch;
    sigaction(SIGWINCH, &sa, NULL);
    if (isatty(STDIN_FILENO) || isatty(STDOUT_FILENO)) {
        sa.sa_handler = on_tstp;
        sigaction(SIGTSTP, &sa, NULL);
    }
    sa.sa_handler = SIG_IGN;
    sigaction(SIGPIPE, &sa, NULL);
    atexit(restore_terminal);

    lcm_subscribe(lcm, cal_channel, on_message, NULL);
    if (strcmp(cal_channel, "MDQ_STATUS")) lcm_subscribe(lcm, "MDQ_STATUS", on_message, NULL);
    if (strcmp(cal_channel, "MDQ_SESSION")) lcm_subscribe(lcm, "MDQ_SESSION", on_message, NULL);
    if (strcmp(cal_channel, guid_channel) && strcmp(guid_channel, "MDQ_STATUS") &&
        strcmp(guid_channel, "MDQ_SESSION"))
        lcm_subscribe(lcm, guid_channel, on_message, NULL);
    emit_drift_subscribe(lcm);
    emit_axis_subscribe(lcm);

    if (setup_terminal(tty_in, tty_out) != 0) return 2;

    int rc = 0, quit = 0, lcm_done = 0;
    struct timespec last_draw = {0, 0};
    int drawn = 0;
    while (!stop_sig && !quit) {
        if (!lcm_done) {
            int r = lcm_handle_timeout(lcm, 50);
            if (r < 0) {
                if (is_file) {
                    lcm_done = 1;
                    dirty = 1;
                } else if (!stop_sig) {
                    rc = 1;
                    break;
                }
            }
            quit = read_keys(0);
        } else {
            quit = read_keys(200);
        }
        if (tstp && suspend(tty_in, tty_out) != 0) {
            rc = 2;
            break;
        }
        double dt = drawn ? since_s(&last_draw) : 1e9;
        if ((dirty && dt * 1000 >= (tty_out ? EMIT_WATCH_REFRESH_MS : 1000)) ||
            (tty_out && dt >= 1.0) || winch) {
            build_frame(cal_channel, lcm_done);
            draw(tty_out);
            if (ferror(stdout)) {
                rc = 1;
                break;
            }
            dirty = 0;
            drawn = 1;
            clock_gettime(CLOCK_MONOTONIC, &last_draw);
        }
    }
    int was_alt = alt_on;
    restore_terminal();
    /* the last view stays on the normal screen (or ends the plain-text stream) */
    build_frame(cal_channel, lcm_done);
    if (was_alt || dirty || !drawn) {
        for (int i = 0; i < nlines; i++) printf("%s\n", lines[i]);
    }
    fflush(stdout);
    if (rc == 1 && !ferror(stdout)) fprintf(stderr, "mdq-emit: --watch: LCM stopped receiving\n");
    else if (rc == 1) fprintf(stderr, "mdq-emit: --watch: cannot write the view\n");
    return rc;
}
