/*
 * mdq-emit - print the final camera-to-robot dual quaternions published by mdqd.
 *
 * Reads MDQ_CALIBRATION (calibration_t) from a live LCM URL or a log file and keeps the
 * newest message per (camera, group). At the end (end of the log; --timeout seconds
 * without a message, --count messages or Ctrl-C when live) it prints every calibration
 * and the camera-to-camera transform q_ca1_ca2 (paper eq. 1, recomputed from the final
 * eye-to-hand estimates; pose of the second camera in the first) as text, --json or --yaml.
 * Relations mdqd published itself ("a->b" names, see drivers/mdqd/calib.c) are listed too.
 * Every entry names its transform (T_robot_cam / T_ee_cam, T_a_b for relations). A
 * calibration whose status is not ok or weak carries no transform: null in JSON / YAML,
 * "no estimate" in text. Exit 1 when no camera has a usable estimate.
 * The newest session_t on MDQ_SESSION (mdqd with --journal) is printed first in
 * text ("session 3 (started 2026-12-12 10:31, 24 samples resumed from the journal)", local
 * time) and as "session" in JSON / YAML (null for logs without one: no journal, older mdqd).
 * --watch (a live view) and the status_t report of --channel MDQ_STATUS: tools/emit_watch.h.
 * A four-axis calibration's calibration_axis_t (MDQ_CALIBRATION_AXIS) adds its rotation axis
 * and what fixed its height to every format (tools/emit_axis.h).
 * --format json|yaml|text is --json / --yaml / the text; --format ros2|easy_handeye|
 * easy_handeye2|urdf|fs100|matrix prints each usable camera's X through
 * drivers/result/format.h (the formatter mdq-calibrate uses).
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <lcm/lcm.h>

#include <mdq_calibration_t.h>
#include <mdq_session_t.h>
#include <mdq_guidance_t.h>

#include "emit_axis.h"
#include "emit_drift.h"
#include "emit_table.h"
#include <mdq_fs100_pose_t.h>

#include "emit_watch.h"
#include "format.h"
#include "json.h"
#include "mdq.h"
#include "mdqd.h"
#include "opt.h"

#define MAX_ENTRIES 64

typedef struct {
    emit_key key; /* camera, group, utime (emit_table.h) */
    char setup[MDQD_STRING_MAX], status[MDQD_STRING_MAX];
    int samples;
    double dq[8], sigma_rot, sigma_trans, res_rot, res_trans;
    int usable; /* status ok / weak with a unit dq: the transform may be used */
} entry;

static mdq_session_t session;
static int have_session, nbad_session;

static void session_handler(const lcm_recv_buf_t *rb, const char *ch, void *u)
{
    (void)ch;
    (void)u;
    mdq_session_t m;
    if (mdq_session_t_decode(rb->data, 0, (int)rb->data_size, &m) != (int)rb->data_size ||
        m.session < 1) {
        nbad_session++;
        return;
    }
    if (!have_session || m.utime >= session.utime) session = m;
    have_session = 1;
}

static void session_when(char out[32])
{
    time_t t = (time_t)(session.started_utime / 1000000);
    struct tm tm;
    if (!localtime_r(&t, &tm) || !strftime(out, 32, "%Y-%m-%d %H:%M", &tm))
        snprintf(out, 32, "@%lld us", (long long)session.started_utime);
}

static void print_session(FILE *f, int yaml)
{
    char when[32];
    if (!have_session) {
        fputs(yaml ? "session: null\n" : "  \"session\": null\n", f);
        return;
    }
    session_when(when);
    if (yaml)
        fprintf(f,
                "session:\n  session: %d\n  started: \"%s\"\n  started_utime: %lld\n"
                "  started_from_sample: %s\n  journal_samples: %lld\n"
                "  archived_session: %d\n  archived_samples: %lld\n",
                session.session, when, (long long)session.started_utime,
                session.started_from_sample ? "true" : "false", (long long)session.journal_samples,
                session.archived_session, (long long)session.archived_samples);
    else
        fprintf(f,
                "  \"session\": {\"session\": %d, \"started\": \"%s\", \"started_utime\": "
                "%lld, \"started_from_sample\": %s, \"journal_samples\": %lld, "
                "\"archived_session\": %d, \"archived_samples\": %lld}\n",
                session.session, when, (long long)session.started_utime,
                session.started_from_sample ? "true" : "false", (long long)session.journal_samples,
                session.archived_session, (long long)session.archived_samples);
}

/* guidance_t on MDQ_GUIDANCE (mdqd; --guidance-channel): the newest per
   (camera, group), after the calibrations in text and as "guidance" in JSON / YAML */
typedef struct {
    emit_key key; /* camera, group, utime (emit_table.h) */
    char setup[32], source[32];
    int samples, noise_estimated, plan_stations, plan_visited, next_station;
    double sig_rot, sig_trans, noise_rot, noise_trans, axis[3], angle, next[8], next_rot,
        next_trans;
} guide;
static guide guides[MAX_ENTRIES];
static emit_table guide_table = {guides, sizeof guides[0], MAX_ENTRIES, 0};
static int nbad_guide;

