"""Blender (Debian's ``blender``, background mode) imports the exports as an animator would: the glb
and the FBX (``--skeleton mixamo --rest tpose``) give one armature with Mixamo's bone names and one
mesh skinned to it (a vertex group per bone); the bones' animated heads are MuJoCo's body origins
(2 mm) and the deformed mesh lies on MuJoCo's geoms; the BVH imports with a T-pose rest and the
same motion; frame rate and range come from the files. A Workbench render shows the result.

Set ``WALLCLIMB_WRITE_DOC_IMAGES=1`` to copy the render to docs/images/export_skinned.png.
"""

from __future__ import annotations

import itertools
import json
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from _export_helpers import Truth, truth_of
from _outputs_helpers import ok
from test_export_gltf import MIXAMO_BODY, ON_ORIGIN, _inside_body_geoms
from wallclimb.cli.main import main

ROOT = Path(__file__).parents[1]
SCRIPT = ROOT / "scripts" / "blender_import.py"
DOC_IMAGE = ROOT / "docs" / "images" / "export_skinned.png"
MM = 1e-3
SECONDS, FPS = 2, 30
FRAMES = [0, 15, 30, 45, 60]  # 30 fps frames; every third lands on a 100 Hz sample (0, 1 s, 2 s ...)
RENDER_FRAME = 60
B = np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
"""MuJoCo -> Blender world after a y-up import: (x, y, z) -> (y, -x, z) (the climber faces Blender's -Y)."""


