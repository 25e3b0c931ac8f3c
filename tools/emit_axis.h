/* emit_axis.h - mdq-emit's view of mdqd's calibration_axis_t (MDQ_CALIBRATION_AXIS: the
   four-axis part of a calibration, lcmtypes/calibration_axis_t.lcm): the newest per (camera,
   group). A calibration with one shows the rotation axis and what fixed the unobservable
   length: a "four-axis:" line in text and in --watch, the four-axis members in --json /
   --yaml (the names of mdq-calibrate's JSON, judge_4dof.h), the status-line note of the
   other --format outputs. A calibration without one (six-axis, older mdqd) prints as before. */
#ifndef EMIT_AXIS_H
#define EMIT_AXIS_H

#include <stddef.h>
#include <stdio.h>

#include <lcm/lcm.h>

#include "emit_table.h"

typedef struct {
    emit_key key; /* camera, group, utime (emit_table.h) */
    char setup[32], unobservable[64], fixed_by[16], fixed_component[64];
    int solved; /* 0: no four-axis solve yet: only dof is known */
    double rotation_axis[3], rotation_axis_sigma_rad, tool_axis[3];
    double fixed_value_mm, fixed_sigma_mm, x_axis_component_mm, y_axis_component_mm;
    double touch_disagreement_mm, touch_disagreement_sigma_mm; /* -1: no touch */
} emit_axis;

/* Subscribe to MDQ_CALIBRATION_AXIS on lcm (each message through emit_axis_take). */
void emit_axis_subscribe(lcm_t *lcm);
/* One encoded calibration_axis_t: 1 taken (or older than its calibration's row: ignored), 0
   bad (counted in emit_axis_nbad). */
int emit_axis_take(const void *buf, int len);
/* The entry of (camera, group), or NULL (six-axis, or none received). */
const emit_axis *emit_axis_find(const char *camera, int group);
/* Messages dropped as bad (undecodable, dof not 4, a solved axis not unit). */
int emit_axis_nbad(void);
/* "four-axis: rotation axis [0.0000 0.2079 0.9781] (base frame, sigma 0.0123 deg); X
   translation along rotation_axis 842.000 mm, fixed by fix-axis (...)" into buf. */
void emit_axis_line(const emit_axis *e, char *buf, size_t n);
/* The four-axis members of a calibration's object, each as ",\n" + indent + member in JSON
   (yaml 0), or "\n" + indent + "name: value" in YAML (1); null where not known. */
void emit_axis_write_members(FILE *f, const emit_axis *e, int yaml, const char *indent);

#endif
