"""PD control (paper Sec. V-A, Eq. 1) with reference-scaled gains (Sec. VI) and the strength limits.

Truths: the joint mass of a DOF summed here from MuJoCo's ``body_mass`` over the subtree of its
child body (walking ``body_parentid``); the joint angle of a hinge (``qpos``) or of a ball DOF (gear
axis dot the joint's rotation vector, computed from the quaternion with numpy); MuJoCo's own
``actuator_force`` after ``mj_forward`` / ``mj_step``.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from _climber_helpers import axis_angle_quat, fresh_model, keyframe_data, quat_mul, random_qpos, rotation_vector
from oracles.pd import compose
from wallclimb.control.pd import PdTargets, apply_gains, joint_masses_kg, reference_scaled_gains
from wallclimb.model.climber import ClimberModel
from wallclimb.model.skeleton import HINGES


def _subtree_mass(model: mujoco.MjModel, body: int) -> float:
    total = 0.0
    for b in range(1, model.nbody):
        k = b
        while k > 0 and k != body:
            k = model.body_parentid[k]
        if k == body:
            total += model.body_mass[b]
    return total


def _child_body(model: mujoco.MjModel, actuator: int) -> int:
    return int(model.jnt_bodyid[model.actuator_trnid[actuator, 0]])


@pytest.mark.parametrize(("height_m", "mass_kg"), [(1.75, 70.0), (1.4, 40.0), (2.1, 130.0)])
def test_gains_are_shoulder_reference_scaled_by_joint_mass(height_m: float, mass_kg: float) -> None:
    model = fresh_model(height_m, mass_kg)
    gains = reference_scaled_gains(model)
    assert set(gains) == {h.name for h in HINGES}
    shoulder = _subtree_mass(model, model.body("right_upper_arm").id)
    # The shoulder moves the whole arm: upper arm + forearm + hand.
    arm = sum(model.body_mass[model.body(f"right_{p}").id] for p in ("upper_arm", "forearm", "hand"))
    np.testing.assert_allclose(shoulder, arm, rtol=1e-12)
    for a in range(model.nu):
        ratio = _subtree_mass(model, _child_body(model, a)) / shoulder
        kp, kd = gains[model.actuator(a).name]
        np.testing.assert_allclose((kp, kd), (200.0 * ratio, 20.0 * ratio), rtol=1e-12, err_msg=model.actuator(a).name)
    for side in ("right", "left"):
        np.testing.assert_allclose(gains[f"{side}_shoulder_abd"], (200.0, 20.0), rtol=1e-12)
    # The mass the spine moves is everything above the pelvis: its gains are far the largest.
    assert max(gains, key=lambda n: gains[n][0]).startswith("spine")
    masses = joint_masses_kg(model)
    for a in range(model.nu):
        np.testing.assert_allclose(masses[model.actuator(a).name], _subtree_mass(model, _child_body(model, a)))


def _dof_angle_and_rate(model: mujoco.MjModel, data: mujoco.MjData, a: int) -> tuple[float, float]:
    j = model.actuator_trnid[a, 0]
    qa, va = model.jnt_qposadr[j], model.jnt_dofadr[j]
    if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE:
        return float(data.qpos[qa]), float(data.qvel[va])
    gear = model.actuator_gear[a, :3]
    return float(gear @ rotation_vector(data.qpos[qa : qa + 4])), float(gear @ data.qvel[va : va + 3])


def _expected_force(model: mujoco.MjModel, data: mujoco.MjData, gains: dict[str, tuple[float, float]]) -> np.ndarray:
    out = np.zeros(model.nu)
    for a in range(model.nu):
        kp, kd = gains[model.actuator(a).name]
        q, qd = _dof_angle_and_rate(model, data, a)
        lo, hi = model.actuator_forcerange[a]
        out[a] = np.clip(kp * (data.ctrl[a] - q) - kd * qd, lo, hi)
    return out


@pytest.mark.parametrize("seed", range(4))
def test_actuator_force_is_eq1_clamped_to_strength(seed: int) -> None:
    model = fresh_model()
    gains = reference_scaled_gains(model)
    apply_gains(model, gains)
    rng = np.random.default_rng(seed)
    data = mujoco.MjData(model)
    data.qpos[:] = random_qpos(model, rng, max_ball_angle_rad=2.0)
    data.qvel[:] = rng.normal(scale=1.0, size=model.nv)
    data.ctrl[:] = rng.normal(scale=0.8, size=model.nu)
    mujoco.mj_forward(model, data)
    expected = _expected_force(model, data, gains)
    np.testing.assert_allclose(data.actuator_force, expected, rtol=1e-9, atol=1e-9)
    limit = model.actuator_forcerange[:, 1]
    assert np.any(np.abs(expected) >= limit - 1e-12)  # some clamped ...
    assert np.any(np.abs(expected) < 0.5 * limit)  # ... some not


def test_pd_acts_at_every_physics_step() -> None:
    """With ``ctrl`` held constant, each ``mj_step`` recomputes Eq. 1 from that step's state."""
    model = fresh_model()
    gains = reference_scaled_gains(model)
    apply_gains(model, gains)
    data = keyframe_data(model)
    for eq in range(model.neq):
        data.eq_active[eq] = 0  # let go: the body falls and the joints move
    data.ctrl[:] = data.actuator_length + 0.05
    forces = []
    for _ in range(20):
        before = mujoco.MjData(model)
        before.qpos[:], before.qvel[:], before.ctrl[:] = data.qpos, data.qvel, data.ctrl
        mujoco.mj_step(model, data)
        np.testing.assert_allclose(data.actuator_force, _expected_force(model, before, gains), rtol=1e-9, atol=1e-9)
        forces.append(data.actuator_force.copy())
    assert np.abs(forces[-1] - forces[0]).max() > 0.1  # the force followed the state


