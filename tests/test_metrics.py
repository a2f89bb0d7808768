"""``simulation/metrics.py`` on states built to make each figure large and known.

Truths: MuJoCo's geom poses against the wall box (``tests/_independent.py``), the torso's world
quaternion, MuJoCo's own clamping of actuator forces to ``actuator_forcerange``, and the whole-body
COM MuJoCo computes for a pose moved by a known amount.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from _climber_helpers import axis_angle_quat, fresh_model, keyframe_data, quat_mul
from _independent import max_penetration_m, yaw_roll_deg
from wallclimb.control.pd import apply_gains, reference_scaled_gains
from wallclimb.model.climber import ClimberModel
from wallclimb.simulation.metrics import ClimbMetrics


def _setup() -> tuple[mujoco.MjModel, mujoco.MjData, ClimberModel]:
    model = fresh_model()
    apply_gains(model, reference_scaled_gains(model))
    data = keyframe_data(model)
    return model, data, ClimberModel(model)


def _move_root(model: mujoco.MjModel, data: mujoco.MjData, shift_m=(0.0, 0.0, 0.0), turn=None) -> None:  # type: ignore[no-untyped-def]
    """Translate (and turn, about the root's origin) the whole body, then recompute MuJoCo's data."""
    data.qpos[0:3] += np.asarray(shift_m)
    if turn is not None:
        data.qpos[3:7] = quat_mul(turn, data.qpos[3:7])
    mujoco.mj_forward(model, data)


@pytest.mark.parametrize("push_m", [0.01, 0.03])
def test_penetration_is_the_deepest_geom_past_the_wall_face(push_m: float) -> None:
    model, data, climber = _setup()
    metrics = ClimbMetrics(climber, data, 0.5)
    start = max_penetration_m(model, data)
    _move_root(model, data, (push_m, 0.0, 0.0))  # the whole body pushed into the wall
    expected = max_penetration_m(model, data)
    assert expected > start + push_m - 1e-3  # the deepest geom went in by the push
    metrics.sample(data)
    assert metrics.max_wall_penetration_m == pytest.approx(expected, abs=2e-4)
    # A maximum: pulled back out, the figure stays.
    _move_root(model, data, (-push_m - 0.1, 0.0, 0.0))
    assert max_penetration_m(model, data) == 0.0
    metrics.sample(data)
    assert metrics.max_wall_penetration_m == pytest.approx(expected, abs=2e-4)


def test_floor_contact_is_not_wall_penetration() -> None:
    """The body sunk into the floor (its lowest geom centre at z = 0), away from the wall."""
    model, data, climber = _setup()
    lowest = min(data.geom_xpos[g][2] for g in range(model.ngeom) if model.geom_bodyid[g] > 0)
    _move_root(model, data, (-0.5, 0.0, -lowest))
    floor = model.geom("floor").id
    depths = [-data.contact.dist[i] for i in range(data.ncon) if floor in data.contact.geom[i]]
    assert depths and max(depths) > 0.02
    metrics = ClimbMetrics(climber, data, 0.5)
    metrics.sample(data)
    assert metrics.max_wall_penetration_m == 0.0


def test_no_contact_no_penetration() -> None:
    model, data, climber = _setup()
    _move_root(model, data, (-0.5, 0.0, 0.0))
    metrics = ClimbMetrics(climber, data, 0.5)
    metrics.sample(data)
    assert data.ncon == 0 or max_penetration_m(model, data) == 0.0
    assert metrics.max_wall_penetration_m == 0.0


@pytest.mark.parametrize(
    ("axis", "angle_deg"),
    [((0, 0, 1), 35.0), ((0, 0, 1), -50.0), ((1, 0, 0), 25.0), ((1, 0, 0), -40.0), ((1, 2, 3), 60.0)],
)
def test_torso_yaw_and_roll_from_the_torso_quaternion(axis: tuple[int, int, int], angle_deg: float) -> None:
    """The body turned about the vertical (yaw) or the wall normal (roll) by a known angle."""
    model, data, climber = _setup()
    _move_root(model, data, (-1.0, 0.0, 0.0), axis_angle_quat(np.array(axis), np.radians(angle_deg)))
    metrics = ClimbMetrics(climber, data, 0.5)
    metrics.sample(data)
    yaw, roll = yaw_roll_deg(data.xquat[climber.torso_body])
    assert metrics.max_torso_yaw_deg == pytest.approx(yaw, abs=1e-9)
    assert metrics.max_torso_roll_deg == pytest.approx(roll, abs=1e-9)
    if axis == (0, 0, 1):
        assert yaw > abs(angle_deg) - 15.0  # the keyframe torso faces the wall within a few degrees
    elif axis == (1, 0, 0):
        assert roll > abs(angle_deg) - 15.0


def test_roll_of_a_torso_on_its_side_is_90_degrees() -> None:
    model, data, climber = _setup()
    _move_root(model, data, (-1.0, 0.0, 0.0))
    torso = data.xquat[climber.torso_body].copy()
    # Turn the whole body so that the torso's lateral axis points straight up.
    lateral = quat_mul(torso, np.array([0.0, 0.0, 1.0, 0.0]))
    lateral = quat_mul(lateral, torso * np.array([1.0, -1.0, -1.0, -1.0]))[1:]
    axis = np.cross(lateral, [0.0, 0.0, 1.0])
    angle = np.arccos(np.clip(lateral @ [0.0, 0.0, 1.0], -1.0, 1.0))
    _move_root(model, data, turn=axis_angle_quat(axis, angle))
    metrics = ClimbMetrics(climber, data, 0.5)
    metrics.sample(data)
    assert metrics.max_torso_roll_deg == pytest.approx(90.0, abs=1e-6)


def test_a_fresh_meter_reads_zero() -> None:
    """Before any tick (a run stopped at once): no height gained, nothing sampled, nothing saturated."""
    _, data, climber = _setup()
    metrics = ClimbMetrics(climber, data, 0.5)
    assert metrics.height_gain_m == 0.0 and metrics.max_height_gain_m == 0.0
    assert metrics.samples == 0 and not metrics.saturated_fraction.any()
    assert metrics.fell is False and metrics.fall_time_s is None


def test_attitude_figures_are_maxima_over_samples() -> None:
    model, data, climber = _setup()
    metrics = ClimbMetrics(climber, data, 0.5)
    q0 = data.qpos.copy()
    seen = []
    for deg in (10.0, 45.0, 5.0):
        data.qpos[:] = q0
        _move_root(model, data, (-1.0, 0.0, 0.0), axis_angle_quat(np.array([0.3, 0.0, 1.0]), np.radians(deg)))
        seen.append(yaw_roll_deg(data.xquat[climber.torso_body]))
        metrics.sample(data)
    assert metrics.max_torso_yaw_deg == pytest.approx(max(s[0] for s in seen), abs=1e-9)
    assert metrics.max_torso_roll_deg == pytest.approx(max(s[1] for s in seen), abs=1e-9)
    assert metrics.samples == 3


def test_saturation_counts_samples_at_the_clamped_limit() -> None:
    """A control far beyond what the joint can do: MuJoCo clamps the force to the limit."""
    model, data, climber = _setup()
    metrics = ClimbMetrics(climber, data, 0.5)
    joint = 7
    data.ctrl[:] = data.actuator_length
    data.ctrl[joint] += 100.0  # kp * 100 rad: far beyond any strength
    mujoco.mj_forward(model, data)
    limit = model.actuator_forcerange[joint, 1]
    assert abs(data.actuator_force[joint]) == pytest.approx(limit, rel=1e-12)
    metrics.sample(data)
    metrics.sample(data)
    data.ctrl[joint] = data.actuator_length[joint]
    mujoco.mj_forward(model, data)
    metrics.sample(data)
    expected = np.zeros(model.nu)
    expected[joint] = 2.0 / 3.0
    others = np.abs(data.actuator_force) >= 0.999 * model.actuator_forcerange[:, 1]
    assert not others.any()
    np.testing.assert_allclose(metrics.saturated_fraction, expected, atol=1e-12)


def test_peak_torque_is_the_largest_magnitude_seen() -> None:
    model, data, climber = _setup()
    metrics = ClimbMetrics(climber, data, 0.5)
    seen = []
    for offset in (0.05, -0.4, 0.1):
        data.ctrl[:] = data.actuator_length + offset
        mujoco.mj_forward(model, data)
        seen.append(np.abs(data.actuator_force).copy())
        metrics.update(data)
    np.testing.assert_allclose(metrics.peak_torque, np.max(seen, axis=0), rtol=1e-12)
    assert metrics.peak_torque.max() > 10.0


def test_fall_is_a_drop_of_the_com_below_its_highest() -> None:
    """The COM raised 0.2 m, then lowered: 0.45 m below the highest is no fall, 0.55 m is."""
    model, data, climber = _setup()
    metrics = ClimbMetrics(climber, data, 0.5)
    com0 = float(data.subtree_com[climber.root_body][2])
    assert metrics.start_com_z == com0
    for t, dz, fell in ((0.1, 0.2, False), (0.2, -0.45, False), (0.3, -0.1, True), (0.4, 0.3, True)):
        data.time = t
        _move_root(model, data, (0.0, 0.0, dz))
        metrics.update(data)
        assert metrics.fell is fell, t
    assert metrics.fall_time_s == pytest.approx(0.3)
    assert metrics.max_com_z == pytest.approx(com0 + 0.2, abs=1e-9)
    assert metrics.max_height_gain_m == pytest.approx(0.2, abs=1e-9)
    assert metrics.height_gain_m == pytest.approx(-0.05, abs=1e-9)
