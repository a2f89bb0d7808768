"""The same inputs give a bit-identical trajectory, in one process, across processes, and via the CLI."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np

from wallclimb.climbing.loader import load_strategy
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation

WALL_CLOCK_FIELDS = ("wall_time_s", "real_time_factor")
"""The only summary fields allowed to differ between two runs of the same inputs."""
DURATION_S = 1.5


def _run(out: Path, strategy: str = "crosswise", **config: Any) -> dict[str, Any]:
    out.mkdir(parents=True)
    sim = ClimbSimulation(SimulationConfig(strategy=load_strategy(strategy), duration_s=DURATION_S, **config))
    return sim.run(out_dir=out)


def _arrays(path: Path) -> dict[str, np.ndarray]:
    with np.load(path) as z:
        return {name: z[name] for name in z.files if name != "metadata"}


def _same_bits(a: dict[str, np.ndarray], b: dict[str, np.ndarray]) -> None:
    assert a.keys() == b.keys()
    for name in a:
        assert a[name].dtype == b[name].dtype, name
        assert a[name].shape == b[name].shape, name
        assert a[name].tobytes() == b[name].tobytes(), f"{name} differs"  # bit-identical, NaN grips included


def _without_wall_clock(summary: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in summary.items() if k not in WALL_CLOCK_FIELDS}


def test_two_runs_in_one_process_are_bit_identical(tmp_path: Path) -> None:
    s1 = _run(tmp_path / "a")
    s2 = _run(tmp_path / "b")
    assert _without_wall_clock(s1) == _without_wall_clock(s2)
    a, b = _arrays(tmp_path / "a" / "trajectory.npz"), _arrays(tmp_path / "b" / "trajectory.npz")
    _same_bits(a, b)
    assert a["qpos"].shape[0] > 100 and np.ptp(a["qpos"], axis=0).max() > 0.1  # a real, moving trajectory


def test_cli_run_in_a_fresh_process_matches_the_api(tmp_path: Path) -> None:
    """A fresh interpreter (different allocations, signal handlers, progress output) gives the same bits."""
    _run(tmp_path / "api")
    out = tmp_path / "cli"
    args = ["run", "--strategy", "crosswise", "--duration", str(DURATION_S), "--no-video", "--out", str(out)]
    proc = subprocess.run(
        [sys.executable, "-m", "wallclimb.cli.main", *args], capture_output=True, text=True, timeout=120, check=False
    )
    assert proc.returncode == 0, proc.stderr
    _same_bits(_arrays(tmp_path / "api" / "trajectory.npz"), _arrays(out / "trajectory.npz"))
    cli_summary = json.loads((out / "summary.json").read_text())
    api_summary = json.loads(json.dumps(_run(tmp_path / "api2")))  # through JSON like the file
    assert _without_wall_clock(cli_summary) == _without_wall_clock(api_summary)


def test_different_inputs_give_different_trajectories(tmp_path: Path) -> None:
    """Guard: the comparison above can fail (a changed input changes the bits)."""
    _run(tmp_path / "a")
    _run(tmp_path / "b", strategy="three-to-one")
    a, b = _arrays(tmp_path / "a" / "trajectory.npz"), _arrays(tmp_path / "b" / "trajectory.npz")
    assert a["qpos"].shape == b["qpos"].shape
    assert a["qpos"].tobytes() != b["qpos"].tobytes()