def test_compose_emulates_a_feedforward_torque() -> None:
    """At the target and at rest the actuators exert exactly the feed-forward torque (ctrl += tau_ff / kp)."""
    model = fresh_model()
    apply_gains(model, reference_scaled_gains(model))
    data = keyframe_data(model)
    pd = PdTargets(ClimberModel(model), data)
    pd.capture(np.arange(model.nu))  # hold the current pose
    rng = np.random.default_rng(7)
    limit = model.actuator_forcerange[:, 1]
    ff = rng.uniform(-0.5, 0.5, model.nu) * limit
    compose(pd, ff, data.ctrl)
    mujoco.mj_forward(model, data)
    np.testing.assert_allclose(data.actuator_force, ff, rtol=1e-7, atol=1e-9)
    # Beyond the strength the total joint torque is clamped.
    compose(pd, 3.0 * limit, data.ctrl)
    mujoco.mj_forward(model, data)
    np.testing.assert_allclose(data.actuator_force, limit)


def _quat_inverse(q: np.ndarray) -> np.ndarray:
    return np.array([q[0], -q[1], -q[2], -q[3]]) / float(q @ q)


@pytest.mark.parametrize("seed", range(3))
def test_pd_targets_drive_each_joint_to_its_target_pose(seed: int) -> None:
    """Eq. 1 towards a pose {dof: angle}: hinges by angle error; a ball by its geodesic rotation error.

    A ball's target orientation is exp(sum_k angle_k gear_k); its error is the rotation vector of
    q^-1 q_target (child frame), and actuator k pushes kp gear_k . error - kd gear_k . omega.
    """
    model = fresh_model()
    gains = reference_scaled_gains(model)
    apply_gains(model, gains)
    rng = np.random.default_rng(seed)
    data = mujoco.MjData(model)
    data.qpos[:] = random_qpos(model, rng, max_ball_angle_rad=2.0)
    data.qvel[:] = rng.normal(scale=0.5, size=model.nv)
    mujoco.mj_forward(model, data)
    angles = {h.name: float(rng.uniform(*np.radians(h.range_deg))) for h in HINGES}
    pd = PdTargets(ClimberModel(model), data)
    pd.apply(pd.pose(model, np.arange(model.nu), angles))
    compose(pd, np.zeros(model.nu), data.ctrl)
    mujoco.mj_forward(model, data)
    expected = np.zeros(model.nu)
    for a in range(model.nu):
        name = model.actuator(a).name
        kp, kd = gains[name]
        j = model.actuator_trnid[a, 0]
        qa, va = model.jnt_qposadr[j], model.jnt_dofadr[j]
        if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE:
            torque = kp * (angles[name] - data.qpos[qa]) - kd * data.qvel[va]
        else:
            rotvec = sum(
                angles[model.actuator(b).name] * model.actuator_gear[b, :3]
                for b in range(model.nu)
                if model.actuator_trnid[b, 0] == j
            )
            target = axis_angle_quat(rotvec, float(np.linalg.norm(rotvec)))
            q = data.qpos[qa : qa + 4]
            error = rotation_vector(quat_mul(_quat_inverse(q), target))
            gear = model.actuator_gear[a, :3]
            torque = kp * gear @ error - kd * gear @ data.qvel[va : va + 3]
        expected[a] = np.clip(torque, *model.actuator_forcerange[a])
    np.testing.assert_allclose(data.actuator_force, expected, rtol=1e-7, atol=1e-7)


