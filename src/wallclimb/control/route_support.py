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

Only a route uses this (:class:`~wallclimb.control.holds.RouteHolds`); the free wall's support is
unchanged.
"""

from __future__ import annotations

import mujoco
import numpy as np

from wallclimb.control.hotpath import HotPath
from wallclimb.control.support import GripSupport

PULL_TOLERANCE_BW = 0.0
"""A foot is dropped from the split when it is asked to pull by more than this (body weights)."""


class OneSidedFeet:
    """Chooses, each tick, which holding effectors the least-norm split may ask for force."""

    def __init__(self, support: GripSupport, hot: HotPath, is_foot: list[bool], weight_n: float) -> None:
        self._support = support
        self._hot = hot
        self._is_foot = is_foot
        self._tolerance_n = PULL_TOLERANCE_BW * weight_n
        self._root_body = support._c.root_body
        self.dropped_ticks = np.zeros(len(is_foot), dtype=np.int64)
        """Ticks each foot was left out of the split because it would have pulled."""
        self.com_velocity_fresh = False
        """Whether the latest :meth:`active` computed the desired wrench (and with it ``mj_subtreeVel``)."""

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
        would come off its ledge, :math:`-F_n > \\mu F_u^+` (:func:`~wallclimb.control.grip_strength.foot_excess`).
        """
        key = holding
        s = self._support
        self.com_velocity_fresh = False
        b: int | None = None
        com = 0
        for _ in range(2):
            if sum(key) <= 1:
                return key
            layout = s.layout(key)
            if layout is None:
                return key
            if b is None:
                b = self._hot.update_wrench()  # calls mj_subtreeVel
                self.com_velocity_fresh = True
                com = data.subtree_com[self._root_body].ctypes.data
            forces = layout.forces_at(com, b).tolist()
            pulling = []
            for i, _, first, count in layout.groups:
                if not self._is_foot[i]:
                    continue
                fn = fu = 0.0
                for k in range(first, first + count):
                    fx, fy, fz = forces[k]
                    fn += fx * normal[0] + fy * normal[1] + fz * normal[2]
                    if up is not None:
                        fu += fx * up[0] + fy * up[1] + fz * up[2]
                ledge = 0.0 if friction is None else friction[i] * max(0.0, fu)
                if -fn - ledge > self._tolerance_n:
                    pulling.append(i)
            if not pulling:
                return key
            new = list(key)
            for i in pulling:
                new[i] = False
                self.dropped_ticks[i] += 1
            if not any(new):
                return key
            key = tuple(new)
        return key
