"""mdq.calibrate: hand-eye calibration of paired poses, the result mdq-calibrate prints.

The solve, the judge (status ok / weak / ambiguous / inconsistent / too-few / degenerate /
failed / partial, the message, the convention diagnosis) and the JSON fields are libmdqpy.so's
(python/mdqpy.c over lib/ and drivers/result/judge.c, judge_json.c), the same code as
mdq-calibrate's: this module only converts the input and parses the JSON it returns.
"""
import ctypes
import json
import warnings

import numpy as np

from ._lib import Error, check, lib, ptr
from ._dq import DQ

# JSON fields that are arrays of numbers (returned as numpy arrays).
_ARRAY_FIELDS = frozenset([
    "dual_quaternion", "rotation_quaternion", "translation_mm", "matrix",
    "Y_dual_quaternion", "eigenvalues", "suggested_axis", "closed_form_dual_quaternion",
    "alternative_dual_quaternion", "rotation_axis", "tool_axis", "touch_mm"])


class CalibrationError(Error):
    """No transform: status too-few, degenerate or failed (mdq-calibrate's exit 1).
    .status is the status name, .result the fields (X null) when the judge ran."""

    def __init__(self, message, status="failed", result=None):
        super().__init__(message)
        self.status = status
        self.result = result


class CalibrationWarning(UserWarning):
    """A result that must not be used as is: status ambiguous, inconsistent or partial (a
    four-axis robot whose one unobservable length was not measured) (exit 3)."""


class Fields(dict):
    """A JSON object as a dict and as attributes (f["message"] == f.message)."""

    def __getattr__(self, name):
        try:
            return self[name]
        except KeyError:
            raise AttributeError(name) from None


class Result(Fields):
    """mdq-calibrate's JSON fields, as a dict and as attributes (r["status"] == r.status,
    r.diagnosis.message, r.samples_detail[0].outlier).

    Number arrays are numpy arrays (matrix 4x4, lengths in mm); null is None. Beyond the
    JSON: X / Y as mdq.DQ (mm), exit_code (mdq-calibrate's: 0 ok/weak, 3 ambiguous/
    inconsistent/partial, 1 no transform), usable (status ok or weak), json (the raw text)."""

    @property
    def X(self):
        """X = T_robot_cam (eye-to-hand) or T_ee_cam (eye-in-hand), mm; None without X."""
        x = self.get("dual_quaternion")
        return None if x is None else DQ._raw(np.array(x, dtype=np.float64))

    @property
    def Y(self):
        """Y = T_ee_target (eye-to-hand) or T_robot_target (eye-in-hand), mm (refined)."""
        y = self.get("Y_dual_quaternion")
        return None if y is None else DQ._raw(np.array(y, dtype=np.float64))

    def X_matrix(self, units="mm"):
        """X as a 4x4 in "mm" or "m"."""
        if self.X is None:
            return None
        return self.X.scaled(_unit_scale(units) ** -1).matrix()

    @property
    def usable(self):
        return self.get("status") in ("ok", "weak")

    def __repr__(self):
        return f"<mdq.Result {self.get('status')} {self.get('transform')}: {self.get('message')}>"


def _unit_scale(u):
    if u == "mm":
        return 1.0
    if u == "m":
        return 1000.0
    raise Error(f"unknown units {u!r} (mm or m)")


def _pose_qt(item, what):
    """One pose -> (q w-first, t) in the caller's unit, checked by libmdq (Error names it)."""
    if isinstance(item, DQ):
        return item.q, item.t
    q, x = np.empty(4), np.empty(8)
    if isinstance(item, (tuple, list)) and len(item) == 2:
        r, t = (np.ascontiguousarray(np.asarray(v, dtype=np.float64)) for v in item)
        if t.shape != (3,):
            raise Error(f"{what}: translation of shape {t.shape}, expected (3,)")
        if r.shape == (4,):   # (q, t): q = [w, x, y, z], used as given (as a CSV row)
            check(lib.mdq_dq_from_qt(ptr(r), ptr(t), ptr(x)), what)
            return r, t
        if r.shape != (3, 3):
            raise Error(f"{what}: expected (R 3x3, t) or (q [w,x,y,z], t), got R of shape "
                        f"{r.shape}")
        check(lib.mdq_dq_from_rt(ptr(r), ptr(t), ptr(x)), what)
        check(lib.mdq_q_from_matrix(ptr(r), ptr(q)), what)
        return q, t
    a = np.ascontiguousarray(np.asarray(item, dtype=np.float64))
    if a.shape == (4, 4):
        check(lib.mdq_dq_from_matrix4(ptr(a), ptr(x)), what)   # also the bottom row
        R = np.ascontiguousarray(a[:3, :3])
        check(lib.mdq_q_from_matrix(ptr(R), ptr(q)), what)
        return q, a[:3, 3].copy()
    if a.shape == (8,):
        t = np.empty(3)
        check(lib.mdq_dq_check_unit(ptr(a)), what)
        check(lib.mdq_dq_translation(ptr(a), ptr(t)), what)
        return a[:4].copy(), t
    raise Error(f"{what}: expected a 4x4 matrix, an (R, t) or (q, t) pair, an 8-vector "
                f"dual quaternion or an mdq.DQ, got shape {a.shape}")


