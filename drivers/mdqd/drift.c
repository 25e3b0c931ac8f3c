/* drift.c - mdqd's test against a stored calibration (contract: drift.h). */
#include "drift.h"

#include <string.h>

#include "calfile.h"
#include "calib.h"
#include "json.h"
#include "mdq_drift_t.h"

#define DEG (180.0 / 3.14159265358979323846)

int mdqd_drift_attach(mdqd_cal *d, int k, const char *path, char *err, size_t errlen)
{
    mdqd_drift_slot *s = &d->drift[k];
    const mdqd_calib *c = &d->calib[k];
    res_calfile cal;
    memset(s, 0, sizeof *s);
    if (!path || !path[0]) return 0;
    const char *cam = d->core->cameras[c->camera].name;
    if (res_calfile_read(path, cam, &cal, err, errlen) != 0 ||
        res_calfile_check_reference(&cal, path, c->setup, "mm", "mm", err, errlen) != 0)
        return -1;
    mdq_drift_reference ref;
    mdq_status st = res_calfile_drift_reference(&cal, c->setup, &ref);
    if (st == MDQ_OK) st = mdq_drift_init(&s->test, &ref);
    if (st != MDQ_OK) {
        snprintf(err, errlen, "%s: not a usable reference: %s", path, mdq_status_str(st));
        return -1;
    }
    snprintf(s->path, sizeof s->path, "%s", path);
    s->camera_scale = cal.camera_scale;
    s->on = 1;
    return 0;
}

static void publish(const mdqd_cal *d, int k, int64_t utime)
{
    const mdqd_drift_slot *s = &d->drift[k];
    const mdq_drift *t = &s->test;
    mdq_drift_t m;
    memset(&m, 0, sizeof m);
    m.utime = utime;
    m.camera = (char *)d->core->cameras[d->calib[k].camera].name;
    m.group = (int16_t)d->calib[k].group;
    m.state = t->state == MDQ_DRIFT_DRIFT ? "drift" : "consistent";
    m.reference = (char *)s->path;
    m.samples = t->n;
    m.change_sample = t->change_sample;
    m.detected_sample = t->detected_sample;
    m.rotation_deg = t->rotation_rad * DEG;
    m.translation_mm = t->translation;
    m.statistic = t->statistic;
    m.threshold = t->threshold;
    mdq_drift_t_publish(d->core->pub, MDQD_DRIFT_CHANNEL, &m);
}

int mdqd_drift_sample(mdqd_cal *d, int k, int64_t utime, const double robot[8],
                      const double target[8], const double *cov, int from_journal)
{
    mdqd_drift_slot *s = &d->drift[k];
    if (!s->on || from_journal == MDQD_REFIT) return 0;
    mdqd_drift_kept *kp = &s->keep[s->test.n % MDQD_DRIFT_KEEP];
    double scaled[8]; /* as the reference was calibrated: its camera scale (calfile.h) */
    if (res_calfile_camera_pose(s->camera_scale, target, scaled) != MDQ_OK ||
        mdq_drift_add(&s->test, robot, scaled, cov) != MDQ_OK)
        return 0;
    kp->utime = utime;
    memcpy(kp->robot, robot, sizeof kp->robot);
    memcpy(kp->target, target, sizeof kp->target);
    kp->has_cov = cov != NULL;
    if (cov) memcpy(kp->cov, cov, sizeof kp->cov);
    int fired = 0;
    if (s->test.state == MDQ_DRIFT_DRIFT && !s->announced) {
        s->announced = 1;
        fired = 1;
        int64_t oldest = s->test.n > MDQD_DRIFT_KEEP ? s->test.n - MDQD_DRIFT_KEEP : 0;
        s->fit_from = s->test.change_sample > oldest ? s->test.change_sample : oldest;
        fprintf(stderr,
                "mdqd: %s (group %d): drift against %s: the camera moved at sample %lld "
                "(detected at %lld): X changed by %.3g deg / %.3g mm; calibrating from sample "
                "%lld on\n",
                d->core->cameras[d->calib[k].camera].name, d->calib[k].group, s->path,
                (long long)s->test.change_sample, (long long)s->test.detected_sample,
                s->test.rotation_rad * DEG, s->test.translation, (long long)s->fit_from);
    }
    if (!from_journal && d->core->pub) publish(d, k, utime);
    return fired;
}

int mdqd_drift_write(const mdqd_cal *d, int k, FILE *f, const char *indent)
{
    const mdqd_drift_slot *s = &d->drift[k];
    if (!s->on) return 0;
    const mdq_drift *t = &s->test;
    int drift = t->state == MDQ_DRIFT_DRIFT;
    fprintf(f, ",\n%s\"drift\": {\"state\": \"%s\", \"reference\": ", indent,
            drift ? "drift" : "consistent");
    int bad = res_json_string(f, s->path);
    if (drift)
        fprintf(f, ", \"change_sample\": %lld, \"detected_sample\": %lld",
                (long long)t->change_sample, (long long)t->detected_sample);
    else fputs(", \"change_sample\": null, \"detected_sample\": null", f);
    fputs(", \"rotation_deg\": ", f);
    bad |= res_json_number(f, t->rotation_rad * DEG);
    fputs(", \"translation_mm\": ", f);
    bad |= res_json_number(f, t->translation);
    fputs(", \"statistic\": ", f);
    bad |= res_json_number(f, t->statistic);
    fputs(", \"threshold\": ", f);
    bad |= res_json_number(f, t->threshold);
    fprintf(f, ", \"samples\": %lld, \"fit_from_sample\": %lld}", (long long)t->n,
            (long long)s->fit_from);
    return bad || ferror(f) ? -1 : 0;
}
