/* judge_4dof.c - the judge's four-axis part (contract: judge_4dof.h). */
#include "judge_4dof.h"

#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "json.h"

#define RAD_TO_DEG (180.0 / 3.14159265358979323846)

static void say(res_judgement *j, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(j->message, sizeof j->message, fmt, ap);
    va_end(ap);
}

static int gauge_given(const res_judge_options *o)
{
    return o->gauge.fix != MDQ_REFINE_FIX_NONE;
}

static const char *fix_option(const res_judge_options *o)
{
    return o->gauge.fix == MDQ_REFINE_FIX_TOUCH ? "--touch" : "--fix-axis";
}

#define GAUGE_MAX_MM 1e6 /* a length in a cell: parsed values beyond are refused */

/* A finite number |v| <= GAUGE_MAX_MM at *p (leading spaces skipped); *p past it. */
static int parse_len(const char **p, double *v)
{
    char *end;
    while (**p == ' ' || **p == '\t') (*p)++;
    if (!**p) return -1;
    *v = strtod(*p, &end);
    if (end == *p || !isfinite(*v) || fabs(*v) > GAUGE_MAX_MM) return -1;
    *p = end;
    return 0;
}

int res_4dof_parse_fix(const char *v, mdq_refine_gauge *g, char *why, size_t n)
{
    if (!v) v = "";
    const char *p = v;
    double x = 0.0;
    int ok = (v[0] == 'X' || v[0] == 'Y') && v[1] == '=' && (p = v + 2, parse_len(&p, &x) == 0);
    while (ok && (*p == ' ' || *p == '\t')) p++;
    if (!ok || *p) {
        snprintf(why, n,
                 "'%.40s' is not X=MM or Y=MM (X's or Y's translation along its "
                 "signed axis, mm, as the partial result names it)",
                 v);
        return -1;
    }
    g->fix = v[0] == 'X' ? MDQ_REFINE_FIX_X_AXIS : MDQ_REFINE_FIX_Y_AXIS;
    g->value = x;
    return 0;
}

int res_4dof_parse_touch(const char *v, mdq_refine_gauge *g, char *why, size_t n)
{
    if (!v) v = "";
    const char *p = v;
    double t[3] = {0.0, 0.0, 0.0};
    int ok = 1;
    for (int k = 0; k < 3 && ok; k++) {
        if (k) {
            while (*p == ' ' || *p == '\t') p++;
            if (*p == ',') p++;
        }
        ok = parse_len(&p, &t[k]) == 0;
    }
    while (ok && (*p == ' ' || *p == '\t')) p++;
    if (!ok || *p) {
        snprintf(why, n,
                 "'%.40s' is not \"x y z\" (the TCP in the robot base frame, mm, touching "
                 "the board origin)",
                 v);
        return -1;
    }
    g->fix = MDQ_REFINE_FIX_TOUCH;
    memcpy(g->touch, t, sizeof t);
    return 0;
}

int res_4dof_applies(const res_judge_options *o, const mdq_refine_result *rr)
{
    return o->dof == 4 || (o->dof == 0 && rr->dof == 4);
}

/* The tool axis R_ee^T a of stored sample 0 (the same at every station of a four-axis
   robot), into out; zero without samples. */
static void tool_axis(const mdq_refine_buffer *buf, const double a[3], double out[3])
{
    double q[4], v[3];
    out[0] = out[1] = out[2] = 0.0;
    if (!buf || buf->n < 1 || mdq_dq_rotation(buf->samples[0].T_robot_ee, q) != MDQ_OK) return;
    double qc[4] = {q[0], -q[1], -q[2], -q[3]}; /* R_ee^T */
    if (mdq_q_rotate(qc, a, v) != MDQ_OK) return;
    memcpy(out, v, sizeof v);
}

void res_4dof_solve(const res_judge_options *o, const mdq_refine_buffer *buf,
                    const mdq_refine_options *ropt, mdq_refine_detail *detail, res_judgement *j)
{
    const mdq_refine_gauge *g = gauge_given(o) ? &o->gauge : NULL;
    j->four_axis = 1;
    j->refine_status = mdq_refine_solve_4dof(buf, ropt, g, &j->rr, detail);
    tool_axis(buf, j->rr.rotation_axis, j->tool_axis);
}

/* "X translation along rotation_axis" / "... along the tool axis": the unobservable
   component of X (xside 1) or of Y (xside 0) in o's setup. */
static const char *component_name(const res_judge_options *o, int xside)
{
    int eih = o->setup == MDQ_EYE_IN_HAND;
    if (xside)
        return eih ? "X translation along the tool axis" : "X translation along rotation_axis";
    return eih ? "Y translation along rotation_axis" : "Y translation along the tool axis";
}

