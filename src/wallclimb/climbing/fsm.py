"""One end effector's finite state machine (paper Sec. IV, Fig. 4 and Fig. 5).

::

    Holding/Fixed --move (rule, or move_after s after Holding began)--> Holding/Moving
    Holding/Moving --pose metric < reach_tolerance, or move_limit s--> Holding/Fixed
    Holding/* --swing (rule)--> Swinging
    Swinging --pose metric < reach_tolerance--> Reached
    Swinging --give_up s--> Gave-Up
    Reached, Gave-Up --real contact with the wall--> Holding/Fixed

An action (``swing``, ``move``) requested when the state does not allow it stays pending until it
does. The machine is pure logic: what it observes of the body comes from a :class:`LimbSensor`, and
the controller turns its states into grips, targets and torques.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Protocol

from wallclimb.climbing.states import EndEffectorState
from wallclimb.climbing.strategy import LimbTiming

S = EndEffectorState
_NO_EVENTS: list[str] = []


class LimbSensor(Protocol):
    """What a state machine needs to know about its limb, evaluated only when needed."""

    def pose_error(self, kind: str) -> float:
        """Pose metric (rad) between the current limb pose and the ``swing`` or ``hold`` pose."""
        ...

    def touching_wall(self) -> bool:
        """Whether the effector is in real contact with the wall."""
        ...


class EndEffectorStateMachine:
    """States and timers of one end effector."""

    def __init__(self, name: str, timing: LimbTiming, t_s: float = 0.0) -> None:
        self.name = name
        self.timing = timing
        self.state = S.FIXED
        self.entered_s = t_s
        """When the current state was entered."""
        self.holding_since_s = t_s
        """When Holding was last entered."""
        self._moved = False
        self._auto_move_s = None if timing.move_after is None else t_s + timing.move_after
        """When Fixed turns Moving by itself (``move_after`` after Holding began), if ever."""
        self._next_timing: LimbTiming | None = None
        """Timings set by :meth:`set_timing`, taken at the next state change."""
        self.pending: set[str] = set()
        """Requested actions not yet possible."""
        self.swings = 0
        self.give_ups = 0
        self.reach_started_s: float | None = None
        self.longest_reach_s = 0.0
        """Longest time spent in Reached / Gave-Up before holding again."""
        self.swing_gate: Callable[[float], bool] | None = None
        """Whether a requested swing may start now (``gate(t_s)``, asked only while one is pending in
        Holding); ``None``: always. A route's hold policy sets it (three points of contact, a target
        hold in reach); while it says no, the swing stays pending."""

    def set_timing(self, timing: LimbTiming) -> None:
        """New timings, taking effect at this limb's next state change (a live edit).

        The current state keeps the timer it started with, so an edit never cuts a swing short or
        ends a hold early; from the next state on, every timer uses ``timing``.
        """
        self._next_timing = timing

    def request(self, action: str) -> None:
        """Ask for ``swing`` or ``move``; applied at the next :meth:`update` that allows it."""
        self.pending.add(action)

    def _enter(self, state: EndEffectorState, t_s: float, events: list[str]) -> None:
        if self._next_timing is not None:
            self.timing, self._next_timing = self._next_timing, None
        self.state = state
        self.entered_s = t_s
        events.append(state.event_name)

    def update(self, t_s: float, sensor: LimbSensor) -> list[str]:
        """Advance by one control tick; return the names of the events fired (possibly none).

        The returned list is new when events fired; when none did it is a shared empty list that
        the caller must not modify. A swing that :attr:`swing_gate` holds back stays pending.
        """
        gate = self.swing_gate
        if gate is not None and "swing" in self.pending and self.state.is_holding and not gate(t_s):
            self.pending.discard("swing")
            try:
                return self._update(t_s, sensor)
            finally:
                self.pending.add("swing")
        return self._update(t_s, sensor)

    def _update(self, t_s: float, sensor: LimbSensor) -> list[str]:
        state = self.state
        if (
            state is S.FIXED
            and not self.pending
            and (self._moved or self._auto_move_s is None or t_s < self._auto_move_s)
        ):
            return _NO_EVENTS  # the common case: holding still, nothing to do
        events: list[str] = []
        timing = self.timing
        if state.is_holding:
            if "swing" in self.pending:
                self.pending.discard("swing")
                self.swings += 1
                self._enter(S.SWINGING, t_s, events)
            elif state == S.FIXED:
                auto = (
                    timing.move_after is not None
                    and not self._moved
                    and t_s - self.holding_since_s >= timing.move_after
                )
                if "move" in self.pending or auto:
                    self.pending.discard("move")
                    self._moved = True
                    self._enter(S.MOVING, t_s, events)
            elif t_s - self.entered_s >= timing.move_limit or sensor.pose_error("hold") < timing.reach_tolerance:
                self._enter(S.FIXED, t_s, events)
        elif state == S.SWINGING:
            if sensor.pose_error("swing") < timing.reach_tolerance:
                self.reach_started_s = t_s
                self._enter(S.REACHED, t_s, events)
            elif t_s - self.entered_s >= timing.give_up:
                self.give_ups += 1
                self.reach_started_s = t_s
                self._enter(S.GAVE_UP, t_s, events)
        elif sensor.touching_wall():  # Reached or Gave-Up
            if self.reach_started_s is not None:
                self.longest_reach_s = max(self.longest_reach_s, t_s - self.reach_started_s)
            self.reach_started_s = None
            self.holding_since_s = t_s
            self._moved = False
            events.append("holding")
            self._enter(S.FIXED, t_s, events)
            move_after = self.timing.move_after  # after _enter: a live timing edit applies from here
            self._auto_move_s = None if move_after is None else t_s + move_after
        return events

    @property
    def actionable(self) -> bool:
        """Whether a pending action can start at the next :meth:`update` (a swing from Holding, a move from Fixed)."""
        p = self.pending
        return ("swing" in p and self.state.is_holding) or ("move" in p and self.state is S.FIXED)

    def timer(self) -> tuple[float, float, float] | None:
        """The current state's timer as the exact condition :meth:`update` tests, ``(at_s, since_s, after_s)``: it
        ends at the first tick ``t`` with ``t >= at_s`` and ``t - since_s >= after_s`` (``None``: it has none).
        Fixed's ``move_after``, Moving's ``move_limit``, Swinging's ``give_up``. Until then, and with no action
        pending, only the limb's sensor can change its state."""
        state, timing = self.state, self.timing
        if state is S.FIXED:
            if self._moved or timing.move_after is None or self._auto_move_s is None:
                return None
            return self._auto_move_s, self.holding_since_s, timing.move_after
        if state is S.MOVING:
            return -math.inf, self.entered_s, timing.move_limit
        if state is S.SWINGING:
            return -math.inf, self.entered_s, timing.give_up
        return None

    def let_go(self, t_s: float) -> list[str]:
        """The grip broke (route mode): Holding -> Gave-Up, which reaches again; return the events."""
        events: list[str] = []
        self.pending.discard("move")
        self.reach_started_s = t_s
        self._enter(S.GAVE_UP, t_s, events)
        return events

    def current_reach_s(self, t_s: float) -> float:
        """Time spent so far in the current Reached / Gave-Up episode (0 if none)."""
        return 0.0 if self.reach_started_s is None else t_s - self.reach_started_s
