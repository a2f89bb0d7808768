"""A drag with the mouse: a bounded spring from a point of a body to the pointer, only while dragging.

Like a push (:mod:`wallclimb.simulation.push`), a drag is a user's deliberate perturbation and the
only other external force wallclimb applies: ``data.xfrc_applied`` on the dragged body, recomputed
every control tick from where the grabbed point is now,

    F = clip(k (p_pointer - p_grab) - c v_grab, |F| <= DRAG_MAX_N),   tau = (p_grab - com_body) x F,

with ``k`` = :data:`DRAG_STIFFNESS_N_PER_M` and ``c`` = :data:`DRAG_DAMPING_NS_PER_M`; it ends
(the force goes to zero) when the mouse button is released.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from wallclimb.errors import InvalidParameterError

DRAG_STIFFNESS_N_PER_M = 2000.0
"""Spring rate from the grabbed point to the pointer: a 0.4 m drag pulls with 800 N."""
DRAG_DAMPING_NS_PER_M = 200.0
"""Damping of the grabbed point's velocity, so that a held body does not bounce on the spring."""
DRAG_MAX_N = 1500.0
"""Bound of the drag force, N (about two body weights of the reference adult)."""


@dataclass
class Drag:
    """One drag: ``body`` grabbed at ``local_point_m`` (body frame), pulled towards ``target_m`` (world)."""

    body: int
    local_point_m: np.ndarray
    target_m: np.ndarray
    force_n: np.ndarray
    """The force of the last tick (world, N), for drawing."""

    @staticmethod
    def grab(model: mujoco.MjModel, data: mujoco.MjData, body: int, world_point_m: object) -> Drag:
        """A drag of ``body`` at ``world_point_m`` (a point on it, world frame, m)."""
        p = check_drag(model, body, world_point_m)
        local = data.xmat[body].reshape(3, 3).T @ (p - data.xpos[body])
        return Drag(body, local, p.copy(), np.zeros(3))

    def move_to(self, world_point_m: object) -> None:
        """The pointer is now at ``world_point_m``."""
        self.target_m = _point(world_point_m, "drag target")

    def grab_point(self, data: mujoco.MjData) -> np.ndarray:
        """World position of the grabbed point now."""
        return data.xpos[self.body] + data.xmat[self.body].reshape(3, 3) @ self.local_point_m

    def apply(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Set this tick's spring force and its torque on the body (``xfrc_applied`` acts at the body's COM)."""
        p = self.grab_point(data)
        velocity = np.zeros(6)
        mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_BODY, self.body, velocity, 0)
        v = velocity[3:] + np.cross(velocity[:3], p - data.xpos[self.body])  # world frame, at the point
        force = DRAG_STIFFNESS_N_PER_M * (self.target_m - p) - DRAG_DAMPING_NS_PER_M * v
        norm = float(np.linalg.norm(force))
        if norm > DRAG_MAX_N:
            force *= DRAG_MAX_N / norm
        self.force_n = force
        data.xfrc_applied[self.body, :3] = force
        data.xfrc_applied[self.body, 3:] = np.cross(p - data.xipos[self.body], force)


def check_drag(model: mujoco.MjModel, body: object, world_point_m: object) -> np.ndarray:
    """The world point of a drag of ``body`` (raises :class:`InvalidParameterError` for a bad one)."""
    if isinstance(body, bool) or not isinstance(body, int) or not 1 <= body < model.nbody:
        raise InvalidParameterError(f"drag body {body!r}: not a body of the climber; allowed: 1 to {model.nbody - 1}")
    return _point(world_point_m, "drag point")


def _point(value: object, what: str) -> np.ndarray:
    try:
        p = np.asarray(value, dtype=float).reshape(3)
    except (TypeError, ValueError):
        raise InvalidParameterError(f"{what} {value!r}: must be three numbers (world, m)") from None
    if not all(math.isfinite(v) for v in p):
        raise InvalidParameterError(f"{what} {value!r}: must be finite")
    return p
