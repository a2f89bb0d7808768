"""Grip strength on a hold: how much a hand can pull, and why a foot cannot pull at all.

The wall's force on a holding effector is its grip force plus its wall contact force
(:mod:`wallclimb.control.grip_load`), :math:`F`. In the wall's frame (outward normal :math:`\\hat n`,
up the face :math:`\\hat u`) split it into the normal part :math:`F_n = F \\cdot \\hat n` (> 0: the
hold pushes the effector out, i.e. the effector presses on it; < 0: the hold pulls it in) and the
part along the face :math:`F_t = F - F_n \\hat n`.

- **Hand** on a hold of pull strength :math:`P = ` ``hand_pull_bw`` :math:`\\cdot m g` and friction
  :math:`\\mu`: the hold carries a pull up to :math:`P`, and pressing on it adds friction:

  .. math:: \\sqrt{|F_t|^2 + \\max(0, -F_n)^2} \\le P + \\mu \\max(0, F_n)

- **Foot**: a foothold is a ledge: its top pushes the foot up the face (:math:`F_u = F_t \\cdot \\hat u`),
  the face pushes it out (:math:`F_n`), and each surface holds by friction in its own plane. It never
  pulls: the foot comes off when it is pulled from the face by more than the ledge's friction holds,
  and slides when pushed down or sideways by more than friction holds,

  .. math:: \\text{off: } -F_n > \\mu F_u^+ + \\epsilon

  .. math:: \\text{slide: } -F_u > \\mu F_n^+ + \\epsilon \\quad\\text{or}\\quad
            |F_t \\cdot \\hat y| > \\mu (F_n^+ + F_u^+) + \\epsilon

  with a tolerance :math:`\\epsilon` = :data:`FOOT_TOLERANCE_BW` :math:`m g` for the solver's noise.

Both conditions are one law of the C kernel (``wc_grip_judge``, :mod:`wallclimb.control.grip_load`).
A hand grip whose condition fails for longer than :data:`HAND_BREAK_S` breaks. A foot pulled off
for longer than :data:`FOOT_BREAK_S` comes off (breaks); a foot that slides for that long settles
where it is now (its grip moves with it), and breaks once it has slid out of the hold's capture
radius (stick-slip friction).

:class:`GripStrength` is the controller's grip-strength part (:class:`~wallclimb.control.controller.ClimbController`
``grip_strength=True``; without it grips hold whatever they are asked). Every tick, before the
state machines, it judges each grip's load (:mod:`wallclimb.control.grip_load`) against what the
controller's hold policy says the effector holds (:meth:`~wallclimb.control.holds.HoldPolicy.limits`):

- a hand's load over its hold's limit for longer than :data:`HAND_BREAK_S` breaks its grip;
- a foot pulled off for longer than :data:`FOOT_BREAK_S` comes off (breaks). The foot is judged as a
  whole (the sum over toe and heel): the couple between its toe and heel, by which the model's foot
  bears on its sole and resists pitching, is not limited (judged point by point, the paper's
  controller cannot even hold its start pose: it relies on that couple);
- a foot whose load along the face exceeds the ledge and friction for that long slides: its grip
  settles where the foot is now (the hold policy's :meth:`~wallclimb.control.holds.HoldPolicy.still_on_hold`
  decides whether it is still on its hold; if not, the grip breaks).

The over-load clock of an effector restarts from zero only once its load is within the limit: it
stops while the effector holds nothing, so a hand that breaks its grip and at once takes another it
cannot hold either lets go again at once (it cannot hang on by grabbing again and again). A broken
grip sends the limb to Gave-Up (``grip_broke`` and ``gave_up`` events), which reaches again.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from wallclimb.control.grip_distribution import EffectorLimit
from wallclimb.control.grip_load import GripLoad
from wallclimb.model.climber import GRAVITY_MPS2

if TYPE_CHECKING:
    from wallclimb.control.controller import ClimbController
    from wallclimb.control.grip_windows import GripForceWindows

HAND_BREAK_S = 0.1
"""A hand's sustained over-load breaks its grip after this long."""
FOOT_BREAK_S = 0.1
"""A foot pulled (or sliding) for longer than this comes off (or settles): a foot does not pull. The
same time as a hand's, so that the constraint solver's transients when a grip changes do not count."""
FOOT_TOLERANCE_BW = 0.02
"""Force (body weights) below which a foot's pull or slip counts as the solver's noise."""