/* --method mdq: the closed form has no four-axis model; 1 when refused. */
static int closed_form_verdict(const res_judge_options *o, const mdq_refine_buffer *buf,
                               mdq_refine_detail *detail, res_judgement *j)
{
    if (o->refined) return 0;
    if (o->dof == 4 || gauge_given(o)) {
        j->status = RES_JUDGE_FAILED;
        j->have_x = 0;
        say(j, "the closed form (--method mdq) has no four-axis model: use --method refined "
               "(the default) with --dof 4, --fix-axis or --touch");
        return 1;
    }
    if (j->he_status != MDQ_E_DEGENERATE || !buf || buf->n < 3 || !detail) return 0;
    mdq_refine_options ropt;
    mdq_refine_options_default(&ropt);
    mdq_refine_result rr;
    (void)mdq_refine_solve(buf, &ropt, &rr, detail); /* only its dof and axis are read */
    if (rr.dof != 4) return 0;
    j->status = RES_JUDGE_DEGENERATE;
    j->have_x = 0;
    say(j,
        "every rotation is about one axis [%.3f %.3f %.3f] (robot base frame): a four-axis "
        "robot; the closed form (--method mdq) cannot solve it: use --method refined (the "
        "default), which solves the four-axis model",
        rr.rotation_axis[0], rr.rotation_axis[1], rr.rotation_axis[2]);
    return 1;
}

/* A measurement on six-axis data, --touch eye-to-hand; 1 when refused. */
static int gauge_verdict(const res_judge_options *o, res_judgement *j)
{
    if (!gauge_given(o)) return 0;
    if (o->gauge.fix == MDQ_REFINE_FIX_TOUCH && o->setup != MDQ_EYE_IN_HAND) {
        j->status = RES_JUDGE_FAILED;
        j->have_x = 0;
        say(j, "--touch is for eye-in-hand (a board fixed in the cell, its origin touched "
               "with the tool); eye-to-hand, measure a length and pass --fix-axis X=MM or Y=MM");
        return 1;
    }
    if (j->four_axis) return 0;
    j->status = RES_JUDGE_FAILED;
    j->have_x = 0; /* refused: no transform */
    say(j,
        "%s given, but the robot rotations are about more than one axis (six-axis data: "
        "every component of X is observable, nothing to fix): drop %s, or pass --dof 4 if "
        "the robot has four axes",
        fix_option(o), fix_option(o));
    return 1;
}

/* The four-axis solve found no X; 1 when set. */
static int no_x_verdict(res_judgement *j)
{
    if (j->refine_status == MDQ_OK) return 0;
    const double *a = j->rr.rotation_axis;
    if (j->refine_status == MDQ_E_DEGENERATE) {
        j->status = RES_JUDGE_DEGENERATE;
        say(j,
            "four-axis robot (every rotation about [%.3f %.3f %.3f], base frame), but the "
            "stations do not determine the observable part (%s): vary the tool angle and "
            "move across the axis between stations",
            a[0], a[1], a[2], j->rr.message && j->rr.message[0] ? j->rr.message : "degenerate");
    } else {
        j->status = RES_JUDGE_FAILED;
        say(j, "four-axis solve failed (%s): %s", mdq_status_name(j->refine_status),
            mdq_status_str(j->refine_status));
    }
    return 1;
}

/* The axes of the two halves disagree, or the measurement is absurd; 1 when set. */
static int model_verdict(const res_judge_options *o, res_judgement *j)
{
    const mdq_refine_result *rr = &j->rr;
    double h = rr->axis_halves_rad * RAD_TO_DEG, hs = rr->axis_halves_sigma_rad * RAD_TO_DEG;
    if (isfinite(h) && h > RES_4DOF_HALVES_MIN_DEG && h > RES_4DOF_HALVES_SIGMAS * hs) {
        j->status = RES_JUDGE_INCONSISTENT;
        say(j,
            "the rotation axis of the first half of the stations differs from the second "
            "half's by %.2f deg (%.1f sigma; beyond %g sigma and %g deg): a joint that should "
            "be fixed moved (not a four-axis motion); hold the other axes at their home "
            "values, or rotate about two axes and calibrate as six-axis (--dof 6)",
            h, hs > 0.0 ? h / hs : INFINITY, RES_4DOF_HALVES_SIGMAS, RES_4DOF_HALVES_MIN_DEG);
        return 1;
    }
    if (!gauge_given(o)) return 0;
    int eih = o->setup == MDQ_EYE_IN_HAND;
    double tool_side = eih ? rr->x_axis_component : rr->y_axis_component;
    if (!isfinite(tool_side) || fabs(tool_side) > RES_4DOF_TOOL_OFFSET_MAX_MM) {
        j->status = RES_JUDGE_INCONSISTENT;
        say(j,
            "with %s the %s (the %s offset from the flange along the tool axis) comes out "
            "%.0f mm, beyond %g mm: no cell has that; check the measurement's sign (along the "
            "signed axes of the partial result), unit (mm) and which of X and Y it is",
            fix_option(o), component_name(o, eih), eih ? "camera's" : "board's", tool_side,
            RES_4DOF_TOOL_OFFSET_MAX_MM);
        return 1;
    }
    return 0;
}

