"""``wallclimb optimize``: CMA-ES writes a best.toml that ``wallclimb run`` reproduces exactly.

Truths: an independent ``wallclimb run`` of the written strategy (its summary must equal
``best_summary``), of the built-in start strategy (its objective must equal ``start_objective``),
Python's TOML and CSV readers, PIL for the plot, and a real SIGINT.
"""

from __future__ import annotations

import csv
import io
import json
import math
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image

from _outputs_helpers import ok, summary, wallclimb
from wallclimb.climbing.loader import load_strategy, read_strategy_file
from wallclimb.climbing.poses import resolve_poses
from wallclimb.climbing.strategy import MOVED_TO_CONTROLLER
from wallclimb.control.config import PRESETS, dump_controller, load_controller, parse_controller
from wallclimb.model.skeleton import EFFECTORS
from wallclimb.optimize.params import CONTROLLER_RANGES, ParameterSpace
from wallclimb.outputs.objective import ObjectiveWeights, mean_saturation, objective

WALL_CLOCK = ("wall_time_s", "real_time_factor")
DURATION = "1.0"


def _physics(s: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in s.items() if k not in WALL_CLOCK}


@pytest.fixture(scope="module")
def search(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("opt") / "o"
    ok("optimize", "--strategy", "crosswise", "--budget", 7, "--popsize", 3, "--duration", DURATION,
       "--seed", 3, "--params", "delays,timings,poses,controller", "--out", out, "--workers", 2)  # fmt: skip
    return out


def _history(out: Path) -> list[dict[str, str]]:
    return list(csv.DictReader(io.StringIO((out / "history.csv").read_text(encoding="utf-8"))))


def test_the_start_vector_is_the_start_strategy() -> None:
    base = load_strategy("crosswise")
    space = ParameterSpace(base)
    x0 = space.start_vector()
    assert np.all((x0 >= 0) & (x0 <= 1))
    start = space.strategy(x0)
    assert [r.delay for r in start.rules] == [r.delay for r in base.rules]
    assert all(start.timing(e) == base.timing(e) for e in EFFECTORS)
    a, b = resolve_poses(start.poses), resolve_poses(base.poses)
    for e in EFFECTORS:
        for kind in ("swing", "hold"):
            for dof, v in a[e].pose(kind).items():
                assert math.isclose(v, b[e].pose(kind)[dof], abs_tol=1e-12)


def test_every_vector_maps_into_the_valid_ranges() -> None:
    space = ParameterSpace(load_strategy("frog"))
    rng = np.random.default_rng(0)
    for x in (np.zeros(len(space)), np.ones(len(space)), rng.normal(0.5, 2.0, len(space))):
        space.strategy(x)  # validated by Strategy itself
        for p, v in zip(space.parameters, space.values(x), strict=True):
            assert p.low <= v <= p.high
            assert abs(v / p.quantum - round(v / p.quantum)) < 1e-6
        space.controller(x)  # validated by ControllerConfig itself


def test_outputs_and_history(search: Path) -> None:
    rows = _history(search)
    s = json.loads((search / "summary.json").read_text(encoding="utf-8"))
    assert len(rows) == s["evaluations"] == 7
    assert [int(r["evaluation"]) for r in rows] == list(range(7))
    objectives = [float(r["objective"]) for r in rows]
    assert s["best_objective"] == max(objectives) and s["start_objective"] == objectives[0]
    assert objective(s["best_summary"], reference_saturation=s["reference_saturation"]) == s["best_objective"]
    assert float(rows[s["best_evaluation"]]["climb_rate_mps"]) == s["best_summary"]["climb_rate_mps"]
    with Image.open(search / "convergence.png") as im:
        assert im.format == "PNG"


def test_best_toml_reproduces_best_summary_exactly(search: Path, tmp_path: Path) -> None:
    read_strategy_file(search / "best.toml")  # a valid strategy file
    controller = load_controller(search / "controller.toml")  # a valid controller file
    ok("run", "--strategy", search / "best.toml", "--controller", search / "controller.toml",
       "--duration", DURATION, "--out", tmp_path / "r", "--no-video")  # fmt: skip
    best = json.loads((search / "summary.json").read_text(encoding="utf-8"))["best_summary"]
    assert _physics(summary(tmp_path / "r")) == _physics(best)
    rows = _history(search)
    searched = {k.removeprefix("controller."): float(v) for k, v in rows[best_index(search)].items()
                if k.startswith("controller.")}  # fmt: skip
    assert searched and all(getattr(controller, k) == v for k, v in searched.items())
    assert best["controller_config"] == {**best["controller_config"], **searched}


def best_index(search: Path) -> int:
    return int(json.loads((search / "summary.json").read_text(encoding="utf-8"))["best_evaluation"])


def test_start_objective_is_the_builtin_strategys(search: Path, tmp_path: Path) -> None:
    ok("run", "--strategy", "crosswise", "--duration", DURATION, "--out", tmp_path / "r", "--no-video")
    s = json.loads((search / "summary.json").read_text(encoding="utf-8"))
    start = summary(tmp_path / "r")
    assert objective(start) == s["start_objective"]  # no excess over itself
    assert s["reference_saturation"] == mean_saturation(start)


def test_ctrl_c_keeps_everything_evaluated(tmp_path: Path) -> None:
    out = tmp_path / "o"
    cmd = [sys.executable, "-m", "wallclimb.cli.main", "optimize", "--budget", "1000", "--popsize", "2",
           "--duration", "0.5", "--params", "delays", "--workers", "1", "--out", str(out)]  # fmt: skip
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60
        while not (out / "history.csv").exists() or len(_history(out)) < 3:
            assert time.monotonic() < deadline and proc.poll() is None
            time.sleep(0.1)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=30)
    finally:
        proc.kill()
    assert proc.returncode == 130, err
    s = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    rows = _history(out)
    assert s["interrupted"] is True and s["evaluations"] == len(rows) >= 3
    assert read_strategy_file(out / "best.toml").name == "crosswise-optimized"
    assert (out / "convergence.png").is_file()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--params", "speed"], "unknown group 'speed'"),
        (["--budget", "1"], "--budget"),
        (["--strategy", "nope"], "unknown strategy"),
        (["--wall-angle-deg", "10"], "a tilted wall needs --route"),
        (["--route", "nowhere"], "unknown route 'nowhere'"),
        (["--route", "ladder", "--wall-angle-deg", "45"], "--wall-angle-deg: 45 is out of range"),
        (["--sigma0", "1.5"], "--sigma0: 1.5 is out of range; allowed: > 0 and <= 1"),
    ],
)
def test_bad_input_is_one_line(tmp_path: Path, args: list[str], message: str) -> None:
    done = wallclimb("optimize", "--duration", "0.1", "--out", tmp_path / "o", *args)
    assert done.returncode == 2 and message in done.stderr and done.stderr.count("\n") == 1