static void guidance_handler(const lcm_recv_buf_t *rb, const char *ch, void *u)
{
    (void)ch;
    (void)u;
    mdq_guidance_t m;
    if (mdqd_wire_guidance(rb->data, (int)rb->data_size) != 0 ||
        mdq_guidance_t_decode(rb->data, 0, (int)rb->data_size, &m) != (int)rb->data_size) {
        nbad_guide++;
        return;
    }
    guide *g = emit_table_take(&guide_table, m.camera, m.group, m.utime);
    if (g) {
        snprintf(g->setup, sizeof g->setup, "%s", m.setup);
        snprintf(g->source, sizeof g->source, "%s", m.next_source);
        g->samples = m.samples;
        g->noise_estimated = m.noise_estimated;
        g->noise_rot = m.noise_rotation_rad;
        g->noise_trans = m.noise_translation_mm;
        g->sig_rot = m.sigma_rotation_rad;
        g->sig_trans = m.sigma_translation_mm;
        memcpy(g->axis, m.rotate_axis, sizeof g->axis);
        g->angle = m.rotate_angle_rad;
        memcpy(g->next, m.next_robot_dq, sizeof g->next);
        g->next_rot = m.next_sigma_rotation_rad;
        g->next_trans = m.next_sigma_translation_mm;
        g->plan_stations = m.plan_stations;
        g->plan_visited = m.plan_visited;
        g->next_station = m.next_station;
    }
    mdq_guidance_t_decode_cleanup(&m);
}

static int has_next(const guide *g)
{
    return strcmp(g->source, "none") && strcmp(g->source, "plan-complete") &&
           mdq_dq_check_unit(g->next) == MDQ_OK;
}

static int has_axis(const guide *g)
{
    return res_json_all_finite(g->axis, 3) &&
           g->axis[0] * g->axis[0] + g->axis[1] * g->axis[1] + g->axis[2] * g->axis[2] > 0.5;
}

static void print_guides(void)
{
    for (int i = 0; i < guide_table.n; i++) {
        const guide *g = &guides[i];
        printf("guidance %s (group %d): %d samples, predicted sigma of X now ", g->key.camera,
               g->key.group, g->samples);
        if (g->sig_rot < 0) printf("unknown (no refined estimate yet)");
        else
            printf("%.4f deg, %.3f mm (%s noise)", g->sig_rot * 57.29577951308232, g->sig_trans,
                   g->noise_estimated ? "estimated" : "assumed");
        if (g->plan_stations > 0)
            printf("; plan %d of %d stations visited", g->plan_visited, g->plan_stations);
        if (!strcmp(g->source, "plan-complete")) {
            printf("; plan complete\n");
            continue;
        }
        if (!has_next(g)) {
            printf("; no next station\n");
            continue;
        }
        double t[3], q[4], e[3];
        mdq_dq_translation(g->next, t);
        mdq_dq_rotation(g->next, q);
        mdq_fs100_q_to_euler_deg(q, e);
        int four = emit_axis_find(g->key.camera, g->key.group) != NULL; /* emit_axis.h */
        if (strcmp(g->source, "plan") && four) { /* it can only turn the tool about its axis */
            printf("\n  next (%s): turn the tool %.0f deg about the rotation axis (%.2f %.2f "
                   "%.2f) through the board centre -> %.1f %.1f %.1f mm %.2f %.2f %.2f deg; "
                   "sigma after %.4f deg, %.3f mm\n",
                   g->source, g->angle * 57.29577951308232, g->axis[0], g->axis[1], g->axis[2],
                   t[0], t[1], t[2], e[0], e[1], e[2], g->next_rot * 57.29577951308232,
                   g->next_trans);
            continue;
        }
        if (strcmp(g->source, "plan")) {
            printf(
                "\n  next (%s): rotate %.0f deg about base (%.0f %.0f %.0f) through the board "
                "centre -> %.1f %.1f %.1f mm %.2f %.2f %.2f deg; sigma after %.4f deg, %.3f mm\n",
                g->source, g->angle * 57.29577951308232, g->axis[0], g->axis[1], g->axis[2], t[0],
                t[1], t[2], e[0], e[1], e[2], g->next_rot * 57.29577951308232, g->next_trans);
            continue;
        }
        printf("\n  next (plan): station %d -> %.1f %.1f %.1f mm %.2f %.2f %.2f deg",
               g->next_station, t[0], t[1], t[2], e[0], e[1], e[2]);
        if (has_axis(g))
            printf(" (%s %.0f deg about %s (%.2f %.2f %.2f) from the current pose)",
                   four ? "turn the tool" : "rotate", g->angle * 57.29577951308232,
                   four ? "the rotation axis" : "base", g->axis[0], g->axis[1], g->axis[2]);
        if (g->next_rot >= 0)
            printf("; sigma after %.4f deg, %.3f mm\n", g->next_rot * 57.29577951308232,
                   g->next_trans);
        else
            printf("; sigma after not predicted (no estimate yet, or the board is not in view "
                   "from any remaining station)\n");
    }
}

