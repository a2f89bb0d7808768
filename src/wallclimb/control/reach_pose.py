"""A desired pose adapted to the target hold: a small inverse kinematics on one limb's chain.

In route mode a reaching limb (Reached, Gave-Up) does not only feel the target force of Eq. 3
(:mod:`wallclimb.control.touch_target`): its PD targets are set to a pose of its own chain that puts
the effector site at an aim point :math:`a` near the hold, solved from the body's current pose by
damped least squares on MuJoCo's site Jacobian (``mj_jacSite``) of the chain's DOFs only,

.. math:: \\Delta q = J^T (J J^T + \\lambda^2 I)^{-1} (a - p(q)), \\qquad |\\Delta q| \\le \\Delta_{max},

with hinge angles kept within their joint ranges. The rest of the body stays where it is now. The
Jacobian-transpose force alone is weak when the limb is nearly straight and the hold lies along it
(a straight arm above a hold cannot be pulled down by a force along the arm); the PD springs of the
pose carry the limb there.

A straight limb is a singular point of this descent too: with its middle hinge (elbow, knee) at its
straight limit, no first-order step moves the effector along the limb, and a step that would
over-extend the hinge is clipped back to the limit. A solve that ends there, short of its aim,
starts again from the current pose with the middle hinge bent to the angle the law of cosines gives
for the aim's distance :math:`r` from the limb's root (upper and lower segment lengths :math:`l_1, l_2`),

.. math:: \\theta = \\pi - \\arccos \\frac{l_1^2 + l_2^2 - r^2}{2 l_1 l_2},

and keeps whichever solve misses less. (Without it a foot released from a start hold below its reach
stands on the wall with its knee straight, 12 cm below the hold it aims at, for the rest of the climb.)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from wallclimb.model.climber import ClimberModel

IK_ITERATIONS = 12
"""Damped least-squares iterations per solve (from the current pose: a few suffice)."""
IK_DAMPING = 0.05
""":math:`\\lambda` (m)."""
IK_MAX_STEP_RAD = 0.3
""":math:`\\Delta_{max}`: the largest joint-space step of one iteration."""
IK_TOLERANCE_M = 2e-3
"""A solve stops once the site is this close to the aim point."""


@dataclass(frozen=True)
class _Chain:
    dofs: np.ndarray
    """The chain's DOF addresses (``qvel`` indices)."""
    hinges: tuple[tuple[int, int, float, float, bool], ...]
    """(actuator, qpos address, lower, upper, limited) of each hinge."""
    balls: tuple[tuple[int, int], ...]
    """(ball index in ``ClimberModel.ball_joints``, qpos address) of each ball joint."""
    root_joint: int
    """The chain's first joint (shoulder, hip): the limb's root."""
    middle: tuple[int, int, float, float]
    """(joint id, qpos address, lower, upper) of the chain's first hinge (elbow, knee)."""


