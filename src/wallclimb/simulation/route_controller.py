"""Route mode: the climbing controller on a route of holds, with contact-before-motion and grip strength.

It is :class:`~wallclimb.simulation.controller.ClimbController` with these changes, all switched on by
``SimulationConfig(route=...)`` (the free-wall path is untouched):

1. **Contact before motion** (:class:`~wallclimb.simulation.route_planning.PlannedController`): three
   points of contact before a swing, a target hold chosen by the planner when the swing starts, a grip
   only within the hold's capture radius, re-reaches after a break or a reach that does not arrive.
2. **Reaching drives the effector to the hold**: Eq. 3 generalised (:mod:`wallclimb.control.touch_target`)
   and PD targets on a pose of the limb solved onto the hold every :data:`AIM_EVERY_S`
   (:mod:`wallclimb.control.reach_pose`). **A hand's swing is aimed at its hold too**: instead of the
   strategy's fixed swing pose, the pose that puts the hand :data:`SWING_AIM_OUT_M` in front of its
   target hold (straight out from the face first, :data:`SWING_CLEAR_M`), solved again every
   :data:`AIM_EVERY_S`; the swing ends (Reached) once the hand is within :data:`SWING_NEAR_M` of that point.
3. **A leg's Moving goes to a holding pose fitted to the grips** (:mod:`wallclimb.simulation.route_posture`),
   along a linear ramp, ending on time.
4. **Grip strength** (:mod:`wallclimb.simulation.grip_limits`) with each hold's kind.
5. **One-sided feet in the least-norm split** (:mod:`wallclimb.control.route_support`): each tick, before
   the hot path's tick (its :attr:`~wallclimb.control.hotpath.HotPath.before_tick` seam), the split leaves
   out a holding foot it would ask to pull off its ledge, and the others carry the body.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import mujoco
import numpy as np

from wallclimb.climbing.states import EndEffectorState
from wallclimb.climbing.strategy import Strategy
from wallclimb.control.reach_pose import ReachPose
from wallclimb.control.route_support import OneSidedFeet
from wallclimb.control.support import SupportGains
from wallclimb.control.touch_target import APPROACH_M, STANDOFF_M
from wallclimb.model.climber import ClimberModel, EffectorIndex
from wallclimb.simulation.move_ramp import linear
from wallclimb.simulation.route_planning import PlannedController, RouteSetup
from wallclimb.simulation.route_posture import MOVING_RAMP_S, FittedHolding

__all__ = ["ROUTE_SUPPORT", "RouteController", "RouteSetup"]

S = EndEffectorState
AIM_EVERY_S = 0.05
"""A reaching limb's pose towards its hold is solved again this often (the body moves under it)."""
AIM_STANDOFF_M = 0.01
"""Once over its hold, the pose aims the effector this far in front of the hold's grip point."""
SWING_AIM_OUT_M = 0.1
"""A swinging hand's pose aims it this far in front of its target point (clear of the face)."""
SWING_NEAR_M = 0.1
"""A swinging hand's swing ends once it is this close to its aim point (checked at each re-aim)."""
SWING_CLEAR_M = 0.05
"""Until a swinging hand is this far out from the face (from its target point's plane), its pose aims it
:data:`SWING_AIM_OUT_M` straight out from where it is, not yet at the hold. Aimed at the hold from the
face, the arm's pose pressed the hand into the face (up to 0.56 body weights for 0.3 s, crosswise
1.55 m on beginner), pushing the body off the wall onto the other hand's crimp. Measured on the route
matrix (docs/routes.md, round 8): 57 -> 58 of 60 runs pass (the one that ended with a hand 0.104 s over
its limit tops out within it), grip breaks 156 / 372 -> 175 / 437 (hands / feet)."""
SWING_AIMED = ("hand",)
"""Effectors (name endings) whose swing is aimed at the target hold. Measured on the route matrix
(docs/routes.md): aimed hand swings, falls 7 -> 1 of 60 runs (passes 52 -> 51); aimed foot swings left
a foot re-reaching for its hold all run (20 re-reaches in 40 s of crosswise on beginner)."""

ROUTE_SUPPORT = SupportGains(distribution="least-norm")
"""Route mode's grip support: the weighted least-norm split (feet three times the hands), not the free
wall's effort solve. Measured on the route matrix (benchmarks/route_matrix.py, 120 s, docs/routes.md):
least-norm 24 of 60 runs pass; the effort solve 15 with its foot ledge rows, 8 without, 14 as
least-norm within the limits, 13 with a 0.6 hold margin. The grips' physical limits (a hand's pull,
a foot that only pushes) are judged on MuJoCo's constraint forces either way (grip_limits.py)."""


