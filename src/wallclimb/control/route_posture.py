"""Route mode's Moving: a holding pose fitted to the grips, reached along a linear ramp, ended on time.

On a route the four grips sit wherever the holds are, and the strategy's four fixed holding poses
seldom fit one body (their PD springs fight each other through the grips). So a leg's Moving goes to
a pose of its own chain fitted to the grips instead (:mod:`wallclimb.control.holding_posture`): the
limbs entering Moving within :data:`POSTURE_SHARED_S` of each other share one root placement

.. math:: s(r) = \\mathrm{clip}(d_0 - c \\cdot \\hat n, \\pm 0.1\\,\\mathrm{m})\\, \\hat n + r\\, \\hat u

(back towards the centre of mass's start distance :math:`d_0` from the face, up it by the largest
rise :math:`r` for which every holding foot still reaches its grip), and each ramps to the pose that
keeps its effector on its grip with the root at :math:`s(r)`. The arms keep the strategy's bent-arm
pose except on a slab (:data:`ARMS_FITTED_BELOW_DEG`); that pose, which the closed chain of the grips
cannot reach, is pulled towards with a bounded spring (:data:`BENT_ARM_SPRING`,
:meth:`FittedHolding.bound_bent_arms`). Every route-mode Moving approaches its goal along a linear ramp
of :data:`MOVING_RAMP_S` and ends :data:`SETTLE_S` after it at the latest (:class:`FittedSensor`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from functools import partial

import mujoco
import numpy as np

from wallclimb.control.holding_posture import HoldingPosture
from wallclimb.control.limb_sensor import LimbObserver
from wallclimb.control.pd import PdTargets, PoseTarget
from wallclimb.control.reach_pose import ReachPose
from wallclimb.model.climber import ClimberModel, EffectorIndex
from wallclimb.routes.geometry import WallFrame

MOVING_RAMP_S = 0.6
"""Route mode's Moving approaches the holding pose along a linear ramp of this length (a step jolts the grips)."""
SETTLE_S = 0.2
"""Route mode's Moving ends this long after its ramp has arrived (the body settles on the new pose)."""
ARMS_FITTED_BELOW_DEG = 0.0
"""The arms' Moving goes to the fitted pose too on walls tilted less than this (a slab); on a vertical
or overhanging wall they keep the strategy's bent-arm holding pose, which pulls the chest in to the
hands. Measured on the route matrix (docs/routes.md): the arms fitted everywhere passed 14 / 11 / 10 of
20 runs at -20 / 0 / +15 degrees, the bent arms everywhere 8 / 15 / 12."""
BENT_ARM_SPRING = 0.3
"""Spring bound :math:`\\alpha_i` (fraction of each joint's strength, ``control/pd.py``) of every DOF of an arm
in Moving towards the strategy's bent-arm holding pose while its hand and at least one other effector
grip. The grips close a loop through the body, so the arm cannot reach that pose, and an unbounded
spring pulls with 60-90 % of the shoulder's, elbow's and wrist's strength (traced on ``random-hard:2000``,
1.55 m, vertical wall): the pull lifts the body off the legs, a standing foot is pulled up off its
ledge while the split asks it for 0.9 body weights, and the hands take the load. **A fit**, like the
free wall's ``moving_arm_spring``: on the development seeds (``random:2000-2005``, ``random-hard:2000-2005``,
three bodies, crosswise and frog, 90 s) +25 and +30 degrees top out 59 of 144 climbs unbounded, 63 at 0.5,
68 at 0.3, 60 at 0.2 (66 at 0.3 with the Fixed arms bounded too), and 0 / +15 degrees 112 of 144 unbounded,
132 at 0.3; the benchmark seeds, run once after the choice, top out 255 of 324 climbs (254 unbounded) and
34 fall (39) (docs/history/routes.md)."""
POSTURE_SHARED_S = 0.25
"""Limbs entering Moving within this long of each other share one root placement (their poses fit together)."""


