"""Hold policies: what an effector may grip and how a reach finds it, a part of the climbing controller.

:class:`~wallclimb.control.controller.ClimbController` asks its hold policy, through the hooks of
:class:`HoldPolicy`, what a reaching effector aims at and when it has arrived, whether a limb may let
go, what each grip holds (for grip strength) and how a limb's Moving goes. Two policies:

:class:`WallHolds` is the paper's free wall: any point of the face is a hold. A reaching effector is
driven to the nearest point of the face (Eq. 3, :mod:`wallclimb.control.touch_wall`) and grips on real
contact with the wall; with grip strength a hand holds as on a jug and a foot as on a foothold.

:class:`RouteHolds` is a route of holds (:class:`~wallclimb.routes.geometry.RouteSetup`), with contact
before motion:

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
5. **Reaching drives the effector to the hold**: Eq. 3 generalised (:mod:`wallclimb.control.touch_target`)
   and PD targets on a pose of the limb solved onto the hold every :data:`AIM_EVERY_S`
   (:mod:`wallclimb.control.reach_pose`). **A hand's swing is aimed at its hold too**: instead of the
   strategy's fixed swing pose, the pose that puts the hand :data:`SWING_AIM_OUT_M` in front of its
   target hold (straight out from the face first, :data:`SWING_CLEAR_M`), solved again every
   :data:`AIM_EVERY_S`; the swing ends (Reached) once the hand is within :data:`SWING_NEAR_M` of that point.
6. **A leg's Moving goes to a holding pose fitted to the grips** (:mod:`wallclimb.control.route_posture`),
   along a linear ramp, ending on time.
7. **One-sided feet in the least-norm split** (:mod:`wallclimb.control.route_support`): each tick, before
   the kernel's tick, the split leaves out a holding foot it would ask to pull off its ledge, and the
   others carry the body.
"""

from __future__ import annotations

import math
from dataclasses import replace
from functools import partial
from typing import TYPE_CHECKING, Any

import mujoco
import numpy as np

from wallclimb.climbing.states import EndEffectorState
from wallclimb.control.grip_closing import GRIP_CLOSE_S, GripClosing
from wallclimb.control.grip_windows import FOOT_BOUND_BW, GripForceWindows
from wallclimb.control.move_ramp import LINEAR
from wallclimb.control.pd import PoseTarget
from wallclimb.control.reach_pose import ReachPose
from wallclimb.control.route_posture import MOVING_RAMP_S, FittedHolding
from wallclimb.control.route_support import OneSidedFeet
from wallclimb.control.support import SupportGains
from wallclimb.control.touch_target import APPROACH_M, STANDOFF_M, TouchTargetControl
from wallclimb.control.touch_wall import TouchWallControl, TouchWallGains
from wallclimb.model.climber import ClimberModel, EffectorIndex
from wallclimb.routes.geometry import RouteSetup, WallFrame, hold_points
from wallclimb.routes.planner import STUCK_REACH_FRACTION, LimbGeometry, choose_hold
from wallclimb.routes.route import DEFAULT_KINDS

if TYPE_CHECKING:
    from wallclimb.control.controller import ClimbController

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
SWING_AIM_OUT_M = 0.1
"""A swinging hand's pose aims it this far in front of its target point (clear of the face)."""
SWING_NEAR_M = 0.1
"""A swinging hand's swing ends once it is this close to its aim point (checked at each re-aim)."""
SWING_CLEAR_M = 0.05
"""Until a swinging hand is this far out from the face (from its target point's plane), its pose aims it
:data:`SWING_AIM_OUT_M` straight out from where it is, not yet at the hold. Aimed at the hold from the
face, the arm's pose pressed the hand into the face (up to 0.56 body weights for 0.3 s, crosswise
1.55 m on beginner), pushing the body off the wall onto the other hand's crimp. Measured on the route
matrix (docs/routes.md): 57 -> 58 of 60 runs pass (the one that ended with a hand 0.104 s over its
limit tops out within it), grip breaks 156 / 372 -> 175 / 437 (hands / feet)."""
SWING_AIMED = ("hand",)
"""Effectors (name endings) whose swing is aimed at the target hold. Measured on the route matrix
(docs/routes.md): aimed hand swings, falls 7 -> 1 of 60 runs (passes 52 -> 51); aimed foot swings left
a foot re-reaching for its hold all run (20 re-reaches in 40 s of crosswise on beginner)."""

