"""mdq: dual-quaternion hand-eye calibration (libmdq) from Python.

    import mdq
    r = mdq.calibrate(T_robot_ee, T_cam_target, setup="eye-to-hand", units="m")
    r.status, r.message          # "ok" / "weak" / ... and what to do
    r.X.matrix()                 # X = T_robot_cam (eye-to-hand) or T_ee_cam, in mm
    r.X.scaled(1e-3).ros()       # x y z qx qy qz qw in metres (ROS order)

Conventions (lib/mdq.h): T_a_b is the pose of frame b in frame a; quaternions are
w-first [w, x, y, z] except in DQ.ros()/from_ros (x y z qx qy qz qw); dual quaternions
[w x y z | w' x' y' z']; results in millimetres. Everything is computed by libmdqpy.so
(libmdq and mdq-calibrate's judge), found as described in mdq._lib.
"""
try:
    import numpy as _np  # noqa: F401  (every array in and out is a numpy array)
except ImportError as _e:
    raise ModuleNotFoundError(
        "mdq needs numpy, which this python3 (%s) does not have: with Debian's python3 "
        "`apt-get install python3-numpy`; in a virtualenv or pyenv `python3 -m pip install "
        "numpy`" % __import__("sys").executable, name="numpy") from _e
del _np

from ._lib import Error, lib as _cdll
from ._calibrate import CalibrationError, CalibrationWarning, Result, calibrate
from ._dq import DQ

for _c in (DQ, Result, Error, CalibrationError, CalibrationWarning):
    _c.__module__ = "mdq"   # tracebacks and reprs say mdq.Error, not mdq._lib.Error
del _c

__version__ = _cdll.mdqpy_version().decode()
__all__ = ["DQ", "calibrate", "Result", "Error", "CalibrationError", "CalibrationWarning"]
