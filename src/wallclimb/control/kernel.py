"""The one binding of the C kernel (``_hotpath.c``): its structs' ctypes mirrors, checked, and the library.

The kernel's structs are mirrored here and only here: :class:`Hot` (``wc_hot``, the control tick),
:class:`EffortState` (``wc_effort``, the effort meter), :class:`RampState` (``wc_ramp``, a limb's ramp of
PD targets), :class:`GripMeterState` (``wc_grip_meter``, the grip-force meter),
:class:`GripLimitsState` (``wc_grip_limits``, grip strength's judge), :class:`GripWindowsState`
(``wc_grip_windows``, a route's 20 ms grip-force windows) and :class:`OneSidedState` (``wc_one_sided``, a
route's one-sided feet). The C library
exports a layout table (``wc_layout``: each struct's size, every field's offset and size, from
``offsetof`` and ``sizeof``); :func:`library` checks every mirror against it, field by field, when it
loads the library, and refuses a mirror that differs (:class:`KernelLayoutError` names the fields).
A field added to, removed from or moved in a C struct without its mirror therefore stops the
import instead of corrupting data silently. The C reads ``mjModel`` / ``mjData`` through MuJoCo's headers,
so the library also refuses to load under another MuJoCo version than the one it was built with.
"""

from __future__ import annotations

import ctypes
import importlib.machinery
from pathlib import Path

import mujoco
import numpy as np

from wallclimb.errors import WallclimbError

_P = ctypes.c_void_p
MAX_POINTS = 8  # WC_MAX_VARS / 3 in _hotpath.c
MAX_NU = 64  # WC_MAX_NU
MAX_ROWS = 48  # WC_MAX_ROWS
MAX_EFFECTORS = 4  # WC_MAX_EFFECTORS


class KernelLayoutError(WallclimbError):
    """A ctypes mirror does not match the C struct it mirrors (the library and the package disagree)."""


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
        ("target_given", _P),
        ("target_point", _P),
        ("target_normal", _P),
        ("approach_m", ctypes.c_double),
        ("standoff_m", ctypes.c_double),
        ("damping_max", _P),
        ("nv", ctypes.c_int),
        ("qvel", _P),
        ("velocity_map", _P),
    ]


class EffortState(ctypes.Structure):
    """The ``wc_effort`` struct: the effort meter's inputs and sums (:mod:`wallclimb.simulation.effort`)."""

    _fields_ = [
        ("nu", ctypes.c_int),
        ("force", _P),
        ("velocity", _P),
        ("inv_limit", _P),
        ("dt", ctypes.c_double),
        ("rms_sum", ctypes.c_double),
        ("work", ctypes.c_double),
        ("ticks", ctypes.c_long),
    ]


class RampState(ctypes.Structure):
    """The ``wc_ramp`` struct: one limb's ramp of PD targets (:mod:`wallclimb.control.move_ramp`)."""

    _fields_ = [
        ("nhinge", ctypes.c_int),
        ("nball", ctypes.c_int),
        ("hinges", _P),
        ("start", _P),
        ("span", _P),
        ("balls", _P),
        ("qa", _P),
        ("qb", _P),
        ("th", _P),
        ("sin_th", _P),
        ("angle", _P),
        ("quat", _P),
        ("t0", ctypes.c_double),
        ("length", ctypes.c_double),
        ("profile", ctypes.c_int),
    ]


class GripMeterState(ctypes.Structure):
    """The ``wc_grip_meter`` struct: the grip-force meter's ring buffer and peaks
    (:mod:`wallclimb.simulation.grip_forces`)."""

    _fields_ = [
        ("neff", ctypes.c_int),
        ("window", ctypes.c_int),
        ("eq_effector", _P),
        ("ring", _P),
        ("sum", _P),
        ("peak", _P),
        ("peak_average", _P),
        ("slot", ctypes.c_int),
        ("ticks", ctypes.c_long),
    ]


class ControlState(ctypes.Structure):
    """The ``wc_control`` struct: the part of a control tick that runs at every tick (ramps, release caps,
    ``wc_tick``; :meth:`wallclimb.control.hotpath.HotPath.control_tick`)."""

    _fields_ = [
        ("model", _P),
        ("data", _P),
        ("subtree_vel", _P),
        ("hot", _P),
        ("ramp", _P),
        ("nrelease", ctypes.c_int),
        ("release_effector", _P),
        ("release_t0", _P),
        ("release_t1", _P),
        ("release_f0", _P),
        ("release_cap", _P),
        ("nclose", ctypes.c_int),
        ("close_site", _P),
        ("close_from", _P),
        ("close_to", _P),
        ("close_t0", _P),
        ("close_t1", _P),
    ]


