"""``wallclimb run --no-video`` starts lean: no matplotlib, no OpenGL, only its own parser, one BLAS thread.

Truth: Python's own import log (``-X importtime``) of the real command, the files it wrote, and the
operating system's list of a process's threads.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from PIL import Image

from wallclimb.cli.main import BLAS_THREAD_VARIABLES
from wallclimb.outputs.climb_png import CLIMB_SIZE_PX


def test_a_short_run_imports_neither_matplotlib_nor_opengl_and_writes_every_output(tmp_path: Path) -> None:
    out = tmp_path / "r"
    cmd = [sys.executable, "-X", "importtime", "-m", "wallclimb.cli.main", "run", "--duration", "0.02",
           "--no-video", "--out", str(out)]  # fmt: skip
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=120, check=False)
    assert done.returncode == 0, done.stderr[-2000:]
    imported = {line.split("|")[-1].strip() for line in done.stderr.splitlines() if line.startswith("import time:")}
    assert "mujoco" in imported and "numpy" in imported  # the log is real
    assert not {m for m in imported if m.split(".")[0] in ("matplotlib", "OpenGL", "ray", "cma", "gymnasium")}
    needed = {f"wallclimb.cli.{m}" for m in ("main", "run", "options", "export", "video_options")}
    assert not {m for m in imported if m.startswith("wallclimb.cli.") and m not in needed}
    assert {p.name for p in out.iterdir()} >= {"summary.json", "trajectory.npz", "climb.png"}
    with Image.open(out / "climb.png") as im:
        assert im.format == "PNG" and im.size == CLIMB_SIZE_PX
    assert "wrote" in done.stdout and str(out / "climb.png") in done.stdout  # stdout flushed before the fast exit


_THREADS_AFTER_NUMPY = """
import gc, os, sys
from wallclimb.cli.main import _prepare_process, resume_gc
if sys.argv[1] == "command":
    _prepare_process(["run"])
import numpy
print(len(os.listdir("/proc/self/task")), gc.isenabled())
resume_gc()
print(gc.isenabled(), gc.get_freeze_count() > 0)
"""


def _threads_after_numpy(how: str, **env: str) -> list[str]:
    clean = {k: v for k, v in os.environ.items() if k not in BLAS_THREAD_VARIABLES}
    done = subprocess.run([sys.executable, "-c", _THREADS_AFTER_NUMPY, how], env={**clean, **env},
                          capture_output=True, text=True, timeout=60, check=True)  # fmt: skip
    return done.stdout.split()


@pytest.mark.skipif(not Path("/proc/self/task").is_dir() or (os.cpu_count() or 1) < 2, reason="needs Linux, 2 cores")
def test_the_command_loads_numpy_with_one_blas_thread_and_no_collector_until_the_climb() -> None:
    # Truth: the operating system's list of this process's threads (OpenBLAS starts one per core).
    assert int(_threads_after_numpy("library")[0]) >= 2  # NumPy alone: OpenBLAS's threads are there
    threads, paused, resumed, frozen = _threads_after_numpy("command")
    assert (threads, paused, resumed, frozen) == ("1", "False", "True", "True")
    assert _threads_after_numpy("command", OPENBLAS_NUM_THREADS="2")[0] == "2"  # the user's choice stands