class GripStrength:
    """Judges every grip's load each tick and breaks the over-loaded ones (see the module docstring)."""

    def __init__(self, controller: ClimbController) -> None:
        climber = controller.climber
        self._c = controller
        neff = len(climber.effectors)
        self.weight_n = climber.total_mass_kg * GRAVITY_MPS2
        self.load = GripLoad(climber)
        self.load.bind_holding(controller.holding)
        self.load.state.tolerance_n = FOOT_TOLERANCE_BW * self.weight_n
        self._is_hand = [e.name.endswith("hand") for e in climber.effectors]
        self.load.limit_s[:] = [HAND_BREAK_S if hand else FOOT_BREAK_S for hand in self._is_hand]
        self._last_t = float(controller.data.time)
        self.over_s = self.load.over_s
        """How long each effector's load has been over its limit without a break (s; 0: within it)."""
        self.max_overload_s = self.load.max_overload_s
        """Longest stretch each effector's load stayed over its limit (s)."""
        self.grip_breaks = [0] * neff
        self.slips = [0] * neff
        """Times each foot slid and settled again (friction exceeded, still on its hold)."""
        self.windows: GripForceWindows | None = None
        """Grip-force windows rated with the judge's load at every tick (a route's), or ``None``."""

    def limit_support(self) -> None:
        """Give the effort solve each grip's strength before it takes a new grip layout.

        A hand is asked at most ``hold_margin`` of its hold's pull; where the hold policy's
        ``foot_ledge_rows`` is set a foot only pushes on its ledge, within ``hold_margin`` of the hold's
        friction (:mod:`wallclimb.control.grip_distribution`).
        """
        c = self._c
        support, holds = c.support, c.holds
        margin = support.gains.hold_margin
        limits: list[EffectorLimit | None] = []
        for i, hand in enumerate(self._is_hand):
            limit = holds.limits(i) if c.holding[i] else None
            if limit is None:
                limits.append(None)
            elif hand:
                limits.append(EffectorLimit(cap_n=margin * limit[0]))
            elif holds.foot_ledge_rows:
                limits.append(EffectorLimit(ledge_friction=margin * limit[1]))
            else:
                limits.append(None)
        support.set_limits(limits, holds.frame.normal, holds.frame.up)

    def sync_limits(self) -> None:
        """Give the kernel's judge each effector's limit now (what the hold policy says it holds)."""
        load, holds = self.load, self._c.holds
        load.normal[:] = holds.frame.normal
        load.up[:] = holds.frame.up
        for i in range(len(self._is_hand)):
            limit = holds.limits(i)
            load.judged[i] = limit is not None
            if limit is not None:
                load.pull_n[i], load.friction[i] = limit

    def resume(self, previous_tick_s: float) -> None:
        """The stepping loop ran plain ticks, every grip within its limit, up to the tick at ``previous_tick_s``:
        the next :meth:`judge` times from there (a plain tick only sets the clocks, all zero, to zero)."""
        self._last_t = previous_tick_s

    def judge(self, t_s: float) -> None:
        """Judge every grip's load now (breaking the over-loaded ones, settling the sliding feet)."""
        dt_s = t_s - self._last_t
        self._last_t = t_s
        c = self._c
        holding = bool(c.holding.any())
        load = self.load
        if holding:
            self.sync_limits()
            load.judge(c.data)
        if self.windows is not None:  # the step's forces, with the grips it ran with
            self.windows.tick()
        if not holding:
            return
        holds = c.holds
        due = load.clock(dt_s)
        for i in range(len(self._is_hand)):
            if not due >> i & 1:
                continue
            if load.excess[i] > 0.0 or not holds.still_on_hold(i):
                self.grip_breaks[i] += 1
                c.break_grip(i, t_s)
            else:  # a foot sliding on its hold: it settles where it is now (stick-slip friction)
                c.regrip(i)
                self.over_s[i] = 0.0
                self.slips[i] += 1

    def summary(self) -> dict[str, Any]:
        """The grip-strength keys of ``summary.json``."""
        names = [e.name for e in self._c.climber.effectors]
        return {
            "grip_limits": True,
            "grip_breaks": dict(zip(names, self.grip_breaks, strict=True)),
            "foot_slips": dict(zip(names, self.slips, strict=True)),
            "max_overload_s": dict(zip(names, map(float, self.max_overload_s), strict=True)),
        }
