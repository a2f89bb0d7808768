"""Every figure of ``summary.json`` against an independent recomputation on a real run.

A figure stuck at zero satisfies every "at most" limit, so each test here also checks that its
figure is non-trivial on the run it uses (the crosswise climb touches the wall, turns its torso,
saturates joints and reaches for the wall; all-at-once falls; the low wall is topped). The
recomputations live in ``tests/_independent.py``; the runs in ``tests/conftest.py``.

:data:`PINNED` names the test of every figure; :func:`test_every_summary_figure_is_pinned` fails
when ``summary.json`` gains a figure without one.
"""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np
import pytest

from _independent import (
    RecordedRun,
    first_fall_s,
    hand_grip_heights_m,
    max_penetration_m,
    reach_episodes_s,
    replay_kinematics,
    sampled_rows,
    saturated_fraction,
    state_entries,
    wall_box,
    yaw_roll_deg,
)
from conftest import LOW_WALL_M, LOW_WALL_MARGIN_M
from wallclimb.climbing.states import EndEffectorState
from wallclimb.control.config import PRESETS
from wallclimb.model.skeleton import EFFECTORS, HINGES

PINNED = {
    "strategy": "test_configuration_echoes",
    "duration_s": "test_duration_is_the_last_recorded_time",
    "requested_duration_s": "test_configuration_echoes",
    "timestep_s": "test_configuration_echoes",
    "control_rate_hz": "test_configuration_echoes",
    "height_m": "test_configuration_echoes",
    "mass_kg": "test_configuration_echoes",
    "wall_height_m": "test_configuration_echoes",
    "start_com_height_m": "test_heights_from_the_recorded_com",
    "height_gain_m": "test_heights_from_the_recorded_com",
    "max_height_gain_m": "test_heights_from_the_recorded_com",
    "climb_rate_mps": "test_heights_from_the_recorded_com",
    "fell": "test_fall_from_the_recorded_com",
    "fall_time_s": "test_fall_from_the_recorded_com",
    "topped_out": "test_low_wall_stops_at_the_first_hand_grip_near_the_top",
    "swings": "test_swings_and_give_ups_from_the_recorded_states",
    "give_ups": "test_swings_and_give_ups_from_the_recorded_states",
    "max_reach_time_s": "test_max_reach_time_from_the_recorded_states",
    "max_wall_penetration_m": "test_wall_penetration_from_geom_positions_and_sizes",
    "max_torso_yaw_deg": "test_torso_yaw_and_roll_from_the_recorded_quaternions",
    "max_torso_roll_deg": "test_torso_yaw_and_roll_from_the_recorded_quaternions",
    "peak_torque_nm": "test_peak_torques_bound_the_recorded_torques",
    "torque_limit_nm": "test_peak_torques_bound_the_recorded_torques",
    "peak_torque_fraction": "test_peak_torques_bound_the_recorded_torques",
    "torque_saturated_fraction": "test_saturation_from_the_recorded_torques_and_limits",
    "wall_time_s": "test_wall_time_and_real_time_factor",
    "real_time_factor": "test_wall_time_and_real_time_factor",
    "interrupted": "test_flags_of_a_plain_run (and tests/test_signals.py)",
    "diverged": "test_flags_of_a_plain_run (and tests/test_divergence.py)",
    "effort": "test_effort_and_work_from_the_recorded_torques_and_velocities",
    "work_per_potential": "test_effort_and_work_from_the_recorded_torques_and_velocities",
    "joints_at_limit": "test_effort_and_work_from_the_recorded_torques_and_velocities",
    "peak_grip_force_bw": "test_grip_forces_bound_what_the_recorded_holds_must_carry "
    "(and tests/test_grip_forces.py against the root's constraint force)",
    "peak_grip_force_0p5s_bw": "test_grip_forces_bound_what_the_recorded_holds_must_carry",
    "route": "test_free_wall_mode_figures (and tests/test_route_mode.py on routes)",
    "wall_angle_deg": "test_free_wall_mode_figures (and tests/test_route_mode.py on tilted walls)",
    "controller": "test_configuration_echoes",
    "controller_config": "test_configuration_echoes (and tests/test_controller_config.py: a controller "
    "file's run, field by field, against the file it was given)",
    "grip_distribution": "test_free_wall_mode_figures (and tests/test_grip_distribution_option.py: the other split "
    "changes the climb)",
}


