"""Gravity compensation by Jacobian transpose (paper Sec. V-C).

(a) Against MuJoCo: at zero velocity ``mj_rne`` gives the generalized gravity force ``qfrc_bias``;
    projected on the actuators (``actuator_moment``) it is the torque each DOF must exert to hold
    its subtree against gravity, which is what :meth:`GravityCompensation.limb_torques` computes.
(b) The issue's test: with the trunk held still (pelvis and torso welded to the world by an added
    equality, see ``_climber_helpers.with_trunk_welded``), a limb with *no PD* (its actuators turned
    into pure torque motors, ``gainprm = 1``, ``biasprm = 0``, ``ctrl`` = the compensation torque)
    keeps its pose within 1 degree for 1 s; without the compensation the same limb drops far more.
    Contacts are disabled in (b) so that only gravity and the joints act on the limb.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from _climber_helpers import (
    fresh_model,
    keyframe_data,
    moment_matrix,
    quat_angle,
    random_qpos,
    release_all_grips,
    scene,
    warnings_set,
    with_trunk_welded,
)
from oracles.gravity import GravityCompensation
from wallclimb.control.pd import apply_gains, reference_scaled_gains
from wallclimb.model.climber import ClimberModel
from wallclimb.model.pose import set_pose


def _gravity_torque_from_mujoco(model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
    """Actuator-space torques that cancel gravity: moment @ qfrc_bias at zero velocity."""
    assert not data.qvel.any()
    bias = np.zeros(model.nv)
    mujoco.mj_rne(model, data, 0, bias)
    return moment_matrix(model, data) @ bias


@pytest.mark.parametrize(("height_m", "mass_kg"), [(1.75, 70.0), (1.4, 40.0), (2.1, 130.0)])
@pytest.mark.parametrize("seed", [0, 1, 2, "keyframe"])
def test_limb_torques_equal_mujoco_gravity(height_m: float, mass_kg: float, seed: int | str) -> None:
    model = fresh_model(height_m, mass_kg)
    if seed == "keyframe":
        data = keyframe_data(model)
    else:
        data = mujoco.MjData(model)
        data.qpos[:] = random_qpos(model, np.random.default_rng(seed))
        mujoco.mj_fwdPosition(model, data)
    climber = ClimberModel(model)
    tau = GravityCompensation(climber).limb_torques(data)
    expected = _gravity_torque_from_mujoco(model, data)
    assert np.abs(expected).max() > 1.0  # the pose is loaded: the comparison means something
    np.testing.assert_allclose(tau, expected, rtol=1e-9, atol=1e-9)


def _hold_limb(
    effector: str, compensate: bool, angles: dict[str, float] | None = None, seconds: float = 1.0
) -> tuple[float, float, float]:
    """Run the trunk-held scene; return (max chain DOF change, trunk displacement m, trunk rotation), degrees."""
    built = scene()
    base = fresh_model()
    qpos = built.start_qpos.copy()
    if angles:
        set_pose(base, qpos, angles)
    model = with_trunk_welded(built, qpos)
    model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    apply_gains(model, reference_scaled_gains(model))
    climber = ClimberModel(model)
    e = climber.effector(effector)
    chain = e.chain
    model.actuator_gainprm[chain, 0] = 1.0  # torque motors: force = ctrl (clamped to the strength)
    model.actuator_biasprm[chain, :3] = 0.0
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    release_all_grips(model, data)
    mujoco.mj_forward(model, data)
    start = data.actuator_length.copy()
    trunk = [climber.root_body, climber.torso_body]
    trunk_pos, trunk_quat = data.xpos[trunk].copy(), data.xquat[trunk].copy()
    gravity = GravityCompensation(climber)
    others = np.setdiff1d(np.arange(model.nu), chain)
    kp = model.actuator_gainprm[:, 0]
    worst = 0.0
    for _ in range(round(seconds / model.opt.timestep)):
        tau = gravity.limb_torques(data)
        data.ctrl[others] = start[others] + tau[others] / kp[others]  # the rest: PD + compensation
        data.ctrl[chain] = tau[chain] if compensate else 0.0
        mujoco.mj_step(model, data)
        worst = max(worst, float(np.abs(data.actuator_length[chain] - start[chain]).max()))
    assert warnings_set(data) == {}
    moved = float(np.abs(data.xpos[trunk] - trunk_pos).max())
    turned = max(quat_angle(data.xquat[b], q) for b, q in zip(trunk, trunk_quat, strict=True))
    return math.degrees(worst), moved, math.degrees(turned)


ARM_OUT = {"right_shoulder_flex": math.radians(90.0), "right_elbow_flex": math.radians(45.0)}
LEG_OUT = {"left_hip_flex": math.radians(80.0), "left_knee_flex": math.radians(60.0)}


@pytest.mark.parametrize(
    ("effector", "angles"),
    [("right_hand", None), ("right_hand", ARM_OUT), ("left_foot", None), ("left_foot", LEG_OUT)],
    ids=["arm-start", "arm-forward", "leg-start", "leg-raised"],
)
def test_limb_keeps_its_pose_under_gravity_compensation(effector: str, angles: dict[str, float] | None) -> None:
    held, moved, turned = _hold_limb(effector, compensate=True, angles=angles)
    assert moved < 1e-3 and turned < 0.1  # premise: the trunk was held still
    assert held < 1.0, f"{effector} drifted {held:.3f} deg in 1 s"
    dropped, _, _ = _hold_limb(effector, compensate=False, angles=angles, seconds=0.5)
    assert dropped > 5.0, f"without compensation {effector} only moved {dropped:.3f} deg"
