"""Free-wall effort shaping: compliant Holding, the release ramp and the hang under the hands.

:class:`EffortShaping` is owned by :class:`~wallclimb.control.controller.ClimbController`, which
calls it on every grip or state change and, while a release is announced, every tick. Switched on
(``effort_shaping``; by default with the effort-optimal grip support, off in route mode) it does:

- compliant Holding (:meth:`EffortShaping.update_springs`): while two or more effectors grip, the
  springs of the holding arms are bounded (``control/pd.py`` ``HOLDING_SPRING_BOUNDS``; in Moving
  lower, at the configuration's ``moving_arm_spring`` or, on both hands alone, ``hang_arm_spring``); while
  exactly two grip, the trunk's (``TWO_GRIP_TRUNK_BOUNDS``), and its damping
  (``TWO_GRIP_TRUNK_DAMPING_BOUNDS``) while the body hangs on its hands with both legs swinging;
- the release ramp (:meth:`EffortShaping.unload_releasing`): a grip whose release a rule has
  announced is unloaded over the controller configuration's ``release_ramp_s`` before it lets go;
- the hang (:meth:`EffortShaping.apply_hang_settings`, :meth:`EffortShaping.hang_under_hands`,
  :meth:`EffortShaping.update_hang_weight`): the configuration's ``hang_m`` shapes the body's support
  while only the hands grip, its ``hang_effort_weight`` while only the hands grip and a foot swings free,
  and ``hang_trunk_spring`` bounds the trunk's flexion springs while the legs swing up;
- none of the hang effort weight, the moving arm's bound and the hanging trunk's bound while a hand is on
  a long stroke (:meth:`EffortShaping.long_stroke`: it entered Moving more than
  :data:`HANG_PULL_LIMIT_RAD` from its holding pose): that arm pulls the body up, and nothing holds it back.

Joint torques only: it changes spring and damping bounds, the grips' force caps and the support's
wall-distance target, never the physics of a grip.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import mujoco
import numpy as np

from wallclimb.climbing.fsm import EndEffectorStateMachine
from wallclimb.climbing.manager import StrategyManager
from wallclimb.climbing.states import EndEffectorState
from wallclimb.control.config import ControllerConfig
from wallclimb.control.hotpath import HotPath
from wallclimb.control.pd import (
    HOLDING_SPRING_BOUNDS,
    TWO_GRIP_TRUNK_BOUNDS,
    TWO_GRIP_TRUNK_DAMPING_BOUNDS,
    PdTargets,
    check_spring_bounds,
)
from wallclimb.control.support import GripSupport
from wallclimb.model.climber import ClimberModel

HANG_TRUNK_SPRINGS = ("spine_flex", "neck_flex")
"""The trunk's springs bounded at the configuration's ``hang_trunk_spring`` while the body hangs on its hands
with both legs swinging (measured, docs/effort.md: frog's spine and neck flexion reached their strength on the
spring, 240-330 ms after the feet let go, with the spine's two-grip bound of 0.4)."""

HANG_PULL_LIMIT_RAD = math.pi / 2
"""A hand that enters Moving further than this (pose metric, rad: a right angle of some arm part) from its
holding pose pulls the body up a long stroke (:meth:`EffortShaping.long_stroke`): through that whole
Moving, neither the hang effort weight (:meth:`EffortShaping.update_hang_weight`) nor the moving arm's or
the hanging trunk's spring bound (:meth:`EffortShaping.update_springs`) holds the pull back. Measured at the
hang's start (1.75 m body): frog 1.0 rad, leg-waiting-frog 2.3 rad (docs/effort.md)."""


class EffortShaping:
    """The controller's free-wall effort shaping (the module docstring); inert when switched off."""

    def __init__(
        self,
        climber: ClimberModel,
        config: ControllerConfig,
        pd: PdTargets,
        support: GripSupport,
        hot: HotPath,
        enabled: bool,
        holding_spring_bounds: Mapping[str, float] | None = None,
        trunk_spring_bounds: Mapping[str, float] | None = None,
        trunk_damping_bounds: Mapping[str, float] | None = None,
    ) -> None:
        """Resolve the bounds (``None``: the ``control/pd.py`` defaults; ``{}``: none) on ``climber``.

        Bounds are only kept when ``enabled``; the hands' hang settings are not applied yet (the
        controller calls :meth:`apply_hang_settings` once its grips exist).
        """
        self.climber = climber
        self.pd = pd
        self.support = support
        self.hot = hot
        self.enabled = enabled
        """Compliant Holding, Swinging's ramp, ``hang_m`` and ``release_ramp`` on (free wall)."""
        m = climber.model
        hold_bounds = dict(HOLDING_SPRING_BOUNDS if holding_spring_bounds is None else holding_spring_bounds)
        check_spring_bounds(hold_bounds)
        self.holding_bounds: list[np.ndarray | None] = []
        """Per effector: the spring bound fractions of its chain while compliant (``None``: never bounded)."""
        for e in climber.effectors:
            frac = np.array([hold_bounds.get(m.actuator(int(a)).name, np.inf) for a in e.chain])
            self.holding_bounds.append(frac if enabled and np.isfinite(frac).any() else None)
        self.trunk_bounds = _actuator_fractions(
            m, TWO_GRIP_TRUNK_BOUNDS if trunk_spring_bounds is None else trunk_spring_bounds, enabled
        )
        """(actuators, fractions) of the trunk's spring bounds while exactly two effectors grip."""
        self.trunk_damping = _actuator_fractions(
            m, TWO_GRIP_TRUNK_DAMPING_BOUNDS if trunk_damping_bounds is None else trunk_damping_bounds, enabled
        )
        """(actuators, fractions) of the trunk's damping bounds while the hands alone carry the body and
        every foot swings (:meth:`update_springs`)."""
        self.springs = (
            self.trunk_damping is not None
            or self.trunk_bounds is not None
            or any(b is not None for b in self.holding_bounds)
        )
        """Whether any spring or damping bound is in use (else :meth:`update_springs` is never needed)."""
        self.hands = np.array([e.name.endswith("hand") for e in climber.effectors])
        self._index = {e.name: i for i, e in enumerate(climber.effectors)}
        self.hang_m = 0.0
        """How much nearer the wall the centre of mass is kept while only the hands grip (the configuration's
        ``hang_m``; 0 without effort shaping)."""
        self.start_wall_distance_m = support.wall_distance_m
        """:math:`d_0`, the support's wall distance at the start (set by the controller's ``start``)."""
        self.config = config
        """The tuning values (:class:`~wallclimb.control.config.ControllerConfig`)."""
        self.hang_trunk_spring = 1.0
        """Spring bound (fraction of strength) of :data:`HANG_TRUNK_SPRINGS` while the body hangs on its hands
        with both legs swinging (the hands' smaller ``hang_trunk_spring``; 1: none beyond the two-grip
        trunk's; :meth:`apply_hang_settings`)."""
        self.hang_trunk_actuators = np.array([m.actuator(n).id for n in HANG_TRUNK_SPRINGS])
        self._hang_trunk_bound = False  # whether update_springs bounded them last (a live edit may lift it)
        self._pulling: dict[int, bool] = {}
        """Per limb in Moving: whether it entered Moving while another grip held its captured pose (Fixed);
        only such an arm pulls the body against a limb held still, and only its springs are bounded."""
        self._long_stroke: dict[int, bool] = {}
        """Per hand in Moving: whether it entered Moving more than :data:`HANG_PULL_LIMIT_RAD` from its holding
        pose (:meth:`long_stroke`), noted where the stroke begins."""
        self.releasing: dict[int, tuple[float, float, float]] = {}
        """Grips being unloaded before an announced release: effector -> (start s, release s, start force N)."""

    # ------------------------------------------------------------- compliant Holding
    def update_springs(self, holding: np.ndarray, fsms: Sequence[EndEffectorStateMachine]) -> None:
        """Compliant Holding: bound the springs of the holding limbs while two or more grips close a loop.

        A limb in Holding (Fixed or Moving) whose effector grips while another one grips too gets the
        bounds of ``holding_spring_bounds``; every other limb its constructor bounds. The trunk gets
        ``trunk_spring_bounds`` while exactly two effectors grip and carry the load (a grip being
        unloaded before its release, :meth:`unload_releasing`, no longer counts), and its damping
        bounds ``trunk_damping_bounds`` while those two are the hands and every foot is in Swinging (the
        body hangs on its hands while the legs swing up; off again once a foot reaches for the wall),
        and then also the spine's and neck's flexion springs at the configuration's ``hang_trunk_spring``
        unless a hand is on a long stroke (:meth:`long_stroke`: the trunk carries the legs along with the
        arms' pull).
        A hand in Moving gets at most the configuration's ``moving_arm_spring`` (``hang_arm_spring`` while both
        hands alone grip, and then only an arm that entered Moving while another grip held its captured
        pose): its arm pulls the body up against the limbs that hold their captured pose, and what the
        grips carry of that pull is a force pair on top of the weight (docs/effort.md). An arm on a long
        stroke (:meth:`long_stroke`) is not bounded: the whole stroke pulls the body up.
        """
        grips = int(holding.sum())
        closed = grips >= 2
        hands_only = bool(holding[self.hands].all() and not holding[~self.hands].any())
        grips -= sum(1 for i in self.releasing if holding[i])  # being unloaded: no longer carrying
        carrying = holding.copy()
        carrying[list(self.releasing)] = False
        swinging = all(f.state == EndEffectorState.SWINGING for f, h in zip(fsms, self.hands, strict=True) if not h)
        hanging = grips == 2 and swinging and bool(np.all(carrying == self.hands))  # the legs swing up
        self._track_strokes(fsms)
        long_stroke = any(self._long_stroke.values())
        hang_spring = hanging and self.hang_trunk_spring < 1.0 and not long_stroke
        if self._hang_trunk_bound and not hang_spring:
            self.pd.unbound_springs(self.hang_trunk_actuators)  # the spine's two-grip bound comes next
        self._hang_trunk_bound = hang_spring
        if self.trunk_bounds is not None:
            acts, fractions = self.trunk_bounds
            if grips == 2:
                self.pd.bound_springs(acts, fractions)
            else:
                self.pd.unbound_springs(acts)
        if hang_spring:
            acts = self.hang_trunk_actuators
            self.pd.bound_springs(acts, np.full(len(acts), self.hang_trunk_spring))
        if self.trunk_damping is not None:
            acts, fractions = self.trunk_damping
            if hanging:
                self.pd.bound_damping(acts, fractions)
            else:
                self.pd.unbound_damping(acts)
        for i, f in enumerate(fsms):
            if f.state != EndEffectorState.MOVING:
                self._pulling.pop(i, None)
            elif i not in self._pulling:  # first seen in Moving: does it pull against a limb held still?
                self._pulling[i] = any(
                    holding[k] and g.state == EndEffectorState.FIXED for k, g in enumerate(fsms) if k != i
                )
        for i, f in enumerate(fsms):
            bounds = self.holding_bounds[i]
            if bounds is None:
                continue
            chain = self.climber.effectors[i].chain
            if closed and f.state.is_holding and holding[i]:
                if f.state == EndEffectorState.MOVING:
                    if not hands_only:  # an arm on a long stroke is not held back
                        arm = 1.0 if self.long_stroke(i) else self.config.moving_arm_spring
                    else:  # on both hands alone only an arm that pulls against the other hand held still
                        arm = self.config.hang_arm_spring if self._pulling.get(i, False) else 1.0
                    if arm < 1.0:
                        bounds = np.minimum(bounds, arm)  # the pulling arm gives to the limbs that hold
                self.pd.bound_springs(chain, bounds)
            else:
                self.pd.unbound_springs(chain)

    def pulls_far(self, index: int) -> bool:
        """Whether limb ``index`` (in Moving) is more than :data:`HANG_PULL_LIMIT_RAD` from its holding pose."""
        return bool(self.hot.pose_metrics()[2 * index + 1] > HANG_PULL_LIMIT_RAD)

    def long_stroke(self, index: int) -> bool:
        """Whether hand ``index`` is in Moving and entered it more than :data:`HANG_PULL_LIMIT_RAD` from its
        holding pose: the whole stroke pulls the body up, however far the arm has come since.

        Judged once, where the stroke begins, as the limit was measured: the rules that read it run at
        state changes, and judged there the arm's distance would depend on when another limb happens to
        change state (leg-waiting-frog's feet grip with its hands 1.50-1.55 rad from their holding pose on
        the 1.95 m body, 1.59-1.75 rad on the 1.75 m one, though each stroke began 2.3-2.5 rad away)."""
        return self._long_stroke.get(index, False)

    def _track_strokes(self, fsms: Sequence[EndEffectorStateMachine]) -> None:
        """Note, for each hand first seen in Moving, whether its stroke is long (:meth:`long_stroke`); called at
        every state change, before the rules that read it."""
        for i, f in enumerate(fsms):
            if f.state != EndEffectorState.MOVING:
                self._long_stroke.pop(i, None)
            elif self.hands[i] and i not in self._long_stroke:
                self._long_stroke[i] = self.pulls_far(i)

    # ------------------------------------------------------------- the hang
    def update_hang_weight(self, fsms: Sequence[EndEffectorStateMachine]) -> bool:
        """The configuration's ``hang_effort_weight`` while the hands hold the body up, else the two-grip weight.

        On its hands alone with a leg swinging up, the body's posture rows would ask the shoulders and
        wrists for more than their strength, and the effort solve lets the posture go instead (the hang
        effort weight). That is right only while the arms *hold* the body where it hangs:

        - a foot swings free (Swinging): once every foot is on the wall (Reached or Gave-Up, pressing
          with the touch-wall force, whose reaction pushes the body off the wall), the hands must hold
          the posture against that push, or the body sags away from where the feet's holding poses
          expect it and the feet grip lower;
        - no hand is on a long stroke (:meth:`long_stroke`: it entered Moving more than
          :data:`HANG_PULL_LIMIT_RAD` from its holding pose): such an arm pulls the body up (the legs let go before
          they had pushed it up, as in leg-waiting-frog), and the posture rows are what carry the trunk
          along with the pull.

        Evaluated at every state change. Returns whether the weight changed (the caller pushes the grip
        layout again)."""
        if not (self.enabled and self.support.gains.distribution == "effort"):
            return False
        feet_free = any(f.state == EndEffectorState.SWINGING for f, h in zip(fsms, self.hands, strict=True) if not h)
        self._track_strokes(fsms)
        if feet_free:
            feet_free = not any(self._long_stroke.values())
        weight = self.config.hang_effort_weight if feet_free else 0.0
        if weight == self.support.hands_only_effort_weight:
            return False
        self.support.hands_only_effort_weight = weight
        self.support.invalidate()
        return True

    def apply_hang_settings(self, holding: np.ndarray) -> None:
        """The configuration's ``hang_m`` and ``hang_effort_weight`` into the support, its
        ``hang_trunk_spring`` into :attr:`hang_trunk_spring` (effort shaping only)."""
        previous_hang_m = self.hang_m
        self.hang_m = self.config.hang_m if self.enabled else 0.0
        self.hang_trunk_spring = self.config.hang_trunk_spring if self.enabled else 1.0
        if self.support.hands_only_effort_weight:
            self.support.hands_only_effort_weight = 0.0  # :meth:`update_hang_weight` sets it while the feet swing
            self.support.invalidate()
        if self.hang_m or previous_hang_m:
            self.hang_under_hands(holding)

    def hang_under_hands(self, holding: np.ndarray) -> None:
        """The configuration's ``hang_m``: the wall-distance target :math:`d^*` of the grip support.

        :math:`d^* = d_0 - h` while both hands and no foot grip, else :math:`d_0` (the start
        distance). Hanging on its hands, a climber's load :math:`m g / 2` per hand acts about each
        shoulder's flexion axis with the lever :math:`x_{grip} - x_{shoulder}`, the shoulder's
        distance from the wall: keeping the body :math:`h` nearer the wall shortens that lever
        (free wall only: the gate of ``effort_shaping``).
        """
        h = holding
        hands_only = bool(h[self.hands].all() and not h[~self.hands].any())
        self.hot.set_wall_distance(self.start_wall_distance_m - (self.hang_m if hands_only else 0.0))

    # ------------------------------------------------------------- the release ramp
    def next_release_s(self, t_s: float, manager: StrategyManager, holding: np.ndarray) -> float:
        """The earliest time after ``t_s`` at which :meth:`unload_releasing` can change its ramps without another
        event (``inf``: never): the next announced swing to come within ``release_ramp_s``. Call it after this
        tick's :meth:`unload_releasing`.

        Once the hands or the feet would be left alone, they stay so as more releases are announced, until
        the grips change (an event): no later start matters then.
        """
        if not self.enabled:
            return math.inf
        index, ramp_s = self._index, self.config.release_ramp_s
        due = [
            (index[name], due_s)
            for name, action, due_s in manager.announced()
            if action == "swing" and holding[index[name]]
        ]
        remaining = holding.copy()
        remaining[[i for i, due_s in due if due_s - t_s <= ramp_s]] = False
        if not remaining[~self.hands].any() or not remaining[self.hands].any():
            return math.inf
        return min((due_s - ramp_s for _, due_s in due if due_s - t_s > ramp_s), default=math.inf)

    def unload_releasing(
        self,
        t_s: float,
        holding: np.ndarray,
        fsms: Sequence[EndEffectorStateMachine],
        manager: StrategyManager,
    ) -> None:
        """Move the support's load off every grip whose release the strategy has announced.

        A rule armed at its latest event fires ``delay`` later (:meth:`StrategyManager.announced`);
        a ``swing`` then lets its grip go at once. Over the last ``release_ramp_s`` (the controller
        configuration's) before that time :math:`t_r` the effort solve's magnitude cap of the grip
        falls from the force it was asked for when the ramp began, :math:`F_0`, to zero along the
        minimum-jerk profile,

        .. math:: \\bar F(t) = \\min\\big(\\bar F_{human},\\ F_0\\,(1 - s((t - t_0) / (t_r - t_0)))\\big)

        so the other grips take the load before the release instead of at its tick; only when a hand and
        a foot stay (hands alone would carry the body earlier; feet alone, with both hands unloaded,
        leave the trunk's flexion to carry it: frog at 1.95 m, 1.9 % -> 2.8 % of the run at its limit).
        Free wall only: the gate of ``effort_shaping``. Joint torques only: the cap changes what the grips are asked,
        not the physics of the grip.
        """
        caps = self.hot.caps_n  # the hot path's per-effector caps, reset by ``set_grips``
        limits = self.support.limits
        active: dict[int, tuple[float, float, float]] = {}
        index = self._index
        soon = [
            (index[name], due_s)
            for name, action, due_s in manager.announced()
            if action == "swing" and holding[index[name]] and due_s - t_s <= self.config.release_ramp_s
        ]
        remaining = holding.copy()
        remaining[[i for i, _ in soon]] = False
        if not remaining[~self.hands].any() or not remaining[self.hands].any():
            soon = []  # the hands or the feet would take the load alone: leave it where it is until the release
        for i, due_s in soon:
            ramp = self.releasing.get(i)
            if ramp is None:
                ramp = (t_s, due_s, float(np.linalg.norm(self.hot.grip_force[i])))
            active[i] = ramp
        for i in self.releasing.keys() - active.keys():
            if holding[i]:
                caps[i] = limits[i].cap_n
        # The caps themselves follow the ramp at every tick, in the kernel (HotPath.set_releases).
        self.hot.set_releases([(i, t0, t1, f0, limits[i].cap_n) for i, (t0, t1, f0) in active.items()])
        changed = active.keys() != self.releasing.keys()
        self.releasing = active
        if changed and self.springs:
            self.update_springs(holding, fsms)  # the trunk's bound counts the grips that still carry the load


def _actuator_fractions(
    model: mujoco.MjModel, bounds: Mapping[str, float], enabled: bool
) -> tuple[np.ndarray, np.ndarray] | None:
    """Checked ``{actuator name: fraction}`` as (actuator ids, fractions); ``None`` if off or empty."""
    bounds = dict(bounds)
    check_spring_bounds(bounds)
    if not (enabled and bounds):
        return None
    return np.array([model.actuator(n).id for n in bounds]), np.array(list(bounds.values()))