def _per_joint(d: dict[str, float]) -> np.ndarray:
    assert list(d) == [h.name for h in HINGES]
    return np.array(list(d.values()))


def test_every_summary_figure_is_pinned(climb_run: RecordedRun) -> None:
    """A figure added to ``summary.json`` needs its independent test (add it to PINNED and here)."""
    missing = sorted(set(climb_run.summary) - set(PINNED))
    assert not missing, f"summary.json figures without an independent test: {missing}"
    assert not sorted(set(PINNED) - set(climb_run.summary)), "PINNED names figures summary.json no longer has"
    for test in {v.split()[0] for v in PINNED.values()}:
        assert test in globals(), test
    # The summary stored in trajectory.npz is the one returned (and written to summary.json).
    assert climb_run.traj.summary == climb_run.summary


def test_configuration_echoes(climb_run: RecordedRun) -> None:
    """The configuration figures, checked against the scene MuJoCo compiled from the file."""
    s, m, cfg = climb_run.summary, climb_run.model, climb_run.config
    assert s["strategy"] == "crosswise" == climb_run.traj.strategy
    assert s["controller"] == "default" and s["controller_config"] == dataclasses.asdict(PRESETS["default"])
    assert s["requested_duration_s"] == 4.0
    assert s["timestep_s"] == m.opt.timestep == 2e-3
    # 1 kHz asked, one tick per 2 ms step at most: 500 Hz, and the 100 Hz rows are 2 ticks apart.
    assert s["control_rate_hz"] == pytest.approx(500.0)
    np.testing.assert_allclose(np.diff(climb_run.traj.time_s), 0.01, atol=1e-9)
    assert s["height_m"] == cfg.body.height_m == 1.75
    assert s["mass_kg"] == pytest.approx(float(m.body_mass.sum()), rel=1e-9)
    _, centre, half = wall_box(m)
    assert s["wall_height_m"] == pytest.approx(centre[2] + half[2]) == 10.0


def test_duration_is_the_last_recorded_time(climb_run: RecordedRun, fall_run: RecordedRun) -> None:
    for run in (climb_run, fall_run):
        assert run.summary["duration_s"] == pytest.approx(float(run.traj.time_s[-1]), abs=1e-9)
    assert climb_run.summary["duration_s"] == pytest.approx(4.0, abs=1e-9)
    assert fall_run.summary["duration_s"] < 1.5  # it stopped at the fall


def test_heights_from_the_recorded_com(climb_run: RecordedRun) -> None:
    s, t = climb_run.summary, climb_run.traj
    z = t.com_m[:, 2]
    assert s["start_com_height_m"] == z[0]
    assert s["height_gain_m"] == pytest.approx(z[-1] - z[0], abs=1e-12)
    # The maximum is taken every control tick, the rows every 10 ms: at least the recorded one, and
    # no more than a tick's rise above it.
    assert z.max() - z[0] - 1e-12 <= s["max_height_gain_m"] <= z.max() - z[0] + 2e-3
    assert s["climb_rate_mps"] == pytest.approx((z[-1] - z[0]) / t.time_s[-1], rel=1e-9)
    assert s["height_gain_m"] > 0.3  # it did climb
    # And the recorded COM is MuJoCo's whole-body COM of the recorded pose (one step earlier).
    d = replay_kinematics(climb_run.model, t.qpos[-1:])[0]
    mujoco.mj_comPos(climb_run.model, d)
    np.testing.assert_allclose(d.subtree_com[climb_run.model.body("pelvis").id], t.com_m[-1], atol=2e-3)


def test_fall_from_the_recorded_com(climb_run: RecordedRun, fall_run: RecordedRun) -> None:
    s, t = fall_run.summary, fall_run.traj
    drop = fall_run.config.fall_drop_m
    z = t.com_m[:, 2]
    assert s["fell"] is True
    # The run stops at the tick of the fall: its last row; before it, the COM never dropped that far
    # below its highest (the rows miss at most a tick's rise of the highest point: 2 mm).
    assert s["fall_time_s"] == pytest.approx(float(t.time_s[-1]), abs=1e-9)
    assert z[-1] < np.max(z) - drop + 2e-3
    assert first_fall_s(t.time_s[:-1], z[:-1], drop + 2e-3) is None
    assert 0.3 < s["fall_time_s"] < 1.5
    assert climb_run.summary["fell"] is False and climb_run.summary["fall_time_s"] is None
    assert first_fall_s(climb_run.traj.time_s, climb_run.traj.com_m[:, 2], drop - 2e-3) is None


