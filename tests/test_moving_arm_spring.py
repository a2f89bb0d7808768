"""The arm pulling up in Moving gives, and so does the hanging trunk (``ControllerConfig``).

The controller's ``moving_arm_spring`` / ``hang_arm_spring`` bound a Moving hand's arm springs (with
another grip / on both hands alone) and ``hang_trunk_spring`` the spine's and neck's flexion springs
while the body hangs on its hands with both legs swinging. Truths: MuJoCo's constraint forces of the
grips (``efc_force``, decoded by ``grip_forces``) and MuJoCo's own actuator force (after a tick,
``mj_forward`` on the unchanged state; where it is not clamped, ``f - tau_ff + kd qdot`` is the
spring, which the controller's lengths, a step old, may put over its bound by ``kp`` times the
change of the length over that step: the tolerance, as in ``tests/test_compliant_holding.py``; where
the damping is bounded, its clipped value is what the actuator's damping gives).
"""

from __future__ import annotations

import numpy as np
import pytest

from _spring_probe import springs
from oracles.grip_forces import grip_forces
from oracles.pose_metric import pose_metric
from wallclimb.climbing.loader import builtin_text, load_strategy, parse_strategy
from wallclimb.climbing.states import EndEffectorState
from wallclimb.control.config import PRESETS, ControllerConfig
from wallclimb.control.effort_shaping import HANG_PULL_LIMIT_RAD
from wallclimb.errors import InvalidParameterError, StrategyError
from wallclimb.model.anthropometry import BodyDimensions
from wallclimb.model.climber import GRAVITY_MPS2
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation

DEFAULT = PRESETS["default"]
ARMS_OFF = DEFAULT.with_values(moving_arm_spring=1.0, hang_arm_spring=1.0)
"""The default controller with the Moving arm's bounds off (1: compliant Holding's own)."""


def _sim(
    name: str, seconds: float, body: BodyDimensions | None = None, controller: ControllerConfig = DEFAULT
) -> ClimbSimulation:
    config = SimulationConfig(
        strategy=load_strategy(name), duration_s=seconds, body=body or BodyDimensions(), controller=controller
    )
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


def _hand_peak(controller: ControllerConfig, seconds: float, body: BodyDimensions | None = None) -> float:
    sim = _sim("crosswise", seconds, body, controller)
    return max(float(np.linalg.norm(f[:2], axis=1).max()) for _, _, _, f in _grips(sim, seconds))


def test_crosswise_hand_peak_falls_under_the_hand_goal() -> None:
    """crosswise at 1.95 m / 100 kg, first 2.2 s: its hand peak (t = 1.83 s, the left hand in Moving
    pulling against the left foot's straight leg) is over 1.2 body weights without the bound, under with it."""
    body = BodyDimensions(1.95, 100.0)
    with_bound = _hand_peak(DEFAULT, 2.2, body)
    without = _hand_peak(ARMS_OFF, 2.2, body)
    assert without > 1.2, without
    assert with_bound < 1.2, with_bound
    assert with_bound < without - 0.05


def test_async_frogs_catching_hand_carries_and_the_other_hand_is_spared() -> None:
    """async-frog, first 2 s: in the 50 ms after the left foot lets go (both hands alone), the left
    hand, in Moving since that tick, pushes down on its hold without the bounds and carries with them;
    the hands' peak falls under 1.2 body weights (1.43 without)."""

    def run(controller: ControllerConfig) -> tuple[float, float]:
        sim = _sim("async-frog", 2.0, controller=controller)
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

    up_with, peak_with = run(DEFAULT)
    up_without, peak_without = run(ARMS_OFF)
    assert up_without < 0.0, up_without
    assert up_with > 0.0, up_with
    assert peak_without > 1.3, peak_without
    assert peak_with < 1.2, peak_with


def test_a_moving_hands_arm_springs_stay_within_the_bound() -> None:
    """crosswise, first 4 s: while a hand is in Moving and another effector grips, its arm's springs
    stay within 0.5 of strength (MuJoCo's actuator force) and reach it; without the key they exceed it."""

    def run(controller: ControllerConfig, check: bool) -> tuple[int, int]:
        sim = _sim("crosswise", 4.0, controller=controller)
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

    bound_seen, _ = run(DEFAULT, True)
    _, over = run(ARMS_OFF, False)
    assert bound_seen > 0, "the bound never acted: the test proved nothing"
    assert over > 0, "without the key no Moving arm exceeded 0.5: the test proved nothing"


def test_frogs_hanging_trunk_spring_is_bounded() -> None:
    """frog, first 4 s: while the body hangs on both hands with both feet in Swinging, the spine's and
    neck's flexion springs stay within 0.34 of strength and reach it (MuJoCo's actuator force); with
    the key off the spine's exceeds it there (the two-grip bound, 0.4)."""

    def run(controller: ControllerConfig, check: bool) -> tuple[int, int]:
        sim = _sim("frog", 4.0, controller=controller)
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

    seen, _ = run(DEFAULT, True)
    _, over = run(DEFAULT.with_values(hang_trunk_spring=1.0), False)
    assert seen > 0, "the bound never acted: the test proved nothing"
    assert over > 0, "without the key the trunk never exceeded 0.34 on the hands: the test proved nothing"