def test_on_a_route_best_toml_reproduces_with_run_route(tmp_path: Path) -> None:
    out = tmp_path / "o"
    done = ok("optimize", "--strategy", "crosswise", "--route", "ladder", "--wall-angle-deg", "10", "--budget", 4,
              "--popsize", 2, "--duration", "0.6", "--params", "delays", "--out", out, "--workers", 2)  # fmt: skip
    s = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert s["settings"]["route"] == "ladder" and s["settings"]["wall_angle_deg"] == 10.0
    best = s["best_summary"]
    assert best["route"] == "ladder" and best["wall_angle_deg"] == 10.0 and best["grip_limits"] is True
    row = _history(out)[s["best_evaluation"]]
    assert row["grip_breaks"] == str(sum(best["grip_breaks"].values()))
    assert row["topped_out"] == str(best["topped_out"]).lower()
    assert objective(best, reference_saturation=s["reference_saturation"]) == s["best_objective"]
    assert "--route ladder --wall-angle-deg 10" in done.stdout
    ok("run", "--strategy", out / "best.toml", "--route", "ladder", "--wall-angle-deg", "10", "--duration", "0.6",
       "--out", tmp_path / "r", "--no-video")  # fmt: skip
    assert _physics(summary(tmp_path / "r")) == _physics(best)


