/* calibrate_reference.c - mdq-calibrate --reference (contract: calibrate_reference.h). */
#include "calibrate_reference.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "json.h"

int cal_reference_load(const char *arg, mdq_setup setup, const char *robot_units,
                       const char *cam_units, cal_reference *r, char *why, size_t n)
{
    char camera[RES_CALFILE_TEXT] = "";
    const char *eq = strchr(arg, '='), *path = arg;
    memset(r, 0, sizeof *r);
    if (eq && !memchr(arg, '/', (size_t)(eq - arg)) && (size_t)(eq - arg) < sizeof camera) {
        memcpy(camera, arg, (size_t)(eq - arg));
        camera[eq - arg] = 0;
        path = eq + 1;
    }
    r->path = path;
    if (res_calfile_read(path, camera, &r->cal, why, n) != 0 ||
        res_calfile_check_reference(&r->cal, path, setup, robot_units, cam_units, why, n) != 0)
        return -1;
    mdq_status s = res_calfile_drift_reference(&r->cal, setup, &r->ref);
    if (s != MDQ_OK) {
        snprintf(why, n, "%s: not a usable reference: %s", path, mdq_status_str(s));
        return -1;
    }
    return 0;
}

int cal_reference_verify(cal_reference *r, const mdq_refine_buffer *buf,
                         const mdq_refine_detail *det, char *why, size_t n)
{
    int32_t m = 0;
    double(*E)[8] = malloc((size_t)(buf->n > 0 ? buf->n : 1) * sizeof *E);
    double(*C)[8] = malloc((size_t)(buf->n > 0 ? buf->n : 1) * sizeof *C);
    if (!E || !C) {
        free(E);
        free(C);
        snprintf(why, n, "out of memory");
        return -1;
    }
    for (int32_t i = 0; i < buf->n; i++) {
        if (det && det[i].outlier) continue;
        memcpy(E[m], buf->samples[i].T_robot_ee, sizeof E[m]);
        if (res_calfile_camera_pose(r->cal.camera_scale, buf->samples[i].T_cam_target, C[m]) !=
            MDQ_OK)
            continue; /* the buffer's poses are unit: not reached */
        m++;
    }
    mdq_status s = mdq_drift_batch(&r->ref, (const double(*)[8])E, (const double(*)[8])C, NULL, m,
                                   &r->v);
    free(E);
    free(C);
    if (s != MDQ_OK) {
        snprintf(why, n, "--reference %s: cannot test %d samples against it: %s", r->path, (int)m,
                 mdq_status_str(s));
        return -1;
    }
    r->verified = 1;
    return 0;
}

int cal_reference_write(FILE *f, const char *indent, const cal_reference *r)
{
    if (!r->verified) return 0;
    const mdq_drift_verification *v = &r->v;
    fprintf(f, ",\n%s\"verification\": {\"consistent\": %s, \"rotation_deg\": ", indent,
            v->consistent ? "true" : "false");
    int bad = res_json_number(f, v->rotation_rad * 57.295779513082323); /* deg */
    fputs(", \"translation_mm\": ", f);
    bad |= res_json_number(f, v->translation);
    fputs(", \"sigma_units\": ", f);
    bad |= res_json_number(f, v->sigma_units);
    fputs(", \"reference\": ", f);
    bad |= res_json_string(f, r->path);
    fprintf(f, ", \"samples\": %d, \"noise_scale\": ", (int)v->n);
    bad |= res_json_number(f, v->noise_scale);
    fputs(", \"correlation_factor\": ", f);
    bad |= res_json_number(f, v->correlation_factor);
    fputs("}", f);
    return bad || ferror(f) ? -1 : 0;
}

int cal_reference_note(const char *file, const cal_reference *r, int code)
{
    if (!r->verified || r->v.consistent) return code;
    fprintf(stderr,
            "mdq-calibrate: %s: not consistent with --reference %s: X moved by %.3g deg / %.3g mm "
            "(%.1f sigma); recalibrate from these samples\n",
            file, r->path, r->v.rotation_rad * 57.295779513082323, r->v.translation,
            r->v.sigma_units);
    return code ? code : 3;
}
