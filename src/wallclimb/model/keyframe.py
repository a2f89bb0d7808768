"""The ``start`` keyframe: the figure hangs in front of the wall with all four end effectors on it.

The root pose is chosen from :class:`~wallclimb.model.mjcf.StartLayout`; each limb is then solved by
damped least squares on MuJoCo's own site Jacobian (``mj_jacSite``) so that the effector site
touches the wall at its grip point, pulled in the null space towards a preferred pose:

.. math:: \\Delta q = J^T (J J^T + \\lambda^2 I)^{-1} (p^* - p) + (I - J^+ J)\\, \\alpha\\, (q_{pref} \\ominus q)

This runs once when a model is built (a few milliseconds).
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from wallclimb.model import anthropometry as A
from wallclimb.model.anthropometry import BodyDimensions
from wallclimb.model.mjcf import StartLayout
from wallclimb.model.pose import set_pose
from wallclimb.model.skeleton import EFFECTORS, HINGES, limb_chain

# Preferred start angles (deg) that the solver starts from and is pulled towards.
START_PREFERENCE_DEG: dict[str, float] = {
    "shoulder_flex": 140.0,
    "shoulder_abd": 15.0,
    "elbow_flex": 30.0,
    "wrist_flex": 0.0,
    "hip_flex": 30.0,
    "hip_abd": 10.0,
    "hip_rot": 0.0,
    "knee_flex": 35.0,
    "ankle_flex": 0.0,
}


class StartPoseError(RuntimeError):
    """A limb cannot reach its start grip point: ``effector`` misses it by ``miss_m``."""

    def __init__(self, effector: str, miss_m: float) -> None:
        super().__init__(f"start pose: {effector} misses its grip point by {miss_m * 1000:.1f} mm")
        self.effector = effector
        self.miss_m = miss_m


def preferred_start_angles() -> dict[str, float]:
    """``{dof: rad}`` the start-pose solver starts from."""
    out: dict[str, float] = {}
    for h in HINGES:
        out[h.name] = 0.0
        for key, value in START_PREFERENCE_DEG.items():
            if h.name.endswith(key):
                out[h.name] = math.radians(value)
    return out


def grip_targets(
    dims: BodyDimensions, layout: StartLayout, effector_radius_m: dict[str, float]
) -> dict[str, np.ndarray]:
    """World positions of the four effector sites in the start pose (on the wall face)."""
    L = dims.length
    pelvis_origin = L(0.5 * (A.SPINE_HEIGHT + A.HIP_HEIGHT))
    shoulder_z = L(layout.pelvis_z) + L(A.SHOULDER_HEIGHT) - pelvis_origin
    hip_z = L(layout.pelvis_z) + L(A.HIP_HEIGHT) - pelvis_origin
    out: dict[str, np.ndarray] = {}
    for e in EFFECTORS:
        s = 1.0 if e.startswith("left") else -1.0
        x = -effector_radius_m[e]
        if e.endswith("hand"):
            out[e] = np.array([x, s * L(layout.hand_y), shoulder_z + L(layout.hand_above_shoulder)])
        else:
            out[e] = np.array([x, s * L(layout.foot_y), hip_z - L(layout.foot_below_hip)])
    return out


def solve_start_pose(
    model: mujoco.MjModel,
    root_pos: np.ndarray,
    targets: dict[str, np.ndarray],
    iterations: int = 300,
    damping: float = 1e-2,
    root_quat: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0),
    avoid_geom: int | None = None,
) -> np.ndarray:
    """``qpos`` with the root at ``root_pos`` (orientation ``root_quat``) and every effector site at its target.

    ``avoid_geom`` (the wall): each limb's parts that MuJoCo's collision finds inside that geom are also
    pushed out of it, in the null space of the effector's target (the elbow or knee swings, the wrist or
    ankle turns): with :math:`n_k^T J_k` the rows of the penetrating contacts (outward normal, the contact
    point's Jacobian) and :math:`\\delta_k` their depths, the step adds
    :math:`(I - J^+ J)\\, R^T (R R^T + \\lambda^2 I)^{-1} \\delta`.

    Raises:
        StartPoseError: if a target stays farther than 2 mm away (unreachable layout).
    """
    data = mujoco.MjData(model)
    qpos = model.qpos0.copy()
    qpos[0:3] = root_pos
    qpos[3:7] = root_quat
    set_pose(model, qpos, preferred_start_angles())
    pref = qpos.copy()
    jac = np.zeros((3, model.nv))
    dq_full = np.zeros(model.nv)
    for effector in EFFECTORS:
        site = model.site(effector).id
        joints = sorted({model.joint(h.joint).id for h in HINGES if h.name in limb_chain(effector)})
        dofs = np.array(
            [
                d
                for j in joints
                for d in range(
                    model.jnt_dofadr[j],
                    model.jnt_dofadr[j] + (3 if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_BALL else 1),
                )
            ]
        )
        bodies = {int(model.jnt_bodyid[j]) for j in joints}
        for _ in range(iterations):
            data.qpos[:] = qpos
            mujoco.mj_kinematics(model, data)
            mujoco.mj_comPos(model, data)
            err = targets[effector] - data.site_xpos[site]
            rows, depths = _penetrations(model, data, avoid_geom, bodies, dofs) if avoid_geom is not None else ([], [])
            if np.linalg.norm(err) < 1e-5 and not rows:
                break
            mujoco.mj_jacSite(model, data, jac, None, site)
            J = jac[:, dofs]
            dq = J.T @ np.linalg.solve(J @ J.T + damping**2 * np.eye(3), err)
            to_pref = np.zeros(model.nv)
            mujoco.mj_differentiatePos(model, to_pref, 1.0, qpos, pref)
            null = np.eye(len(dofs)) - np.linalg.pinv(J) @ J
            secondary = 0.1 * to_pref[dofs]
            if rows:
                R = np.array(rows)
                secondary = R.T @ np.linalg.solve(R @ R.T + damping**2 * np.eye(len(rows)), np.array(depths))
            dq += null @ secondary
            dq_full[:] = 0.0
            dq_full[dofs] = dq
            mujoco.mj_integratePos(model, qpos, dq_full, 1.0)
        data.qpos[:] = qpos
        mujoco.mj_kinematics(model, data)
        miss = float(np.linalg.norm(targets[effector] - data.site_xpos[site]))
        if miss > 2e-3:
            raise StartPoseError(effector, miss)
    return qpos


def _penetrations(
    model: mujoco.MjModel, data: mujoco.MjData, geom: int, bodies: set[int], dofs: np.ndarray
) -> tuple[list[np.ndarray], list[float]]:
    """The rows :math:`n_k^T J_k` (over ``dofs``) and depths of the contacts by which parts of ``bodies`` lie
    inside ``geom`` (after ``mj_kinematics``; MuJoCo's collision)."""
    mujoco.mj_collision(model, data)
    rows: list[np.ndarray] = []
    depths: list[float] = []
    jacp = np.zeros((3, model.nv))
    for c in data.contact[: data.ncon]:
        if c.dist >= 0.0 or geom not in (c.geom1, c.geom2):
            continue
        other = c.geom2 if c.geom1 == geom else c.geom1
        body = int(model.geom_bodyid[other])
        if body not in bodies:
            continue
        outward = c.frame[:3] if c.geom1 == geom else -c.frame[:3]  # the normal points from geom1 to geom2
        mujoco.mj_jac(model, data, jacp, None, c.pos, body)
        rows.append(outward @ jacp[:, dofs])
        depths.append(-float(c.dist))
    return rows, depths