def test_route_terms_of_the_objective() -> None:
    """A grip break costs ``grip_break_mps``, topping out without a fall earns ``topped_out_mps``."""
    from wallclimb.outputs.objective import ObjectiveWeights

    w = ObjectiveWeights()
    base = {"climb_rate_mps": 0.1, "fell": False, "diverged": False, "topped_out": False,
            "torque_saturated_fraction": {"a": 0.0}, "peak_grip_force_bw": {"right_hand": 0.5}}  # fmt: skip
    assert objective(base) == 0.1
    assert math.isclose(
        objective(base | {"grip_breaks": {"right_hand": 2, "left_foot": 1}}), 0.1 - 3 * w.grip_break_mps
    )
    assert math.isclose(objective(base | {"topped_out": True}), 0.1 + w.topped_out_mps)
    assert math.isclose(objective(base | {"topped_out": True, "fell": True}), 0.1 - w.fall_mps)


def test_a_route_the_start_cannot_reach_stops_at_once(tmp_path: Path) -> None:
    far = tmp_path / "far.toml"
    holds = [("a", -2.5, 6.0), ("b", 2.5, 6.0), ("c", -2.5, 0.2), ("d", 2.5, 0.2)]  # 5 m apart: out of reach
    far.write_text('name = "far"\n' + "".join(f'[[hold]]\nid = "{i}"\ny = {y}\nz = {z}\n' for i, y, z in holds))
    done = wallclimb("optimize", "--route", far, "--budget", 50, "--duration", "0.1", "--out", tmp_path / "o")
    assert done.returncode == 2, done.stderr
    assert "start holds are out of reach" in done.stderr.splitlines()[-1]


def test_saturation_above_the_start_strategys_costs_the_excess_weight() -> None:
    """Issue 12's "no more joint saturation than the built-in": each unit above the start costs ``w_x``."""
    w = ObjectiveWeights()
    joints = {f"j{k}": 0.0 for k in range(4)}
    base = {"climb_rate_mps": 0.2, "fell": False, "diverged": False, "topped_out": False}
    low = base | {"torque_saturated_fraction": joints | {"j0": 0.004}}  # mean 0.001
    high = base | {"torque_saturated_fraction": joints | {"j0": 0.012}}  # mean 0.003
    assert math.isclose(objective(low, reference_saturation=0.001), 0.2 - w.saturation_mps * 0.001)
    assert math.isclose(objective(low, reference_saturation=0.002), objective(low))  # below the start: no excess
    assert math.isclose(
        objective(high, reference_saturation=0.001),
        0.2 - w.saturation_mps * 0.003 - w.saturation_excess_mps * 0.002,
    )


def test_the_parsers_defaults_are_the_optimisers() -> None:
    from wallclimb.cli import optimize as cli
    from wallclimb.optimize import cmaes

    assert cli.DEFAULT_SIGMA0 == cmaes.DEFAULT_SIGMA0 == cmaes.OptimizeSettings(source="x").sigma0
    assert cli.DEFAULT_POPSIZE == cmaes.DEFAULT_POPSIZE == cmaes.OptimizeSettings(source="x").popsize


def test_the_controller_group_searches_the_controllers_effort_fields() -> None:
    """The controller's effort-shaping fields are parameters (``controller.<field>``), the strategy keeps
    none of them; a candidate's controller is the start controller with those fields set, validated."""
    space = ParameterSpace(load_strategy("crosswise"))
    searched = [n.removeprefix("controller.") for n in space.names if n.startswith("controller.")]
    assert sorted(searched) == sorted(CONTROLLER_RANGES)
    assert not any(n.startswith("limb.") and n.rsplit(".", 1)[1] in MOVED_TO_CONTROLLER for n in space.names)
    x = space.start_vector()
    assert space.controller(x) == PRESETS["default"]  # the start vector is the start controller
    x[space.names.index("controller.moving_arm_spring")] = 0.0
    x[space.names.index("controller.release_ramp_s")] = 1.0
    c = space.controller(x)
    assert c.moving_arm_spring == 0.05 and c.release_ramp_s == 0.5  # the ranges' ends
    assert c.hang_arm_spring == PRESETS["default"].hang_arm_spring
    assert parse_controller(dump_controller(c)) == c  # what controller.toml holds
    # With the paper's laws the fields act on nothing: not searched.
    paper = ParameterSpace(load_strategy("crosswise"), controller=PRESETS["paper"])
    assert not [n for n in paper.names if n.startswith("controller.")]
    assert paper.controller(paper.start_vector()) == PRESETS["paper"]
    # A route's least-norm split turns effort shaping off with the default preset, too.
    route = ParameterSpace(load_strategy("crosswise"), distribution="least-norm")
    assert not [n for n in route.names if n.startswith("controller.")]