/* No measurement: partial; the touch check: weak; 1 when set. */
static int gauge_result_verdict(const res_judge_options *o, res_judgement *j)
{
    const mdq_refine_result *rr = &j->rr;
    const double *a = rr->rotation_axis, *t = j->tool_axis;
    int eih = o->setup == MDQ_EYE_IN_HAND;
    if (!gauge_given(o)) {
        j->status = RES_JUDGE_PARTIAL;
        say(j,
            "four-axis robot, every rotation about [%.4f %.4f %.4f] (base frame): the %s is "
            "not observable (Y's set to 0; X's %.1f mm is a guess); measure one: --fix-axis "
            "X=MM or Y=MM (tool axis [%.4f %.4f %.4f])%s (mdqd: fix_axis, touch_mm); nothing "
            "that reads exit 0 gets a guessed height",
            a[0], a[1], a[2], component_name(o, 1), rr->x_axis_component, t[0], t[1], t[2],
            eih ? ", or --touch \"x y z\"" : ", --touch (eye-in-hand only)");
        return 1;
    }
    double d = rr->touch_disagreement, ds = rr->touch_disagreement_sigma;
    if (o->gauge.fix == MDQ_REFINE_FIX_TOUCH && isfinite(d) && d > RES_4DOF_TOUCH_SIGMAS * ds) {
        j->status = RES_JUDGE_WEAK;
        say(j,
            "the touched board origin and the calibrated one disagree across the axis by "
            "%.2f mm (%.1f sigma, beyond %g): check the touch point (the board origin), the "
            "tool number and --touch-sigma-mm",
            d, ds > 0.0 ? d / ds : INFINITY, RES_4DOF_TOUCH_SIGMAS);
        return 1;
    }
    return 0;
}

int res_4dof_verdict(const res_judge_options *o, const mdq_refine_buffer *buf,
                     mdq_refine_detail *detail, res_judgement *j)
{
    if (closed_form_verdict(o, buf, detail, j) || gauge_verdict(o, j)) return 1;
    if (!j->four_axis) return 0;
    return no_x_verdict(j) || model_verdict(o, j) || gauge_result_verdict(o, j);
}

int res_4dof_json_wanted(const res_judge_options *o, const res_judgement *j)
{
    return j->four_axis || o->dof != 0 || gauge_given(o);
}

/* ",\n<indent>"name": " */
static void key(FILE *f, const char *indent, const char *name)
{
    fprintf(f, ",\n%s", indent);
    res_json_string(f, name);
    fputs(": ", f);
}

static void num(FILE *f, const char *indent, const char *name, double v, int valid)
{
    key(f, indent, name);
    if (valid && isfinite(v)) res_json_number(f, v);
    else fputs("null", f);
}

static void arr3(FILE *f, const char *indent, const char *name, const double *v, int valid)
{
    key(f, indent, name);
    if (valid && res_json_all_finite(v, 3)) res_json_array(f, v, 3);
    else fputs("null", f);
}

static void str(FILE *f, const char *indent, const char *name, const char *v)
{
    key(f, indent, name);
    if (v) res_json_string(f, v);
    else fputs("null", f);
}

