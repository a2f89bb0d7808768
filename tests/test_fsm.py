"""End-effector state machine (paper Sec. IV, Fig. 4 and Fig. 5) with a fake limb sensor."""

from __future__ import annotations

from dataclasses import dataclass, field

import pytest

from wallclimb.climbing.fsm import EndEffectorStateMachine
from wallclimb.climbing.states import EVENT_STATES, EndEffectorState
from wallclimb.climbing.strategy import LimbTiming

S = EndEffectorState
TOL = 0.2


@dataclass
class FakeSensor:
    """What the machine sees: pose errors by kind and wall contact; records what it was asked."""

    errors: dict[str, float] = field(default_factory=lambda: {"swing": 1.0, "hold": 1.0})
    touching: bool = False
    asked: list[str] = field(default_factory=list)

    def pose_error(self, kind: str) -> float:
        self.asked.append(kind)
        return self.errors[kind]

    def touching_wall(self) -> bool:
        self.asked.append("touch")
        return self.touching


def _machine(**timing: float | None) -> EndEffectorStateMachine:
    values = {"give_up": 1.5, "move_after": None, "move_limit": 1.0, "reach_tolerance": TOL} | timing
    return EndEffectorStateMachine("right_hand", LimbTiming(**values), t_s=0.0)


def _swing(fsm: EndEffectorStateMachine, sensor: FakeSensor, t: float) -> None:
    fsm.request("swing")
    assert fsm.update(t, sensor) == ["swinging"]


def test_starts_holding_fixed_and_stays_without_requests() -> None:
    fsm, sensor = _machine(), FakeSensor()
    assert fsm.state == S.FIXED and fsm.state.is_holding
    for t in (0.001, 0.5, 10.0):
        assert fsm.update(t, sensor) == []
    assert fsm.state == S.FIXED
    assert "touch" not in sensor.asked and "swing" not in sensor.asked


def test_fixed_to_moving_after_move_after_once_per_holding() -> None:
    fsm, sensor = _machine(move_after=0.2), FakeSensor()
    assert fsm.update(0.199, sensor) == []
    assert fsm.update(0.2, sensor) == ["moving"]
    assert fsm.state == S.MOVING and fsm.entered_s == 0.2
    sensor.errors["hold"] = 0.0  # the holding pose is reached
    assert fsm.update(0.3, sensor) == ["fixed"]
    assert fsm.update(5.0, sensor) == []  # move_after fires once per Holding, not again
    assert fsm.state == S.FIXED


def test_move_request_moves_a_fixed_limb() -> None:
    fsm, sensor = _machine(), FakeSensor()
    fsm.request("move")
    assert fsm.update(0.1, sensor) == ["moving"]
    assert fsm.pending == set()


def test_moving_to_fixed_when_pose_reached() -> None:
    fsm, sensor = _machine(), FakeSensor()
    fsm.request("move")
    fsm.update(0.1, sensor)
    sensor.errors["hold"] = TOL + 1e-6
    assert fsm.update(0.2, sensor) == []
    sensor.errors["hold"] = TOL - 1e-6
    assert fsm.update(0.3, sensor) == ["fixed"]
    assert "hold" in sensor.asked and "swing" not in sensor.asked


def test_moving_to_fixed_at_move_limit() -> None:
    fsm, sensor = _machine(move_limit=1.0), FakeSensor()
    fsm.request("move")
    fsm.update(0.5, sensor)
    assert fsm.update(1.499, sensor) == []
    assert fsm.update(1.5, sensor) == ["fixed"]


@pytest.mark.parametrize("start", [S.FIXED, S.MOVING])
def test_swing_from_either_holding_substate(start: EndEffectorState) -> None:
    fsm, sensor = _machine(), FakeSensor()
    if start == S.MOVING:
        fsm.request("move")
        fsm.update(0.1, sensor)
    assert fsm.state == start
    _swing(fsm, sensor, 0.2)
    assert fsm.state == S.SWINGING and not fsm.state.is_holding
    assert fsm.swings == 1


def test_swinging_to_reached_on_pose() -> None:
    fsm, sensor = _machine(), FakeSensor()
    _swing(fsm, sensor, 0.0)
    sensor.asked.clear()
    assert fsm.update(0.1, sensor) == []
    assert sensor.asked == ["swing"]  # judged against the swinging pose
    sensor.errors["swing"] = 0.1
    assert fsm.update(0.2, sensor) == ["reached"]
    assert fsm.state == S.REACHED and fsm.state.is_reaching
    assert fsm.give_ups == 0


def test_swinging_to_gave_up_after_give_up_time() -> None:
    fsm, sensor = _machine(give_up=1.5), FakeSensor()
    _swing(fsm, sensor, 1.0)
    assert fsm.update(2.499, sensor) == []
    assert fsm.update(2.5, sensor) == ["gave_up"]
    assert fsm.state == S.GAVE_UP and fsm.state.is_reaching
    assert fsm.give_ups == 1