/* "guidance" in JSON (yaml 0) or YAML (1): every guidance_t field, -1 and all-zero as null */
static void print_guides_struct(FILE *f, int yaml)
{
    if (yaml) fputs(guide_table.n ? "guidance:\n" : "guidance: []\n", f);
    else fputs("  \"guidance\": [", f);
    for (int i = 0; i < guide_table.n; i++) {
        const guide *g = &guides[i];
        int nx = has_next(g), ax = nx && has_axis(g), sg = g->sig_rot >= 0,
            ns = nx && g->next_rot >= 0;
        double c[8], t[3], q[4], e[3];
        if (nx) {
            mdq_dq_canonical(g->next, c);
            mdq_dq_translation(c, t);
            mdq_dq_rotation(c, q);
            mdq_fs100_q_to_euler_deg(q, e);
        }
        const char *sep = yaml ? "\n    " : ", ", *kq = yaml ? "" : "\"";
#define KEY(name) fprintf(f, "%s%s%s%s: ", sep, kq, name, kq)
        if (yaml) fputs("  - camera: ", f);
        else fputs(i ? ",\n    {\"camera\": " : "\n    {\"camera\": ", f);
        res_json_string(f, g->key.camera);
        KEY("group");
        fprintf(f, "%d", g->key.group);
        KEY("setup");
        res_json_string(f, g->setup);
        KEY("utime");
        fprintf(f, "%lld", (long long)g->key.utime);
        KEY("samples");
        fprintf(f, "%d", g->samples);
        KEY("sigma_rotation_rad");
        if (sg) res_json_number(f, g->sig_rot);
        else fputs("null", f);
        KEY("sigma_translation_mm");
        if (sg) res_json_number(f, g->sig_trans);
        else fputs("null", f);
        KEY("noise_estimated");
        fputs(g->noise_estimated ? "true" : "false", f);
        KEY("noise_rotation_rad");
        res_json_number(f, g->noise_rot);
        KEY("noise_translation_mm");
        res_json_number(f, g->noise_trans);
        KEY("next_source");
        res_json_string(f, g->source);
        KEY("plan_stations");
        fprintf(f, "%d", g->plan_stations);
        KEY("plan_visited");
        fprintf(f, "%d", g->plan_visited);
        KEY("plan_complete");
        fputs(!strcmp(g->source, "plan-complete") ? "true" : "false", f);
        KEY("next_station");
        if (g->next_station > 0) fprintf(f, "%d", g->next_station);
        else fputs("null", f);
        KEY("next_robot_dq");
        if (nx) res_json_array(f, c, 8);
        else fputs("null", f);
        KEY("next_translation_mm");
        if (nx) res_json_array(f, t, 3);
        else fputs("null", f);
        KEY("next_pendant_deg");
        if (nx) res_json_array(f, e, 3);
        else fputs("null", f);
        KEY("rotate_axis");
        if (ax) res_json_array(f, g->axis, 3);
        else fputs("null", f);
        KEY("rotate_angle_rad");
        if (ax) res_json_number(f, g->angle);
        else fputs("null", f);
        KEY("next_sigma_rotation_rad");
        if (ns) res_json_number(f, g->next_rot);
        else fputs("null", f);
        KEY("next_sigma_translation_mm");
        if (ns) res_json_number(f, g->next_trans);
        else fputs("null", f);
#undef KEY
        fputs(yaml ? "\n" : "}", f);
    }
    if (!yaml) fputs(guide_table.n ? "\n  ],\n" : "],\n", f);
}

static int usable_status(const char *s)
{
    return !strcmp(s, "ok") || !strcmp(s, "weak");
}

static entry entries[MAX_ENTRIES];
static emit_table entry_table = {entries, sizeof entries[0], MAX_ENTRIES, 0};
static int nbad, nmsgs;
static volatile sig_atomic_t stop_flag;
static time_t last_msg;

static void on_signal(int s)
{
    (void)s;
    stop_flag = 1;
}

static void handler(const lcm_recv_buf_t *rb, const char *ch, void *u)
{
    (void)ch;
    (void)u;
    mdq_calibration_t m;
    nmsgs++;
    last_msg = time(NULL);
    if (mdqd_wire_calibration(rb->data, (int)rb->data_size) != 0 ||
        mdq_calibration_t_decode(rb->data, 0, (int)rb->data_size, &m) < 0) {
        if (emit_status_take(rb->data, (int)rb->data_size)) return; /* status_t: emit_watch.h */
        nbad++;
        return;
    }
    /* a usable status must come with a pose; any other status carries none (mdqd sends
       zeros) and its dq is ignored */
    int has_pose = res_json_all_finite(m.dq, 8) && mdq_dq_check_unit(m.dq) == MDQ_OK;
    int ok = !usable_status(m.status) || has_pose;
    if (ok) {
        entry *e = emit_table_take(&entry_table, m.camera, m.group, m.utime);
        if (e) {
            snprintf(e->setup, sizeof e->setup, "%s", m.setup);
            snprintf(e->status, sizeof e->status, "%s", m.status);
            e->samples = m.samples;
            memcpy(e->dq, m.dq, sizeof e->dq);
            e->usable = usable_status(m.status) && has_pose;
            e->sigma_rot = m.sigma_rotation_rad;
            e->sigma_trans = m.sigma_translation_mm;
            e->res_rot = m.residual_rotation_rad;
            e->res_trans = m.residual_translation_mm;
        }
    } else {
        nbad++;
    }
    mdq_calibration_t_decode_cleanup(&m);
}

static int is_camera(const entry *e)
{
    return !strcmp(e->setup, "eye-to-hand") || !strcmp(e->setup, "eye-in-hand");
}

typedef enum { TEXT, JSON, YAML } format;

/* The transform an entry is: X of a camera by its setup, T_a_b of a relation "a->b". */
static void transform_name(const entry *e, const char *name, char *out, size_t n)
{
    const char *arrow = strstr(name, "->");
    if (e && !strcmp(e->setup, "eye-to-hand")) snprintf(out, n, "T_robot_cam");
    else if (e && !strcmp(e->setup, "eye-in-hand")) snprintf(out, n, "T_ee_cam");
    else if (arrow) snprintf(out, n, "T_%.*s_%s", (int)(arrow - name), name, arrow + 2);
    else snprintf(out, n, "unknown");
}

static const char *y_name(const entry *e)
{
    if (e && !strcmp(e->setup, "eye-to-hand")) return "T_ee_target";
    if (e && !strcmp(e->setup, "eye-in-hand")) return "T_robot_target";
    return NULL;
}

/* A four-axis calibration's calibration_axis_t (emit_axis.h), or NULL (six-axis). */
static const emit_axis *axis_of(const entry *e)
{
    return e ? emit_axis_find(e->key.camera, e->key.group) : NULL;
}

