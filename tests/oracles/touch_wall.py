r"""Eq. 3 and its strength bound in numpy: the oracle of the kernel's ``wc_touch``.

:class:`TouchWallOracle` gives, for a :class:`~wallclimb.control.touch_wall.TouchWallControl`'s
constants, the virtual force :math:`F_v = k_p (p_w - p_e) - k_d \dot p_e` from MuJoCo's own site
velocity (``mj_objectVelocity``), or a route's target law towards an effector's target point, and its
Jacobian-transpose torques by ``mj_applyFT``;
:func:`strength_scale` is the bound the kernel applies.
"""

from __future__ import annotations

import mujoco
import numpy as np

from wallclimb.control.touch_target import APPROACH_M, STANDOFF_M, TouchTargetControl
from wallclimb.control.touch_wall import WALL_PLANE_X_M, TouchWallControl
from wallclimb.model.climber import EffectorIndex


class TouchWallOracle:
    """Eq. 3 force and its Jacobian-transpose torques for one effector at a time."""

    def __init__(self, law: TouchWallControl) -> None:
        self.law = law
        self._c = law._c
        self._vel = np.zeros(6)
        self._qfrc = np.zeros(law._c.model.nv)
        self._zero3 = np.zeros(3)

    def force(self, data: mujoco.MjData, effector: EffectorIndex) -> np.ndarray:
        """:math:`F_v` of Eq. 3 (world frame, N); a route's target law where it has a target."""
        p = data.site_xpos[effector.site]
        mujoco.mj_objectVelocity(self._c.model, data, mujoco.mjtObj.mjOBJ_SITE, effector.site, self._vel, 0)
        if isinstance(self.law, TouchTargetControl) and effector.name in self.law.targets:
            # A route's target law: to the target point p*, from the front while far along the face.
            n = self.law._target_normal[self._c.effectors.index(effector)]
            gap = self.law.targets[effector.name] - p
            along = gap - float(gap @ n) * n
            if float(along @ along) > APPROACH_M**2:
                gap = gap + STANDOFF_M * n
            return self.law._kp[effector.name] * gap - self.law._kd[effector.name] * self._vel[3:6]
        target = p.copy()
        target[0] = WALL_PLANE_X_M
        target[1] = min(max(target[1], self.law._y_range[0]), self.law._y_range[1])
        target[2] = min(max(target[2], self.law._z_range[0]), self.law._z_range[1])
        return self.law._kp[effector.name] * (target - p) - self.law._kd[effector.name] * self._vel[3:6]

    def torques(self, data: mujoco.MjData, effector: EffectorIndex, bound: float | None = None) -> np.ndarray:
        """Joint torques of the effector's JT chain, shape (len(chain),).

        :math:`J^T F_v` by MuJoCo's ``mj_applyFT`` (Eq. 2), kept on the chain's DOFs only; with
        ``bound``, scaled by :func:`strength_scale` against the chain's damping :math:`-k_d \\dot q`
        (in Reached the PD follows the limb, so its spring is zero).
        """
        p = data.site_xpos[effector.site]
        qfrc = self._qfrc
        qfrc[:] = 0.0
        mujoco.mj_applyFT(self._c.model, data, self.force(data, effector), self._zero3, p, effector.body, qfrc)
        tau = self._c.dof_to_actuator[effector.chain] @ qfrc[6:]
        if bound is None:
            return tau
        m, chain = self._c.model, effector.chain
        damping = m.actuator_biasprm[chain, 2] * data.actuator_velocity[chain]
        return tau * strength_scale(tau, damping, m.actuator_forcerange[chain, 1], bound)


def strength_scale(tau_nm: np.ndarray, other_nm: np.ndarray, limit_nm: np.ndarray, fraction: float) -> float:
    """The factor :math:`s \\in [0, 1]` that keeps a force within ``fraction`` of each chain joint's strength.

    The chain's torques :math:`\\tau = J^T F` (``tau_nm``) are linear in the force :math:`F` and add
    to the joints' other torques :math:`o` (``other_nm``, e.g. their damping), so the largest
    :math:`s` with :math:`|o_j + s \\tau_j| \\le f\\, \\tau_{max,j}` on the side :math:`F` pushes to is

    .. math:: s = \\operatorname{clip}\\left(\\min_{j: \\tau_j \\ne 0}
        \\frac{f\\, \\tau_{max,j} - \\operatorname{sign}(\\tau_j)\\, o_j}{|\\tau_j|}, 0, 1\\right)

    (not in the paper, issue 13: Eq. 3's force at the start of Reached, with the hand still moving
    away from the wall and its damping pulling the same way, drove the shoulder and wrist to their
    strength for a few milliseconds). :math:`s F` keeps the direction of :math:`F`: the effector
    still goes to the wall, only less hard.
    """
    mag = np.abs(tau_nm)
    moving = mag > 1e-12
    if not moving.any():
        return 1.0
    room = fraction * limit_nm[moving] - np.sign(tau_nm[moving]) * other_nm[moving]
    return min(1.0, max(0.0, float(np.min(room / mag[moving]))))
