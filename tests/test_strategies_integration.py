"""Integration: every built-in strategy (and one the paper does not show) climbs, or falls, as it should.

Short runs keep ``make test`` fast; docs/results.md has the 60 s runs of issue 3 for three body sizes.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from wallclimb.climbing.loader import builtin_names, load_strategy, read_strategy_file
from wallclimb.climbing.strategy import LimbTiming, Rule, Strategy
from wallclimb.model.anthropometry import BodyDimensions
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation

PAPER_STRATEGIES = ("crosswise", "frog", "three-to-one", "async-frog", "leg-waiting-frog")
EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "strategies" / "one-limb-at-a-time.toml"
DURATION_S = 8.0


def _run(strategy: Strategy, duration_s: float = DURATION_S) -> dict:
    return ClimbSimulation(SimulationConfig(strategy=strategy, duration_s=duration_s)).run()


def _assert_good_climb(s: dict, min_gain_m: float) -> None:
    assert not s["fell"], s
    assert not s["diverged"]
    assert s["height_gain_m"] > min_gain_m, s["height_gain_m"]
    assert s["max_reach_time_s"] <= 2.0
    assert s["max_wall_penetration_m"] <= 0.02
    assert s["max_torso_yaw_deg"] < 45.0
    assert s["max_torso_roll_deg"] < 45.0
    for joint, peak in s["peak_torque_nm"].items():
        assert peak <= s["torque_limit_nm"][joint] + 1e-9
    assert sum(s["swings"].values()) >= 4


def test_builtins_are_the_documented_six() -> None:
    assert set(builtin_names()) == {*PAPER_STRATEGIES, "all-at-once"}


@pytest.mark.parametrize("name", PAPER_STRATEGIES)
def test_paper_strategy_climbs(name: str) -> None:
    # 8 s is a few cycles of every strategy; the 60 s runs gain 5-8 m (docs/results.md).
    _assert_good_climb(_run(load_strategy(name)), min_gain_m=0.4)


def test_all_at_once_falls() -> None:
    s = _run(load_strategy("all-at-once"), duration_s=5.0)
    assert s["fell"]
    assert s["fall_time_s"] is not None and s["fall_time_s"] < 3.0
    assert s["duration_s"] < 5.0  # stopped early


def test_strategy_the_paper_does_not_show_climbs() -> None:
    strategy = read_strategy_file(EXAMPLE)
    _assert_good_climb(_run(strategy), min_gain_m=0.4)


@pytest.mark.parametrize(("height_m", "mass_kg"), [(1.55, 50.0), (1.95, 100.0)])
def test_other_body_sizes_climb(height_m: float, mass_kg: float) -> None:
    s = ClimbSimulation(
        SimulationConfig(
            strategy=load_strategy("crosswise"), duration_s=DURATION_S, body=BodyDimensions(height_m, mass_kg)
        )
    ).run()
    assert s["height_m"] == height_m and s["mass_kg"] == mass_kg
    _assert_good_climb(s, min_gain_m=0.4)


def test_python_api_strategy_equals_its_toml_file() -> None:
    """The same strategy built in code and loaded from TOML gives the same motion."""
    in_code = Strategy(
        name="crosswise",
        description=(
            "Diagonal pairs swing together: left hand + right foot, then right hand + left foot (Fig. 7, Fig. 10)."
        ),
        defaults=LimbTiming(
            give_up=1.5,
            move_after=0.2,
            move_limit=1.5,
            reach_tolerance=0.2,
            move_ramp=0.8,
            swing_ramp=0.4,
        ),
        rules=(
            Rule(when=("start",), delay=0.5, then=("left_hand:swing", "right_foot:swing")),
            Rule(
                when=("left_hand:holding", "right_foot:holding"),
                delay=0.5,
                then=("right_hand:swing", "left_foot:swing"),
            ),
            Rule(
                when=("right_hand:holding", "left_foot:holding"),
                delay=0.5,
                then=("left_hand:swing", "right_foot:swing"),
            ),
        ),
    )
    a = ClimbSimulation(SimulationConfig(strategy=in_code, duration_s=3.0))
    b = ClimbSimulation(SimulationConfig(strategy=load_strategy("crosswise"), duration_s=3.0))
    a.run()
    b.run()
    np.testing.assert_array_equal(a.data.qpos, b.data.qpos)
    assert a.controller.events == b.controller.events


def test_swing_and_hold_poses_move_the_body_up() -> None:
    """Holding/Moving pulls (hands) and pushes (feet): the COM rises while all four hold and move."""
    moves = ("right_hand:move", "left_hand:move", "right_foot:move", "left_foot:move")
    pull = _run(Strategy(name="pull-only", rules=(Rule(when=("start",), then=moves),)), duration_s=1.5)
    hang = _run(Strategy(name="hang", rules=(Rule(when=("start",), delay=100.0, then=moves),)), duration_s=1.5)
    assert sum(pull["swings"].values()) == 0
    assert abs(hang["height_gain_m"]) < 0.02  # holding still keeps the body where it is
    assert pull["height_gain_m"] > hang["height_gain_m"] + 0.03