/* Text: the "  four-axis: ..." line of a four-axis calibration; nothing for six-axis. */
static void print_axis_line(FILE *f, const entry *e)
{
    char line[512];
    const emit_axis *ax = axis_of(e);
    if (!ax) return;
    emit_axis_line(ax, line, sizeof line);
    fprintf(f, "  %s\n", line);
}

static void print_entry(FILE *f, format fmt, const entry *e, const double dq[8], const char *name,
                        int last)
{
    double t[3], c[8];
    char tr[2 * MDQD_STRING_MAX + 8];
    int use = !e || e->usable;
    const char *status = e ? e->status : "ok", *yn = y_name(e);
    transform_name(e, name, tr, sizeof tr);
    mdq_dq_canonical(dq, c);
    mdq_dq_translation(c, t);
    if (fmt == TEXT) {
        fprintf(f, "%s (group %d, %s): %s, %d samples\n", name, e ? e->key.group : 0,
                e ? e->setup : "camera-to-camera", status, e ? e->samples : 0);
        if (!use) {
            if (!strcmp(status, "too-few"))
                fprintf(f, "  no estimate yet (too-few: %d of 3 samples)\n", e->samples);
            else if (!strcmp(status, "partial")) /* judge_4dof.h */
                fputs("  no estimate (partial: a four-axis robot, one length along its rotation "
                      "axis not measured; set fix_axis or touch_mm for this camera in mdqd's "
                      "config; mdqd --result names the axis)\n",
                      f);
            else
                fprintf(f, "  no estimate (%s; see mdqd's --result or mdq-calibrate for why)\n",
                        status);
            print_axis_line(f, e);
            return;
        }
        fprintf(f,
                "  %s dual quaternion [w x y z | w' x' y' z']: %.9f %.9f %.9f %.9f | %.6f %.6f "
                "%.6f %.6f\n",
                tr, c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]);
        fprintf(f, "  translation mm: %.3f %.3f %.3f\n", t[0], t[1], t[2]);
        if (e && e->res_rot >= 0)
            fprintf(f, "  residual: %.3g rad, %.3g mm\n", e->res_rot, e->res_trans);
        if (e && e->sigma_rot >= 0)
            fprintf(f, "  sigma: %.3g rad (%.3g deg), %.3g mm\n", e->sigma_rot,
                    e->sigma_rot * 57.29577951308232, e->sigma_trans);
        else if (e) fputs("  sigma: none (no error bars for this estimate)\n", f);
        print_axis_line(f, e);
        return;
    }
    if (fmt == JSON) {
        fputs("    {\"camera\": ", f);
        res_json_string(f, name);
        fprintf(f, ", \"group\": %d, \"setup\": ", e ? e->key.group : 0);
        res_json_string(f, e ? e->setup : "camera-to-camera");
        fputs(", \"transform\": ", f);
        res_json_string(f, tr);
        fputs(", \"Y_transform\": ", f);
        if (yn) res_json_string(f, yn);
        else fputs("null", f);
        fputs(", \"status\": ", f);
        res_json_string(f, status);
        fprintf(f, ", \"samples\": %d,\n     \"dual_quaternion\": ", e ? e->samples : 0);
        if (use) res_json_array(f, c, 8);
        else fputs("null", f);
        fputs(", \"rotation_quaternion\": ", f);
        if (use) res_json_array(f, c, 4);
        else fputs("null", f);
        fputs(", \"translation_mm\": ", f);
        if (use) res_json_array(f, t, 3);
        else fputs("null", f);
        if (e) {
            int r = use && e->res_rot >= 0, sg = use && e->sigma_rot >= 0;
            fputs(",\n     \"residual_rotation_rad\": ", f);
            if (r) res_json_number(f, e->res_rot);
            else fputs("null", f);
            fputs(", \"residual_translation_mm\": ", f);
            if (r) res_json_number(f, e->res_trans);
            else fputs("null", f);
            fputs(", \"sigma_rotation_rad\": ", f);
            if (sg) res_json_number(f, e->sigma_rot);
            else fputs("null", f);
            fputs(", \"sigma_translation_mm\": ", f);
            if (sg) res_json_number(f, e->sigma_trans);
            else fputs("null", f);
            if (axis_of(e)) emit_axis_write_members(f, axis_of(e), 0, "     ");
        }
        fputs(last ? "}\n" : "},\n", f);
        return;
    }
    fprintf(f,
            "  - camera: \"%s\"\n    group: %d\n    setup: %s\n    transform: %s\n"
            "    Y_transform: %s\n    status: %s\n    samples: %d\n",
            name, e ? e->key.group : 0, e ? e->setup : "camera-to-camera", tr, yn ? yn : "null",
            status, e ? e->samples : 0);
    if (!use) {
        fputs("    dual_quaternion: null\n    translation_mm: null\n", f);
        if (e) fputs("    sigma_rotation_rad: null\n    sigma_translation_mm: null\n", f);
        if (axis_of(e)) emit_axis_write_members(f, axis_of(e), 1, "    ");
        return;
    }
    fprintf(f, "    dual_quaternion: [%.17g, %.17g, %.17g, %.17g, %.17g, %.17g, %.17g, %.17g]\n",
            c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]);
    fprintf(f, "    translation_mm: [%.17g, %.17g, %.17g]\n", t[0], t[1], t[2]);
    if (e && e->res_rot >= 0)
        fprintf(f, "    residual_rotation_rad: %.17g\n    residual_translation_mm: %.17g\n",
                e->res_rot, e->res_trans);
    if (e && e->sigma_rot >= 0)
        fprintf(f, "    sigma_rotation_rad: %.17g\n    sigma_translation_mm: %.17g\n", e->sigma_rot,
                e->sigma_trans);
    else if (e) fputs("    sigma_rotation_rad: null\n    sigma_translation_mm: null\n", f);
    if (axis_of(e)) emit_axis_write_members(f, axis_of(e), 1, "    ");
}

