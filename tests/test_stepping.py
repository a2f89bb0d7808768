"""The stepping loop (physics and plain ticks in C, Python at events) climbs exactly as ticks run one by one
in Python: the same states, controls, events, summary and trajectory, bit for bit, and it hands only a few
ticks to Python."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from wallclimb.climbing.loader import load_strategy
from wallclimb.routes import load_route
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation


class OneByOne(ClimbSimulation):
    """Every tick from Python (:meth:`ClimbSimulation.step_tick`), as the live session climbs."""

    def advance(self, recorder: Any = None, max_ticks: int = 1) -> bool:
        return all(super(OneByOne, self).advance(recorder, 1) for _ in range(max_ticks))


class Counting(ClimbSimulation):
    """Counts the ticks whose control Python ran."""

    python_ticks = 0

    def _control(self) -> None:
        self.python_ticks += 1
        super()._control()


def _both(config: SimulationConfig, tmp_path: Path) -> tuple[Counting, OneByOne, dict[str, Any], dict[str, Any]]:
    loop, ref = Counting(config), OneByOne(config)
    a = loop.run(out_dir=tmp_path / "loop")
    b = ref.run(out_dir=tmp_path / "ref")
    return loop, ref, a, b


def _assert_same(loop: ClimbSimulation, ref: ClimbSimulation, a: dict[str, Any], b: dict[str, Any], tmp: Path) -> None:
    a, b = dict(a), dict(b)
    for s in (a, b):
        s.pop("wall_time_s", None)
        s.pop("real_time_factor", None)
    assert a == b
    for name in ("qpos", "qvel", "act", "ctrl", "qacc_warmstart", "eq_active", "xfrc_applied"):
        assert np.array_equal(getattr(loop.data, name), getattr(ref.data, name)), name
    assert loop.controller.events == ref.controller.events
    with np.load(tmp / "loop" / "trajectory.npz") as za, np.load(tmp / "ref" / "trajectory.npz") as zb:
        assert sorted(za.files) == sorted(zb.files)
        for name in za.files:
            if name != "metadata":
                x, y = za[name], zb[name]
                assert np.array_equal(x, y, equal_nan=x.dtype.kind == "f"), name


@pytest.mark.parametrize("strategy", ["crosswise", "frog", "three-to-one", "async-frog", "leg-waiting-frog"])
def test_loop_climbs_bit_for_bit_as_ticks_one_by_one(strategy: str, tmp_path: Path) -> None:
    config = SimulationConfig(strategy=load_strategy(strategy), duration_s=12.0)
    loop, ref, a, b = _both(config, tmp_path)
    _assert_same(loop, ref, a, b, tmp_path)
    assert len(loop.controller.events) > 50  # a real climb, with many state changes
    # Python runs the events only: a few percent of the ticks (each event, its timers' early wakes).
    assert loop.python_ticks < 0.1 * loop.ticks, (loop.python_ticks, loop.ticks)


@pytest.mark.parametrize(
    ("label", "changes"),
    [
        ("paper controller", {"controller": "paper"}),
        ("paper step, 10 steps a tick", {"timestep_s": 1e-4, "duration_s": 3.0}),
        ("control every 4th step", {"control_rate_hz": 125.0}),
        ("grip limits", {"grip_limits": True}),
        ("a route", {"route": load_route("ladder")}),
    ],
)
def test_loop_climbs_bit_for_bit_in_other_configurations(label: str, changes: dict[str, Any], tmp_path: Path) -> None:
    fields: dict[str, Any] = {"strategy": load_strategy("crosswise"), "duration_s": 8.0, **changes}
    loop, ref, a, b = _both(SimulationConfig(**fields), tmp_path)
    _assert_same(loop, ref, a, b, tmp_path)


def test_grip_limits_reach_python_only_while_a_grip_is_over_its_limit(tmp_path: Path) -> None:
    """The loop judges every grip in C after each step and hands the tick to Python once one goes over its
    hold's limit; Python then times the over-load tick by tick until the grip is within it or breaks."""
    config = SimulationConfig(strategy=load_strategy("crosswise"), duration_s=12.0, grip_limits=True)
    loop, ref, a, b = _both(config, tmp_path)
    _assert_same(loop, ref, a, b, tmp_path)
    assert loop.python_ticks < 0.2 * loop.ticks, (loop.python_ticks, loop.ticks)
    assert sum(a["grip_breaks"].values()) + sum(a["foot_slips"].values()) > 0  # over-loads were judged


@pytest.mark.parametrize(
    ("route", "angle_deg", "strategy"),
    [("random:1000", 25.0, "crosswise"), ("beginner", -15.0, "frog"), ("random-hard:1001", 0.0, "crosswise")],
)
def test_a_route_climbs_in_the_loop_with_python_at_its_events(
    route: str, angle_deg: float, strategy: str, tmp_path: Path
) -> None:
    """A route's per-tick parts run in C (grip strength's judge and clocks, the 20 ms grip-force windows, the
    one-sided feet, a tilted wall's support target, the reaching law, the capture radius): Python runs the
    events, the aims and re-plans on their timers, and the ticks a held-back swing may start."""
    config = SimulationConfig(
        strategy=load_strategy(strategy), duration_s=16.0, route=load_route(route), wall_angle_deg=angle_deg
    )
    loop, ref, a, b = _both(config, tmp_path)
    _assert_same(loop, ref, a, b, tmp_path)
    assert len(loop.controller.events) > 40
    assert loop.python_ticks < 0.15 * loop.ticks, (loop.python_ticks, loop.ticks)


@pytest.mark.parametrize("stop_on_fall", [True, False])
def test_a_fall_ends_or_continues_the_loop_as_ticks_one_by_one(stop_on_fall: bool, tmp_path: Path) -> None:
    """all-at-once lets go of everything and falls within a second."""
    config = SimulationConfig(strategy=load_strategy("all-at-once"), duration_s=3.0, stop_on_fall=stop_on_fall)
    loop, ref, a, b = _both(config, tmp_path)
    assert a["fell"] is True
    assert (a["duration_s"] < 2.0) is stop_on_fall
    _assert_same(loop, ref, a, b, tmp_path)


def test_a_rule_delay_edited_between_calls_moves_the_loops_wake_as_it_moves_the_rule(tmp_path: Path) -> None:
    """An edit between two calls of ``advance`` (what a program driving the simulation may do): every rule's
    delay set to 0.35 s at 3 s. The loop climbs on exactly as ticks one by one with the same edit."""
    config = SimulationConfig(strategy=load_strategy("crosswise"), duration_s=8.0)
    sims: list[ClimbSimulation] = [Counting(config), OneByOne(config)]
    edit_tick = round(3.0 / config.control_dt_s)
    end_tick = round(8.0 / config.control_dt_s)
    for sim in sims:
        assert sim.advance(None, edit_tick)
        for k in range(len(config.strategy.rules)):
            sim.controller.manager.set_delay(k, 0.35)
        assert sim.advance(None, end_tick - edit_tick)
    loop, ref = sims
    assert loop.controller.events == ref.controller.events
    for name in ("qpos", "qvel", "act", "ctrl"):
        assert np.array_equal(getattr(loop.data, name), getattr(ref.data, name)), name
    fired = [t for t, _ in loop.controller.manager.fired if t > 3.0]
    assert fired  # rules fired after the edit
