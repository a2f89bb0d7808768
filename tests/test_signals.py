"""Ctrl-C / SIGTERM stop a run quickly and leave valid outputs up to that moment (exit 130 / 143)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import wallclimb.cli.run as cli_run
import wallclimb.outputs.report as report
from wallclimb.cli.main import EXIT_SIGINT, EXIT_SIGTERM, main
from wallclimb.cli.run import Interrupted, SignalStop
from wallclimb.climbing.loader import load_strategy
from wallclimb.outputs.run_dir import MARKER
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation

LONG = ["run", "--duration", "600", "--wall-height-m", "100", "--no-video"]
"""A run far longer than any test waits for."""
ROW_FIELDS = (
    "time_s",
    "qpos",
    "qvel",
    "com_m",
    "state",
    "holding",
    "grip_point_m",
    "effector_pos_m",
    "joint_torque_nm",
)


def leftovers(out: Path) -> list[str]:
    """Temporary files of atomic writes and recorder folders (names starting with '.') other than the marker."""
    return sorted(p.name for p in out.iterdir() if p.name.startswith(".") and p.name != MARKER)


def check_outputs(out: Path, requested_s: float) -> dict[str, Any]:
    """summary.json and trajectory.npz exist, are complete, and agree with each other."""
    summary = json.loads((out / "summary.json").read_text())
    assert summary["interrupted"] is True
    assert summary["diverged"] is False
    assert 0 < summary["duration_s"] < requested_s
    with np.load(out / "trajectory.npz") as z:
        rows = {name: z[name].shape[0] for name in ROW_FIELDS}
        assert len(set(rows.values())) == 1, rows
        t = z["time_s"]
        assert t[0] == 0 and np.all(np.diff(t) > 0)
        assert t[-1] == pytest.approx(summary["duration_s"], abs=1e-9)
        assert np.isfinite(z["qpos"]).all()
        meta = json.loads(str(z["metadata"]))
        assert meta["summary"]["interrupted"] is True
        assert meta["summary"]["duration_s"] == summary["duration_s"]
    assert leftovers(out) == []
    return summary


def wait_until_running(proc: subprocess.Popen[str], out: Path, timeout_s: float = 60.0) -> None:
    """Until the simulation loop runs: its recorder folder exists (made when the loop starts), plus 1 s."""
    deadline = time.monotonic() + timeout_s
    while not list(out.glob(".wallclimb-rec-*")):
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, "the run did not start"
        time.sleep(0.05)
    time.sleep(1.0)


@pytest.mark.parametrize(("signum", "code"), [(signal.SIGINT, EXIT_SIGINT), (signal.SIGTERM, EXIT_SIGTERM)])
def test_signal_mid_run_subprocess(tmp_path: Path, signum: int, code: int) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / "mine.txt").write_text("foreign file")  # --force: it must survive
    proc = subprocess.Popen(
        [sys.executable, "-m", "wallclimb.cli.main", *LONG, "--out", str(out), "--force"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        wait_until_running(proc, out)
        sent = time.monotonic()
        proc.send_signal(signum)
        stdout, stderr = proc.communicate(timeout=30)
        took = time.monotonic() - sent
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == code, stderr
    # Typically < 1 s. The rest of the 600 s run would take minutes even on a quiet machine (about 17 s at
    # 35x real time), so 15 s tells "stopped at the signal" from "ran on" on a loaded CI machine too.
    assert took < 15.0, f"took {took:.2f} s to stop"
    assert "Traceback" not in stderr
    name = signal.Signals(signum).name
    assert any(line.startswith(f"wallclimb: interrupted by {name} at t=") for line in stderr.splitlines()), stderr
    assert "interrupted" in stdout
    check_outputs(out, 600)
    assert (out / "mine.txt").read_text() == "foreign file"


class _SelfSignalling(ClimbSimulation):
    """Sends ``signum`` to its own process before control tick ``at_tick``."""

    signum = signal.SIGINT
    at_tick = 200

    def advance(self, recorder: Any = None, max_ticks: int = 1) -> bool:
        start = self.ticks
        if start < self.at_tick < start + max_ticks:  # climb to the tick, then signal and go on
            if not super().advance(recorder, self.at_tick - start):
                return False
            max_ticks -= self.at_tick - start
        if self.ticks == self.at_tick:
            os.kill(os.getpid(), self.signum)
        return super().advance(recorder, max_ticks)


def test_signal_in_process_stops_within_a_tick(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(cli_run, "ClimbSimulation", _SelfSignalling)
    out = tmp_path / "out"
    before = signal.getsignal(signal.SIGINT)  # Python's default, or SIG_IGN under a shell's background job
    assert main(["run", "--duration", "5", "--no-video", "--out", str(out)]) == EXIT_SIGINT
    summary = check_outputs(out, 5)
    dt = SimulationConfig(strategy=load_strategy("crosswise")).control_dt_s
    # The signal came after tick at_tick: the loop stops there, no further tick.
    assert summary["duration_s"] == pytest.approx(_SelfSignalling.at_tick * dt, abs=1e-9)
    assert signal.getsignal(signal.SIGINT) is before  # handlers restored


def test_signal_before_the_loop_gives_an_empty_but_valid_run(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    class SignalDuringBuild(ClimbSimulation):
        def __init__(self, *args: Any, **kwargs: Any) -> None:
            os.kill(os.getpid(), signal.SIGTERM)
            super().__init__(*args, **kwargs)

    monkeypatch.setattr(cli_run, "ClimbSimulation", SignalDuringBuild)
    out = tmp_path / "out"
    assert main(["run", "--duration", "5", "--no-video", "--out", str(out)]) == EXIT_SIGTERM
    summary = json.loads((out / "summary.json").read_text())
    assert summary["interrupted"] is True and summary["duration_s"] == 0.0
    with np.load(out / "trajectory.npz") as z:
        assert z["time_s"].tolist() == [0.0]
    assert leftovers(out) == []


def test_signal_while_writing_derived_files_aborts_them_but_keeps_the_run(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """After the simulation, a writer that ignores the signal is aborted after the grace time (1 s)."""
    started: list[float] = []

    def stubborn_artifacts(*args: Any, **kwargs: Any) -> list[Path]:
        started.append(time.monotonic())
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(30)  # e.g. a long video render that never asks cancel(): must not delay the exit
        raise AssertionError("not interrupted")

    monkeypatch.setattr(report, "write_run_artifacts", stubborn_artifacts)
    out = tmp_path / "out"
    assert main(["run", "--duration", "0.5", "--no-video", "--out", str(out)]) == EXIT_SIGTERM
    assert time.monotonic() - started[0] < 5
    summary = json.loads((out / "summary.json").read_text())
    assert summary["interrupted"] is False and summary["duration_s"] == pytest.approx(0.5)
    with np.load(out / "trajectory.npz") as z:
        assert z["time_s"][-1] == pytest.approx(0.5)
    assert "wallclimb: interrupted by SIGTERM" in capsys.readouterr().err
    assert leftovers(out) == []
    assert signal.getsignal(signal.SIGALRM) is signal.SIG_DFL and signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)


def test_signal_stop_after_detach_gives_a_grace_time() -> None:
    """After the simulation, the first signal is only remembered (a writer polling ``stop.signum`` can stop
    by itself); :class:`Interrupted` comes ``grace_s`` later if the command has not ended by then."""
    before = signal.getsignal(signal.SIGINT)  # Python's default, or SIG_IGN under a shell's background job
    with SignalStop(grace_s=0.3) as stop:
        stop.detach()
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.05)
        assert stop.signum == signal.SIGINT and stop.exit_code == EXIT_SIGINT  # remembered, no exception yet
    assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)  # leaving in time disarms the deadline
    start = time.monotonic()
    with pytest.raises(Interrupted) as info, SignalStop(grace_s=0.3) as stop:
        stop.detach()
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(10)
    assert info.value.signum == signal.SIGTERM
    assert 0.2 < time.monotonic() - start < 3
    with pytest.raises(Interrupted), SignalStop() as stop:  # a second signal never waits
        os.kill(os.getpid(), signal.SIGTERM)
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(10)
    assert signal.getsignal(signal.SIGINT) is before


@pytest.mark.parametrize("rate_hz", ["0.001", "0.002"])
def test_signal_stops_inside_a_control_period_of_a_billion_steps(tmp_path: Path, rate_hz: str) -> None:
    """A 1e-6 s step at a control rate of 0.001 Hz (one tick, from Python) or 0.002 Hz (two ticks, in the stepping
    loop) puts 1e9 or 5e8 physics steps into one control period, hours of physics: SIGINT still ends the run at
    once, part-way through the period, with valid outputs."""
    out = tmp_path / "out"
    args = ["run", "--duration", "1000", "--timestep", "1e-6", "--control-rate-hz", rate_hz, "--no-video"]
    proc = subprocess.Popen(
        [sys.executable, "-m", "wallclimb.cli.main", *args, "--out", str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        wait_until_running(proc, out)
        sent = time.monotonic()
        proc.send_signal(signal.SIGINT)
        _, stderr = proc.communicate(timeout=60)
        took = time.monotonic() - sent
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == EXIT_SIGINT, stderr
    assert took < 15.0, f"took {took:.2f} s to stop"  # the period itself would take hours
    summary = json.loads((out / "summary.json").read_text())
    assert summary["interrupted"] is True and 0 < summary["duration_s"] < 1.0