def test_swings_and_give_ups_from_the_recorded_states(climb_run: RecordedRun) -> None:
    s, t = climb_run.summary, climb_run.traj
    assert list(s["swings"]) == list(EFFECTORS) == list(t.effector_names)
    swings = state_entries(t.state, int(EndEffectorState.SWINGING))
    gave_up = state_entries(t.state, int(EndEffectorState.GAVE_UP))
    assert [s["swings"][e] for e in EFFECTORS] == swings.tolist()
    assert [s["give_ups"][e] for e in EFFECTORS] == gave_up.tolist()
    assert swings.min() >= 1  # every limb swung in 4 s of crosswise


def test_give_ups_counted_when_a_limb_cannot_reach_its_pose(give_up_run: RecordedRun) -> None:
    """No swing meets a 0.001 rad pose tolerance: every swing ends in Gave-Up after 0.4 s."""
    s, t = give_up_run.summary, give_up_run.traj
    gave_up = state_entries(t.state, int(EndEffectorState.GAVE_UP))
    swings = state_entries(t.state, int(EndEffectorState.SWINGING))
    assert [s["give_ups"][e] for e in EFFECTORS] == gave_up.tolist()
    assert [s["swings"][e] for e in EFFECTORS] == swings.tolist()
    assert gave_up.sum() >= 4
    assert state_entries(t.state, int(EndEffectorState.REACHED)).sum() == 0
    # Each swing lasted the give-up time (row resolution 10 ms).
    swinging = t.state == int(EndEffectorState.SWINGING)
    for k in range(4):
        starts = np.flatnonzero(swinging[1:, k] & ~swinging[:-1, k]) + 1
        ends = np.flatnonzero(~swinging[1:, k] & swinging[:-1, k]) + 1
        for a, b in zip(starts, ends, strict=False):
            assert t.time_s[b] - t.time_s[a] == pytest.approx(0.4, abs=0.011)


def test_max_reach_time_from_the_recorded_states(climb_run: RecordedRun) -> None:
    """Longest Reached / Gave-Up episode, from the recorded states (row resolution: 10 ms)."""
    s, t = climb_run.summary, climb_run.traj
    episodes = reach_episodes_s(t.time_s, t.state)
    assert len(episodes) >= 4
    assert s["max_reach_time_s"] == pytest.approx(max(episodes), abs=0.011)
    assert s["max_reach_time_s"] > 0.05


def test_wall_penetration_from_geom_positions_and_sizes(climb_run: RecordedRun) -> None:
    """Deepest reach of any colliding geom past the wall face, from the recorded poses.

    (The recorded pose is one 2 ms step after the contacts MuJoCo measured: 1 mm of slack.)
    """
    s, t = climb_run.summary, climb_run.traj
    depths = [
        max_penetration_m(climb_run.model, d) for d in replay_kinematics(climb_run.model, t.qpos[sampled_rows(t)])
    ]
    assert s["max_wall_penetration_m"] == pytest.approx(max(depths), abs=1e-3)
    assert s["max_wall_penetration_m"] > 1e-3  # the climber leans on the wall: millimetres, not zero


def test_torso_yaw_and_roll_from_the_recorded_quaternions(climb_run: RecordedRun) -> None:
    s, t = climb_run.summary, climb_run.traj
    torso = climb_run.model.body("torso").id
    att = np.array([yaw_roll_deg(d.xquat[torso]) for d in replay_kinematics(climb_run.model, t.qpos[sampled_rows(t)])])
    assert s["max_torso_yaw_deg"] == pytest.approx(att[:, 0].max(), abs=0.3)
    assert s["max_torso_roll_deg"] == pytest.approx(att[:, 1].max(), abs=0.3)
    assert s["max_torso_yaw_deg"] > 3.0 and s["max_torso_roll_deg"] > 3.0


