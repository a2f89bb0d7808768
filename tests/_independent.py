"""Independent recomputations of the figures in ``summary.json``, for the tests that pin them.

Not a test module. Every function here recomputes a figure from what a run recorded
(``trajectory.npz``) or from MuJoCo's own data, with plain numpy and MuJoCo calls, never through the
code under test (``simulation/metrics.py``, the state machines, the controller). A new summary
figure gets its recomputation here and its test in ``tests/test_summary_figures.py``.

Sampling: the metrics read MuJoCo's data every control tick (height, fall, peak torques) or every
recording period (penetration, attitude, saturation), right after ``mj_step``; the recorded
``qpos`` of the same row is one physics step later than the kinematics MuJoCo computed inside that
step (``mj_step`` runs the forward pass, then integrates). Figures recomputed from ``qpos``
therefore agree within one physics step of motion; figures recomputed from the recorded
``com_m``, ``joint_torque_nm``, ``state`` and ``holding`` agree exactly at the recorded rows.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from wallclimb.climbing.states import EndEffectorState
from wallclimb.outputs.trajectory import Trajectory, load_trajectory, rebuild_model


@dataclass
class RecordedRun:
    """A finished run: its summary (as returned and as stored), trajectory and rebuilt model."""

    summary: dict[str, Any]
    traj: Trajectory
    model: mujoco.MjModel
    config: Any
    elapsed_s: float
    """Wall-clock time the test measured around ``run()``."""


def load_run(summary: dict[str, Any], out_dir: Path, config: Any, elapsed_s: float) -> RecordedRun:
    """Bundle a run's summary with its ``trajectory.npz`` and the model rebuilt from the file."""
    traj = load_trajectory(Path(out_dir) / "trajectory.npz")
    return RecordedRun(summary=summary, traj=traj, model=rebuild_model(traj), config=config, elapsed_s=elapsed_s)


# ----------------------------------------------------------------------------- geometry, MuJoCo only
def wall_box(model: mujoco.MjModel) -> tuple[int, np.ndarray, np.ndarray]:
    """The wall geom's id, centre and half sizes (a box whose -x face is the climbing face)."""
    g = model.geom("wall").id
    assert model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX
    return g, model.geom_pos[g].copy(), model.geom_size[g].copy()


def collides_with(model: mujoco.MjModel, a: int, b: int) -> bool:
    """MuJoCo's contype / conaffinity filter for a geom pair."""
    return bool(
        (model.geom_contype[a] & model.geom_conaffinity[b]) or (model.geom_contype[b] & model.geom_conaffinity[a])
    )


