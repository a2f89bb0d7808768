"""Issue 13, control change 10: the arm pulling up in Moving gives, and so does the hanging trunk.

A strategy's ``moving_arm_spring`` / ``hang_arm_spring`` bound a Moving hand's arm springs (with
another grip / on both hands alone) and ``hang_trunk_spring`` the spine's and neck's flexion springs
while the body hangs on its hands with both legs swinging. Truths: MuJoCo's constraint forces of the
grips (``efc_force``, decoded by ``grip_forces``) and MuJoCo's own actuator force (after a tick,
``mj_forward`` on the unchanged state; where it is not clamped, ``f - tau_ff + kd qdot`` is the
spring, which the controller's lengths, a step old, may put over its bound by ``kp`` times the
change of the length over that step: the tolerance, as in ``tests/test_compliant_holding.py``; where
the damping is bounded, change 9, its clipped value is what the actuator's damping gives).
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from _spring_probe import springs
from oracles.grip_forces import grip_forces
from wallclimb.climbing.loader import builtin_text, load_strategy, parse_strategy
from wallclimb.climbing.states import EndEffectorState
from wallclimb.errors import StrategyError
from wallclimb.model.anthropometry import BodyDimensions
from wallclimb.model.climber import GRAVITY_MPS2
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation

ARM_KEYS = re.compile(r"(moving|hang)_arm_spring = [0-9.]+")


def _text(name: str, replace: tuple[tuple[str, str], ...] = ()) -> str:
    text = builtin_text(name)
    for old, new in replace:
        assert old in text, old
        text = text.replace(old, new)
    return text


def _arms_off(name: str) -> str:
    """The strategy with every ``moving_arm_spring`` and ``hang_arm_spring`` at 1 (off)."""
    text, n = ARM_KEYS.subn(r"\1_arm_spring = 1", builtin_text(name))
    assert n > 0
    return text


def _sim(text: str, seconds: float, body: BodyDimensions | None = None) -> ClimbSimulation:
    config = SimulationConfig(strategy=parse_strategy(text), duration_s=seconds)
    if body is not None:
        config = SimulationConfig(strategy=parse_strategy(text), duration_s=seconds, body=body)
    return ClimbSimulation(config)


def _grips(sim: ClimbSimulation, seconds: float):
    """Yield (time, holding, states, grip force per effector in body weights) after each control tick."""
    m, d = sim.model, sim.data
    eq_effector = np.full(m.neq, -1, dtype=np.int64)
    for i, e in enumerate(sim.climber.effectors):
        eq_effector[list(e.grip_eqs)] = i
    weight_n = GRAVITY_MPS2 * sim.climber.total_mass_kg
    for _ in range(round(seconds / sim.config.control_dt_s)):
        assert sim.step_tick()
        f = grip_forces(d, eq_effector, len(sim.climber.effectors)) / weight_n
        yield float(d.time), sim.controller.holding.copy(), sim.controller.states, f


def _hand_peak(text: str, seconds: float, body: BodyDimensions | None = None) -> float:
    return max(float(np.linalg.norm(f[:2], axis=1).max()) for _, _, _, f in _grips(_sim(text, seconds, body), seconds))


def test_crosswise_hand_peak_falls_under_issue_13s_goal() -> None:
    """crosswise at 1.95 m / 100 kg, first 2.2 s: its hand peak (t = 1.83 s, the left hand in Moving
    pulling against the left foot's straight leg) is over 1.2 body weights without the bound, under with it."""
    body = BodyDimensions(1.95, 100.0)
    with_bound = _hand_peak(builtin_text("crosswise"), 2.2, body)
    without = _hand_peak(_arms_off("crosswise"), 2.2, body)
    assert without > 1.2, without
    assert with_bound < 1.2, with_bound
    assert with_bound < without - 0.05


def test_async_frogs_catching_hand_carries_and_the_other_hand_is_spared() -> None:
    """async-frog, first 2 s: in the 50 ms after the left foot lets go (both hands alone), the left
    hand, in Moving since that tick, pushes down on its hold without the bounds and carries with them;
    the hands' peak falls under 1.2 body weights (1.43 without)."""

    def run(text: str) -> tuple[float, float]:
        sim = _sim(text, 2.0)
        left_foot = [e.name for e in sim.climber.effectors].index("left_foot")
        released_s = None
        after: list[float] = []
        peak = 0.0
        for t, holding, _, f in _grips(sim, 2.0):
            peak = max(peak, float(np.linalg.norm(f[:2], axis=1).max()))
            if released_s is None and t > 1.0 and not holding[left_foot]:
                released_s = t
            if released_s is not None and t - released_s < 0.05:
                after.append(float(f[1][2]))  # left hand, vertical (+: the hold carries the body)
        assert released_s is not None and 1.4 < released_s < 1.6, released_s
        return float(np.mean(after)), peak

    up_with, peak_with = run(builtin_text("async-frog"))
    up_without, peak_without = run(_arms_off("async-frog"))
    assert up_without < 0.0, up_without
    assert up_with > 0.0, up_with
    assert peak_without > 1.3, peak_without
    assert peak_with < 1.2, peak_with


def test_a_moving_hands_arm_springs_stay_within_the_bound() -> None:
    """crosswise, first 4 s: while a hand is in Moving and another effector grips, its arm's springs
    stay within 0.5 of strength (MuJoCo's actuator force) and reach it; without the key they exceed it."""

    def run(text: str, check: bool) -> tuple[int, int]:
        sim = _sim(text, 4.0)
        hands = [(i, e) for i, e in enumerate(sim.climber.effectors) if e.name.endswith("hand")]
        bound_seen = over = 0
        for holding, states, spring, slack, clamped in springs(sim, 4.0):
            if holding.sum() < 2:
                continue
            for i, e in hands:
                if not (states[i] == EndEffectorState.MOVING and holding[i]):
                    continue
                free = ~clamped[e.chain]
                s, sl = np.abs(spring[e.chain])[free], slack[e.chain][free]
                if check:
                    assert np.all(s <= 0.5 + sl), (e.name, s.max())
                bound_seen += int(np.any(s > 0.5 - sl))
                over += int(np.any(s > 0.5 + 0.02))
        return bound_seen, over

    bound_seen, _ = run(builtin_text("crosswise"), True)
    _, over = run(_arms_off("crosswise"), False)
    assert bound_seen > 0, "the bound never acted: the test proved nothing"
    assert over > 0, "without the key no Moving arm exceeded 0.5: the test proved nothing"


def test_frogs_hanging_trunk_spring_is_bounded() -> None:
    """frog, first 4 s: while the body hangs on both hands with both feet in Swinging, the spine's and
    neck's flexion springs stay within 0.34 of strength and reach it (MuJoCo's actuator force); with
    the key off the spine's exceeds it there (the two-grip bound, 0.4)."""

    def run(text: str, check: bool) -> tuple[int, int]:
        sim = _sim(text, 4.0)
        m = sim.model
        acts = np.array([m.actuator("spine_flex").id, m.actuator("neck_flex").id])
        hands = np.array([e.name.endswith("hand") for e in sim.climber.effectors])
        seen = over = 0
        for holding, states, spring, slack, clamped in springs(sim, 4.0):
            feet_swing = all(s == EndEffectorState.SWINGING for s, h in zip(states, hands, strict=True) if not h)
            if not (np.all(holding == hands) and feet_swing):
                continue
            free = ~clamped[acts]
            s, sl = np.abs(spring[acts])[free], slack[acts][free]
            if check:
                assert np.all(s <= 0.34 + sl), spring[acts]
            seen += int(np.any(s > 0.34 - sl))
            over += int(np.any(s > 0.34 + 0.02))
        return seen, over

    seen, _ = run(builtin_text("frog"), True)
    _, over = run(_text("frog", (("hang_trunk_spring = 0.34", "hang_trunk_spring = 1"),)), False)
    assert seen > 0, "the bound never acted: the test proved nothing"
    assert over > 0, "without the key the trunk never exceeded 0.34 on the hands: the test proved nothing"


def test_the_least_norm_split_ignores_the_keys() -> None:
    """Route mode's split turns effort shaping off: the keys change nothing, bit for bit."""

    def qpos(text: str) -> np.ndarray:
        sim = ClimbSimulation(
            SimulationConfig(strategy=parse_strategy(text), duration_s=2.0, grip_distribution="least-norm")
        )
        assert not sim.controller.effort_shaping
        for _ in _grips(sim, 2.0):
            pass
        return sim.data.qpos.copy()

    off = (("hang_trunk_spring = 0.34", "hang_trunk_spring = 1"),)
    np.testing.assert_array_equal(qpos(builtin_text("async-frog")), qpos(_arms_off("async-frog")))
    np.testing.assert_array_equal(qpos(builtin_text("frog")), qpos(_text("frog", off)))


@pytest.mark.parametrize("key", ["moving_arm_spring", "hang_arm_spring", "hang_trunk_spring"])
@pytest.mark.parametrize("value", ["0", "1.5", "-0.2", '"a"'])
def test_the_keys_are_validated_fractions(key: str, value: str) -> None:
    text = builtin_text("leg-waiting-frog").replace("[defaults]\n", f"[defaults]\n{key} = {value}\n", 1)
    with pytest.raises(StrategyError, match=rf"defaults\.{key} \(line \d+\): must be a fraction of strength"):
        parse_strategy(text)
    assert load_strategy("crosswise").timing("left_hand").moving_arm_spring == pytest.approx(0.5)
