"""The README's Python example: calibrate the shipped jhu pairs (eye-to-hand, metres)."""
import sys

import numpy as np

import mdq

path = sys.argv[1] if len(sys.argv) > 1 else "examples/jhu_pairs.csv"
d = np.genfromtxt(path, delimiter=",", names=True, skip_header=4)   # 4 comment lines
# (q, t) per station, q = [w, x, y, z]: T_robot_ee (robot base -> flange), T_cam_target
E = [((r["robot_qw"], r["robot_qx"], r["robot_qy"], r["robot_qz"]),
      (r["robot_x"], r["robot_y"], r["robot_z"])) for r in d]
C = [((r["cam_qw"], r["cam_qx"], r["cam_qy"], r["cam_qz"]),
      (r["cam_x"], r["cam_y"], r["cam_z"])) for r in d]

r = mdq.calibrate(E, C, setup="eye-to-hand", method="refined", units="m")
print(r.status, "-", r.message, "-", r.samples, "samples, outliers:", r.rejected_lines)
print("X =", r.transform, "(mm):")
print(np.array2string(r.X.matrix(), precision=4, suppress_small=True))
print("sigma %.3f mm, %.4f deg" % (r.sigma_translation_mm, np.degrees(r.sigma_rotation_rad)))
print("ROS x y z qx qy qz qw (m):", " ".join("%.6f" % v for v in r.X.scaled(1e-3).ros()))
print("diagnosis:", r.diagnosis["message"])
