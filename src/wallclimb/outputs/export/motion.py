"""The motion to export: a ``trajectory.npz`` resampled at ``fps`` and run through MuJoCo's kinematics.

Every exporter writes the same thing, the world pose of each body of the figure at the frame times
:math:`t_k = t_\\text{start} + k / \\text{fps}`, so they share this module: it loads nothing itself
(:mod:`wallclimb.outputs.trajectory` does), rebuilds the model from the MJCF stored in the file and
asks ``mj_kinematics`` for ``xpos`` / ``xquat`` of every body.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal

import mujoco
import numpy as np

from wallclimb.errors import ExportError, InvalidParameterError
from wallclimb.outputs.export.rotations import continuous_quats, quat_conj, quat_mul, quat_to_mat
from wallclimb.outputs.trajectory import Trajectory, rebuild_model

Units = Literal["m", "cm"]
SkeletonNaming = Literal["mjcf", "mixamo"]
RestPose = Literal["model", "tpose"]
SKELETON_NAMINGS: tuple[str, ...] = ("mjcf", "mixamo")
"""Bone naming schemes (``--skeleton``): the MJCF body names, or Mixamo's humanoid names."""
REST_POSES: tuple[str, ...] = ("model", "tpose")
"""Rest (bind) poses (``--rest``): the model's reference pose, or a T-pose."""
UNIT_SCALE: dict[str, float] = {"m": 1.0, "cm": 100.0}
"""Length units an export can be written in, and the factor from metres."""
FPS_RANGE = (1.0, 1000.0)
MOVES_M = 1e-7
"""A body whose origin moves more than this in its parent's frame gets animated translation too."""


@dataclass(frozen=True)
class ExportOptions:
    """What part of a trajectory to export, how often and in which length unit."""

    fps: float = 30.0
    """Frames per second of the exported animation."""
    start_s: float | None = None
    """First frame's time; ``None``: the trajectory's first sample."""
    end_s: float | None = None
    """Last time that may get a frame; ``None``: the trajectory's last sample."""
    units: Units = "m"
    """Length unit of the file (BVH, USD); glTF is metres by specification."""
    skeleton: SkeletonNaming = "mjcf"
    """Bone names and bones (:data:`SKELETON_NAMINGS`): one bone per body named like it, or Mixamo's 22."""
    rest: RestPose = "model"
    """Rest pose of the skeleton and bind pose of the skinned mesh (:data:`REST_POSES`)."""
    root_motion: bool = False
    """Add a ``root`` bone on the ground under the hips that carries their horizontal motion."""

    def __post_init__(self) -> None:
        if not (math.isfinite(self.fps) and FPS_RANGE[0] <= self.fps <= FPS_RANGE[1]):
            raise InvalidParameterError(f"fps {self.fps:g} is out of range; allowed: {FPS_RANGE[0]:g}-{FPS_RANGE[1]:g}")
        if self.units not in UNIT_SCALE:
            raise InvalidParameterError(f"units {self.units!r} unknown; allowed: {', '.join(UNIT_SCALE)}")
        if self.skeleton not in SKELETON_NAMINGS:
            raise InvalidParameterError(f"skeleton {self.skeleton!r} unknown; allowed: {', '.join(SKELETON_NAMINGS)}")
        if self.rest not in REST_POSES:
            raise InvalidParameterError(f"rest pose {self.rest!r} unknown; allowed: {', '.join(REST_POSES)}")
        for name, value in (("start", self.start_s), ("end", self.end_s)):
            if value is not None and not math.isfinite(value):
                raise InvalidParameterError(f"--{name} must be a finite number of seconds, got {value}")

    @property
    def scale(self) -> float:
        """Multiplier from metres to :attr:`units`."""
        return UNIT_SCALE[self.units]


@dataclass(frozen=True)
class Contacts:
    """What each effector holds at each export frame: the trajectory's latest sample at or before the frame.

    Frame :math:`k` takes sample :math:`i` with :math:`t_i \\le t_k < t_{i+1}` (a frame on a sample
    takes that sample): contact is a discrete state and is not interpolated.
    """

    effector_names: tuple[str, ...]
    """``right_hand, left_hand, right_foot, left_foot`` (the trajectory's ``effector_names``)."""
    sample: np.ndarray
    """(F,) the trajectory row each frame's contact data come from."""
    holding: np.ndarray
    """(F, E) bool, the effector's grip is active (``holding``)."""
    held_hold: np.ndarray
    """(F, E) int, index of the held hold (``held_hold``); -1 while holding none, or on the free wall."""
    grip_point_m: np.ndarray
    """(F, E, 3) world point held (``grip_point_m``, MuJoCo axes); NaN while not holding."""
    effector_pos_m: np.ndarray
    """(F, E, 3) world position of the effector site (``effector_pos_m``)."""
    hold_ids: tuple[str, ...] | None
    """The route's hold ids (``held_hold`` indexes them); ``None`` on the free wall."""

    def hold_id(self, frame: int, effector: int) -> str | None:
        """Id of the hold ``effector`` holds at ``frame`` (``None``: none, or the free wall)."""
        h = int(self.held_hold[frame, effector])
        return self.hold_ids[h] if h >= 0 and self.hold_ids is not None and h < len(self.hold_ids) else None


