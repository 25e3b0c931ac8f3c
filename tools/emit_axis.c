/* emit_axis.c - mdq-emit's calibration_axis_t view (contract: emit_axis.h). */
#include "emit_axis.h"

#include <math.h>
#include <string.h>

#include "json.h"
#include "mdq_calibration_axis_t.h"
#include "wire.h"

#define MAX_AXIS 64
#define RAD_TO_DEG 57.29577951308232
#define AXIS_CHANNEL "MDQ_CALIBRATION_AXIS" /* mdqd's MDQD_AXIS_CHANNEL (calib_axis.h) */

static emit_axis entries[MAX_AXIS];
static emit_table table = {entries, sizeof entries[0], MAX_AXIS, 0};
static int nbad_axis;

/* what a message must hold to be shown: dof 4, strings that fit, a solved axis unit */
static int plausible(const mdq_calibration_axis_t *m)
{
    const double *a = m->rotation_axis;
    if (m->dof != 4 || strlen(m->setup) >= sizeof entries[0].setup ||
        strlen(m->unobservable) >= sizeof entries[0].unobservable ||
        strlen(m->fixed_by) >= sizeof entries[0].fixed_by ||
        strlen(m->fixed_component) >= sizeof entries[0].fixed_component)
        return 0;
    if (!m->solved) return 1;
    return res_json_all_finite(a, 3) && fabs(a[0] * a[0] + a[1] * a[1] + a[2] * a[2] - 1) < 1e-6;
}

int emit_axis_take(const void *buf, int len)
{
    mdq_calibration_axis_t m;
    /* the structure first (bounded strings, exact size), so the decode never fails half-way
       with its strings allocated */
    if (len <= 0 || mdqd_wire_calibration_axis(buf, len) != 0 ||
        mdq_calibration_axis_t_decode(buf, 0, len, &m) != len) {
        nbad_axis++;
        return 0;
    }
    int ok = plausible(&m);
    emit_axis *e = ok ? emit_table_take(&table, m.camera, m.group, m.utime) : NULL;
    nbad_axis += !ok;
    if (e) {
        snprintf(e->setup, sizeof e->setup, "%s", m.setup);
        snprintf(e->unobservable, sizeof e->unobservable, "%s", m.unobservable);
        snprintf(e->fixed_by, sizeof e->fixed_by, "%s", m.fixed_by);
        snprintf(e->fixed_component, sizeof e->fixed_component, "%s", m.fixed_component);
        e->solved = m.solved != 0;
        memcpy(e->rotation_axis, m.rotation_axis, sizeof e->rotation_axis);
        memcpy(e->tool_axis, m.tool_axis, sizeof e->tool_axis);
        e->rotation_axis_sigma_rad = m.rotation_axis_sigma_rad;
        e->fixed_value_mm = m.fixed_value_mm;
        e->fixed_sigma_mm = m.fixed_sigma_mm;
        e->x_axis_component_mm = m.x_axis_component_mm;
        e->y_axis_component_mm = m.y_axis_component_mm;
        e->touch_disagreement_mm = m.touch_disagreement_mm;
        e->touch_disagreement_sigma_mm = m.touch_disagreement_sigma_mm;
    }
    mdq_calibration_axis_t_decode_cleanup(&m);
    return ok;
}

static void handler(const lcm_recv_buf_t *rb, const char *ch, void *u)
{
    (void)ch;
    (void)u;
    emit_axis_take(rb->data, (int)rb->data_size);
}

void emit_axis_subscribe(lcm_t *lcm)
{
    lcm_subscribe(lcm, AXIS_CHANNEL, handler, NULL);
}

const emit_axis *emit_axis_find(const char *camera, int group)
{
    return emit_table_find(&table, camera, group);
}

int emit_axis_nbad(void)
{
    return nbad_axis;
}

