"""The controller's configuration (``control/config.py``): presets, controller files, every surface.

Truths: MuJoCo's own state (the centre of mass ``subtree_com`` for the climb, ``data.ctrl``'s PD
targets against the strategy's desired poses for the paper's step), and the files' round trip.
The paper preset's 60 s acceptance (each of the five paper strategies gains at least 3 m, all-at-once
falls) is ``benchmarks/paper_controller.py``; here a 10 s proxy of it.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from _outputs_helpers import ok, summary
from wallclimb.climbing.loader import load_strategy
from wallclimb.climbing.states import EndEffectorState
from wallclimb.control.config import (
    NUMERIC_FIELDS,
    PRESETS,
    ControllerConfig,
    controller_config,
    dump_controller,
    load_controller,
    parse_controller,
)
from wallclimb.errors import InvalidParameterError
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation

PAPER_STRATEGIES = ("crosswise", "frog", "three-to-one", "async-frog", "leg-waiting-frog")


def _gain(name: str, controller: str | ControllerConfig, seconds: float) -> tuple[float, bool]:
    sim = ClimbSimulation(SimulationConfig(strategy=load_strategy(name), duration_s=seconds, controller=controller))
    z0 = float(sim.data.subtree_com[0][2])
    s = sim.run()
    return float(sim.data.subtree_com[0][2]) - z0, bool(s["fell"])


@pytest.mark.parametrize("name", PAPER_STRATEGIES)
def test_the_paper_controller_climbs_with_the_papers_strategies(name: str) -> None:
    """10 s of ``--controller paper``: the centre of mass rises more than 1 m and the climber holds on
    (60 s: at least 3 m, benchmarks/paper_controller.py)."""
    gain, fell = _gain(name, "paper", 10.0)
    assert not fell
    assert gain > 1.0, gain


def test_all_at_once_still_falls_with_the_paper_controller() -> None:
    gain, fell = _gain("all-at-once", "paper", 3.0)
    assert fell and gain < -0.3, gain


def _moving_entries(controller: str) -> tuple[int, int, bool]:
    """crosswise, 3 s: (limbs entering Moving, of them on a ramp at that tick, whether every PD spring
    stayed unbounded on every tick)."""
    sim = ClimbSimulation(SimulationConfig(strategy=load_strategy("crosswise"), duration_s=3.0, controller=controller))
    c = sim.controller
    entered = ramped = 0
    unbounded = True
    previous = list(c.states)
    while sim.advance():
        unbounded &= bool(np.isinf(c.pd.spring_max).all())
        for i, (before, now) in enumerate(zip(previous, c.states, strict=True)):
            if now == EndEffectorState.MOVING and before != EndEffectorState.MOVING:
                entered += 1
                ramped += i in c._move_ramps
        previous = list(c.states)
    return entered, ramped, unbounded


def test_the_paper_preset_is_the_papers_laws() -> None:
    """Least-norm support, no effort shaping, no spring bound ever (plain PD, Eq. 1), and a step to
    each Moving target; the default ramps its Moving and bounds the hips' springs."""
    paper = PRESETS["paper"]
    assert (paper.grip_distribution, paper.effort_shaping, paper.ramps, paper.hip_spring_bounds) == (
        "least-norm",
        False,
        False,
        False,
    )
    sim = ClimbSimulation(SimulationConfig(strategy=load_strategy("crosswise"), duration_s=1.0, controller="paper"))
    assert not sim.controller.effort_shaping and sim.controller.support.gains.distribution == "least-norm"
    entered, ramped, unbounded = _moving_entries("paper")
    assert entered >= 2 and ramped == 0 and unbounded
    entered, ramped, unbounded = _moving_entries("default")
    assert entered >= 2 and ramped == entered and not unbounded


def test_a_controller_file_round_trips_and_names_its_preset(tmp_path: Path) -> None:
    c = PRESETS["default"].with_values(release_ramp_s=0.12, hang_arm_spring=0.3, ramps=False)
    text = dump_controller(c)
    assert text.startswith('preset = "default"\n')
    assert parse_controller(text) == c
    path = tmp_path / "c.toml"
    path.write_text(text, encoding="utf-8")
    assert load_controller(path) == c == controller_config(str(path))
    assert SimulationConfig(strategy=load_strategy("frog"), controller=str(path)).controller == c
    paper = parse_controller('preset = "paper"\nhip_spring_bounds = true\n')
    assert paper.name == "paper" and paper.hip_spring_bounds and not paper.ramps
    for name in NUMERIC_FIELDS:  # every numeric field is a key of the file, range-checked
        with pytest.raises(InvalidParameterError, match=rf"controller file <string>: {name}=.* must lie in"):
            parse_controller(f"{name} = 1e9\n")


def test_run_takes_a_controller_file_like_the_api(tmp_path: Path) -> None:
    """``wallclimb run --controller FILE``: the same climb as the API with that configuration, bit for
    bit, recorded in summary.json; the default preset's climb differs."""
    c = PRESETS["default"].with_values(hang_trunk_spring=1.0, moving_arm_spring=1.0)
    path = tmp_path / "c.toml"
    path.write_text(dump_controller(c), encoding="utf-8")
    ok("run", "--strategy", "frog", "--controller", path, "--duration", 2, "--out", tmp_path / "r", "--no-video")
    s = summary(tmp_path / "r")
    assert s["controller_config"] == json.loads(json.dumps(c.__dict__))
    assert s["controller"] == "default"  # the preset the file changes
    api = ClimbSimulation(SimulationConfig(strategy=load_strategy("frog"), duration_s=2.0, controller=c)).run()
    assert s["height_gain_m"] == api["height_gain_m"]
    plain = ClimbSimulation(SimulationConfig(strategy=load_strategy("frog"), duration_s=2.0)).run()
    assert plain["height_gain_m"] != api["height_gain_m"]