ROUTE_LEG_WEIGHT = 30.0
"""A foot's weight in a route's least-norm split, against a hand's 1 (the free wall's split: 3): the feet
carry the body and the hands little more than its balance, as a climber stands on the footholds and keeps
the arms for the holds they can only pull on. A fit, measured on the development seeds
(``benchmarks/route_generalisation.py --duration 40 --seeds 2000-2005 --hard-seeds 2000-2002
--angles=25,30``, 108 climbs): 97 / 69 / 60 / 51 / 39 / 34 / 26 / 32 falls at weights 0.3 / 1 / 3 / 4 / 6 /
10 / 30 / 100. At 3 a foot is left out of the split (it would pull) in 18-23 % of its holding ticks at +25
and +30 degrees, against under 1 % at 0 and +15 (random:2000, crosswise, 1.75 m), and the body then hangs
on its hands; the route matrix passes 60 of 60 at 30, 57 at 100."""
ROUTE_SUPPORT = SupportGains(distribution="least-norm", leg_weight=ROUTE_LEG_WEIGHT)
"""A route's grip support: the weighted least-norm split (feet :data:`ROUTE_LEG_WEIGHT` times the hands), not the free
wall's effort solve. Measured on the route matrix (benchmarks/route_matrix.py, 120 s, docs/routes.md):
least-norm 24 of 60 runs pass; the effort solve 15 with its foot ledge rows, 8 without, 14 as
least-norm within the limits, 13 with a 0.6 hold margin. The grips' physical limits (a hand's pull,
a foot that only pushes) are judged on MuJoCo's constraint forces either way (control/grip_strength.py)."""


def wall_contacts(data: mujoco.MjData, wall_geom: int) -> set[int]:
    """Geoms in real contact with the wall now."""
    if data.ncon == 0:
        return set()
    g = data.contact.geom
    pairs = g[(g[:, 0] == wall_geom) | (g[:, 1] == wall_geom)]
    return set((pairs.sum(axis=1) - wall_geom).tolist())


