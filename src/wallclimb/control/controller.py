"""The climbing controller: one class composed of parts, configured for the free wall, grip limits or a route.

:class:`ClimbController` is made of

- **the paper's state machines and strategy manager** (:mod:`wallclimb.climbing`): one
  :class:`~wallclimb.climbing.fsm.EndEffectorStateMachine` per effector, whose events the
  :class:`~wallclimb.climbing.manager.StrategyManager` turns into actions;
- **a hold policy** (:mod:`wallclimb.control.holds`): what a reach aims at and when it has arrived,
  whether a limb may let go, what each grip holds. :class:`~wallclimb.control.holds.WallHolds` is the
  paper's free wall (the nearest point of the face), :class:`~wallclimb.control.holds.RouteHolds` a
  route (the planner and its capture rule);
- **grip strength** (:mod:`wallclimb.control.grip_strength`): unlimited (``None``), or a
  :class:`~wallclimb.control.grip_strength.GripStrength` that breaks a grip loaded past its hold;
- **the torque law**: the PD targets (:class:`~wallclimb.control.pd.PdTargets`), the grip support's
  layout (:class:`~wallclimb.control.support.GripSupport`), the reaching force law, the effort
  shaping (:class:`~wallclimb.control.effort_shaping.EffortShaping`), all evaluated per tick by the C
  kernel (:class:`~wallclimb.control.hotpath.HotPath`).

The free wall, grip limits on the free wall and a route are configurations of this one class: the
parts call no private attribute of each other; the hold policy and grip strength act through their
hooks at fixed points of the tick.

One control tick (at the simulation's control period):

0. the hold policy's :meth:`~wallclimb.control.holds.HoldPolicy.before_tick` (a route aims its reaching
   limbs), then grip strength judges every grip's load (breaking the over-loaded ones);

1. advance each end effector's state machine and feed its events to the strategy manager, whose
   due actions are handed back to the state machines;
2. switch grips on state changes (hold on entering Holding, release on leaving it);
3. set each limb's PD target from its state (Fixed: pose on entering Fixed; Moving: holding pose,
   as a step or, with the strategy's ``move_ramp`` > 0, along a minimum-jerk ramp from the pose
   it had; Swinging: swinging pose, likewise with ``swing_ramp``; Reached / Gave-Up: the current
   pose, i.e. damping only); compliant Holding: while two or more effectors grip, the springs of
   the holding arms are bounded (``control/pd.py`` ``HOLDING_SPRING_BOUNDS``), and while exactly
   two grip, the trunk's (``TWO_GRIP_TRUNK_BOUNDS``; :mod:`wallclimb.control.effort_shaping`);
4. sum the feed-forward torques: gravity compensation of every DOF, the grips' support of the
   body (with the configuration's ``release_ramp_s`` > 0, a grip whose release a rule has announced is
   unloaded first, also in ``effort_shaping``), and the touch-wall Jacobian-transpose torques of
   Reached / Gave-Up effectors;
5. write the actuators' controls. PD itself then runs inside every physics step.
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import partial

import mujoco
import numpy as np

from wallclimb.climbing.fsm import EndEffectorStateMachine
from wallclimb.climbing.manager import StrategyManager
from wallclimb.climbing.poses import LimbPoses, resolve_poses
from wallclimb.climbing.states import EndEffectorState
from wallclimb.climbing.strategy import LimbTiming, Strategy
from wallclimb.control.config import PRESETS, ControllerConfig
from wallclimb.control.effort_shaping import EffortShaping
from wallclimb.control.grip_strength import GripStrength
from wallclimb.control.grips import Grips
from wallclimb.control.holds import HoldPolicy, WallHolds
from wallclimb.control.hotpath import HotPath
from wallclimb.control.limb_sensor import LimbObserver
from wallclimb.control.move_ramp import MINIMUM_JERK, MoveRamp
from wallclimb.control.pd import SPRING_BOUNDS, PdTargets, PoseTarget
from wallclimb.control.pose_metric import PoseMetric, relative_orientations
from wallclimb.control.support import GripSupport, SupportGains
from wallclimb.control.touch_wall import TouchWallGains
from wallclimb.model.climber import GRAVITY_MPS2, ClimberModel, EffectorIndex

S = EndEffectorState
POSE_KINDS = ("swing", "hold")
WAKE_EARLY_S = 1e-9
"""How long before a timer's time the stepping loop hands the tick to Python (a timer compares sums of
times that may round either way; waking early only costs one Python tick)."""


class ClimbController:
    """Runs the paper's controller on a :class:`ClimberModel` and its ``MjData`` (see the module docstring)."""

    def __init__(
        self,
        climber: ClimberModel,
        data: mujoco.MjData,
        strategy: Strategy,
        poses: Mapping[str, LimbPoses] | None = None,
        holds: HoldPolicy | None = None,
        grip_strength: bool = False,
        config: ControllerConfig | None = None,
        touch_gains: TouchWallGains | None = None,
        support_gains: SupportGains | None = None,
        trunk_target_rad: Mapping[str, float] | None = None,
        spring_bounds: Mapping[str, float] | None = None,
        effort_shaping: bool | None = None,
        holding_spring_bounds: Mapping[str, float] | None = None,
        trunk_spring_bounds: Mapping[str, float] | None = None,
        trunk_damping_bounds: Mapping[str, float] | None = None,
    ) -> None:
        """Set up the controller on ``data`` (call :meth:`start` next).

        ``holds``: the hold policy (``None``: :class:`~wallclimb.control.holds.WallHolds`, the free wall);
        ``grip_strength``: grips hold only what their holds carry (:class:`GripStrength`); ``support_gains``
        ``None``: the configuration's split, else the hold policy's own (a route: the least-norm split),
        else the effort solve. ``config``: the tuning (:class:`~wallclimb.control.config.ControllerConfig`,
        ``None``: the ``default`` preset); ``spring_bounds`` and ``effort_shaping`` given here win over it.

        ``effort_shaping`` switches compliant Holding (``holding_spring_bounds``, default
        :data:`~wallclimb.control.pd.HOLDING_SPRING_BOUNDS`, and ``trunk_spring_bounds``, default
        :data:`~wallclimb.control.pd.TWO_GRIP_TRUNK_BOUNDS`, with ``trunk_damping_bounds``, default
        :data:`~wallclimb.control.pd.TWO_GRIP_TRUNK_DAMPING_BOUNDS`; ``{}``: none) and the strategy's
        ``swing_ramp``; ``None``: on with the effort-optimal grip support, off with the least-norm
        split (route mode, whose constants were tuned on the paper's springs and step; its own bound on the
        bent-arm pull: :data:`~wallclimb.control.route_posture.BENT_ARM_SPRING`).
        Effort shaping also turns on the configuration's release ramp, arm and trunk bounds and hang
        settings (:class:`~wallclimb.control.effort_shaping.EffortShaping`).
        """
        self.climber = climber
        self.data = data
        self.strategy = strategy
        self.config = PRESETS["default"] if config is None else config
        """The tuning values (:mod:`wallclimb.control.config`)."""
        self.holds: HoldPolicy = WallHolds() if holds is None else holds
        """The hold policy (:mod:`wallclimb.control.holds`)."""
        self.weight_n = climber.total_mass_kg * GRAVITY_MPS2
        self.poses = dict(poses or resolve_poses(strategy.poses))
        self.manager = StrategyManager(strategy)
        self.fsms = [EndEffectorStateMachine(e.name, strategy.timing(e.name), data.time) for e in climber.effectors]
        self.grips = Grips(climber)
        self.touch = self.holds.touch_law(climber, touch_gains)
        """The reaching force law (the hold policy's)."""
        if support_gains is None and self.config.grip_distribution is not None:
            support_gains = self.holds.split_gains(self.config.grip_distribution)
        self.support = GripSupport(climber, support_gains or self.holds.support_gains)
        if spring_bounds is None:
            spring_bounds = SPRING_BOUNDS if self.config.hip_spring_bounds else {}
        self.pd = PdTargets(climber, data, spring_bounds)
        m = climber.model
        base = data.qpos.copy()
        self._base_qpos = base
        self._pose_targets: list[dict[str, PoseTarget]] = []
        self.metrics: list[dict[str, PoseMetric]] = []
        """Each effector's pose metrics, ``swing`` and ``hold``."""
        for e in climber.effectors:
            lp = self.poses[e.name]
            self._pose_targets.append({k: self.pd.pose(m, e.chain, lp.pose(k)) for k in POSE_KINDS})
            self.metrics.append({k: PoseMetric(e, relative_orientations(m, base, e, lp.pose(k))) for k in POSE_KINDS})
        self.sensors: list[LimbObserver] = [
            LimbObserver(data, partial(self.pose_error_now, i)) for i in range(len(climber.effectors))
        ]
        """What each state machine observes (a hold policy may give its own)."""
        trunk = [int(a) for a in range(climber.nu) if not any(a in e.chain for e in climber.effectors)]
        self.pd.apply(self.pd.pose(m, np.array(trunk), dict(trunk_target_rad or {})))
        self.hot = HotPath(
            climber, data, self.pd, self.support, self.touch, [mt[k] for mt in self.metrics for k in POSE_KINDS]
        )
        self.feedforward = self.hot.feedforward
        """This tick's feed-forward torque of every actuator (N m)."""
        self.holding = np.zeros(len(climber.effectors), dtype=bool)
        self.state_codes = np.zeros(len(climber.effectors), dtype=np.int8)
        self.reaching: list[int] = []
        """Effectors in Reached or Gave-Up now."""
        self.holding_key = tuple(bool(h) for h in self.holding)
        """:attr:`holding` as a tuple, the grip layout's key."""
        self.events: list[tuple[float, str, str]] = []
        """Every (time, effector, event) so far."""
        self._next_pose: list[dict[str, Mapping[str, float]]] = [{} for _ in climber.effectors]
        """Desired poses edited live, per effector and kind, taken at the next entry into their state."""
        self._move_ramps: dict[int, MoveRamp] = {}
        """Moving limbs on a ramp to the holding pose: start time, actuators, start and goal targets."""
        self._is_ball_actuator = np.zeros(climber.nu, dtype=bool)
        self._is_ball_actuator[np.concatenate([b.actuators for b in climber.ball_joints])] = True
        distribution = self.support.gains.distribution
        shaping = self.config.shaping_on(distribution) if effort_shaping is None else bool(effort_shaping)
        self.shaping = EffortShaping(
            climber,
            self.config,
            self.pd,
            self.support,
            self.hot,
            shaping,
            holding_spring_bounds,
            trunk_spring_bounds,
            trunk_damping_bounds,
        )
        """Compliant Holding, the release ramp and the hang (:mod:`wallclimb.control.effort_shaping`)."""
        self.shaping.apply_hang_settings(self.holding)
        if shaping:
            self.hot.touch_bound = self.config.touch_strength_share
        self.strength = GripStrength(self) if grip_strength else None
        """Grip strength (:mod:`wallclimb.control.grip_strength`); ``None``: grips hold whatever they are asked."""
        self.holds.bind(self)

    def pose_error_now(self, i: int, kind: str) -> float:
        """Effector ``i``'s pose metric against its ``kind`` pose now (rad), from the kernel."""
        return self.hot.pose_metrics()[2 * i + POSE_KINDS.index(kind)]

    def set_pose(self, effector: str, kind: str, angles_rad: Mapping[str, float]) -> None:
        """New ``swing`` or ``hold`` pose ``{dof name: rad}`` of ``effector``'s chain (a live edit).

        It takes effect at the limb's next entry into the state that tracks it (Swinging for
        ``swing``, Holding/Moving for ``hold``), together with the pose metric of that state, so a
        limb on its way to a pose is never retargeted halfway.
        """
        if kind not in POSE_KINDS:
            raise ValueError(f"kind must be one of {POSE_KINDS}, got {kind!r}")
        self._next_pose[_EFFECTOR_INDEX[effector]][kind] = dict(angles_rad)

    def _take_pose(self, i: int, e: EffectorIndex, kind: str) -> None:
        angles = self._next_pose[i].pop(kind, None)
        if angles is None:
            return
        m = self.climber.model
        self._pose_targets[i][kind] = self.pd.pose(m, e.chain, angles)
        metric = PoseMetric(e, relative_orientations(m, self._base_qpos, e, angles))
        self.metrics[i][kind] = metric
        self.hot.set_pose_metric(2 * i + POSE_KINDS.index(kind), metric)

    def set_pose_target(self, effector: int, kind: str, pose_rad: Mapping[str, float]) -> None:
        """Replace the PD target of effector ``effector``'s ``swing`` or ``hold`` pose (``{dof: rad}``).

        It takes effect when the limb next enters Swinging (``swing``) or Moving (``hold``); the pose
        metric that decides "reached" keeps the strategy's pose (used by the Gymnasium environment).
        """
        e = self.climber.effectors[effector]
        self._pose_targets[effector][kind] = self.pd.pose(self.climber.model, e.chain, pose_rad)

    @property
    def states(self) -> list[EndEffectorState]:
        """Current state of each effector, in effector order."""
        return [f.state for f in self.fsms]

    def start(self) -> None:
        """Grip all four effectors where they are, hold the current pose, fire ``start``."""
        self.holds.on_start()
        d = self.data
        mujoco.mj_forward(self.climber.model, d)
        self.support.wall_distance_m = -float(d.subtree_com[self.climber.root_body][0])
        self.shaping.start_wall_distance_m = self.support.wall_distance_m
        self.support.line_y_m = float(d.subtree_com[self.climber.root_body][1])
        for i, e in enumerate(self.climber.effectors):
            self.grips.hold(d, e)
            self.holding[i] = True
            self.pd.capture(e.chain)
        self._grips_changed()
        if self.shaping.springs:
            self.shaping.update_springs(self.holding, self.fsms)
        self.manager.notify("start", d.time)
        self.events.append((d.time, "", "start"))
        self.tick()

    def _grips_changed(self) -> None:
        if self.strength is not None:
            self.strength.limit_support()
        self.holding_key = tuple(bool(h) for h in self.holding)
        self.support.invalidate()
        self.hot.set_grips(self.holding_key)
        if self.shaping.hang_m:
            self.shaping.hang_under_hands(self.holding)
        self.holds.grips_changed(self.holding_key)

    def break_grip(self, i: int, t_s: float) -> None:
        """The grip of effector ``i`` breaks (grip strength): let go, enter Gave-Up, which reaches again."""
        e = self.climber.effectors[i]
        self.grips.release(self.data, e)
        self.holding[i] = False
        self._grips_changed()
        fsm = self.fsms[i]
        events = fsm.let_go(t_s)
        self.holds.after_break(i, e, t_s)
        self._on_enter(i, e, fsm.state)
        self.state_codes[i] = int(fsm.state)
        for ev in ["grip_broke", *events]:
            self.manager.notify(f"{e.name}:{ev}", t_s)
            self.events.append((t_s, e.name, ev))
        self.reaching = [k for k, f in enumerate(self.fsms) if f.state.is_reaching]
        self.hot.set_reaching(self.reaching)

    def regrip(self, i: int) -> None:
        """Effector ``i``'s grip settles where the effector is now (a foot that slid on its hold)."""
        self.grips.hold(self.data, self.climber.effectors[i])
        self._grips_changed()

    def set_timing(self, index: int, timing: LimbTiming) -> None:
        """New timings of effector ``index`` (a live edit).

        Its state machine takes them at the limb's next state change
        (:meth:`~wallclimb.climbing.fsm.EndEffectorStateMachine.set_timing`).
        """
        self.fsms[index].set_timing(timing)

    @property
    def hang_m(self) -> float:
        """How much nearer the wall the centre of mass is kept while only the hands grip (the
        configuration's ``hang_m``; 0 without effort shaping)."""
        return self.shaping.hang_m

    @property
    def effort_shaping(self) -> bool:
        """Compliant Holding and Swinging's ramp on (free wall); off: the paper's springs and step (route mode, but
        for its bounded bent-arm pull, :data:`~wallclimb.control.route_posture.BENT_ARM_SPRING`)."""
        return self.shaping.enabled

    def _on_enter(self, i: int, e: EffectorIndex, state: EndEffectorState) -> None:
        """Limb ``i`` entered ``state``: its grip and PD targets follow (the hold policy's hooks around)."""
        d = self.data
        holds = self.holds
        holds.before_enter(i, e, state)
        self._move_ramps.pop(i, None)
        self.hot.set_ramp(i, None)
        if state == S.FIXED:
            if not self.holding[i]:
                self.grips.hold(d, e)
                self.holding[i] = True
                self._grips_changed()
            self.pd.capture(e.chain)
        elif state == S.MOVING:
            if self._next_pose[i]:
                self._take_pose(i, e, "hold")
            target = holds.moving_target(i, e, self._pose_targets[i]["hold"])
            length_s, profile = holds.moving_ramp(i) or (self._ramp_s(self.fsms[i].timing.move_ramp), MINIMUM_JERK)
            start = self._start_pose(e) if length_s > 0.0 else None
            self.pd.apply(target)
            if start is not None:
                self._start_move_ramp(i, start, length_s, profile, target)
        elif state == S.SWINGING:
            self.grips.release(d, e)
            self.holding[i] = False
            self._grips_changed()
            if self._next_pose[i]:
                self._take_pose(i, e, "swing")
            ramp_s = self._ramp_s(self.fsms[i].timing.swing_ramp) if self.effort_shaping else 0.0
            start = self._start_pose(e) if ramp_s > 0.0 else None
            self.pd.apply(self._pose_targets[i]["swing"])
            if start is not None:
                self._start_move_ramp(i, start, ramp_s, MINIMUM_JERK, self._pose_targets[i]["swing"])
        elif state.is_reaching:
            self.pd.follow(e.chain, True)  # damping only: the touch-wall force drives the limb
        holds.after_enter(i, e, state)

    def _ramp_s(self, strategy_ramp_s: float) -> float:
        """A strategy's ramp length, or 0 (a step) when the configuration has no ramps."""
        return strategy_ramp_s if self.config.ramps else 0.0

    def _start_pose(self, e: EffectorIndex) -> tuple[np.ndarray, list[np.ndarray]]:
        """The limb's pose now: hinge angles of its chain and its ball joints' quaternions."""
        d = self.data
        acts, _, balls, _ = self._pose_targets[_EFFECTOR_INDEX[e.name]]["hold"]
        bj = self.climber.ball_joints
        return d.actuator_length[acts].copy(), [d.qpos[bj[k].qposadr : bj[k].qposadr + 4].copy() for k in balls]

    def ramp_limb_to(
        self, i: int, hinges: list[tuple[int, float]], balls: list[tuple[int, np.ndarray]], length_s: float
    ) -> None:
        """Ramp limb ``i``'s PD targets from its pose now to the pose that changes ``hinges`` ((actuator, angle
        rad) of each) and ``balls`` ((ball index, quaternion) of each), over ``length_s`` (minimum jerk)."""
        e = self.climber.effectors[i]
        start = self._start_pose(e)
        acts, _, ball_ids, _ = self._pose_targets[i]["hold"]
        angles = start[0].copy()
        slot = {int(a): k for k, a in enumerate(acts)}
        for act, angle in hinges:
            if act in slot:
                angles[slot[act]] = angle
        quats = [q.copy() for q in start[1]]
        where = {int(b): k for k, b in enumerate(ball_ids)}
        for b, q in balls:
            if b in where:
                quats[where[b]] = np.asarray(q, dtype=float)
        self._start_move_ramp(i, start, length_s, MINIMUM_JERK, (acts, angles, list(ball_ids), quats))

    def _start_move_ramp(
        self,
        i: int,
        start: tuple[np.ndarray, list[np.ndarray]],
        length_s: float,
        profile: int,
        goal: PoseTarget,
    ) -> None:
        """From ``start`` (the pose on entering) to ``goal`` over ``length_s``."""
        acts, angles, balls, quats = goal
        hinge = ~self._is_ball_actuator[acts]
        a0, q0 = start
        ramp = MoveRamp(
            float(self.data.time),
            length_s,
            acts[hinge],
            a0[hinge],
            np.asarray(angles)[hinge],
            list(balls),
            q0,
            [np.asarray(q) for q in quats],
            profile,
        )
        self._move_ramps[i] = ramp
        hot_ramp = ramp.bind(self.pd)
        hot_ramp.advance(float(self.data.time))
        self.hot.set_ramp(i, hot_ramp)  # every control tick advances it from now on, in the kernel

    def tick(self) -> None:
        """One control tick (see the module docstring)."""
        d = self.data
        t = d.time
        self.holds.before_tick(float(t))
        if self.strength is not None:
            self.strength.judge(float(t))
        manager = self.manager
        fsms = self.fsms
        shaping = self.shaping
        if manager.has_armed:
            for effector_name, action in manager.due_actions(t):
                fsms[_EFFECTOR_INDEX[effector_name]].request(action)
        # This tick's observations, for the limbs whose state machine will look at them.
        metrics: list[float] | None = None
        for i, fsm in enumerate(fsms):
            state = fsm.state
            sensor = self.sensors[i]
            sensor.cached = None
            if state is S.SWINGING or state is S.MOVING:
                if metrics is None:
                    metrics = self.hot.pose_metrics()  # all eight at once, in C
                k = 0 if state is S.SWINGING else 1
                sensor.cached = (POSE_KINDS[k], metrics[2 * i + k])
        if self.reaching:
            self.holds.observe_reaching(self.reaching)
        changed = False
        for i, fsm in enumerate(fsms):
            events = fsm.update(t, self.sensors[i])
            if events:
                changed = True
                e = self.climber.effectors[i]
                self._on_enter(i, e, fsm.state)
                self.state_codes[i] = int(fsm.state)
                for ev in events:
                    manager.notify(f"{e.name}:{ev}", t)
                    self.events.append((t, e.name, ev))
        if changed:
            if shaping.springs:
                shaping.update_springs(self.holding, fsms)
            if shaping.update_hang_weight(fsms):
                self.hot.set_grips(self.holding_key)
            self.reaching = [i for i, f in enumerate(fsms) if f.state.is_reaching]
            self.hot.set_reaching(self.reaching)
            if manager.has_armed:
                for effector_name, action in manager.due_actions(t):
                    fsms[_EFFECTOR_INDEX[effector_name]].request(action)

        if shaping.enabled and (shaping.releasing or manager.has_armed):
            shaping.unload_releasing(t, self.holding, fsms, manager)
        # The ramps, the release caps, the feed-forward torques (gravity compensation, grip support,
        # touch-wall) and the PD controls, in one call into the C kernel (control/hotpath.py).
        self.hot.control_tick(self.holds.before_support())
        if self._move_ramps:
            for i in [i for i in self._move_ramps if self.hot.ramp_arrived(i)]:
                del self._move_ramps[i]

    def next_event(
        self,
    ) -> tuple[float, list[tuple[int, float]], list[int], list[tuple[float, float, float]]] | None:
        """What can make the next tick differ from a plain one, for the stepping loop; ``None``: any tick can.

        A plain tick is one in which no state machine, rule, release ramp or hold policy has anything to do
        but the part of the tick that runs at every tick (:meth:`~wallclimb.control.hotpath.HotPath.control_tick`).
        Until one of these holds, every tick is plain: the time returned (s; a little before the earliest
        timer of a rule, release ramp or hold policy, so that float rounding can only wake it early), a
        pose metric ``(index into the kernel's metrics, threshold)`` below its threshold, a geom of a
        reaching effector touching the wall, and a state machine's timer ``(at_s, since_s, after_s)``
        (:meth:`~wallclimb.climbing.fsm.EndEffectorStateMachine.timer`: the loop tests the state machine's
        own condition, so it wakes at the tick the timer ends, not one before). Call it after :meth:`tick`.
        """
        hold_wake = self.holds.next_wake_s()
        if hold_wake is None:
            return None
        if self.strength is not None:
            self.strength.sync_limits()  # the loop's judge and clocks wake a tick with a grip to decide
        t = float(self.data.time)
        wake = min(hold_wake, self.manager.next_due_s(), self.shaping.next_release_s(t, self.manager, self.holding))
        watches: list[tuple[int, float]] = []
        touch: list[int] = []
        timers: list[tuple[float, float, float]] = []
        for i, fsm in enumerate(self.fsms):
            state = fsm.state
            if fsm.pending:
                if fsm.swing_gate is not None and "swing" in fsm.pending and state.is_holding:
                    gate_s = self.holds.gate_wake_s(i)  # the swing waits for its gate
                    if gate_s is None or ("move" in fsm.pending and state is S.FIXED):
                        return None
                    wake = min(wake, gate_s)
                elif fsm.actionable:
                    return None
            timer = fsm.timer()
            if timer is not None:
                timers.append(timer)
            if state is S.SWINGING or state is S.MOVING:
                watches.append((2 * i + (0 if state is S.SWINGING else 1), fsm.timing.reach_tolerance))
            elif state.is_reaching and self.holds.arrives_on_wall_contact:
                touch.append(self.climber.effectors[i].geom)
        return wake - WAKE_EARLY_S, watches, touch, timers


_EFFECTOR_INDEX = {"right_hand": 0, "left_hand": 1, "right_foot": 2, "left_foot": 3}
