"""mdq.DQ: a unit dual quaternion (a rigid transform), every operation a libmdq call.

Conventions are lib/mdq.h's: the 8 values are {w, x, y, z | w', x', y', z'} = P + eps D,
scalar FIRST (w-first), Hamilton product, D = 1/2 t P. A DQ named T_a_b is the pose of
frame b in frame a (p_a = T_a_b p_b); a * b composes T_a_b * T_b_c = T_a_c. The
translation is in whatever length unit it was made from (mdq.calibrate returns mm).
ROS order is x y z qx qy qz qw (translation, then the quaternion scalar LAST).
"""
import numpy as np

from ._lib import Error, check, lib, ptr


def _vec(v, n, what):
    a = np.ascontiguousarray(np.asarray(v, dtype=np.float64))
    if a.size != n:
        raise Error(f"{what}: expected {n} numbers, got shape {a.shape}")
    return a.reshape(-1).copy()


def _mat(v, shape, what):
    a = np.ascontiguousarray(np.asarray(v, dtype=np.float64))
    if a.shape != shape:
        raise Error(f"{what}: expected shape {shape}, got {a.shape}")
    return a.copy()


class DQ:
    """Unit dual quaternion, w-first: DQ([w, x, y, z, w', x', y', z'])."""

    __slots__ = ("_x",)

    def __init__(self, x):
        a = _vec(x, 8, "DQ")
        check(lib.mdq_dq_check_unit(ptr(a)), "DQ")
        out = np.empty(8)
        check(lib.mdq_dq_normalize(ptr(a), ptr(out)), "DQ")
        self._x = out

    @classmethod
    def _raw(cls, x):
        d = cls.__new__(cls)
        d._x = x
        return d

    # ------------------------------------------------------------ constructors --
    @classmethod
    def identity(cls):
        return cls._raw(np.array([1.0, 0, 0, 0, 0, 0, 0, 0]))

    @classmethod
    def from_matrix(cls, T):
        """From a 4x4 homogeneous matrix (orthonormal R, bottom row 0 0 0 1)."""
        T = _mat(T, (4, 4), "DQ.from_matrix")
        out = np.empty(8)
        check(lib.mdq_dq_from_matrix4(ptr(T), ptr(out)), "DQ.from_matrix")
        return cls._raw(out)

    @classmethod
    def from_rt(cls, R, t):
        """From a 3x3 rotation matrix and a translation."""
        R = _mat(R, (3, 3), "DQ.from_rt R")
        t = _vec(t, 3, "DQ.from_rt t")
        out = np.empty(8)
        check(lib.mdq_dq_from_rt(ptr(R), ptr(t), ptr(out)), "DQ.from_rt")
        return cls._raw(out)

    @classmethod
    def from_qt(cls, q, t):
        """From a quaternion [w, x, y, z] (w FIRST, norm within 1e-3) and a translation."""
        q = _vec(q, 4, "DQ.from_qt q")
        t = _vec(t, 3, "DQ.from_qt t")
        out = np.empty(8)
        check(lib.mdq_dq_from_qt(ptr(q), ptr(t), ptr(out)), "DQ.from_qt")
        return cls._raw(out)

    @classmethod
    def from_ros(cls, v):
        """From ROS order x y z qx qy qz qw: 7 numbers or a string "x y z qx qy qz qw"."""
        if isinstance(v, str):
            try:
                v = [float(s) for s in v.replace(",", " ").split()]
            except ValueError:
                raise Error(f"DQ.from_ros: not 7 numbers: {v!r}") from None
        a = _vec(v, 7, "DQ.from_ros")
        return cls.from_qt([a[6], a[3], a[4], a[5]], a[:3])

    # ---------------------------------------------------------------- views --
    @property
    def dq(self):
        """The 8 values, w-first (a copy)."""
        return self._x.copy()

    def __array__(self, dtype=None, copy=None):
        return self._x.astype(dtype) if dtype else self._x.copy()

    @property
    def q(self):
        """Rotation quaternion [w, x, y, z] (P)."""
        out = np.empty(4)
        check(lib.mdq_dq_rotation(ptr(self._x), ptr(out)), "DQ.q")
        return out

    @property
    def t(self):
        """Translation t = 2 D P*."""
        out = np.empty(3)
        check(lib.mdq_dq_translation(ptr(self._x), ptr(out)), "DQ.t")
        return out

    @property
    def R(self):
        return self.rt()[0]

    def rt(self):
        """(R 3x3, t 3)."""
        R, t = np.empty(9), np.empty(3)
        check(lib.mdq_dq_to_rt(ptr(self._x), ptr(R), ptr(t)), "DQ.rt")
        return R.reshape(3, 3), t

    def matrix(self):
        """4x4 homogeneous matrix."""
        out = np.empty(16)
        check(lib.mdq_dq_to_matrix4(ptr(self._x), ptr(out)), "DQ.matrix")
        return out.reshape(4, 4)

    def ros(self):
        """[x, y, z, qx, qy, qz, qw] (ROS / tf2 order, scalar LAST)."""
        q, t = self.q, self.t
        return np.array([t[0], t[1], t[2], q[1], q[2], q[3], q[0]])

    def ros_string(self):
        """"x y z qx qy qz qw" with every digit (%.17g)."""
        return " ".join("%.17g" % v for v in self.ros())

    @property
    def angle(self):
        """Rotation angle in [0, pi] (rad)."""
        out = np.empty(1)
        check(lib.mdq_dq_rotation_angle(ptr(self._x), ptr(out)), "DQ.angle")
        return float(out[0])

    # ----------------------------------------------------------- operations --
    def __mul__(self, other):
        if not isinstance(other, DQ):
            return NotImplemented
        out = np.empty(8)
        check(lib.mdq_dq_mul(ptr(self._x), ptr(other._x), ptr(out)), "DQ *")
        return DQ._raw(out)

    def inv(self):
        """Inverse transform (T_a_b -> T_b_a)."""
        out = np.empty(8)
        check(lib.mdq_dq_inv(ptr(self._x), ptr(out)), "DQ.inv")
        return DQ._raw(out)

    def conj(self):
        """P* + eps D* (the inverse for a unit dual quaternion)."""
        out = np.empty(8)
        check(lib.mdq_dq_conj(ptr(self._x), ptr(out)), "DQ.conj")
        return DQ._raw(out)

    def canonical(self):
        """The same transform with P.w >= 0 (q and -q are one rotation)."""
        out = np.empty(8)
        check(lib.mdq_dq_canonical(ptr(self._x), ptr(out)), "DQ.canonical")
        return DQ._raw(out)

    def scaled(self, k):
        """The same rotation with the translation times k (mm -> m: k = 0.001)."""
        return DQ.from_qt(self.q, self.t * float(k))

    def isclose(self, other, rtol=1e-9, atol=1e-12):
        """Same transform within tolerance, either sign of the 8-vector."""
        a, b = self._x, np.asarray(other, dtype=np.float64).reshape(-1)
        return bool(np.allclose(a, b, rtol, atol) or np.allclose(a, -b, rtol, atol))

    def __repr__(self):
        return "DQ([" + ", ".join("%.17g" % v for v in self._x) + "])"
