"""Moving's and Swinging's minimum-jerk ramps (a strategy's ``move_ramp`` / ``swing_ramp``,
``simulation/controller.py``).

Truths: the limb's own pose (MuJoCo's ``actuator_length``, ``qpos``) when it enters Moving (Swinging),
the holding (swinging) pose it ramps to, the properties of a minimum-jerk profile (it starts and ends at rest and
passes the midpoint at half time), and the grip forces MuJoCo's constraint solver reports.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from wallclimb.climbing.loader import load_strategy
from wallclimb.climbing.states import EndEffectorState
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation

RAMP_S = 0.5


def _sim(ramp_s: float, duration_s: float = 6.0, key: str = "move_ramp") -> ClimbSimulation:
    s = load_strategy("crosswise")
    other = "swing_ramp" if key == "move_ramp" else "move_ramp"
    s = dataclasses.replace(s, defaults=dataclasses.replace(s.defaults, **{key: ramp_s, other: 0.0}))
    return ClimbSimulation(SimulationConfig(strategy=s, duration_s=duration_s))


@pytest.mark.parametrize(
    ("key", "state", "kind"),
    [("move_ramp", EndEffectorState.MOVING, "hold"), ("swing_ramp", EndEffectorState.SWINGING, "swing")],
)
def test_targets_follow_a_minimum_jerk_ramp_from_the_pose_it_had(key: str, state: EndEffectorState, kind: str) -> None:
    sim = _sim(RAMP_S, key=key)
    c = sim.controller
    prev = [f.state for f in c.fsms]
    entered: tuple[int, float] | None = None
    while entered is None:
        assert sim.step_tick()
        for i, f in enumerate(c.fsms):
            if f.state is state and prev[i] is not state:
                entered = i, float(sim.data.time)
        prev = [f.state for f in c.fsms]
    i, t0 = entered
    acts, goal, balls, goal_quats = c._pose_targets[i][kind]
    ball_actuators = {int(a) for b in sim.climber.ball_joints for a in b.actuators}
    hinge = np.array([int(a) not in ball_actuators for a in acts])
    start = sim.data.actuator_length[acts][hinge].copy()
    # At entry the target is where the limb is (no step; the entering tick's physics already ran).
    np.testing.assert_allclose(c.pd.angle[acts][hinge], start, atol=1e-12)
    for k in balls:
        b = sim.climber.ball_joints[k]
        q = sim.data.qpos[b.qposadr : b.qposadr + 4]
        assert abs(abs(float(c.pd.quat[k] @ q)) - 1.0) < 1e-12
    samples: dict[float, np.ndarray] = {}
    dt = sim.config.control_dt_s
    while sim.data.time < t0 + RAMP_S + 2 * dt:
        assert sim.step_tick()
        if c.fsms[i].state is not state:
            break
        samples[round(float(sim.data.time) - t0, 9)] = c.pd.angle[acts][hinge].copy()
    assert c.fsms[i].state is state, f"the limb must stay in {state.name} for the whole ramp"
    span = np.asarray(goal)[hinge] - start
    assert np.abs(span).max() > 0.05  # a real motion, or the checks below prove nothing
    times = sorted(samples)
    # starts at rest: after one tick it has moved by a tiny fraction (tau^3 ~ 1e-6), ...
    assert np.abs(samples[times[0]] - start).max() < 1e-4 * np.abs(span).max()
    # ... passes the midpoint at half time, ...
    half = min(times, key=lambda t: abs(t - RAMP_S / 2))
    assert abs(half - RAMP_S / 2) < 1e-9
    np.testing.assert_allclose(samples[half], start + 0.5 * span, atol=1e-9)
    # ... is symmetric about it (s(1 - tau) = 1 - s(tau)) and arrives at the holding pose.
    t = min(times, key=lambda t: abs(t - 0.2 * RAMP_S))
    mirror = min(times, key=lambda u: abs(u - (RAMP_S - t)))
    np.testing.assert_allclose(samples[t] - start, span - (samples[mirror] - start), atol=1e-9)
    np.testing.assert_allclose(samples[times[-1]], np.asarray(goal)[hinge], atol=1e-12)
    for k, q in zip(balls, goal_quats, strict=True):
        assert abs(abs(float(c.pd.quat[k] @ q)) - 1.0) < 1e-12


def _peak_hand_grip_bw(sim: ClimbSimulation) -> float:
    sim.run(write_outputs=False)
    peaks = sim.grip_meter.peak_bw()
    return max(peaks["right_hand"], peaks["left_hand"])


def test_ramp_lowers_the_grip_force_peaks(monkeypatch: pytest.MonkeyPatch) -> None:
    """The step of the paper's Moving jolts the grips (MuJoCo's grip constraint forces peak right after
    a limb enters Moving); the ramp spreads the same motion over time. Measured with the paper's
    unbounded Holding springs (compliant Holding, which lowers the same peaks, off)."""
    monkeypatch.setattr("wallclimb.control.effort_shaping.HOLDING_SPRING_BOUNDS", {})
    step, ramp = _peak_hand_grip_bw(_sim(0.0)), _peak_hand_grip_bw(_sim(0.4))
    assert ramp < 0.85 * step
