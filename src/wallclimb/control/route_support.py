"""Route mode's grip support with one-sided feet: an active set on the weighted least-norm split.

The least-norm split of :mod:`wallclimb.control.support` asks every holding effector for the force
:math:`f_e = w_e (y_f + y_m \\times r_e)` that gives the body its desired wrench :math:`b`; it does not
know that a foot on a foothold only pushes. When the centre of mass is farther from the face than its
target, or the trunk pitches, it asks a foot to *pull* (:math:`f_e \\cdot \\hat n < 0`, with
:math:`\\hat n` the face's outward normal; :math:`f_e` is the wall's force on the effector): the leg's
support torques then pull the foot off its hold, which the grip rules (a foot never pulls) break.

The active set: solve with every holding effector; drop each foot whose total force (toe plus heel)
would pull it off its ledge, :math:`-F_n - \\mu F_u^+ >` :data:`PULL_TOLERANCE_BW` body weights
(the foot rule of grip strength, :func:`~wallclimb.control.grip_strength.foot_excess`: a ledge pushed up by
:math:`F_u` holds a pull off the face up to :math:`\\mu F_u` by friction), and solve again
with the others, until no remaining foot pulls (at most two rounds: there are two feet). A dropped
foot is asked for no force at all (with no push on the face it has no friction to carry a load
along it either); it still holds its grip, whose real load MuJoCo's constraint decides. At least
one effector is always kept.

The active set is one law of the C kernel (``wc_one_sided_key``): :meth:`OneSidedFeet.active` calls it at a
tick Python runs, and the stepping loop calls it after each step, handing the tick to Python when the
pattern would change (a new layout for the split). The layouts of the holding pattern less any of its
feet are given to it whenever the grips change.

Only a route uses this (:class:`~wallclimb.control.holds.RouteHolds`); the free wall's support is
unchanged.
"""

from __future__ import annotations

import ctypes

import mujoco
import numpy as np

from wallclimb.control.hotpath import HotPath
from wallclimb.control.kernel import OneSidedState, library, ptr
from wallclimb.control.support import GripSupport

PULL_TOLERANCE_BW = 0.0
"""A foot is dropped from the split when it is asked to pull by more than this (body weights)."""
_KEYS = 16  # WC_KEYS: holding patterns of four effectors
_POINTS = 8  # WC_LAYOUT_POINTS


def key_bits(key: tuple[bool, ...]) -> int:
    """A holding pattern as the kernel's bit mask (bit ``i``: effector ``i`` holds)."""
    return sum(1 << i for i, held in enumerate(key) if held)


class OneSidedFeet:
    """Chooses, each tick, which holding effectors the least-norm split may ask for force."""

    def __init__(self, support: GripSupport, hot: HotPath, is_foot: list[bool], weight_n: float) -> None:
        self._support = support
        self._hot = hot
        self._is_foot = is_foot
        n = len(is_foot)
        self.dropped_ticks = np.zeros(n, dtype=np.int64)
        """Ticks each foot was left out of the split because it would have pulled."""
        self.normal = np.array([-1.0, 0.0, 0.0])
        self.up = np.array([0.0, 0.0, 1.0])
        self.friction = np.zeros(n)
        """Each effector's hold friction (set with :meth:`active`, or by the stepping loop's arming)."""
        self._npoints = np.zeros(_KEYS, dtype=np.int32)
        self._points = np.zeros((_KEYS, _POINTS, 3))
        self._weights = np.zeros((_KEYS, _POINTS))
        self._point_effector = np.zeros((_KEYS, _POINTS), dtype=np.int32)
        self._centroid = np.zeros((_KEYS, 3))
        self._inverse = np.zeros((_KEYS, 6))
        self._sum_weights = np.ones(_KEYS)
        self._is_foot_arr = np.array(is_foot, dtype=np.int32)
        self._pulled = np.zeros(n, dtype=np.int32)
        o = OneSidedState()
        o.neff = n
        o.tolerance_n = PULL_TOLERANCE_BW * weight_n
        for field, arr in (
            ("is_foot", self._is_foot_arr),
            ("normal", self.normal),
            ("up", self.up),
            ("friction", self.friction),
            ("npoints", self._npoints),
            ("points", self._points),
            ("weights", self._weights),
            ("point_effector", self._point_effector),
            ("centroid", self._centroid),
            ("inverse", self._inverse),
            ("sum_weights", self._sum_weights),
            ("pulled", self._pulled),
            ("dropped_ticks", self.dropped_ticks),
        ):
            setattr(o, field, ptr(arr))
        self._o = o
        self._ref = ctypes.byref(o)
        lib = library()
        self._key_fn, self._commit = lib.wc_one_sided_key, lib.wc_one_sided_commit
        self._layouts_of: tuple[bool, ...] | None = None
        self.com_velocity_fresh = False
        """Whether the latest :meth:`active` computed the desired wrench (and with it ``mj_subtreeVel``)."""

    @property
    def address(self) -> int:
        """The address of the C struct, for the stepping loop (:mod:`wallclimb.simulation.stepping`)."""
        return ctypes.addressof(self._o)

    def grips_changed(self) -> None:
        """The gripping points moved: take the layouts again before the next split."""
        self._layouts_of = None

    def take_layouts(self, holding: tuple[bool, ...]) -> None:
        """Give the kernel the layouts of ``holding`` less any of its feet (once per set of grips)."""
        if self._layouts_of == holding:
            return
        self._npoints[:] = 0
        feet = [i for i, held in enumerate(holding) if held and self._is_foot[i]]
        for drop in range(1 << len(feet)):
            key = list(holding)
            for k, i in enumerate(feet):
                if drop >> k & 1:
                    key[i] = False
            if not any(key):
                continue
            layout = self._support.layout(tuple(key))
            if layout is None:
                continue
            slot, n = key_bits(tuple(key)), len(layout.points)
            self._points[slot, :n] = layout.points
            self._weights[slot, :n] = layout.weights
            self._point_effector[slot, :n] = layout.point_effector
            self._centroid[slot] = layout.centroid
            self._inverse[slot] = layout.inverse
            self._sum_weights[slot] = layout.sw
            self._npoints[slot] = n
        self._layouts_of = holding

    def set_frame(self, normal: np.ndarray, up: np.ndarray | None, friction: list[float] | None) -> None:
        """The face's axes and each effector's hold friction (``up`` ``None``: no ledge; ``friction`` ``None``: 0)."""
        self.normal[:] = normal
        self.up[:] = 0.0 if up is None else up
        self.friction[:] = 0.0 if friction is None else friction

    def active(
        self,
        data: mujoco.MjData,
        holding: tuple[bool, ...],
        normal: np.ndarray,
        up: np.ndarray | None = None,
        friction: list[float] | None = None,
    ) -> tuple[bool, ...]:
        """The holding pattern the split should use now: ``holding`` less the feet that would pull.

        With ``up`` and ``friction`` (each effector's hold), a foot counts as pulling only when it
        would come off its ledge, :math:`-F_n > \\mu F_u^+`.
        """
        self.set_frame(normal, up, friction)
        self.take_layouts(holding)
        key = int(self._key_fn(self._ref, self._hot.control_address, key_bits(holding)))
        self._commit(self._ref)
        self.com_velocity_fresh = bool(self._o.wrench_fresh)
        return tuple(bool(key >> i & 1) for i in range(len(holding)))
