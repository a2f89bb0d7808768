"""Jacobian-transpose control (paper Sec. V-B, Eq. 2) as the controller computes it, against MuJoCo.

Eq. 2, :math:`\\tau_i = a_i \\cdot ((p - q_i) \\times F)`, is written out in the C hot path
(``_hotpath.c``: ``wc_frames`` computes the world DOF axes :math:`a_i`, ``point_force`` the sum);
the Python reference classes get the same :math:`J^T F` from MuJoCo's ``mj_applyFT``. Here the hot
path's own numbers are checked against MuJoCo's Jacobians on random configurations: its DOF axes
against ``mj_jacBody``, its touch-wall torques against ``mj_jacSite`` mapped through the actuator
moment matrix, and their sign by virtual work (finite differences of ``site_xpos``).
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from _climber_helpers import moment_matrix, random_qpos, site_jacobian
from wallclimb.climbing.loader import load_strategy
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation

SEEDS = range(6)


@pytest.fixture(scope="module")
def sim() -> ClimbSimulation:
    return ClimbSimulation(SimulationConfig(strategy=load_strategy("crosswise"), duration_s=1.0))


def _random_state(sim: ClimbSimulation, seed: int) -> np.random.Generator:
    rng = np.random.default_rng(seed)
    sim.data.qpos[:] = random_qpos(sim.model, rng)
    sim.data.qvel[:] = 0.0
    mujoco.mj_forward(sim.model, sim.data)
    return rng


def _touch_torques(sim: ClimbSimulation, effector: int) -> tuple[np.ndarray, np.ndarray]:
    """The hot path's feed-forward with and without ``effector``'s touch-wall force: (J^T F, F)."""
    hot = sim.controller.hot
    hot.set_reaching([])
    hot.tick()
    without = hot.feedforward.copy()
    hot.set_reaching([effector])
    hot.tick()
    force = hot.touch_forces[0].copy()
    with_touch = hot.feedforward.copy()
    hot.set_reaching([])
    return with_touch - without, force


@pytest.mark.parametrize("seed", [*SEEDS, "keyframe"])
def test_hot_path_dof_axes_are_mujocos(sim: ClimbSimulation, seed: int | str) -> None:
    """Hinge: ``xaxis`` (= its ``mj_jacBody`` angular column); ball: the body's angular Jacobian times the gear."""
    m, d = sim.model, sim.data
    if seed == "keyframe":
        mujoco.mj_resetDataKeyframe(m, d, m.key("start").id)
        mujoco.mj_forward(m, d)
    else:
        _random_state(sim, int(seed))
    hot = sim.controller.hot
    hot.tick()
    for a in range(m.nu):
        j = m.actuator_trnid[a, 0]
        jacr = np.zeros((3, m.nv))
        mujoco.mj_jacBody(m, d, None, jacr, m.jnt_bodyid[j])
        adr = m.jnt_dofadr[j]
        if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE:
            np.testing.assert_allclose(hot.axis_world[a], d.xaxis[j], atol=1e-12)
            np.testing.assert_allclose(hot.axis_world[a], jacr[:, adr], atol=1e-12)
        else:
            np.testing.assert_allclose(hot.axis_world[a], jacr[:, adr : adr + 3] @ m.actuator_gear[a, :3], atol=1e-12)
        assert np.linalg.norm(hot.axis_world[a]) == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize("seed", SEEDS)
def test_hot_path_eq2_is_mujocos_jacobian_transpose(sim: ClimbSimulation, seed: int) -> None:
    """The touch-wall torques of each limb: ``M_act J_site^T F`` on its chain, nothing elsewhere."""
    _random_state(sim, seed)
    m, d = sim.model, sim.data
    moment = moment_matrix(m, d)
    for i, e in enumerate(sim.climber.effectors):
        tau, force = _touch_torques(sim, i)
        assert np.linalg.norm(force) > 1.0
        jtf = site_jacobian(m, d, e.site).T @ force
        expected = np.zeros(m.nu)
        expected[e.chain] = (moment @ jtf)[e.chain]
        np.testing.assert_allclose(tau, expected, rtol=1e-9, atol=1e-9 * np.abs(jtf).max(), err_msg=e.name)
        # The chain's actuators, pushing tau, produce exactly J^T F on the DOFs of the chain's joints.
        dofs = np.flatnonzero(np.abs(moment[e.chain]).sum(axis=0))
        assert len(dofs) == 5
        np.testing.assert_allclose(moment.T @ tau, np.where(np.isin(np.arange(m.nv), dofs), jtf, 0.0), atol=1e-9)


def test_hot_path_eq2_sign_by_virtual_work(sim: ClimbSimulation) -> None:
    """tau . du = F . dp for a small motion du of the chain's actuators (finite differences)."""
    rng = _random_state(sim, 123)
    m, d = sim.model, sim.data
    moment = moment_matrix(m, d)
    probe = mujoco.MjData(m)
    for i, e in enumerate(sim.climber.effectors):
        tau, force = _touch_torques(sim, i)
        du = np.zeros(m.nu)
        du[e.chain] = rng.normal(size=len(e.chain))
        h = 1e-6
        p = []
        for sign in (-1.0, 1.0):
            q = d.qpos.copy()
            mujoco.mj_integratePos(m, q, sign * h * (moment.T @ du), 1.0)
            probe.qpos[:] = q
            mujoco.mj_kinematics(m, probe)
            p.append(probe.site_xpos[e.site].copy())
        dp = (p[1] - p[0]) / (2 * h)
        assert tau @ du == pytest.approx(force @ dp, rel=1e-6, abs=1e-6)
