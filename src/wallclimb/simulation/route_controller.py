"""Route mode: the climbing controller on a route of holds, with contact-before-motion and grip strength.

It is :class:`~wallclimb.simulation.controller.ClimbController` with these changes, all switched on by
``SimulationConfig(route=...)`` (the free-wall path is untouched):

1. **Three points of contact.** A requested swing waits until at least :data:`MIN_FIRM_HOLDERS` other
   limbs hold firmly (in Holding for :data:`FIRM_AFTER_S`, load within its limit now); the wait is
   counted (``support_wait_s``).
2. **Target hold at swing start.** A limb's swing starts only when the planner
   (:mod:`wallclimb.routes.planner`) finds a hold within reach. If no other hold is in reach it takes
   its own hold again (so that the strategy goes on; counted in ``stuck_swings``); if none at all, the
   swing stays pending, the limb keeps holding, and the time it waits is counted (``stuck_s``).
   ``stuck`` in the summary: some limb's latest swing found no other hold, or it waits now. When the
   swing pose is reached the body has moved, and the planner chooses again from there.
3. **Reaching drives the effector to the hold**: Eq. 3 generalised (:mod:`wallclimb.control.touch_target`)
   and PD targets on a pose of the limb solved onto the hold every :data:`AIM_EVERY_S`
   (:mod:`wallclimb.control.reach_pose`).
4. **A grip forms only within the hold's capture radius**: Reached / Gave-Up end when the effector's
   site is within ``radius_m`` of its target hold's grip point; touching bare wall never grips.
5. **A leg's Moving goes to a holding pose fitted to the grips** (:mod:`wallclimb.control.holding_posture`):
   one root placement, back towards the start distance from the face and up it as far as the
   holding feet reach, instead of the paper's fixed straight leg (the arms too on a slab,
   :data:`ARMS_FITTED_BELOW_DEG`); Moving ends :data:`SETTLE_S` after its ramp at the latest. Every
   Moving approaches its goal along a linear ramp of :data:`MOVING_RAMP_S`
   (:mod:`wallclimb.simulation.move_ramp`).
6. **Grip strength** (:mod:`wallclimb.simulation.grip_limits`, with each hold's kind): a broken grip
   sends the limb to Gave-Up, which re-reaches for the nearest usable hold other than the one that
   broke, gripping no sooner than :data:`REGRIP_AFTER_BREAK_S`. A reach that has not arrived after
   :data:`REREACH_S` re-plans likewise, for the nearest usable hold this reach has not tried yet (a
   foot that could not get onto one hold no longer alternates between the same two for the rest of
   the run while the other limbs wait for it).
7. **One-sided feet in the least-norm split** (:mod:`wallclimb.control.route_support`): each tick the
   split leaves out a holding foot it would ask to pull off its ledge, and the others carry the body.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from typing import Any

import mujoco
import numpy as np

from wallclimb.climbing.fsm import EndEffectorStateMachine, LimbSensor
from wallclimb.climbing.states import EndEffectorState
from wallclimb.climbing.strategy import LimbTiming, Strategy
from wallclimb.control.holding_posture import HoldingPosture
from wallclimb.control.reach_pose import ReachPose
from wallclimb.control.route_support import OneSidedFeet
from wallclimb.control.support import SupportGains
from wallclimb.control.touch_target import APPROACH_M, STANDOFF_M, TouchTargetControl
from wallclimb.model.climber import ClimberModel, EffectorIndex
from wallclimb.routes.geometry import WallFrame, hold_points
from wallclimb.routes.planner import LimbGeometry, choose_hold
from wallclimb.routes.route import Route
from wallclimb.simulation.controller import _LimbSensor
from wallclimb.simulation.grip_limits import GripLimitedController
from wallclimb.simulation.move_ramp import linear

S = EndEffectorState
REREACH_S = 1.5
"""A reach that has not arrived after this long re-plans for the nearest usable hold it has not tried yet
(all tried: it starts the round again). Measured on the route matrix (docs/routes.md): re-planning for
the nearest hold other than the current target left feet looping between two holds (73 re-reaches in
one run) while the others waited for three firm grips; 12 of 60 runs stuck, 3 with the round."""
MIN_FIRM_HOLDERS = 3
"""A limb lets go only while this many other limbs hold firmly (a climber's three points of contact)."""
REGRIP_AFTER_BREAK_S = 0.1
"""A limb whose grip broke grips again no sooner than this (a hand cannot hang on by re-grabbing at
every tick: each grab's constraint impulse would carry the body a little)."""
FIRM_AFTER_S = 0.3
"""A grip counts as firm this long after it formed."""
AIM_EVERY_S = 0.05
"""A reaching limb's pose towards its hold is solved again this often (the body moves under it)."""
AIM_STANDOFF_M = 0.01
"""Once over its hold, the pose aims the effector this far in front of the hold's grip point."""


ROUTE_SUPPORT = SupportGains(distribution="least-norm")
"""Route mode's grip support: the weighted least-norm split (feet three times the hands), not the free
wall's effort solve. Measured on the route matrix (benchmarks/route_matrix.py, 120 s, docs/routes.md):
least-norm 24 of 60 runs pass; the effort solve 15 with its foot ledge rows, 8 without, 14 as
least-norm within the limits, 13 with a 0.6 hold margin. The grips' physical limits (a hand's pull,
a foot that only pushes) are judged on MuJoCo's constraint forces either way (grip_limits.py)."""

MOVING_RAMP_S = 0.6
"""Route mode's Moving approaches the holding pose along a linear ramp of this length (a step jolts the grips)."""
SETTLE_S = 0.2
"""Route mode's Moving ends this long after its ramp has arrived (the body settles on the new pose)."""
ARMS_FITTED_BELOW_DEG = 0.0
"""The arms' Moving goes to the fitted pose too on walls tilted less than this (a slab); on a vertical
or overhanging wall they keep the strategy's bent-arm holding pose, which pulls the chest in to the
hands. Measured on the route matrix (docs/routes.md): the arms fitted everywhere passed 14 / 11 / 10 of
20 runs at -20 / 0 / +15 degrees, the bent arms everywhere 8 / 15 / 12."""
POSTURE_SHARED_S = 0.25
"""Limbs entering Moving within this long of each other share one root placement (their poses fit together)."""


@dataclass(frozen=True)
class RouteSetup:
    """A route placed on a wall, with the start hold of each effector."""

    route: Route
    frame: WallFrame
    start: tuple[int, int, int, int]
    """Index of each effector's start hold (effector order)."""


class _GatedMachine(EndEffectorStateMachine):
    """A state machine whose swing waits until ``gate(t)`` (the planner) finds a target hold."""

    def __init__(self, name: str, timing: LimbTiming, t_s: float, gate: Callable[[float], bool]) -> None:
        super().__init__(name, timing, t_s)
        self._gate = gate

    def update(self, t_s: float, sensor: LimbSensor) -> list[str]:
        if "swing" in self.pending and self.state.is_holding and not self._gate(t_s):
            self.pending.discard("swing")
            try:
                return super().update(t_s, sensor)
            finally:
                self.pending.add("swing")
        return super().update(t_s, sensor)


class _RouteSensor(_LimbSensor):
    """A limb sensor whose Moving ends at :attr:`moved_at_s` (the fitted pose's ramp and settling).

    The paper's Moving ends when the limb's pose is near the strategy's holding pose; route mode's
    Moving goes to a pose fitted to the grips instead, so it ends on time.
    """

    moved_at_s = math.inf

    def pose_error(self, kind: str) -> float:
        if kind == "hold" and self._data.time >= self.moved_at_s:
            return 0.0
        return super().pose_error(kind)


class RouteController(GripLimitedController):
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
        super().__init__(
            climber, data, strategy, setup.frame, ROUTE_SUPPORT if support_gains is None else support_gains
        )
        self.setup = setup
        route, frame = setup.route, setup.frame
        self.target_touch = TouchTargetControl(climber)
        self.reach_pose = ReachPose(climber)
        self._aimed_s = np.full(len(climber.effectors), -np.inf)
        self._broke_s = np.full(len(climber.effectors), -np.inf)
        """When each effector's grip last broke."""
        self.touch = self.target_touch
        self.hot._touch = self.target_touch  # the hot path asks this one for each reaching effector's force
        self.fsms = [
            _GatedMachine(f.name, f.timing, data.time, partial(self._may_swing, i)) for i, f in enumerate(self.fsms)
        ]
        m = climber.model
        self.hold_points = hold_points(route, frame)
        self.hold_yz = np.array([[h.y_m, h.z_m] for h in route.holds])
        kinds = [route.kinds[h.kind] for h in route.holds]
        self.hold_radius_m = np.array([k.radius_m for k in kinds])
        self.hold_friction = np.array([k.friction for k in kinds])
        self.hold_pull_n = np.array([k.hand_pull_bw for k in kinds]) * self.weight_n
        self._usable = [np.array([h.usable_by(e.name) for h in route.holds]) for e in climber.effectors]
        self._effector_radius = np.array([float(m.geom_size[e.geom, 0]) for e in climber.effectors])
        self._root_joint = [int(climber.dof_joint[e.chain[0]]) for e in climber.effectors]
        self.reach_m = self._straight_reach(m)
        """Distance from each limb's root joint to its effector site with the limb straight (m)."""
        neff = len(climber.effectors)
        self.held = np.array(setup.start, dtype=np.int16)
        """Hold each effector holds (-1: none)."""
        self.target = np.full(neff, -1, dtype=np.int16)
        """Hold each effector reaches for (-1: none)."""
        self.rereaches = [0] * neff
        self.holds_used: set[int] = {int(j) for j in setup.start}
        self._waiting_since: list[float | None] = [None] * neff
        self.stuck_swings = [0] * neff
        """Swings that found no other hold in reach, so the limb took its own hold again."""
        self._tried: list[set[int]] = [set() for _ in range(neff)]
        """Holds the current reach of each effector re-planned away from (it did not arrive in time)."""
        self.stuck_now_ = [False] * neff
        """Whether each limb's latest swing found no other hold in reach."""
        self.stuck_s = np.zeros(neff)
        """Time each limb waited, holding, for a reachable hold to swing to (s)."""
        self._planned_s = np.zeros(neff)
        self._support_wait_since: list[float | None] = [None] * neff
        self.support_wait_s = np.zeros(neff)
        """Time each limb's swing waited for the other limbs to hold firmly (s)."""
        """Moving limbs on their way to the holding pose."""
        self.max_capture_ratio = 0.0
        """Largest distance from its hold at which a grip formed, over the hold's capture radius."""
        self.posture = HoldingPosture(climber, self.reach_pose)
        self._arms_fitted = frame.angle_deg < ARMS_FITTED_BELOW_DEG
        self._shift = np.zeros(3)
        self._shift_s = -math.inf
        self._route_sensors = [
            _RouteSensor(data, climber, e, mt) for e, mt in zip(climber.effectors, self._metrics, strict=True)
        ]
        self._sensors = [*self._route_sensors]
        self.one_sided = OneSidedFeet(self.support, [e.name.endswith("foot") for e in climber.effectors], self.weight_n)
        self._split_key: tuple[bool, ...] | None = None
        if self.support.gains.distribution == "least-norm":
            self._hot_tick = self.hot.tick
            self.hot.tick = self._one_sided_tick  # type: ignore[method-assign]

    def _one_sided_tick(self) -> None:
        """The hot path's tick on the holding pattern less the feet that would pull (``control.route_support``)."""
        frame = self.setup.frame
        friction = [float(self.hold_friction[j]) if j >= 0 else 0.0 for j in self.held]
        key = self.one_sided.active(self.data, self._holding_key, frame.normal, frame.up, friction)
        if key != self._split_key:
            self.hot.set_grips(key)
            self._split_key = key
        self._hot_tick()

    def _grips_changed(self) -> None:
        super()._grips_changed()
        self._split_key = self._holding_key

    def _straight_reach(self, m: mujoco.MjModel) -> np.ndarray:
        d = mujoco.MjData(m)  # qpos0: every joint at zero, the limbs straight
        mujoco.mj_kinematics(m, d)
        return np.array(
            [
                float(np.linalg.norm(d.site_xpos[e.site] - d.xanchor[j]))
                for e, j in zip(self.climber.effectors, self._root_joint, strict=True)
            ]
        )

    # ----------------------------------------------------------------- planning
    def _may_swing(self, i: int, t_s: float) -> bool:
        """Whether limb ``i`` may let go now: the others carry the body, and the planner finds a hold."""
        if not self._supported_without(i):
            if self._support_wait_since[i] is None:
                self._support_wait_since[i] = t_s
            return False
        since = self._support_wait_since[i]
        if since is not None:
            self.support_wait_s[i] += t_s - since
            self._support_wait_since[i] = None
        return self._plan(i, t_s)

    def _supported_without(self, i: int) -> bool:
        """Whether at least :data:`MIN_FIRM_HOLDERS` limbs other than ``i`` hold firmly.

        *Firmly*: in Holding (not reaching) for at least :data:`FIRM_AFTER_S` (the body's load has
        moved onto a new grip), with a grip that is not over-loaded now. Two limbs are
        not enough under these grip limits: a diagonal hand and foot lets the body swing about the
        line through their grips (a barn door), and two feet or two hands alone carry the whole
        body on holds that carry at most one body weight per hand and push only for a foot
        (measured: docs/routes.md).
        """
        t = float(self.data.time)
        firm = 0
        for k, f in enumerate(self.fsms):
            if (
                k != i
                and self.holding[k]
                and f.state.is_holding
                and self._over_s[k] == 0.0
                and t - f.holding_since_s >= FIRM_AFTER_S - 1e-9
            ):
                firm += 1
        return firm >= MIN_FIRM_HOLDERS

    def _plan(self, i: int, t_s: float, nearest: bool = False, avoid: int = -1) -> bool:
        """Choose effector ``i``'s target hold now; ``False`` (and count the wait) if none is in reach.

        ``nearest``: a re-reach (the usable hold nearest the effector); ``avoid``: a hold not to take
        (the one whose grip just broke), unless no other is in reach.
        """
        d = self.data
        e = self.climber.effectors[i]
        frame = self.setup.frame
        ry, rz, rout = frame.face(d.xanchor[self._root_joint[i]])
        ey, ez, _ = frame.face(d.site_xpos[e.site])
        free = np.ones(len(self.hold_yz), dtype=bool)
        for k in range(len(self.held)):
            if k != i:
                for j in (self.held[k], self.target[k]):
                    if j >= 0:
                        free[j] = False
        limb = LimbGeometry(
            e.name, (ry, rz), rout, (ey, ez), float(self.reach_m[i]), float(d.xpos[self.climber.root_body][1])
        )
        tried_free = free.copy()
        if nearest:  # a re-reach: not the holds this reach already failed to arrive at
            for h in self._tried[i]:
                free[h] = False
        j = None
        if avoid >= 0 and free[avoid]:
            free[avoid] = False
            j = choose_hold(limb, self.hold_yz, self._usable[i], free, nearest=nearest)
            free[avoid] = True
        if j is None:
            j = choose_hold(limb, self.hold_yz, self._usable[i], free, nearest=nearest)
        if j is None and nearest and self._tried[i]:  # every one tried: start the round again
            self._tried[i].clear()
            j = choose_hold(limb, self.hold_yz, self._usable[i], tried_free, nearest=nearest)
        if not nearest and self.fsms[i].state.is_holding:
            own = int(self.held[i])
            if j is None and own >= 0:
                j = own  # no other hold in reach: re-grip the one it has (the others climb on)
            self.stuck_now_[i] = j is None or j == own
            self.stuck_swings[i] += int(j is not None and j == own)
        if j is None:
            if self._waiting_since[i] is None and not nearest and self.fsms[i].state.is_holding:
                self._waiting_since[i] = t_s
            return False
        since = self._waiting_since[i]
        if since is not None:
            self.stuck_s[i] += t_s - since
            self._waiting_since[i] = None
        self.target[i] = j
        self._planned_s[i] = t_s
        self.target_touch.set_target(e, self.hold_points[j] + self._effector_radius[i] * frame.normal, frame.normal)
        return True

    def _observe_reaching(self) -> None:
        """A reaching effector has arrived when its site is within its target hold's capture radius."""
        d = self.data
        t = float(d.time)
        for i in self._reaching:
            j = self.target[i]
            if t - self._planned_s[i] > REREACH_S and j >= 0:
                self._tried[i].add(int(j))
            if t - self._planned_s[i] > REREACH_S and self._plan(i, t, nearest=True, avoid=int(j)):
                self.rereaches[i] += 1
                j = self.target[i]
            sensor = self._sensors[i]
            if j < 0:
                sensor.touching = False
                continue
            gap = (
                d.site_xpos[self.climber.effectors[i].site] - self.target_touch.targets[self.climber.effectors[i].name]
            )
            sensor.touching = (
                float(np.sqrt(gap @ gap)) <= self.hold_radius_m[j] and t - self._broke_s[i] >= REGRIP_AFTER_BREAK_S
            )

    def _on_enter(self, i: int, e: EffectorIndex, state: EndEffectorState) -> None:
        if state == S.FIXED and not self.holding[i]:
            j = int(self.target[i])
            if j >= 0:  # how far from the hold the grip forms, as a fraction of its capture radius
                gap = self.data.site_xpos[e.site] - self.target_touch.targets[e.name]
                ratio = float(np.sqrt(gap @ gap)) / float(self.hold_radius_m[j])
                self.max_capture_ratio = max(self.max_capture_ratio, ratio)
            self.held[i] = j
            self._tried[i].clear()
            self.target[i] = -1
            self.target_touch.set_target(e, None)
            if j >= 0:
                self.holds_used.add(j)
        elif state == S.SWINGING:
            self.held[i] = -1
        elif state == S.REACHED:  # the swing is over and the body has moved: the best hold from here
            self._plan(i, float(self.data.time))
        if state == S.MOVING and (e.name.endswith("foot") or self._arms_fitted):
            self._move_to_fitted_pose(i, e)
            return
        super()._on_enter(i, e, state)
        if state.is_reaching:
            self._aim(i, float(self.data.time))

    def _move_to_fitted_pose(self, i: int, e: EffectorIndex) -> None:
        """Moving: ramp limb ``i`` to its pose for the shared root placement (``control.holding_posture``).

        The placement is solved once for the limbs that enter Moving together (within
        :data:`POSTURE_SHARED_S`), so that their poses fit one body; the strategy's holding pose is
        put back after the ramp has taken the fitted one.
        """
        d = self.data
        t = float(d.time)
        if t - self._shift_s >= POSTURE_SHARED_S:
            frame = self.setup.frame
            self._shift = self.posture.shift(d, self.holding, frame.normal, frame.up, self._com_distance_m)
            self._shift_s = t
        hinges, balls = self.posture.pose(d, i, self._shift)
        if self._next_pose[i].get("hold") is not None:  # a live edit of the holding pose: take it first
            self._take_pose(i, e, "hold")
        strategy_pose = self._pose_targets[i]["hold"]
        acts, _, ball_index, _ = strategy_pose
        angle = dict(hinges)
        quat = dict(balls)
        self._pose_targets[i]["hold"] = (
            acts,
            np.array([angle.get(int(a), 0.0) for a in acts]),
            ball_index,
            [quat[k] for k in ball_index],
        )
        try:
            super()._on_enter(i, e, S.MOVING)
        finally:
            self._pose_targets[i]["hold"] = strategy_pose
        self._route_sensors[i].moved_at_s = t + MOVING_RAMP_S + SETTLE_S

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
        hinges, balls, _ = self.reach_pose.solve(self.data, i, target + out * n)
        pd = self.pd
        pd.follow(e.chain, False)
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

    # ------------------------------------------------------------ grip strength
    def tick(self) -> None:
        """Judge every grip's load (breaking the over-loaded ones), then the ordinary tick.

        On a tilted wall (angle :math:`a`) the grip support keeps the centre of mass at its start distance
        :math:`d_0` from the face: at height :math:`z` that is :math:`x^* = -z \\tan a - d_0 / \\cos a`.
        """
        d = self.data
        t = float(d.time)
        for i in self._reaching:
            if t - self._aimed_s[i] >= AIM_EVERY_S - 1e-9:
                self._aim(i, t)
        a = math.radians(self.setup.frame.angle_deg)
        if a:
            z = float(d.subtree_com[self.climber.root_body][2])
            self.hot.set_wall_distance(z * math.tan(a) + self._com_distance_m / math.cos(a))
        super().tick()

    def _limits(self, i: int) -> tuple[float, float] | None:
        j = int(self.held[i])
        return None if j < 0 else (float(self.hold_pull_n[j]), float(self.hold_friction[j]))

    def _still_on_hold(self, i: int) -> bool:
        j = int(self.held[i])
        e = self.climber.effectors[i]
        gap = self.data.site_xpos[e.site] - (self.hold_points[j] + self._effector_radius[i] * self.setup.frame.normal)
        return float(np.sqrt(gap @ gap)) <= self.hold_radius_m[j]

    def _after_break(self, i: int, e: EffectorIndex, t_s: float) -> None:
        """Re-reach for the nearest usable hold other than the one that broke (if any is in reach)."""
        broken = int(self.held[i])
        self.held[i] = -1
        self._broke_s[i] = t_s
        if not self._plan(i, t_s, nearest=True, avoid=broken):
            self.target[i] = -1
            self.target_touch.set_target(e, None)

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
