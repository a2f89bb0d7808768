"""Reading ``trajectory.npz`` (format: ``docs/trajectory-format.md``) and rebuilding its scene.

The recorder writes the archive uncompressed (``ZIP_STORED``), so each array can be memory-mapped
straight out of the file: loading a day-long run costs no memory until rows are touched.
"""

from __future__ import annotations

import json
import math
import zipfile
import zlib
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import IO, Any, Literal

import numpy as np

from wallclimb.errors import TrajectoryFileError

SUPPORTED_FORMAT_VERSIONS = (1,)

_ROW_FIELDS: dict[str, tuple[int, ...] | None] = {
    # name: row shape (None: checked against the model / effector count below)
    "time_s": (),
    "qpos": None,
    "qvel": None,
    "com_m": (3,),
    "state": None,
    "holding": None,
    "grip_point_m": None,
    "effector_pos_m": None,
    "joint_torque_nm": None,
}
_CONSTANTS = ("effector_names", "joint_names", "state_names", "torque_limit_nm", "metadata")


MAX_INFLATED_BYTES = 2 << 30
"""Most bytes a compressed (re-saved) trajectory may inflate to in memory; the recorder's own files
are stored uncompressed and memory-mapped, so they are bounded only by the disk."""
MAX_ABS_VALUE = 1e6
"""Largest magnitude of a recorded position (m, unit quaternion, rad), velocity or torque: a finite
number beyond it (``1e300``) is no state a run reaches (a run stops at a divergence)."""
QUATERNION_TOLERANCE = 1e-6
"""Largest ``| |q| - 1 |`` of a recorded quaternion (MuJoCo normalises them every step)."""
MAX_TIME_S = 24 * 3600.0
"""The longest run a trajectory file holds: a day of simulated time (the simulator's longest run)."""
_BLOCK_ROWS = 65536

_DTYPES: dict[str, str] = {
    # name: dtype kind and size of every wallclimb trajectory (docs/trajectory-format.md)
    "time_s": "f8",
    "qpos": "f8",
    "qvel": "f8",
    "com_m": "f8",
    "state": "i1",
    "holding": "b1",
    "grip_point_m": "f8",
    "effector_pos_m": "f8",
    "joint_torque_nm": "f8",
    "target_hold": "i2",
    "held_hold": "i2",
    "hold_pos_m": "f8",
    "torque_limit_nm": "f8",
}


@dataclass(frozen=True)
class _Member:
    """One ``.npy`` member of the archive, known from its header before any data is read."""

    info: zipfile.ZipInfo
    shape: tuple[int, ...]
    dtype: np.dtype[Any]
    fortran: bool
    data_offset: int
    """Offset of the array data in the member's (uncompressed) bytes."""


def _read_header(f: IO[bytes], name: str) -> tuple[tuple[int, ...], bool, np.dtype[Any], int]:
    start = f.tell()
    try:
        version = np.lib.format.read_magic(f)
        if version not in ((1, 0), (2, 0), (3, 0)):
            raise ValueError(f"unsupported .npy version {version}")
        read = np.lib.format.read_array_header_1_0 if version == (1, 0) else np.lib.format.read_array_header_2_0
        shape, fortran, dtype = read(f)
    except Exception as exc:  # numpy parses the header with ast and tokenize: any of their errors
        raise ValueError(f"{name}: damaged .npy header ({type(exc).__name__})") from None
    if dtype.hasobject:
        raise ValueError(f"{name}: object arrays are not allowed")
    return tuple(int(n) for n in shape), bool(fortran), dtype, f.tell() - start


def _members(path: Path, zf: zipfile.ZipFile) -> dict[str, _Member]:
    """Every ``.npy`` member's header, checked against the size the zip's directory gives it.

    Nothing is decompressed beyond the headers: an array whose header asks for more (or fewer)
    bytes than the member holds, or compressed members that would inflate beyond
    :data:`MAX_INFLATED_BYTES`, are refused first (a zip bomb never reaches memory).
    """
    members: dict[str, _Member] = {}
    inflated = 0
    for info in zf.infolist():
        if not info.filename.endswith(".npy"):
            continue
        name = info.filename[:-4]
        with zf.open(info) as f:
            shape, fortran, dtype, header_len = _read_header(f, info.filename)
        data_bytes = dtype.itemsize * math.prod(shape)
        if header_len + data_bytes != info.file_size:
            raise ValueError(
                f"{info.filename}: its header describes {header_len + data_bytes} bytes, the archive holds "
                f"{info.file_size}"
            )
        if info.compress_type != zipfile.ZIP_STORED:
            inflated += info.file_size
            if inflated > MAX_INFLATED_BYTES:
                raise ValueError(
                    f"compressed members inflate to more than {MAX_INFLATED_BYTES >> 20} MiB; "
                    "wallclimb writes trajectories uncompressed"
                )
        members[name] = _Member(info, shape, dtype, fortran, header_len)
    return members


