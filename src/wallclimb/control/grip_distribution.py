"""Effort-optimal grip-load distribution: the grip forces that carry the body at the least joint effort.

The grip support (:mod:`wallclimb.control.support`) asks the holding grips for forces :math:`f_k`
(wall on effector, world frame, one per gripping point: a hand's one, a foot's toe and heel) whose
sum gives the body its desired wrench :math:`b` (carry the weight, keep the posture). Many force
sets do that with three or four grips; the paper's controller does not say which. We take the
one whose feed-forward joint torques are the smallest *relative to each joint's strength*,

.. math::

    \\min_f \\; \\alpha \\sum_i \\Big(\\frac{\\tau_{g,i} - \\sum_k g_{ik} \\cdot f_k}{\\bar\\tau_i}\\Big)^2
    + \\sum_r \\Big(\\frac{\\pi_r}{s_r}\\Big)^2 (A f - b)_r^2 + \\sum_k \\frac{\\rho}{w_k (M g)^2} |f_k|^2
    \\quad \\text{s.t.} \\quad C f \\le d

with :math:`\\tau_g` the gravity compensation, :math:`g_{ik} = a_i \\times (p_k - q_i)` the
Jacobian-transpose row of DOF :math:`i` (axis :math:`a_i` through :math:`q_i`) for point :math:`k`
(zero off the point's support path), so that :math:`\\tau = \\tau_g - \\sum_k g_{ik} \\cdot f_k` is the
joint torque of gravity compensation plus the grips' reaction; :math:`A f = [\\sum f_k;
\\sum (p_k - c) \\times f_k]` the wrench about the centre of mass :math:`c`, weighted by priority
:math:`\\pi_r` over scale :math:`s_r` (:math:`M g` for forces, :math:`M g \\cdot 1` m for moments:
vertical support first, then posture, so whatever the limits do not allow is dropped in the
least-squares sense, posture before support); :math:`\\rho` a small Tikhonov term, divided by the
point's weight :math:`w_k` of the least-norm distribution (a foot's points :attr:`leg_weight` / 2, a
hand's 1). :math:`\\alpha` weighs effort against that term (``SupportGains.effort_weight`` with three
or four grips, ``two_grip_effort_weight`` with two; both 1 by default, 0 gives the paper-style
weighted least-norm distribution within the limits).

The inequalities :math:`C f \\le d` act on an effector's total :math:`F_e = \\sum_{k \\in e} f_k`:

- a foot on a ledge (route mode, ``--grip-limits``): it only pushes, :math:`F \\cdot \\hat n \\ge 0`, may
  be pushed down only within friction, :math:`-F \\cdot \\hat u \\le \\mu' F \\cdot \\hat n`, and sideways
  within friction, :math:`|F \\cdot \\hat y| \\le \\mu' (F \\cdot \\hat n + F \\cdot \\hat u)` (the ledge model of
  :mod:`wallclimb.control.grip_strength`, with :math:`\\mu' = ` margin :math:`\\times \\mu`);
- a magnitude cap :math:`|F_e| \\le F_{max,e}` (a hand's hold strength times a margin, and issue
  13's human caps on the free wall), by cutting planes: after a solve, every effector over its cap
  gets the row :math:`\\hat F_e \\cdot F_e \\le F_{max,e}` (:math:`\\hat F_e` its current direction) and the
  solve goes on, at most :data:`MAX_CUTS` rounds.

Solution: with :math:`H f^* = r` the unconstrained optimum (Cholesky), the dual
:math:`\\min_{\\lambda \\ge 0} \\tfrac12 \\lambda^T C H^{-1} C^T \\lambda - \\lambda^T (C f^* - d)` by a dual
active set (:func:`_active_set`: exact, unlike projected Gauss-Seidel, which stalls when the rows
of two feet oppose each other through the wrench rows), :math:`f = f^* - H^{-1} C^T \\lambda`.
The solve runs in the C kernel (``_hotpath.c``, ``wc_distribute``); this module holds the rows and
weights it is given. ``tests/oracles/grip_distribution.py`` is a readable numpy version that the
tests check against the kernel and the KKT conditions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

MAX_CUTS = 6
"""Cutting-plane rounds of the magnitude caps."""
MAX_STEPS = 64
"""Rows the active set may take in, per round, at most."""
TOLERANCE_BW = 1e-9
"""A row violated by less than this (body weights) counts as met."""
RIDGE = 1e-12
"""Relative ridge of the active rows' dual matrix (rows that depend on each other stay solvable)."""
CUT_TOLERANCE = 1e-9
"""Relative excess over a cap that earns a cut."""
MOMENT_ARM_M = 1.0
""":math:`s_r` of the moment rows is :math:`M g` times this."""


@dataclass(frozen=True)
class EffectorLimit:
    """What one holding effector's grip may be asked to carry (see the module docstring)."""

    cap_n: float = math.inf
    """Largest force magnitude, N (inf: none)."""
    ledge_friction: float | None = None
    """Friction of a foot's ledge (None: no one-sided ledge rows)."""


def effector_rows(
    limit: EffectorLimit, normal: np.ndarray, up: np.ndarray, lateral: np.ndarray
) -> list[tuple[np.ndarray, float]]:
    """The linear rows ``(direction, bound)``, ``direction . F_e <= bound``, of one effector."""
    rows: list[tuple[np.ndarray, float]] = []
    mu = limit.ledge_friction
    if mu is not None:
        rows.append((-normal, 0.0))
        rows.append((-up - mu * normal, 0.0))
        rows.append((lateral - mu * (normal + up), 0.0))
        rows.append((-lateral - mu * (normal + up), 0.0))
    return rows


def wrench_weights(
    weight_n: float, support_priority: float, posture_priority: float, moment_priority: float
) -> np.ndarray:
    """:math:`(\\pi_r / s_r)^2` of the six wrench rows (x, y, z force; x, y, z moment)."""
    force, moment = 1.0 / weight_n, 1.0 / (weight_n * MOMENT_ARM_M)
    return np.array(
        [
            (posture_priority * force) ** 2,
            (posture_priority * force) ** 2,
            (support_priority * force) ** 2,
            (moment_priority * moment) ** 2,
            (moment_priority * moment) ** 2,
            (moment_priority * moment) ** 2,
        ]
    )