def test_pd_targets_need_gains() -> None:
    model = fresh_model()
    with pytest.raises(ValueError, match="kp"):
        PdTargets(ClimberModel(model), mujoco.MjData(model))  # the built model's actuators have zero gains


def test_pd_tracks_a_target_on_a_held_limb() -> None:
    """Eq. 1 converges: a limb with the reference gains moves to a step target (trunk on its grips)."""
    model = fresh_model()
    apply_gains(model, reference_scaled_gains(model))
    data = keyframe_data(model)
    climber = ClimberModel(model)
    e = climber.effector("right_hand")
    data.eq_active[e.grip_eq] = 0
    model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_GRAVITY | mujoco.mjtDisableBit.mjDSBL_CONTACT
    target = data.actuator_length.copy()
    target[e.chain[3]] += 0.3  # elbow flexion by 0.3 rad
    data.ctrl[:] = target
    mujoco.mj_step(model, data, nstep=1500)
    np.testing.assert_allclose(data.actuator_length[e.chain[3]], target[e.chain[3]], atol=0.02)


def test_spring_bound_caps_the_pd_spring_at_a_fraction_of_strength() -> None:
    """At rest, far from its target, a bounded DOF exerts ff + alpha * strength; an unbounded one more."""
    model = fresh_model()
    apply_gains(model, reference_scaled_gains(model))
    data = keyframe_data(model)
    bounds = {"spine_bend": 0.5, "right_elbow_flex": 0.25, "left_hip_rot": 0.4}
    pd = PdTargets(ClimberModel(model), data, bounds)
    angles = {name: 0.6 for name in bounds} | {"left_elbow_flex": 0.6}
    pd.capture(np.arange(model.nu))
    pd.apply(pd.pose(model, np.array([model.actuator(n).id for n in angles]), angles))
    limit = model.actuator_forcerange[:, 1]
    ff = np.full(model.nu, 0.1) * limit
    compose(pd, ff, data.ctrl)
    data.qvel[:] = 0.0
    mujoco.mj_forward(model, data)
    for name, alpha in bounds.items():
        a = model.actuator(name).id
        err = data.ctrl[a] - data.actuator_length[a] - ff[a] / model.actuator_gainprm[a, 0]
        assert abs(err) == pytest.approx(alpha * limit[a] / model.actuator_gainprm[a, 0], rel=1e-9)
        assert abs(data.actuator_force[a] - ff[a]) == pytest.approx(alpha * limit[a], rel=1e-7)
    free = model.actuator("left_elbow_flex").id
    assert abs(data.actuator_force[free] - ff[free]) > 0.25 * limit[free]  # its spring is not bounded


def test_spring_bounds_are_validated() -> None:
    model = fresh_model()
    apply_gains(model, reference_scaled_gains(model))
    data = keyframe_data(model)
    with pytest.raises(ValueError, match="spring bounds"):
        PdTargets(ClimberModel(model), data, {"nose_flex": 0.5})
    with pytest.raises(ValueError, match="spring bounds"):
        PdTargets(ClimberModel(model), data, {"spine_bend": 1.5})


