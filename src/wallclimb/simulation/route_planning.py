"""Route mode's holds and contact before motion: the planner gate, the reach's capture and its re-reach rounds.

:class:`PlannedController` is :class:`~wallclimb.simulation.grip_limits.GripLimitedController` on the
holds of a route (:class:`RouteSetup`); :class:`~wallclimb.simulation.route_controller.RouteController`
adds the reach pose, the fitted holding pose and the one-sided feet on top of it.

1. **Three points of contact.** A requested swing waits until at least :data:`MIN_FIRM_HOLDERS` other
   limbs hold firmly (in Holding for :data:`FIRM_AFTER_S`, load within its limit now); the wait is
   counted (``support_wait_s``).
2. **Target hold at swing start.** A limb's swing starts only when the planner
   (:mod:`wallclimb.routes.planner`) finds a hold within reach (a hand: the route's top hold first, once
   it is a candidate; a hand that finds only its own looks again to
   :data:`~wallclimb.routes.planner.STUCK_REACH_FRACTION` of its reach). If no other hold is in reach it takes
   its own hold again (so that the strategy goes on; counted in ``stuck_swings``); if none at all, the
   swing stays pending, the limb keeps holding, and the time it waits is counted (``stuck_s``).
   ``stuck`` in the summary: some limb's latest swing found no other hold, or it waits now. When the
   swing pose is reached the body has moved, and the planner chooses again from there.
3. **A grip forms only within the hold's capture radius**: Reached / Gave-Up end when the effector's
   site is within ``radius_m`` of its target point (:mod:`wallclimb.control.touch_target`, the hold's
   point moved out by the effector's radius); touching bare wall never grips.
4. **Re-reaching.** A broken grip sends the limb to Gave-Up, which re-reaches for the nearest usable
   hold other than the one that broke, gripping no sooner than :data:`REGRIP_AFTER_BREAK_S`. A reach
   that has not arrived after :data:`REREACH_S` re-plans likewise, for the nearest usable hold this
   reach has not tried yet (a foot that could not get onto one hold no longer alternates between the
   same two for the rest of the run while the other limbs wait for it).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import partial

import mujoco
import numpy as np

from wallclimb.climbing.fsm import EndEffectorStateMachine, LimbSensor
from wallclimb.climbing.states import EndEffectorState
from wallclimb.climbing.strategy import LimbTiming, Strategy
from wallclimb.control.support import SupportGains
from wallclimb.control.touch_target import TouchTargetControl
from wallclimb.model.climber import ClimberModel, EffectorIndex
from wallclimb.routes.geometry import WallFrame, hold_points
from wallclimb.routes.planner import STUCK_REACH_FRACTION, LimbGeometry, choose_hold
from wallclimb.routes.route import Route
from wallclimb.simulation.grip_limits import GripLimitedController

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


class PlannedController(GripLimitedController):
    """:class:`GripLimitedController` on a route's holds, with contact before motion (the module docstring)."""

    def __init__(
        self,
        climber: ClimberModel,
        data: mujoco.MjData,
        strategy: Strategy,
        setup: RouteSetup,
        support_gains: SupportGains | None,
    ) -> None:
        super().__init__(climber, data, strategy, setup.frame, support_gains)
        self.setup = setup
        route = setup.route
        self.target_touch = TouchTargetControl(climber)
        self._broke_s = np.full(len(climber.effectors), -np.inf)
        """When each effector's grip last broke."""
        self.touch = self.target_touch
        self.hot._touch = self.target_touch  # the hot path asks this one for each reaching effector's force
        self.fsms = [
            _GatedMachine(f.name, f.timing, data.time, partial(self._may_swing, i)) for i, f in enumerate(self.fsms)
        ]
        m = climber.model
        self.hold_points = hold_points(route, setup.frame)
        self.hold_yz = np.array([[h.y_m, h.z_m] for h in route.holds])
        self._top = route.top_index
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
        self.max_capture_ratio = 0.0
        """Largest distance from its hold at which a grip formed, over the hold's capture radius."""

    def _straight_reach(self, m: mujoco.MjModel) -> np.ndarray:
        d = mujoco.MjData(m)  # qpos0: every joint at zero, the limbs straight
        mujoco.mj_kinematics(m, d)
        return np.array(
            [
                float(np.linalg.norm(d.site_xpos[e.site] - d.xanchor[j]))
                for e, j in zip(self.climber.effectors, self._root_joint, strict=True)
            ]
        )

    # ----------------------------------------------------------------- the gate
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
        goal = self._top if e.name.endswith("hand") else -1  # a hand takes the top hold once it is in reach
        if nearest:  # a re-reach: not the holds this reach already failed to arrive at
            for h in self._tried[i]:
                free[h] = False
        j = None
        if avoid >= 0 and free[avoid]:
            free[avoid] = False
            j = choose_hold(limb, self.hold_yz, self._usable[i], free, nearest=nearest, goal=goal)
            free[avoid] = True
        if j is None:
            j = choose_hold(limb, self.hold_yz, self._usable[i], free, nearest=nearest, goal=goal)
        if j is None and nearest and self._tried[i]:  # every one tried: start the round again
            self._tried[i].clear()
            j = choose_hold(limb, self.hold_yz, self._usable[i], tried_free, nearest=nearest)
        if not nearest and self.fsms[i].state.is_holding:
            own = int(self.held[i])
            if e.name.endswith("hand") and (j is None or j == own):  # stuck: look farther before re-taking it
                far = choose_hold(
                    limb, self.hold_yz, self._usable[i], free, goal=goal, reach_fraction=STUCK_REACH_FRACTION
                )
                if far is not None:
                    j = far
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

    # ---------------------------------------------------------------- capture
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
        """The held and target holds follow the limb's state: a grip takes its target, a swing lets go,
        Reached chooses its hold again from where the swing has brought the body."""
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
        super()._on_enter(i, e, state)

    # ------------------------------------------------------------ re-reaching
    def _after_break(self, i: int, e: EffectorIndex, t_s: float) -> None:
        """Re-reach for the nearest usable hold other than the one that broke (if any is in reach)."""
        broken = int(self.held[i])
        self.held[i] = -1
        self._broke_s[i] = t_s
        if not self._plan(i, t_s, nearest=True, avoid=broken):
            self.target[i] = -1
            self.target_touch.set_target(e, None)
