"""The gripping points of one holding pattern, and what of the grip-force solves depends only on them.

:class:`GripLayout` is built by :class:`~wallclimb.control.support.GripSupport` whenever a grip is
taken or released: the points (one per hand, toe and heel per foot), their least-norm weights, the
closed-form pieces of the least-norm solve, and the rows and caps of the effort solve
(:mod:`wallclimb.control.grip_distribution`).
"""

from __future__ import annotations

import math

import numpy as np

_REGULARISATION = 1e-6


class GripLayout:
    """The part of the grip-force solve that depends only on the gripping points and their weights.

    About the weighted grip centroid :math:`\\bar p = \\sum w p / \\sum w` the normal equations of
    :math:`f = W A^T (A W A^T)^{-1} b` decouple: with :math:`r_e = p_e - \\bar p`,
    :math:`\\delta = \\bar p - c`,

    .. math:: y_f = b_f / \\textstyle\\sum w, \\quad
              \\Big(\\sum_e w_e (|r_e|^2 I - r_e r_e^T) + \\epsilon I\\Big)\\, y_m = b_m - \\delta \\times b_f,
              \\quad f_e = w_e (y_f + y_m \\times r_e)

    The 3x3 matrix and its inverse are computed once per set of grips; a tick costs a few dozen
    float operations (at most six points: plain floats beat numpy's per-call overhead).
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
        qxx = qyy = qzz = _REGULARISATION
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

    def forces(self, com: list[float], b: list[float]) -> list[tuple[float, float, float]]:
        """:math:`f_e` for the whole-body COM ``com`` and desired wrench ``b``."""
        px, py, pz = self.centroid
        dx, dy, dz = px - com[0], py - com[1], pz - com[2]
        fx, fy, fz = b[0], b[1], b[2]
        m0 = b[3] - (dy * fz - dz * fy)
        m1 = b[4] - (dz * fx - dx * fz)
        m2 = b[5] - (dx * fy - dy * fx)
        i00, i01, i02, i11, i12, i22 = self.inverse
        yx = i00 * m0 + i01 * m1 + i02 * m2
        yy = i01 * m0 + i11 * m1 + i12 * m2
        yz = i02 * m0 + i12 * m1 + i22 * m2
        sw = self.sw
        gx, gy, gz = fx / sw, fy / sw, fz / sw
        return [
            (w * (yy * z - yz * y + gx), w * (yz * x - yx * z + gy), w * (yx * y - yy * x + gz))
            for w, (x, y, z) in zip(self.weights, self.rel, strict=True)
        ]