def test_saturation_from_the_recorded_torques_and_limits(climb_run: RecordedRun) -> None:
    """Share of the sampled rows at which a joint's torque is at its strength limit (>= 99.9 %)."""
    s, t = climb_run.summary, climb_run.traj
    limits = climb_run.model.actuator_forcerange[:, 1]
    np.testing.assert_array_equal(t.torque_limit_nm, limits)
    expected = saturated_fraction(t.joint_torque_nm[sampled_rows(t)], limits)
    np.testing.assert_allclose(_per_joint(s["torque_saturated_fraction"]), expected, atol=1e-12)
    assert expected.max() > 0.02  # some joints do work at their limit (issue 13 lowered it: 4 % in 4 s)


def test_peak_torques_bound_the_recorded_torques(climb_run: RecordedRun) -> None:
    """Peaks are taken every tick: at least every recorded torque, at most the limit MuJoCo clamps to."""
    s, t = climb_run.summary, climb_run.traj
    limits = climb_run.model.actuator_forcerange[:, 1]
    np.testing.assert_array_equal(_per_joint(s["torque_limit_nm"]), limits)
    peak = _per_joint(s["peak_torque_nm"])
    recorded = np.abs(t.joint_torque_nm).max(axis=0)
    assert np.all(peak >= recorded - 1e-9)
    assert np.all(peak <= limits * (1 + 1e-9))
    assert s["peak_torque_fraction"] == pytest.approx(float(np.max(peak / limits)), rel=1e-12)
    assert s["peak_torque_fraction"] >= float(np.max(recorded / limits)) - 1e-12
    assert recorded.min() > 0.0


def test_wall_time_and_real_time_factor(climb_run: RecordedRun) -> None:
    s = climb_run.summary
    assert 0.0 < s["wall_time_s"] <= climb_run.elapsed_s
    assert s["real_time_factor"] == pytest.approx(s["duration_s"] / s["wall_time_s"], rel=1e-9)


def test_flags_of_a_plain_run(climb_run: RecordedRun, top_run: RecordedRun) -> None:
    for run in (climb_run, top_run):
        assert run.summary["interrupted"] is False
        assert run.summary["diverged"] is False
        assert np.isfinite(run.traj.qpos).all()


# ------------------------------------------------------------------------------------ stop conditions
def test_low_wall_stops_at_the_first_hand_grip_near_the_top(top_run: RecordedRun) -> None:
    """The run ends at the first recorded instant a hand holds within the margin of the wall's top."""
    s, t = top_run.summary, top_run.traj
    top_z = LOW_WALL_M - LOW_WALL_MARGIN_M
    z = hand_grip_heights_m(t)
    assert s["topped_out"] is True
    assert s["wall_height_m"] == LOW_WALL_M
    assert z[-1] >= top_z
    assert not np.any(z[1:-1] >= top_z), "the condition held earlier and the run went on"
    assert s["duration_s"] < s["requested_duration_s"] - 1.0
    assert s["height_gain_m"] > 0.1 and s["fell"] is False


def test_runs_without_a_top_condition_last_their_duration(climb_run: RecordedRun, fall_run: RecordedRun) -> None:
    s, t = climb_run.summary, climb_run.traj
    assert s["topped_out"] is False and fall_run.summary["topped_out"] is False
    assert np.nanmax(hand_grip_heights_m(t)) < s["wall_height_m"] - climb_run.config.top_margin_m
    assert s["duration_s"] == pytest.approx(s["requested_duration_s"], abs=1e-9)


def test_low_wall_with_an_unreached_margin_runs_to_the_end(tmp_path) -> None:  # type: ignore[no-untyped-def]
    """Same low wall, a top the hands do not reach in 2 s: no early stop."""
    from wallclimb.climbing.loader import load_strategy
    from wallclimb.model.mjcf import WallSpec
    from wallclimb.simulation.config import SimulationConfig
    from wallclimb.simulation.simulator import ClimbSimulation

    config = SimulationConfig(
        strategy=load_strategy("crosswise"), duration_s=2.0, wall=WallSpec(height_m=LOW_WALL_M), top_margin_m=0.2
    )
    sim = ClimbSimulation(config)
    s = sim.run(out_dir=tmp_path)
    from wallclimb.outputs.trajectory import load_trajectory

    z = hand_grip_heights_m(load_trajectory(tmp_path / "trajectory.npz"))
    assert np.nanmax(z) < LOW_WALL_M - 0.2
    assert np.nanmax(z) > LOW_WALL_M - LOW_WALL_MARGIN_M - 0.3  # the hands did climb towards it
    assert s["topped_out"] is False
    assert math.isclose(s["duration_s"], 2.0, abs_tol=1e-9)


