"""Divergence (NaN/Inf in the state, a MuJoCo instability warning) stops the run; outputs up to then; exit 3.

A divergence is injected by a test-only subclass that writes NaN into ``data.qvel`` before a chosen
control tick (MuJoCo then warns ``BADQVEL`` and resets its data, which the simulation must notice and
report with the time it had reached). No hook in production code is needed.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import wallclimb.cli.run as cli_run
from wallclimb.cli.main import EXIT_DIVERGED, main
from wallclimb.cli.run import MujocoWarnings
from wallclimb.climbing.loader import load_strategy
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation

BAD_TICK = 150
"""Control tick before which the state is poisoned."""


class PoisonedSimulation(ClimbSimulation):
    """Writes ``poison`` into one velocity before control tick :data:`BAD_TICK`."""

    poison = float("nan")
    field = "qvel"

    def advance(self, recorder: Any = None, max_ticks: int = 1) -> bool:
        start = self.ticks
        if start < BAD_TICK < start + max_ticks:  # climb to the tick, then poison and go on
            if not super().advance(recorder, BAD_TICK - start):
                return False
            max_ticks -= BAD_TICK - start
        if self.ticks == BAD_TICK:
            getattr(self.data, self.field)[3] = self.poison
        return super().advance(recorder, max_ticks)


def _config(duration_s: float = 1.0) -> SimulationConfig:
    return SimulationConfig(strategy=load_strategy("crosswise"), duration_s=duration_s)


@pytest.mark.parametrize(
    ("field", "poison"),
    [("qvel", float("nan")), ("qvel", float("inf")), ("qpos", float("nan")), ("qvel", 1e30), ("ctrl", float("nan"))],
)
def test_divergence_stops_the_run_and_keeps_the_time_reached(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, field: str, poison: float
) -> None:
    monkeypatch.chdir(tmp_path)  # MuJoCo's default warning handler would write MUJOCO_LOG.TXT here
    sim_cls = type("P", (PoisonedSimulation,), {"field": field, "poison": poison})
    sim = sim_cls(_config())
    with MujocoWarnings() as warnings:
        summary = sim.run(out_dir=tmp_path)
    expected_t = BAD_TICK * sim.config.control_dt_s
    assert summary["diverged"] is True
    assert summary["interrupted"] is False
    assert summary["duration_s"] == pytest.approx(expected_t, abs=1e-9)  # not MuJoCo's reset clock
    assert summary["requested_duration_s"] == 1.0
    assert sim.ticks == BAD_TICK
    assert warnings.count >= 1 and "unstable" in warnings.messages[0].lower()
    with np.load(tmp_path / "trajectory.npz") as z:
        t = z["time_s"]
        assert t[-1] <= expected_t + 1e-9
        assert t[-1] >= expected_t - 1.0 / 100 - 1e-9  # up to one 100 Hz sample before the divergence
        assert np.all(np.diff(t) > 0)
        for name in ("qpos", "qvel", "com_m", "effector_pos_m", "joint_torque_nm"):
            assert np.isfinite(z[name]).all(), name  # only the states before the divergence
        meta = json.loads(str(z["metadata"]))
        assert meta["summary"]["diverged"] is True
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()


def test_healthy_run_does_not_report_divergence() -> None:
    summary = ClimbSimulation(_config(0.3)).run()
    assert summary["diverged"] is False
    assert summary["duration_s"] == pytest.approx(0.3)


def test_cli_divergence_exits_3_with_outputs(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(cli_run, "ClimbSimulation", PoisonedSimulation)
    out = tmp_path / "out"
    code = main(["run", "--duration", "2", "--no-video", "--out", str(out)])
    captured = capsys.readouterr()
    assert code == EXIT_DIVERGED
    summary = json.loads((out / "summary.json").read_text())
    assert summary["diverged"] is True
    assert 0 < summary["duration_s"] < 2
    assert "DIVERGED" in captured.out
    errors = [line for line in captured.err.splitlines() if line.startswith("wallclimb: error:")]
    assert errors == [
        f"wallclimb: error: the simulation diverged at t={summary['duration_s']:.3f} s; outputs up to then are in {out}"
    ]
    assert any(
        line.startswith("wallclimb: warning: MuJoCo: Nan, Inf or huge value in QVEL")
        for line in captured.err.splitlines()
    )
    assert "Traceback" not in captured.err
    with np.load(out / "trajectory.npz") as z:
        assert z["time_s"][-1] <= summary["duration_s"] + 1e-9
        assert np.isfinite(z["qpos"]).all()
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()
    assert not list(out.glob(".*.tmp")) and not list(out.glob(".wallclimb-rec-*"))