@dataclass(frozen=True)
class Motion:
    """World poses of the figure's bodies at the export frames (metres, MuJoCo's z-up axes)."""

    model: Any
    """The compiled ``MjModel`` of the run (also carries the static scene)."""
    times_s: np.ndarray
    """(F,) trajectory time of each frame."""
    bodies: tuple[int, ...]
    """Body ids of the figure, parents before children (the root first)."""
    xpos_m: np.ndarray
    """(F, B, 3) body origins in the world, ``data.xpos``."""
    xquat: np.ndarray
    """(F, B, 4) body orientations in the world, ``data.xquat`` (w, x, y, z)."""
    fps: float
    """Frames per second."""
    contacts: Contacts | None = None
    """Grip data per frame (``None`` for a motion built without a trajectory)."""

    @property
    def frames(self) -> int:
        """Number of exported frames."""
        return int(self.times_s.shape[0])

    @property
    def names(self) -> tuple[str, ...]:
        """Body names, in :attr:`bodies` order."""
        return tuple(self.model.body(b).name for b in self.bodies)

    def parent_index(self, i: int) -> int:
        """Index in :attr:`bodies` of body ``i``'s parent, ``-1`` for the root."""
        parent = int(self.model.body_parentid[self.bodies[i]])
        return self.bodies.index(parent) if parent in self.bodies else -1


def figure_bodies(model: Any) -> tuple[int, ...]:
    """Bodies of the articulated figure: the subtree of the first world child that has a joint.

    The world and the bodies welded to it (the wall, holds) are the static scene instead.
    """
    roots = [b for b in range(1, model.nbody) if model.body_parentid[b] == 0 and model.body_jntnum[b] > 0]
    if not roots:
        raise ExportError("the model has no articulated body to export")
    root = roots[0]
    return tuple(b for b in range(model.nbody) if model.body_rootid[b] == root)


def frame_times(traj: Trajectory, options: ExportOptions) -> np.ndarray:
    """Frame times :math:`t_k = t_0 + k/\\text{fps}` for :math:`t_0 \\le t_k \\le t_1` within the trajectory.

    Raises:
        InvalidParameterError: ``start``/``end`` outside the trajectory, or an empty range.
    """
    lo, hi = traj.start_s, traj.end_s
    eps = 1e-9
    start = lo if options.start_s is None else options.start_s
    end = hi if options.end_s is None else options.end_s
    if not lo - eps <= start <= hi + eps:
        raise InvalidParameterError(f"--start {start:g} s is outside the trajectory ({lo:g}-{hi:g} s)")
    if not lo - eps <= end <= hi + eps:
        raise InvalidParameterError(f"--end {end:g} s is outside the trajectory ({lo:g}-{hi:g} s)")
    if end <= start:
        raise InvalidParameterError(f"empty time range: --start {start:g} s is not before --end {end:g} s")
    count = math.floor((end - start) * options.fps + 1e-6) + 1
    return np.clip(start + np.arange(count) / options.fps, lo, hi)


def interpolate_qpos(model: Any, traj: Trajectory, times_s: np.ndarray) -> np.ndarray:
    r"""``qpos`` at ``times_s``, interpolated along the configuration manifold between recorded samples.

    Between samples :math:`q_i` at :math:`t_i` and :math:`q_{i+1}`, with :math:`w = (t - t_i)/(t_{i+1} - t_i)`:
    :math:`q(t) = q_i \oplus w\,(q_{i+1} \ominus q_i)`, with MuJoCo's ``mj_differentiatePos`` for
    :math:`\ominus` and ``mj_integratePos`` for :math:`\oplus`. Hinges and the root position are
    interpolated linearly, ball and free-joint quaternions along the great circle (slerp). A frame
    time equal to a sample time gives that sample exactly.
    """
    t = np.asarray(traj.time_s, dtype=np.float64)
    out = np.empty((len(times_s), model.nq))
    v = np.empty(model.nv)
    for k, tk in enumerate(times_s):
        i = int(np.clip(np.searchsorted(t, tk, side="right") - 1, 0, len(t) - 1))
        q0 = np.asarray(traj.qpos[i], dtype=np.float64)
        if i + 1 >= len(t) or tk <= t[i]:
            out[k] = q0
            continue
        q1 = np.asarray(traj.qpos[i + 1], dtype=np.float64)
        w = (tk - t[i]) / (t[i + 1] - t[i])
        mujoco.mj_differentiatePos(model, v, 1.0, q0, q1)
        q = q0.copy()
        mujoco.mj_integratePos(model, q, v, w)
        out[k] = q
    return out


