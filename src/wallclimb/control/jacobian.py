"""Jacobian-transpose control (paper Sec. V-B, Eq. 2).

A linear force :math:`F` at world point :math:`p` is emulated by joint torques. For every DOF
:math:`i` of the chain, with world axis :math:`a_i` through the joint position :math:`q_i`:

.. math:: \\tau_i = a_i \\cdot \\big((p - q_i) \\times F\\big)

which is row :math:`i` of :math:`J^T F`, :math:`J` being MuJoCo's translational point Jacobian
(``mj_jac``) restricted to the chain's DOFs; for a ball joint, :math:`a_i` is one of its gear axes.
"""

from __future__ import annotations

import mujoco
import numpy as np

from wallclimb.model.climber import ClimberModel


class DofFrames:
    """World axis :math:`a_i` and joint position :math:`q_i` of every actuated DOF.

    Used with :func:`jacobian_transpose_torques`, the literal form of Eq. 2; the per-tick hot path
    gets the same :math:`J^T F` from MuJoCo's ``mj_applyFT`` (tests check that the two agree).
    """

    def __init__(self, climber: ClimberModel) -> None:
        self._climber = climber
        n = climber.nu
        self.axis_world = np.zeros((n, 3))
        self.anchor_world = np.zeros((n, 3))
        self._xmat = np.zeros((n, 3, 3))

    def update(self, data: mujoco.MjData) -> None:
        """Read the DOF frames from ``data`` (valid after a step or ``mj_kinematics``)."""
        c = self._climber
        np.take(data.xmat, c.dof_body, axis=0, out=self._xmat.reshape(-1, 9))
        np.einsum("dij,dj->di", self._xmat, c.dof_axis_local, out=self.axis_world)
        np.take(data.xanchor, c.dof_joint, axis=0, out=self.anchor_world)


def jacobian_transpose_torques(
    point: np.ndarray,
    force: np.ndarray,
    axis_world: np.ndarray,
    anchor_world: np.ndarray,
) -> np.ndarray:
    """Eq. 2: :math:`\\tau_i = a_i \\cdot ((p - q_i) \\times F)` for each row ``i``.

    Args:
        point: :math:`p`, world point where the force is emulated, shape (3,).
        force: :math:`F`, world force, shape (3,).
        axis_world: :math:`a_i`, unit DOF axes, shape (n, 3).
        anchor_world: :math:`q_i`, joint positions, shape (n, 3).

    Returns:
        Joint torques, shape (n,).
    """
    lever = point - anchor_world
    return np.einsum("ij,ij->i", axis_world, np.cross(lever, force))