void res_4dof_write_json(FILE *f, const char *indent, const res_judge_options *o,
                         const res_judgement *j)
{
    const mdq_refine_result *rr = &j->rr;
    int four = j->four_axis, solved = four && j->refine_status == MDQ_OK;
    mdq_refine_fix fix = solved ? rr->fixed_by : MDQ_REFINE_FIX_NONE;
    int touch = o->gauge.fix == MDQ_REFINE_FIX_TOUCH;
    key(f, indent, "dof");
    fprintf(f, "%d", four ? 4 : 6);
    arr3(f, indent, "rotation_axis", rr->rotation_axis, four);
    num(f, indent, "rotation_axis_sigma_deg", rr->rotation_axis_sigma_rad * RAD_TO_DEG, four);
    arr3(f, indent, "tool_axis", j->tool_axis, four);
    str(f, indent, "unobservable", four ? component_name(o, 1) : NULL);
    str(f, indent, "unobservable_Y", four ? component_name(o, 0) : NULL);
    str(f, indent, "fixed_by",
        fix == MDQ_REFINE_FIX_TOUCH                                    ? "touch"
        : fix == MDQ_REFINE_FIX_X_AXIS || fix == MDQ_REFINE_FIX_Y_AXIS ? "fix-axis"
                                                                       : NULL);
    /* what fixed_value_mm is: X's component (FIX_X_AXIS), else Y's (FIX_NONE: the
       convention 0) */
    str(f, indent, "fixed_component",
        solved ? component_name(o, fix == MDQ_REFINE_FIX_X_AXIS) : NULL);
    num(f, indent, "fixed_value_mm", rr->fixed_value, solved);
    num(f, indent, "fixed_sigma_mm", o->gauge.sigma, solved && fix != MDQ_REFINE_FIX_NONE);
    num(f, indent, "x_axis_component_mm", rr->x_axis_component, solved);
    num(f, indent, "y_axis_component_mm", rr->y_axis_component, solved);
    arr3(f, indent, "touch_mm", o->gauge.touch, touch);
    num(f, indent, "touch_disagreement_mm", rr->touch_disagreement, solved && touch);
    num(f, indent, "touch_disagreement_sigma_mm", rr->touch_disagreement_sigma, solved && touch);
    num(f, indent, "axis_halves_deg", rr->axis_halves_rad * RAD_TO_DEG, solved);
    num(f, indent, "axis_halves_sigma_deg", rr->axis_halves_sigma_rad * RAD_TO_DEG, solved);
}

void res_4dof_summary(const res_judge_options *o, const res_judgement *j, char *out, size_t n)
{
    const mdq_refine_result *rr = &j->rr;
    if (!n) return;
    out[0] = 0;
    if (!j->four_axis || j->refine_status != MDQ_OK) return;
    const double *a = rr->rotation_axis;
    const char *by = rr->fixed_by == MDQ_REFINE_FIX_TOUCH ? "--touch"
                   : rr->fixed_by == MDQ_REFINE_FIX_NONE  ? NULL
                                                          : "--fix-axis";
    if (by)
        snprintf(out, n,
                 "four-axis: rotation axis [%.4f %.4f %.4f] (base frame); %s %.3f mm, fixed by "
                 "%s",
                 a[0], a[1], a[2], component_name(o, 1), rr->x_axis_component, by);
    else
        snprintf(out, n,
                 "four-axis: rotation axis [%.4f %.4f %.4f] (base frame); %s not fixed (a "
                 "guess: partial)",
                 a[0], a[1], a[2], component_name(o, 1));
    size_t used = strlen(out);
    if (j->scale_unobservable > 0.0 && used + 1 < n)
        snprintf(out + used, n - used,
                 "; the camera scale is not observable from these stations (x/y travel across "
                 "the axis and z travel along it fix it), not checked");
}

void res_4dof_info_get(const res_judge_options *o, const res_judgement *j, res_4dof_info *out)
{
    int solved = j && j->four_axis && j->refine_status == MDQ_OK;
    const mdq_refine_result *rr = solved ? &j->rr : NULL;
    mdq_refine_fix fix = solved ? rr->fixed_by : MDQ_REFINE_FIX_NONE;
    int touch = solved && o->gauge.fix == MDQ_REFINE_FIX_TOUCH;
    memset(out, 0, sizeof *out);
    out->solved = solved;
    out->unobservable = out->fixed_by = out->fixed_component = "";
    out->rotation_axis_sigma_rad = out->fixed_value_mm = out->fixed_sigma_mm = -1;
    out->x_axis_component_mm = out->y_axis_component_mm = -1;
    out->touch_disagreement_mm = out->touch_disagreement_sigma_mm = -1;
    if (!solved) return;
    memcpy(out->rotation_axis, rr->rotation_axis, sizeof out->rotation_axis);
    memcpy(out->tool_axis, j->tool_axis, sizeof out->tool_axis);
    out->rotation_axis_sigma_rad = rr->rotation_axis_sigma_rad;
    out->unobservable = component_name(o, 1);
    out->fixed_by = fix == MDQ_REFINE_FIX_TOUCH ? "touch"
                  : fix == MDQ_REFINE_FIX_NONE  ? ""
                                                : "fix-axis";
    out->fixed_component = component_name(o, fix == MDQ_REFINE_FIX_X_AXIS);
    out->fixed_value_mm = rr->fixed_value;
    if (fix != MDQ_REFINE_FIX_NONE) out->fixed_sigma_mm = o->gauge.sigma;
    out->x_axis_component_mm = rr->x_axis_component;
    out->y_axis_component_mm = rr->y_axis_component;
    if (touch) {
        out->touch_disagreement_mm = rr->touch_disagreement;
        out->touch_disagreement_sigma_mm = rr->touch_disagreement_sigma;
    }
}
