/* cov_record.c - a sample's pose covariance: the check mdq_refine_add_cov applies, and its
   sample_cov_t journal record (calib.h). */
#include "calib.h"

#include <string.h>

#include <mdq_sample_cov_t.h>

int mdqd_cov_check(mdq_setup setup, const double robot[8], const double target[8],
                   const double cov[21])
{
    mdq_refine_sample one;
    mdq_refine_buffer b;
    if (mdq_refine_init(&b, setup, &one, 1) != MDQ_OK) return -1;
    return mdq_refine_add_cov(&b, robot, target, cov) == MDQ_OK ? 0 : -1;
}

int mdqd_cov_journal(mdqd_cal *d, int k, int64_t utime, const mdqd_cov *cov)
{
    const mdqd_calib *c = &d->calib[k];
    mdq_sample_cov_t s;
    s.utime = utime;
    s.camera = (char *)d->core->cameras[c->camera].name;
    s.group = (int16_t)c->group;
    memcpy(s.cov, cov->cov, sizeof s.cov);
    s.sigma_px = cov->sigma_px;
    s.images = cov->images;
    unsigned char buf[512];
    int n = mdq_sample_cov_t_encoded_size(&s);
    if (n > (int)sizeof buf || mdq_sample_cov_t_encode(buf, 0, n, &s) < 0) return -1;
    return mdqd_journal_append(d->journal, MDQD_JOURNAL_COV, buf, n, utime,
                               0); /* the sample_t syncs both */
}

int mdqd_cov_decode_record(const void *data, int len, int64_t *utime, char camera[MDQD_NAME_LEN],
                           int *group, mdqd_cov *cov)
{
    mdq_sample_cov_t s;
    if (mdqd_wire_sample_cov(data, len) != 0 || mdq_sample_cov_t_decode(data, 0, len, &s) < 0)
        return -1;
    int ok = strlen(s.camera) < MDQD_NAME_LEN;
    if (ok) {
        *utime = s.utime;
        snprintf(camera, MDQD_NAME_LEN, "%s", s.camera);
        *group = s.group;
        memcpy(cov->cov, s.cov, sizeof cov->cov);
        cov->sigma_px = s.sigma_px;
        cov->images = s.images;
    }
    mdq_sample_cov_t_decode_cleanup(&s);
    return ok ? 0 : -1;
}
