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
from wallclimb.model.skeleton import EFFECTORS
from wallclimb.optimize.objective import objective
from wallclimb.optimize.params import ParameterSpace

WALL_CLOCK = ("wall_time_s", "real_time_factor")
DURATION = "1.0"


def _physics(s: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in s.items() if k not in WALL_CLOCK}


@pytest.fixture(scope="module")
def search(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("opt") / "o"
    ok("optimize", "--strategy", "crosswise", "--budget", 7, "--popsize", 3, "--duration", DURATION,
       "--seed", 3, "--params", "delays,timings,poses", "--out", out, "--workers", 2)  # fmt: skip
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


def test_outputs_and_history(search: Path) -> None:
    rows = _history(search)
    s = json.loads((search / "summary.json").read_text(encoding="utf-8"))
    assert len(rows) == s["evaluations"] == 7
    assert [int(r["evaluation"]) for r in rows] == list(range(7))
    objectives = [float(r["objective"]) for r in rows]
    assert s["best_objective"] == max(objectives) and s["start_objective"] == objectives[0]
    assert objective(s["best_summary"]) == s["best_objective"]
    assert float(rows[s["best_evaluation"]]["climb_rate_mps"]) == s["best_summary"]["climb_rate_mps"]
    with Image.open(search / "convergence.png") as im:
        assert im.format == "PNG"


def test_best_toml_reproduces_best_summary_exactly(search: Path, tmp_path: Path) -> None:
    read_strategy_file(search / "best.toml")  # a valid strategy file
    ok("run", "--strategy", search / "best.toml", "--duration", DURATION, "--out", tmp_path / "r", "--no-video")
    best = json.loads((search / "summary.json").read_text(encoding="utf-8"))["best_summary"]
    assert _physics(summary(tmp_path / "r")) == _physics(best)


def test_start_objective_is_the_builtin_strategys(search: Path, tmp_path: Path) -> None:
    ok("run", "--strategy", "crosswise", "--duration", DURATION, "--out", tmp_path / "r", "--no-video")
    s = json.loads((search / "summary.json").read_text(encoding="utf-8"))
    assert objective(summary(tmp_path / "r")) == s["start_objective"]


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
    ],
)
def test_bad_input_is_one_line(tmp_path: Path, args: list[str], message: str) -> None:
    done = wallclimb("optimize", "--duration", "0.1", "--out", tmp_path / "o", *args)
    assert done.returncode == 2 and message in done.stderr and done.stderr.count("\n") == 1
