"""Moving's minimum-jerk ramp: the PD targets go smoothly from the pose a limb had to its holding pose.

The paper's Moving state steps a limb's PD target to the holding pose; the whole pose error then
drives the joints at once (often at their strength limit) and jolts the grips (docs/effort.md measures
the grip forces peaking within 0.05 s of a limb entering Moving). With a strategy's ``move_ramp``
:math:`T > 0` the target follows the minimum-jerk profile

.. math:: s(\\tau) = 10\\tau^3 - 15\\tau^4 + 6\\tau^5, \\qquad \\tau = \\min(1, (t - t_0) / T)

(zero velocity and acceleration at both ends): hinge targets :math:`q_0 + s (q_1 - q_0)`, ball-joint
targets along the great circle, :math:`\\mathrm{slerp}(q_0, q_1, s)`.
"""

from __future__ import annotations

import ctypes
import math
from dataclasses import dataclass

import numpy as np

from wallclimb.control.kernel import RampState, library
from wallclimb.control.pd import PdTargets


class HotRamp:
    """One limb's ramp of PD targets, written by the C hot path (``wc_ramp_at`` in ``control/_hotpath.c``).

    :class:`MoveRamp` holds the ramp; this binds its constants and
    the targets of one :class:`PdTargets` (``angle``, ``quat``) once, so that a tick is one C call:
    :math:`\\tau` and :math:`s(\\tau)`, hinge targets :math:`q_0 + s (q_1 - q_0)` and ball targets
    :math:`\\mathrm{slerp}(q_a, q_b, s)` (``tests/oracles/move_ramp.py`` is the same in numpy). The control
    tick advances it in C (:meth:`~wallclimb.control.hotpath.HotPath.set_ramp`).
    """

    def __init__(
        self,
        pd: PdTargets,
        hinges: np.ndarray,
        start_rad: np.ndarray,
        span_rad: np.ndarray,
        balls: list[int],
        arcs: list[tuple[np.ndarray, np.ndarray, float, float]],
        t0_s: float,
        length_s: float,
        profile: int,
    ) -> None:
        self._fn = library().wc_ramp_at
        nb = len(balls)
        self._keep: list[np.ndarray] = [
            np.ascontiguousarray(hinges, dtype=np.int32),
            np.ascontiguousarray(start_rad, dtype=np.float64),
            np.ascontiguousarray(span_rad, dtype=np.float64),
            np.ascontiguousarray(balls, dtype=np.int32),
            np.ascontiguousarray([a[0] for a in arcs], dtype=np.float64).reshape(nb, 4),
            np.ascontiguousarray([a[1] for a in arcs], dtype=np.float64).reshape(nb, 4),
            np.ascontiguousarray([a[2] for a in arcs], dtype=np.float64),
            np.ascontiguousarray([a[3] for a in arcs], dtype=np.float64),
        ]
        r = RampState()
        r.nhinge = len(self._keep[0])
        r.nball = nb
        for name, arr in zip(("hinges", "start", "span", "balls", "qa", "qb", "th", "sin_th"), self._keep, strict=True):
            setattr(r, name, arr.ctypes.data)
        r.angle = pd.angle.ctypes.data
        r.quat = pd.quat.ctypes.data
        r.t0, r.length, r.profile = t0_s, length_s, profile
        self.pd = pd
        """The targets written (the hot path's own ``PdTargets``: its arrays are never reallocated)."""
        self._r = r
        self._ref = ctypes.byref(r)

    @property
    def address(self) -> int:
        """The address of the C struct (``wc_ramp*``)."""
        return ctypes.addressof(self._r)

    def advance(self, t_s: float) -> bool:
        """Write the targets of time ``t_s`` into :attr:`pd`; ``True`` once the ramp has arrived."""
        return bool(self._fn(self._ref, t_s))


MINIMUM_JERK = 0
""":math:`s(\\tau) = 10\\tau^3 - 15\\tau^4 + 6\\tau^5` (the strategies' ``move_ramp`` and ``swing_ramp``;
``WC_MINIMUM_JERK`` in the kernel)."""
LINEAR = 1
""":math:`s(\\tau) = \\tau`: route mode's ramp (:mod:`wallclimb.control.holds`; ``WC_LINEAR``)."""


@dataclass
class MoveRamp:
    """One limb's ramp: start time and length, hinge actuators with start / goal angles, ball joints
    (indices into :attr:`PdTargets.quat`) with start / goal quaternions."""

    t0_s: float
    length_s: float
    hinges: np.ndarray
    start_rad: np.ndarray
    goal_rad: np.ndarray
    balls: list[int]
    start_quat: list[np.ndarray]
    goal_quat: list[np.ndarray]
    profile: int = MINIMUM_JERK
    """:math:`s(\\tau)`: :data:`MINIMUM_JERK` (the strategies' ``move_ramp``) or :data:`LINEAR` (route mode)."""

    def __post_init__(self) -> None:
        self._span_rad = self.goal_rad - self.start_rad
        # slerp's constants per ball joint: the goal on the start's hemisphere and the angle between
        self._arcs = []
        for qa, qb in zip(self.start_quat, self.goal_quat, strict=True):
            d = float(qa @ qb)
            if d < 0.0:
                qb, d = -qb, -d
            th = math.acos(d) if d <= 0.9995 else 0.0  # above: nearly the same orientation
            self._arcs.append((qa, qb, th, math.sin(th)))
        self._hot: HotRamp | None = None

    def advance(self, pd: PdTargets, t_s: float) -> bool:
        """Write the targets of time ``t_s`` into ``pd``; ``True`` once the ramp has arrived.

        One call into the C hot path (:class:`HotRamp`, bound to ``pd`` on
        the first call); ``tests/oracles/move_ramp.py`` is the same in numpy.
        """
        return self.bind(pd).advance(t_s)

    def bind(self, pd: PdTargets) -> HotRamp:
        """The ramp's C struct, writing into ``pd`` (made on the first call)."""
        hot = self._hot
        if hot is None or hot.pd is not pd:
            hot = self._hot = HotRamp(
                pd,
                self.hinges,
                self.start_rad,
                self._span_rad,
                self.balls,
                self._arcs,
                self.t0_s,
                self.length_s,
                self.profile,
            )
        return hot