@pytest.fixture(scope="module")
def blender_run(tmp_path_factory: pytest.TempPathFactory) -> dict:
    blender = shutil.which("blender")
    if blender is None:
        pytest.skip("blender not installed (scripts/install-system-deps.sh installs Debian's blender as root)")
    out = tmp_path_factory.mktemp("blender")
    run = out / "run"
    ok("run", "--duration", SECONDS, "--route", "ladder", "--no-video", "--out", run, timeout=120)
    args = ["--skeleton", "mixamo", "--rest", "tpose", "--fps", str(FPS)]
    for name in ("climb.glb", "climb.fbx", "climb.bvh"):
        assert main(["export", str(run / "trajectory.npz"), "--out", str(out / name), *args]) == 0
    report, image = out / "report.json", out / "skinned.png"
    files = ["--bvh", str(out / "climb.bvh"), "--glb", str(out / "climb.glb"), "--fbx", str(out / "climb.fbx")]
    frames = ",".join(map(str, FRAMES))
    render = ["--render", str(image), "--frame", str(RENDER_FRAME), "--size", "480x600"]
    argv = [blender, "--background", "--factory-startup", "--python", str(SCRIPT), "--", *files]
    done = subprocess.run(
        [*argv, "--frames", frames, "--report", str(report), *render],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0 and report.is_file(), done.stdout[-3000:] + done.stderr[-3000:]
    data = json.loads(report.read_text())
    data["truth"] = truth_of(run)
    data["npz"] = dict(np.load(run / "trajectory.npz"))
    data["image"] = image
    return data


def _check_armature(imported: dict, truth: Truth, first: int) -> None:
    assert len(imported["armatures"]) == 1
    assert set(imported["bones"]) == set(MIXAMO_BODY) and len(imported["bones"]) >= 15
    assert imported["frame_range"] == [first, first + SECONDS * FPS]
    assert imported["fps"] == pytest.approx(FPS, abs=1e-3)
    model = truth.model
    worst = 0.0
    for k in FRAMES:
        row = truth.row(k / FPS) if k % 3 == 0 else None
        if row is None:
            continue
        xpos, _ = truth.poses(row)
        heads = imported["poses"][str(k)]["heads"]
        for bone in ON_ORIGIN:
            expect = B @ xpos[model.body(MIXAMO_BODY[bone]).id]
            worst = max(worst, float(np.linalg.norm(np.array(heads[bone]) - expect)))
    assert worst < 2 * MM, f"worst bone head error {worst * 1e3:.2f} mm"


def _check_skin(imported: dict, truth: Truth) -> None:
    meshes = imported["skinned_meshes"]
    assert len(meshes) == 1
    mesh = meshes[0]
    assert set(mesh["vertex_groups"]) == set(imported["bones"])  # one vertex group per bone
    assert min(mesh["vertex_groups"].values()) > 0  # each holds vertices (rigid weights per part)
    assert mesh["uv_layers"] == 1
    assert {m.split(".")[0] for m in mesh["materials"]} >= {"skin", "shirt", "pants", "shoe", "hair"}
    model = truth.model
    for k in (0, 30, 60):
        xpos, _ = truth.poses(truth.row(k / FPS))
        xmat = truth.xmat(truth.row(k / FPS))
        for group, points in imported["poses"][str(k)]["vertices"].items():
            body = model.body(MIXAMO_BODY[group]).id
            local = (np.array(points) @ B - xpos[body]) @ xmat[body]  # Blender -> MuJoCo -> body frame
            inside = _inside_body_geoms(model, body, local, 2 * MM)
            assert inside.all(), (group, k, int((~inside).sum()))


def _check_locators(imported: dict, z: dict) -> None:
    # The grip empties sit on the trajectory's grip point at frames on samples while the effector holds.
    checked = 0
    for k in FRAMES[::2]:  # 0, 30, 60: samples 0, 100, 200
        row = round(k / FPS * 100)
        for e, name in enumerate(str(n) for n in z["effector_names"]):
            if z["holding"][row, e]:
                got = np.array(imported["poses"][str(k)]["empties"][f"{name}_grip"])
                np.testing.assert_allclose(got, B @ z["grip_point_m"][row, e], atol=0.1 * MM)
                checked += 1
    assert checked >= 6


def test_blender_reads_the_skinned_glb(blender_run: dict) -> None:
    glb = blender_run["glb"]
    _check_armature(glb, blender_run["truth"], first=0)
    _check_skin(glb, blender_run["truth"])
    assert glb["scene_props"]["fps"] == FPS and glb["scene_props"]["frame_end"] == SECONDS * FPS
    assert {"wall", "floor", "right_hand_grip", "hold_0"} <= set(glb["objects"])
    _check_locators(glb, blender_run["npz"])


def test_blender_reads_the_fbx(blender_run: dict) -> None:
    fbx = blender_run["fbx"]
    _check_armature(fbx, blender_run["truth"], first=1)  # Blender's FBX importer starts at frame 1
    _check_skin(fbx, blender_run["truth"])
    _check_locators(fbx, blender_run["npz"])


def test_blender_reads_the_bvh_with_a_tpose_rest(blender_run: dict) -> None:
    bvh = blender_run["bvh"]
    _check_armature(bvh, blender_run["truth"], first=1)
    rest = {k: np.array(v) for k, v in bvh["rest_heads"].items()}
    for s, side in (("Left", 1.0), ("Right", -1.0)):  # T-pose: arms level and straight out to the side
        chain = [rest[f"{s}{b}"] for b in ("Arm", "ForeArm", "Hand")]
        for a, b in itertools.pairwise(chain):
            d = (b - a) / np.linalg.norm(b - a)
            np.testing.assert_allclose(d, B @ [0.0, side, 0.0], atol=1e-4)
        chain = [rest[f"{s}{b}"] for b in ("UpLeg", "Leg", "Foot")]
        for a, b in itertools.pairwise(chain):  # legs straight down
            np.testing.assert_allclose((b - a) / np.linalg.norm(b - a), [0.0, 0.0, -1.0], atol=1e-4)


def test_render_shows_the_skinned_climber(blender_run: dict) -> None:
    image = np.asarray(Image.open(blender_run["image"]).convert("RGB"), dtype=np.float64) / 255.0
    assert image.shape == (600, 480, 3)
    r, g, b = image[..., 0], image[..., 1], image[..., 2]
    shirt = (b > r + 0.15) & (b > g + 0.05)  # the blue shirt material
    skin = (r > b + 0.12) & (r > g) & (g > b)  # the skin material
    assert shirt.mean() > 0.01 and skin.mean() > 0.002
    if os.environ.get("WALLCLIMB_WRITE_DOC_IMAGES") == "1":
        rgb = Image.open(blender_run["image"]).convert("RGB")
        rgb.quantize(colors=256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE).save(
            DOC_IMAGE, optimize=True
        )
