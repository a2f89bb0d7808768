"""The built-in strategies pinned to the paper's figures they come from (Fig. 7, 9-13).

The paper gives each strategy's structure (which limbs swing together, which move in Holding while
others swing) and, for the asynchronous frog only, numbers: swing waits of 0.5 s for the left arm
and leg and 0.05 s for the right (Fig. 12). The other waits are wallclimb's choices, documented in
``docs/strategies.md``; :data:`SPEC` writes all of them down once, so that a changed delay, rule
or timing in a strategy file fails here. The structural checks test the paper's words directly;
the manager test checks that the delays act as delays.
"""

from __future__ import annotations

import dataclasses
import tomllib

import pytest

from wallclimb.climbing.loader import builtin_names, builtin_text, load_strategy
from wallclimb.climbing.manager import StrategyManager
from wallclimb.climbing.strategy import MOVED_TO_CONTROLLER, LimbTiming
from wallclimb.model.skeleton import EFFECTORS

RH, LH, RF, LF = "right_hand", "left_hand", "right_foot", "left_foot"
HANDS, FEET = (RH, LH), (RF, LF)


def _holding(*effectors: str) -> tuple[str, ...]:
    return tuple(f"{e}:holding" for e in effectors)


def _do(action: str, *effectors: str) -> tuple[str, ...]:
    return tuple(f"{e}:{action}" for e in effectors)


PAPER_TIMING = LimbTiming(give_up=1.5, move_limit=1.5, reach_tolerance=0.2)
"""Give-up 1.5 s, Moving at most 1.5 s, pose reached within 0.2 rad: the same for every built-in."""

MOVE_RAMP_S = {"crosswise": 0.8, "frog": 0.3, "three-to-one": 0.6, "async-frog": 0.6, "leg-waiting-frog": 0.5}
"""Not in the paper (motion style, docs/strategies.md): each strategy's minimum-jerk ramp of Moving,
chosen per strategy from a 60 s sweep; all-at-once keeps the paper's step."""
SWING_RAMP_S = {"crosswise": 0.4, "frog": 0.3, "three-to-one": 0.1, "async-frog": 0.1}
"""Not in the paper (motion style): Swinging's minimum-jerk ramp, where the strategy matrix showed it helps
(leg-waiting-frog gained nothing; 0.3 s made three-to-one, leg-waiting-frog and async-frog 17-62 %
slower, docs/effort.md)."""

SPEC: dict[str, dict] = {
    # Fig. 7 / Fig. 10: crosswise pairs, t_rh = t_lf and t_lh = t_rf (synchronised), 0.5 s.
    "crosswise": {
        "timing": {e: LimbTiming(give_up=1.5, move_after=0.2, move_limit=1.5, reach_tolerance=0.2) for e in EFFECTORS},
        "rules": [
            (("start",), 0.5, _do("swing", LH, RF)),
            (_holding(LH, RF), 0.5, _do("swing", RH, LF)),
            (_holding(RH, LF), 0.5, _do("swing", LH, RF)),
        ],
    },
    # Fig. 9: arms swing together while the legs move in Holding, then the other way round.
    "frog": {
        "timing": {e: PAPER_TIMING for e in EFFECTORS},
        "rules": [
            (("start",), 0.5, _do("swing", *HANDS) + _do("move", *FEET)),
            (_holding(*HANDS), 0.3, _do("swing", *FEET) + _do("move", *HANDS)),
            (_holding(*FEET), 0.3, _do("swing", *HANDS) + _do("move", *FEET)),
        ],
    },
    # Fig. 11: the right arm alone, then the other three together.
    "three-to-one": {
        "timing": {e: LimbTiming(give_up=1.5, move_after=0.2, move_limit=1.5, reach_tolerance=0.2) for e in EFFECTORS},
        "rules": [
            (("start",), 0.5, _do("swing", RH)),
            (_holding(RH), 0.4, _do("swing", LH, RF, LF)),
            (_holding(LH, RF, LF), 0.4, _do("swing", RH)),
        ],
    },
    # Fig. 12: frog with swing waits 0.5 s (left arm and leg) and 0.05 s (right arm and leg).
    "async-frog": {
        "timing": {e: PAPER_TIMING for e in EFFECTORS},
        "rules": [
            (("start",), 0.05, _do("swing", RH) + _do("move", RF)),
            (("start",), 0.5, _do("swing", LH) + _do("move", LF)),
            (_holding(*HANDS), 0.05, _do("swing", RF) + _do("move", RH)),
            (_holding(*HANDS), 0.5, _do("swing", LF) + _do("move", LH)),
            (_holding(*FEET), 0.05, _do("swing", RH) + _do("move", RF)),
            (_holding(*FEET), 0.5, _do("swing", LH) + _do("move", LF)),
        ],
    },
    # Fig. 13: frog whose legs start moving late (0.8 s) in their Holding state.
    "leg-waiting-frog": {
        "timing": {
            RH: PAPER_TIMING,
            LH: PAPER_TIMING,
            RF: LimbTiming(give_up=1.5, move_after=0.8, move_limit=1.5, reach_tolerance=0.2),
            LF: LimbTiming(give_up=1.5, move_after=0.8, move_limit=1.5, reach_tolerance=0.2),
        },
        "rules": [
            (("start",), 0.5, _do("swing", *HANDS)),
            (_holding(*HANDS), 0.3, _do("swing", *FEET) + _do("move", *HANDS)),
            (_holding(*FEET), 0.3, _do("swing", *HANDS)),
        ],
    },
    # The paper's finding that coordination matters: all four at once, nothing holds.
    "all-at-once": {
        "timing": {e: LimbTiming(give_up=1.5, move_after=0.2) for e in EFFECTORS},
        "rules": [
            (("start",), 0.5, _do("swing", *EFFECTORS)),
            (_holding(*EFFECTORS), 0.5, _do("swing", *EFFECTORS)),
        ],
    },
}