class ReachPose:
    """Solves, for a limb, the chain pose that puts its effector at a point (see the module docstring)."""

    def __init__(self, climber: ClimberModel) -> None:
        m = climber.model
        self._m = m
        self._d = mujoco.MjData(m)
        self._jac = np.zeros((3, m.nv))
        self._dq = np.zeros(m.nv)
        ball_of_joint = {b.joint: k for k, b in enumerate(climber.ball_joints)}
        self._chains = []
        for e in climber.effectors:
            joints = list(dict.fromkeys(int(climber.dof_joint[a]) for a in e.chain))
            dofs, hinges, balls = [], [], []
            for j in joints:
                adr = int(m.jnt_dofadr[j])
                if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_BALL:
                    dofs += [adr, adr + 1, adr + 2]
                    balls.append((ball_of_joint[j], int(m.jnt_qposadr[j])))
                else:
                    dofs.append(adr)
                    act = int(next(a for a in e.chain if int(climber.dof_joint[a]) == j))
                    lo, hi = (float(v) for v in m.jnt_range[j])
                    hinges.append((act, int(m.jnt_qposadr[j]), lo, hi, bool(m.jnt_limited[j])))
            mid = next(j for j in joints if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE)
            lo, hi = (float(v) for v in m.jnt_range[mid])
            middle = (mid, int(m.jnt_qposadr[mid]), lo, hi)
            self._chains.append(_Chain(np.array(dofs), tuple(hinges), tuple(balls), joints[0], middle))
        self._sites = [e.site for e in climber.effectors]

    def solve(
        self, data: mujoco.MjData, effector: int, aim_m: np.ndarray, root_shift_m: np.ndarray | None = None
    ) -> tuple[list[tuple[int, float]], list[tuple[int, np.ndarray]], float]:
        """The chain pose of ``effector`` (index) that puts its site at ``aim_m`` (world, m).

        ``root_shift_m``: solve as if the root (the pelvis's free joint) were moved by this much
        (world, m), the rest of the body carried with it (route mode's holding pose,
        :mod:`wallclimb.control.holding_posture`); ``None``: from the body where it is.

        Returns:
            ``(hinges, balls, miss_m)``: (actuator, angle rad) of each hinge, (ball index,
            quaternion w x y z) of each ball joint, and how far from ``aim_m`` the solved site is.
        """
        chain, site, d = self._chains[effector], self._sites[effector], self._d
        d.qpos[:] = data.qpos
        if root_shift_m is not None:
            d.qpos[:3] += root_shift_m
        start = d.qpos.copy()
        miss = self._descend(chain, site, aim_m)
        _, adr, lo, hi = chain.middle
        if miss >= IK_TOLERANCE_M and d.qpos[adr] <= lo + 1e-9:  # stopped at the straight limit: restart bent
            solved, solved_miss = d.qpos.copy(), miss
            d.qpos[:] = start
            bend = self._bend_for(chain, site, aim_m)
            if bend > lo + 1e-6:
                d.qpos[adr] = min(bend, hi)
                miss = self._descend(chain, site, aim_m)
            if bend <= lo + 1e-6 or miss >= solved_miss:
                d.qpos[:], miss = solved, solved_miss
        hinges = [(act, float(d.qpos[adr])) for act, adr, _, _, _ in chain.hinges]
        balls = [(k, d.qpos[adr : adr + 4].copy()) for k, adr in chain.balls]
        return hinges, balls, miss

    def _bend_for(self, chain: _Chain, site: int, aim_m: np.ndarray) -> float:
        """The middle hinge's bend (rad) that puts the site at ``aim_m``'s distance from the limb's root, by the
        law of cosines on the segment lengths of the pose in the solver's data (see the module docstring)."""
        d = self._d
        mujoco.mj_kinematics(self._m, d)
        root, joint = d.xanchor[chain.root_joint], d.xanchor[chain.middle[0]]
        upper = float(np.linalg.norm(joint - root))
        lower = float(np.linalg.norm(d.site_xpos[site] - joint))
        reach = float(np.linalg.norm(np.asarray(aim_m) - root))
        cos_inner = (upper**2 + lower**2 - reach**2) / (2.0 * upper * lower)
        return math.pi - math.acos(min(1.0, max(-1.0, cos_inner)))

    def _descend(self, chain: _Chain, site: int, aim_m: np.ndarray) -> float:
        """Damped least squares from the pose in the solver's data towards ``aim_m``; the miss (m)."""
        m, d, jac = self._m, self._d, self._jac
        dq = self._dq
        miss = np.inf
        for k in range(IK_ITERATIONS + 1):
            mujoco.mj_kinematics(m, d)
            err = np.asarray(aim_m) - d.site_xpos[site]
            miss = float(np.sqrt(err @ err))
            if miss < IK_TOLERANCE_M or k == IK_ITERATIONS:
                break
            mujoco.mj_comPos(m, d)
            mujoco.mj_jacSite(m, d, jac, None, site)
            J = jac[:, chain.dofs]
            step = J.T @ np.linalg.solve(J @ J.T + IK_DAMPING**2 * np.eye(3), err)
            norm = float(np.sqrt(step @ step))
            if norm > IK_MAX_STEP_RAD:
                step *= IK_MAX_STEP_RAD / norm
            dq[:] = 0.0
            dq[chain.dofs] = step
            mujoco.mj_integratePos(m, d.qpos, dq, 1.0)
            for _, adr, lo, hi, limited in chain.hinges:
                if limited:
                    d.qpos[adr] = min(max(d.qpos[adr], lo), hi)
        return miss