def _poses(arg, what):
    """(N,4,4) matrices, (N,8) dual quaternions (w-first) or a sequence of poses ->
    q (N,4), t (N,3), C-contiguous float64."""
    items = None
    if isinstance(arg, np.ndarray):
        if arg.ndim == 3 and arg.shape[1:] == (4, 4) or arg.ndim == 2 and arg.shape[1] == 8:
            items = list(arg)
        elif arg.ndim == 2 and arg.shape == (4, 4) or arg.ndim == 1:
            raise Error(f"{what}: one pose of shape {arg.shape}; pass N poses, "
                        f"shape (N,4,4) or (N,8)")
        else:
            raise Error(f"{what}: expected shape (N,4,4) or (N,8), got {arg.shape}")
    else:
        try:
            items = list(arg)
        except TypeError:
            raise Error(f"{what}: expected a sequence of poses, got {type(arg).__name__}") \
                from None
    q = np.empty((len(items), 4))
    t = np.empty((len(items), 3))
    for i, item in enumerate(items):
        try:
            q[i], t[i] = _pose_qt(item, f"{what}[{i}]")
        except Error:
            raise
        except (TypeError, ValueError) as e:
            raise Error(f"{what}[{i}]: not a pose ({e})") from None
    return np.ascontiguousarray(q), np.ascontiguousarray(t)


def _parse(text):
    raw = json.loads(text, object_hook=Fields)
    r = Result()
    for k, v in raw.items():
        r[k] = np.array(v, dtype=np.float64) if k in _ARRAY_FIELDS and v is not None else v
    dict.__setattr__(r, "json", text)
    return r


def _four_axis(dof, fix_axis, fix_axis_sigma_mm, touch, touch_sigma_mm):
    """The four-axis options as mdqpy_calibrate_4dof takes them (its judge parses and checks
    the values): dof int, fix_axis "X=MM" / "Y=MM" or None, touch "x y z" or None, sigmas
    float (NaN: not given)."""
    if dof is None:
        dof = 0
    elif isinstance(dof, bool) or not isinstance(dof, (int, np.integer)):
        raise Error(f"dof: expected 4, 6 or None, got {dof!r}")

    def num(v, what):
        try:
            return float(v)
        except (TypeError, ValueError):
            raise Error(f"{what}: expected a number (mm), got {v!r}") from None

    if fix_axis is not None and not isinstance(fix_axis, str):
        try:
            which, mm = fix_axis
        except (TypeError, ValueError):
            raise Error(f"fix_axis: expected (\"X\" or \"Y\", mm) or \"X=MM\", got "
                        f"{fix_axis!r}") from None
        fix_axis = f"{which}={num(mm, 'fix_axis')!r}"
    if touch is not None and not isinstance(touch, str):
        try:
            xyz = [num(v, "touch") for v in touch]
        except TypeError:
            raise Error(f"touch: expected (x, y, z) in mm, got {touch!r}") from None
        if len(xyz) != 3:
            raise Error(f"touch: expected (x, y, z) in mm, got {len(xyz)} numbers")
        touch = " ".join(repr(v) for v in xyz)
    sig = [float("nan") if v is None else num(v, what) for v, what in
           ((fix_axis_sigma_mm, "fix_axis_sigma_mm"), (touch_sigma_mm, "touch_sigma_mm"))]
    enc = (lambda v: None if v is None else v.encode())
    return int(dof), enc(fix_axis), sig[0], enc(touch), sig[1]


