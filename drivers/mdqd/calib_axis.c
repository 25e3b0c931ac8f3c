/* calib_axis.c - calibration_axis_t next to a four-axis calibration_t (calib_axis.h). */
#include "calib_axis.h"

#include <string.h>

#include "calib.h"
#include "judge_4dof.h"
#include "mdq_calibration_axis_t.h"

void mdqd_axis_publish(mdqd_cal *d, int k, int64_t utime, const res_judge_options *o,
                       const res_judgement *j)
{
    const mdqd_calib *c = &d->calib[k];
    if (!d->core->pub || !(o->dof == 4 || (j && j->four_axis))) return;
    res_4dof_info in;
    res_4dof_info_get(o, j, &in); /* j NULL: nothing known but the configured dof */
    mdq_calibration_axis_t m;
    memset(&m, 0, sizeof m);
    m.utime = utime;
    m.camera = (char *)d->core->cameras[c->camera].name;
    m.group = (int16_t)c->group;
    m.setup = (char *)mdq_setup_name(c->setup);
    m.dof = 4;
    m.solved = (int8_t)in.solved;
    memcpy(m.rotation_axis, in.rotation_axis, sizeof m.rotation_axis);
    m.rotation_axis_sigma_rad = in.rotation_axis_sigma_rad;
    memcpy(m.tool_axis, in.tool_axis, sizeof m.tool_axis);
    m.unobservable = (char *)in.unobservable;
    m.fixed_by = (char *)in.fixed_by;
    m.fixed_component = (char *)in.fixed_component;
    m.fixed_value_mm = in.fixed_value_mm;
    m.fixed_sigma_mm = in.fixed_sigma_mm;
    m.x_axis_component_mm = in.x_axis_component_mm;
    m.y_axis_component_mm = in.y_axis_component_mm;
    m.touch_disagreement_mm = in.touch_disagreement_mm;
    m.touch_disagreement_sigma_mm = in.touch_disagreement_sigma_mm;
    mdq_calibration_axis_t_publish(d->core->pub, MDQD_AXIS_CHANNEL, &m);
}
