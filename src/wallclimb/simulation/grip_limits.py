"""Grip strength in the control loop: every tick each grip's load is judged, and an over-load breaks it.

:class:`GripLimitedController` is :class:`~wallclimb.simulation.controller.ClimbController` plus the
rules of :mod:`wallclimb.control.grip_strength`, on the loads of :mod:`wallclimb.control.grip_load`:

- a hand's load over its hold's limit for longer than ``HAND_BREAK_S`` breaks its grip;
- a foot pulled off for longer than ``FOOT_BREAK_S`` comes off (breaks). The foot is judged as a
  whole (the sum over toe and heel): the couple between its toe and heel, by which the model's foot
  bears on its sole and resists pitching, is not limited (judged point by point, the paper's
  controller cannot even hold its start pose: it relies on that couple);
- a foot whose load along the face exceeds the ledge and friction for that long slides: its grip
  settles where the foot is now (:meth:`GripLimitedController._still_on_hold` decides whether it is
  still on its hold; if not, the grip breaks).

The over-load clock of an effector restarts from zero only once its load is within the limit: it
stops while the effector holds nothing, so a hand that breaks its grip and at once takes another it
cannot hold either lets go again at once (it cannot hang on by grabbing again and again).

A broken grip sends the limb to Gave-Up (``grip_broke`` and ``gave_up`` events). Route mode
(:mod:`wallclimb.simulation.route_controller`) takes each hold's strength; on the free wall
(``--grip-limits``) every hand grip is judged as a jug and every foot as on a foothold, and a limb
whose grip broke reaches for the wall again as in the paper.
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

from wallclimb.climbing.strategy import Strategy
from wallclimb.control.grip_distribution import EffectorLimit
from wallclimb.control.grip_load import GripLoad
from wallclimb.control.grip_strength import FOOT_BREAK_S, FOOT_TOLERANCE_BW, HAND_BREAK_S, foot_excess, hand_excess
from wallclimb.control.support import SupportGains
from wallclimb.model.climber import GRAVITY_MPS2, ClimberModel, EffectorIndex
from wallclimb.routes.geometry import WallFrame
from wallclimb.routes.route import DEFAULT_KINDS
from wallclimb.simulation.controller import ClimbController


class GripLimitedController(ClimbController):
    """:class:`ClimbController` whose grips hold only what they can (see the module docstring)."""

    foot_ledge_rows = False
    """Whether the effort solve asks a holding foot only to push, within its ledge's friction. Route
    mode (a foot on a real foothold) sets it. On the free wall it is off: measured on 30 s crosswise
    with ``--grip-limits``, the request alone did not make the real grip push, and the feet came off
    ten times as often (docs/effort.md); in route mode it halved the grip breaks."""

    def __init__(
        self,
        climber: ClimberModel,
        data: mujoco.MjData,
        strategy: Strategy,
        frame: WallFrame,
        support_gains: SupportGains | None = None,
    ) -> None:
        super().__init__(climber, data, strategy, support_gains=support_gains)
        self.frame = frame
        neff = len(climber.effectors)
        self.weight_n = climber.total_mass_kg * GRAVITY_MPS2
        self.load = GripLoad(climber)
        self._last_t = float(data.time)
        self._over_s = np.zeros(neff)
        self.max_overload_s = np.zeros(neff)
        """Longest stretch each effector's load stayed over its limit (s)."""
        """Largest grip constraint force on each effector (N)."""
        self.grip_breaks = [0] * neff
        self.slips = [0] * neff
        """Times each foot slid and settled again (friction exceeded, still on its hold)."""

    # ------------------------------------------------------------------ hooks
    def _limits(self, i: int) -> tuple[float, float] | None:
        """``(hand pull limit N, friction)`` of what effector ``i`` holds (``None``: not judged).

        The free wall: a hand holds as on a jug, a foot as on a foothold (the default kinds).
        """
        kind = DEFAULT_KINDS["jug" if self.climber.effectors[i].name.endswith("hand") else "foot"]
        return kind.hand_pull_bw * self.weight_n, kind.friction

    def _still_on_hold(self, i: int) -> bool:
        """Whether a sliding foot is still on its hold (the free wall: anywhere is a hold)."""
        return True

    def _after_break(self, i: int, e: EffectorIndex, t_s: float) -> None:
        """What the limb reaches for after its grip broke (the free wall: the nearest wall point)."""

    def _grips_changed(self) -> None:
        """Give the effort solve each grip's strength before it takes the new layout.

        A hand is asked at most ``hold_margin`` of its hold's pull; with :attr:`foot_ledge_rows` a foot
        only pushes on its ledge, within ``hold_margin`` of the hold's friction
        (:mod:`wallclimb.control.grip_distribution`).
        """
        margin = self.support.gains.hold_margin
        holds: list[EffectorLimit | None] = []
        for i, e in enumerate(self.climber.effectors):
            limits = self._limits(i) if self.holding[i] else None
            if limits is None:
                holds.append(None)
            elif e.name.endswith("hand"):
                holds.append(EffectorLimit(cap_n=margin * limits[0]))
            elif self.foot_ledge_rows:
                holds.append(EffectorLimit(ledge_friction=margin * limits[1]))
            else:
                holds.append(None)
        self.support.set_limits(holds, self.frame.normal, self.frame.up)
        super()._grips_changed()

    # ------------------------------------------------------------------- tick
    def tick(self) -> None:
        """Judge every grip's load (breaking the over-loaded ones), then the ordinary tick."""
        t = float(self.data.time)
        dt = t - self._last_t
        self._last_t = t
        if self.holding.any():
            self._judge_grips(t, dt)
        super().tick()

    def _judge_grips(self, t_s: float, dt_s: float) -> None:
        self.load.update(self.data)
        normal, up = self.frame.normal, self.frame.up
        tol = FOOT_TOLERANCE_BW * self.weight_n
        for i, e in enumerate(self.climber.effectors):
            if not self.holding[i]:
                continue
            grip = self.load.grip_n[i]
            limits = self._limits(i)
            if limits is None:
                continue
            pull_n, friction = limits
            force = grip + self.load.contact_n[i]
            if e.name.endswith("hand"):
                excess = hand_excess(force, normal, pull_n, friction)
                slip, limit_s = 0.0, HAND_BREAK_S
            else:
                excess, slip = foot_excess(force, normal, up, friction, tol)
                limit_s = FOOT_BREAK_S
            if excess <= 0.0 and slip <= 0.0:
                self._over_s[i] = 0.0
                continue
            self._over_s[i] += dt_s
            self.max_overload_s[i] = max(self.max_overload_s[i], self._over_s[i])
            if self._over_s[i] <= limit_s:
                continue
            if excess > 0.0 or not self._still_on_hold(i):
                self._break(i, e, t_s)
            else:  # a foot sliding on its hold: it settles where it is now (stick-slip friction)
                self.grips.hold(self.data, e)
                self._grips_changed()
                self._over_s[i] = 0.0
                self.slips[i] += 1

    def _break(self, i: int, e: EffectorIndex, t_s: float) -> None:
        """The grip of effector ``i`` breaks: let go and enter Gave-Up, which reaches again."""
        self.grips.release(self.data, e)
        self.holding[i] = False
        self._grips_changed()
        self.grip_breaks[i] += 1
        fsm = self.fsms[i]
        events = fsm.let_go(t_s)
        self._after_break(i, e, t_s)
        self._on_enter(i, e, fsm.state)
        self.state_codes[i] = int(fsm.state)
        for ev in ["grip_broke", *events]:
            self.manager.notify(f"{e.name}:{ev}", t_s)
            self.events.append((t_s, e.name, ev))
        self._reaching = [k for k, f in enumerate(self.fsms) if f.state.is_reaching]
        self.hot.set_reaching(self._reaching)

    def grip_summary(self) -> dict[str, Any]:
        """The grip-strength keys of ``summary.json``."""
        names = [e.name for e in self.climber.effectors]
        return {
            "grip_limits": True,
            "grip_breaks": dict(zip(names, self.grip_breaks, strict=True)),
            "foot_slips": dict(zip(names, self.slips, strict=True)),
            "max_overload_s": dict(zip(names, map(float, self.max_overload_s), strict=True)),
        }
