/* calib_axis.h - the four-axis part of a calibration on its own message (calibration layer).
   calibration_t has no field for a four-axis robot's rotation axis or for what fixed its one
   unobservable length (docs/four-axis.md), and its fingerprint is a contract; so next to each
   calibration_t of a four-axis calibration (config dof: 4, or detected from the data) mdqd
   publishes a calibration_axis_t (lcmtypes/calibration_axis_t.lcm) on MDQD_AXIS_CHANNEL with
   the same utime, camera and group. Six-axis calibrations publish none. */
#ifndef MDQD_CALIB_AXIS_H
#define MDQD_CALIB_AXIS_H

#include <stdint.h>

#include "judge.h"

#define MDQD_AXIS_CHANNEL "MDQ_CALIBRATION_AXIS"

struct mdqd_cal;

/* Publishes calibration k's calibration_axis_t when it is four-axis: o->dof is 4, or j (its
   judgement; NULL when not judged yet) ran the four-axis solve. No publisher: nothing. */
void mdqd_axis_publish(struct mdqd_cal *d, int k, int64_t utime, const res_judge_options *o,
                       const res_judgement *j);

#endif
