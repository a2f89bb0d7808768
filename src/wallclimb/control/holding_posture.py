"""Route mode's holding pose: the limbs' Moving goal solved from where the body should go, not fixed angles.

The paper's Moving state drives every holding limb to one fixed holding pose (bent arm, straight
leg). On a route the four grips sit wherever the holds are, so the four fixed poses seldom fit one
body placement: the limbs that hold form a closed chain, and the PD springs of poses that do not
fit it fight each other through the grips. The grips' constraint forces then carry those internal
forces: a standing foot is lifted off its hold by the leg that straightens beside it, the centre
of mass drifts out from the face (from 0.3 m to 0.6-0.9 m in 5 to 20 s, measured on ``random:2``
and ``beginner`` runs; docs/routes.md) and the hands carry what the feet lose.

Here the Moving goal is *one* body placement that every holding limb can reach. With the wall's
outward normal :math:`\\hat n`, its up axis :math:`\\hat u`, the centre of mass :math:`c` and its
start distance from the face :math:`d_0`, the root (pelvis) is shifted by

.. math:: s(r) = \\mathrm{clip}(d_0 - c \\cdot \\hat n, \\pm s_{in})\\, \\hat n + r\\, \\hat u,

back towards the start distance and up the face by :math:`r`, the largest of :data:`RISE_STEPS_M`
for which every holding foot's chain (:data:`LIMITING`) still reaches its grip point
(:class:`~wallclimb.control.reach_pose.ReachPose` from the shifted root, miss at most
:data:`FEASIBLE_MISS_M`). Each holding limb's goal is then its chain's pose that keeps its effector
on its grip with the root at :math:`s(r)`; the limbs hold a consistent closed chain, and the
legs' push and the arms' pull move the body there together.
"""

from __future__ import annotations

import mujoco
import numpy as np

from wallclimb.control.reach_pose import ReachPose
from wallclimb.model.climber import ClimberModel

RISE_STEPS_M = (0.2, 0.15, 0.1, 0.05, 0.0)
"""Candidate rises of the root up the face per Moving (m), tried from the largest."""
INWARD_MAX_M = 0.1
""":math:`s_{in}`: the largest step back towards the start distance from the face per Moving (m)."""
FEASIBLE_MISS_M = 0.01
"""A limb reaches its grip from the shifted root when its solved effector lies this close to it (m)."""
LIMITING = ("foot",)
"""Effectors (name endings) whose reach limits the rise."""

Pose = tuple[list[tuple[int, float]], list[tuple[int, np.ndarray]]]
"""(actuator, hinge angle rad) of each hinge and (ball index, quaternion) of each ball joint of a chain."""


class HoldingPosture:
    """The shared root shift and each holding limb's pose for it (see the module docstring)."""

    def __init__(self, climber: ClimberModel, reach_pose: ReachPose) -> None:
        self._c = climber
        self._ik = reach_pose

    def shift(
        self, data: mujoco.MjData, holding: np.ndarray, normal: np.ndarray, up: np.ndarray, distance_m: float
    ) -> np.ndarray:
        """:math:`s(r)` (world, m) for the limbs flagged in ``holding`` and start distance ``distance_m``."""
        c = self._c
        com = data.subtree_com[c.root_body]
        inward = float(np.clip(distance_m - float(com @ normal), -INWARD_MAX_M, INWARD_MAX_M)) * normal
        limbs = [
            (k, e) for k, e in enumerate(c.effectors) if holding[k] and any(e.name.endswith(end) for end in LIMITING)
        ]
        for rise in RISE_STEPS_M:
            shift = inward + rise * up
            if all(
                self._ik.solve(data, k, data.site_xpos[e.site].copy(), shift)[2] <= FEASIBLE_MISS_M for k, e in limbs
            ):
                return shift
        return inward

    def pose(self, data: mujoco.MjData, effector: int, shift_m: np.ndarray) -> Pose:
        """The pose of ``effector``'s chain that keeps its site where it is with the root shifted by ``shift_m``."""
        site = self._c.effectors[effector].site
        hinges, balls, _ = self._ik.solve(data, effector, data.site_xpos[site].copy(), shift_m)
        return hinges, balls
