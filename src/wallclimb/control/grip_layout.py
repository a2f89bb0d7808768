"""The gripping points of one holding pattern, and what of the grip-force solves depends only on them.

:class:`GripLayout` is built by :class:`~wallclimb.control.support.GripSupport` whenever a grip is
taken or released: the points (one per hand, toe and heel per foot), their least-norm weights, the
closed-form pieces of the least-norm solve, and the rows and caps of the effort solve
(:mod:`wallclimb.control.grip_distribution`).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from wallclimb.control.kernel import library

REGULARISATION = 1e-6
"""The least-norm split's regularisation of its moment system (N m per rad, on the 3x3 diagonal)."""
_LEAST_NORM = library().wc_least_norm


class GripLayout:
    """The part of the grip-force solve that depends only on the gripping points and their weights.

    About the weighted grip centroid :math:`\\bar p = \\sum w p / \\sum w` the normal equations of
    :math:`f = W A^T (A W A^T)^{-1} b` decouple: with :math:`r_e = p_e - \\bar p`,
    :math:`\\delta = \\bar p - c`,

    .. math:: y_f = b_f / \\textstyle\\sum w, \\quad
              \\Big(\\sum_e w_e (|r_e|^2 I - r_e r_e^T) + \\epsilon I\\Big)\\, y_m = b_m - \\delta \\times b_f,
              \\quad f_e = w_e (y_f + y_m \\times r_e)

    The 3x3 matrix and its inverse are computed once per set of grips; the split itself is a kernel law
    (``wc_least_norm``), a few dozen float operations a tick.
    """

    def __init__(self, points: list[list[float]], weights: list[float], groups: list[tuple[int, int, int, int]]):
        self.points = points
        self.weights = weights
        self.groups = groups
        sw = sum(weights)
        self.sw = sw
        px = sum(w * p[0] for w, p in zip(weights, points, strict=True)) / sw
        py = sum(w * p[1] for w, p in zip(weights, points, strict=True)) / sw
        pz = sum(w * p[2] for w, p in zip(weights, points, strict=True)) / sw
        self.centroid = (px, py, pz)
        self.rel = [(p[0] - px, p[1] - py, p[2] - pz) for p in points]
        qxx = qyy = qzz = REGULARISATION
        qxy = qxz = qyz = 0.0
        for w, (x, y, z) in zip(weights, self.rel, strict=True):
            qxx += w * (y * y + z * z)
            qyy += w * (x * x + z * z)
            qzz += w * (x * x + y * y)
            qxy -= w * x * y
            qxz -= w * x * z
            qyz -= w * y * z
        # Symmetric 3x3 inverse by cofactors.
        c00 = qyy * qzz - qyz * qyz
        c01 = qxz * qyz - qxy * qzz
        c02 = qxy * qyz - qxz * qyy
        c11 = qxx * qzz - qxz * qxz
        c12 = qxy * qxz - qxx * qyz
        c22 = qxx * qyy - qxy * qxy
        det = qxx * c00 + qxy * c01 + qxz * c02
        self.inverse = tuple(v / det for v in (c00, c01, c02, c11, c12, c22))
        self.point_effector = np.zeros(len(points), dtype=np.int32)
        """Effector of each point (set by :meth:`GripSupport._layout`)."""
        self.rows: list[tuple[int, np.ndarray, float]] = []
        """The effort solve's linear rows ``(effector, direction, bound)`` on effector totals."""
        self.effort_weight = 1.0
        """:math:`\\alpha` of the effort solve for this layout."""
        self.caps = np.full(4, math.inf)
        """The effort solve's magnitude cap of each effector (N; inf: none or not holding)."""
        self._c: tuple[list[np.ndarray], np.ndarray, list[int], int] | None = None
        """The C split's arrays, its output and their addresses (made on first use)."""

    def forces(self, com: ArrayLike, b: ArrayLike) -> np.ndarray:
        """:math:`f_e` (one row per point, N) for the whole-body COM ``com`` and desired wrench ``b``
        (``wc_least_norm`` in the C kernel, the split the kernel's tick applies)."""
        com = np.ascontiguousarray(com, dtype=np.float64)
        b = np.ascontiguousarray(b, dtype=np.float64)
        return self.forces_at(com.ctypes.data, b.ctypes.data)

    def forces_at(self, com_address: int, b_address: int) -> np.ndarray:
        """:meth:`forces` from the addresses of ``com`` (3 doubles) and ``b`` (6), e.g. MuJoCo's live arrays."""
        if self._c is None:
            arrays = [
                np.ascontiguousarray(a, dtype=np.float64)
                for a in (self.points, self.weights, self.centroid, self.inverse)
            ]
            out = np.empty((len(self.points), 3))
            self._c = (arrays, out, [a.ctypes.data for a in arrays], out.ctypes.data)
        _, out, (points, weights, centroid, inverse), out_address = self._c
        _LEAST_NORM(len(out), points, weights, centroid, inverse, self.sw, com_address, b_address, out_address)
        return out