class RouteController(PlannedController):
    """:class:`ClimbController` on a route (see the module docstring)."""

    foot_ledge_rows = True  # with the effort solve: a foot on a foothold is asked only to push (grip_limits.py)

    def __init__(
        self,
        climber: ClimberModel,
        data: mujoco.MjData,
        strategy: Strategy,
        setup: RouteSetup,
        support_gains: SupportGains | None = None,
    ) -> None:
        """``support_gains``: ``None`` gives :data:`ROUTE_SUPPORT` (the least-norm split)."""
        super().__init__(climber, data, strategy, setup, ROUTE_SUPPORT if support_gains is None else support_gains)
        self.reach_pose = ReachPose(climber)
        self._aimed_s = np.full(len(climber.effectors), -np.inf)
        self._swing_aimed = [e.name.endswith(SWING_AIMED) for e in climber.effectors]
        self.fitted = FittedHolding(climber, data, self.reach_pose, self._metrics, setup.frame)
        self._sensors = [*self.fitted.sensors]
        self.one_sided = OneSidedFeet(self.support, [e.name.endswith("foot") for e in climber.effectors], self.weight_n)
        self._split_key: tuple[bool, ...] | None = None
        if self.support.gains.distribution == "least-norm":
            self.hot.before_tick = self._one_sided_split

    def _one_sided_split(self) -> bool:
        """Before the hot path's tick: the holding pattern less the feet that would pull (``control.route_support``).

        Returns whether the COM velocity was brought up to date on the way (the hot path then does not
        compute it again).
        """
        frame = self.setup.frame
        friction = [float(self.hold_friction[j]) if j >= 0 else 0.0 for j in self.held]
        key = self.one_sided.active(self.data, self._holding_key, frame.normal, frame.up, friction)
        if key != self._split_key:
            self.hot.set_grips(key)
            self._split_key = key
        return self.one_sided.com_velocity_fresh

    def _grips_changed(self) -> None:
        super()._grips_changed()
        self._split_key = self._holding_key

    def _on_enter(self, i: int, e: EffectorIndex, state: EndEffectorState) -> None:
        if state == S.MOVING and self.fitted.applies(e):
            self._move_to_fitted_pose(i, e)
            return
        super()._on_enter(i, e, state)
        if state.is_reaching:
            self._aim(i, float(self.data.time))
        elif state == S.SWINGING and self._swing_aimed[i]:
            self.fitted.sensors[i].swing_arrived = False
            self._aim_swing(i, float(self.data.time))

    def _move_to_fitted_pose(self, i: int, e: EffectorIndex) -> None:
        """Moving: ramp limb ``i`` to its pose for the shared root placement (``simulation.route_posture``).

        The strategy's holding pose is put back after the ramp has taken the fitted one.
        """
        if self._next_pose[i].get("hold") is not None:  # a live edit of the holding pose: take it first
            self._take_pose(i, e, "hold")
        strategy_pose = self._pose_targets[i]["hold"]
        fitted = self.fitted.targets(self.data, i, self.holding, self._com_distance_m, strategy_pose)
        self._pose_targets[i]["hold"] = fitted
        try:
            super()._on_enter(i, e, S.MOVING)
        finally:
            self._pose_targets[i]["hold"] = strategy_pose

    def _moving_ramp(self, i: int) -> tuple[float, Callable[[float], float]]:
        """Route mode's Moving: a linear ramp of :data:`MOVING_RAMP_S` to the holding pose, whatever the
        strategy's ``move_ramp`` (the free wall's step accelerates the body at three to four body weights
        at once, more than the holds can take)."""
        return MOVING_RAMP_S, linear

    def _aim(self, i: int, t_s: float) -> None:
        """Set reaching limb ``i``'s PD targets to the chain pose that puts its effector at its hold.

        The aim point is the target point (:mod:`wallclimb.control.touch_target`) moved out along the
        face normal: by :data:`~wallclimb.control.touch_target.STANDOFF_M` while the effector is
        farther than :data:`~wallclimb.control.touch_target.APPROACH_M` from it along the face (it
        travels clear of the face), by :data:`AIM_STANDOFF_M` once over it (the target force brings
        it onto the hold). Solved by :class:`~wallclimb.control.reach_pose.ReachPose`.
        """
        self._aimed_s[i] = t_s
        e = self.climber.effectors[i]
        target = self.target_touch.targets.get(e.name)
        if target is None:
            return
        n = self.setup.frame.normal
        gap = target - self.data.site_xpos[e.site]
        along = gap - float(gap @ n) * n
        out = STANDOFF_M if float(along @ along) > APPROACH_M**2 else AIM_STANDOFF_M
        self.pd.follow(e.chain, False)
        self._pose_onto(i, target + out * n)

    def _aim_swing(self, i: int, t_s: float) -> None:
        """Set swinging hand ``i``'s PD targets to the chain pose that puts it :data:`SWING_AIM_OUT_M`
        in front of its target point, and note whether it has arrived (within :data:`SWING_NEAR_M`).

        The paper's swing pose is one fixed pose per strategy; on a route the hold may lie anywhere in
        reach, and the fixed pose left the hand to find it in Reached while the body had swung on
        three grips. Solved by :class:`~wallclimb.control.reach_pose.ReachPose`, as :meth:`_aim`. While the
        hand is less than :data:`SWING_CLEAR_M` out from the face it aims straight out first.
        """
        self._aimed_s[i] = t_s
        e = self.climber.effectors[i]
        target = self.target_touch.targets.get(e.name)
        if target is None:
            return
        n = self.setup.frame.normal
        point = target + SWING_AIM_OUT_M * n
        here = self.data.site_xpos[e.site]
        gap = point - here
        self.fitted.sensors[i].swing_arrived = float(gap @ gap) < SWING_NEAR_M**2
        if float((here - target) @ n) < SWING_CLEAR_M:  # still at the face: first straight out from it
            point = here + SWING_AIM_OUT_M * n
        self._pose_onto(i, point)

    def _pose_onto(self, i: int, world_p_aim: np.ndarray) -> None:
        """Set limb ``i``'s PD targets to its chain pose that puts its effector site at ``world_p_aim``."""
        hinges, balls, _ = self.reach_pose.solve(self.data, i, world_p_aim)
        pd = self.pd
        for act, angle in hinges:
            pd.angle[act] = angle
        for k, q in balls:
            pd.quat[k] = q

    def start(self) -> None:
        """As the free wall's start; remember the centre of mass's distance from the (tilted) face."""
        d = self.data
        mujoco.mj_forward(self.climber.model, d)
        self._com_distance_m = float(d.subtree_com[self.climber.root_body] @ self.setup.frame.normal)
        super().start()

    def tick(self) -> None:
        """Aim the reaching limbs and swinging hands, move the support's target with the tilted face, then the
        grip-limited tick.

        On a tilted wall (angle :math:`a`) the grip support keeps the centre of mass at its start distance
        :math:`d_0` from the face: at height :math:`z` that is :math:`x^* = -z \\tan a - d_0 / \\cos a`.
        """
        d = self.data
        t = float(d.time)
        for i in self._reaching:
            if t - self._aimed_s[i] >= AIM_EVERY_S - 1e-9:
                self._aim(i, t)
        for i, f in enumerate(self.fsms):
            if f.state is S.SWINGING and self._swing_aimed[i] and t - self._aimed_s[i] >= AIM_EVERY_S - 1e-9:
                self._aim_swing(i, t)
        a = math.radians(self.setup.frame.angle_deg)
        if a:
            z = float(d.subtree_com[self.climber.root_body][2])
            self.hot.set_wall_distance(z * math.tan(a) + self._com_distance_m / math.cos(a))
        super().tick()

    # ------------------------------------------------------------ grip strength
    def _limits(self, i: int) -> tuple[float, float] | None:
        j = int(self.held[i])
        return None if j < 0 else (float(self.hold_pull_n[j]), float(self.hold_friction[j]))

    def _still_on_hold(self, i: int) -> bool:
        j = int(self.held[i])
        e = self.climber.effectors[i]
        gap = self.data.site_xpos[e.site] - (self.hold_points[j] + self._effector_radius[i] * self.setup.frame.normal)
        return float(np.sqrt(gap @ gap)) <= self.hold_radius_m[j]

    # ---------------------------------------------------------------- results
    def topped_out(self) -> bool:
        """A hand holds the route's highest hand hold."""
        top = self.setup.route.top_index
        return any(self.held[i] == top for i, e in enumerate(self.climber.effectors) if e.name.endswith("hand"))

    def stuck_now(self) -> list[str]:
        """Limbs whose latest swing found no other hold in reach, or that wait now for any hold."""
        return [
            e.name
            for e, w, s in zip(self.climber.effectors, self._waiting_since, self.stuck_now_, strict=True)
            if w is not None or s
        ]

    def summary(self, t_s: float) -> dict[str, Any]:
        """Route-mode keys of ``summary.json``."""
        names = [e.name for e in self.climber.effectors]
        waiting = [0.0 if w is None else t_s - w for w in self._waiting_since]
        return self.grip_summary() | {
            "route": self.setup.route.name,
            "wall_angle_deg": self.setup.frame.angle_deg,
            "holds_used": len(self.holds_used),
            "max_capture_ratio": self.max_capture_ratio,
            "rereaches": dict(zip(names, self.rereaches, strict=True)),
            "stuck": bool(self.stuck_now()),
            "stuck_limbs": self.stuck_now(),
            "stuck_swings": dict(zip(names, self.stuck_swings, strict=True)),
            "support_wait_s": {
                n: float(s + (0.0 if w is None else t_s - w))
                for n, s, w in zip(names, self.support_wait_s, self._support_wait_since, strict=True)
            },
            "stuck_s": {n: float(s + w) for n, s, w in zip(names, self.stuck_s, waiting, strict=True)},
        }