@pytest.mark.parametrize("via", ["reached", "gave_up"])
def test_touching_the_wall_enters_holding_with_both_events(via: str) -> None:
    fsm, sensor = _machine(give_up=1.0, move_after=0.3), FakeSensor()
    _swing(fsm, sensor, 0.0)
    if via == "reached":
        sensor.errors["swing"] = 0.0
        fsm.update(0.4, sensor)
    else:
        fsm.update(1.0, sensor)
    assert fsm.state.event_name == via
    t_reach = fsm.entered_s
    assert fsm.update(1.2, sensor) == []  # not touching yet
    assert fsm.current_reach_s(1.2) == pytest.approx(1.2 - t_reach)
    sensor.touching = True
    assert fsm.update(1.5, sensor) == ["holding", "fixed"]
    assert fsm.state == S.FIXED and fsm.holding_since_s == 1.5
    assert fsm.longest_reach_s == pytest.approx(1.5 - t_reach)
    assert fsm.current_reach_s(2.0) == 0.0
    # move_after counts from the new Holding, and fires again in it.
    assert fsm.update(1.79, sensor) == []
    assert fsm.update(1.8, sensor) == ["moving"]


def test_swing_request_stays_pending_while_not_holding() -> None:
    fsm, sensor = _machine(), FakeSensor()
    _swing(fsm, sensor, 0.0)
    fsm.request("swing")  # asked again while swinging: not possible now
    assert fsm.update(0.1, sensor) == []
    assert fsm.state == S.SWINGING and fsm.pending == {"swing"}
    sensor.errors["swing"] = 0.0
    assert fsm.update(0.2, sensor) == ["reached"]
    assert fsm.pending == {"swing"}
    sensor.touching = True
    assert fsm.update(0.3, sensor) == ["holding", "fixed"]
    assert fsm.update(0.301, sensor) == ["swinging"]  # applied as soon as holding allows it
    assert fsm.pending == set() and fsm.swings == 2


def test_swing_wins_over_move() -> None:
    fsm, sensor = _machine(), FakeSensor()
    fsm.request("move")
    fsm.request("swing")
    assert fsm.update(0.1, sensor) == ["swinging"]


def test_every_event_name_is_a_declared_event_state() -> None:
    assert {s.event_name for s in S} | {"holding"} == set(EVENT_STATES)
    assert [s for s in S if s.is_holding] == [S.FIXED, S.MOVING]
    assert [s for s in S if s.is_reaching] == [S.REACHED, S.GAVE_UP]


def test_a_machine_made_without_a_start_time_starts_at_zero_and_has_no_reach_yet() -> None:
    """The defaults: holding since t = 0 (so ``move_after`` counts from 0), no reach episode open."""
    fsm = EndEffectorStateMachine("left_foot", LimbTiming(move_after=0.5))
    sensor = FakeSensor()
    assert fsm.current_reach_s(3.0) == 0.0 and fsm.longest_reach_s == 0.0
    assert fsm.update(0.49, sensor) == []
    assert fsm.update(0.5, sensor) == ["moving"]


def test_swings_give_ups_and_reach_times_add_up_over_cycles() -> None:
    """Three swings, two of them given up: the counters count every one, the longest reach is kept."""
    fsm, sensor = _machine(give_up=0.5), FakeSensor()
    t = 0.0
    for cycle, (reach, touch_after) in enumerate(((False, 0.3), (True, 0.7), (False, 0.2))):
        t += 1.0
        _swing(fsm, sensor, t)
        sensor.errors["swing"] = 0.1 if reach else 1.0
        t += 0.5 if not reach else 0.2
        assert fsm.update(t, sensor) == (["reached"] if reach else ["gave_up"]), cycle
        sensor.touching = False
        assert fsm.update(t + touch_after / 2, sensor) == []
        sensor.touching = True
        assert fsm.update(t + touch_after, sensor) == ["holding", "fixed"]
        sensor.touching = False
        sensor.errors["swing"] = 1.0
        t += touch_after
    assert fsm.swings == 3 and fsm.give_ups == 2
    assert fsm.longest_reach_s == pytest.approx(0.7)


@pytest.mark.parametrize("dt", [0.002, 0.001, 3e-4])
def test_a_timer_ends_at_the_first_tick_its_condition_holds_with_time_summed_as_mujoco_sums_it(dt: float) -> None:
    # The stepping loop wakes Python at the first tick where the state machine's own timer condition holds
    # (EndEffectorStateMachine.timer); the machine itself is the truth: it must change state at that tick and
    # at no tick before, with the clock summed step by step as mj_step sums data.time (rounding included).
    for start, timing in ((0.0137, {"move_after": 0.3}), (0.5, {"give_up": 0.7}), (1.1, {"move_limit": 0.45})):
        fsm, sensor = _machine(**timing), FakeSensor()
        t = start
        if "give_up" in timing:
            _swing(fsm, sensor, t)
        elif "move_limit" in timing:
            fsm.request("move")
            assert fsm.update(t, sensor) == ["moving"]
        else:  # Fixed's move_after counts from a grip formed at ``start``
            _swing(fsm, sensor, t)
            sensor.errors["swing"] = 0.0
            assert fsm.update(t, sensor) == ["reached"]
            sensor.touching = True
            assert fsm.update(t, sensor) == ["holding", "fixed"]
        timer = fsm.timer()
        assert timer is not None
        at_s, since_s, after_s = timer
        state = fsm.state
        for _ in range(100_000):
            t += dt
            due = t >= at_s and t - since_s >= after_s
            events = fsm.update(t, sensor)
            assert bool(events) == due, (timing, t, events)
            if due:
                assert fsm.state != state
                break
        else:
            raise AssertionError("the timer never ended")
