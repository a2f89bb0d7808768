"""Helpers of the export tests: one 10 s climb per test session, the Khronos validator, MuJoCo's truth.

The 10 s run (``wallclimb run --duration 10 --no-video --export bvh,glb,usd``) is made once per
session even under ``pytest -n 2``: the first worker that needs it runs it under a file lock in the
session's shared base temporary directory; the others wait for the lock and reuse it.
"""

from __future__ import annotations

import fcntl
import json
import shutil
import subprocess
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pytest

from _outputs_helpers import ok
from wallclimb.outputs.trajectory import Trajectory, load_trajectory, rebuild_model

RUN_SECONDS = 10.0
TOOLS = Path(__file__).parent / "tools"
C = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
"""z-up (MuJoCo) to y-up (BVH, glTF), the climber facing +Z: (x, y, z) -> (y, z, x), as docs/export.md states."""


def shared_dir(factory: pytest.TempPathFactory) -> Path:
    """A directory shared by every xdist worker of this session (the parent of the workers' base temps)."""
    base = factory.getbasetemp()
    return base.parent if base.name.startswith("popen-gw") else base


@contextmanager
def file_lock(path: Path) -> Iterator[None]:
    """An exclusive ``flock`` on ``path`` (created if missing)."""
    with open(path, "a+") as f:
        fcntl.flock(f, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)


def climb_run(factory: pytest.TempPathFactory) -> Path:
    """The session's 10 s run directory (``climb.bvh``, ``climb.glb``, ``climb.usda`` exported by ``run``)."""
    shared = shared_dir(factory)
    out = shared / "export-climb-10s"
    with file_lock(shared / "export-climb-10s.lock"):
        if not (out / "climb.usda").is_file():
            if out.exists():
                shutil.rmtree(out)
            done = ok(
                "run", "--duration", RUN_SECONDS, "--no-video", "--export", "bvh,glb,usd", "--out", out, timeout=300
            )
            (out / "run-stdout.txt").write_text(done.stdout)
    return out


def gltf_validator(factory: pytest.TempPathFactory) -> Callable[[Path], dict[str, Any]]:
    """``validate(path) -> report`` with the Khronos glTF validator (npm ``gltf-validator`` under node).

    The package is installed from ``tests/tools/package-lock.json`` with ``npm ci`` on first use.
    Skips (with the reason) when node or npm is missing.
    """
    node, npm = shutil.which("node"), shutil.which("npm")
    if node is None or npm is None:
        pytest.skip("node / npm not installed (scripts/install-system-deps.sh installs nodejs and npm)")
    with file_lock(shared_dir(factory) / "gltf-validator.lock"):
        if not (TOOLS / "node_modules" / "gltf-validator" / "package.json").is_file():
            subprocess.run(
                [npm, "ci", "--no-audit", "--no-fund", "--prefix", str(TOOLS)],
                check=True,
                capture_output=True,
                timeout=300,
            )

    def validate(path: Path) -> dict[str, Any]:
        done = subprocess.run(
            [node, str(TOOLS / "validate-gltf.js"), str(path)], capture_output=True, text=True, timeout=120
        )
        assert done.returncode == 0, done.stderr
        return dict(json.loads(done.stdout))

    return validate


class Truth:
    """MuJoCo's own body poses for the recorded samples of a trajectory (no export code involved)."""

    def __init__(self, traj: Trajectory) -> None:
        self.traj = traj
        self.model = rebuild_model(traj)
        self.data = mujoco.MjData(self.model)

    def row(self, t: float) -> int:
        """The recorded sample at time ``t`` (asserted to be one within 1 us)."""
        i = int(np.argmin(np.abs(np.asarray(self.traj.time_s) - t)))
        assert abs(float(self.traj.time_s[i]) - t) < 1e-6, f"no sample at t={t}"
        return i

    def poses(self, row: int) -> tuple[np.ndarray, np.ndarray]:
        """``(xpos, xquat)`` of every body at sample ``row``."""
        self.data.qpos[:] = self.traj.qpos[row]
        mujoco.mj_kinematics(self.model, self.data)
        return self.data.xpos.copy(), self.data.xquat.copy()

    def xmat(self, row: int) -> np.ndarray:
        """``xmat`` (nbody, 3, 3) at sample ``row``."""
        self.poses(row)
        return self.data.xmat.reshape(-1, 3, 3).copy()

    def figure(self) -> list[str]:
        """Names of the bodies of the figure (every body but the world)."""
        return [self.model.body(b).name for b in range(1, self.model.nbody)]


def truth_of(run_dir: Path) -> Truth:
    """:class:`Truth` of ``run_dir/trajectory.npz``."""
    return Truth(load_trajectory(run_dir / "trajectory.npz"))


def angle_deg(r1: np.ndarray, r2: np.ndarray) -> float:
    """Angle of the rotation taking ``r1`` to ``r2`` (3x3 matrices), degrees."""
    c = (np.trace(r1.T @ r2) - 1.0) / 2.0
    return float(np.degrees(np.arccos(np.clip(c, -1.0, 1.0))))