class MetricsState(ctypes.Structure):
    """The ``wc_metrics`` struct: a run's per-tick measurements (:class:`wallclimb.simulation.metrics.ClimbMetrics`)."""

    _fields_ = [
        ("nu", ctypes.c_int),
        ("com", _P),
        ("actuator_force", _P),
        ("peak_torque", _P),
        ("fall_drop_m", ctypes.c_double),
        ("com_z", ctypes.c_double),
        ("max_com_z", ctypes.c_double),
        ("fell", ctypes.c_int),
        ("fall_time_s", ctypes.c_double),
        ("saturation", _P),
        ("saturated_samples", _P),
        ("samples", ctypes.c_long),
        ("wall_geom", ctypes.c_int),
        ("torso_body", ctypes.c_int),
        ("max_wall_penetration_m", ctypes.c_double),
        ("max_torso_yaw_deg", ctypes.c_double),
        ("max_torso_roll_deg", ctypes.c_double),
    ]


class GripLimitsState(ctypes.Structure):
    """The ``wc_grip_limits`` struct: grip strength's loads and their excess over each hold's limit
    (:mod:`wallclimb.control.grip_load`)."""

    _fields_ = [
        ("model", _P),
        ("contact_force", _P),
        ("neff", ctypes.c_int),
        ("eq_effector", _P),
        ("eq_point", _P),
        ("effector_geom", _P),
        ("wall_geom", ctypes.c_int),
        ("holding", _P),
        ("is_hand", _P),
        ("judged", _P),
        ("pull_n", _P),
        ("friction", _P),
        ("normal", _P),
        ("up", _P),
        ("tolerance_n", ctypes.c_double),
        ("grip_n", _P),
        ("point_n", _P),
        ("contact_n", _P),
        ("excess", _P),
        ("slip", _P),
        ("over_s", _P),
        ("max_overload_s", _P),
        ("limit_s", _P),
    ]


class GripWindowsState(ctypes.Structure):
    """The ``wc_grip_windows`` struct: a route's 20 ms grip-force windows (:mod:`wallclimb.control.grip_windows`)."""

    _fields_ = [
        ("neff", ctypes.c_int),
        ("window", ctypes.c_int),
        ("grip_n", _P),
        ("holding", _P),
        ("bound_n", _P),
        ("ring", _P),
        ("ring_bound", _P),
        ("held_ticks", _P),
        ("at", ctypes.c_int),
        ("peak_n", _P),
        ("peak_ratio", _P),
        ("capacity", ctypes.c_int),
        ("nmeans", ctypes.c_int),
        ("means", _P),
        ("mean_effector", _P),
    ]


class OneSidedState(ctypes.Structure):
    """The ``wc_one_sided`` struct: a route's one-sided feet (:mod:`wallclimb.control.route_support`)."""

    _fields_ = [
        ("neff", ctypes.c_int),
        ("is_foot", _P),
        ("normal", _P),
        ("up", _P),
        ("friction", _P),
        ("tolerance_n", ctypes.c_double),
        ("npoints", _P),
        ("points", _P),
        ("weights", _P),
        ("point_effector", _P),
        ("centroid", _P),
        ("inverse", _P),
        ("sum_weights", _P),
        ("pulled", _P),
        ("dropped_ticks", _P),
        ("wrench_fresh", ctypes.c_int),
    ]


class LoopState(ctypes.Structure):
    """The ``wc_loop`` struct: the stepping loop and its wake conditions (:mod:`wallclimb.simulation.stepping`)."""

    _fields_ = [
        ("model", _P),
        ("data", _P),
        ("step", _P),
        ("control", _P),
        ("grip", _P),
        ("metrics", _P),
        ("effort", _P),
        ("substeps", ctypes.c_int),
        ("steps_left", ctypes.c_int),
        ("ticks", ctypes.c_long),
        ("budget_s", ctypes.c_double),
        ("nwarning", ctypes.c_int),
        ("warning", _P),
        ("every_tick", ctypes.c_int),
        ("wake_s", ctypes.c_double),
        ("nwatch", ctypes.c_int),
        ("watch_metric", _P),
        ("watch_below", _P),
        ("ntouch", ctypes.c_int),
        ("touch_geom", _P),
        ("wall_geom", ctypes.c_int),
        ("limits", _P),
        ("windows", _P),
        ("one_sided", _P),
        ("holding_key", ctypes.c_int),
        ("active_key", ctypes.c_int),
        ("tilted", ctypes.c_int),
        ("tilt_tan", ctypes.c_double),
        ("tilt_offset_m", ctypes.c_double),
        ("ncapture", ctypes.c_int),
        ("capture_effector", _P),
        ("capture_radius", _P),
        ("tick_start_s", ctypes.c_double),
        ("record_every", ctypes.c_int),
        ("return_at_record", ctypes.c_int),
        ("stop_on_fall", ctypes.c_int),
        ("ntimer", ctypes.c_int),
        ("timer_at", _P),
        ("timer_since", _P),
        ("timer_after", _P),
    ]


