"""``wallclimb recover DIR`` after a real ``kill -9`` at a random moment of a real run.

The recovered ``trajectory.npz`` is checked by wallclimb's own reader, by ``numpy.load`` (every
member's CRC-32 is verified by ``zipfile``), by ``replay`` (frames decoded by ffmpeg) and by
``export`` (BVH). Its rows are whole recorder blocks at the recording rate.
"""

from __future__ import annotations

import json
import random
import signal
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import numpy as np
import pytest

from _outputs_helpers import frames, ok, wallclimb
from wallclimb.outputs.run_dir import MARKER
from wallclimb.simulation.recorder import REC_PREFIX

BLOCK_ROWS = 1024


def _killed_run(out: Path, rng: random.Random, min_blocks: int = 1) -> None:
    """Start ``wallclimb run``, SIGKILL it at a random moment after its ``min_blocks``-th block is on disk."""
    # A tall wall and a long run: neither a top-out nor the end comes before the kill, however fast the machine.
    run = ["run", "--duration", "600", "--wall-height-m", "100", "--no-video", "--out", str(out)]
    proc = subprocess.Popen(
        [sys.executable, "-m", "wallclimb.cli.main", *run],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    deadline = time.monotonic() + 120
    try:
        while time.monotonic() < deadline:
            raw = list(out.glob(f"{REC_PREFIX}*/time_s.raw"))
            if raw and raw[0].stat().st_size >= 8 * BLOCK_ROWS * min_blocks:
                break
            assert proc.poll() is None, "the run ended before it was killed"
            time.sleep(0.02)
        time.sleep(rng.uniform(0.0, 1.5))
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    assert not (out / "trajectory.npz").exists() and not (out / "summary.json").exists()


@pytest.fixture(scope="module")
def recovered(tmp_path_factory: pytest.TempPathFactory) -> Path:
    seed = random.SystemRandom().randrange(2**32)
    print(f"kill moment seed {seed}")
    out = tmp_path_factory.mktemp("killed") / "out"
    _killed_run(out, random.Random(seed))
    done = ok("recover", out)
    assert "recovered" in done.stdout
    return out


def test_recovered_files_are_a_valid_run(recovered: Path) -> None:
    from wallclimb.outputs.trajectory import load_trajectory

    assert not list(recovered.glob(f"{REC_PREFIX}*")), "the recording is removed"
    summary = json.loads((recovered / "summary.json").read_text())
    assert summary["recovered"] is True and summary["interrupted"] is True
    traj = load_trajectory(recovered / "trajectory.npz")
    assert traj.rows % BLOCK_ROWS == 0 and traj.rows >= BLOCK_ROWS, "whole blocks"
    assert traj.metadata["summary"]["recovered"] is True
    np.testing.assert_allclose(np.asarray(traj.time_s), np.arange(traj.rows) * 0.01, atol=1e-9)  # 100 Hz
    assert summary["duration_s"] == float(traj.time_s[-1])
    assert summary["height_gain_m"] == pytest.approx(float(traj.com_m[-1, 2] - traj.com_m[0, 2]))
    with zipfile.ZipFile(recovered / "trajectory.npz") as zf:
        assert zf.testzip() is None  # zipfile's own CRC check of every member


def test_replay_and_export_read_the_recovered_file(recovered: Path, tmp_path: Path) -> None:
    video = tmp_path / "r.mp4"
    ok("replay", recovered / "trajectory.npz", "--out", video, "--speed", "20", "--width", "160", "--height", "120")
    assert frames(video).shape[0] >= 10
    bvh = tmp_path / "r.bvh"
    ok("export", recovered / "trajectory.npz", "--out", bvh)
    assert bvh.read_text().startswith("HIERARCHY")


def test_a_new_run_into_a_killed_runs_directory(tmp_path: Path) -> None:
    """Refused while the recording is there (one line, nothing changed); ``--force`` discards it."""
    out = tmp_path / "out"
    ok("run", "--duration", "0.05", "--no-video", "--out", out)
    (out / f"{REC_PREFIX}killed").mkdir()  # what a kill leaves (the directory's lock went with the process)
    done = wallclimb("run", "--duration", "0.05", "--no-video", "--out", out)
    assert done.returncode == 2
    assert "holds the recording of a run that was killed" in done.stderr and "wallclimb recover" in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1
    assert list(out.glob(f"{REC_PREFIX}*"))
    ok("run", "--duration", "0.05", "--no-video", "--out", out, "--force")
    assert not list(out.glob(f"{REC_PREFIX}*"))
    assert json.loads((out / "summary.json").read_text()).get("recovered") is None
    assert sorted(p.name for p in out.iterdir()) == sorted([MARKER, "summary.json", "trajectory.npz", "climb.png"])


def test_nothing_to_recover(tmp_path: Path) -> None:
    out = tmp_path / "out"
    ok("run", "--duration", "0.05", "--no-video", "--out", out)
    done = wallclimb("recover", out)
    assert done.returncode == 2 and "nothing to recover" in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1
    empty = tmp_path / "empty"
    empty.mkdir()
    done = wallclimb("recover", empty)
    assert done.returncode == 2 and "not a wallclimb output directory" in done.stderr


def test_killed_before_its_first_block(tmp_path: Path) -> None:
    """A recording with its header but no complete block: nothing to recover, said in one line."""
    from wallclimb.climbing.loader import load_strategy
    from wallclimb.simulation.config import SimulationConfig
    from wallclimb.simulation.recorder import TrajectoryRecorder
    from wallclimb.simulation.simulator import ClimbSimulation

    out = tmp_path / "out"
    out.mkdir()
    (out / MARKER).write_text('{"written_by": "wallclimb"}\n')
    sim = ClimbSimulation(SimulationConfig(strategy=load_strategy("crosswise"), duration_s=1.0))
    rec = TrajectoryRecorder(sim._record_fields(), 5000, workdir=out)
    rec.write_header(sim.metadata(sim.summary()), sim._constants())
    sim._record(rec)  # one row, still in memory: what a kill loses
    done = wallclimb("recover", out)
    assert done.returncode == 2 and "no complete block" in done.stderr, done.stderr
    rec.close()