def _stored_data_offset(f: IO[bytes], info: zipfile.ZipInfo) -> int:
    """Offset in the file of an uncompressed member's first byte."""
    f.seek(info.header_offset)
    local = f.read(30)
    if local[:4] != b"PK\x03\x04":
        raise ValueError(f"{info.filename}: bad local file header")
    name_len = int.from_bytes(local[26:28], "little")
    extra_len = int.from_bytes(local[28:30], "little")
    return info.header_offset + 30 + name_len + extra_len


def _check_crc(f: IO[bytes], info: zipfile.ZipInfo, start: int) -> None:
    """The CRC-32 of an uncompressed member against the archive's (the data is read once, 1 MiB at a time)."""
    f.seek(start)
    crc, remaining = 0, info.file_size
    while remaining > 0:
        chunk = f.read(min(remaining, 1 << 20))
        if not chunk:
            raise ValueError(f"{info.filename}: the file ends inside this member (truncated)")
        crc = zlib.crc32(chunk, crc)
        remaining -= len(chunk)
    if crc != info.CRC:
        raise ValueError(f"{info.filename}: CRC-32 mismatch (the file is damaged)")


def _read_arrays(path: Path) -> dict[str, np.ndarray]:
    """Every array of the archive: stored members memory-mapped after a CRC check, compressed ones read."""
    arrays: dict[str, np.ndarray] = {}
    with zipfile.ZipFile(path) as zf, open(path, "rb") as f:
        members = _members(path, zf)
        rows = members["time_s"].shape[:1] if "time_s" in members else None
        for name in (*_ROW_FIELDS, "target_hold", "held_hold"):  # before any data is inflated or read
            if rows is not None and name in members and members[name].shape[:1] != rows:
                raise ValueError(f"{name} has shape {members[name].shape}, time_s has {rows[0] if rows else 0} rows")
        for name, m in members.items():
            if m.info.compress_type != zipfile.ZIP_STORED:  # a re-saved copy: zipfile checks its CRC
                with zf.open(m.info) as member:
                    arrays[name] = np.lib.format.read_array(member, allow_pickle=False)
                continue
            start = _stored_data_offset(f, m.info)
            _check_crc(f, m.info, start)
            if math.prod(m.shape) == 0 or m.dtype.itemsize == 0:
                arrays[name] = np.zeros(m.shape, dtype=m.dtype)
                continue
            order: Literal["C", "F"] = "F" if m.fortran else "C"
            offset = start + m.data_offset
            arrays[name] = np.memmap(path, dtype=m.dtype, mode="r", offset=offset, shape=m.shape, order=order)
    return arrays


@dataclass(frozen=True)
class Trajectory:
    """A loaded ``trajectory.npz``: per-sample arrays (first axis = sample) and the run's constants."""

    path: Path
    time_s: np.ndarray
    """(N,) float64, simulated time of each sample."""
    qpos: np.ndarray
    """(N, nq) float64."""
    qvel: np.ndarray
    """(N, nv) float64."""
    com_m: np.ndarray
    """(N, 3) float64, whole-body centre of mass."""
    state: np.ndarray
    """(N, 4) int8, :class:`~wallclimb.climbing.states.EndEffectorState` per effector."""
    holding: np.ndarray
    """(N, 4) bool, grip constraint active."""
    grip_point_m: np.ndarray
    """(N, 4, 3) float64, held point (NaN when not holding)."""
    effector_pos_m: np.ndarray
    """(N, 4, 3) float64, effector site position."""
    joint_torque_nm: np.ndarray
    """(N, 26) float64, actuator torques."""
    effector_names: tuple[str, ...]
    joint_names: tuple[str, ...]
    state_names: tuple[str, ...]
    torque_limit_nm: np.ndarray
    metadata: dict[str, Any]
    scene_xml: str | None = None
    climber_xml: str | None = None
    target_hold: np.ndarray | None = None
    """(N, 4) int16, route mode: index of the hold each effector reaches for (-1: none); else ``None``."""
    held_hold: np.ndarray | None = None
    """(N, 4) int16, route mode: index of the hold each effector holds (-1: none); else ``None``."""
    hold_pos_m: np.ndarray | None = None
    """(H, 3) float64, route mode: each hold's point on the wall face; else ``None``."""

    @property
    def rows(self) -> int:
        """Number of samples."""
        return int(self.time_s.shape[0])

    @property
    def start_s(self) -> float:
        """Time of the first sample."""
        return float(self.time_s[0])

    @property
    def end_s(self) -> float:
        """Time of the last sample."""
        return float(self.time_s[-1])

    @property
    def duration_s(self) -> float:
        """Time span covered by the samples."""
        return self.end_s - self.start_s

    @property
    def strategy(self) -> str:
        """Name of the strategy that produced the run."""
        return str(self.metadata.get("strategy", "?"))

    @property
    def summary(self) -> dict[str, Any]:
        """The run's ``summary.json`` content as stored in the file (empty if absent)."""
        s = self.metadata.get("summary")
        return s if isinstance(s, dict) else {}

    @cached_property
    def com_height_m(self) -> np.ndarray:
        """(N,) COM height (in memory)."""
        return np.asarray(self.com_m[:, 2], dtype=np.float64)

    def nearest_rows(self, times_s: np.ndarray) -> np.ndarray:
        """Index of the sample nearest to each of ``times_s``."""
        t = np.asarray(self.time_s)
        idx = np.clip(np.searchsorted(t, times_s), 1, max(1, len(t) - 1))
        if len(t) == 1:
            return np.zeros(len(times_s), dtype=np.intp)
        left = t[idx - 1]
        right = t[idx]
        idx = idx - ((times_s - left) <= (right - times_s))
        return np.clip(idx, 0, len(t) - 1).astype(np.intp)


