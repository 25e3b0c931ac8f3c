/* calfile.c - the stored-calibration reader of calfile.h: a bounded JSON check, then a
   member lookup over the checked text (no tree is built; nothing is allocated but the
   file's buffer in res_calfile_read). */
#include "calfile.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dq.h"

typedef struct {
    const char *p, *e;
} span;

static const char *ws(const char *p, const char *e)
{
    while (p < e && (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r')) p++;
    return p;
}

static int hex(char c)
{
    return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F');
}

/* p at '"': just past the closing quote, or NULL */
static const char *str_end(const char *p, const char *e)
{
    for (p++; p < e; p++) {
        unsigned char c = (unsigned char)*p;
        if (c == '"') return p + 1;
        if (c < 0x20) return NULL;
        if (c != '\\') continue;
        if (++p >= e) return NULL;
        if (*p == 'u') {
            if (e - p < 5 || !hex(p[1]) || !hex(p[2]) || !hex(p[3]) || !hex(p[4])) return NULL;
            p += 4;
        } else if (!strchr("\"\\/bfnrt", *p)) {
            return NULL;
        }
    }
    return NULL;
}

static const char *digits(const char *p, const char *e)
{
    const char *s = p;
    while (p < e && *p >= '0' && *p <= '9') p++;
    return p > s ? p : NULL;
}

/* JSON number grammar; just past it, or NULL */
static const char *num_end(const char *p, const char *e)
{
    if (p < e && *p == '-') p++;
    if (p < e && *p == '0') p++;
    else if (!(p = digits(p, e))) return NULL;
    if (p < e && *p == '.' && !(p = digits(p + 1, e))) return NULL;
    if (p < e && (*p == 'e' || *p == 'E')) {
        p++;
        if (p < e && (*p == '+' || *p == '-')) p++;
        if (!(p = digits(p, e))) return NULL;
    }
    return p;
}

static const char *scalar_end(const char *p, const char *e)
{
    if (p >= e) return NULL;
    if (*p == '"') return str_end(p, e);
    static const char *const lit[] = {"true", "false", "null"};
    for (int k = 0; k < 3; k++) {
        size_t n = strlen(lit[k]);
        if ((size_t)(e - p) >= n && !memcmp(p, lit[k], n)) return p + n;
    }
    return num_end(p, e);
}

/* The whole of [p, e) is one JSON value: NULL, or where it fails (*deep: nesting). */
static const char *check_json(const char *p, const char *e, int *deep)
{
    char stack[RES_CALFILE_MAX_DEPTH];
    int d = 0;
    *deep = 0;
    for (;;) {
        p = ws(p, e); /* a value */
        if (p < e && (*p == '{' || *p == '[')) {
            if (d == RES_CALFILE_MAX_DEPTH) return *deep = 1, p;
            stack[d++] = *p++;
            p = ws(p, e);
            if (p < e && *p == (stack[d - 1] == '{' ? '}' : ']')) {
                d--;
                p++;
                goto after;
            }
            if (stack[d - 1] == '[') continue;
            goto key;
        }
        {
            const char *q = scalar_end(p, e);
            if (!q) return p;
            p = q;
        }
    after:
        for (;;) {
            p = ws(p, e);
            if (d == 0) return p == e ? NULL : p;
            if (p < e && *p == ',') {
                p++;
                if (stack[d - 1] == '[') break;
                goto key;
            }
            if (p < e && *p == (stack[d - 1] == '{' ? '}' : ']')) {
                d--;
                p++;
                continue;
            }
            return p;
        }
        continue;
    key:
        p = ws(p, e);
        {
            const char *q = p < e && *p == '"' ? str_end(p, e) : NULL;
            if (!q) return p;
            p = ws(q, e);
        }
        if (p >= e || *p != ':') return p;
        p++;
    }
}

/* Past one value of checked text. */
static const char *skip(const char *p, const char *e)
{
    p = ws(p, e);
    if (p < e && *p != '{' && *p != '[') return scalar_end(p, e);
    int d = 0;
    while (p < e) {
        if (*p == '"') {
            p = str_end(p, e);
            continue;
        }
        if (*p == '{' || *p == '[') d++;
        if (*p == '}' || *p == ']') d--;
        p++;
        if (d == 0) return p;
    }
    return e;
}

/* The value of member key of the object at obj (checked text), or NULL. */
static const char *member(span obj, const char *key)
{
    const char *p = ws(obj.p, obj.e), *e = obj.e;
    if (p >= e || *p != '{') return NULL;
    size_t n = strlen(key);
    for (p = ws(p + 1, e); p < e && *p == '"';) {
        const char *k = p + 1, *ke = str_end(p, e);
        p = ws(ke, e) + 1; /* past ':' */
        int hit = (size_t)(ke - 1 - k) == n && !memcmp(k, key, n);
        if (hit) return ws(p, e);
        p = ws(skip(p, e), e);
        if (p < e && *p == ',') p = ws(p + 1, e);
    }
    return NULL;
}

/* A string value into out (escapes: \uXXXX as '?'); 0, or -1 (absent, not a string). */
static int get_string(span o, const char *key, char *out, size_t n)
{
    const char *v = member(o, key);
    out[0] = 0;
    if (!v || *v != '"') return -1;
    size_t k = 0;
    for (const char *p = v + 1; *p != '"'; p++) {
        char c = *p;
        if (c == '\\') {
            c = *++p;
            if (c == 'u') c = '?', p += 4;
            else if (c == 'n' || c == 't' || c == 'r' || c == 'b' || c == 'f') c = ' ';
        }
        if (k + 1 < n) out[k++] = c;
    }
    out[k] = 0;
    return 0;
}

/* A finite number at v; 0 or -1. */
static int number_at(const char *v, const char *e, double *out)
{
    const char *q = v ? num_end(v, e) : NULL;
    char tmp[64];
    if (!q || q - v >= (long)sizeof tmp) return -1;
    memcpy(tmp, v, (size_t)(q - v));
    tmp[q - v] = 0;
    *out = strtod(tmp, NULL);
    return isfinite(*out) ? 0 : -1;
}

static int get_number(span o, const char *key, double *out)
{
    return number_at(member(o, key), o.e, out);
}

/* Exactly n numbers in an array; 0 or -1. */
static int get_array(span o, const char *key, double *out, int n)
{
    const char *p = member(o, key), *e = o.e;
    if (!p || *p != '[') return -1;
    for (int k = 0; k < n; k++) {
        p = ws(p + 1, e);
        if (number_at(p, e, &out[k]) != 0) return -1;
        p = ws(num_end(p, e), e);
        if (p >= e || *p != (k == n - 1 ? ']' : ',')) return -1;
    }
    return 0;
}

/* a nullable number: def when null, absent or not a finite number */
static double get_opt(span o, const char *key, double def)
{
    double v;
    return get_number(o, key, &v) == 0 ? v : def;
}

/* The object to read: the document, or the element of an array for camera. */
static int pick(span doc, const char *camera, span *obj, char *why, size_t wn)
{
    const char *p = ws(doc.p, doc.e), *e = doc.e;
    char cam[RES_CALFILE_TEXT];
    int any = !camera || !camera[0];
    if (*p == '{') {
        obj->p = p;
        obj->e = e;
        if (any || get_string(*obj, "camera", cam, sizeof cam) != 0 || !strcmp(cam, camera))
            return 0;
        snprintf(why, wn, "is for camera \"%s\", not \"%s\"", cam, camera);
        return -1;
    }
    if (*p != '[') {
        snprintf(why, wn, "not a JSON object or array");
        return -1;
    }
    for (p = ws(p + 1, e); p < e && *p == '{';) {
        obj->p = p;
        obj->e = skip(p, e);
        if (any || get_string(*obj, "camera", cam, sizeof cam) != 0 || !strcmp(cam, camera))
            return 0;
        p = ws(obj->e, e);
        if (p < e && *p == ',') p = ws(p + 1, e);
    }
    if (any) snprintf(why, wn, "no calibration object in the array");
    else snprintf(why, wn, "no calibration for camera \"%s\"", camera);
    return -1;
}

static void read_noise(span o, res_calfile *out)
{
    out->have_sigma = get_number(o, "sigma_rotation_rad", &out->sigma_rotation_rad) == 0 &&
                      get_number(o, "sigma_translation_mm", &out->sigma_translation_mm) == 0 &&
                      out->sigma_rotation_rad >= 0 && out->sigma_translation_mm >= 0;
    out->have_cov_x = get_array(o, "cov_X", out->cov_X, 36) == 0;
    out->have_noise = get_number(o, "noise_rotation_rad", &out->noise_rotation_rad) == 0 &&
                      get_number(o, "noise_translation_mm", &out->noise_translation_mm) == 0 &&
                      out->noise_rotation_rad > 0 && out->noise_translation_mm > 0;
    out->robot_noise_rotation_rad = get_opt(o, "robot_noise_rotation_rad", 0.0);
    out->robot_noise_translation_mm = get_opt(o, "robot_noise_translation_mm", 0.0);
    out->covariance_factor = get_opt(o, "covariance_factor", 1.0);
    out->covariance_scale = get_opt(o, "covariance_scale", 0.0);
    out->repeat_factor_rotation = get_opt(o, "repeat_factor_rotation", 1.0);
    out->repeat_factor_translation = get_opt(o, "repeat_factor_translation", 1.0);
    if (!(out->robot_noise_rotation_rad >= 0)) out->robot_noise_rotation_rad = 0;
    if (!(out->robot_noise_translation_mm >= 0)) out->robot_noise_translation_mm = 0;
    if (!(out->covariance_factor >= 1)) out->covariance_factor = 1;
    /* s of --scale estimate only: check's camera_scale is a measurement beside an X at s = 1 */
    char mode[16] = "";
    get_string(o, "scale_mode", mode, sizeof mode);
    out->camera_scale = strcmp(mode, "estimate") == 0 ? get_opt(o, "camera_scale", 1.0) : 1.0;
    if (!(out->camera_scale > 0) || !isfinite(out->camera_scale)) out->camera_scale = 1.0;
}

static int line_of(const char *text, const char *at)
{
    int line = 1;
    for (const char *p = text; p < at; p++) line += *p == '\n';
    return line;
}

int res_calfile_parse(const char *text, size_t len, const char *name, const char *camera,
                      res_calfile *out, char *err, size_t errlen)
{
    char why[160];
    int deep;
    memset(out, 0, sizeof *out);
    if (!name) name = "calibration";
    if (!text) len = 0;
    span doc = {text, text + len};
    const char *bad = text ? check_json(doc.p, doc.e, &deep) : doc.e;
    span o;
    if (bad) {
        if (deep)
            snprintf(why, sizeof why, "nested deeper than %d (line %d)", RES_CALFILE_MAX_DEPTH,
                     line_of(text, bad));
        else snprintf(why, sizeof why, "not JSON (line %d)", text ? line_of(text, bad) : 1);
    } else if (pick(doc, camera, &o, why, sizeof why) == 0) {
        double x[8];
        if (get_array(o, "dual_quaternion", x, 8) != 0 || mdq_dq_check_unit(x) != MDQ_OK) {
            snprintf(why, sizeof why, "no unit \"dual_quaternion\" (an mdq-calibrate result?)");
        } else {
            mdq_dq_normalize(x, out->X);
            out->have_y = get_array(o, "Y_dual_quaternion", x, 8) == 0 &&
                          mdq_dq_check_unit(x) == MDQ_OK;
            if (out->have_y) mdq_dq_normalize(x, out->Y);
            get_string(o, "setup", out->setup, sizeof out->setup);
            out->have_setup = mdq_setup_parse(out->setup, &out->setup_id) == MDQ_OK;
            get_string(o, "status", out->status, sizeof out->status);
            get_string(o, "robot_units", out->robot_units, sizeof out->robot_units);
            get_string(o, "cam_units", out->cam_units, sizeof out->cam_units);
            get_string(o, "camera", out->camera, sizeof out->camera);
            double g = get_opt(o, "group", 0.0), s = get_opt(o, "samples", -1.0);
            out->group = g >= 0 && g < 1e6 ? (int)g : 0;
            out->samples = s >= 0 && s < 2e9 ? (int)s : -1;
            read_noise(o, out);
            return 0;
        }
    }
    if (err && errlen) snprintf(err, errlen, "%s: %s", name, why);
    memset(out, 0, sizeof *out);
    return -1;
}

int res_calfile_read(const char *path, const char *camera, res_calfile *out, char *err,
                     size_t errlen)
{
    memset(out, 0, sizeof *out);
    FILE *f = path ? fopen(path, "rb") : NULL;
    if (!f) {
        if (err && errlen) snprintf(err, errlen, "%s: cannot open", path ? path : "(null)");
        return -1;
    }
    char *buf = malloc(RES_CALFILE_MAX_BYTES + 1);
    size_t n = buf ? fread(buf, 1, RES_CALFILE_MAX_BYTES + 1, f) : 0;
    fclose(f);
    if (!buf || n > RES_CALFILE_MAX_BYTES) {
        free(buf);
        if (err && errlen)
            snprintf(err, errlen, "%s: larger than %u bytes", path, RES_CALFILE_MAX_BYTES);
        return -1;
    }
    int rc = res_calfile_parse(buf, n, path, camera, out, err, errlen);
    free(buf);
    return rc;
}

int res_calfile_check_reference(const res_calfile *c, const char *name, mdq_setup setup,
                                const char *robot_units, const char *cam_units, char *err,
                                size_t errlen)
{
    char why[160] = "";
    if (!name) name = "reference";
    if (strcmp(c->status, "ok") != 0 && strcmp(c->status, "weak") != 0)
        snprintf(why, sizeof why, "status \"%s\" is not usable as a reference (ok or weak)",
                 c->status);
    else if (!c->have_sigma)
        snprintf(why, sizeof why,
                 "a reference without sigma (sigma_rotation_rad, "
                 "sigma_translation_mm): calibrate with enough stations");
    else if (!c->have_noise)
        snprintf(why, sizeof why,
                 "a reference without a noise model (noise_rotation_rad, "
                 "noise_translation_mm)");
    else if (!c->have_y)
        snprintf(why, sizeof why, "a reference without \"Y_dual_quaternion\" (a refined fit)");
    else if (c->have_setup && c->setup_id != setup)
        snprintf(why, sizeof why, "is %s, not %s", c->setup, mdq_setup_name(setup));
    else if ((robot_units && c->robot_units[0] && strcmp(c->robot_units, robot_units) != 0) ||
             (cam_units && c->cam_units[0] && strcmp(c->cam_units, cam_units) != 0))
        snprintf(why, sizeof why, "units %s / %s (robot / camera), not %s / %s", c->robot_units,
                 c->cam_units, robot_units ? robot_units : c->robot_units,
                 cam_units ? cam_units : c->cam_units);
    if (!why[0]) return 0;
    if (err && errlen) snprintf(err, errlen, "%s: %s", name, why);
    return -1;
}

mdq_status res_calfile_drift_reference(const res_calfile *c, mdq_setup setup,
                                       mdq_drift_reference *dest)
{
    mdq_drift_reference r;
    mdq_status s = mdq_drift_reference_from_sigma(setup, c->X, c->Y, c->sigma_rotation_rad,
                                                  c->sigma_translation_mm, c->noise_rotation_rad,
                                                  c->noise_translation_mm, &r);
    if (s != MDQ_OK) return s;
    if (c->have_cov_x) memcpy(r.cov_X, c->cov_X, sizeof r.cov_X);
    r.cov_factor = c->covariance_factor;
    r.robot_var_rotation = c->robot_noise_rotation_rad * c->robot_noise_rotation_rad;
    r.robot_var_translation = c->robot_noise_translation_mm * c->robot_noise_translation_mm;
    *dest = r;
    return MDQ_OK;
}

mdq_status res_calfile_camera_pose(double camera_scale, const double T_cam_target[8], double out[8])
{
    double q[4], t[3];
    mdq_status s;
    if (!T_cam_target || !out) return MDQ_E_NULL;
    if (!(camera_scale > 0) || !isfinite(camera_scale)) return MDQ_E_RANGE;
    if ((s = mdq_dq_rotation(T_cam_target, q)) != MDQ_OK ||
        (s = mdq_dq_translation(T_cam_target, t)) != MDQ_OK)
        return s;
    for (int k = 0; k < 3; k++) t[k] *= camera_scale;
    return mdq_dq_from_qt(q, t, out);
}
