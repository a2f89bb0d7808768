"""The strategy manager (paper Sec. IV-D, Fig. 7): event -> action rules with delays."""

from __future__ import annotations

from wallclimb.climbing.loader import load_strategy
from wallclimb.climbing.manager import StrategyManager
from wallclimb.climbing.strategy import Rule, Strategy

START = Rule(when=("start",), then=("left_hand:swing", "right_foot:swing"), delay=0.5)
PAIR = Rule(when=("left_hand:holding", "right_foot:holding"), then=("right_hand:swing", "left_foot:swing"), delay=0.5)


def _manager(*rules: Rule) -> StrategyManager:
    return StrategyManager(Strategy(name="test", rules=rules))


def test_start_rule_fires_once_after_its_delay() -> None:
    m = _manager(START)
    m.notify("start", 0.0)
    assert m.due_actions(0.0) == []
    assert m.due_actions(0.499) == []
    assert m.due_actions(0.5) == [("left_hand", "swing"), ("right_foot", "swing")]
    for t in (0.5, 0.6, 10.0):
        assert m.due_actions(t) == []
    assert m.fired == [(0.5, 0)]


def test_rule_waits_for_all_its_events_then_the_delay_from_the_latest() -> None:
    m = _manager(START, PAIR)
    m.notify("left_hand:holding", 1.0)
    assert m.due_actions(5.0) == []  # only one of the two events
    m.notify("right_foot:holding", 1.2)
    assert m.due_actions(1.69) == []
    assert m.due_actions(1.7) == [("right_hand", "swing"), ("left_foot", "swing")]


def test_a_repeated_event_restarts_the_delay() -> None:
    m = _manager(START, PAIR)
    m.notify("left_hand:holding", 1.0)
    m.notify("right_foot:holding", 1.2)
    m.notify("left_hand:holding", 1.5)  # before the rule fired: the latest event counts
    assert m.due_actions(1.7) == []
    assert m.due_actions(2.0) == [("right_hand", "swing"), ("left_foot", "swing")]


def test_after_firing_every_event_must_happen_again() -> None:
    m = _manager(START, PAIR)
    m.notify("left_hand:holding", 1.0)
    m.notify("right_foot:holding", 1.0)
    assert m.due_actions(1.5) != []
    m.notify("left_hand:holding", 3.0)
    assert m.due_actions(10.0) == []  # right_foot has not held again since the firing
    m.notify("right_foot:holding", 11.0)
    assert m.due_actions(11.4) == []
    assert m.due_actions(11.5) == [("right_hand", "swing"), ("left_foot", "swing")]
    assert [i for _, i in m.fired] == [1, 1]


def test_unrelated_events_are_ignored_and_zero_delay_fires_at_once() -> None:
    m = _manager(
        Rule(when=("start",), then=("left_hand:swing",)), Rule(when=("right_hand:reached",), then=("left_foot:move",))
    )
    m.notify("start", 0.0)
    assert m.due_actions(0.0) == [("left_hand", "swing")]
    m.notify("right_hand:holding", 1.0)
    m.notify("left_foot:reached", 1.0)
    assert m.due_actions(2.0) == []
    m.notify("right_hand:reached", 2.5)
    assert m.due_actions(2.5) == [("left_foot", "move")]


def test_two_rules_due_together_both_fire() -> None:
    a = Rule(when=("start",), then=("left_hand:swing",), delay=0.2)
    b = Rule(when=("start",), then=("right_foot:move",), delay=0.1)
    m = _manager(a, b)
    m.notify("start", 0.0)
    assert m.due_actions(0.15) == [("right_foot", "move")]
    assert m.due_actions(0.3) == [("left_hand", "swing")]


def test_builtin_crosswise_follows_fig7() -> None:
    """Fig. 7: LH+RF swing first; RH+LF swing a delay after LH and RF hold; and back."""
    m = StrategyManager(load_strategy("crosswise"))
    m.notify("start", 0.0)
    first = set(m.due_actions(10.0))
    assert first == {("left_hand", "swing"), ("right_foot", "swing")}
    m.notify("left_hand:holding", 11.0)
    m.notify("right_foot:holding", 11.1)
    second = m.due_actions(20.0)
    assert set(second) == {("right_hand", "swing"), ("left_foot", "swing")}
    m.notify("right_hand:holding", 21.0)
    m.notify("left_foot:holding", 21.0)
    assert set(m.due_actions(30.0)) == first
