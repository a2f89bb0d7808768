"""Gravity compensation by Jacobian transpose (paper Sec. V-C).

Gravity acts on every body part as :math:`m_b g` at its centre of mass. Emulating the counter force
:math:`-m_b g` by Jacobian transpose (Eq. 2) over the DOFs that move the part, and summing over the
parts, gives the torque of DOF :math:`i` (axis :math:`a_i` through :math:`q_i`):

.. math:: \\tau^{g}_i = \\sum_b a_i \\cdot \\big((c_b - q_i) \\times (-m_b g)\\big)
          = a_i \\cdot \\big((c_i - q_i) \\times (-M_i\\, g)\\big)

with :math:`M_i`, :math:`c_i` the mass and centre of mass of everything the DOF moves. For all DOFs
at once, :math:`\\sum_b J_b^T m_b = M J_c^T` (:math:`J_c` the whole-body COM Jacobian), so the hot
path is one MuJoCo call, ``mj_jacSubtreeCom``: :math:`\\tau^g = M\\, |g|\\, J_{c,z}^T`, restricted to the
joint DOFs and mapped to the actuators. With the limb's parent held still this cancels gravity on
the limb exactly. The grips' support of the trunk is :mod:`wallclimb.control.support`.
"""

from __future__ import annotations

import mujoco
import numpy as np

from wallclimb.model.climber import GRAVITY_MPS2, ClimberModel


class GravityCompensation:
    """Per-actuator gravity-compensation torques :math:`\\tau^g`."""

    def __init__(self, climber: ClimberModel) -> None:
        self._c = climber
        self._weight_n = climber.total_mass_kg * GRAVITY_MPS2
        self._jac = np.zeros((3, climber.model.nv))
        self._jac_z = self._jac[2]  # a view
        self._qfrc = np.zeros(climber.model.nv)
        self.limb_torque = np.zeros(climber.nu)

    def generalized(self, data: mujoco.MjData, qfrc: np.ndarray) -> np.ndarray:
        """:math:`M |g| J_{c,z}^T` into ``qfrc`` (nv; the root's rows are never applied)."""
        c = self._c
        mujoco.mj_jacSubtreeCom(c.model, data, self._jac, c.root_body)
        return np.multiply(self._jac_z, self._weight_n, out=qfrc)

    def limb_torques(self, data: mujoco.MjData) -> np.ndarray:
        """:math:`\\tau^g`, shape (nu,), from MuJoCo's COM Jacobian."""
        qfrc = self.generalized(data, self._qfrc)
        return np.matmul(self._c.dof_to_actuator, qfrc[6:], out=self.limb_torque)