def test_effort_and_work_from_the_recorded_torques_and_velocities(climb_run: RecordedRun) -> None:
    """``effort`` is the time average of RMS(torque / strength) and ``work_per_potential`` the positive
    joint work over m g (height gained), both over every control tick; the 100 Hz recording samples
    the same signals, so recomputed from it (velocities from MuJoCo's own ``actuator_velocity`` of the
    recorded states) they agree within sampling noise. ``joints_at_limit`` counts the joints whose peak
    torque reached their strength: at least those seen at it in the recording."""
    s, traj, m = climb_run.summary, climb_run.traj, climb_run.model
    rows = sampled_rows(traj)
    limits = _per_joint(s["torque_limit_nm"])
    torque = traj.joint_torque_nm[rows]
    rms = np.sqrt(np.mean((torque / limits) ** 2, axis=1))
    assert s["effort"] > 0.05  # a climb works its joints
    assert s["effort"] == pytest.approx(float(rms.mean()), rel=0.05)
    d = mujoco.MjData(m)
    power = []
    for q, v, tau in zip(traj.qpos[rows], traj.qvel[rows], torque, strict=True):
        d.qpos[:], d.qvel[:] = q, v
        mujoco.mj_forward(m, d)
        power.append(np.maximum(0.0, tau * d.actuator_velocity).sum())
    period = 1.0 / float(traj.metadata["record_rate_hz"])
    work_j = float(np.sum(power)) * period
    weight_n = float(m.body_mass.sum()) * -float(m.opt.gravity[2])
    assert s["height_gain_m"] > 0.05
    assert s["work_per_potential"] > 1.0  # more work than the potential energy gained: muscles are not springs
    assert s["work_per_potential"] == pytest.approx(work_j / (weight_n * s["height_gain_m"]), rel=0.15)
    seen = int((np.abs(traj.joint_torque_nm) >= 0.999 * limits).any(axis=0).sum())
    peaks = _per_joint(s["peak_torque_nm"])
    assert s["joints_at_limit"] == int(np.sum(peaks >= 0.999 * limits))
    assert seen <= s["joints_at_limit"] <= len(HINGES)


def test_grip_forces_bound_what_the_recorded_holds_must_carry(climb_run: RecordedRun) -> None:
    """Newton on the whole body: the grips and the wall's contacts together carry the weight and the
    change of momentum, m (g + a_com). At the recorded instants when only grips touch the wall the
    holding effectors' grip forces add up to at least that; so the largest of them is at least the
    share of one effector, a quarter of the least such load, and every figure is finite and positive
    for an effector that held."""
    s, traj, m = climb_run.summary, climb_run.traj, climb_run.model
    peaks = s["peak_grip_force_bw"]
    averages = s["peak_grip_force_0p5s_bw"]
    assert list(peaks) == list(EFFECTORS) == list(averages)
    held = traj.holding.any(axis=0)
    for k, e in enumerate(EFFECTORS):
        if held[k]:
            assert 0.0 < averages[e] <= peaks[e] < 20.0
    g = -float(m.opt.gravity[2])
    t = traj.time_s
    com_z = traj.com_m[:, 2]
    acc = np.gradient(np.gradient(com_z, t), t)  # vertical COM acceleration from the recorded COM
    need_bw = (g + acc) / g  # what all supports together carry, in body weights
    assert max(peaks.values()) >= 0.25 * float(np.percentile(need_bw, 5)) > 0.0
    assert sum(peaks.values()) >= 0.95  # the four grips held the body up (at different times, at least 1 bw)


def test_free_wall_mode_figures(climb_run: RecordedRun) -> None:
    """On the paper's free wall there is no route and the wall is vertical, as the model's wall box says."""
    s, m = climb_run.summary, climb_run.model
    assert s["route"] is None
    wall = m.geom("wall").id
    np.testing.assert_allclose(m.geom_quat[wall], [1.0, 0.0, 0.0, 0.0], atol=1e-12)  # not tilted
    assert s["wall_angle_deg"] == 0.0
    assert s["grip_distribution"] == "effort"  # the free wall's default split (docs/effort.md)