MIRRORS: dict[str, type[ctypes.Structure]] = {
    "wc_hot": Hot,
    "wc_effort": EffortState,
    "wc_ramp": RampState,
    "wc_grip_meter": GripMeterState,
    "wc_control": ControlState,
    "wc_metrics": MetricsState,
    "wc_grip_limits": GripLimitsState,
    "wc_grip_windows": GripWindowsState,
    "wc_one_sided": OneSidedState,
    "wc_loop": LoopState,
}
"""Each C struct's name and its mirror."""


class _Field(ctypes.Structure):
    _fields_ = [
        ("type", ctypes.c_char_p),
        ("field", ctypes.c_char_p),
        ("offset", ctypes.c_long),
        ("size", ctypes.c_long),
        ("kind", ctypes.c_char),
    ]


_KINDS = {ctypes.c_int: "i", ctypes.c_long: "l", ctypes.c_double: "d", ctypes.c_void_p: "p"}
"""The kind code of each ctypes field type, as the C table's ``_Generic`` writes it."""


def c_layout(lib: ctypes.CDLL) -> dict[str, dict[str, tuple[int, int, str]]]:
    """The library's layout table: ``{struct: {field: (offset, size, kind)}}``, the struct's size under ``""``."""
    fn = lib.wc_layout
    fn.argtypes = [ctypes.POINTER(ctypes.c_int)]
    fn.restype = ctypes.POINTER(_Field)
    n = ctypes.c_int()
    rows = fn(ctypes.byref(n))
    table: dict[str, dict[str, tuple[int, int, str]]] = {}
    for k in range(n.value):
        r = rows[k]
        table.setdefault(r.type.decode(), {})[r.field.decode()] = (int(r.offset), int(r.size), r.kind.decode())
    return table


def check_layout(mirror: type[ctypes.Structure], c_fields: dict[str, tuple[int, int, str]], c_name: str) -> None:
    """Raise :class:`KernelLayoutError` unless ``mirror`` has exactly the C struct's fields (offset, size and
    kind of each, in C order) and size."""
    problems = []
    size = c_fields.get("", (0, -1, "s"))[1]
    if ctypes.sizeof(mirror) != size:
        problems.append(f"size {ctypes.sizeof(mirror)} bytes, C {size}")
    names = [f[0] for f in mirror._fields_]
    for field in mirror._fields_:
        name, ctype = field[0], field[1]
        if name not in c_fields:
            problems.append(f"{name}: not in the C struct")
            continue
        desc = getattr(mirror, name)
        here = (desc.offset, desc.size, _KINDS.get(ctype, "?"))
        if here != c_fields[name]:
            problems.append(f"{name}: offset, size, kind {here}, C {c_fields[name]}")
    problems += [f"{name}: in the C struct, not in the mirror" for name in c_fields if name and name not in names]
    if problems:
        raise KernelLayoutError(
            f"{mirror.__name__} does not match {c_name} in _hotpath.c ({'; '.join(problems)}); "
            "rebuild the package (make .venv/.installed-test) or fix the mirror in control/kernel.py"
        )


