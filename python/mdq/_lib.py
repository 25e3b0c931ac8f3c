"""Finding and loading libmdqpy.so (ctypes), and the prototypes the package calls.

Lookup order (the first that exists wins):
  1. the environment variable MDQ_LIBRARY (a path to libmdqpy.so);
  2. libmdqpy.so next to this package (how `make install` and the .deb place it);
  3. <prefix>/lib/libmdqpy.so for a package installed in <prefix>/lib/python3/dist-packages;
  4. build/lib/libmdqpy.so of the source tree this package sits in (python/mdq -> build/);
  5. ctypes.util.find_library("mdqpy") (ldconfig's cache, LD_LIBRARY_PATH).
"""
import ctypes
import ctypes.util
import os
from pathlib import Path


class Error(ValueError):
    """Bad input or options: the message is one line saying what is wrong."""


def _candidates():
    env = os.environ.get("MDQ_LIBRARY")
    if env:
        yield Path(env)
        return  # an explicit choice is not second-guessed
    here = Path(__file__).resolve().parent
    yield here / "libmdqpy.so"
    yield here.parents[2] / "libmdqpy.so"            # <prefix>/lib/python3/dist-packages/mdq
    yield here.parents[1] / "build" / "lib" / "libmdqpy.so"   # <repo>/python/mdq
    found = ctypes.util.find_library("mdqpy")
    if found:
        yield Path(found)


def _load():
    tried = []
    for path in _candidates():
        if path.is_absolute() and not path.exists():
            tried.append(str(path))
            continue
        try:
            return ctypes.CDLL(str(path))
        except OSError as e:
            tried.append(f"{path} ({e})")
    raise ImportError("mdq: libmdqpy.so not found (tried: " + ", ".join(tried) +
                      "); build it with `make` or set MDQ_LIBRARY=/path/to/libmdqpy.so")


lib = _load()

_D = ctypes.POINTER(ctypes.c_double)
_L = ctypes.POINTER(ctypes.c_long)

# mdq_status f(...) for the libmdq calls the DQ class uses: (name, argument count).
for _name, _nargs in [
        ("mdq_dq_mul", 3), ("mdq_dq_conj", 2), ("mdq_dq_inv", 2), ("mdq_dq_normalize", 2),
        ("mdq_dq_check_unit", 1), ("mdq_dq_from_rt", 3), ("mdq_dq_from_qt", 3),
        ("mdq_dq_to_rt", 3), ("mdq_dq_from_matrix4", 2), ("mdq_dq_to_matrix4", 2),
        ("mdq_dq_rotation", 2), ("mdq_dq_translation", 2), ("mdq_dq_canonical", 2),
        ("mdq_q_from_matrix", 2), ("mdq_q_to_matrix", 2)]:
    _f = getattr(lib, _name)
    _f.argtypes = [_D] * _nargs
    _f.restype = ctypes.c_int

lib.mdq_dq_rotation_angle.argtypes = [_D, _D]
lib.mdq_dq_rotation_angle.restype = ctypes.c_int
lib.mdq_status_str.argtypes = [ctypes.c_int]
lib.mdq_status_str.restype = ctypes.c_char_p
lib.mdq_status_name.argtypes = [ctypes.c_int]
lib.mdq_status_name.restype = ctypes.c_char_p

lib.mdqpy_calibrate.argtypes = [
    ctypes.c_char_p, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_double,
    ctypes.c_char_p, ctypes.c_char_p, ctypes.c_int, ctypes.c_int, ctypes.c_long,
    _D, _D, _D, _D, _L, ctypes.POINTER(ctypes.c_void_p), ctypes.c_char_p, ctypes.c_size_t]
lib.mdqpy_calibrate.restype = ctypes.c_int
lib.mdqpy_calibrate_4dof.argtypes = lib.mdqpy_calibrate.argtypes[:15] + [
    ctypes.c_int, ctypes.c_char_p, ctypes.c_double, ctypes.c_char_p, ctypes.c_double] + \
    lib.mdqpy_calibrate.argtypes[15:]
lib.mdqpy_calibrate_4dof.restype = ctypes.c_int
lib.mdqpy_free.argtypes = [ctypes.c_void_p]
lib.mdqpy_free.restype = None
lib.mdqpy_version.argtypes = []
lib.mdqpy_version.restype = ctypes.c_char_p


def ptr(a):
    """ctypes double* into a C-contiguous float64 numpy array (kept alive by the caller)."""
    return a.ctypes.data_as(_D)


def check(status, what):
    """Raise Error('<what>: <libmdq's reason>') unless status is MDQ_OK."""
    if status != 0:
        raise Error(f"{what}: {lib.mdq_status_str(status).decode()}")