def test_the_builtins_are_the_specified_ones() -> None:
    assert sorted(builtin_names()) == sorted(SPEC)


@pytest.mark.parametrize("name", list(SPEC))
def test_builtin_rules_delays_and_timings(name: str) -> None:
    s = load_strategy(name)
    spec = SPEC[name]
    assert s.name == name
    assert [(tuple(r.when), float(r.delay), tuple(r.then)) for r in s.rules] == spec["rules"]
    for e in EFFECTORS:
        want = dataclasses.replace(
            spec["timing"][e],
            move_ramp=MOVE_RAMP_S.get(name, 0.0),
            swing_ramp=SWING_RAMP_S.get(name, 0.0),
        )
        assert s.timing(e) == want, e


@pytest.mark.parametrize("name", list(SPEC))
def test_builtin_files_carry_no_controller_tuning(name: str) -> None:
    """A strategy file says what the paper's say (rules, timers, poses, motion style): no key of
    ``MOVED_TO_CONTROLLER`` appears anywhere in a built-in's text."""
    doc = tomllib.loads(builtin_text(name))
    tables = [doc.get("defaults", {}), *doc.get("limb", {}).values()]
    assert not [k for t in tables for k in t if k in MOVED_TO_CONTROLLER]
    assert set(LimbTiming.__dataclass_fields__).isdisjoint(MOVED_TO_CONTROLLER)


def _swing_delays(name: str) -> dict[str, set[float]]:
    out: dict[str, set[float]] = {e: set() for e in EFFECTORS}
    for r in load_strategy(name).rules:
        for a in r.then:
            effector, action = a.split(":")
            if action == "swing":
                out[effector].add(float(r.delay))
    return out


def test_async_frog_swing_waits_are_the_papers() -> None:
    """Fig. 12: "swing wait duration of left arm and left leg is 0.5 and ... of right arm and right leg is 0.05"."""
    waits = _swing_delays("async-frog")
    assert waits == {RH: {0.05}, RF: {0.05}, LH: {0.5}, LF: {0.5}}


def test_crosswise_is_synchronised_as_in_fig7() -> None:
    """Fig. 7: t_rh = t_lf and t_lh = t_rf; each diagonal pair swings in one rule, after the other holds."""
    s = load_strategy("crosswise")
    waits = _swing_delays("crosswise")
    assert waits[RH] == waits[LF] and waits[LH] == waits[RF]
    pairs = {frozenset(a.split(":")[0] for a in r.then) for r in s.rules}
    assert pairs == {frozenset({LH, RF}), frozenset({RH, LF})}


@pytest.mark.parametrize("name", ["frog", "async-frog", "leg-waiting-frog"])
def test_frogs_swing_arms_and_legs_in_turn(name: str) -> None:
    """Fig. 9, 12, 13: the arms swing together and the legs together, never an arm with a leg."""
    for r in load_strategy(name).rules:
        swung = {a.split(":")[0] for a in r.then if a.endswith(":swing")}
        assert swung <= set(HANDS) or swung <= set(FEET), r
        if any(w.endswith(":holding") for w in r.when):
            # what swings is the other pair than the one that just took hold
            held = {w.split(":")[0] for w in r.when}
            assert not (swung & held)


@pytest.mark.parametrize("name", list(SPEC))
def test_delays_act_as_delays_in_the_manager(name: str) -> None:
    """Each rule fires in the strategy manager ``delay`` after the last of its events (1 ms ticks)."""
    strategy = load_strategy(name)
    for index, (when, delay, _) in enumerate(SPEC[name]["rules"]):
        manager = StrategyManager(strategy)
        t0 = 2.0
        for k, ev in enumerate(when):
            manager.notify(ev, t0 - 0.1 * (len(when) - 1 - k))  # the last event at t0
        fired_at = None
        for tick in range(0, 1200):
            t = t0 + tick * 1e-3
            manager.due_actions(t)
            if any(i == index for _, i in manager.fired):
                fired_at = t
                break
        assert fired_at == pytest.approx(t0 + delay, abs=1e-9), (name, index)
