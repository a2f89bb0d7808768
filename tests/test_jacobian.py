"""Jacobian-transpose control (paper Sec. V-B, Eq. 2) against MuJoCo's own Jacobians.

For a force :math:`F` at point :math:`p`, the generalized force that emulates it is :math:`J^T F`
(``mj_jacSite`` / ``mj_jac``). An actuator with moment row :math:`m_a` (``actuator_moment``) produces
``qfrc = m_a^T u``; the three gear axes of a ball joint are orthonormal, so the actuator torques
that emulate :math:`F` exactly are :math:`u = M_{act} J^T F`, restricted to the chain's actuators,
and :math:`M_{act}[chain]^T u` reproduces :math:`J^T F` on every DOF of the chain's joints.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from _climber_helpers import fresh_model, keyframe_data, moment_matrix, random_qpos, site_jacobian
from wallclimb.control.jacobian import DofFrames, jacobian_transpose_torques
from wallclimb.model.climber import ClimberModel

SEEDS = range(8)


def _random_state(model: mujoco.MjModel, seed: int) -> tuple[mujoco.MjData, np.random.Generator]:
    rng = np.random.default_rng(seed)
    data = mujoco.MjData(model)
    data.qpos[:] = random_qpos(model, rng)
    mujoco.mj_fwdPosition(model, data)  # kinematics, com positions, transmission (actuator_moment)
    return data, rng


@pytest.fixture(scope="module")
def model() -> mujoco.MjModel:
    return fresh_model()


@pytest.mark.parametrize("seed", SEEDS)
def test_eq2_equals_mujoco_jacobian_transpose_at_effector_sites(model: mujoco.MjModel, seed: int) -> None:
    data, rng = _random_state(model, seed)
    climber = ClimberModel(model)
    frames = DofFrames(climber)
    frames.update(data)
    moment = moment_matrix(model, data)
    for e in climber.effectors:
        force = rng.normal(scale=80.0, size=3)
        jtf = site_jacobian(model, data, e.site).T @ force  # generalized force, (nv,)
        tau = jacobian_transpose_torques(
            data.site_xpos[e.site], force, frames.axis_world[e.chain], frames.anchor_world[e.chain]
        )
        expected = (moment @ jtf)[e.chain]
        np.testing.assert_allclose(tau, expected, rtol=1e-10, atol=1e-10 * np.abs(jtf).max(), err_msg=e.name)
        # The chain's actuators, pushing tau, produce exactly J^T F on the chain's DOFs.
        dofs = np.flatnonzero(np.abs(moment[e.chain]).sum(axis=0))
        assert len(dofs) == 5
        np.testing.assert_allclose(
            moment[e.chain].T @ tau, np.where(np.isin(np.arange(model.nv), dofs), jtf, 0.0), atol=1e-9
        )


@pytest.mark.parametrize("seed", SEEDS)
def test_eq2_at_any_point_of_any_body(model: mujoco.MjModel, seed: int) -> None:
    """Eq. 2 over *every* DOF that moves a body equals ``mj_jac`` at an arbitrary point on it."""
    data, rng = _random_state(model, seed)
    climber = ClimberModel(model)
    frames = DofFrames(climber)
    frames.update(data)
    moment = moment_matrix(model, data)
    for body in range(2, model.nbody):
        point = data.xpos[body] + rng.normal(scale=0.2, size=3)
        force = rng.normal(scale=50.0, size=3)
        jacp = np.zeros((3, model.nv))
        mujoco.mj_jac(model, data, jacp, None, point, body)
        moves = climber.ancestors[body]  # actuated DOFs whose joint is on the path root -> body
        tau = jacobian_transpose_torques(point, force, frames.axis_world[moves], frames.anchor_world[moves])
        np.testing.assert_allclose(tau, (moment @ (jacp.T @ force))[moves], atol=1e-9)
        # DOFs that do not move the body get nothing from MuJoCo's Jacobian either.
        np.testing.assert_allclose((moment @ (jacp.T @ force))[~moves], 0.0, atol=1e-12)


@pytest.mark.parametrize("seed", [*SEEDS, "keyframe"])
def test_dof_frames_match_mujoco(model: mujoco.MjModel, seed: int | str) -> None:
    """Axes and anchors of every actuated DOF: hinge ``xaxis``/``xanchor``; a ball's world-rotated gear."""
    data = keyframe_data(model) if seed == "keyframe" else _random_state(model, int(seed))[0]
    climber = ClimberModel(model)
    frames = DofFrames(climber)
    frames.update(data)
    for a in range(model.nu):
        j = model.actuator_trnid[a, 0]
        body = model.jnt_bodyid[j]
        jacr = np.zeros((3, model.nv))
        mujoco.mj_jacBody(model, data, None, jacr, body)  # world angular velocity per DOF
        adr = model.jnt_dofadr[j]
        if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE:
            np.testing.assert_allclose(frames.axis_world[a], data.xaxis[j], atol=1e-12)
            np.testing.assert_allclose(frames.axis_world[a], jacr[:, adr], atol=1e-12)
        else:
            # A ball's DOFs are rotations about its body's local axes: world axis = jacr columns @ gear.
            np.testing.assert_allclose(
                frames.axis_world[a], jacr[:, adr : adr + 3] @ model.actuator_gear[a, :3], atol=1e-12
            )
        np.testing.assert_allclose(np.linalg.norm(frames.axis_world[a]), 1.0, atol=1e-12)
        np.testing.assert_allclose(frames.anchor_world[a], data.xanchor[j], atol=1e-12)
        # The anchor is the joint centre: the body's own frame origin (all joints sit at pos 0).
        np.testing.assert_allclose(frames.anchor_world[a], data.xpos[body], atol=1e-12)


def test_eq2_sign_by_finite_differences(model: mujoco.MjModel) -> None:
    """Virtual work: tau . dq = F . dp for a small joint motion dq (finite differences of site_xpos)."""
    data, rng = _random_state(model, 123)
    climber = ClimberModel(model)
    frames = DofFrames(climber)
    frames.update(data)
    moment = moment_matrix(model, data)
    for e in climber.effectors:
        force = rng.normal(scale=30.0, size=3)
        tau = jacobian_transpose_torques(
            data.site_xpos[e.site], force, frames.axis_world[e.chain], frames.anchor_world[e.chain]
        )
        # Move the chain's actuators by du (joint space dq = M^T du, valid: gear rows are orthonormal).
        du = rng.normal(size=5)
        h = 1e-6
        qpos = data.qpos.copy()
        dq = moment[e.chain].T @ du
        p = []
        probe = mujoco.MjData(model)
        for sign in (-1.0, 1.0):
            q = qpos.copy()
            mujoco.mj_integratePos(model, q, sign * h * dq, 1.0)
            probe.qpos[:] = q
            mujoco.mj_kinematics(model, probe)
            p.append(probe.site_xpos[e.site].copy())
        dp = (p[1] - p[0]) / (2 * h)
        np.testing.assert_allclose(tau @ du, force @ dp, rtol=1e-6, atol=1e-6)
