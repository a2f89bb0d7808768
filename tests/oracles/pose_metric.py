"""The pose metric in numpy: the oracle of the kernel's ``wc_pose_metrics``.

:math:`\\langle q_p^{-1} q_b, \\bar q_b\\rangle = \\langle q_b, q_p \\bar q_b\\rangle = q_b^T D_b\\, q_p`
with :math:`D_b = [E_0 \\bar q_b, \\dots, E_3 \\bar q_b]`, and :math:`d` the largest rotation angle over the
limb's parts (:mod:`wallclimb.control.pose_metric`).
"""

from __future__ import annotations

import math

import numpy as np

from wallclimb.control.pose_metric import PoseMetric, quat_multiply


def _left_matrix_basis() -> np.ndarray:
    """``E[k]`` with :math:`L(q) = \\sum_k q_k E_k`, :math:`L(q)` the matrix of :math:`x \\mapsto q x`."""
    basis = np.zeros((4, 4, 4))
    for k in range(4):
        q = np.zeros(4)
        q[k] = 1.0
        for j in range(4):
            x = np.zeros(4)
            x[j] = 1.0
            basis[k][:, j] = quat_multiply(q, x)
    return basis


_LEFT_BASIS = _left_matrix_basis()


def pose_metric(metric: PoseMetric, xquat: np.ndarray) -> float:
    """:math:`d` of ``metric`` for the world quaternions ``xquat`` (``data.xquat``), rad."""
    d = np.einsum("kij,bj->bik", _LEFT_BASIS, metric.desired).reshape(-1, 4)  # row block b is D_b
    rotated = d @ xquat[metric.parent]
    parts = xquat[metric.parts].ravel()
    dots = (parts * rotated).reshape(-1, 4).sum(axis=1)
    return 2.0 * math.acos(min(1.0, float(np.abs(dots).min())))
