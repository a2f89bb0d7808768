"""Try-to-touch-wall control (paper Sec. V-D, Eq. 3): :math:`F = k_p (p_w - p) - k_d \\dot p`.

Truths: the effector position from ``site_xpos``, its velocity by central finite differences of
``site_xpos`` along ``qvel`` (``mj_integratePos``), the wall projection :math:`p_w = (0, p_y, p_z)`
on the face :math:`x = 0` (poses kept in front of the face, away from its edges), the limb mass as
the sum of MuJoCo's ``body_mass`` of its three bodies, MuJoCo's ``mj_jacSite`` for the emulating
torques, and MuJoCo's contact list for "touches".
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from _climber_helpers import (
    chain_dofs,
    contact_between,
    fresh_model,
    grip_equalities,
    keyframe_data,
    moment_matrix,
    move_site,
    random_qpos,
    scene,
    site_jacobian,
    warnings_set,
    with_trunk_welded,
)
from oracles.gravity import GravityCompensation
from oracles.touch_wall import TouchWallOracle
from wallclimb.control.pd import apply_gains, reference_scaled_gains
from wallclimb.control.touch_wall import TouchWallControl, TouchWallGains
from wallclimb.model.climber import ClimberModel
from wallclimb.model.skeleton import EFFECTORS, limb_bodies, limb_chain

GAINS = TouchWallGains(kp_per_kg=120.0, kd_per_kg=9.0)


def _limb_mass(model: mujoco.MjModel, effector: str) -> float:
    return float(sum(model.body_mass[model.body(b).id] for b in limb_bodies(effector)))


def _site_velocity_fd(model: mujoco.MjModel, data: mujoco.MjData, site: int, h: float = 1e-6) -> np.ndarray:
    """d site_xpos / dt along the current qvel, by central differences."""
    probe = mujoco.MjData(model)
    p = []
    for sign in (-1.0, 1.0):
        q = data.qpos.copy()
        mujoco.mj_integratePos(model, q, data.qvel, sign * h)
        probe.qpos[:] = q
        mujoco.mj_kinematics(model, probe)
        p.append(probe.site_xpos[site].copy())
    return (p[1] - p[0]) / (2 * h)


def _random_state_in_front_of_the_wall(model: mujoco.MjModel, rng: np.random.Generator) -> mujoco.MjData:
    """Random pose and velocity, lifted so that every effector faces the wall's face (not beyond an edge)."""
    data = mujoco.MjData(model)
    data.qpos[:] = random_qpos(model, rng)
    mujoco.mj_kinematics(model, data)
    lowest = min(data.site_xpos[model.site(e).id][2] for e in EFFECTORS)
    data.qpos[2] += max(0.0, 0.3 - lowest)
    data.qvel[:] = rng.normal(scale=0.8, size=model.nv)
    mujoco.mj_forward(model, data)
    return data


@pytest.mark.parametrize("seed", range(4))
def test_eq3_force_against_finite_differences(seed: int) -> None:
    model = fresh_model()
    rng = np.random.default_rng(seed)
    data = _random_state_in_front_of_the_wall(model, rng)
    climber = ClimberModel(model)
    touch = TouchWallOracle(TouchWallControl(climber, GAINS))
    for e in climber.effectors:
        p = data.site_xpos[e.site].copy()
        wall_point = np.array([0.0, p[1], p[2]])
        v = _site_velocity_fd(model, data, e.site)
        mass = _limb_mass(model, e.name)
        expected = GAINS.kp_per_kg * mass * (wall_point - p) - GAINS.kd_per_kg * mass * v
        np.testing.assert_allclose(touch.force(data, e), expected, rtol=1e-6, atol=1e-6, err_msg=e.name)


@pytest.mark.parametrize("effector", EFFECTORS)
def test_eq3_at_rest_points_straight_at_the_wall(effector: str) -> None:
    """Zero velocity: F is normal to the wall, towards it, with magnitude k_p times the distance."""
    model = fresh_model()
    data = keyframe_data(model)
    climber = ClimberModel(model)
    e = climber.effector(effector)
    dofs = chain_dofs(model, effector, limb_chain(effector))
    for gap in (0.01, 0.05, 0.2):
        data.qpos[:] = move_site(model, model.key("start").qpos, e.site, data.site_xpos[e.site] - (gap, 0, 0), dofs)
        data.qvel[:] = 0.0
        mujoco.mj_forward(model, data)
        distance = -data.site_xpos[e.site][0]
        force = TouchWallOracle(TouchWallControl(climber, GAINS)).force(data, e)
        np.testing.assert_allclose(force[1:], 0.0, atol=1e-9)
        np.testing.assert_allclose(force[0], GAINS.kp_per_kg * _limb_mass(model, effector) * distance, rtol=1e-9)
        assert force[0] > 0  # towards the wall (+x)


def test_target_stays_on_the_wall_face() -> None:
    """Below the wall's bottom edge the closest wall point is on the edge: the force lifts the effector."""
    model = fresh_model()
    data = keyframe_data(model)
    data.qpos[2] -= data.site_xpos[model.site("left_foot").id][2] + 0.1  # the feet 10 cm below the wall
    data.qvel[:] = 0.0
    mujoco.mj_forward(model, data)
    climber = ClimberModel(model)
    e = climber.effector("left_foot")
    z = data.site_xpos[e.site][2]
    assert z < -0.05
    force = TouchWallOracle(TouchWallControl(climber, GAINS)).force(data, e)
    kp = GAINS.kp_per_kg * _limb_mass(model, "left_foot")
    assert force[2] >= kp * (0.0 - z) - 1e-9  # pulled up at least to the wall's bottom edge (z = 0)
    assert force[0] > 0


