"""The pose metric of the state machines (paper Sec. IV-B, "a simple orientation metric").

For each body part of a limb chain, the orientation relative to the body the limb hangs from
(torso for arms, pelvis for legs) is compared with its orientation in the desired pose; the
metric is the largest of these rotation angles, in radians:

.. math:: d = \\max_{b \\in \\text{limb}} 2 \\arccos\\big|\\langle q_p^{-1} q_b,\\; \\bar q_b \\rangle\\big|

where :math:`q_p`, :math:`q_b` are MuJoCo's world quaternions (``xquat``) of the parent and the part
and :math:`\\bar q_b` the part's relative orientation in the desired pose.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import mujoco
import numpy as np

from wallclimb.model.climber import EffectorIndex
from wallclimb.model.pose import set_pose


def quat_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of quaternions (w, x, y, z), broadcasting over leading axes."""
    aw, ax, ay, az = a[..., 0], a[..., 1], a[..., 2], a[..., 3]
    bw, bx, by, bz = b[..., 0], b[..., 1], b[..., 2], b[..., 3]
    return np.stack(
        (
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ),
        axis=-1,
    )


def relative_orientations(
    model: mujoco.MjModel, base_qpos: np.ndarray, effector: EffectorIndex, pose_rad: Mapping[str, float]
) -> np.ndarray:
    """Orientations (parent^-1 * part) of the limb's parts in ``pose_rad``, shape (parts, 4)."""
    data = mujoco.MjData(model)
    qpos = base_qpos.copy()
    set_pose(model, qpos, pose_rad)
    data.qpos[:] = qpos
    mujoco.mj_kinematics(model, data)
    parent = data.xquat[effector.root_parent].copy()
    parent[1:] *= -1.0
    return quat_multiply(np.broadcast_to(parent, (len(effector.limb_bodies), 4)), data.xquat[effector.limb_bodies])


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


class PoseMetric:
    """Fast evaluation of :math:`d` for one effector against a precomputed desired pose.

    :math:`\\langle q_p^{-1} q_b, \\bar q_b\\rangle = \\langle q_b, q_p \\bar q_b\\rangle = q_b^T D_b\\, q_p`
    with :math:`D_b = [E_0 \\bar q_b, \\dots, E_3 \\bar q_b]` precomputed, so one tick costs one ``einsum``.
    """

    def __init__(self, effector: EffectorIndex, desired_relative: np.ndarray) -> None:
        self._bodies = effector.limb_bodies
        self._parent = effector.root_parent
        desired = np.asarray(desired_relative)
        self.parent = int(effector.root_parent)
        """Body the limb hangs from."""
        self.parts = np.asarray(effector.limb_bodies, dtype=int)
        """The limb's body parts."""
        self.desired = desired.copy()
        """Desired orientation (parent^-1 * part) of each part, (parts, 4)."""
        # (parts * 4, 4): row block b is D_b, so D @ q_p stacks D_b q_p.
        self._D = np.ascontiguousarray(np.einsum("kij,bj->bik", _LEFT_BASIS, desired).reshape(-1, 4))
        self._first = int(self._bodies[0])
        self._contiguous = bool(np.array_equal(self._bodies, np.arange(self._first, self._first + len(self._bodies))))

    def __call__(self, xquat: np.ndarray) -> float:
        """Metric for the world quaternions ``xquat`` (``data.xquat``)."""
        rotated = self._D @ xquat[self._parent]
        if self._contiguous:  # the limb's parts are consecutive bodies: a view, no gather
            parts = xquat[self._first : self._first + len(self._bodies)].ravel()
        else:
            parts = xquat[self._bodies].ravel()
        dots = (parts * rotated).reshape(-1, 4).sum(axis=1)
        return 2.0 * math.acos(min(1.0, float(np.abs(dots).min())))
