"""A strategy's ``hang_effort_weight`` (issue 13): on its hands alone the grip split spares the arms.

Truth: MuJoCo's own actuator forces against the model's strength table (``actuator_forcerange``).
While both hands and no foot grip, two point grips carry the body; the effort solve's posture rows
(wall distance, start line, torso orientation) then ask the shoulders and wrists for more than
their strength, and the actuators clamp. With ``hang_effort_weight = 1e4`` the solve weighs the
joints' relative feed-forward torques above those rows, so on frog's first two hangs no shoulder
flexion actuator reaches its strength (with the weight off they do, tens of ticks each hang), and
the body still climbs: its centre of mass (``subtree_com``) ends higher than it started.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from oracles.grip_forces import grip_forces
from oracles.support import SupportOracle
from wallclimb.climbing.loader import builtin_text, load_strategy, parse_strategy
from wallclimb.errors import StrategyError
from wallclimb.model.climber import GRAVITY_MPS2
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation

SECONDS = 3.2
"""Two of frog's hangs on its hands (0.5 s start delay, both feet swing after the hands' catch)."""
KEY = "hang_effort_weight = 1e4"


def _hangs(weight: str, grip_distribution: str = "effort") -> tuple[ClimbSimulation, dict[str, int], float]:
    """Ticks on both hands alone at which each arm actuator's force was at its strength; height gained (m)."""
    text = builtin_text("frog").replace(KEY, f"hang_effort_weight = {weight}")
    sim = ClimbSimulation(
        SimulationConfig(strategy=parse_strategy(text), duration_s=SECONDS, grip_distribution=grip_distribution)
    )
    m, d, c = sim.model, sim.data, sim.controller
    names = [f"{s}_{j}" for s in ("right", "left") for j in ("shoulder_flex", "wrist_flex")]
    acts = np.array([m.actuator(n).id for n in names])
    limit = m.actuator_forcerange[acts, 1]
    at_limit = np.zeros(len(acts), dtype=int)
    z0 = float(d.subtree_com[0][2])
    for _ in range(round(SECONDS / sim.config.control_dt_s)):
        assert sim.step_tick()
        h = c.holding
        if h[:2].all() and not h[2:].any():
            at_limit += np.abs(d.actuator_force[acts]) >= 0.999 * limit
    return sim, dict(zip(names, at_limit.tolist(), strict=True)), float(d.subtree_com[0][2]) - z0


def test_frog_hangs_without_its_shoulders_at_their_strength() -> None:
    sim, spared, gain = _hangs("1e4")
    assert sim.controller.support.hands_only_effort_weight == pytest.approx(1e4)
    _, before, gain_before = _hangs("0")
    shoulders = ("right_shoulder_flex", "left_shoulder_flex")
    assert all(before[n] > 20 for n in shoulders), before
    assert all(spared[n] == 0 for n in shoulders), spared
    assert sum(spared.values()) < 0.2 * sum(before.values()), (spared, before)
    assert gain > 0.3 and gain > 0.8 * gain_before, (gain, gain_before)


def test_the_least_norm_split_ignores_the_weight() -> None:
    sim, _, _ = _hangs("1e4", "least-norm")
    assert sim.controller.support.hands_only_effort_weight == 0.0


def test_the_weight_is_validated() -> None:
    for bad in ("-1", "2e6", '"big"'):
        with pytest.raises(StrategyError, match=r"hang_effort_weight.*allowed: 0 <= hang_effort_weight <= 1e\+06"):
            parse_strategy(builtin_text("frog").replace(KEY, f"hang_effort_weight = {bad}"))
    assert load_strategy("frog").timing("right_hand").hang_effort_weight == pytest.approx(1e4)
    assert load_strategy("crosswise").timing("right_hand").hang_effort_weight == 0.0