void emit_axis_line(const emit_axis *e, char *buf, size_t n)
{
    const double *a = e->rotation_axis;
    int k;
    if (!e->solved) {
        snprintf(buf, n, "four-axis: no rotation axis estimated yet");
        return;
    }
    k = snprintf(buf, n, "four-axis: rotation axis [%.4f %.4f %.4f] (base frame", a[0], a[1], a[2]);
    if (k > 0 && (size_t)k < n && e->rotation_axis_sigma_rad >= 0)
        k += snprintf(buf + k, n - (size_t)k, ", sigma %.3g deg",
                      e->rotation_axis_sigma_rad * RAD_TO_DEG);
    if (k < 0 || (size_t)k >= n) return;
    if (e->fixed_by[0] && !strcmp(e->fixed_component, e->unobservable))
        snprintf(buf + k, n - (size_t)k, "); %s %.3f mm, fixed by %s", e->unobservable,
                 e->x_axis_component_mm, e->fixed_by);
    else if (e->fixed_by[0]) /* Y's component measured (fix-axis Y=, touch) */
        snprintf(buf + k, n - (size_t)k, "); %s %.3f mm, fixed by %s (%s %.3f mm)", e->unobservable,
                 e->x_axis_component_mm, e->fixed_by, e->fixed_component, e->fixed_value_mm);
    else snprintf(buf + k, n - (size_t)k, "); %s not fixed (a guess: partial)", e->unobservable);
}

/* the separator and the key of one member */
static void key(FILE *f, int yaml, const char *indent, const char *name)
{
    if (yaml) fprintf(f, "%s%s: ", indent, name);
    else {
        fprintf(f, ",\n%s", indent);
        res_json_string(f, name);
        fputs(": ", f);
    }
}

static void end(FILE *f, int yaml)
{
    if (yaml) fputc('\n', f);
}

static void num(FILE *f, int yaml, const char *indent, const char *name, double v, int known)
{
    key(f, yaml, indent, name);
    if (known && isfinite(v)) res_json_number(f, v);
    else fputs("null", f);
    end(f, yaml);
}

static void arr(FILE *f, int yaml, const char *indent, const char *name, const double *v, int known)
{
    key(f, yaml, indent, name);
    if (known && res_json_all_finite(v, 3)) res_json_array(f, v, 3);
    else fputs("null", f);
    end(f, yaml);
}

static void str(FILE *f, int yaml, const char *indent, const char *name, const char *v)
{
    key(f, yaml, indent, name);
    if (v[0]) res_json_string(f, v);
    else fputs("null", f);
    end(f, yaml);
}

void emit_axis_write_members(FILE *f, const emit_axis *e, int yaml, const char *indent)
{
    int s = e->solved, fixed = s && e->fixed_by[0], touch = s && e->touch_disagreement_mm >= 0;
    key(f, yaml, indent, "dof");
    fputs("4", f);
    end(f, yaml);
    arr(f, yaml, indent, "rotation_axis", e->rotation_axis, s);
    num(f, yaml, indent, "rotation_axis_sigma_deg", e->rotation_axis_sigma_rad * RAD_TO_DEG,
        s && e->rotation_axis_sigma_rad >= 0);
    arr(f, yaml, indent, "tool_axis", e->tool_axis, s);
    str(f, yaml, indent, "unobservable", e->unobservable);
    str(f, yaml, indent, "fixed_by", e->fixed_by);
    str(f, yaml, indent, "fixed_component", e->fixed_component);
    num(f, yaml, indent, "fixed_value_mm", e->fixed_value_mm, s);
    num(f, yaml, indent, "fixed_sigma_mm", e->fixed_sigma_mm, fixed && e->fixed_sigma_mm >= 0);
    num(f, yaml, indent, "x_axis_component_mm", e->x_axis_component_mm, s);
    num(f, yaml, indent, "y_axis_component_mm", e->y_axis_component_mm, s);
    num(f, yaml, indent, "touch_disagreement_mm", e->touch_disagreement_mm, touch);
    num(f, yaml, indent, "touch_disagreement_sigma_mm", e->touch_disagreement_sigma_mm, touch);
}
