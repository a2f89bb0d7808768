"""``wallclimb run --no-video`` starts lean: no matplotlib, no OpenGL, only its own parser; all outputs.

Truth: Python's own import log (``-X importtime``) of the real command, and the files it wrote.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from PIL import Image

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