@pytest.mark.parametrize(("axis", "side"), [(1, 1.0), (1, -1.0), (2, 1.0)], ids=["beyond +y", "beyond -y", "above top"])
def test_target_is_clamped_to_the_face_beside_and_above_the_wall(axis: int, side: float) -> None:
    """An effector beyond the wall's side edge (or above its top) is pulled back to the face, not
    along the plane x = 0 where there is no wall. The face's extent: MuJoCo's wall box."""
    model = fresh_model()
    data = keyframe_data(model)
    wall = model.geom("wall").id
    centre, half = model.geom_pos[wall], model.geom_size[wall]
    edge = centre[axis] + side * half[axis]
    climber = ClimberModel(model)
    e = climber.effector("right_hand")
    data.qpos[axis] += edge - data.site_xpos[e.site][axis] + side * 0.3  # the hand 30 cm past the edge
    data.qvel[:] = 0.0
    mujoco.mj_forward(model, data)
    p = data.site_xpos[e.site].copy()
    assert side * (p[axis] - edge) == pytest.approx(0.3)
    force = TouchWallOracle(TouchWallControl(climber, GAINS)).force(data, e)
    target = p + force / (GAINS.kp_per_kg * _limb_mass(model, "right_hand"))  # at rest: F = kp (target - p)
    assert target[0] == pytest.approx(centre[0] - half[0], abs=1e-9)  # on the face
    # on the face's extent, within 10 cm of its edge
    assert side * (target[axis] - edge) <= 0.0
    assert side * (target[axis] - edge) > -0.1
    other = 3 - axis
    assert target[other] == pytest.approx(p[other], abs=1e-9)  # the other coordinate is kept


@pytest.mark.parametrize("seed", range(3))
def test_touch_torques_are_jt_of_the_eq3_force(seed: int) -> None:
    model = fresh_model()
    rng = np.random.default_rng(100 + seed)
    data = _random_state_in_front_of_the_wall(model, rng)
    climber = ClimberModel(model)
    touch = TouchWallOracle(TouchWallControl(climber, GAINS))
    moment = moment_matrix(model, data)
    for e in climber.effectors:
        force = touch.force(data, e)
        expected = (moment @ (site_jacobian(model, data, e.site).T @ force))[e.chain]
        np.testing.assert_allclose(touch.torques(data, e), expected, rtol=1e-9, atol=1e-9)


def _reach_for_wall(effector: str, gap_m: float, touch_on: bool, seconds: float = 0.5) -> tuple[float | None, float]:
    """Trunk welded, the other three grips held; ``effector`` released ``gap_m`` off the wall.

    Per physics step (the paper's Reached state): the chain's PD target is its current pose (damping
    only), feed-forward = gravity compensation (+ the touch-wall torques if ``touch_on``). Returns
    (time of the first effector-wall contact or None, the geom's initial distance to the wall).
    """
    built = scene()
    probe = fresh_model()
    site = probe.site(effector).id
    start = keyframe_data(probe).site_xpos[site]
    qpos = move_site(
        probe, built.start_qpos, site, start - (gap_m, 0.0, 0.0), chain_dofs(probe, effector, limb_chain(effector))
    )
    model = with_trunk_welded(built, qpos)
    apply_gains(model, reference_scaled_gains(model))
    climber = ClimberModel(model)
    e = climber.effector(effector)
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    eqs = grip_equalities(model, effector)
    assert eqs and all(data.eq_active[eqs])
    data.eq_active[eqs] = 0  # let go with this effector only
    mujoco.mj_forward(model, data)
    gap = mujoco.mj_geomDistance(model, data, e.geom, climber.wall_geom, 1.0, None)
    gravity = GravityCompensation(climber)
    touch = TouchWallOracle(TouchWallControl(climber, GAINS))
    kp = model.actuator_gainprm[:, 0]
    hold = data.actuator_length.copy()  # the rest of the body: PD to its start pose
    for _ in range(round(seconds / model.opt.timestep)):
        ff = gravity.limb_torques(data).copy()
        if touch_on:
            ff[e.chain] += touch.torques(data, e)
        target = hold.copy()
        target[e.chain] = data.actuator_length[e.chain]  # the reaching chain: damping only
        data.ctrl[:] = target + ff / kp  # actuator force = kp (ctrl - q) - kd qdot = ff - kd qdot on the chain
        mujoco.mj_step(model, data)
        if contact_between(model, data, e.geom, climber.wall_geom):
            assert warnings_set(data) == {}
            return float(data.time), gap
    assert warnings_set(data) == {}
    return None, gap


@pytest.mark.parametrize("effector", ["right_hand", "left_foot"])
def test_free_effector_a_few_cm_from_the_wall_touches_it(effector: str) -> None:
    touched_at, gap = _reach_for_wall(effector, 0.04, touch_on=True)
    assert gap > 0.02  # it really started off the wall
    assert touched_at is not None and touched_at < 0.4, f"{effector} did not touch the wall"
    # Control: with gravity compensation and damping alone the effector stays off the wall.
    untouched, _ = _reach_for_wall(effector, 0.04, touch_on=False)
    assert untouched is None
