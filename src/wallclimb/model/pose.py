"""Joint-space poses: ``{dof: angle_rad}`` <-> ``qpos``.

A ball joint's three DOF angles :math:`\\theta_k` along its anatomical axes :math:`a_k` define the
rotation vector :math:`r = \\sum_k \\theta_k a_k`; the joint's quaternion is :math:`\\exp(r)`. MuJoCo
reports :math:`a_k \\cdot \\log(q)` as the length of the ball-joint actuator with gear :math:`a_k`,
so the PD actuators track exactly these angles. A hinge DOF's angle is its ``qpos``.
"""

from __future__ import annotations

from collections.abc import Mapping

import mujoco
import numpy as np

from wallclimb.model.skeleton import HINGES, joint_type


def set_pose(model: mujoco.MjModel, qpos: np.ndarray, angles_rad: Mapping[str, float]) -> None:
    """Write the joints named by ``angles_rad`` (DOF name -> angle) into ``qpos`` in place.

    A ball joint any of whose DOFs is named is rebuilt from its three DOFs (missing ones are 0).
    """
    joints: dict[str, np.ndarray] = {}
    for h in HINGES:
        if h.name not in angles_rad:
            continue
        value = float(angles_rad[h.name])
        jid = model.joint(h.joint).id
        adr = model.jnt_qposadr[jid]
        if joint_type(h.joint) == "hinge":
            qpos[adr] = value
        else:
            joints.setdefault(h.joint, np.zeros(3))
            joints[h.joint] += value * np.asarray(h.axis)
    for joint, rotvec in joints.items():
        jid = model.joint(joint).id
        adr = model.jnt_qposadr[jid]
        quat = np.zeros(4)
        mujoco.mju_axisAngle2Quat(quat, rotvec / max(np.linalg.norm(rotvec), 1e-12), float(np.linalg.norm(rotvec)))
        qpos[adr : adr + 4] = quat


def pose_angles(model: mujoco.MjModel, data: mujoco.MjData) -> dict[str, float]:
    """Current angle of every DOF, as MuJoCo's actuator lengths (call after ``mj_forward``)."""
    return {h.name: float(data.actuator_length[model.actuator(h.name).id]) for h in HINGES}