class HoldPolicy:
    """The hooks a hold policy gives the controller; each does nothing here (the free wall's defaults).

    The controller calls :meth:`touch_law` once before it binds the kernel, :meth:`bind` once when its
    parts exist, and the others at the points of its tick named in their docstrings.
    """

    frame: WallFrame = WallFrame(0.0)
    """The wall's face axes (normal, up), for grip strength and the support's targets."""
    foot_ledge_rows = False
    """Whether the effort solve asks a holding foot only to push, within its ledge's friction (with grip
    strength). A foot on a real foothold does; on the free wall it is off: measured on 30 s crosswise
    with ``--grip-limits``, the request alone did not make the real grip push, and the feet came off
    ten times as often (docs/effort.md); on a route it halved the grip breaks."""
    support_gains: SupportGains | None = None
    """The grip support this policy climbs with when none is asked for (``None``: the effort solve)."""

    @classmethod
    def split_gains(cls, distribution: str) -> SupportGains:
        """This policy's grip support with the ``distribution`` split asked for (a route keeps its leg weight)."""
        return replace(cls.support_gains or SupportGains(), distribution=distribution)

    arrives_on_wall_contact = False
    """Whether :meth:`observe_reaching` says a reaching effector has arrived exactly when its geom touches the
    wall's (the stepping loop then watches that contact in C)."""

    def touch_law(self, climber: ClimberModel, gains: TouchWallGains | None) -> TouchWallControl:
        """The reaching force law: Eq. 3 towards the nearest point of the face (computed in the kernel)."""
        return TouchWallControl(climber, gains)

    def bind(self, controller: ClimbController) -> None:
        """Take the controller's parts (state machines, sensors, support) once they exist."""

    def on_start(self) -> None:
        """At :meth:`~wallclimb.control.controller.ClimbController.start`, before the start grips are taken."""

    def before_tick(self, t_s: float) -> None:
        """First in each tick, before grip strength judges the loads."""

    def observe_reaching(self, reaching: list[int]) -> None:
        """Set the ``touching`` of each reaching effector's sensor: whether it has arrived at a hold."""

    def before_enter(self, i: int, e: EffectorIndex, state: EndEffectorState) -> None:
        """Limb ``i`` enters ``state``: before the controller sets its grips and targets."""

    def after_enter(self, i: int, e: EffectorIndex, state: EndEffectorState) -> None:
        """Limb ``i`` has entered ``state``: after the controller has set its grips and targets."""

    def moving_target(self, i: int, e: EffectorIndex, strategy_pose: PoseTarget) -> PoseTarget:
        """The PD targets limb ``i``'s Moving goes to (the strategy's holding pose here)."""
        return strategy_pose

    def moving_ramp(self, i: int) -> tuple[float, int] | None:
        """Length and profile of limb ``i``'s ramp to its Moving target (``None``: the strategy's ``move_ramp``)."""
        return None

    def after_break(self, i: int, e: EffectorIndex, t_s: float) -> None:
        """Limb ``i``'s grip broke: choose what it reaches for (the free wall: the nearest wall point)."""

    def grips_changed(self, holding: tuple[bool, ...]) -> None:
        """A grip was taken or released; ``holding`` is the new pattern (after the kernel has taken it)."""

    def before_support(self) -> bool:
        """Just before the kernel's tick; return whether it brought the COM velocity up to date."""
        return False

    def next_wake_s(self) -> float | None:
        """When the per-tick hooks (:meth:`before_tick`, :meth:`observe_reaching`, :meth:`before_support`) next
        act beyond what the stepping loop watches in C (s; ``None``: at any tick, so every tick is Python's)."""
        return math.inf

    def gate_wake_s(self, i: int) -> float | None:
        """When limb ``i``'s swing, held back by its ``swing_gate``, may next start (s; ``None``: at any tick)."""
        return None

    def limits(self, i: int) -> tuple[float, float] | None:
        """``(hand pull limit N, friction)`` of what effector ``i`` holds (``None``: not judged)."""
        return None

    def still_on_hold(self, i: int) -> bool:
        """Whether a sliding foot ``i`` is still on its hold."""
        return True


class WallHolds(HoldPolicy):
    """The paper's free wall: any point of the face is a hold (see the module docstring)."""

    arrives_on_wall_contact = True

    def bind(self, controller: ClimbController) -> None:
        self._c = controller
        climber = controller.climber
        weight_n = controller.weight_n
        jug, foot = DEFAULT_KINDS["jug"], DEFAULT_KINDS["foot"]
        self._limits = [
            (jug.hand_pull_bw * weight_n, jug.friction)
            if e.name.endswith("hand")
            else (foot.hand_pull_bw * weight_n, foot.friction)
            for e in climber.effectors
        ]

    def observe_reaching(self, reaching: list[int]) -> None:
        """A reaching effector has arrived on real contact with the wall."""
        c = self._c
        touching = wall_contacts(c.data, c.climber.wall_geom)
        for i in reaching:
            c.sensors[i].touching = c.climber.effectors[i].geom in touching

    def limits(self, i: int) -> tuple[float, float] | None:
        """A hand holds as on a jug, a foot as on a foothold (the default kinds)."""
        return self._limits[i]


