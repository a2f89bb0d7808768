"""The controller's ``hang_effort_weight`` (``ControllerConfig``): on its hands alone the grip split spares the arms.

Truth: MuJoCo's own actuator forces against the model's strength table (``actuator_forcerange``).
While both hands and no foot grip, two point grips carry the body; the effort solve's posture rows
(wall distance, start line, torso orientation) then ask the shoulders and wrists for more than
their strength, and the actuators clamp. With ``hang_effort_weight = 1e4`` (the default) the solve weighs the
joints' relative feed-forward torques above those rows, so on frog's first two hangs no shoulder
flexion actuator reaches its strength (with the weight off they do, tens of ticks each hang), and
the body still climbs: its centre of mass (``subtree_com``) ends higher than it started. The weight
acts only while a foot swings free and no Moving arm still has most of its stroke to pull: on
leg-waiting-frog, whose legs let go before they have pushed the body up, it leaves the climb as it is
with the weight off.
"""

from __future__ import annotations

import numpy as np
import pytest

from oracles.grip_forces import grip_forces
from oracles.pose_metric import pose_metric
from oracles.support import SupportOracle
from wallclimb.climbing.loader import builtin_text, load_strategy, parse_strategy
from wallclimb.climbing.states import EndEffectorState
from wallclimb.control.config import PRESETS
from wallclimb.control.effort_shaping import HANG_PULL_LIMIT_RAD
from wallclimb.errors import InvalidParameterError, StrategyError
from wallclimb.model.climber import GRAVITY_MPS2
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation

SECONDS = 3.2
"""Two of frog's hangs on its hands (0.5 s start delay, both feet swing after the hands' catch)."""