class FittedSensor(LimbObserver):
    """A limb sensor whose Moving ends at :attr:`moved_at_s` (the fitted pose's ramp and settling), and
    whose aimed swing ends when :attr:`swing_arrived`.

    The paper's Moving ends when the limb's pose is near the strategy's holding pose; route mode's
    Moving goes to a pose fitted to the grips instead, so it ends on time. Likewise a hand's swing
    aimed at its hold (:mod:`wallclimb.control.holds`) ends on arrival, not at the
    strategy's swing pose.
    """

    moved_at_s = math.inf
    swing_arrived = False
    """Set by the route controller: the aimed swing's effector is near its aim point."""

    def pose_error(self, kind: str) -> float:
        if kind == "hold" and self._data.time >= self.moved_at_s:
            return 0.0
        if kind == "swing" and self.swing_arrived:
            return 0.0
        return super().pose_error(kind)


class FittedHolding:
    """The fitted holding pose of each limb entering Moving, one root placement shared by those entering together."""

    def __init__(
        self,
        climber: ClimberModel,
        data: mujoco.MjData,
        reach_pose: ReachPose,
        pose_error_now: Callable[[int, str], float],
        frame: WallFrame,
    ) -> None:
        self.posture = HoldingPosture(climber, reach_pose)
        self._effectors = climber.effectors
        self._frame = frame
        self._arms_fitted = frame.angle_deg < ARMS_FITTED_BELOW_DEG
        self._shift = np.zeros(3)
        self._shift_s = -math.inf
        self.sensors = [FittedSensor(data, partial(pose_error_now, i)) for i in range(len(climber.effectors))]
        """Each limb's sensor (its Moving ends on time)."""

    def bound_bent_arms(self, pd: PdTargets, holding: np.ndarray, moving: Sequence[bool]) -> None:
        """Bound at :data:`BENT_ARM_SPRING` the springs of each arm in Moving towards the strategy's bent-arm pose
        (``moving``) whose hand holds while another effector holds too; every other such arm's springs are
        its constructor's (``pd.unbound_springs``). Call after every state change."""
        loop = int(np.count_nonzero(holding)) >= 2
        for i, e in enumerate(self._effectors):
            if not e.name.endswith("hand") or self.applies(e):
                continue
            if loop and holding[i] and moving[i]:
                pd.bound_springs(e.chain, np.full(len(e.chain), BENT_ARM_SPRING))
            else:
                pd.unbound_springs(e.chain)

    def applies(self, e: EffectorIndex) -> bool:
        """Whether limb ``e``'s Moving goes to the fitted pose (the legs; the arms too on a slab)."""
        return e.name.endswith("foot") or self._arms_fitted

    def targets(
        self, data: mujoco.MjData, i: int, holding: np.ndarray, com_distance_m: float, strategy: PoseTarget
    ) -> PoseTarget:
        """Limb ``i``'s holding-pose targets fitted to the grips (``strategy``'s actuators and ball joints).

        The root placement is solved again only when :data:`POSTURE_SHARED_S` has passed since the last
        one (limbs entering Moving together share it). Calling this starts limb ``i``'s ramp: its
        Moving ends :data:`MOVING_RAMP_S` + :data:`SETTLE_S` from now at the latest.
        """
        t = float(data.time)
        if t - self._shift_s >= POSTURE_SHARED_S:
            self._shift = self.posture.shift(data, holding, self._frame.normal, self._frame.up, com_distance_m)
            self._shift_s = t
        hinges, balls = self.posture.pose(data, i, self._shift)
        acts, _, ball_index, _ = strategy
        angle = dict(hinges)
        quat = dict(balls)
        self.sensors[i].moved_at_s = t + MOVING_RAMP_S + SETTLE_S
        return acts, np.array([angle.get(int(a), 0.0) for a in acts]), ball_index, [quat[k] for k in ball_index]
