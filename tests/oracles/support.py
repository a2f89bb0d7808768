"""The grip support's per-tick law in numpy: the oracle of ``wc_wrench``, ``wc_support`` and ``wc_distribute``.

:class:`SupportOracle` evaluates, for a :class:`~wallclimb.control.support.GripSupport` (its gains,
targets and grip layouts), the desired wrench :math:`b`, the grip forces (least-norm, or the effort
solve of :mod:`oracles.grip_distribution`) and the support torques :math:`\tau^s = -\\sum_e J_e^T f_e`
through MuJoCo's own Jacobians (``mj_applyFT``, ``mj_jac``); the tests check it against MuJoCo and
the kernel against it.
"""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np

from oracles import grip_distribution as gd
from oracles.gravity import GravityCompensation
from wallclimb.control.grip_layout import REGULARISATION as GRIP_LAYOUT_REGULARISATION
from wallclimb.control.grip_layout import GripLayout
from wallclimb.control.support import GripSupport


class SupportOracle:
    """:math:`b`, :math:`f_e` and :math:`\tau^s` of one :class:`GripSupport`, in numpy and MuJoCo calls."""

    def __init__(self, support: GripSupport, caps_n: np.ndarray | None = None) -> None:
        """``caps_n``: the effort solve's per-effector caps this tick (the kernel's ``HotPath.caps_n``, which a
        release ramp lowers); ``None``: the layout's own."""
        self.s = support
        self.caps_n = caps_n
        climber = support._c
        self._c = climber
        self.torque = np.zeros(climber.nu)
        self.grip_force = np.zeros((len(climber.effectors), 3))
        self._bound: mujoco.MjData | None = None
        self._bound_views: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] = ()  # type: ignore[assignment]
        self._grip_force_rows = [self.grip_force[i] for i in range(len(climber.effectors))]
        self._reaction = np.zeros(3)
        self._couple = np.zeros(3)
        self._point = np.zeros(3)
        self._qfrc = np.zeros(climber.model.nv)
        self._gravity = GravityCompensation(climber)
        self._jacp = np.zeros((3, climber.model.nv))

    def views(self, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Live views of what the solve reads: COM, COM velocity, torso frame and velocity."""
        if data is not self._bound:
            c = self._c
            self._bound = data
            self._bound_views = (
                data.subtree_com[c.root_body],
                data.subtree_linvel[c.root_body],
                data.xmat[c.torso_body],  # row-major 3x3
                data.cvel[c.torso_body],  # [angular; linear], world frame
            )
        return self._bound_views

    def desired_wrench(self, data: mujoco.MjData) -> list[float]:
        """``b = [force; moment about the COM]`` the grips should exert on the body (N, N m)."""
        c = self._c
        com, linvel, xmat, cvel = self.views(data)
        mujoco.mj_subtreeVel(c.model, data)  # whole-body COM velocity
        com_x, com_y, _ = com.tolist()
        vx, vy, _ = linvel.tolist()
        R = xmat.tolist()
        w = cvel.tolist()
        kr, dr = self.s._kr, self.s._dr
        # e_R = -vee(skew(R)): the small rotation that brings the torso back to the wall-facing frame.
        return [
            -self.s._kx * (com_x + self.s.wall_distance_m) - self.s._dx * vx,
            -self.s._ky * (com_y - self.s.line_y_m) - self.s._dy * vy,
            self.s._weight_n,
            -0.5 * kr * (R[7] - R[5]) - dr * w[0],
            -0.5 * kr * (R[2] - R[6]) - dr * w[1],
            -0.5 * kr * (R[3] - R[1]) - dr * w[2],
        ]

    def torques(self, data: mujoco.MjData, holding: np.ndarray) -> np.ndarray:
        """:math:`\\tau^s` for the effectors flagged in ``holding`` (bool per effector), shape (nu,)."""
        qfrc = self._qfrc
        qfrc[:] = 0.0
        self.add_generalized(data, tuple(bool(h) for h in holding), qfrc)
        return np.matmul(self._c.dof_to_actuator, qfrc[6:], out=self.torque)

    def add_generalized(self, data: mujoco.MjData, holding: tuple[bool, ...], qfrc: np.ndarray) -> None:
        """Add :math:`-\\sum_e J_e^T f_e` to the generalized force ``qfrc`` (nv).

        The grip forces act at the grip points (the world grip sites). Their reactions :math:`-f` are
        turned into generalized forces by MuJoCo's own Jacobian transpose (``mj_applyFT``, i.e.
        Eq. 2 over every DOF between the root and the grip), one call per effector: a foot's two
        points as their summed force at the toe plus the couple of the heel's.
        """
        layout = self.s.layout(holding)
        self.grip_force[:] = 0.0
        if layout is None:
            return
        c = self._c
        if self.s.gains.distribution == "effort":
            forces = self.effort_forces(data, layout)
        else:
            forces = least_norm_forces(layout, self.views(data)[0], self.desired_wrench(data)).tolist()
        points = layout.points
        reaction, couple, point = self._reaction, self._couple, self._point
        grip_force = self._grip_force_rows
        for i, body, first, count in layout.groups:
            px, py, pz = points[first]
            fx, fy, fz = forces[first]
            tx = ty = tz = 0.0
            for k in range(first + 1, first + count):
                rx, ry, rz = points[k][0] - px, points[k][1] - py, points[k][2] - pz
                gx, gy, gz = forces[k]
                fx, fy, fz = fx + gx, fy + gy, fz + gz
                tx, ty, tz = tx + ry * gz - rz * gy, ty + rz * gx - rx * gz, tz + rx * gy - ry * gx
            row = grip_force[i]
            row[0], row[1], row[2] = fx, fy, fz
            reaction[0], reaction[1], reaction[2] = -fx, -fy, -fz
            couple[0], couple[1], couple[2] = -tx, -ty, -tz
            point[0], point[1], point[2] = px, py, pz
            mujoco.mj_applyFT(c.model, data, reaction, couple, point, body, qfrc)

    def effort_forces(self, data: mujoco.MjData, layout: GripLayout) -> list[tuple[float, float, float]]:
        """The effort-optimal point forces (:func:`grip_distribution.solve`), from MuJoCo's Jacobians.

        :math:`g_{ik}` is the actuator row of ``mj_jac`` at each point on its effector's body (the
        reaction's Jacobian transpose), :math:`\\tau_g` :class:`GravityCompensation`'s
        ``mj_jacSubtreeCom``: the C hot path writes both out by cross products.
        """
        c = self._c
        m = c.model
        points = np.array(layout.points)
        jac_t = np.zeros((c.nu, 3 * len(points)))
        jacp = self._jacp
        for _, body, first, count in layout.groups:
            for k in range(first, first + count):
                mujoco.mj_jac(m, data, jacp, None, points[k], body)
                jac_t[:, 3 * k : 3 * k + 3] = c.dof_to_actuator @ jacp[:, 6:].T
        tau_g = self._gravity.limb_torques(data).copy()
        com = self.views(data)[0].copy()
        b = np.array(self.desired_wrench(data))
        f = gd.solve(
            jac_t,
            tau_g,
            self.s.inv_limit,
            gd.wrench_matrix(points, com),
            b,
            self.s.wrench_weights,
            self.s.regularisation,
            np.array(layout.weights),
            layout.effort_weight,
            layout.rows,
            layout.point_effector,
            layout.caps if self.caps_n is None else self.caps_n,
            self.s._weight_n,
        )
        return [(float(x), float(y), float(z)) for x, y, z in f.tolist()]


def least_norm_forces(layout: GripLayout, com: np.ndarray, b: Sequence[float]) -> np.ndarray:
    """The weighted least-norm split in matrix form: the forces :math:`f` (one row per point) minimising
    :math:`\\sum_k |f_k|^2 / w_k` with :math:`A f = b`, moments about the weighted centroid
    :math:`\\bar p` (the wrench's moment moved there from the COM :math:`c`), :math:`f = W A^T y`,
    :math:`(A W A^T + \\epsilon I_m) y = b'` with the layout's regularisation :math:`\\epsilon` on the
    moment block. The kernel's ``wc_least_norm`` is the closed form of the same (decoupled at the centroid)."""
    points = np.asarray(layout.points, dtype=float)
    w = np.asarray(layout.weights, dtype=float)
    n = len(points)
    pb = (w[:, None] * points).sum(axis=0) / w.sum()
    b = np.asarray(b, dtype=float)
    bf, bm = b[:3], b[3:] - np.cross(pb - np.asarray(com, dtype=float), b[:3])
    A = np.zeros((6, 3 * n))
    for k, r in enumerate(points - pb):
        A[:3, 3 * k : 3 * k + 3] = np.eye(3)
        A[3:, 3 * k : 3 * k + 3] = [[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]]
    W = np.repeat(w, 3)
    M = (A * W) @ A.T
    M[3:, 3:] += GRIP_LAYOUT_REGULARISATION * np.eye(3)
    y = np.linalg.solve(M, np.concatenate([bf, bm]))
    return (W * (A.T @ y)).reshape(n, 3)