class RouteHolds(HoldPolicy):
    """A route's holds with contact before motion (see the module docstring)."""

    foot_ledge_rows = True
    support_gains = ROUTE_SUPPORT

    def __init__(self, setup: RouteSetup, control_dt_s: float = 2e-3) -> None:
        self.setup = setup
        self.frame = setup.frame
        self.control_dt_s = control_dt_s
        """The control period (the grip-force windows count ticks)."""

    def touch_law(self, climber: ClimberModel, gains: TouchWallGains | None) -> TouchWallControl:
        """Eq. 3 towards each effector's target hold (:class:`TouchTargetControl`)."""
        self.target_touch = TouchTargetControl(climber, gains)
        return self.target_touch

    def bind(self, controller: ClimbController) -> None:
        c = self._c = controller
        climber, data, setup = c.climber, c.data, self.setup
        route = setup.route
        m = climber.model
        neff = len(climber.effectors)
        self._broke_s = np.full(neff, -np.inf)
        """When each effector's grip last broke."""
        for i, f in enumerate(c.fsms):
            f.swing_gate = partial(self._may_swing, i)
        self.hold_points = hold_points(route, setup.frame)
        self.hold_yz = np.array([[h.y_m, h.z_m] for h in route.holds])
        self._top = route.top_index
        kinds = [route.kinds[h.kind] for h in route.holds]
        self.hold_radius_m = np.array([k.radius_m for k in kinds])
        self.hold_friction = np.array([k.friction for k in kinds])
        self.hold_pull_n = np.array([k.hand_pull_bw for k in kinds]) * c.weight_n
        self._usable = [np.array([h.usable_by(e.name) for h in route.holds]) for e in climber.effectors]
        self._effector_radius = np.array([float(m.geom_size[e.geom, 0]) for e in climber.effectors])
        self._root_joint = [int(climber.dof_joint[e.chain[0]]) for e in climber.effectors]
        self.reach_m = self._straight_reach(m)
        """Distance from each limb's root joint to its effector site with the limb straight (m)."""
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
        self.reach_pose = ReachPose(climber)
        self._aimed_s = np.full(neff, -np.inf)
        self._swing_aimed = [e.name.endswith(SWING_AIMED) for e in climber.effectors]
        self.fitted = FittedHolding(climber, data, self.reach_pose, c.pose_error_now, setup.frame)
        c.sensors[:] = self.fitted.sensors
        self._is_hand = [e.name.endswith("hand") for e in climber.effectors]
        self.one_sided = OneSidedFeet(
            c.support, c.hot, [e.name.endswith("foot") for e in climber.effectors], c.weight_n
        )
        self._split_key: tuple[bool, ...] | None = None
        self._one_sided_on = c.support.gains.distribution == "least-norm"
        self.closing = GripClosing(climber, c.hot, setup.frame.normal)
        """The grips closing onto their holds (:mod:`wallclimb.control.grip_closing`)."""
        self._hold_geom = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"hold_{j}") for j in range(len(route.holds))]
        self._forming = [-1] * neff
        """The hold whose grip each effector is forming in this state change (-1: none)."""
        self._com_distance_m = 0.0
        self.grip_windows = GripForceWindows([e.name for e in climber.effectors], c.weight_n, self.control_dt_s)
        """Each grip's force over 20 ms windows against its bound (hand: its hold's pull; foot: 2 bw)."""
        self._foot_bound_n = FOOT_BOUND_BW * c.weight_n
        if c.strength is not None:  # grip strength's judge rates the windows, tick by tick
            self.grip_windows.bind(c.strength.load.grip_n, c.holding)
            c.strength.windows = self.grip_windows
        a = math.radians(setup.frame.angle_deg)
        self._tilt: tuple[float, float] | None = None
        """On a tilted wall, ``(tan a, d0 / cos a)`` of the support's target (:meth:`before_tick`)."""
        self._tilt_angle_rad = a

    def _straight_reach(self, m: mujoco.MjModel) -> np.ndarray:
        d = mujoco.MjData(m)  # qpos0: every joint at zero, the limbs straight
        mujoco.mj_kinematics(m, d)
        return np.array(
            [
                float(np.linalg.norm(d.site_xpos[e.site] - d.xanchor[j]))
                for e, j in zip(self._c.climber.effectors, self._root_joint, strict=True)
            ]
        )

    # ------------------------------------------------------------------ the tick
    def on_start(self) -> None:
        """Remember the centre of mass's distance from the (tilted) face."""
        c = self._c
        mujoco.mj_forward(c.climber.model, c.data)
        self._com_distance_m = float(c.data.subtree_com[c.climber.root_body] @ self.setup.frame.normal)
        a = self._tilt_angle_rad
        self._tilt = (math.tan(a), self._com_distance_m / math.cos(a)) if a else None

    def before_tick(self, t_s: float) -> None:
        """Aim the reaching limbs and swinging hands, move the support's target with the tilted face.

        On a tilted wall (angle :math:`a`) the grip support keeps the centre of mass at its start distance
        :math:`d_0` from the face: at height :math:`z` that is :math:`x^* = -z \\tan a - d_0 / \\cos a`.
        """
        c = self._c
        self.sync_window_bounds()
        for i in self.closing.closed(t_s):  # closed onto its hold: the limb holds the pose it has there
            if c.fsms[i].state is S.FIXED:
                c.pd.capture(c.climber.effectors[i].chain)
        for i in c.reaching:
            if t_s - self._aimed_s[i] >= AIM_EVERY_S - 1e-9:
                self._aim(i, t_s)
        for i, f in enumerate(c.fsms):
            if f.state is S.SWINGING and self._swing_aimed[i] and t_s - self._aimed_s[i] >= AIM_EVERY_S - 1e-9:
                self._aim_swing(i, t_s)
        if self._tilt is not None:
            z = float(c.data.subtree_com[c.climber.root_body][2])
            c.hot.set_wall_distance(z * self._tilt[0] + self._tilt[1])

    def sync_window_bounds(self) -> None:
        """Each grip's bound in the 20 ms windows, from the holds held now (a hand's hold's pull; a foot's bound)."""
        bound = self.grip_windows.bound_n
        for i, j in enumerate(self.held.tolist()):
            bound[i] = (self.hold_pull_n[j] if self._is_hand[i] else self._foot_bound_n) if j >= 0 else np.inf

    @property
    def tilt(self) -> tuple[float, float] | None:
        """``(tan a, d0 / cos a)``: the support's target distance from the face at COM height z is
        ``z tan a + d0 / cos a`` on a tilted wall; ``None`` on a vertical one."""
        return self._tilt

    def hold_frictions(self) -> list[float]:
        """The friction of the hold each effector holds (0: none)."""
        return [float(self.hold_friction[j]) if j >= 0 else 0.0 for j in self.held]

    def captures(self) -> list[tuple[int, float]]:
        """``(effector, capture radius m)`` of each reaching effector with a target hold (the loop's watch)."""
        c = self._c
        return [(i, float(self.hold_radius_m[self.target[i]])) for i in c.reaching if self.target[i] >= 0]

    def next_wake_s(self) -> float | None:
        """The next aim of a reaching limb or an aimed swing, a reach's re-plan, a fitted Moving's end.

        ``None`` while an aimed swing has arrived (its state machine ends it at the next tick it looks).
        """
        c = self._c
        wake = math.inf
        for i in c.reaching:
            wake = min(wake, self._aimed_s[i] + AIM_EVERY_S - 1e-9)
            if self.target[i] >= 0:
                wake = min(wake, self._planned_s[i] + REREACH_S)
        for i, f in enumerate(c.fsms):
            if f.state is S.SWINGING and self._swing_aimed[i]:
                if self.fitted.sensors[i].swing_arrived:
                    return None
                wake = min(wake, self._aimed_s[i] + AIM_EVERY_S - 1e-9)
            elif f.state is S.MOVING:
                wake = min(wake, self.fitted.sensors[i].moved_at_s)
        return min(wake, self.closing.next_end_s())

    def before_support(self) -> bool:
        """The holding pattern less the feet that would pull (:mod:`wallclimb.control.route_support`).

        Returns whether the COM velocity was brought up to date on the way (the kernel's tick then does
        not compute it again).
        """
        if not self._one_sided_on:
            return False
        c = self._c
        frame = self.setup.frame
        key = self.one_sided.active(c.data, c.holding_key, frame.normal, frame.up, self.hold_frictions())
        if key != self._split_key:
            c.hot.set_grips(key)
            self._split_key = key
        return self.one_sided.com_velocity_fresh

    def grips_changed(self, holding: tuple[bool, ...]) -> None:
        self._split_key = holding
        self.one_sided.grips_changed()

    @property
    def one_sided_on(self) -> bool:
        """Whether the split leaves out pulling feet (the least-norm support)."""
        return self._one_sided_on

    @property
    def split_key(self) -> tuple[bool, ...] | None:
        """The holding pattern the split uses now."""
        return self._split_key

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

    def gate_wake_s(self, i: int) -> float | None:
        """When limb ``i``'s held-back swing may next pass its gate (s), for the stepping loop; ``None``: at any
        tick (the others carry the body now, so the planner looks every tick).

        While the others do not hold firmly the gate can open only at an event (a grip formed, a clock of grip
        strength starting or stopping, which wake Python) or when a limb's new grip becomes firm, after
        :data:`FIRM_AFTER_S` in Holding.
        """
        if self._supported_without(i):
            return None
        c = self._c
        t = float(c.data.time)
        over_s = c.strength.over_s if c.strength is not None else None
        wake = math.inf
        for k, f in enumerate(c.fsms):
            if k != i and c.holding[k] and f.state.is_holding and (over_s is None or over_s[k] == 0.0):
                firm_s = f.holding_since_s + FIRM_AFTER_S - 1e-9
                if firm_s > t:
                    wake = min(wake, firm_s)
        return wake

    def _supported_without(self, i: int) -> bool:
        """Whether at least :data:`MIN_FIRM_HOLDERS` limbs other than ``i`` hold firmly.

        *Firmly*: in Holding (not reaching) for at least :data:`FIRM_AFTER_S` (the body's load has
        moved onto a new grip), with a grip that is not over-loaded now. Two limbs are
        not enough under these grip limits: a diagonal hand and foot lets the body swing about the
        line through their grips (a barn door), and two feet or two hands alone carry the whole
        body on holds that carry at most one body weight per hand and push only for a foot
        (measured: docs/routes.md).
        """
        c = self._c
        t = float(c.data.time)
        over_s = c.strength.over_s if c.strength is not None else None
        firm = 0
        for k, f in enumerate(c.fsms):
            if (
                k != i
                and c.holding[k]
                and f.state.is_holding
                and (over_s is None or over_s[k] == 0.0)
                and t - f.holding_since_s >= FIRM_AFTER_S - 1e-9
            ):
                firm += 1
        return firm >= MIN_FIRM_HOLDERS

    def _plan(self, i: int, t_s: float, nearest: bool = False, avoid: int = -1) -> bool:
        """Choose effector ``i``'s target hold now; ``False`` (and count the wait) if none is in reach.

        ``nearest``: a re-reach (the usable hold nearest the effector); ``avoid``: a hold not to take
        (the one whose grip just broke), unless no other is in reach.
        """
        c = self._c
        d = c.data
        e = c.climber.effectors[i]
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
            e.name, (ry, rz), rout, (ey, ez), float(self.reach_m[i]), float(d.xpos[c.climber.root_body][1])
        )
        tried_free = free.copy()
        goal = self._top if self._is_hand[i] else -1  # a hand takes the top hold once it is in reach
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
        if not nearest and c.fsms[i].state.is_holding:
            own = int(self.held[i])
            if self._is_hand[i] and (j is None or j == own):  # stuck: look farther before re-taking it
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
            if self._waiting_since[i] is None and not nearest and c.fsms[i].state.is_holding:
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
    def observe_reaching(self, reaching: list[int]) -> None:
        """A reaching effector has arrived when its site is within its target hold's capture radius."""
        c = self._c
        d = c.data
        t = float(d.time)
        for i in reaching:
            j = self.target[i]
            if t - self._planned_s[i] > REREACH_S and j >= 0:
                self._tried[i].add(int(j))
            if t - self._planned_s[i] > REREACH_S and self._plan(i, t, nearest=True, avoid=int(j)):
                self.rereaches[i] += 1
                j = self.target[i]
            sensor = c.sensors[i]
            if j < 0:
                sensor.touching = False
                continue
            e = c.climber.effectors[i]
            gap = d.site_xpos[e.site] - self.target_touch.targets[e.name]
            sensor.touching = (
                float(np.sqrt(gap @ gap)) <= self.hold_radius_m[j] and t - self._broke_s[i] >= REGRIP_AFTER_BREAK_S
            )

    def before_enter(self, i: int, e: EffectorIndex, state: EndEffectorState) -> None:
        """The held and target holds follow the limb's state: a grip takes its target, a swing lets go,
        Reached chooses its hold again from where the swing has brought the body."""
        c = self._c
        if state == S.FIXED and not c.holding[i]:
            j = int(self.target[i])
            if j >= 0:  # how far from the hold the grip forms, as a fraction of its capture radius
                gap = c.data.site_xpos[e.site] - self.target_touch.targets[e.name]
                ratio = float(np.sqrt(gap @ gap)) / float(self.hold_radius_m[j])
                self.max_capture_ratio = max(self.max_capture_ratio, ratio)
            self.held[i] = j
            self._forming[i] = j
            self._tried[i].clear()
            self.target[i] = -1
            self.target_touch.set_target(e, None)
            if j >= 0:
                self.holds_used.add(j)
        elif state == S.SWINGING:
            self.held[i] = -1
            self.closing.cancel(i)
        elif state == S.REACHED:  # the swing is over and the body has moved: the best hold from here
            self._plan(i, float(c.data.time))

    def after_enter(self, i: int, e: EffectorIndex, state: EndEffectorState) -> None:
        """A new grip closes onto its hold; a reach aims at its hold; an aimed swing (a hand) aims in front of it;
        the arms pulling towards the bent-arm pose take their spring bounds (without effort shaping, whose compliant
        Holding bounds the arms itself)."""
        c = self._c
        if not c.shaping.springs:
            self.fitted.bound_bent_arms(c.pd, c.holding, [f.state is S.MOVING for f in c.fsms])
        j = self._forming[i]
        if j >= 0:
            self._forming[i] = -1
            self._close(i, e, j)
        if state.is_reaching:
            self._aim(i, float(self._c.data.time))
        elif state == S.SWINGING and self._swing_aimed[i]:
            self.fitted.sensors[i].swing_arrived = False
            self._aim_swing(i, float(self._c.data.time))

    def _close(self, i: int, e: EffectorIndex, j: int) -> None:
        """Hand ``i``'s grip closes onto hold ``j`` (:mod:`wallclimb.control.grip_closing`), its arm placing it there.

        A foot's grip does not close: a foothold is a ledge that only pushes, and an anchor drawing the foot in
        pulls it off; it holds where it forms.
        """
        if not self._is_hand[i]:
            return
        c = self._c
        shift = self.closing.close(i, e, c.data, self._hold_geom[j], float(c.data.time))
        if shift is not None and c.fsms[i].state is S.FIXED:
            hinges, balls, _ = self.reach_pose.solve(c.data, i, c.data.site_xpos[e.site] + shift)
            c.ramp_limb_to(i, hinges, balls, GRIP_CLOSE_S)

    def moving_target(self, i: int, e: EffectorIndex, strategy_pose: PoseTarget) -> PoseTarget:
        """A leg's Moving (an arm's too on a slab): the pose fitted to the grips (``control/route_posture.py``)."""
        if not self.fitted.applies(e):
            return strategy_pose
        c = self._c
        return self.fitted.targets(c.data, i, c.holding, self._com_distance_m, strategy_pose)

    def moving_ramp(self, i: int) -> tuple[float, int]:
        """A linear ramp of :data:`~wallclimb.control.route_posture.MOVING_RAMP_S` to the holding pose, whatever
        the strategy's ``move_ramp`` (the free wall's step accelerates the body at three to four body
        weights at once, more than the holds can take)."""
        return MOVING_RAMP_S, LINEAR

    def _aim(self, i: int, t_s: float) -> None:
        """Set reaching limb ``i``'s PD targets to the chain pose that puts its effector at its hold.

        The aim point is the target point (:mod:`wallclimb.control.touch_target`) moved out along the
        face normal: by :data:`~wallclimb.control.touch_target.STANDOFF_M` while the effector is
        farther than :data:`~wallclimb.control.touch_target.APPROACH_M` from it along the face (it
        travels clear of the face), by :data:`AIM_STANDOFF_M` once over it (the target force brings
        it onto the hold). Solved by :class:`~wallclimb.control.reach_pose.ReachPose`.
        """
        target = self._aim_target(i, t_s)
        if target is None:
            return
        c, e = self._c, self._c.climber.effectors[i]
        n = self.setup.frame.normal
        gap = target - c.data.site_xpos[e.site]
        along = gap - float(gap @ n) * n
        out = STANDOFF_M if float(along @ along) > APPROACH_M**2 else AIM_STANDOFF_M
        c.pd.follow(e.chain, False)
        self._pose_onto(i, target + out * n)

    def _aim_swing(self, i: int, t_s: float) -> None:
        """Set swinging hand ``i``'s PD targets to the chain pose that puts it :data:`SWING_AIM_OUT_M`
        in front of its target point, and note whether it has arrived (within :data:`SWING_NEAR_M`).

        The paper's swing pose is one fixed pose per strategy; on a route the hold may lie anywhere in
        reach, and the fixed pose left the hand to find it in Reached while the body had swung on
        three grips. Solved by :class:`~wallclimb.control.reach_pose.ReachPose`, as :meth:`_aim`. While the
        hand is less than :data:`SWING_CLEAR_M` out from the face it aims straight out first.
        """
        target = self._aim_target(i, t_s)
        if target is None:
            return
        c, e = self._c, self._c.climber.effectors[i]
        n = self.setup.frame.normal
        point = target + SWING_AIM_OUT_M * n
        here = c.data.site_xpos[e.site]
        gap = point - here
        self.fitted.sensors[i].swing_arrived = float(gap @ gap) < SWING_NEAR_M**2
        if float((here - target) @ n) < SWING_CLEAR_M:  # still at the face: first straight out from it
            point = here + SWING_AIM_OUT_M * n
        self._pose_onto(i, point)

    def _aim_target(self, i: int, t_s: float) -> np.ndarray | None:
        """Note that limb ``i`` is aimed at ``t_s``; its target point (``None``: it has none)."""
        self._aimed_s[i] = t_s
        return self.target_touch.targets.get(self._c.climber.effectors[i].name)

    def _pose_onto(self, i: int, world_p_aim: np.ndarray) -> None:
        """Set limb ``i``'s PD targets to its chain pose that puts its effector site at ``world_p_aim``."""
        hinges, balls, _ = self.reach_pose.solve(self._c.data, i, world_p_aim)
        pd = self._c.pd
        for act, angle in hinges:
            pd.angle[act] = angle
        for k, q in balls:
            pd.quat[k] = q

    # ------------------------------------------------------------ grip strength
    def limits(self, i: int) -> tuple[float, float] | None:
        """The pull limit and friction of the hold effector ``i`` holds."""
        j = int(self.held[i])
        return None if j < 0 else (float(self.hold_pull_n[j]), float(self.hold_friction[j]))

    def still_on_hold(self, i: int) -> bool:
        """Whether a sliding foot is still within its hold's capture radius."""
        j = int(self.held[i])
        e = self._c.climber.effectors[i]
        gap = self._c.data.site_xpos[e.site] - (
            self.hold_points[j] + self._effector_radius[i] * self.setup.frame.normal
        )
        return float(np.sqrt(gap @ gap)) <= self.hold_radius_m[j]

    def after_break(self, i: int, e: EffectorIndex, t_s: float) -> None:
        """Re-reach for the nearest usable hold other than the one that broke (if any is in reach)."""
        broken = int(self.held[i])
        self.held[i] = -1
        self.closing.cancel(i)
        self._broke_s[i] = t_s
        if not self._plan(i, t_s, nearest=True, avoid=broken):
            self.target[i] = -1
            self.target_touch.set_target(e, None)

    # ---------------------------------------------------------------- results
    def topped_out(self) -> bool:
        """A hand holds the route's highest hand hold."""
        top = self._top
        return any(self.held[i] == top for i, hand in enumerate(self._is_hand) if hand)

    def stuck_now(self) -> list[str]:
        """Limbs whose latest swing found no other hold in reach, or that wait now for any hold."""
        return [
            e.name
            for e, w, s in zip(self._c.climber.effectors, self._waiting_since, self.stuck_now_, strict=True)
            if w is not None or s
        ]

    def summary(self, t_s: float) -> dict[str, Any]:
        """Route keys of ``summary.json``."""
        names = [e.name for e in self._c.climber.effectors]
        waiting = [0.0 if w is None else t_s - w for w in self._waiting_since]
        return {
            "route": self.setup.route.name,
            "wall_angle_deg": self.setup.frame.angle_deg,
            "holds_used": len(self.holds_used),
            **self.grip_windows.summary(),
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


__all__ = ["ROUTE_SUPPORT", "HoldPolicy", "RouteHolds", "RouteSetup", "WallHolds", "wall_contacts"]
