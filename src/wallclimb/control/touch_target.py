"""Eq. 3 generalised to a target point: drive a reaching effector to its target hold.

In route mode a reaching effector (Reached, Gave-Up) has a target point :math:`p^*`: its target
hold's point on the face, moved out along the face normal by the effector's radius (where the
effector's site is when it touches the hold). The virtual force of Eq. 3 becomes

.. math:: F_v = k_p (p^* - p_e) - k_d \\dot p_e

emulated through the limb's Jacobian-transpose chain (Eq. 2), with the same gains as the
touch-wall control. While the effector is farther than :data:`APPROACH_M` from :math:`p^*` along the
face, it aims at a point :data:`STANDOFF_M` in front of it, :math:`p^* + s\\,\\hat n`, so that it
travels clear of the face (an effector sliding on the face is held back by friction) and comes onto
the hold from the front. An effector without a target falls back to the paper's nearest wall point
(Eq. 3 itself, in the C kernel).
"""

from __future__ import annotations

import mujoco
import numpy as np

from wallclimb.control.touch_wall import TouchWallControl, TouchWallGains
from wallclimb.model.climber import ClimberModel, EffectorIndex

APPROACH_M = 0.04
"""Distance along the face from the target within which the effector comes straight onto the hold."""
STANDOFF_M = 0.06
"""Height above the face of the approach point."""


class TouchTargetControl(TouchWallControl):
    """:class:`TouchWallControl`'s gains with a per-effector target point (world, m)."""

    def __init__(self, climber: ClimberModel, gains: TouchWallGains | None = None) -> None:
        super().__init__(climber, gains)
        self._vel = np.zeros(6)
        self.targets: dict[str, np.ndarray] = {}
        """Target point of each effector that has one."""
        self._normals: dict[str, np.ndarray] = {}

    def set_target(self, effector: EffectorIndex, point_m: np.ndarray | None, normal: np.ndarray | None = None) -> None:
        """Drive ``effector`` to ``point_m`` (``None``: the nearest wall point); ``normal``: the face's."""
        if point_m is None:
            self.targets.pop(effector.name, None)
            self._normals.pop(effector.name, None)
        else:
            self.targets[effector.name] = np.asarray(point_m, dtype=float).copy()
            n = np.array([-1.0, 0.0, 0.0]) if normal is None else np.asarray(normal, dtype=float)
            self._normals[effector.name] = n / np.linalg.norm(n)

    def force(self, data: mujoco.MjData, effector: EffectorIndex) -> np.ndarray | None:
        """:math:`F_v` towards the target point (world frame, N); ``None`` without a target (Eq. 3, in C)."""
        target = self.targets.get(effector.name)
        if target is None:
            return None
        p = data.site_xpos[effector.site]
        n = self._normals[effector.name]
        gap = target - p
        along = gap - float(gap @ n) * n
        if float(along @ along) > APPROACH_M**2:
            gap = gap + STANDOFF_M * n
        mujoco.mj_objectVelocity(self._c.model, data, mujoco.mjtObj.mjOBJ_SITE, effector.site, self._vel, 0)
        return self._kp[effector.name] * gap - self._kd[effector.name] * self._vel[3:6]