def load_trajectory(path: Path | str) -> Trajectory:
    """Open and check a trajectory file.

    Raises:
        TrajectoryFileError: The file is missing, unreadable or not a wallclimb trajectory.
    """
    path = Path(path)
    if not path.is_file():
        raise TrajectoryFileError(f"{path}: no such file")
    try:
        arrays = _read_arrays(path)
    except (OSError, zipfile.BadZipFile, ValueError, EOFError, zlib.error, NotImplementedError, RuntimeError) as exc:
        reason = str(exc) or type(exc).__name__
        reason = reason if len(reason) <= 200 else reason[:197] + "..."  # zipfile quotes whole headers
        raise TrajectoryFileError(f"{path}: not a readable .npz trajectory ({reason})") from None
    missing = [n for n in (*_ROW_FIELDS, *_CONSTANTS) if n not in arrays]
    if missing:
        raise TrajectoryFileError(f"{path}: not a wallclimb trajectory (missing {', '.join(missing)})")
    try:
        metadata = json.loads(str(arrays["metadata"][()]))
    except (ValueError, TypeError) as exc:
        raise TrajectoryFileError(f"{path}: metadata is not valid JSON ({exc})") from None
    if not isinstance(metadata, dict):
        raise TrajectoryFileError(f"{path}: metadata is not a JSON object")
    version = metadata.get("format_version")
    if version not in SUPPORTED_FORMAT_VERSIONS:
        raise TrajectoryFileError(f"{path}: unsupported format_version {version!r}")
    n = arrays["time_s"].shape[0] if arrays["time_s"].ndim == 1 else -1
    if n < 1:
        raise TrajectoryFileError(f"{path}: time_s must be a non-empty 1-D array")
    names = _check_names(path, arrays)
    k = len(names["effector_names"])
    expected = {
        "com_m": (3,),
        "state": (k,),
        "holding": (k,),
        "grip_point_m": (k, 3),
        "effector_pos_m": (k, 3),
        "joint_torque_nm": (len(names["joint_names"]),),
    }
    for name in _ROW_FIELDS:
        a = arrays[name]
        if a.ndim < 1 or a.shape[0] != n:
            raise TrajectoryFileError(f"{path}: {name} has {a.shape[0] if a.ndim else 0} rows, time_s has {n}")
        if name in expected and a.shape[1:] != expected[name]:
            raise TrajectoryFileError(f"{path}: {name} has row shape {a.shape[1:]}, expected {expected[name]}")
    _, nq, nv = qpos_layout()
    if arrays["qpos"].shape[1:] != (nq,) or arrays["qvel"].shape[1:] != (nv,):
        raise TrajectoryFileError(
            f"{path}: qpos and qvel have row shapes {arrays['qpos'].shape[1:]}, {arrays['qvel'].shape[1:]}; "
            f"the climber's are ({nq},), ({nv},)"
        )
    for name, want in _DTYPES.items():
        if name in arrays and arrays[name].dtype != np.dtype(want):
            raise TrajectoryFileError(
                f"{path}: {name} has dtype {arrays[name].dtype}, expected {np.dtype(want)} (docs/trajectory-format.md)"
            )
    if arrays["torque_limit_nm"].shape != (len(names["joint_names"]),):
        raise TrajectoryFileError(f"{path}: torque_limit_nm must have one value per joint")
    route = _route_fields(arrays, n, k)
    _check_values(path, arrays, route)
    _check_quaternions(path, arrays["qpos"])

    def text(name: str) -> str | None:
        return str(arrays[name][()]) if name in arrays else None

    return Trajectory(
        path=path,
        time_s=arrays["time_s"],
        qpos=arrays["qpos"],
        qvel=arrays["qvel"],
        com_m=arrays["com_m"],
        state=arrays["state"],
        holding=arrays["holding"],
        grip_point_m=arrays["grip_point_m"],
        effector_pos_m=arrays["effector_pos_m"],
        joint_torque_nm=arrays["joint_torque_nm"],
        effector_names=names["effector_names"],
        joint_names=names["joint_names"],
        state_names=names["state_names"],
        torque_limit_nm=np.asarray(arrays["torque_limit_nm"]),
        metadata=metadata,
        scene_xml=text("scene_xml"),
        climber_xml=text("climber_xml"),
        **route,
    )


