"""The live load on each effector's grip: constraint force and wall contact force (world frame, N).

A grip is one ``connect`` equality per gripping point (:mod:`wallclimb.control.grips`); each
contributes three rows to MuJoCo's constraint solution. With :math:`r = p_1 - p_2` (the effector's
point minus its world grip site) and :math:`J = \\partial r / \\partial q`, MuJoCo applies
:math:`J^T f` with :math:`f` = ``data.efc_force`` of those rows, so :math:`f` is the force on the
effector at its point, in world coordinates. An effector's grip force is the sum over its gripping
points (hand: one; foot: toe and heel):

.. math:: F_e = \\sum_{k \\in grips(e)} f_k

``peak_grip_force_bw`` in ``summary.json`` is :math:`\\max_t |F_e| / (m g)` (measured by
:mod:`wallclimb.simulation.grip_forces` in every mode). The wall's contact force on
the effector's geom (``mj_contactForce``, turned into world coordinates by the contact frame) is the
other part of what the wall does to the effector; grip strength (:mod:`wallclimb.control.grip_strength`)
judges their sum.
"""

from __future__ import annotations

import mujoco
import numpy as np

from wallclimb.model.climber import ClimberModel

_EQUALITY = int(mujoco.mjtConstraint.mjCNSTR_EQUALITY)


class GripLoad:
    """Per-effector grip constraint force and wall contact force, refreshed by :meth:`update`."""

    def __init__(self, climber: ClimberModel) -> None:
        self._c = climber
        n = len(climber.effectors)
        self._effector_of_eq = np.full(climber.model.neq, -1, dtype=np.int64)
        self._point_of_eq = np.zeros(climber.model.neq, dtype=np.int64)
        for k, e in enumerate(climber.effectors):
            self._effector_of_eq[list(e.grip_eqs)] = k
            self._point_of_eq[list(e.grip_eqs)] = range(len(e.grip_eqs))
        self.point_n = np.zeros((n, 2, 3))
        """(4, 2, 3) grip constraint force at each gripping point (a hand's one, a foot's toe and heel)."""
        self._effector_of_geom = {e.geom: k for k, e in enumerate(climber.effectors)}
        self.grip_n = np.zeros((n, 3))
        """(4, 3) grip constraint force on each effector (N, world)."""
        self.contact_n = np.zeros((n, 3))
        """(4, 3) wall contact force on each effector's geom (N, world)."""
        self._f6 = np.zeros(6)

    def update(self, data: mujoco.MjData) -> None:
        """Read this step's constraint forces (after ``mj_step``)."""
        self.grip_n[:] = 0.0
        self.point_n[:] = 0.0
        self.contact_n[:] = 0.0
        n = data.nefc
        if n:
            rows = np.flatnonzero(data.efc_type[:n] == _EQUALITY)
            if rows.size:
                eq = data.efc_id[rows]
                k = self._effector_of_eq[eq]
                forces = data.efc_force[rows]
                # connect rows come in x, y, z triples, in order
                for r in range(0, rows.size, 3):
                    if k[r] >= 0:
                        self.grip_n[k[r]] += forces[r : r + 3]
                        self.point_n[k[r], self._point_of_eq[eq[r]]] = forces[r : r + 3]
        wall = self._c.wall_geom
        m = self._c.model
        for ci in range(data.ncon):
            con = data.contact[ci]
            g1, g2 = int(con.geom1), int(con.geom2)
            if wall not in (g1, g2):
                continue
            k = self._effector_of_geom.get(g1 + g2 - wall)
            if k is None:
                continue
            mujoco.mj_contactForce(m, data, ci, self._f6)
            world = con.frame.reshape(3, 3).T @ self._f6[:3]  # force of geom1 on geom2
            self.contact_n[k] += world if g2 != wall else -world