/* --csv: fs100_pose_t -> one robot CSV row each (mdq-calibrate --robot's input) */
static FILE *csv_out;
static int csv_group; /* 0 = every group */
static long csv_rows, csv_bad;

static void pose_handler(const lcm_recv_buf_t *rbuf, const char *chan, void *user)
{
    (void)chan;
    (void)user;
    mdq_fs100_pose_t m;
    if (mdq_fs100_pose_t_decode(rbuf->data, 0, (int)rbuf->data_size, &m) < 0) {
        csv_bad++;
        return;
    }
    nmsgs++;
    last_msg = time(NULL);
    mdq_fs100_pose p = {m.x_um, m.y_um, m.z_um, m.rx_e4deg, m.ry_e4deg, m.rz_e4deg};
    double x[8], q[4], t[3];
    if ((csv_group && m.group != csv_group) || m.frame != 16 || m.utime <= 0 ||
        mdq_fs100_to_dq(&p, x) != MDQ_OK || mdq_dq_translation(x, t) != MDQ_OK) {
        csv_bad++;
        return;
    }
    memcpy(q, x, sizeof q);
    fprintf(csv_out, "%lld,%d,%d,%.3f,%.3f,%.3f,%.12f,%.12f,%.12f,%.12f\n", (long long)m.utime,
            (int)m.group, (int)m.tool, t[0], t[1], t[2], q[0], q[1], q[2], q[3]);
    csv_rows++;
}

/* --format ros2|urdf|...: every usable camera through the shared formatter (format.h).
   child: --child-frame, else camera_link for one camera, the camera's name for several. */
static int print_formatted(res_fmt f, const char *parent, const char *child, int units_out_m)
{
    int ncam = 0, nout = 0;
    for (int i = 0; i < entry_table.n; i++) ncam += is_camera(&entries[i]);
    if (child && ncam > 1) {
        fprintf(stderr,
                "mdq-emit: --child-frame names one camera's frame but %d cameras have a "
                "calibration: leave it out (each camera's name is then its frame)\n",
                ncam);
        return -1;
    }
    for (int i = 0; i < entry_table.n; i++) {
        const entry *e = &entries[i];
        mdq_setup setup;
        char why[300], *text = NULL, src[MDQD_STRING_MAX + 32];
        if (!is_camera(e) || mdq_setup_parse(e->setup, &setup) != MDQ_OK) continue;
        if (!e->usable) {
            fprintf(stderr, "mdq-emit: camera %s: status %s: no --format %s output\n",
                    e->key.camera, e->status, res_fmt_name(f));
            continue;
        }
        res_fmt_result r;
        res_fmt_result_init(&r, setup, e->dq);
        if (parent) r.parent_frame = parent;
        r.child_frame = child ? child : ncam > 1 ? e->key.camera : r.child_frame;
        r.units_out_m = units_out_m;
        r.status = e->status;
        r.samples = e->samples;
        snprintf(src, sizeof src, "mdq-emit camera %.*s group %d", MDQD_STRING_MAX - 1,
                 e->key.camera, e->key.group);
        r.source = src;
        if (e->sigma_rot >= 0) {
            r.sigma_rotation_rad = e->sigma_rot;
            r.sigma_translation_mm = e->sigma_trans;
        }
        char four[512]; /* four-axis: the axis and what fixed the height (emit_axis.h) */
        if (axis_of(e)) {
            emit_axis_line(axis_of(e), four, sizeof four);
            r.note = four;
        }
        if (res_fmt_string(f, &r, &text, why, sizeof why) != 0) {
            fprintf(stderr, "mdq-emit: camera %s: %s\n", e->key.camera, why);
            continue;
        }
        if (nout++)
            fputs(f == RES_FMT_EASY_HANDEYE || f == RES_FMT_EASY_HANDEYE2 ? "---\n" : "\n", stdout);
        fputs(text, stdout);
        free(text);
    }
    return nout;
}

/* ------------------------------------------------------------------ options --------- */

typedef struct {
    const char *url, *logfile, *channel, *csv_path, *guidance_channel;
    int fmt;      /* format: --json / --yaml / --format json|yaml */
    res_fmt pfmt; /* --format */
    const char *parent, *child;
    int units_out_m; /* -1 not given, 0 mm, 1 m */
    double timeout;
    long count;
    int watch;
} emit_args;

static int opt_format(const opt *e, const char *v, char *why, size_t n)
{
    emit_args *a = e->dest;
    if (res_fmt_parse(v, &a->pfmt) != 0)
        return snprintf(why, n, "unknown --format '%s' (" RES_FMT_NAMES ")", v), 1;
    a->fmt = a->pfmt == RES_FMT_JSON ? JSON : a->pfmt == RES_FMT_YAML ? YAML : TEXT;
    return 0;
}

static int opt_frame(const opt *e, const char *v, char *why, size_t n)
{
    if (!res_fmt_frame_valid(v))
        return snprintf(why, n,
                        "bad --%s '%.64s' (1 to %d characters of A-Z a-z 0-9 _ /, "
                        "starting with a letter or _)",
                        e->name, v, RES_FMT_FRAME_MAX),
               1;
    *(const char **)e->dest = v;
    return 0;
}

