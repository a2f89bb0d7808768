"""Blender (Debian's ``blender``, background mode) imports the exported BVH and glb: bone / node count,
frame range and the root's position at the last frame match the trajectory (1 cm)."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from _export_helpers import climb_run, truth_of

SCRIPT = Path(__file__).parents[1] / "scripts" / "blender_import.py"
CM = 1e-2


@pytest.fixture(scope="module")
def report(tmp_path_factory: pytest.TempPathFactory) -> dict:
    blender = shutil.which("blender")
    if blender is None:
        pytest.skip("blender not installed (scripts/install-system-deps.sh installs Debian's blender as root)")
    run_dir = climb_run(tmp_path_factory)
    out = tmp_path_factory.mktemp("blender") / "report.json"
    files = ["--bvh", str(run_dir / "climb.bvh"), "--glb", str(run_dir / "climb.glb"), "--report", str(out)]
    done = subprocess.run(
        [blender, "--background", "--factory-startup", "--python", str(SCRIPT), "--", *files],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0 and out.is_file(), done.stdout[-3000:] + done.stderr[-3000:]
    data = json.loads(out.read_text())
    data["run_dir"] = str(run_dir)
    return data


def test_blender_reads_the_bvh_skeleton_and_motion(report: dict) -> None:
    truth = truth_of(Path(report["run_dir"]))
    bvh = report["bvh"]
    assert sorted(bvh["bones"]) == sorted(truth.figure())  # 15 bones, one per body
    assert bvh["frame_range"] == [1.0, 301.0]  # 10 s at 30 fps, Blender counts from frame 1
    assert bvh["fps"] == pytest.approx(30.0, abs=1e-3)
    # Blender converts BVH's y-up back to z-up: the pelvis lands on the trajectory's last root position.
    last = np.asarray(truth.traj.qpos[-1, :3])
    assert np.linalg.norm(np.array(bvh["root_last_m"]) - last) < 1 * CM


def test_blender_reads_the_glb_nodes_and_animation(report: dict) -> None:
    truth = truth_of(Path(report["run_dir"]))
    glb = report["glb"]
    model = truth.model
    static = [model.geom(g).name for g in range(model.ngeom) if model.geom_bodyid[g] == 0 and model.geom_type[g] != 0]
    assert sorted(glb["mesh_objects"]) == sorted(truth.figure() + static)  # 15 bodies + wall + marks, no floor
    assert len(glb["objects"]) == len(glb["mesh_objects"]) + 2  # and the two group nodes (wallclimb, scene)
    assert glb["frame_range"] == [0.0, 300.0]
    last = np.asarray(truth.traj.qpos[-1, :3])
    assert np.linalg.norm(np.array(glb["root_last_m"]) - last) < 1 * CM