def calibrate(T_robot_ee, T_cam_target, setup="eye-to-hand", method="refined", units="mm",
              robot_units=None, cam_units=None, outliers="auto", outlier_threshold=4.0,
              iterations=0, invert_robot=False, invert_cam=False, lines=None, dof=None,
              fix_axis=None, fix_axis_sigma_mm=None, touch=None, touch_sigma_mm=None):
    """Hand-eye calibration, as `mdq-calibrate` (same options, same fields).

    T_robot_ee: N robot poses (flange/TCP in the robot base); T_cam_target: N camera poses
    (board in the camera), paired by index. Each: an array (N,4,4) of matrices or (N,8) of
    w-first dual quaternions, or a sequence of 4x4s, (R, t) pairs, (q, t) pairs with
    q = [w, x, y, z] (passed on as given, like mdq-calibrate's CSV columns) or mdq.DQ.
    setup "eye-to-hand" (X = T_robot_cam, Y = T_ee_target) or "eye-in-hand" (X = T_ee_cam,
    Y = T_robot_target); method "refined" (maximum likelihood with sigmas and outliers) or
    "mdq" (the paper's closed form); units "mm" or "m" for both inputs (robot_units /
    cam_units override one side); outliers "auto" / "off" (or True / False);
    outlier_threshold in robust sigmas; iterations: Algorithm 1 cap (mdq);
    invert_robot / invert_cam: the poses are T_ee_robot / T_target_cam; lines: optional
    N integer labels for rejected_lines and samples_detail (default: 0-based "index").
    Four-axis robots (SCARA, delta: every rotation about one axis; docs/four-axis.md), as
    mdq-calibrate's --dof, --fix-axis, --touch: dof None (detected from the data), 4 or 6;
    fix_axis ("X", mm) or ("Y", mm) (or "X=MM"): X's or Y's translation along its signed
    axis (rotation_axis / tool_axis, as the partial result names them), fix_axis_sigma_mm
    its uncertainty (0); touch (x, y, z) (eye-in-hand only): the TCP in the robot base
    frame touching the board origin, touch_sigma_mm its uncertainty (0.5). These are in mm
    whatever `units` says. Without a measurement four-axis data gives status "partial"
    (a CalibrationWarning; r.unobservable names the length, r.rotation_axis the axis);
    with one, status "ok" and r.fixed_by "fix-axis" / "touch", r.fixed_value_mm.
    Returns a Result (lengths in mm). Raises Error on bad input or options,
    CalibrationError when there is no transform (too-few, degenerate, failed; also a
    fix_axis / touch on data found six-axis, refused as mdq-calibrate refuses it); warns
    CalibrationWarning for ambiguous / inconsistent / partial (the result is returned, not
    usable).
    """
    qe, te = _poses(T_robot_ee, "T_robot_ee")
    qc, tc = _poses(T_cam_target, "T_cam_target")
    if len(qe) != len(qc):
        raise Error(f"T_robot_ee has {len(qe)} poses, T_cam_target {len(qc)}: they pair by "
                    f"index")
    n = len(qe)
    if outliers is True or outliers is False:
        outliers = "auto" if outliers else "off"
    lines_arr = None
    if lines is not None:
        try:
            lines_arr = np.ascontiguousarray(np.asarray(lines, dtype=np.int64).reshape(-1))
        except (TypeError, ValueError, OverflowError):
            raise Error("lines: expected N integers") from None
        if ctypes.sizeof(ctypes.c_long) != 8:
            lines_arr = lines_arr.astype(np.int32)
        if len(lines_arr) != n:
            raise Error(f"lines: {len(lines_arr)} labels for {n} poses")

    def enc(v, what):
        if not isinstance(v, str):
            raise Error(f"{what}: expected a string, got {v!r}")
        return v.encode()

    try:
        thr = float(outlier_threshold)
        its = int(iterations)
    except (TypeError, ValueError):
        raise Error("outlier_threshold and iterations must be numbers") from None
    if its != iterations:
        raise Error(f"iterations: expected an integer, got {iterations!r}")
    out = ctypes.c_void_p()
    err = ctypes.create_string_buffer(512)
    four = _four_axis(dof, fix_axis, fix_axis_sigma_mm, touch, touch_sigma_mm)
    rc = lib.mdqpy_calibrate_4dof(
        enc(setup, "setup"), enc(method, "method"), its, enc(outliers, "outliers"), thr,
        enc(robot_units or units, "units"), enc(cam_units or units, "units"),
        int(bool(invert_robot)), int(bool(invert_cam)), n, ptr(qe), ptr(te), ptr(qc), ptr(tc),
        None if lines_arr is None else lines_arr.ctypes.data_as(ctypes.POINTER(ctypes.c_long)),
        *four, ctypes.byref(out), err, len(err))
    message = err.value.decode(errors="replace")
    if rc < 0:
        raise Error(message)
    try:
        text = ctypes.string_at(out.value).decode()
    finally:
        lib.mdqpy_free(out)
    r = _parse(text)
    dict.__setattr__(r, "exit_code", rc)
    if rc == 1:
        raise CalibrationError(r.get("message", message), r.get("status", "failed"), r)
    if rc == 3:
        warnings.warn(f"mdq.calibrate: {r['status']}: {r['message']}", CalibrationWarning,
                      stacklevel=2)
    return r
