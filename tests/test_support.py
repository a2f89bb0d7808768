"""Grip support (extension of paper Sec. V-C, ``control/support.py``): the holding limbs carry the trunk.

The documented equations, for the gripping points :math:`p` (one per hand, toe and heel per foot)::

    sum_p f_p = M g_up + F_p,         sum_p (p - c) x f_p = T_p
    F_p = (-k_x (c_x - x*) - d_x c'_x,  -k_y (c_y - y*) - d_y c'_y,  0)
    T_p = k_r e_R - d_r w_torso,      e_R = 1/2 sum_i R_i x e_i

solved weighted least-norm (weight 1 per hand, ``leg_weight`` per foot split over its two points),
and emulated as joint torques :math:`\\tau^s = -\\sum_p J_p^T f_p`. Truths here: numpy's solution
of those equations, velocities by finite differences of MuJoCo's ``subtree_com`` and ``xquat``,
MuJoCo's ``mj_jacSite`` and ``actuator_moment``; and the body's motion in a 1 s simulation.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from _climber_helpers import (
    fresh_model,
    grip_equalities,
    keyframe_data,
    moment_matrix,
    quat_angle,
    quat_mul,
    rotation_vector,
)
from oracles.support import SupportOracle
from wallclimb.climbing.strategy import Rule, Strategy
from wallclimb.control.support import GripSupport, SupportGains
from wallclimb.model.climber import ClimberModel
from wallclimb.model.skeleton import EFFECTORS
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation

GAINS = SupportGains(
    distribution="least-norm",
    leg_weight=2.5,
    wall_distance_kp=18.0,
    wall_distance_kd=5.0,
    lateral_kp=9.0,
    lateral_kd=4.0,
    orientation_kp=7.0,
    orientation_kd=1.5,
)


def _skew(r: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])


def _least_norm(points: np.ndarray, com: np.ndarray, weights: np.ndarray, b: np.ndarray) -> np.ndarray:
    """f = W A^T (A W A^T)^-1 b with A = [[I ...], [[p - c]x ...]], shape (k, 3)."""
    A = np.hstack([np.vstack([np.eye(3), _skew(p - com)]) for p in points])
    W = np.diag(np.repeat(weights, 3))
    f = W @ A.T @ np.linalg.solve(A @ W @ A.T, b)
    np.testing.assert_allclose(A @ f, b, rtol=1e-9, atol=1e-9 * np.abs(b).max())
    return f.reshape(-1, 3)


def _velocities_fd(model: mujoco.MjModel, data: mujoco.MjData, h: float = 1e-6) -> tuple[np.ndarray, np.ndarray]:
    """Whole-body COM velocity and torso angular velocity (world), central differences along qvel."""
    probe = mujoco.MjData(model)
    com, quat = [], []
    torso = model.body("torso").id
    for sign in (-1.0, 1.0):
        q = data.qpos.copy()
        mujoco.mj_integratePos(model, q, data.qvel, sign * h)
        probe.qpos[:] = q
        mujoco.mj_kinematics(model, probe)
        mujoco.mj_comPos(model, probe)
        com.append(probe.subtree_com[model.body("pelvis").id].copy())
        quat.append(probe.xquat[torso].copy())
    q0_inv = quat[0] * np.array([1.0, -1.0, -1.0, -1.0])
    return (com[1] - com[0]) / (2 * h), rotation_vector(quat_mul(quat[1], q0_inv)) / (2 * h)


def _expected_wrench(model: mujoco.MjModel, data: mujoco.MjData, wall_distance: float, line_y: float) -> np.ndarray:
    mass = float(model.body_mass.sum())
    com = data.subtree_com[model.body("pelvis").id]
    vcom, omega = _velocities_fd(model, data)
    R = data.xmat[model.body("torso").id].reshape(3, 3)
    e_r = 0.5 * sum(np.cross(R[:, i], np.eye(3)[i]) for i in range(3))
    g = -model.opt.gravity[2]
    force = [
        -GAINS.wall_distance_kp * mass * (com[0] - (-wall_distance)) - GAINS.wall_distance_kd * mass * vcom[0],
        -GAINS.lateral_kp * mass * (com[1] - line_y) - GAINS.lateral_kd * mass * vcom[1],
        mass * g,
    ]
    moment = GAINS.orientation_kp * mass * e_r - GAINS.orientation_kd * mass * omega
    return np.concatenate([force, moment])


def _perturbed_keyframe(seed: int) -> tuple[mujoco.MjModel, mujoco.MjData]:
    model = fresh_model()
    data = keyframe_data(model)
    rng = np.random.default_rng(seed)
    dq = rng.normal(scale=0.05, size=model.nv)  # move the whole body a little, every DOF
    mujoco.mj_integratePos(model, data.qpos, dq, 1.0)
    data.qvel[:] = rng.normal(scale=0.3, size=model.nv)
    mujoco.mj_forward(model, data)
    return model, data


HOLDING = {
    "all four": (True, True, True, True),
    "no right hand": (False, True, True, True),
    "no left foot": (True, True, True, False),
}


@pytest.mark.parametrize("holding", list(HOLDING.values()), ids=list(HOLDING))
@pytest.mark.parametrize("seed", [0, 1])
def test_grip_forces_solve_the_wrench_equations_and_torques_emulate_them(holding: tuple[bool, ...], seed: int) -> None:
    model, data = _perturbed_keyframe(seed)
    climber = ClimberModel(model)
    support = GripSupport(climber, GAINS, wall_distance_m=0.31)
    line_y = 0.02
    support.line_y_m = line_y
    oracle = SupportOracle(support)
    tau = oracle.torques(data, np.array(holding)).copy()
    b = _expected_wrench(model, data, 0.31, line_y)
    # Independent solution: every gripping point of every holding effector, with the documented weights.
    points, sites, weights, owner = [], [], [], []
    for k, (name, held) in enumerate(zip(EFFECTORS, holding, strict=True)):
        if not held:
            continue
        # The grip forces act where the wall holds the effector: the world grip site of each point
        # (obj2 of its connect equality; obj1 is the site on the effector body).
        eqs = grip_equalities(model, name)
        w = (GAINS.leg_weight if name.endswith("foot") else 1.0) / len(eqs)
        for i in eqs:
            points.append(model.site_pos[model.eq_obj2id[i]].copy())
            sites.append(model.eq_obj1id[i])
            weights.append(w)
            owner.append(k)
    com = data.subtree_com[model.body("pelvis").id]
    f = _least_norm(np.array(points), com, np.array(weights), b)
    # The per-effector grip forces (sum over its points) ...
    expected_grip = np.zeros((4, 3))
    for k, fp in zip(owner, f, strict=True):
        expected_grip[k] += fp
    # (tolerance: the implementation regularises its normal equations by 1e-6)
    np.testing.assert_allclose(oracle.grip_force, expected_grip, rtol=1e-4, atol=1e-3)
    # ... carry the weight plus the posture force ...
    np.testing.assert_allclose(oracle.grip_force.sum(axis=0), b[:3], rtol=1e-6, atol=1e-4)
    # ... and the joint torques are the Jacobian transpose (mj_jac at the grip point, on the effector's
    # body) of the reactions -f at each point.
    moment = moment_matrix(model, data)

    def point_jacobian(point: np.ndarray, site: int) -> np.ndarray:
        jacp = np.zeros((3, model.nv))
        mujoco.mj_jac(model, data, jacp, None, point, model.site_bodyid[site])
        return jacp

    qfrc = -sum(point_jacobian(p, s).T @ fp for p, s, fp in zip(points, sites, f, strict=True))
    np.testing.assert_allclose(tau, moment @ qfrc, rtol=1e-4, atol=1e-3)


def test_no_grip_no_support() -> None:
    model, data = _perturbed_keyframe(3)
    climber = ClimberModel(model)
    support = GripSupport(climber, GAINS)
    oracle = SupportOracle(support)
    np.testing.assert_array_equal(oracle.torques(data, np.zeros(4, dtype=bool)), 0.0)
    np.testing.assert_array_equal(oracle.grip_force, 0.0)


def test_body_stays_near_its_start_pose_on_four_grips() -> None:
    """All four grips from the keyframe, the full controller running, no swing for 1 s: the body stays put.

    (Without the grip support the same run sags: the COM drops about 2.5 cm and the joints turn
    about 8 degrees, so these bounds do detect a missing or wrong support.)
    """
    still = Strategy(name="still", rules=(Rule(when=("start",), then=("right_hand:swing",), delay=100.0),))
    sim = ClimbSimulation(SimulationConfig(strategy=still, duration_s=1.0))
    d = sim.data
    root, torso = sim.climber.root_body, sim.climber.torso_body
    com0 = d.subtree_com[root].copy()
    angles0 = d.actuator_length.copy()
    torso0 = d.xquat[torso].copy()
    sites = [sim.model.site(e).id for e in EFFECTORS]
    grips0 = d.site_xpos[sites].copy()
    for _ in range(round(1.0 / sim.config.control_dt_s)):
        assert sim.step_tick()
    assert all(s.is_holding for s in sim.controller.states)
    assert np.linalg.norm(d.subtree_com[root] - com0) < 5e-3
    assert math.degrees(np.abs(d.actuator_length - angles0).max()) < 1.0
    assert math.degrees(quat_angle(d.xquat[torso], torso0)) < 0.5
    np.testing.assert_allclose(d.site_xpos[sites], grips0, atol=2e-3)
