/* report.c - the HTML calibration report (contract: report.h). */
#define _POSIX_C_SOURCE 200809L
#include "report.h"

#include "judge_4dof.h"

#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "report_holdout.h"

#define RAD2DEG 57.29577951308232

/* Text with & < > " escaped. */
static void esc(FILE *f, const char *s)
{
    for (; s && *s; s++) {
        switch (*s) {
        case '&': fputs("&amp;", f); break;
        case '<': fputs("&lt;", f); break;
        case '>': fputs("&gt;", f); break;
        case '"': fputs("&quot;", f); break;
        default:
            if ((unsigned char)*s < 0x20 && *s != '\n' && *s != '\t') fputc(' ', f);
            else fputc(*s, f);
        }
    }
}

static void row(FILE *f, const char *k, const char *fmt, ...)
{
    char v[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(v, sizeof v, fmt, ap);
    va_end(ap);
    fputs("<tr><th>", f);
    esc(f, k);
    fputs("</th><td>", f);
    esc(f, v);
    fputs("</td></tr>\n", f);
}

static const char *status_class(res_judge_status s)
{
    return s == RES_JUDGE_OK ? "ok" : s == RES_JUDGE_WEAK ? "weak" : "bad";
}

/* ----------------------------------------------------- residual bars -- */

/* One bar chart of v[i] (outliers red), y label, RMS line at rms (< 0: none). */
static void bars(FILE *f, const char *cls, const char *ylabel, const double *v, int n,
                 const mdq_refine_detail *d, const long *lines, double rms)
{
    const double W = 900, H = 220, L = 70, Rm = 20, T = 24, B = 40;
    double vmax = 0;
    for (int i = 0; i < n; i++)
        if (isfinite(v[i]) && v[i] > vmax) vmax = v[i];
    if (!(vmax > 0)) vmax = 1;
    { /* 4 ticks of a round step (1, 2, 2.5, 5 x 10^k) reaching past the largest bar */
        double raw = vmax * 1.05 / 4, p10 = pow(10, floor(log10(raw))), m = raw / p10;
        double step = (m <= 1 ? 1 : m <= 2 ? 2 : m <= 2.5 ? 2.5 : m <= 5 ? 5 : 10) * p10;
        vmax = 4 * step;
    }
    double pw = W - L - Rm, ph = H - T - B, bw = pw / (n > 0 ? n : 1);
    fprintf(f,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"chart %s\" width=\"%g\" "
            "height=\"%g\" viewBox=\"0 0 %g %g\">\n",
            cls, W, H, W, H);
    fprintf(f, "<text x=\"%g\" y=\"16\" class=\"lbl\">%s per station (%s)</text>\n", L,
            strcmp(cls, "rot") == 0 ? "rotation residual" : "translation residual", ylabel);
    /* y axis with 5 ticks */
    fprintf(f, "<line x1=\"%g\" y1=\"%g\" x2=\"%g\" y2=\"%g\" class=\"axis\"/>\n", L, T, L, T + ph);
    fprintf(f, "<line x1=\"%g\" y1=\"%g\" x2=\"%g\" y2=\"%g\" class=\"axis\"/>\n", L, T + ph,
            L + pw, T + ph);
    for (int k = 0; k <= 4; k++) {
        double val = vmax * k / 4, y = T + ph - ph * k / 4;
        fprintf(f,
                "<line x1=\"%g\" y1=\"%.2f\" x2=\"%g\" y2=\"%.2f\" class=\"grid\"/>"
                "<text x=\"%g\" y=\"%.2f\" class=\"tick\" text-anchor=\"end\">%.4g</text>\n",
                L, y, L + pw, y, L - 4, y + 4, val);
    }
    int every = n <= 40 ? 1 : (n + 39) / 40;
    for (int i = 0; i < n; i++) {
        double val = isfinite(v[i]) ? v[i] : 0, h = ph * val / vmax;
        double x = L + i * bw + bw * 0.15, w = bw * 0.7;
        int out = d && d[i].outlier;
        long lab = lines ? lines[i] : i;
        fprintf(f,
                "<rect class=\"bar%s\" x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" "
                "data-station=\"%ld\" data-value=\"%.9g\"><title>%s %ld: %.4g %s%s</title>"
                "</rect>\n",
                out ? " outlier" : "", x, T + ph - h, w > 0.5 ? w : 0.5, h, lab, val,
                lines ? "line" : "station", lab, val, ylabel, out ? " (outlier, rejected)" : "");
        if (out)
            fprintf(f,
                    "<text x=\"%.2f\" y=\"%.2f\" class=\"outlbl\" text-anchor=\"middle\">"
                    "&#215;</text>\n",
                    x + w / 2, T + ph - h - 3);
        if (i % every == 0)
            fprintf(f,
                    "<text x=\"%.2f\" y=\"%g\" class=\"tick\" text-anchor=\"middle\">%ld"
                    "</text>\n",
                    x + w / 2, T + ph + 14, lab);
    }
    if (rms >= 0 && isfinite(rms)) {
        double y = T + ph - ph * rms / vmax;
        fprintf(f,
                "<line x1=\"%g\" y1=\"%.2f\" x2=\"%g\" y2=\"%.2f\" class=\"rms\"/>"
                "<text x=\"%g\" y=\"%.2f\" class=\"rmslbl\" text-anchor=\"end\">inlier RMS "
                "%.3g</text>\n",
                L, y, L + pw, y, L + pw, y - 4, rms);
    }
    fprintf(f, "<text x=\"%g\" y=\"%g\" class=\"tick\" text-anchor=\"middle\">%s</text>\n",
            L + pw / 2, H - 6, lines ? "input line of the station" : "station");
    fputs("</svg>\n", f);
}

/* ------------------------------------------------------ axes on a disc -- */

static void disc_point(const double a_in[3], double cx, double cy, double R, double *px, double *py)
{
    double s = a_in[2] < 0 ? -1 : 1;
    *px = cx + R * s * a_in[0];
    *py = cy - R * s * a_in[1];
}

static void axes_plot(FILE *f, const res_report_input *in, int *drawn)
{
    const double S = 460, cx = 230, cy = 225, R = 190;
    const mdq_refine_buffer *b = in->buf;
    const res_judgement *j = in->j;
    int n = b ? b->n : 0;
    *drawn = 0;
    fprintf(f,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"disc\" width=\"%g\" "
            "height=\"%g\" viewBox=\"0 0 %g %g\">\n",
            S + 250, S - 10, S + 250, S - 10);
    fprintf(f, "<circle cx=\"%g\" cy=\"%g\" r=\"%g\" class=\"rim\"/>\n", cx, cy, R);
    for (int e = 30; e <= 60; e += 30)
        fprintf(f,
                "<circle cx=\"%g\" cy=\"%g\" r=\"%.2f\" class=\"grid\"/>"
                "<text x=\"%g\" y=\"%.2f\" class=\"tick\">%d&#176;</text>\n",
                cx, cy, R * cos(e / RAD2DEG), cx + 3, cy - R * cos(e / RAD2DEG) - 3, e);
    fprintf(f,
            "<line x1=\"%g\" y1=\"%g\" x2=\"%g\" y2=\"%g\" class=\"grid\"/>"
            "<line x1=\"%g\" y1=\"%g\" x2=\"%g\" y2=\"%g\" class=\"grid\"/>\n",
            cx - R, cy, cx + R, cy, cx, cy - R, cx, cy + R);
    fprintf(f,
            "<text x=\"%g\" y=\"%g\" class=\"lbl\">+x</text><text x=\"%g\" y=\"%g\" "
            "class=\"lbl\" text-anchor=\"middle\">+y</text><text x=\"%g\" y=\"%g\" "
            "class=\"tick\">z</text>\n",
            cx + R + 6, cy + 4, cx, cy - R - 6, cx + 4, cy + 14);
    /* pairs of stored inlier samples: all pairs when few, else strided pairs */
    long npairs = (long)n * (n - 1) / 2;
    long step = npairs > RES_REPORT_MAX_AXES ? npairs / RES_REPORT_MAX_AXES + 1 : 1;
    long k = 0;
    for (int i = 0; i < n && *drawn < RES_REPORT_MAX_AXES; i++)
        for (int jj = i + 1; jj < n && *drawn < RES_REPORT_MAX_AXES; jj++, k++) {
            if (k % step) continue;
            if (in->detail && (in->detail[i].outlier || in->detail[jj].outlier)) continue;
            double A[8], B[8], axis[3], ang;
            const mdq_refine_sample *si = &b->samples[i], *sj = &b->samples[jj];
            if (mdq_he_motion_from_samples(b->setup, si->T_robot_ee, si->T_cam_target,
                                           sj->T_robot_ee, sj->T_cam_target, A, B) != MDQ_OK ||
                mdq_q_axis_angle(A, axis, &ang) != MDQ_OK || !(ang > 1e-3))
                continue;
            double px, py, deg = ang * RAD2DEG;
            double op = 0.25 + 0.75 * (deg > 90 ? 1 : deg / 90);
            disc_point(axis, cx, cy, R, &px, &py);
            fprintf(f,
                    "<circle class=\"ax\" cx=\"%.2f\" cy=\"%.2f\" r=\"3\" "
                    "fill-opacity=\"%.2f\"/>\n",
                    px, py, op);
            (*drawn)++;
        }
    const double *sa = j->have_refined ? j->rr.suggested_axis : j->he.suggested_axis;
    double sn = sqrt(sa[0] * sa[0] + sa[1] * sa[1] + sa[2] * sa[2]);
    double lx = S + 10;
    if (sn > 0.5) {
        double px, py;
        disc_point(sa, cx, cy, R, &px, &py);
        fprintf(f,
                "<circle class=\"sugg\" cx=\"%.2f\" cy=\"%.2f\" r=\"9\"/>"
                "<line class=\"sugg\" x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\"/>"
                "<line class=\"sugg\" x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\"/>\n",
                px, py, px - 13, py, px + 13, py, px, py - 13, px, py + 13);
        fprintf(f,
                "<text x=\"%.2f\" y=\"%.2f\" class=\"sugglbl\">suggested [%.3f %.3f %.3f]"
                "</text>\n",
                px + 12, py - 12, sa[0], sa[1], sa[2]);
    }
    /* legend */
    fprintf(f, "<text x=\"%g\" y=\"40\" class=\"lbl\">%d relative motions</text>\n", lx, *drawn);
    fprintf(f,
            "<circle class=\"ax key\" cx=\"%g\" cy=\"60\" r=\"3\" fill-opacity=\"0.25\"/>"
            "<text x=\"%g\" y=\"64\" class=\"tick\">small rotation</text>\n",
            lx + 4, lx + 14);
    fprintf(f,
            "<circle class=\"ax key\" cx=\"%g\" cy=\"80\" r=\"3\" fill-opacity=\"1\"/>"
            "<text x=\"%g\" y=\"84\" class=\"tick\">&#8805; 90&#176; rotation</text>\n",
            lx + 4, lx + 14);
    if (sn > 0.5)
        fprintf(f,
                "<circle class=\"sugg key\" cx=\"%g\" cy=\"104\" r=\"6\"/><text x=\"%g\" "
                "y=\"108\" class=\"tick\">suggested axis</text>\n",
                lx + 4, lx + 14);
    fprintf(f,
            "<text x=\"%g\" y=\"140\" class=\"tick\">axis seen from +z:</text>"
            "<text x=\"%g\" y=\"156\" class=\"tick\">centre = vertical,</text>"
            "<text x=\"%g\" y=\"172\" class=\"tick\">rim = horizontal;</text>"
            "<text x=\"%g\" y=\"188\" class=\"tick\">a and -a are one point</text>\n",
            lx, lx, lx, lx);
    fputs("</svg>\n", f);
}

static const char css[] =
    "body{font-family:sans-serif;margin:24px;max-width:980px;color:#222}"
    "h1{font-size:22px}h2{font-size:18px;margin-top:28px;border-bottom:1px solid #ccc}"
    "h3{font-size:15px;margin:14px 0 4px}"
    ".status{padding:8px 12px;border-radius:4px;font-weight:bold}"
    ".status.ok{background:#dff3df}.status.weak{background:#fff2cc}"
    ".status.bad{background:#f8d7d7}"
    "table.summary{border-collapse:collapse}table.summary th{text-align:left;padding:2px 14px 2px "
    "0;"
    "font-weight:normal;color:#555}table.summary td{font-family:monospace}"
    "pre{background:#f6f6f6;padding:8px;white-space:pre-wrap;overflow-wrap:anywhere;font-size:12px}"
    "svg text{font-family:sans-serif}.lbl{font-size:13px}.tick{font-size:10px;fill:#555}"
    ".axis{stroke:#333}.grid{stroke:#ddd;fill:none}.rim{stroke:#333;fill:#fafafa}"
    ".bar{fill:#4a7ab5}.bar.outlier{fill:#d33}.outlbl{fill:#d33;font-size:13px}"
    ".rms{stroke:#888;stroke-dasharray:4 3}.rmslbl{font-size:10px;fill:#666}"
    ".ax{fill:#2a6}.sugg{stroke:#e80;stroke-width:2.5;fill:none}"
    ".sugglbl{fill:#c60;font-size:12px;font-weight:bold}.note{color:#555;font-size:13px}"
    ".pred{fill:#e4e4e4}.limit{stroke:#c60;stroke-dasharray:1 3;stroke-width:1.5}";

/* ------------------------------------------------------------ sections -- */

/* The document head, the title and the verdict line. */
static void head(FILE *f, const res_report_input *in)
{
    const res_judgement *j = in->j;
    const char *tname = res_judge_transform_name(in->o->setup);
    const char *st = res_judge_status_name(j->status);
    fputs("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>", f);
    fprintf(f, "mdq calibration report: %s, ", tname);
    esc(f, in->source ? in->source : "input");
    fprintf(f, "</title>\n<style>%s</style>\n</head>\n<body>\n", css);
    fprintf(f, "<h1>Hand-eye calibration: %s (%s) from ", tname, mdq_setup_name(in->o->setup));
    esc(f, in->source ? in->source : "input");
    fputs("</h1>\n", f);
    fprintf(f, "<p class=\"status %s\" id=\"status\">status %s", status_class(j->status), st);
    if (strcmp(j->message, st) != 0) {
        fputs(": ", f);
        esc(f, j->message);
    }
    fputs("</p>\n", f);
}

/* The summary's observability rows: the refinement's when it ran, else the closed form's. */
static void summary_observability(FILE *f, const res_judge_options *o, const res_judgement *j)
{
    static const char *const obs_names[] = {"observable", "weak", "degenerate"};
    int rf = j->have_refined || j->refine_status == MDQ_E_DEGENERATE;
    mdq_refine_observability obs = o->refined && rf ? j->rr.observability : j->he.observability;
    const char *msg = o->refined && rf ? j->rr.message : j->he.message;
    double mx = o->refined && j->have_refined ? j->rr.max_relative_rotation_rad
                                              : j->he.max_relative_rotation_rad;
    const double *sp = o->refined && rf ? j->rr.rotation_spread_rad : j->he.rotation_spread_rad;
    size_t on = strlen(obs_names[obs]);
    int same = !msg || strcmp(msg, obs_names[obs]) == 0;
    int prefixed = msg && strncmp(msg, obs_names[obs], on) == 0 && msg[on] == ':';
    row(f, "observability", "%s%s%s", prefixed ? "" : obs_names[obs], same || prefixed ? "" : ": ",
        same ? "" : msg);
    row(f, "largest relative rotation", "%.1f deg", mx * RAD2DEG);
    row(f, "rotation spread (principal axes)", "%.2f %.2f %.2f deg", sp[0] * RAD2DEG,
        sp[1] * RAD2DEG, sp[2] * RAD2DEG);
}

/* "Result": the transform, method, sigma, residuals and observability as a table. */
static void summary(FILE *f, const res_report_input *in)
{
    const res_judgement *j = in->j;
    const res_judge_options *o = in->o;
    fputs("<h2>Result</h2>\n<table class=\"summary\" id=\"summary\">\n", f);
    row(f, "transform", "%s = pose of %s in %s", res_judge_transform_name(o->setup),
        in->fr->child_frame, in->fr->parent_frame);
    row(f, "method", "%s, %lld samples",
        o->refined ? "refined (maximum likelihood)"
                   : "mdq "
                     "(closed form)",
        (long long)j->samples);
    if (j->have_x && res_judge_usable(j->status)) {
        double t[3];
        mdq_dq_translation(j->X, t);
        row(f, "translation mm", "%.3f %.3f %.3f", t[0], t[1], t[2]);
        row(f, "quaternion w x y z", "%.9f %.9f %.9f %.9f", j->X[0], j->X[1], j->X[2], j->X[3]);
    } else {
        row(f, "transform", "none usable (status %s)", res_judge_status_name(j->status));
    }
    int sig = j->have_refined && j->rr.sigma_valid && isfinite(j->rr.sigma_rotation_rad);
    if (sig)
        row(f, "sigma", "%.4g deg (%.4g rad), %.4g mm", j->rr.sigma_rotation_rad * RAD2DEG,
            j->rr.sigma_rotation_rad, j->rr.sigma_translation);
    else row(f, "sigma", "none (no error bars for this estimate)");
    if (j->have_refined) {
        row(f, "residual RMS (inliers)", "%.4g deg, %.4g mm", j->rr.rms_rotation_rad * RAD2DEG,
            j->rr.rms_translation);
        row(f, "noise per sample", "%.4g deg, %.4g mm", j->rr.noise_rotation_rad * RAD2DEG,
            j->rr.noise_translation);
        row(f, "outliers", "%d of %d stations", (int)j->rr.n_outliers, (int)j->rr.n_samples);
    } else if (j->he_status == MDQ_OK) {
        row(f, "residual RMS", "%.4g rad, %.4g mm", j->he.residual_rotation_rad,
            j->he.residual_translation);
    }
    summary_observability(f, o, j);
    char four[300]; /* four-axis data: the axis and what fixed the unobservable length */
    res_4dof_summary(o, j, four, sizeof four);
    if (four[0]) row(f, "four-axis", "%s", four + strlen("four-axis: "));
    fputs("</table>\n", f);
}

/* "Diagnosis": which convention the data fit. */
static void diagnosis(FILE *f, const res_report_input *in)
{
    const res_judgement *j = in->j;
    const res_judge_options *o = in->o;
    fputs("<h2>Diagnosis</h2>\n<p id=\"diagnosis\">", f);
    if (!j->have_diag) fputs("Convention not checked (fewer than 3 stored samples).", f);
    else if (j->status == RES_JUDGE_INCONSISTENT) esc(f, j->message);
    else
        fprintf(f,
                "The given convention (%s, robot poses T_robot_ee%s, camera poses "
                "T_cam_target%s) fits best; the alternatives fit %.0fx worse.",
                mdq_setup_name(o->setup), o->invert_robot ? " inverted on reading" : "",
                o->invert_cam ? " inverted on reading" : "",
                j->diag.fit_ratio > 0 ? 1.0 / j->diag.fit_ratio : 0);
    fputs("</p>\n", f);
}

/* "Residuals per station": the two bar charts, when refined with a solution. */
static void residuals(FILE *f, const res_report_input *in)
{
    const res_judgement *j = in->j;
    fputs("<h2>Residuals per station</h2>\n", f);
    if (!(j->have_refined && in->detail && in->buf && in->buf->n == j->rr.n_samples &&
          j->rr.n_samples > 0)) {
        fputs("<p class=\"note\">No per-station residuals (they come with --method refined and "
              "a solution).</p>\n",
              f);
        return;
    }
    int n = j->rr.n_samples;
    double *v = malloc((size_t)n * sizeof *v);
    if (v) {
        for (int i = 0; i < n; i++) v[i] = in->detail[i].rotation_rad * RAD2DEG;
        bars(f, "rot", "deg", v, n, in->detail, in->lines, j->rr.rms_rotation_rad * RAD2DEG);
        for (int i = 0; i < n; i++) v[i] = in->detail[i].translation;
        bars(f, "trans", "mm", v, n, in->detail, in->lines, j->rr.rms_translation);
        free(v);
    }
    fprintf(f,
            "<p class=\"note\">Red bars marked &#215; are outliers (beyond %g robust "
            "sigmas), left out of the solve; the dashed line is the inlier RMS.</p>\n",
            in->o->outliers ? in->o->outlier_threshold : 0.0);
}

/* "Rotation axes of the relative robot motions": the disc and what it means. */
static void axes(FILE *f, const res_report_input *in)
{
    int drawn = 0;
    fputs("<h2>Rotation axes of the relative robot motions</h2>\n", f);
    axes_plot(f, in, &drawn);
    fprintf(f,
            "<p class=\"note\">Each dot is the rotation axis of the robot's motion between "
            "two stations, in the %s frame. X is observable when the axes are spread over "
            "at least two directions; clustered dots (or one line through the centre) mean "
            "weak or degenerate motion%s.</p>\n",
            in->o->setup == MDQ_EYE_IN_HAND ? "flange" : "robot base",
            "; the orange cross is the axis to rotate about next when there is one");
}

/* "The result in every format": one <pre> per format (or why not), json last. */
static void formats(FILE *f, const res_report_input *in)
{
    fputs("<h2>The result in every format</h2>\n", f);
    for (int kk = 1; kk <= RES_FMT_COUNT; kk++) {
        res_fmt k = (res_fmt)(kk % RES_FMT_COUNT); /* json (the longest) last */
        const char *name = res_fmt_name(k);
        fprintf(f, "<h3 id=\"fmt-%s\">--format %s</h3>\n", name, name);
        if (k == RES_FMT_JSON) {
            fprintf(f, "<pre id=\"out-json\">");
            esc(f, in->json ? in->json : "(not available)");
            fputs("</pre>\n", f);
            continue;
        }
        char *s = NULL, w[300] = "";
        if (res_fmt_string(k, in->fr, &s, w, sizeof w) == 0) {
            fprintf(f, "<pre id=\"out-%s\">", name);
            esc(f, s);
            fputs("</pre>\n", f);
        } else {
            fprintf(f, "<p class=\"note\" id=\"out-%s\">not printed: ", name);
            esc(f, w);
            fputs("</p>\n", f);
        }
        free(s);
    }
}

int res_report_html(const res_report_input *in, char **out, char *why, size_t why_len)
{
    if (!out) return -1;
    *out = NULL;
    if (!in || !in->o || !in->j || !in->fr) {
        if (why && why_len) snprintf(why, why_len, "report: missing input");
        return -1;
    }
    size_t len = 0;
    FILE *f = open_memstream(out, &len);
    if (!f) {
        if (why && why_len) snprintf(why, why_len, "out of memory");
        return -1;
    }
    head(f, in);
    summary(f, in);
    diagnosis(f, in);
    residuals(f, in);
    res_report_holdout(f, in);
    axes(f, in);
    formats(f, in);
    fputs("<p class=\"note\">Written by mdq-calibrate " MDQ_VERSION
          "; self-contained (no scripts, no network).</p>\n</body>\n</html>\n",
          f);
    int bad = ferror(f);
    if (fclose(f) != 0 || bad || !*out) {
        free(*out);
        *out = NULL;
        if (why && why_len) snprintf(why, why_len, "out of memory");
        return -1;
    }
    return 0;
}