def _expected_names() -> dict[str, tuple[str, ...]]:
    from wallclimb.climbing.states import EndEffectorState
    from wallclimb.model.skeleton import EFFECTORS, HINGES

    return {
        "effector_names": tuple(EFFECTORS),
        "joint_names": tuple(h.name for h in HINGES),
        "state_names": tuple(s.name.lower() for s in EndEffectorState),
    }


def _check_names(path: Path, arrays: Mapping[str, np.ndarray]) -> dict[str, tuple[str, ...]]:
    """The name constants: 1-D string arrays equal to the climber's (the rows are read by these names)."""
    found: dict[str, tuple[str, ...]] = {}
    for name, want in _expected_names().items():
        a = arrays[name]
        if a.ndim != 1 or a.dtype.kind != "U":
            raise TrajectoryFileError(f"{path}: {name} must be a 1-D array of strings, got shape {a.shape} {a.dtype}")
        got = tuple(str(x) for x in a)
        if got != want:
            wrong = next((g for g, w in zip(got, want, strict=False) if g != w), None)
            detail = f"unknown name {show_name(wrong)}" if wrong is not None else f"{len(got)} names"
            raise TrajectoryFileError(f"{path}: {name}: {detail}; allowed: {', '.join(want)} in this order")
        found[name] = got
    return found


def show_name(text: str) -> str:
    """A name from a file, quoted and cut to one short printable line."""
    r = repr(text)
    return r if len(r) <= 40 else r[:37] + "..."


def _blocks(a: np.ndarray) -> Any:
    for start in range(0, a.shape[0], _BLOCK_ROWS):
        yield np.asarray(a[start : start + _BLOCK_ROWS])


def _check_values(path: Path, arrays: Mapping[str, np.ndarray], route: Mapping[str, np.ndarray]) -> None:
    """Every value the viewers and exporters use is one a run writes (read block by block).

    ``time_s`` finite, from 0 to a day (``MAX_TIME_S``), increasing; positions, velocities and
    torques finite and within :data:`MAX_ABS_VALUE`; state codes of ``state_names``; grip points
    finite where holding; route hold indices within the holds (or -1).
    """
    t = np.asarray(arrays["time_s"])
    if not np.isfinite(t).all() or t[0] < 0 or t[-1] > MAX_TIME_S * (1 + 1e-9) or np.any(np.diff(t) <= 0):
        raise TrajectoryFileError(
            f"{path}: time_s must be finite and increasing, from >= 0 to at most {MAX_TIME_S:g} s "
            f"(got {t[0]:g} .. {t[-1]:g} s)"
        )
    for name in ("qpos", "qvel", "com_m", "effector_pos_m", "joint_torque_nm"):
        for block in _blocks(arrays[name]):
            if not np.isfinite(block).all() or np.abs(block).max(initial=0.0) > MAX_ABS_VALUE:
                raise TrajectoryFileError(
                    f"{path}: {name} holds a non-finite value or one beyond {MAX_ABS_VALUE:g}; allowed: the finite "
                    "state of a run"
                )
    codes = len(_expected_names()["state_names"])
    for state, holding, grip in zip(
        _blocks(arrays["state"]), _blocks(arrays["holding"]), _blocks(arrays["grip_point_m"]), strict=True
    ):
        if state.size and (state.min() < 0 or state.max() >= codes):
            bad = int(state.min() if state.min() < 0 else state.max())
            raise TrajectoryFileError(f"{path}: state holds code {bad}; allowed: 0..{codes - 1} (state_names)")
        held = grip[holding]
        if not np.isfinite(held).all() or np.abs(held).max(initial=0.0) > MAX_ABS_VALUE:
            raise TrajectoryFileError(f"{path}: grip_point_m must be a finite point wherever holding is true")
    if route:
        holds = route["hold_pos_m"].shape[0]
        for name in ("target_hold", "held_hold"):
            for block in _blocks(route[name]):
                if block.size and (block.min() < -1 or block.max() >= holds):
                    raise TrajectoryFileError(f"{path}: {name} must be -1 or a hold index below {holds}")


