/* clock.c - camera-to-robot clock offset of two recorded streams (contract in clock.h). */
#include "clock.h"

#include <stdlib.h>

/* The span of both streams and the scratch it needs; MDQ_CLOCK_OK or the refusal. */
static mdq_clock_status sizing(const int64_t *t_robot_us, int nr, const int64_t *t_cam_us, int nc,
                               int64_t max_offset_us, int64_t step_us, long *need, mdq_status *lib)
{
    if (lib) *lib = MDQ_OK;
    if (!t_robot_us || !t_cam_us || nr < MDQ_CLOCK_MIN_ROWS || nc < MDQ_CLOCK_MIN_ROWS)
        return MDQ_CLOCK_FEW_ROWS;
    int64_t t0 = t_robot_us[0] < t_cam_us[0] ? t_robot_us[0] : t_cam_us[0];
    int64_t t1 = t_robot_us[nr - 1] > t_cam_us[nc - 1] ? t_robot_us[nr - 1] : t_cam_us[nc - 1];
    mdq_status s = mdq_pair_clock_scratch_len(t1 - t0, max_offset_us, step_us, need);
    if (s != MDQ_OK) {
        if (lib) *lib = s;
        return MDQ_CLOCK_FAILED;
    }
    return MDQ_CLOCK_OK;
}

mdq_clock_status mdq_clock_estimate_buf(const int64_t *t_robot_us, const double (*q_robot)[4],
                                        int nr, const int64_t *t_cam_us, const double (*q_cam)[4],
                                        int nc, int64_t max_offset_us, int64_t step_us,
                                        double *scratch, long scratch_len, int64_t *offset_us,
                                        double *corr, mdq_status *lib)
{
    long need;
    double c = 0.0;
    mdq_clock_status cs = sizing(t_robot_us, nr, t_cam_us, nc, max_offset_us, step_us, &need, lib);
    if (cs != MDQ_CLOCK_OK) return cs;
    if (!scratch || need > scratch_len) return MDQ_CLOCK_NO_MEMORY;
    if (corr) c = *corr;
    mdq_status s = mdq_pair_clock_offset(t_robot_us, q_robot, nr, t_cam_us, q_cam, nc,
                                         max_offset_us, step_us, scratch, scratch_len, offset_us,
                                         &c);
    if (corr) *corr = c;
    if (lib) *lib = s;
    if (s != MDQ_OK) return MDQ_CLOCK_FAILED;
    return c > MDQ_CLOCK_MIN_CORR ? MDQ_CLOCK_OK : MDQ_CLOCK_WEAK;
}

mdq_clock_status mdq_clock_estimate(const int64_t *t_robot_us, const double (*q_robot)[4], int nr,
                                    const int64_t *t_cam_us, const double (*q_cam)[4], int nc,
                                    int64_t max_offset_us, int64_t step_us, int64_t *offset_us,
                                    double *corr, mdq_status *lib)
{
    long need;
    mdq_clock_status cs = sizing(t_robot_us, nr, t_cam_us, nc, max_offset_us, step_us, &need, lib);
    if (cs != MDQ_CLOCK_OK) return cs;
    double *scratch = malloc((size_t)need * sizeof *scratch);
    if (!scratch) return MDQ_CLOCK_NO_MEMORY;
    cs = mdq_clock_estimate_buf(t_robot_us, q_robot, nr, t_cam_us, q_cam, nc, max_offset_us,
                                step_us, scratch, need, offset_us, corr, lib);
    free(scratch);
    return cs;
}
