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
This module is the reference; the C hot path (``_hotpath.c``, ``wc_distribute``) does the same,
and the tests check both and the KKT conditions.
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


def wrench_matrix(points: np.ndarray, com: np.ndarray) -> np.ndarray:
    """:math:`A` (6, 3 n): the force and the moment about ``com`` of point forces at ``points``."""
    n = len(points)
    a = np.zeros((6, 3 * n))
    for k, p in enumerate(points):
        rx, ry, rz = p - com
        a[0:3, 3 * k : 3 * k + 3] = np.eye(3)
        a[3:6, 3 * k : 3 * k + 3] = [[0.0, -rz, ry], [rz, 0.0, -rx], [-ry, rx, 0.0]]
    return a


def solve(
    jac_t: np.ndarray,
    tau_g: np.ndarray,
    inv_limit: np.ndarray,
    a: np.ndarray,
    b: np.ndarray,
    w_wrench: np.ndarray,
    reg: float,
    point_weights: np.ndarray,
    effort_weight: float,
    rows: list[tuple[int, np.ndarray, float]],
    point_effector: np.ndarray,
    caps: np.ndarray,
    weight_n: float,
) -> np.ndarray:
    """The optimal point forces ``f`` (n, 3) of the module docstring's problem.

    Args:
        jac_t: (nu, 3 n) :math:`g_{ik}` laid out per point: ``tau = tau_g - jac_t @ f.ravel()``.
        tau_g: (nu,) gravity compensation.
        inv_limit: (nu,) :math:`1 / \\bar\\tau_i`.
        a: (6, 3 n) :func:`wrench_matrix`.
        b: (6,) desired wrench.
        w_wrench: (6,) :func:`wrench_weights`.
        reg: :math:`\\rho / (M g)^2`.
        point_weights: (n,) :math:`w_k`: point :math:`k`'s Tikhonov term is :math:`\\rho / w_k`.
        effort_weight: :math:`\\alpha`, the weight of the effort term.
        rows: ``(effector, direction, bound)`` linear rows on effector totals.
        point_effector: (n,) effector of each point.
        caps: per effector, magnitude cap (N, inf: none).
        weight_n: :math:`M g` (scales the tolerance).
    """
    n = 3 * len(point_effector)
    w = inv_limit * inv_limit
    h = effort_weight * (jac_t.T @ (w[:, None] * jac_t)) + a.T @ (w_wrench[:, None] * a)
    h += np.diag(np.repeat(reg / np.asarray(point_weights, dtype=float), 3))
    r = effort_weight * (jac_t.T @ (w * tau_g)) + a.T @ (w_wrench * b)
    chol = np.linalg.cholesky(h)

    def h_solve(v: np.ndarray) -> np.ndarray:
        return np.linalg.solve(chol.T, np.linalg.solve(chol, v))

    f = h_solve(r)
    dirs: list[np.ndarray] = []
    bounds: list[float] = []
    vs: list[np.ndarray] = []

    def add(e: int, direction: np.ndarray, bound: float) -> None:
        c = np.zeros(n)
        for k in np.flatnonzero(point_effector == e):
            c[3 * k : 3 * k + 3] = direction
        dirs.append(c)
        bounds.append(bound)
        vs.append(h_solve(c))

    for e, direction, bound in rows:
        add(e, direction, bound)
    tol = TOLERANCE_BW * weight_n
    f0 = f
    active: list[int] = []
    for cut_round in range(MAX_CUTS + 1):
        f = _active_set(f0, dirs, bounds, vs, active, tol)
        if cut_round == MAX_CUTS:
            break
        added = False
        per_point = f.reshape(-1, 3)
        for e, cap in enumerate(caps):
            if not math.isfinite(cap):
                continue
            total = per_point[point_effector == e].sum(axis=0)
            mag = float(np.sqrt(total @ total))
            if mag > cap * (1.0 + CUT_TOLERANCE):
                add(e, total / mag, float(cap))
                added = True
        if not added:
            break
    return f.reshape(-1, 3)


def _active_set(
    f0: np.ndarray, dirs: list[np.ndarray], bounds: list[float], vs: list[np.ndarray], active: list[int], tol: float
) -> np.ndarray:
    """:math:`\\min \\tfrac12 f^T H f - r^T f` s.t. :math:`c_j \\cdot f \\le d_j`, from the unconstrained
    optimum ``f0`` (``vs[j]`` = :math:`H^{-1} c_j`), by a dual active set (updated in place).

    Each step adds the most violated row to the active set :math:`\\mathcal A`, solves
    :math:`(C_{\\mathcal A} H^{-1} C_{\\mathcal A}^T + \\epsilon I) \\lambda = C_{\\mathcal A} f_0 - d_{\\mathcal A}`
    (:data:`RIDGE` times the largest diagonal entry as :math:`\\epsilon`), drops the row of the most
    negative multiplier until all are :math:`\\ge 0`, and sets
    :math:`f = f_0 - \\sum_{\\mathcal A} \\lambda_j H^{-1} c_j`.
    It stops when no row is violated by more than ``tol`` (or after :data:`MAX_STEPS` steps).
    """
    f = f0 - _multipliers_times(f0, dirs, bounds, vs, active)
    for _ in range(MAX_STEPS):
        worst, worst_j = tol, -1
        for j in range(len(dirs)):
            if j in active:
                continue
            viol = float(dirs[j] @ f) - bounds[j]
            if viol > worst:
                worst, worst_j = viol, j
        if worst_j < 0:
            break
        active.append(worst_j)
        f = f0 - _multipliers_times(f0, dirs, bounds, vs, active)
    return f


def _multipliers_times(
    f0: np.ndarray, dirs: list[np.ndarray], bounds: list[float], vs: list[np.ndarray], active: list[int]
) -> np.ndarray:
    """:math:`\\sum_{\\mathcal A} \\lambda_j H^{-1} c_j` with :math:`\\lambda \\ge 0` (rows of negative
    multipliers leave ``active``, most negative first)."""
    while active:
        q = np.array([[float(dirs[i] @ vs[j]) for j in active] for i in active])
        q += RIDGE * float(np.max(np.diag(q))) * np.eye(len(active))
        rhs = np.array([float(dirs[i] @ f0) - bounds[i] for i in active])
        lam = np.linalg.solve(q, rhs)
        k = int(np.argmin(lam))
        if lam[k] >= 0.0:
            out: np.ndarray = np.zeros_like(f0)
            for a, j in enumerate(active):
                out += lam[a] * vs[j]
            return out
        del active[k]
    return np.zeros_like(f0)
