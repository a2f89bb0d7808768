"""The PD controls in numpy: the oracle of the kernel's ``wc_compose``."""

from __future__ import annotations

import mujoco
import numpy as np

from wallclimb.control.pd import PdTargets


def compose(pd: PdTargets, feedforward: np.ndarray, out: np.ndarray) -> None:
    """Write the actuators' controls ``out`` (``data.ctrl``) from the targets and feed-forward.

    .. math:: u = L + \\tau_{ff} / k_p + \\mathrm{clip}\\big(m_a \\odot (q_d - L) + B\\, e,
              \\pm e_{max}\\big) + \\big(k_d \\dot q - \\mathrm{clip}(k_d \\dot q, \\pm d_{max})\\big) / k_p

    with :math:`L` the actuator lengths, :math:`m_a` selecting the hinges that track a target
    (the ball actuators and following hinges have :math:`m_a = 0`: their spring is :math:`B e`
    or nothing), :math:`B e` the ball joints' geodesic errors projected on their gears and
    :math:`e_{max}` :attr:`PdTargets.spring_max`, :math:`d_{max}` :attr:`PdTargets.damping_max`.
    """
    spring = np.zeros(len(pd.angle))
    np.subtract(pd.angle, pd._length, out=spring)
    np.multiply(spring, pd._angle_mask, out=spring)
    err = np.zeros_like(pd._err)
    quat = pd.quat
    qpos = pd._ball_qpos
    for k in pd._balls_active:
        mujoco.mju_subQuat(err[k], quat[k], qpos[k])
    spring += pd._ball_matrix @ err.reshape(-1)
    np.clip(spring, -pd.spring_max, pd.spring_max, out=spring)
    np.multiply(feedforward, pd._inv_kp, out=out)
    out += pd._length
    out += spring
    damping = pd.velocity_map @ pd._qvel
    damping *= pd._kd
    excess = damping - np.clip(damping, -pd.damping_max, pd.damping_max)
    excess *= pd._inv_kp
    out += excess
