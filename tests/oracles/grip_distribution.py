"""The effort solve of ``control/grip_distribution.py`` in numpy: the oracle of the kernel's ``wc_distribute``.

See :mod:`wallclimb.control.grip_distribution` for the problem; the tests check this solve against
its optimality (KKT) conditions and the C kernel against it.
"""

from __future__ import annotations

import math

import numpy as np

from wallclimb.control.grip_distribution import (
    CUT_TOLERANCE,
    MAX_CUTS,
    MAX_STEPS,
    RIDGE,
    TOLERANCE_BW,
    EffectorLimit,
    effector_rows,
    wrench_weights,
)

__all__ = ["EffectorLimit", "effector_rows", "solve", "wrench_matrix", "wrench_weights"]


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