static int opt_units_out(const opt *e, const char *v, char *why, size_t n)
{
    int m = !strcmp(v, "m") ? 1 : !strcmp(v, "mm") ? 0 : -2;
    if (m == -2) return snprintf(why, n, "unknown --units-out '%s' (mm or m)", v), 1;
    *(int *)e->dest = m;
    return 0;
}

static int opt_guidance_channel(const opt *e, const char *v, char *why, size_t n)
{
    if (!*v || strlen(v) >= MDQD_NAME_LEN)
        return snprintf(why, n, "--guidance-channel: 1 to %d characters", MDQD_NAME_LEN - 1), 1;
    *(const char **)e->dest = v;
    return 0;
}

static int opt_group(const opt *e, const char *v, char *why, size_t n)
{
    char *end;
    int g = (int)strtol(v, &end, 10);
    (void)e;
    if (*end || g < 1 || g > 32) return snprintf(why, n, "--group must be 1 to 32"), 1;
    csv_group = g;
    return 0;
}

static int opt_timeout(const opt *e, const char *v, char *why, size_t n)
{
    char *end;
    double t = strtod(v, &end);
    if (*end || !(t > 0) || t > 1e6) return snprintf(why, n, "--timeout must be seconds > 0"), 1;
    *(double *)e->dest = t;
    return 0;
}

static int opt_count(const opt *e, const char *v, char *why, size_t n)
{
    char *end;
    long c = strtol(v, &end, 10);
    if (*end || c < 1) return snprintf(why, n, "--count must be >= 1"), 1;
    *(long *)e->dest = c;
    return 0;
}

#define NL "\n                " /* a new line of the synopsis, under "mdq-emit" */

static const char emit_tail[] =
    "  --format: json / yaml / text as --json / --yaml / the default text; the others print\n"
    "  each usable camera's X ready to paste (mdq-calibrate --help; child frame camera_link,\n"
    "  or the camera's name when there are several cameras)\n"
    "  --watch: a live view (per camera: samples, status, sigma trend, observability,\n"
    "  rejections from MDQ_STATUS), refreshed in place until q or Ctrl-C (or EOF of a\n"
    "  non-tty stdin); --timeout / --count do not apply. --channel MDQ_STATUS (any channel\n"
    "  carrying status_t): mdqd's counters, every rejection reason with its count.\n"
    "  --csv FILE: record fs100_pose_t (channel FS100_POSE unless --channel) as a robot CSV\n"
    "  (stamp_us,group,tool,robot_x..z mm,robot_qw..qz: T_robot_ee of the tool's TCP) for\n"
    "  mdq-calibrate --robot; --group N keeps one group; frame != 16 rows are dropped.\n"
    "  --guidance-channel NAME: mdqd's guidance_t (default MDQ_GUIDANCE; mdqd --channel\n"
    "  guidance=NAME): printed after the calibrations, \"guidance\" in --json / --yaml, the\n"
    "  observability and axis columns of --watch.\n"
    "  LOGFILE: an LCM log (read to its end). Live: stop after S seconds without a message\n"
    "  (default 10), after N messages, or on Ctrl-C.\n";

/* 0 = run, 1 = help printed, 2 = usage error printed. */
static int parse_args(int argc, char **argv, emit_args *a)
{
    memset(a, 0, sizeof *a);
    a->guidance_channel = "MDQ_GUIDANCE";
    a->fmt = TEXT;
    a->pfmt = RES_FMT_TEXT;
    a->units_out_m = -1;
    a->timeout = 10;
    const opt table[] = {
        {.name = "lcm-url",
         .kind = OPT_STRING,
         .dest = &a->url,
         .help = "[--lcm-url URL | LOGFILE] "},
        {.name = "channel", .kind = OPT_STRING, .dest = &a->channel, .help = "[--channel NAME] "},
        {.name = "json",
         .kind = OPT_FLAG,
         .dest = &a->fmt,
         .lo = JSON,
         .help = "[--json | --yaml]" NL},
        {.name = "yaml", .kind = OPT_FLAG, .dest = &a->fmt, .lo = YAML},
        {.name = "timeout",
         .kind = OPT_CUSTOM,
         .dest = &a->timeout,
         .fn = opt_timeout,
         .help = "[--timeout S] "},
        {.name = "count",
         .kind = OPT_CUSTOM,
         .dest = &a->count,
         .fn = opt_count,
         .help = "[--count N] "},
        {.name = "csv",
         .kind = OPT_STRING,
         .dest = &a->csv_path,
         .help = "[--csv FILE [--group N]] "},
        {.name = "group", .kind = OPT_CUSTOM, .fn = opt_group},
        {.name = "watch", .kind = OPT_FLAG, .dest = &a->watch, .help = "[--watch]" NL},
        {.name = "guidance-channel",
         .kind = OPT_CUSTOM,
         .dest = &a->guidance_channel,
         .fn = opt_guidance_channel,
         .help = "[--guidance-channel NAME]" NL},
        {.name = "format",
         .kind = OPT_CUSTOM,
         .dest = a,
         .fn = opt_format,
         .help = "[--format " RES_FMT_NAMES "]" NL},
        {.name = "parent-frame",
         .kind = OPT_CUSTOM,
         .dest = &a->parent,
         .fn = opt_frame,
         .help = "[--parent-frame NAME] "},
        {.name = "child-frame",
         .kind = OPT_CUSTOM,
         .dest = &a->child,
         .fn = opt_frame,
         .help = "[--child-frame NAME] "},
        {.name = "units-out",
         .kind = OPT_CUSTOM,
         .dest = &a->units_out_m,
         .fn = opt_units_out,
         .help = "[--units-out mm|m]\n"},
        {.name = "help", .short_name = 'h', .kind = OPT_HELP},
        OPT_END};
    const opt logfile = {.name = "LOGFILE", .kind = OPT_STRING, .dest = &a->logfile};
    const opt_table t = {"usage: mdq-emit ",      table,   0, emit_tail,
                         OPT_UNKNOWN_NEEDS_VALUE, &logfile};
    opt_error e;
    switch (opt_parse(&t, argc, argv, NULL, &e)) {
    case OPT_OK: return 0;
    case OPT_HELP_REQUESTED: opt_usage(&t, stdout); return 1;
    case OPT_E_NO_VALUE:
        fprintf(stderr, "mdq-emit: %s needs a value (see --help)\n", e.arg);
        return 2;
    case OPT_E_BAD_VALUE: fprintf(stderr, "mdq-emit: %s\n", e.why); return 2;
    default: fprintf(stderr, "mdq-emit: unknown option %s (see --help)\n", e.arg); return 2;
    }
}
#undef NL

