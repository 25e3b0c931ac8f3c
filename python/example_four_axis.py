"""A four-axis robot (SCARA, delta) from Python: partial without a measurement, ok with one.

    PYTHONPATH=python python3 python/example_four_axis.py eih.csv
eih.csv: mdq-calibrate's CSV of an eye-in-hand cell whose robot turns about one axis only
(scripts/gen-four-axis --setup eye-in-hand); docs/python.md, docs/four-axis.md.
"""
import sys
import warnings

import numpy as np
import mdq

d = np.genfromtxt(sys.argv[1], delimiter=",", names=True)
E = [((r["robot_qw"], r["robot_qx"], r["robot_qy"], r["robot_qz"]),
      (r["robot_x"], r["robot_y"], r["robot_z"])) for r in d]      # T_robot_ee, mm
C = [((r["cam_qw"], r["cam_qx"], r["cam_qy"], r["cam_qz"]),
      (r["cam_x"], r["cam_y"], r["cam_z"])) for r in d]            # T_cam_target, mm

with warnings.catch_warnings():
    warnings.simplefilter("ignore", mdq.CalibrationWarning)       # partial: not usable as is
    r = mdq.calibrate(E, C, setup="eye-in-hand")
print(r.status, "dof", r.dof, "axis", r.rotation_axis.round(4), "-", r.unobservable)

# the board's origin touched with a pointed tool: the TCP the pendant shows (mm, base frame)
r = mdq.calibrate(E, C, setup="eye-in-hand", touch=(420.3, 35.0, -310.0), touch_sigma_mm=0.5)
print(r.status, "fixed by", r.fixed_by, "- X (mm):", r.X.t.round(3),
      "sigma %.3f mm" % r.sigma_translation_mm)
print("touch check: %.3f mm off across the axis (sigma %.3f)"
      % (r.touch_disagreement_mm, r.touch_disagreement_sigma_mm))

# or a length: Y's translation along the rotation axis (the board's height, Z on the pendant)
r = mdq.calibrate(E, C, setup="eye-in-hand", fix_axis=("Y", -310.0))
print(r.status, "fixed by", r.fixed_by, "- X along the tool axis %.3f mm" % r.x_axis_component_mm)

try:
    mdq.calibrate(E, C, setup="eye-to-hand", touch=(420.3, 35.0, -310.0))
except mdq.Error as e:
    print("refused:", e)
