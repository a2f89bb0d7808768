"""The C hot path's binary interface: the ``wc_hot`` struct's mirror, the library, array pointers.

:class:`Hot` lays out, field by field, the struct ``_hotpath.c`` reads (``WC_MAX_NU``,
``WC_MAX_ROWS`` and the point count are its fixed array sizes); :func:`library` loads the compiled
``_hotpath`` extension once. :class:`~wallclimb.control.hotpath.HotPath` fills the struct; the
effort and grip-force meters and the PD targets' ramps call the same library.
"""

from __future__ import annotations

import ctypes
import importlib.machinery
from pathlib import Path

import numpy as np

from wallclimb.errors import WallclimbError

_P = ctypes.c_void_p
MAX_POINTS = 8
MAX_NU = 64  # WC_MAX_NU in _hotpath.c
MAX_ROWS = 48  # WC_MAX_ROWS


class Hot(ctypes.Structure):
    """The ``wc_hot`` struct of ``_hotpath.c``, field for field (``_P``: a pointer into a live array)."""

    _fields_ = [
        ("nu", ctypes.c_int),
        ("nball", ctypes.c_int),
        ("xmat", _P),
        ("xanchor", _P),
        ("subtree_com", _P),
        ("subtree_linvel", _P),
        ("cvel", _P),
        ("qpos", _P),
        ("actuator_length", _P),
        ("ctrl", _P),
        ("dof_body", _P),
        ("dof_joint", _P),
        ("dof_axis", _P),
        ("dof_mass", _P),
        ("inv_kp", _P),
        ("ball_qadr", _P),
        ("ball_acts", _P),
        ("ball_gear", _P),
        ("root_body", ctypes.c_int),
        ("torso_body", ctypes.c_int),
        ("weight_n", ctypes.c_double),
        ("gravity", ctypes.c_double),
        ("kx", ctypes.c_double),
        ("dx", ctypes.c_double),
        ("ky", ctypes.c_double),
        ("dy", ctypes.c_double),
        ("kr", ctypes.c_double),
        ("dr", ctypes.c_double),
        ("wall_distance_m", ctypes.c_double),
        ("line_y_m", ctypes.c_double),
        ("npoints", ctypes.c_int),
        ("points", _P),
        ("weights", _P),
        ("point_effector", _P),
        ("path_mask", _P),
        ("centroid", _P),
        ("inverse", _P),
        ("sum_weights", ctypes.c_double),
        ("ntouch", ctypes.c_int),
        ("touch_points", _P),
        ("touch_forces", _P),
        ("touch_mask", _P),
        ("angle", _P),
        ("angle_mask", _P),
        ("spring_max", _P),
        ("target_quat", _P),
        ("ball_active", _P),
        ("xquat", _P),
        ("npose", ctypes.c_int),
        ("pose_parent", _P),
        ("pose_parts", _P),
        ("pose_desired", _P),
        ("pose_out", _P),
        ("axis_world", _P),
        ("feedforward", _P),
        ("grip_force", _P),
        ("wrench", _P),
        ("distribution", ctypes.c_int),
        ("inv_limit", _P),
        ("wrench_weights", _P),
        ("regularisation", ctypes.c_double),
        ("effort_weight", ctypes.c_double),
        ("nrows", ctypes.c_int),
        ("row_effector", _P),
        ("row_dir", _P),
        ("row_bound", _P),
        ("caps", _P),
        ("point_force", _P),
        ("sweeps", ctypes.c_int),
        ("touch_bounded", ctypes.c_int),
        ("touch_fraction", ctypes.c_double),
        ("actuator_velocity", _P),
        ("bias_velocity", _P),
        ("limit", _P),
        ("touch_scale", _P),
        ("site_xpos", _P),
        ("touch_effector", _P),
        ("effector_site", _P),
        ("effector_root", _P),
        ("effector_body", _P),
        ("touch_kp", _P),
        ("touch_kd", _P),
        ("y_min", ctypes.c_double),
        ("y_max", ctypes.c_double),
        ("z_min", ctypes.c_double),
        ("z_max", ctypes.c_double),
        ("touch_given", ctypes.c_int),
        ("damping_max", _P),
        ("nv", ctypes.c_int),
        ("qvel", _P),
        ("velocity_map", _P),
    ]


def _library() -> ctypes.CDLL:
    here = Path(__file__).parent
    for suffix in importlib.machinery.EXTENSION_SUFFIXES:
        path = here / f"_hotpath{suffix}"
        if path.exists():
            lib = ctypes.CDLL(str(path))
            for fn in (lib.wc_tick, lib.wc_pose_metrics):
                fn.argtypes = [ctypes.POINTER(Hot)]
                fn.restype = None
            return lib
    raise WallclimbError(f"wallclimb's compiled hot path is missing in {here}; reinstall with `pip install -e .`")


_LIB: ctypes.CDLL | None = None


def library() -> ctypes.CDLL:
    """The compiled hot path (loaded once)."""
    global _LIB
    if _LIB is None:
        _LIB = _library()
    return _LIB


def ptr(a: np.ndarray) -> int:
    """The address of ``a``'s data, for a pointer field (``a`` must be C-contiguous)."""
    if not a.flags.c_contiguous:
        raise ValueError("hot-path arrays must be C-contiguous")
    return int(a.ctypes.data)
