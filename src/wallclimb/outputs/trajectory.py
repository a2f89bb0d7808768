"""Reading ``trajectory.npz`` (format: ``docs/trajectory-format.md``) and rebuilding its scene.

The recorder writes the archive uncompressed (``ZIP_STORED``), so each array can be memory-mapped
straight out of the file: loading a day-long run costs no memory until rows are touched.
"""

from __future__ import annotations

import json
import zipfile
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any, Literal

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


def _zip_member_array(path: Path, info: zipfile.ZipInfo) -> np.ndarray:
    """Memory-map one uncompressed ``.npy`` member of a zip file."""
    with open(path, "rb") as f:
        f.seek(info.header_offset)
        local = f.read(30)
        if local[:4] != b"PK\x03\x04":
            raise ValueError("bad local file header")
        name_len = int.from_bytes(local[26:28], "little")
        extra_len = int.from_bytes(local[28:30], "little")
        start = info.header_offset + 30 + name_len + extra_len
        f.seek(start)
        version = np.lib.format.read_magic(f)
        read_header = np.lib.format.read_array_header_1_0 if version == (1, 0) else np.lib.format.read_array_header_2_0
        shape, fortran, dtype = read_header(f)
        offset = f.tell()
    if dtype.hasobject:
        raise ValueError("object arrays are not allowed")
    if int(np.prod(shape)) == 0 or dtype.itemsize == 0:
        return np.zeros(shape, dtype=dtype)
    order: Literal["C", "F"] = "F" if fortran else "C"
    return np.memmap(path, dtype=dtype, mode="r", offset=offset, shape=shape, order=order)


def _read_arrays(path: Path) -> dict[str, np.ndarray]:
    arrays: dict[str, np.ndarray] = {}
    with zipfile.ZipFile(path) as zf:
        infos = [i for i in zf.infolist() if i.filename.endswith(".npy")]
        stored = all(i.compress_type == zipfile.ZIP_STORED for i in infos)
        for info in infos:
            name = info.filename[:-4]
            if stored:
                arrays[name] = _zip_member_array(path, info)
            else:  # a re-saved (compressed) copy: read it into memory
                with zf.open(info) as f:
                    arrays[name] = np.lib.format.read_array(f, allow_pickle=False)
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
    except (OSError, zipfile.BadZipFile, ValueError, EOFError) as exc:
        raise TrajectoryFileError(f"{path}: not a readable .npz trajectory ({exc})") from None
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
    k = len(arrays["effector_names"])
    expected = {
        "com_m": (3,),
        "state": (k,),
        "holding": (k,),
        "grip_point_m": (k, 3),
        "effector_pos_m": (k, 3),
        "joint_torque_nm": (len(arrays["joint_names"]),),
    }
    for name in _ROW_FIELDS:
        a = arrays[name]
        if a.ndim < 1 or a.shape[0] != n:
            raise TrajectoryFileError(f"{path}: {name} has {a.shape[0] if a.ndim else 0} rows, time_s has {n}")
        if name in expected and a.shape[1:] != expected[name]:
            raise TrajectoryFileError(f"{path}: {name} has row shape {a.shape[1:]}, expected {expected[name]}")
    if arrays["qpos"].ndim != 2 or arrays["qvel"].ndim != 2:
        raise TrajectoryFileError(f"{path}: qpos and qvel must be 2-D")
    t = np.asarray(arrays["time_s"])
    if not np.isfinite(t).all() or (n > 1 and np.any(np.diff(t) <= 0)):
        raise TrajectoryFileError(f"{path}: time_s must be finite and increasing")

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
        effector_names=tuple(str(x) for x in arrays["effector_names"]),
        joint_names=tuple(str(x) for x in arrays["joint_names"]),
        state_names=tuple(str(x) for x in arrays["state_names"]),
        torque_limit_nm=np.asarray(arrays["torque_limit_nm"]),
        metadata=metadata,
        scene_xml=text("scene_xml"),
        climber_xml=text("climber_xml"),
        **_route_fields(arrays, n, k),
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
