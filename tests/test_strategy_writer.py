"""dump_strategy is the inverse of the loader: every strategy written reads back equal, bit for bit."""

from __future__ import annotations

import tomllib
from dataclasses import replace

import pytest

from wallclimb.climbing.loader import builtin_names, load_strategy, parse_strategy
from wallclimb.climbing.strategy import LimbTiming, Rule, Strategy
from wallclimb.climbing.writer import dump_strategy


@pytest.mark.parametrize("name", builtin_names())
def test_every_builtin_round_trips(name: str) -> None:
    strategy = load_strategy(name)
    assert parse_strategy(dump_strategy(strategy)) == strategy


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


def test_edited_strategy_round_trips() -> None:
    s = load_strategy("frog")
    rules = list(s.rules)
    rules[1] = replace(rules[1], delay=0.7123)
    edited = replace(s, rules=tuple(rules), limbs={"right_hand": {"give_up": 0.9}})
    assert parse_strategy(dump_strategy(edited)) == edited
