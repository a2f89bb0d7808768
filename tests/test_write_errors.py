"""A full disk: one line, exit status 2, ``summary.json`` first, every file complete or absent.

The disk is a real one: a small tmpfs mounted for the test (``mount -t tmpfs -o size=...``), so
the kernel itself answers ``ENOSPC``. Where mounting is not allowed (not root), the tests skip.
"""

from __future__ import annotations

import json
import subprocess
import sys
import uuid
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np
import pytest

from wallclimb.outputs.run_dir import MARKER


@pytest.fixture
def small_disk(tmp_path: Path) -> Iterator[Callable[[str], Path]]:
    """``small_disk("300k")``: a fresh tmpfs of that size; unmounted at the end."""
    mounted: list[Path] = []

    def mount(size: str) -> Path:
        point = tmp_path / f"disk-{uuid.uuid4().hex[:6]}"
        point.mkdir()
        proc = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(point)], capture_output=True)
        if proc.returncode != 0:
            pytest.skip(f"cannot mount a tmpfs here ({proc.stderr.decode().strip() or proc.returncode})")
        mounted.append(point)
        return point

    yield mount
    for point in mounted:
        subprocess.run(["umount", str(point)], check=False)


def _run(out: Path, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "wallclimb.cli.main", "run", "--no-video", "--out", str(out), *args],
        capture_output=True,
        text=True,
        timeout=120,
    )


def _one_error_line(err: str) -> str:
    lines = [line for line in err.splitlines() if line.startswith("wallclimb: error: ")]
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


def test_trajectory_that_does_not_fit_leaves_a_complete_summary(small_disk: Callable[[str], Path]) -> None:
    out = small_disk("300k") / "o"
    proc = _run(out, "--duration", "1")
    assert proc.returncode == 2, proc.stderr
    line = _one_error_line(proc.stderr)
    assert "trajectory.npz: cannot write (No space left on device)" in line
    assert sorted(p.name for p in out.iterdir()) == [MARKER, "summary.json"], "no partial file, no recording left"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["duration_s"] == pytest.approx(1.0)


def test_disk_full_during_the_run_ends_it_with_its_summary(small_disk: Callable[[str], Path]) -> None:
    """The recorder's first block (1024 rows, about 1 MB) does not fit: the run ends there, reported."""
    out = small_disk("700k") / "o"
    proc = _run(out, "--duration", "15")
    assert proc.returncode == 2, proc.stderr
    assert "cannot write (No space left on device)" in _one_error_line(proc.stderr)
    assert sorted(p.name for p in out.iterdir()) == [MARKER, "summary.json"]
    summary = json.loads((out / "summary.json").read_text())
    assert 5.0 < summary["duration_s"] < 15.0, "the run ended when the block could not be stored"


def test_nothing_fits(small_disk: Callable[[str], Path]) -> None:
    out = small_disk("12k") / "o"
    proc = _run(out, "--duration", "0.2")
    assert proc.returncode == 2, proc.stderr
    assert "cannot write (No space left on device)" in _one_error_line(proc.stderr)
    leftovers = sorted(p.name for p in out.iterdir()) if out.exists() else []
    assert set(leftovers) <= {MARKER, "summary.json"}
    if "summary.json" in leftovers:
        json.loads((out / "summary.json").read_text())  # complete


def test_a_complete_run_on_the_same_small_disk_when_it_fits(small_disk: Callable[[str], Path]) -> None:
    """The control: with room, the same command writes every file (the limit, not the code, failed above)."""
    out = small_disk("4m") / "o"
    proc = _run(out, "--duration", "1")
    assert proc.returncode == 0, proc.stderr
    with np.load(out / "trajectory.npz") as z:
        assert z["time_s"][-1] == pytest.approx(1.0)