def geom_depths_past_face(model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
    """For every geom that collides with the wall: how far its surface reaches past the wall face (m).

    From the geom's world position, orientation and size only: a sphere reaches :math:`x_c + r`, a
    capsule :math:`x_c + |R_{0,2}| h + r` (``h`` its half length along its local z), a box
    :math:`x_c + \\sum_k |R_{0,k}| s_k`. Geoms whose centre lies outside the face's y / z extent get
    ``-inf`` (they can pass beside the wall). Positive values are penetrations.
    """
    wall, centre, half = wall_box(model)
    face_x = centre[0] - half[0]
    out = np.full(model.ngeom, -np.inf)
    for g in range(model.ngeom):
        if g == wall or model.geom_bodyid[g] == 0 or not collides_with(model, g, wall):
            continue
        p = data.geom_xpos[g]
        if abs(p[1] - centre[1]) > half[1] or abs(p[2] - centre[2]) > half[2]:
            continue
        R = data.geom_xmat[g].reshape(3, 3)
        size = model.geom_size[g]
        kind = model.geom_type[g]
        if kind == mujoco.mjtGeom.mjGEOM_SPHERE:
            reach = p[0] + size[0]
        elif kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
            reach = p[0] + abs(R[0, 2]) * size[1] + size[0]
        elif kind == mujoco.mjtGeom.mjGEOM_BOX:
            reach = p[0] + float(np.abs(R[0]) @ size)
        else:
            raise AssertionError(f"geom {model.geom(g).name}: type {kind} not handled by the test's geometry")
        out[g] = reach - face_x
    return out


def max_penetration_m(model: mujoco.MjModel, data: mujoco.MjData) -> float:
    """Deepest penetration of any climber geom into the wall now (0 if none)."""
    return max(0.0, float(geom_depths_past_face(model, data).max()))


def quat_rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``v`` rotated by the unit quaternion ``q`` (w, x, y, z).

    :math:`v' = v + 2w (u \\times v) + 2 u \\times (u \\times v)`, ``u`` the vector part.
    """
    w, u = q[0], q[1:]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def yaw_roll_deg(quat: np.ndarray) -> tuple[float, float]:
    """Torso attitude from its world quaternion, in degrees.

    Yaw: the heading of the torso's forward (local x) axis, projected on the floor, away from the
    wall normal +x, :math:`|\\mathrm{atan2}(f_y, f_x)|`. Roll: the tilt of its lateral (local y)
    axis out of the horizontal plane, :math:`\\arcsin |l_z|`.
    """
    f = quat_rotate(quat, np.array([1.0, 0.0, 0.0]))
    lat = quat_rotate(quat, np.array([0.0, 1.0, 0.0]))
    yaw = abs(np.degrees(np.arctan2(f[1], f[0])))
    roll = np.degrees(np.arcsin(min(1.0, abs(lat[2]))))
    return float(yaw), float(roll)


def replay_kinematics(model: mujoco.MjModel, qpos_rows: np.ndarray) -> list[mujoco.MjData]:
    """``mj_kinematics`` of each recorded ``qpos`` (one MjData per row; fine for short runs)."""
    out = []
    for q in qpos_rows:
        d = mujoco.MjData(model)
        d.qpos[:] = q
        mujoco.mj_kinematics(model, d)
        out.append(d)
    return out


# ----------------------------------------------------------------------------- from the recorded rows
def sampled_rows(traj: Trajectory) -> slice:
    """The rows at which the per-period metrics were sampled: every row but the start row at t = 0
    (and but a last row added off the recording period at the end of a run)."""
    period = 1.0 / float(traj.metadata["record_rate_hz"])
    end = traj.rows
    if traj.rows > 2 and (traj.time_s[-1] - traj.time_s[-2]) < period * (1 - 1e-6):
        end -= 1
    return slice(1, end)


def saturated_fraction(torque_nm: np.ndarray, limit_nm: np.ndarray, at_least: float = 0.999) -> np.ndarray:
    """Per joint, the share of rows at which ``|torque| >= at_least * limit``."""
    return (np.abs(torque_nm) >= at_least * limit_nm).mean(axis=0)


def state_entries(state: np.ndarray, code: int) -> np.ndarray:
    """Per effector, how many times its recorded state turned into ``code``."""
    s = np.asarray(state)
    return ((s[1:] == code) & (s[:-1] != code)).sum(axis=0)


def reach_episodes_s(time_s: np.ndarray, state: np.ndarray) -> list[float]:
    """Durations of every Reached / Gave-Up episode of every effector, from the recorded states.

    An episode starts at the first row in Reached or Gave-Up and ends at the first row back in
    Holding (or, still open, at the last row). Row resolution: one recording period.
    """
    reaching = np.isin(state, [int(EndEffectorState.REACHED), int(EndEffectorState.GAVE_UP)])
    out = []
    for k in range(state.shape[1]):
        start = None
        for i in range(len(time_s)):
            if reaching[i, k] and start is None:
                start = time_s[i]
            elif not reaching[i, k] and start is not None:
                out.append(float(time_s[i] - start))
                start = None
        if start is not None:
            out.append(float(time_s[-1] - start))
    return out


def first_fall_s(time_s: np.ndarray, com_z: np.ndarray, drop_m: float) -> float | None:
    """Time of the first row whose COM height is more than ``drop_m`` below the highest so far."""
    fell = com_z < np.maximum.accumulate(com_z) - drop_m
    return float(time_s[np.argmax(fell)]) if fell.any() else None


def hand_grip_heights_m(traj: Trajectory) -> np.ndarray:
    """(rows,) highest held hand grip point per row (NaN where no hand holds)."""
    hands = [i for i, n in enumerate(traj.effector_names) if n.endswith("hand")]
    z = np.where(traj.holding[:, hands], traj.grip_point_m[:, hands, 2], np.nan)
    out = np.full(traj.rows, np.nan)
    held = ~np.isnan(z).all(axis=1)
    out[held] = np.nanmax(z[held], axis=1)
    return out