def sample_motion(traj: Trajectory, options: ExportOptions) -> Motion:
    """Rebuild the run's model and compute the figure's body poses at the export frames.

    Raises:
        InvalidParameterError: Bad time range (see :func:`frame_times`).
        TrajectoryFileError: The scene cannot be rebuilt.
        ExportError: The trajectory holds non-finite positions in the range (a diverged run).
    """
    model = rebuild_model(traj)
    times = frame_times(traj, options)
    qpos = interpolate_qpos(model, traj, times)
    if not np.isfinite(qpos).all():
        raise ExportError(f"{traj.path}: non-finite qpos in the exported range (a diverged run?); narrow --end")
    bodies = figure_bodies(model)
    data = mujoco.MjData(model)
    xpos = np.empty((len(times), len(bodies), 3))
    xquat = np.empty((len(times), len(bodies), 4))
    index = np.asarray(bodies)
    for k, q in enumerate(qpos):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        xpos[k] = data.xpos[index]
        xquat[k] = data.xquat[index]
    return Motion(
        model=model,
        times_s=times,
        bodies=bodies,
        xpos_m=xpos,
        xquat=xquat,
        fps=options.fps,
        contacts=sample_contacts(traj, times),
    )


def sample_contacts(traj: Trajectory, times_s: np.ndarray) -> Contacts:
    """The trajectory's grip data at ``times_s`` (see :class:`Contacts`)."""
    t = np.asarray(traj.time_s, dtype=np.float64)
    rows = np.clip(np.searchsorted(t, times_s + 1e-9, side="right") - 1, 0, len(t) - 1)
    holding = np.asarray(traj.holding, dtype=bool)[rows]
    held = (
        np.asarray(traj.held_hold, dtype=np.int64)[rows]
        if traj.held_hold is not None
        else np.full(holding.shape, -1, dtype=np.int64)
    )
    hold_ids = _hold_ids(traj)
    return Contacts(
        effector_names=tuple(traj.effector_names),
        sample=rows,
        holding=holding,
        held_hold=held,
        grip_point_m=np.asarray(traj.grip_point_m, dtype=np.float64)[rows],
        effector_pos_m=np.asarray(traj.effector_pos_m, dtype=np.float64)[rows],
        hold_ids=hold_ids,
    )


def _hold_ids(traj: Trajectory) -> tuple[str, ...] | None:
    """The route's hold ids stored in the file (``hold_ids``), ``None`` on the free wall."""
    if traj.held_hold is None:
        return None
    try:
        with np.load(traj.path, allow_pickle=False) as z:
            return tuple(str(x) for x in z["hold_ids"]) if "hold_ids" in z.files else None
    except (OSError, ValueError):
        return None


def local_poses(motion: Motion) -> tuple[np.ndarray, np.ndarray]:
    r"""Each body's pose relative to its parent body, per frame.

    :math:`p^\text{loc}_i = R_{\text{parent}}^\top (p_i - p_\text{parent})` and
    :math:`q^\text{loc}_i = \bar q_\text{parent} \otimes q_i`; the root's local pose is its world pose.

    Returns:
        ``(F, B, 3)`` translations (metres) and ``(F, B, 4)`` unit quaternions ``(w, x, y, z)``, the
        quaternions sign-continuous over frames.
    """
    pos = motion.xpos_m.copy()
    quat = motion.xquat.copy()
    for i in range(len(motion.bodies)):
        p = motion.parent_index(i)
        if p < 0:
            continue
        rp = quat_to_mat(motion.xquat[:, p])
        pos[:, i] = np.einsum("fji,fj->fi", rp, motion.xpos_m[:, i] - motion.xpos_m[:, p])
        quat[:, i] = quat_mul(quat_conj(motion.xquat[:, p]), motion.xquat[:, i])
    quat /= np.linalg.norm(quat, axis=-1, keepdims=True)
    return pos, continuous_quats(quat)


def translating(motion: Motion, loc_pos: np.ndarray) -> list[bool]:
    """Per body: does its local translation change over the frames (the root always does)?

    A ball or hinge joint at the body origin keeps the origin at ``body_pos`` in the parent's frame;
    a free or slide joint (or an off-centre hinge) moves it, and then the exporters animate it.
    """
    rest = motion.model.body_pos[np.asarray(motion.bodies)]
    return [i == 0 or float(np.abs(loc_pos[:, i] - rest[i]).max()) > MOVES_M for i in range(len(motion.bodies))]
