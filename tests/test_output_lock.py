"""One writer per output directory: a second process that targets a directory being written is refused.

The holder is a real second process that takes the directory's ``flock`` (as every wallclimb writer
does), or a real ``wallclimb run``; the refused command exits 2 with one line and writes nothing.
"""

from __future__ import annotations

import fcntl
import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from test_cli_errors import assert_one_error_line, run_cli
from wallclimb.cli.main import EXIT_USAGE
from wallclimb.errors import OutputDirectoryError
from wallclimb.outputs.run_dir import MARKER

HOLDER = """
import fcntl, os, sys, time
fd = os.open(sys.argv[1], os.O_RDONLY | os.O_DIRECTORY)
fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
print("locked", flush=True)
time.sleep(60)
"""


@pytest.fixture
def held(tmp_path: Path) -> Iterator[Path]:
    """An output directory (marked as wallclimb's) whose lock another process holds."""
    out = tmp_path / "out"
    out.mkdir()
    (out / MARKER).write_text('{"written_by": "wallclimb"}\n')
    proc = subprocess.Popen([sys.executable, "-c", HOLDER, str(out)], stdout=subprocess.PIPE, text=True)
    assert proc.stdout is not None and proc.stdout.readline().strip() == "locked"
    try:
        yield out
    finally:
        proc.kill()
        proc.wait()


COMMANDS = {
    "run": ["run", "--duration", "0.05", "--no-video"],
    "compare": ["compare", "--strategies", "crosswise,frog", "--duration", "0.05", "--workers", "1"],
    "sweep": ["sweep", "--strategies", "crosswise", "--duration", "0.05", "--workers", "1"],
    "optimize": ["optimize", "--budget", "2", "--duration", "0.05", "--workers", "1"],
    "model": ["model"],
}


@pytest.mark.parametrize("command", list(COMMANDS))
def test_a_second_writer_is_refused(held: Path, capsys: pytest.CaptureFixture[str], command: str) -> None:
    before = sorted(p.name for p in held.iterdir())
    code, _, err = run_cli([*COMMANDS[command], "--out", str(held)], capsys)
    assert code == EXIT_USAGE, err
    assert_one_error_line(err, f"--out {held}: another wallclimb process is writing into it")
    assert sorted(p.name for p in held.iterdir()) == before, "nothing written"


def test_the_lock_goes_with_the_holder(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """After the holder is killed (SIGKILL), the directory is free again: the lock is never stale."""
    out = tmp_path / "out"
    out.mkdir()
    proc = subprocess.Popen([sys.executable, "-c", HOLDER, str(out)], stdout=subprocess.PIPE, text=True)
    assert proc.stdout is not None and proc.stdout.readline().strip() == "locked"
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    code, _, err = run_cli(["run", "--duration", "0.05", "--no-video", "--out", str(out)], capsys)
    assert code == 0, err
    fd = os.open(out, os.O_RDONLY | os.O_DIRECTORY)  # and this process released it at the end
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    finally:
        os.close(fd)


def test_two_real_runs_into_one_directory(tmp_path: Path) -> None:
    """The second ``wallclimb run`` is refused while the first runs; the directory holds the first's files."""
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "wallclimb.cli.main", "run", "--no-video", "--out", str(out)]
    # a tall wall and a long run, stopped by SIGINT below: still running when the second run starts
    long_run = ["--duration", "600", "--wall-height-m", "100", "--strategy", "crosswise"]
    first = subprocess.Popen([*cmd, *long_run], stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while not any(out.glob(".wallclimb-rec-*")) and time.monotonic() < deadline:
        time.sleep(0.05)
    second = subprocess.run([*cmd, "--duration", "0.1", "--strategy", "frog"], capture_output=True, text=True)
    first.send_signal(signal.SIGINT)
    first.communicate(timeout=60)
    assert second.returncode == 2
    assert "another wallclimb process is writing into it" in second.stderr
    assert json.loads((out / "summary.json").read_text())["strategy"] == "crosswise"


def test_the_studio_recorder_takes_the_lock(tmp_path: Path) -> None:
    from wallclimb.climbing.loader import load_strategy
    from wallclimb.simulation.config import SimulationConfig
    from wallclimb.simulation.live_record import new_record_folder, write_record
    from wallclimb.simulation.recorder import TrajectoryRecorder
    from wallclimb.simulation.simulator import ClimbSimulation

    sim = ClimbSimulation(SimulationConfig(strategy=load_strategy("crosswise"), duration_s=0.1))
    folder = new_record_folder(tmp_path / "records", "crosswise")
    recorder = TrajectoryRecorder(sim._record_fields(), 4, workdir=folder)
    try:
        sim._record(recorder)
        proc = subprocess.Popen([sys.executable, "-c", HOLDER, str(folder)], stdout=subprocess.PIPE, text=True)
        assert proc.stdout is not None and proc.stdout.readline().strip() == "locked"
        try:
            with pytest.raises(OutputDirectoryError, match="another wallclimb process is writing into it"):
                write_record(folder, sim, recorder, {})
        finally:
            proc.kill()
            proc.wait()
        assert not (folder / "trajectory.npz").exists()
        write_record(folder, sim, recorder, {})  # free again
        assert (folder / "trajectory.npz").is_file() and (folder / "summary.json").is_file()
    finally:
        recorder.close()
