"""``optimize --resume DIR`` after a real SIGINT gives the uninterrupted search's files byte for byte.

Truth: the same search run once without interruption (same seed, budget, duration), compared byte
for byte (``best.toml``, ``history.csv``).
"""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from _outputs_helpers import ok, wallclimb

SEARCH = ["--budget", "10", "--popsize", "3", "--duration", "0.3", "--seed", "5", "--params", "delays",
          "--workers", "1"]  # fmt: skip


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("opt") / "whole"
    ok("optimize", *SEARCH, "--out", out)
    return out


def _generations(out: Path) -> int:
    try:
        return len(json.loads((out / "search.json").read_text())["asked"])
    except (OSError, ValueError):
        return 0


def test_resume_after_sigint_is_byte_identical(uninterrupted: Path, tmp_path: Path) -> None:
    out = tmp_path / "cut"
    cmd = [sys.executable, "-m", "wallclimb.cli.main", "optimize", *SEARCH, "--out", str(out)]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 120
        while _generations(out) < 2:  # the start and generation 1 saved; generation 2 is running
            assert time.monotonic() < deadline and proc.poll() is None, "the search ended before the signal"
            time.sleep(0.02)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 130, err
    assert json.loads((out / "summary.json").read_text())["interrupted"] is True
    assert (out / "history.csv").read_bytes() != (uninterrupted / "history.csv").read_bytes(), "really cut short"

    refused = wallclimb("optimize", *SEARCH, "--out", out)
    assert refused.returncode == 2
    assert refused.stderr.count("\n") == 1, refused.stderr
    assert "holds a search already" in refused.stderr and "--resume" in refused.stderr

    ok("optimize", "--resume", out, "--workers", "1")
    for name in ("best.toml", "history.csv"):
        assert (out / name).read_bytes() == (uninterrupted / name).read_bytes(), name
    s = json.loads((out / "summary.json").read_text())
    assert s["interrupted"] is False and s["evaluations"] == 10


def test_resume_needs_a_saved_search(tmp_path: Path) -> None:
    done = wallclimb("optimize", "--resume", tmp_path)
    assert done.returncode == 2 and "no saved search there" in done.stderr
    done = wallclimb("optimize", "--duration", "0.1")
    assert done.returncode == 2 and "give --out DIR" in done.stderr


def test_force_starts_a_new_search_in_place(uninterrupted: Path, tmp_path: Path) -> None:
    import shutil

    out = tmp_path / "again"
    shutil.copytree(uninterrupted, out)
    ok("optimize", "--budget", "4", *SEARCH[2:], "--out", out, "--force")
    assert json.loads((out / "summary.json").read_text())["evaluations"] == 4
