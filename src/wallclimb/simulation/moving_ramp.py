"""Route mode's Moving: the holding limbs approach the holding pose along a ramp, not a step.

On entering Moving at :math:`t_0` a limb's PD targets go from its pose then to the holding pose over
:data:`MOVING_RAMP_S`: with :math:`s = \\min(1, (t - t_0) / T)`, hinge targets move linearly,
:math:`q_d = q_0 + s (q_1 - q_0)`, and ball-joint targets along the great circle,
:math:`q_d = \\mathrm{slerp}(q_0, q_1, s)`. The free wall's step to the holding pose accelerates the
body at three to four body weights at once, more than the holds can take.
"""

from __future__ import annotations

import math
from typing import Any

import mujoco
import numpy as np

from wallclimb.control.pd import PdTargets, PoseTarget
from wallclimb.model.climber import ClimberModel

MOVING_RAMP_S = 0.6
"""Moving approaches the holding pose along a ramp of this length (a step jolts the grips)."""


def slerp(a: np.ndarray, b: np.ndarray, s: float) -> np.ndarray:
    """Spherical interpolation of unit quaternions, shortest way (``s`` in [0, 1])."""
    d = float(a @ b)
    if d < 0.0:
        b, d = -b, -d
    if d > 0.9995:
        q = a + s * (b - a)
        return q / np.linalg.norm(q)
    th = math.acos(d)
    return (math.sin((1.0 - s) * th) * a + math.sin(s * th) * b) / math.sin(th)


class MovingRamps:
    """The limbs on their way to the holding pose, and their PD targets along the way."""

    def __init__(self, climber: ClimberModel, pd: PdTargets) -> None:
        self._c = climber
        self._pd = pd
        self._ramps: dict[int, tuple[Any, ...]] = {}
        self._ball_actuators = np.concatenate([b.actuators for b in climber.ball_joints])

    def __bool__(self) -> bool:
        return bool(self._ramps)

    def start(self, i: int, data: mujoco.MjData, goal: PoseTarget) -> None:
        """Limb ``i`` goes from its pose now to ``goal`` (its holding pose's targets)."""
        acts, angles, balls, quats = goal
        start_angles = data.actuator_length[acts].copy()
        start_quats = [
            data.qpos[self._c.ball_joints[k].qposadr : self._c.ball_joints[k].qposadr + 4].copy() for k in balls
        ]
        self._ramps[i] = (float(data.time), acts, start_angles, np.asarray(angles), balls, start_quats, list(quats))
        self.advance(float(data.time))

    def stop(self, i: int) -> None:
        """Limb ``i`` leaves Moving (its targets stay where the ramp left them)."""
        self._ramps.pop(i, None)

    def advance(self, t_s: float) -> None:
        """Set every ramping limb's PD targets for time ``t_s``; a finished ramp ends."""
        pd = self._pd
        for i, (t0, acts, a0, a1, balls, q0, q1) in list(self._ramps.items()):
            s = min(1.0, (t_s - t0) / MOVING_RAMP_S)
            hinge = ~np.isin(acts, self._ball_actuators)
            pd.angle[acts[hinge]] = a0[hinge] + s * (a1[hinge] - a0[hinge])
            for k, qa, qb in zip(balls, q0, q1, strict=True):
                pd.quat[k] = slerp(qa, np.asarray(qb), s)
            if s >= 1.0:
                del self._ramps[i]