/* The options that only make sense together; 0 or 2 (line printed). */
static int check_args(emit_args *a)
{
    if (a->watch && (a->csv_path || a->fmt != TEXT || a->pfmt != RES_FMT_TEXT)) {
        fprintf(
            stderr,
            "mdq-emit: --watch is a terminal view: not with --csv, --json, --yaml or --format\n");
        return 2;
    }
    if (a->units_out_m >= 0 && a->pfmt != RES_FMT_MATRIX) {
        fprintf(stderr, "mdq-emit: --units-out applies to --format matrix\n");
        return 2;
    }
    if (!a->channel) a->channel = a->csv_path ? "FS100_POSE" : "MDQ_CALIBRATION";
    return 0;
}

/* ------------------------------------------------------------------ receiving ------- */

/* --csv: the output file and its header; 0 or 2. */
static int open_csv(const char *path)
{
    csv_out = strcmp(path, "-") ? fopen(path, "w") : stdout;
    if (!csv_out) {
        fprintf(stderr, "mdq-emit: %s: cannot open for writing\n", path);
        return 2;
    }
    fputs("stamp_us,group,tool,robot_x,robot_y,robot_z,robot_qw,robot_qx,robot_qy,robot_qz\n",
          csv_out);
    return 0;
}

/* LOGFILE as a file:// URL in buf (a->url then points to it); 0 or 2. */
static int log_url(emit_args *a, char *buf, size_t n)
{
    FILE *f = fopen(a->logfile, "rb");
    if (!f) {
        fprintf(stderr, "mdq-emit: %s: cannot open log\n", a->logfile);
        return 2;
    }
    fclose(f);
    if (strlen(a->logfile) > MDQD_PATH_LEN || strchr(a->logfile, '?')) {
        fprintf(stderr, "mdq-emit: %s: unusable log path\n", a->logfile);
        return 2;
    }
    snprintf(buf, n, "file://%s?speed=0", a->logfile);
    a->url = buf;
    return 0;
}

/* Subscribes and handles messages until the log ends, --count, --timeout or a signal. */
static void receive(lcm_t *lcm, const emit_args *a, int is_file)
{
    lcm_subscribe(lcm, a->channel, a->csv_path ? pose_handler : handler, NULL);
    if (!a->csv_path) lcm_subscribe(lcm, "MDQ_SESSION", session_handler, NULL);
    if (!a->csv_path && strcmp(a->guidance_channel, a->channel))
        lcm_subscribe(lcm, a->guidance_channel, guidance_handler, NULL);
    if (!a->csv_path) emit_drift_subscribe(lcm); /* MDQ_DRIFT (emit_drift.h) */
    if (!a->csv_path) emit_axis_subscribe(lcm);  /* MDQ_CALIBRATION_AXIS (emit_axis.h) */
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    last_msg = time(NULL);
    while (!stop_flag) {
        int r = lcm_handle_timeout(lcm, is_file ? 1000 : 100);
        if (r < 0) break;
        if (a->count && nmsgs >= a->count) break;
        if (!is_file && difftime(time(NULL), last_msg) >= a->timeout) break;
    }
}

/* --csv: closes the file, prints the count; the exit code. */
static int finish_csv(const char *path)
{
    int bad = ferror(csv_out);
    if ((csv_out == stdout ? fflush(csv_out) : fclose(csv_out)) != 0) bad = 1;
    fprintf(stderr,
            "mdq-emit: %ld robot poses -> %s (%ld dropped: bad, other group or "
            "frame)\n",
            csv_rows, path, csv_bad);
    if (bad) {
        fprintf(stderr, "mdq-emit: %s: write error\n", path);
        return 1;
    }
    return csv_rows > 0 ? 0 : 1;
}

/* ------------------------------------------------------------------ printing -------- */

/* eq. (1) from the final eye-to-hand estimates (first pair of distinct cameras) into c2c,
   its name into name ("" when there is none). */
static void find_cam_to_cam(double c2c[8], char *name, size_t n)
{
    name[0] = 0;
    for (int a = 0; a < entry_table.n && !name[0]; a++)
        for (int b = a + 1; b < entry_table.n && !name[0]; b++) {
            const entry *ea = &entries[a], *eb = &entries[b];
            if (!strcmp(ea->setup, "eye-to-hand") && !strcmp(eb->setup, "eye-to-hand") &&
                ea->usable && eb->usable && strcmp(ea->key.camera, eb->key.camera) &&
                mdq_he_cam_to_cam(ea->dq, eb->dq, c2c) == MDQ_OK)
                snprintf(name, n, "%.*s->%.*s", MDQD_STRING_MAX - 1, ea->key.camera,
                         MDQD_STRING_MAX - 1, eb->key.camera);
        }
}