@pytest.mark.parametrize(("height_m", "mass_kg"), [(1.75, 70.0), (1.4, 40.0), (2.1, 130.0), (1.4, 130.0)])
def test_reference_gains_scale_by_dynamic_similarity(height_m: float, mass_kg: float) -> None:
    """Under gravity torques scale with m g h and times with sqrt(h / g): kp / (m h) and kd / (m h^1.5)
    are the same for every size, and the 1.75 m / 70 kg reference adult gets the paper's 200 and 20."""
    from wallclimb.control.pd import size_scaled_reference_gains
    from wallclimb.model.anthropometry import BodyDimensions

    kp, kd = size_scaled_reference_gains(BodyDimensions(height_m, mass_kg))
    assert kp / (mass_kg * height_m) == pytest.approx(200.0 / (70.0 * 1.75), rel=1e-12)
    assert kd / (mass_kg * height_m**1.5) == pytest.approx(20.0 / (70.0 * 1.75**1.5), rel=1e-12)
    # Hence the closed-loop time constant kd / kp scales as sqrt(h), the natural time of a pendulum.
    assert (kd / kp) / np.sqrt(height_m) == pytest.approx(0.1 / np.sqrt(1.75), rel=1e-12)


def test_following_joints_get_damping_only_and_captured_ones_hold() -> None:
    """follow(on) makes a joint's target its current pose (the control equals its length, no pull);
    capture of some joints holds just those at their captured pose and leaves the others following."""
    model = fresh_model()
    apply_gains(model, reference_scaled_gains(model))
    data = keyframe_data(model)
    climber = ClimberModel(model)
    pd = PdTargets(climber, data)
    everything = np.arange(model.nu)
    pd.follow(everything, True)
    arm = climber.effector("right_hand").chain
    pd.capture(arm)
    held_length = data.actuator_length.copy()
    held_qpos = data.qpos.copy()
    data.qpos[:] = random_qpos(model, np.random.default_rng(3), max_ball_angle_rad=0.4)
    mujoco.mj_forward(model, data)
    zero = np.zeros(model.nu)
    compose(pd, zero, data.ctrl)
    others = np.setdiff1d(everything, arm)
    # Following: no pull, the control is the actuator's current length (its force is damping only).
    np.testing.assert_allclose(data.ctrl[others], data.actuator_length[others], atol=1e-12)
    # Captured: hinges target their captured angle, balls their captured orientation (geodesic error).
    balls = [b for b in climber.ball_joints if set(b.actuators) <= set(arm.tolist())]
    ball_acts = {int(a) for b in balls for a in b.actuators}
    hinges = [int(a) for a in arm if int(a) not in ball_acts]
    assert hinges and balls
    np.testing.assert_allclose(data.ctrl[hinges], held_length[hinges], atol=1e-12)
    for b in balls:
        q = data.qpos[b.qposadr : b.qposadr + 4]
        qd = held_qpos[b.qposadr : b.qposadr + 4]
        err = rotation_vector(quat_mul(q * np.array([1.0, -1.0, -1.0, -1.0]), qd))
        np.testing.assert_allclose(data.ctrl[b.actuators] - data.actuator_length[b.actuators], b.gear @ err, atol=1e-9)
        assert np.linalg.norm(err) > 0.05
    # And following again: the arm lets go too.
    pd.follow(arm, True)
    compose(pd, zero, data.ctrl)
    np.testing.assert_allclose(data.ctrl, data.actuator_length, atol=1e-12)


def test_applying_a_pose_to_one_limb_leaves_a_following_limb_following() -> None:
    """A leg entering Swinging (apply its pose) while an arm reaches (follows): the arm keeps damping only."""
    model = fresh_model()
    apply_gains(model, reference_scaled_gains(model))
    data = keyframe_data(model)
    climber = ClimberModel(model)
    pd = PdTargets(climber, data)
    pd.capture(np.arange(model.nu))
    arm = climber.effector("left_hand").chain
    leg = climber.effector("right_foot").chain
    pd.follow(arm, True)
    pd.apply(pd.pose(model, leg, {"right_knee_flex": 1.0, "right_hip_flex": 0.5}))
    data.qpos[:] = random_qpos(model, np.random.default_rng(8), max_ball_angle_rad=0.4)
    mujoco.mj_forward(model, data)
    compose(pd, np.zeros(model.nu), data.ctrl)
    np.testing.assert_allclose(data.ctrl[arm], data.actuator_length[arm], atol=1e-12)
    knee = model.actuator("right_knee_flex").id
    assert data.ctrl[knee] == pytest.approx(1.0)