def test_the_hot_path_solves_the_hang_like_its_python_reference() -> None:
    """On frog's hangs the C hot path and the Python reference (checked against MuJoCo in
    ``tests/test_hotpath.py``) solve with the same weight: equal grip forces and feed-forward; and
    the weight changes the hands' forces (the same states solved with it off differ)."""
    from test_hotpath import _compare

    sim = ClimbSimulation(SimulationConfig(strategy=load_strategy("frog"), duration_s=SECONDS))
    c, d = sim.controller, sim.data
    compared = 0
    while compared < 5 and sim.data.time < SECONDS:
        assert sim.step_tick()
        h = c.holding
        if not (h[:2].all() and not h[2:].any()) or round(d.time / sim.config.control_dt_s) % 40:
            continue
        c_out, py_out = _compare(sim)
        for key in ("ff", "grip"):
            np.testing.assert_allclose(c_out[key], py_out[key], rtol=1e-6, atol=1e-6, err_msg=key)
        c.support.hands_only_effort_weight = 0.0
        c.support.invalidate()
        oracle = SupportOracle(c.support, c.hot.caps_n)
        off = oracle.torques(d, c.holding), oracle.grip_force.copy()
        c.support.hands_only_effort_weight = 1e4
        c.support.invalidate()
        assert np.abs(off[1][:2] - c_out["grip"][:2]).max() > 10.0  # N: the weight moves the split
        compared += 1
    assert compared == 5


def _async_frog_hang(weight: str) -> tuple[float, dict[str, int]]:
    """async-frog's first 2 s (its one long hang on both hands, from the left foot's release at 1.51 s):
    the hands' largest grip force (MuJoCo's constraint force, body weights) and, per arm actuator, the
    ticks on both hands alone at which its force was at its strength."""
    text = builtin_text("async-frog").replace("hang_effort_weight = 1e3", f"hang_effort_weight = {weight}")
    # The weight alone (control change 8), without the arms' lower bounds in Moving (change 10,
    # tests/test_moving_arm_spring.py).
    text = re.sub(r"(moving|hang)_arm_spring = [0-9.]+", r"\1_arm_spring = 1", text)
    seconds = 2.0
    sim = ClimbSimulation(SimulationConfig(strategy=parse_strategy(text), duration_s=seconds))
    m, d, c = sim.model, sim.data, sim.controller
    names = [f"{s}_{j}" for s in ("right", "left") for j in ("shoulder_flex", "wrist_flex")]
    acts = np.array([m.actuator(n).id for n in names])
    limit = m.actuator_forcerange[acts, 1]
    at_limit = np.zeros(len(acts), dtype=int)
    weight_n = GRAVITY_MPS2 * sim.climber.total_mass_kg
    eq_effector = np.full(m.neq, -1, dtype=np.int64)
    for i, e in enumerate(sim.climber.effectors):
        eq_effector[list(e.grip_eqs)] = i
    peak = 0.0
    for _ in range(round(seconds / sim.config.control_dt_s)):
        assert sim.step_tick()
        hands = grip_forces(d, eq_effector, len(sim.climber.effectors))[:2]
        peak = max(peak, float(np.linalg.norm(hands, axis=1).max()) / weight_n)
        h = c.holding
        if h[:2].all() and not h[2:].any():
            at_limit += np.abs(d.actuator_force[acts]) >= 0.999 * limit
    return peak, dict(zip(names, at_limit.tolist(), strict=True))


def test_async_frogs_weight_lowers_its_hand_peak_and_spares_the_left_arm() -> None:
    """async-frog's 1e3 (control change 8): on its first hang the right hand's grip force peaks lower
    than with frog's 1e4 (the split asks less pull toward the wall), and the left arm, at its strength
    tens of ticks with the weight off, stays within it."""
    assert load_strategy("async-frog").timing("right_hand").hang_effort_weight == pytest.approx(1e3)
    peak, spared = _async_frog_hang("1e3")
    peak_1e4, _ = _async_frog_hang("1e4")
    _, before = _async_frog_hang("0")
    left = ("left_shoulder_flex", "left_wrist_flex")
    assert all(before[n] > 20 for n in left), before
    assert all(spared[n] == 0 for n in left), spared
    assert peak < peak_1e4 - 0.1, (peak, peak_1e4)
