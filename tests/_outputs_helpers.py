"""Helpers of the output tests: run the ``wallclimb`` CLI in a child process, decode videos."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import imageio.v3 as iio
import numpy as np


def wallclimb(
    *args: str | Path, timeout: float = 120.0, env: dict[str, str] | None = None
) -> subprocess.CompletedProcess[str]:
    """``python -m wallclimb.cli.main ARGS`` with pipes (no terminal: plain progress lines).

    ``env`` entries are added to (or, with value ``""``, removed from) this process's environment.
    """
    full = dict(os.environ)
    for k, v in (env or {}).items():
        if v:
            full[k] = v
        else:
            full.pop(k, None)
    return subprocess.run(
        [sys.executable, "-m", "wallclimb.cli.main", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=timeout,
        env=full,
        check=False,
    )


def ok(
    *args: str | Path, timeout: float = 120.0, env: dict[str, str] | None = None
) -> subprocess.CompletedProcess[str]:
    """Like :func:`wallclimb`, asserting exit status 0."""
    done = wallclimb(*args, timeout=timeout, env=env)
    assert done.returncode == 0, f"exit {done.returncode}\nstdout:\n{done.stdout}\nstderr:\n{done.stderr}"
    return done


def summary(run_dir: Path) -> dict[str, Any]:
    """``summary.json`` of a run directory."""
    return json.loads((run_dir / "summary.json").read_text(encoding="utf-8"))


def frames(video: Path) -> np.ndarray:
    """All frames of a video, (N, H, W, 3) uint8."""
    return np.asarray(iio.imread(video))


def video_meta(video: Path) -> dict[str, Any]:
    """Codec, fps, size of a video as ffmpeg reports them."""
    return dict(iio.immeta(video))
