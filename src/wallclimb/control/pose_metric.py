"""The pose metric of the state machines (paper Sec. IV-B, "a simple orientation metric").

For each body part of a limb chain, the orientation relative to the body the limb hangs from
(torso for arms, pelvis for legs) is compared with its orientation in the desired pose; the
metric is the largest of these rotation angles, in radians:

.. math:: d = \\max_{b \\in \\text{limb}} 2 \\arccos\\big|\\langle q_p^{-1} q_b,\\; \\bar q_b \\rangle\\big|

where :math:`q_p`, :math:`q_b` are MuJoCo's world quaternions (``xquat``) of the parent and the part
and :math:`\\bar q_b` the part's relative orientation in the desired pose.
"""

from __future__ import annotations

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


class PoseMetric:
    """One effector's desired pose for :math:`d`: its parent, its parts, their desired relative orientations.

    The C kernel evaluates :math:`d` (``wc_pose_metrics``, all metrics in one call:
    :meth:`~wallclimb.control.hotpath.HotPath.pose_metrics`); ``tests/oracles/pose_metric.py`` is the
    numpy version it is checked against.
    """

    def __init__(self, effector: EffectorIndex, desired_relative: np.ndarray) -> None:
        desired = np.asarray(desired_relative)
        self.parent = int(effector.root_parent)
        """Body the limb hangs from."""
        self.parts = np.asarray(effector.limb_bodies, dtype=int)
        """The limb's body parts."""
        self.desired = desired.copy()
        """Desired orientation (parent^-1 * part) of each part, (parts, 4)."""