def _library() -> ctypes.CDLL:
    here = Path(__file__).parent
    for suffix in importlib.machinery.EXTENSION_SUFFIXES:
        path = here / f"_hotpath{suffix}"
        if path.exists():
            lib = ctypes.CDLL(str(path))
            table = c_layout(lib)
            for c_name, mirror in MIRRORS.items():
                check_layout(mirror, table.get(c_name, {}), c_name)
            for fn in (lib.wc_tick, lib.wc_pose_metrics, lib.wc_wrench):
                fn.argtypes = [ctypes.POINTER(Hot)]
                fn.restype = None
            lib.wc_effort_update.argtypes = [ctypes.POINTER(EffortState)]
            lib.wc_effort_update.restype = None
            lib.wc_ramp_advance.argtypes = [ctypes.POINTER(RampState), ctypes.c_double]
            lib.wc_ramp_advance.restype = None
            lib.wc_grip_meter_update.argtypes = [ctypes.POINTER(GripMeterState), ctypes.c_void_p]
            lib.wc_grip_meter_update.restype = None
            lib.wc_ramp_at.argtypes = [ctypes.POINTER(RampState), ctypes.c_double]
            lib.wc_ramp_at.restype = ctypes.c_int
            lib.wc_control_tick.argtypes = [ctypes.POINTER(ControlState), ctypes.c_int]
            lib.wc_control_tick.restype = None
            lib.wc_metrics_update.argtypes = [ctypes.POINTER(MetricsState), ctypes.c_double]
            lib.wc_metrics_update.restype = None
            lib.wc_least_norm.argtypes = [ctypes.c_int, *[ctypes.c_void_p] * 4, ctypes.c_double, *[ctypes.c_void_p] * 3]
            lib.wc_least_norm.restype = None
            lib.wc_metrics_sample.argtypes = [ctypes.POINTER(MetricsState), ctypes.c_void_p]
            lib.wc_metrics_sample.restype = None
            for fn in (lib.wc_grip_load, lib.wc_grip_judge):
                fn.argtypes = [ctypes.POINTER(GripLimitsState), ctypes.c_void_p]
            lib.wc_grip_load.restype = None
            lib.wc_grip_clock.argtypes = [ctypes.POINTER(GripLimitsState), ctypes.c_double, ctypes.c_int]
            lib.wc_grip_clock.restype = ctypes.c_int
            lib.wc_grip_judge.restype = ctypes.c_int
            lib.wc_grip_windows_update.argtypes = [ctypes.POINTER(GripWindowsState)]
            lib.wc_grip_windows_update.restype = None
            lib.wc_one_sided_key.argtypes = [ctypes.POINTER(OneSidedState), ctypes.c_void_p, ctypes.c_int]
            lib.wc_one_sided_key.restype = ctypes.c_int
            lib.wc_one_sided_commit.argtypes = [ctypes.POINTER(OneSidedState)]
            lib.wc_one_sided_commit.restype = None
            lib.wc_run.argtypes = [ctypes.POINTER(LoopState), ctypes.c_long]
            lib.wc_run.restype = ctypes.c_int
            lib.wc_mujoco_version.restype = ctypes.c_int
            built, running = int(lib.wc_mujoco_version()), int(mujoco.mj_version())
            if built != running:
                raise KernelLayoutError(
                    f"wallclimb's C kernel was built with MuJoCo {_version(built)}'s headers but MuJoCo "
                    f"{_version(running)} is installed; reinstall wallclimb against it (`make demo`, or "
                    "`pip install --no-build-isolation -e .` in an environment with that MuJoCo)"
                )
            return lib
    raise WallclimbError(f"wallclimb's compiled hot path is missing in {here}; reinstall with `pip install -e .`")


def _version(number: int) -> str:
    """``4002000`` as ``4.2.0``."""
    return f"{number // 1000000}.{number // 1000 % 1000}.{number % 1000}"


_LIB: ctypes.CDLL | None = None
_MUJOCO: ctypes.CDLL | None = None


def mujoco_function(name: str) -> int:
    """The address of MuJoCo's C function ``name`` (e.g. ``mj_step``) in the library the bindings loaded."""
    global _MUJOCO
    if _MUJOCO is None:
        here = Path(mujoco.__file__).parent
        found = (
            sorted(here.glob("libmujoco.so*")) + sorted(here.glob("libmujoco*.dylib")) + sorted(here.glob("mujoco.dll"))
        )
        if not found:
            raise WallclimbError(f"MuJoCo's shared library is missing in {here}; reinstall with `make demo`")
        _MUJOCO = ctypes.CDLL(str(found[0]))
    return int(ctypes.cast(getattr(_MUJOCO, name), ctypes.c_void_p).value or 0)


def library() -> ctypes.CDLL:
    """The compiled kernel (loaded once, its structs checked against their mirrors)."""
    global _LIB
    if _LIB is None:
        _LIB = _library()
    return _LIB


def ptr(a: np.ndarray) -> int:
    """The address of ``a``'s data, for a pointer field (``a`` must be C-contiguous)."""
    if not a.flags.c_contiguous:
        raise ValueError("hot-path arrays must be C-contiguous")
    return int(a.ctypes.data)