def qpos_layout() -> tuple[tuple[int, ...], int, int]:
    """``(quaternion columns, nq, nv)`` of the climber's ``qpos`` / ``qvel``.

    The quaternion columns are the first ``qpos`` column of each quaternion: the free root's (3),
    then each ball joint's, in model order.

    The climber's joints are the free root then :data:`~wallclimb.model.skeleton.ANATOMICAL_JOINTS`
    (a ball takes 4 ``qpos`` columns, a hinge 1); ``tests/test_trajectory_checks.py`` checks this
    against MuJoCo's ``jnt_qposadr`` of the built scene.
    """
    from wallclimb.model.skeleton import ANATOMICAL_JOINTS, joint_type

    columns, nq, nv = [3], 7, 6
    for joint in ANATOMICAL_JOINTS:
        if joint_type(joint) == "ball":
            columns.append(nq)
            nq, nv = nq + 4, nv + 3
        else:
            nq, nv = nq + 1, nv + 1
    return tuple(columns), nq, nv


def _check_quaternions(path: Path, qpos: np.ndarray) -> None:
    """Every quaternion of ``qpos`` has unit length (MuJoCo normalises them every step)."""
    columns, _, _ = qpos_layout()
    for block in _blocks(qpos):
        for c in columns:
            norm = np.linalg.norm(block[:, c : c + 4], axis=1)
            if np.any(np.abs(norm - 1.0) > QUATERNION_TOLERANCE):
                worst = float(norm[np.argmax(np.abs(norm - 1.0))])
                raise TrajectoryFileError(
                    f"{path}: qpos columns {c}-{c + 3} hold a quaternion of length {worst:g}; allowed: unit quaternions"
                )


def _route_fields(arrays: Mapping[str, np.ndarray], n: int, k: int) -> dict[str, np.ndarray]:
    """The route-mode arrays, when the file has them with the right shapes (else none of them)."""
    names = ("target_hold", "held_hold", "hold_pos_m")
    if not all(name in arrays for name in names):
        return {}
    h = arrays["hold_pos_m"]
    if h.ndim != 2 or h.shape[1] != 3 or any(arrays[name].shape != (n, k) for name in names[:2]):
        return {}
    return {name: arrays[name] for name in names}


def rebuild_model(traj: Trajectory) -> Any:
    """Compile the run's scene: from the MJCF stored in the file, else rebuilt from its parameters.

    Raises:
        TrajectoryFileError: The scene cannot be rebuilt or does not match the recorded arrays.
    """
    import mujoco

    from wallclimb.model.builder import SceneSpec, build_scene, compile_scene

    try:
        if traj.scene_xml and traj.climber_xml:
            model = compile_scene(traj.climber_xml, traj.scene_xml)
        else:
            from wallclimb.model.anthropometry import BodyDimensions
            from wallclimb.model.mjcf import WallSpec

            m = traj.metadata
            keys = {"height_m": "wall_height_m", "width_m": "wall_width_m", "thickness_m": "wall_thickness_m"}
            wall_kw = {k: float(m[v]) for k, v in {**keys, "friction": "wall_friction"}.items() if v in m}
            spec = SceneSpec(
                body=BodyDimensions(float(m["height_m"]), float(m["mass_kg"])),
                wall=WallSpec(**wall_kw),
                timestep_s=float(m.get("timestep_s", 1e-3)),
            )
            model = build_scene(spec).model
    except (KeyError, ValueError, TypeError, mujoco.FatalError) as exc:
        raise TrajectoryFileError(f"{traj.path}: cannot rebuild the scene ({exc})") from None
    if model.nq != traj.qpos.shape[1] or model.nv != traj.qvel.shape[1]:
        raise TrajectoryFileError(
            f"{traj.path}: rebuilt scene has nq={model.nq}, nv={model.nv}; "
            f"file has {traj.qpos.shape[1]}, {traj.qvel.shape[1]}"
        )
    return model
