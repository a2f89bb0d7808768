"""dump_strategy is the loader's inverse: load(dump(s)) == s, checked by Python's own TOML reader.

The truth is ``tomllib`` (the standard library's TOML parser) and the loader's validation: every
dumped text must parse as TOML and give back an equal Strategy, for every built-in and example
strategy and for randomly edited timings, delays, names and pose angles.
"""

from __future__ import annotations

import tomllib
from dataclasses import replace
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wallclimb.climbing.loader import builtin_names, load_strategy, parse_strategy
from wallclimb.climbing.poses import chain_keys
from wallclimb.climbing.strategy import LimbTiming, Rule, Strategy
from wallclimb.climbing.writer import dump_strategy
from wallclimb.errors import StrategyError
from wallclimb.model.skeleton import EFFECTORS

EXAMPLES = sorted((Path(__file__).parent.parent / "examples" / "strategies").glob("*.toml"))


@pytest.mark.parametrize("source", [*builtin_names(), *map(str, EXAMPLES)])
def test_every_shipped_strategy_round_trips(source: str) -> None:
    strategy = load_strategy(source)
    text = dump_strategy(strategy)
    tomllib.loads(text)  # valid TOML for the standard library's reader
    assert parse_strategy(text) == strategy


seconds = st.floats(min_value=0.001, max_value=100.0, allow_nan=False)
delays = st.floats(min_value=0.0, max_value=100.0, allow_nan=False)
angles = st.floats(min_value=-360.0, max_value=360.0, allow_nan=False)
text = st.text(st.characters(blacklist_categories=("Cs",)), min_size=1, max_size=30)


@settings(max_examples=60, deadline=None, database=None)
@given(
    name=text.filter(lambda s: s.strip() and s.isprintable()),
    description=st.text(max_size=40),
    give_up=seconds,
    move_after=st.none() | delays,
    limb_timings=st.dictionaries(
        st.sampled_from(EFFECTORS),
        st.fixed_dictionaries(
            {}, optional={"give_up": seconds, "move_after": delays, "reach_tolerance": st.floats(0.01, 3.0)}
        ),
        max_size=4,
    ),
    delay_values=st.lists(delays, min_size=3, max_size=3),
    shoulder=angles,
    knee=st.integers(-360, 360),
)
def test_edited_strategies_round_trip(
    name: str,
    description: str,
    give_up: float,
    move_after: float | None,
    limb_timings: dict[str, dict[str, float]],
    delay_values: list[float],
    shoulder: float,
    knee: int,
) -> None:
    base = load_strategy("crosswise")
    rules = tuple(replace(r, delay=d) for r, d in zip(base.rules, delay_values, strict=True))
    assert "shoulder_flex" in chain_keys("left_hand") and "knee_flex" in chain_keys("left_foot")
    edited = Strategy(
        name=name,
        description=description,
        rules=rules,
        defaults=LimbTiming(give_up=give_up, move_after=move_after),
        limbs=limb_timings,
        poses={"hands": {"swing": {"shoulder_flex": shoulder}}, "left_foot": {"hold": {"knee_flex": knee}}},
    )
    assert parse_strategy(dump_strategy(edited)) == edited


def test_a_null_override_is_a_clear_error_not_a_broken_file() -> None:
    s = Strategy(
        name="x", rules=(Rule(when=("start",), then=("left_hand:swing",)),), limbs={"left_hand": {"move_after": None}}
    )
    with pytest.raises(StrategyError, match=r"limb.left_hand.move_after: None cannot be written"):
        dump_strategy(s)


def test_awkward_values_round_trip_exactly() -> None:
    strategy = Strategy(
        name='my "frog" \u00e9 \\ back-slash',
        description="line with 'quotes' and # not a comment",
        defaults=LimbTiming(give_up=0.1 + 0.2, move_after=None, move_limit=1e-5, reach_tolerance=3.0),
        limbs={"left_foot": {"give_up": 2, "move_after": 0.0}, "right_hand": {}},
        rules=(
            Rule(when=("start",), then=("left_hand:swing", "right_foot:swing"), delay=1 / 3),
            Rule(when=("left_hand:holding",), then=("left_hand:move",), delay=0),
        ),
        poses={"hands": {"swing": {"elbow_flex": 12.345678901234567}}, "left_foot": {"hold": {"knee_flex": -5}}},
    )
    text = dump_strategy(strategy)
    back = parse_strategy(text)
    assert back == strategy
    assert back.defaults.give_up == 0.1 + 0.2  # the same double, not a rounded print
    assert back.rules[0].delay == 1 / 3
    assert tomllib.loads(text)["limb"]["left_foot"]["give_up"] == 2  # ints stay ints