def test_leg_waiting_frogs_long_strokes_are_not_held_back() -> None:
    """leg-waiting-frog at 1.95 m / 100 kg, first 5 s: its first stroke begins about 1.3 rad from the
    holding pose (the feet pushed before the hands caught), the later ones 1.7-2.5 rad. Judged where each
    stroke begins (the numpy oracle's pose metric on entering Moving, against pi/2), MuJoCo's actuator
    force shows: on a short stroke the hanging trunk's flexion springs stay within ``hang_trunk_spring``
    and reach it, and the arm's stay within ``moving_arm_spring`` once a foot grips; on a long stroke
    neither is held back, the arm not even after it has come within pi/2 of its holding pose."""
    sim = _sim("leg-waiting-frog", 5.0, BodyDimensions(1.95, 100.0))
    c, m, d = sim.controller, sim.model, sim.data
    trunk = np.array([m.actuator("spine_flex").id, m.actuator("neck_flex").id])
    hands = np.array([e.name.endswith("hand") for e in sim.climber.effectors])
    entry: dict[int, float] = {}
    before = list(c.states)
    trunk_short = trunk_long = arm_long_near = 0.0
    strokes: set[tuple[int, bool]] = set()
    for holding, states, spring, slack, clamped in springs(sim, 5.0):
        for i in (0, 1):
            if states[i] == EndEffectorState.MOVING and before[i] != EndEffectorState.MOVING:
                entry[i] = pose_metric(c.metrics[i]["hold"], d.xquat)
                strokes.add((i, entry[i] > HANG_PULL_LIMIT_RAD))
        before = list(states)
        moving = [i for i in (0, 1) if states[i] == EndEffectorState.MOVING and holding[i]]
        if not moving:
            continue
        long_stroke = any(entry[i] > HANG_PULL_LIMIT_RAD for i in moving)
        if np.all(holding == hands) and all(states[k] == EndEffectorState.SWINGING for k in (2, 3)):
            free = ~clamped[trunk]
            s, sl = np.abs(spring[trunk])[free], slack[trunk][free]
            if long_stroke:
                trunk_long = max(trunk_long, float(np.max(s - sl, initial=0.0)))
            else:
                assert np.all(s <= 0.34 + sl), spring[trunk]
                trunk_short = max(trunk_short, float(np.max(s + sl, initial=0.0)))
        elif holding[~hands].any():
            for i in moving:
                chain = sim.climber.effectors[i].chain
                free = ~clamped[chain]
                s, sl = np.abs(spring[chain])[free], slack[chain][free]
                if entry[i] <= HANG_PULL_LIMIT_RAD:
                    assert np.all(s <= 0.5 + sl), (i, s.max())
                elif pose_metric(c.metrics[i]["hold"], d.xquat) <= HANG_PULL_LIMIT_RAD:
                    arm_long_near = max(arm_long_near, float(np.max(s - sl, initial=0.0)))
    assert {long for _, long in strokes} == {False, True}, strokes
    assert trunk_short > 0.34, "the trunk's bound never acted on a short stroke: the test proved nothing"
    assert trunk_long > 0.34 + 0.02, trunk_long
    assert arm_long_near > 0.5 + 0.02, arm_long_near


def test_the_least_norm_split_ignores_the_keys() -> None:
    """Route mode's split turns effort shaping off: the keys change nothing, bit for bit."""

    def qpos(name: str, controller: ControllerConfig) -> np.ndarray:
        sim = ClimbSimulation(
            SimulationConfig(
                strategy=load_strategy(name), duration_s=2.0, grip_distribution="least-norm", controller=controller
            )
        )
        assert not sim.controller.effort_shaping
        for _ in _grips(sim, 2.0):
            pass
        return sim.data.qpos.copy()

    off = DEFAULT.with_values(hang_trunk_spring=1.0)
    np.testing.assert_array_equal(qpos("async-frog", DEFAULT), qpos("async-frog", ARMS_OFF))
    np.testing.assert_array_equal(qpos("frog", DEFAULT), qpos("frog", off))


@pytest.mark.parametrize("key", ["moving_arm_spring", "hang_arm_spring", "hang_trunk_spring"])
@pytest.mark.parametrize("value", [0, 1.5, -0.2, "a"])
def test_the_keys_are_validated_fractions(key: str, value: object) -> None:
    with pytest.raises(InvalidParameterError, match=rf"controller {key}=.*must (lie in \(0, 1\]|be a finite number)"):
        DEFAULT.with_values(**{key: value})
    assert DEFAULT.moving_arm_spring == pytest.approx(0.5)


@pytest.mark.parametrize("key", ["moving_arm_spring", "hang_arm_spring", "hang_trunk_spring"])
def test_a_strategy_file_with_the_key_is_refused_with_one_line(key: str) -> None:
    """The key moved to the controller: a strategy file that still sets it fails with one line naming
    where the setting lives now (ignoring it would run another climb than the file says)."""
    text = builtin_text("leg-waiting-frog").replace("[defaults]\n", f"[defaults]\n{key} = 0.5\n", 1)
    with pytest.raises(StrategyError) as info:
        parse_strategy(text)
    message = str(info.value)
    assert "\n" not in message
    assert f"defaults.{key} (line 5): controller tuning" in message
    assert f"ControllerConfig.{key}" in message and "--controller" in message