def _hangs(weight: float, grip_distribution: str = "effort") -> tuple[ClimbSimulation, dict[str, int], float]:
    """Ticks on both hands alone at which each arm actuator's force was at its strength; height gained (m)."""
    sim = ClimbSimulation(
        SimulationConfig(
            strategy=load_strategy("frog"),
            duration_s=SECONDS,
            grip_distribution=grip_distribution,
            controller=PRESETS["default"].with_values(hang_effort_weight=weight),
        )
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
    sim, spared, gain = _hangs(1e4)
    assert sim.controller.config.hang_effort_weight == pytest.approx(1e4) == PRESETS["default"].hang_effort_weight
    _, before, gain_before = _hangs(0.0)
    shoulders = ("right_shoulder_flex", "left_shoulder_flex")
    assert all(before[n] > 20 for n in shoulders), before
    assert all(spared[n] == 0 for n in shoulders), spared
    assert sum(spared.values()) < 0.2 * sum(before.values()), (spared, before)
    assert gain > 0.3 and gain > 0.8 * gain_before, (gain, gain_before)


def test_the_least_norm_split_ignores_the_weight() -> None:
    sim, _, _ = _hangs(1e4, "least-norm")
    assert sim.controller.support.hands_only_effort_weight == 0.0


def test_the_weight_is_validated() -> None:
    for bad in (-1.0, 2e6, "big", float("inf")):
        with pytest.raises(InvalidParameterError, match=r"hang_effort_weight"):
            PRESETS["default"].with_values(hang_effort_weight=bad)
    with pytest.raises(StrategyError, match=r"defaults\.hang_effort_weight .*ControllerConfig\.hang_effort_weight"):
        parse_strategy(builtin_text("frog").replace("[defaults]", "[defaults]\nhang_effort_weight = 1e4"))


@pytest.mark.parametrize("name", ["frog", "leg-waiting-frog"])
def test_the_weight_acts_only_while_a_foot_swings_and_no_arm_is_on_a_long_stroke(name: str) -> None:
    """Every tick on both hands alone: the support's hang weight is the configuration's exactly while a
    foot is in Swinging and no hand in Moving entered Moving more than a right angle (the numpy oracle's
    pose metric at that tick) from its holding pose, else 0; the kernel solves with the layout's weight.
    Both cases occur."""
    sim = ClimbSimulation(SimulationConfig(strategy=load_strategy(name), duration_s=4.0))
    c = sim.controller
    seen = {True: 0, False: 0}
    entry: dict[int, float] = {}
    before = list(c.states)
    for _ in range(round(4.0 / sim.config.control_dt_s)):
        assert sim.step_tick()
        states = c.states
        for i in (0, 1):
            if states[i] == EndEffectorState.MOVING and before[i] != EndEffectorState.MOVING:
                entry[i] = pose_metric(c.metrics[i]["hold"], sim.data.xquat)
        before = list(states)
        h = c.holding
        if not (h[:2].all() and not h[2:].any()):
            continue
        on = any(s == EndEffectorState.SWINGING for s in states[2:]) and all(
            entry[i] <= HANG_PULL_LIMIT_RAD for i in (0, 1) if states[i] == EndEffectorState.MOVING
        )
        weight = c.support.hands_only_effort_weight
        seen[on] += 1
        assert weight == (1e4 if on else 0.0), (sim.data.time, states, entry)
        assert c.hot._h.effort_weight == c.support.layout(c.holding_key).effort_weight
    assert seen[True] > 20 and seen[False] > 20, seen


def test_leg_waiting_frog_climbs_with_the_weight_as_without() -> None:
    """leg-waiting-frog's legs let go before they have pushed the body up (they wait 0.8 s in Holding):
    its arms then pull the body far, and the weight waits. Over 12 s it climbs at least 95 % as high
    (MuJoCo's centre of mass) as with the weight off; frog keeps the weight on its hangs (above)."""

    def gain(weight: float) -> float:
        sim = ClimbSimulation(
            SimulationConfig(
                strategy=load_strategy("leg-waiting-frog"),
                duration_s=12.0,
                controller=PRESETS["default"].with_values(hang_effort_weight=weight),
            )
        )
        z0 = float(sim.data.subtree_com[0][2])
        while sim.advance():
            pass
        return float(sim.data.subtree_com[0][2]) - z0

    with_weight, without = gain(1e4), gain(0.0)
    assert without > 1.0, without
    assert with_weight >= 0.95 * without, (with_weight, without)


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
        if c.support.hands_only_effort_weight != 1e4:
            continue  # a foot on the wall, or an arm pulling far: the weight waits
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


def _async_frog_hang(weight: float) -> tuple[float, dict[str, int]]:
    """async-frog's first 2 s (its one long hang on both hands, from the left foot's release at 1.51 s)
    with the default controller's weight set to ``weight``: the hands' largest grip force (MuJoCo's
    constraint force, body weights) and, per arm actuator, the ticks on both hands alone at which its
    force was at its strength."""
    controller = PRESETS["default"].with_values(hang_effort_weight=weight)
    seconds = 2.0
    sim = ClimbSimulation(
        SimulationConfig(strategy=load_strategy("async-frog"), duration_s=seconds, controller=controller)
    )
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


def test_async_frogs_hang_spares_both_arms_with_the_weight() -> None:
    """The default controller on async-frog's first hang: with the weight (and the arms' bounds in
    Moving), the right arm never reaches its strength and the left arm's ticks at its strength fall
    to at most a tenth of those with the weight off (tens of ticks per actuator there), within the
    hand's grip goal (1.2 body weights, docs/effort.md)."""
    peak, spared = _async_frog_hang(PRESETS["default"].hang_effort_weight)
    _, before = _async_frog_hang(0.0)
    right, left = ("right_shoulder_flex", "right_wrist_flex"), ("left_shoulder_flex", "left_wrist_flex")
    assert before["right_shoulder_flex"] > 5 and all(before[n] > 20 for n in left), before
    assert all(spared[n] == 0 for n in right), spared
    assert sum(spared[n] for n in left) <= 0.1 * sum(before[n] for n in left), (spared, before)
    assert peak <= 1.2, peak
