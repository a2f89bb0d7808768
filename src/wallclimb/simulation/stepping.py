"""The stepping loop: physics and plain control ticks in C, Python only at events.

One call of ``wc_run`` (``control/_hotpath.c``) runs whole control ticks: the physics steps of the
period (MuJoCo's ``mj_step``, called through its address in MuJoCo's own library), the divergence check,
the grip-force meter, the part of the control tick that runs at every tick
(:meth:`~wallclimb.control.hotpath.HotPath.control_tick`: ramps, release caps, gravity compensation, grip
support, touch-wall, PD controls), the metrics and the effort meter -- the same C functions, in the same
order, as a tick run from Python. It hands a tick back to Python, with its physics done and its control
not, as soon as that tick may be more than plain (:meth:`~wallclimb.control.controller.ClimbController.next_event`):
a timer of a state machine, rule or release ramp is due, a pose metric falls below its threshold, a reaching
effector touches the wall. The state machines and the strategy manager therefore stay
Python, at event rate, and a climb is bit for bit the climb that ticks one by one in Python
(``tests/test_stepping.py``).

The loop also takes the samples at the recording rate (:meth:`~wallclimb.simulation.metrics.ClimbMetrics.sample`)
and returns at a recording tick only when Python has a trajectory row to write or a top check that may
succeed. Each call also returns after :data:`BUDGET_S` of wall time, between two physics steps if need be, so that
Python's signal handlers run promptly whatever the time step. MuJoCo's own control callback
(``mjcb_control``) was the other way to run C inside ``mj_step``; it is one global per process and cannot
end an ``mj_step(nstep=n)`` early for an event, so the loop calls ``mj_step`` itself.
"""

from __future__ import annotations

import ctypes
import math
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from wallclimb.control.kernel import MAX_EFFECTORS, LoopState, library, mujoco_function, ptr
from wallclimb.control.route_support import key_bits

if TYPE_CHECKING:
    from wallclimb.simulation.simulator import ClimbSimulation

BUDGET_S = 0.01
"""Longest wall time one call runs before it returns to Python (signal handlers, stop requests)."""

DONE, WAKE, DIVERGED, BUDGET, FELL, RECORD = 0, 1, 2, 3, 4, 5
"""What :meth:`SteppingLoop.run` returns (``WC_DONE`` ... ``WC_RECORD`` in the C)."""

INSTABILITY_WARNINGS = np.array(
    [
        int(w)
        for w in (
            mujoco.mjtWarning.mjWARN_BADQACC,
            mujoco.mjtWarning.mjWARN_BADQPOS,
            mujoco.mjtWarning.mjWARN_BADQVEL,
            mujoco.mjtWarning.mjWARN_BADCTRL,
        )
    ],
    dtype=np.int32,
)
"""MuJoCo's warnings that end a run as diverged."""

_MAX_WATCHES = 2 * MAX_EFFECTORS