/* The session line (text) and the calibrations and relations in fmt on stdout. */
static void print_calibrations(format fmt, int ncal)
{
    double c2c[8];
    char c2c_name[2 * MDQD_STRING_MAX + 4];
    find_cam_to_cam(c2c, c2c_name, sizeof c2c_name);
    if (fmt == TEXT && have_session) {
        char when[32];
        session_when(when);
        printf("session %d (started %s%s, %lld samples resumed from the journal", session.session,
               when, session.started_from_sample ? " at its first sample" : "",
               (long long)session.journal_samples);
        if (session.archived_session)
            printf("; session %d archived with %lld samples", session.archived_session,
                   (long long)session.archived_samples);
        printf(")\n\n");
    }
    if (fmt == JSON) fputs("{\n  \"calibrations\": [\n", stdout);
    if (fmt == YAML) fputs("calibrations:\n", stdout);
    int k = 0;
    for (int i = 0; i < entry_table.n; i++)
        if (is_camera(&entries[i]))
            print_entry(stdout, fmt, &entries[i], entries[i].dq, entries[i].key.camera,
                        ++k == ncal);
    if (fmt == JSON) fputs("  ],\n  \"relations\": [\n", stdout);
    if (fmt == YAML) fputs("relations:\n", stdout);
    if (fmt == TEXT) fputs("\n", stdout);
    int nrel = 0, printed = 0;
    for (int i = 0; i < entry_table.n; i++)
        nrel += !is_camera(&entries[i]) && strcmp(entries[i].key.camera, c2c_name);
    if (c2c_name[0]) print_entry(stdout, fmt, NULL, c2c, c2c_name, nrel == 0);
    for (int i = 0; i < entry_table.n; i++)
        if (!is_camera(&entries[i]) && strcmp(entries[i].key.camera, c2c_name))
            print_entry(stdout, fmt, &entries[i], entries[i].dq, entries[i].key.camera,
                        ++printed == nrel);
}

/* Everything received, in the chosen format; the exit code. */
static int print_results(const emit_args *a)
{
    format fmt = (format)a->fmt;
    int ncal = 0;
    for (int i = 0; i < entry_table.n; i++) ncal += is_camera(&entries[i]);
    if (ncal == 0 && emit_status_count() > 0) /* --channel MDQ_STATUS: the counters */
        return emit_status_print(stdout, fmt == JSON ? 1 : fmt == YAML ? 2 : 0, a->channel) ? 1 : 0;
    if (ncal == 0) {
        fprintf(stderr, "mdq-emit: no calibration received on %s (%d messages, %d bad)\n",
                a->channel, nmsgs, nbad);
        return 1;
    }
    if (a->pfmt > RES_FMT_TEXT) { /* a format a cell pastes: usable cameras only */
        int nout = print_formatted(a->pfmt, a->parent, a->child, a->units_out_m > 0);
        if (nout < 0) return 2;
        if (nbad) fprintf(stderr, "mdq-emit: %d bad messages dropped\n", nbad);
        return nout > 0 ? 0 : 1;
    }
    print_calibrations(fmt, ncal);
    if (fmt == TEXT && guide_table.n) {
        fputs("\n", stdout);
        print_guides();
    }
    if (fmt == TEXT) emit_drift_print_text(stdout);
    if (fmt == JSON) {
        fputs("  ],\n", stdout);
        print_guides_struct(stdout, 0);
        emit_drift_print_struct(stdout, 0);
        print_session(stdout, 0);
        fputs("}\n", stdout);
    }
    if (fmt == YAML) {
        print_guides_struct(stdout, 1);
        emit_drift_print_struct(stdout, 1);
        print_session(stdout, 1);
    }
    if (nbad) fprintf(stderr, "mdq-emit: %d bad messages dropped\n", nbad);
    if (nbad_guide) fprintf(stderr, "mdq-emit: %d bad guidance messages dropped\n", nbad_guide);
    if (nbad_session) fprintf(stderr, "mdq-emit: %d bad session messages dropped\n", nbad_session);
    if (emit_axis_nbad())
        fprintf(stderr, "mdq-emit: %d bad calibration_axis_t messages dropped\n", emit_axis_nbad());
    int nuse = 0;
    for (int i = 0; i < entry_table.n; i++) nuse += is_camera(&entries[i]) && entries[i].usable;
    if (nuse == 0) {
        fprintf(stderr,
                "mdq-emit: no usable estimate for any camera (%d calibration%s, none "
                "ok or weak)\n",
                ncal, ncal == 1 ? "" : "s");
        return 1;
    }
    return 0;
}

int main(int argc, char **argv)
{
    emit_args a;
    char buf[MDQD_PATH_LEN + 32];
    int rc = parse_args(argc, argv, &a);
    if (rc) return rc == 1 ? 0 : rc;
    if ((rc = check_args(&a)) || (a.csv_path && (rc = open_csv(a.csv_path))) ||
        (a.logfile && (rc = log_url(&a, buf, sizeof buf))))
        return rc;
    int is_file = a.url && !strncmp(a.url, "file://", 7);
    lcm_t *lcm = lcm_create(a.url);
    if (!lcm) {
        fprintf(stderr, "mdq-emit: cannot open LCM %s\n", a.url ? a.url : "(default)");
        return 2;
    }
    if (a.watch) {
        emit_watch_guidance_channel(a.guidance_channel);
        rc = emit_watch_run(lcm, a.channel, is_file);
        lcm_destroy(lcm);
        return rc;
    }
    receive(lcm, &a, is_file);
    lcm_destroy(lcm);
    return a.csv_path ? finish_csv(a.csv_path) : print_results(&a);
}
