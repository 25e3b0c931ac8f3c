/* wire.h - structural checks of raw LCM buffers before the lcm-gen decode (core layer,
   wire.c): bounded string lengths with a terminating NUL, bounded counts, exact size.
   0 ok, -1 bad. */
#ifndef MDQD_WIRE_H
#define MDQD_WIRE_H

int mdqd_wire_fs100_pose(const void *buf, int len);
int mdqd_wire_tag_detections(const void *buf, int len, int max_detections);
int mdqd_wire_target_pose(const void *buf, int len);
int mdqd_wire_calibration(const void *buf, int len);
int mdqd_wire_sample(const void *buf, int len);
int mdqd_wire_sample_corners(const void *buf, int len, int max_tags); /* reproj_live.c */
int mdqd_wire_guidance(const void *buf, int len); /* mdq-emit reads it */
int mdqd_wire_calibration_axis(const void *buf, int len); /* mdq-emit reads it */
int mdqd_wire_drift(const void *buf, int len);            /* mdq-emit reads it */
int mdqd_wire_target_pose_cov(const void *buf, int len);
int mdqd_wire_sample_cov(const void *buf, int len);

#endif /* MDQD_WIRE_H */