class SteppingLoop:
    """Binds ``wc_run`` to one :class:`~wallclimb.simulation.simulator.ClimbSimulation` (see the module docstring)."""

    def __init__(self, sim: ClimbSimulation) -> None:
        self._sim = sim
        self._fn = library().wc_run
        L = LoopState()
        L.model, L.data = sim.model._address, sim.data._address
        L.step = mujoco_function("mj_step")
        L.control = sim.controller.hot.control_address
        L.grip, L.metrics, L.effort = sim.grip_meter.address, sim.metrics.address, sim.effort.address
        L.substeps = L.steps_left = sim.config.substeps
        L.budget_s = BUDGET_S
        L.nwarning = len(INSTABILITY_WARNINGS)
        L.warning = ptr(INSTABILITY_WARNINGS)
        self._watch_metric = np.zeros(_MAX_WATCHES, dtype=np.int32)
        self._watch_below = np.zeros(_MAX_WATCHES)
        self._touch_geom = np.zeros(MAX_EFFECTORS, dtype=np.int32)
        L.watch_metric, L.watch_below, L.touch_geom = (
            ptr(self._watch_metric),
            ptr(self._watch_below),
            ptr(self._touch_geom),
        )
        L.wall_geom = sim.climber.wall_geom
        strength = sim.controller.strength
        L.limits = strength.load.address if strength is not None else None
        route = sim.route_holds
        self._windows = route.grip_windows if route is not None else None
        L.windows = self._windows.address if self._windows is not None else None
        L.one_sided = route.one_sided.address if route is not None and route.one_sided_on else None
        self._capture_effector = np.zeros(MAX_EFFECTORS, dtype=np.int32)
        self._capture_radius = np.zeros(MAX_EFFECTORS)
        L.capture_effector, L.capture_radius = ptr(self._capture_effector), ptr(self._capture_radius)
        self._timers = np.zeros((3, MAX_EFFECTORS))  # rows: at, since, after
        L.timer_at, L.timer_since, L.timer_after = (ptr(row) for row in self._timers)
        L.record_every = sim.config.ticks_per_record
        L.stop_on_fall = int(sim.config.stop_on_fall)
        L.every_tick = 1
        L.wake_s = -math.inf
        self._L = L
        self._ref = ctypes.byref(L)
        self._stale = True
        self._revision = -1

    @property
    def stale(self) -> bool:
        """Whether the wake conditions must be taken again (:meth:`arm`): a tick ran in Python since, or a
        rule's delay was edited (the only edit that moves a timer already running: the state machines take
        new timings and poses at their next state change)."""
        return self._stale or self._revision != self._sim.controller.manager.revision

    @stale.setter
    def stale(self, value: bool) -> None:
        self._stale = value

    def arm(self, return_at_record: bool) -> None:
        """Take the wake conditions of the state now (after a tick Python ran, or an edit).

        ``return_at_record``: hand every recording tick back to Python, after its sample (a trajectory row to
        write; a top check that may succeed). Between events the grips stay where they are, so a top check
        that fails now fails at every recording tick until the next event.
        """
        L, sim = self._L, self._sim
        self._stale = False
        self._revision = sim.controller.manager.revision
        L.return_at_record = int(return_at_record)
        event = sim.controller.next_event()
        if event is None:
            L.every_tick = 1
            return
        wake_s, watches, touch, timers = event
        L.every_tick = 0
        L.wake_s = wake_s
        for k, timer in enumerate(timers):
            self._timers[:, k] = timer
        L.ntimer = len(timers)
        for k, (index, below) in enumerate(watches):
            self._watch_metric[k] = index
            self._watch_below[k] = below
        L.nwatch = len(watches)
        self._touch_geom[: len(touch)] = touch
        L.ntouch = len(touch)
        route = sim.route_holds
        if route is not None:  # a route's per-tick parts in C: its windows, one-sided feet, tilt and captures
            route.sync_window_bounds()
            if route.one_sided_on:
                frame, key = route.setup.frame, sim.controller.holding_key
                route.one_sided.set_frame(frame.normal, frame.up, route.hold_frictions())
                route.one_sided.take_layouts(key)
                L.holding_key = key_bits(key)
                L.active_key = key_bits(route.split_key or key)
            tilt = route.tilt
            L.tilted = int(tilt is not None)
            if tilt is not None:
                L.tilt_tan, L.tilt_offset_m = tilt
            captures = route.captures()
            for k, (i, radius) in enumerate(captures):
                self._capture_effector[k] = i
                self._capture_radius[k] = radius
            L.ncapture = len(captures)

    @property
    def tick_start_s(self) -> float:
        """The time at the start of the latest tick's physics: the time of the tick before it."""
        return float(self._L.tick_start_s)

    def physics_done(self) -> None:
        """Python ran this tick's control (after :data:`WAKE`): the next call starts a new period."""
        self._L.steps_left = self._L.substeps
        self._stale = True

    def run(self, ticks: int, max_ticks: int) -> tuple[int, int]:
        """From tick count ``ticks``, run up to ``max_ticks`` ticks in C; return what ended the call
        (:data:`DONE`, :data:`WAKE`, :data:`DIVERGED`, :data:`BUDGET`, :data:`FELL` or :data:`RECORD`) and
        the tick count reached."""
        L = self._L
        L.ticks = ticks
        code = int(self._fn(self._ref, max_ticks))
        if self._windows is not None:
            self._windows.drain()
        return code, int(L.ticks)
