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

import numpy as np

from wallclimb.control.touch_wall import TouchWallControl, TouchWallGains
from wallclimb.model.climber import ClimberModel, EffectorIndex

APPROACH_M = 0.04
"""Distance along the face from the target within which the effector comes straight onto the hold."""
STANDOFF_M = 0.06
"""Height above the face of the approach point."""


class TouchTargetControl(TouchWallControl):
    """:class:`TouchWallControl`'s gains with a per-effector target point (world, m); the law is the kernel's
    (``touch_force`` in ``_hotpath.c``), which reads the targets set here."""

    approach_m = APPROACH_M
    standoff_m = STANDOFF_M

    def __init__(self, climber: ClimberModel, gains: TouchWallGains | None = None) -> None:
        super().__init__(climber, gains)
        self._index = {e.name: i for i, e in enumerate(climber.effectors)}
        self.targets: dict[str, np.ndarray] = {}
        """Target point of each effector that has one."""

    def set_target(self, effector: EffectorIndex, point_m: np.ndarray | None, normal: np.ndarray | None = None) -> None:
        """Drive ``effector`` to ``point_m`` (``None``: the nearest wall point); ``normal``: the face's."""
        i = self._index[effector.name]
        if point_m is None:
            self.targets.pop(effector.name, None)
            self._target_given[i] = 0
        else:
            self.targets[effector.name] = np.asarray(point_m, dtype=float).copy()
            n = np.array([-1.0, 0.0, 0.0]) if normal is None else np.asarray(normal, dtype=float)
            self._target_point[i] = point_m
            self._target_normal[i] = n / np.linalg.norm(n)
            self._target_given[i] = 1
