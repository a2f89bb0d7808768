"""BVH export, read back by a third-party reader (PyPI ``bvhio``): its forward kinematics puts every
joint within 1 mm of MuJoCo's body origin (``xpos``) at the same instant, for every frame of a 10 s run."""

from __future__ import annotations

import itertools
from pathlib import Path

import bvhio
import mujoco
import numpy as np
import pytest

from _export_helpers import C, Truth, climb_run, truth_of
from wallclimb.cli.main import main

MM = 1e-3


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return climb_run(tmp_path_factory)


@pytest.fixture(scope="module")
def truth(run_dir: Path) -> Truth:
    return truth_of(run_dir)


def world_positions(path: Path) -> tuple[dict[str, np.ndarray], float, int]:
    """bvhio's world position of every joint at every frame, ``{name: (F, 3)}``, its frame time and count."""
    container = bvhio.readAsBvh(str(path))
    root = bvhio.readAsHierarchy(str(path))
    joints = [j for j, _, _ in root.layout()]
    out = {j.Name: np.empty((container.FrameCount, 3)) for j in joints}
    for k in range(container.FrameCount):
        root.loadPose(k)
        for j in joints:
            out[j.Name][k] = np.array(j.PositionWorld)
    return out, container.FrameTime, container.FrameCount


def test_every_frame_at_50fps_lands_on_mujoco_body_origins(run_dir: Path, truth: Truth, tmp_path: Path) -> None:
    # 50 fps on a 100 Hz record: every frame is a recorded sample, compared with MuJoCo's own xpos.
    out = tmp_path / "climb50.bvh"
    assert main(["export", *map(str, [run_dir / "trajectory.npz", "--out", out, "--fps", "50"])]) == 0
    pos, frame_time, frames = world_positions(out)
    assert frame_time == pytest.approx(1 / 50, abs=1e-7)
    assert frames == round(truth.traj.end_s * 50) + 1 == 501
    assert sorted(pos) == sorted(truth.figure())
    worst = 0.0
    for k in range(frames):
        xpos, _ = truth.poses(truth.row(k / 50))
        for name, p in pos.items():
            worst = max(worst, float(np.linalg.norm(C.T @ p[k] - xpos[truth.model.body(name).id])))
    assert worst < 1 * MM, f"worst joint error {worst * 1e3:.3f} mm"


def test_run_export_30fps_every_frame_within_1mm(run_dir: Path, truth: Truth) -> None:
    # climb.bvh of `wallclimb run --export`: 30 fps frames fall between 100 Hz samples; MuJoCo's xpos
    # at the two neighbouring samples, linearly interpolated, is the truth (10 ms apart: < 0.1 mm bow).
    pos, frame_time, frames = world_positions(run_dir / "climb.bvh")
    assert frame_time == pytest.approx(1 / 30, abs=1e-7)
    assert frames == 301
    t = np.asarray(truth.traj.time_s)
    worst = 0.0
    for k in range(frames):
        tk = k / 30
        i = min(int(np.searchsorted(t, tk + 1e-9) - 1), len(t) - 2)
        w = (tk - t[i]) / (t[i + 1] - t[i])
        a, _ = truth.poses(i)
        b, _ = truth.poses(i + 1)
        expect = (1 - w) * a + w * b
        for name, p in pos.items():
            worst = max(worst, float(np.linalg.norm(C.T @ p[k] - expect[truth.model.body(name).id])))
    assert worst < 1 * MM, f"worst joint error {worst * 1e3:.3f} mm"


def test_hierarchy_channels_end_sites_and_hinges(run_dir: Path, truth: Truth) -> None:
    bvh = bvhio.readAsBvh(str(run_dir / "climb.bvh"))
    model = truth.model
    assert bvh.Root.Name == "pelvis"
    assert bvh.Root.Channels == ["Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation", "Yrotation"]
    joints: list[bvhio.BvhJoint] = []
    stack = [bvh.Root]
    while stack:
        j = stack.pop()
        joints.append(j)
        stack.extend(j.Children)
    assert sorted(j.Name for j in joints) == sorted(truth.figure())
    for j in joints:
        if j is not bvh.Root:
            assert j.Channels == ["Zrotation", "Xrotation", "Yrotation"]
            # OFFSET is the model's own body position in its parent, in y-up axes.
            np.testing.assert_allclose(np.array(j.Offset), C @ model.body(j.Name).pos, atol=1e-6)
        for child in j.Children:
            assert model.body(child.Name).parentid == model.body(j.Name).id
    leaves = sorted(j.Name for j in joints if not j.Children)
    assert leaves == sorted(["head", "left_hand", "right_hand", "left_foot", "right_foot"])
    # End Sites point away from the joint (a hand's along its length, the head's upwards).
    ends = {j.Name: np.array(j.EndSite) for j in joints if not j.Children}
    assert ends["head"][1] > 0.1 and ends["right_hand"][1] < -0.1

    # A hinge is a rotation about its own axis: bvhio's local rotation of the elbow / knee, as a
    # rotation vector, is parallel to the hinge axis of the model (in y-up axes).
    root = bvhio.readAsHierarchy(str(run_dir / "climb.bvh"))
    by_name = {j.Name: j for j, _, _ in root.layout()}
    checked = 0
    for hinge, body in (("right_elbow", "right_forearm"), ("left_knee", "left_shank")):
        axis = C @ model.joint(hinge).axis
        for k in range(0, 301, 30):
            root.loadPose(k)
            q = by_name[body].Rotation  # glm quat, local to the parent
            v = np.array([q.x, q.y, q.z])
            if np.linalg.norm(v) < 1e-3:  # (nearly) straight: no axis to compare
                continue
            assert abs(float(np.dot(v / np.linalg.norm(v), axis))) > 0.9999, (hinge, k)
            checked += 1
    assert checked >= 10


def test_centimetres_keep_the_real_size(run_dir: Path, truth: Truth, tmp_path: Path) -> None:
    out = tmp_path / "climb_cm.bvh"
    assert (
        main(
            [
                "export",
                *map(str, [run_dir / "trajectory.npz", "--out", out, "--units", "cm", "--start", "4", "--end", "6"]),
            ]
        )
        == 0
    )
    pos, _, frames = world_positions(out)
    assert frames == 61
    for k in (0, 30, 60):
        xpos, _ = truth.poses(truth.row(4 + k / 30))
        for name, p in pos.items():
            assert np.linalg.norm(C.T @ p[k] / 100 - xpos[truth.model.body(name).id]) < 1 * MM


MIXAMO_ON_BODIES = {
    "Hips": "pelvis",
    "Spine": "torso",
    "Neck": "head",
    **{
        f"{s}{m}": f"{side}_{b}"
        for s, side in (("Left", "left"), ("Right", "right"))
        for m, b in (
            ("Arm", "upper_arm"),
            ("ForeArm", "forearm"),
            ("Hand", "hand"),
            ("UpLeg", "thigh"),
            ("Leg", "shank"),
            ("Foot", "foot"),
        )
    },
}
"""Mixamo bones that sit on a body origin of the MJCF (the rest are fixed bones between them)."""
LIMBS = ("Shoulder", "Arm", "ForeArm", "Hand", "UpLeg", "Leg", "Foot", "ToeBase")
MIXAMO = {"Hips", "Spine", "Spine1", "Spine2", "Neck", "Head", *(f"{s}{m}" for s in ("Left", "Right") for m in LIMBS)}


def test_mixamo_tpose_root_motion(run_dir: Path, truth: Truth, tmp_path: Path) -> None:
    # --skeleton mixamo --rest tpose --root-motion, read by bvhio: Mixamo's 22 names under a ground
    # `root`; the rest pose (all channels 0) is a T-pose; the motion puts the bones on MuJoCo's bodies.
    out = tmp_path / "mixamo.bvh"
    args = ["--skeleton", "mixamo", "--rest", "tpose", "--root-motion", "--fps", "50", "--end", "2"]
    assert main(["export", str(run_dir / "trajectory.npz"), "--out", str(out), *args]) == 0
    root = bvhio.readAsHierarchy(str(out))
    assert root.Name == "root"
    joints = {j.Name: j for j, _, _ in root.layout()}
    assert set(joints) == MIXAMO | {"root"}
    root.loadRestPose()
    rest = {n: np.array(j.PositionWorld) for n, j in joints.items()}
    up, left, front = C @ [0, 0, 1], C @ [0, 1, 0], C @ [1, 0, 0]
    for s, side in (("Left", 1.0), ("Right", -1.0)):
        arm = [rest[f"{s}{b}"] for b in ("Arm", "ForeArm", "Hand")]
        for a, b in itertools.pairwise(arm):  # arms straight out sideways: level, along +-left
            d = (b - a) / np.linalg.norm(b - a)
            assert float(d @ left) * side > 0.9999, s
        leg = [rest[f"{s}{b}"] for b in ("UpLeg", "Leg", "Foot")]
        for a, b in itertools.pairwise(leg):  # legs straight down
            assert float((b - a) @ up) / np.linalg.norm(b - a) < -0.9999, s
        assert float((rest[f"{s}ToeBase"] - rest[f"{s}Foot"]) @ front) > 0.05  # toes forward
    assert float((rest["Head"] - rest["Neck"]) @ up) > 0.05
    assert float(rest["root"] @ up) == pytest.approx(0.0, abs=1e-9)  # on the ground
    worst = 0.0
    for k in range(0, 101, 5):
        root.loadPose(k)
        xpos, _ = truth.poses(truth.row(k / 50))
        for bone, body in MIXAMO_ON_BODIES.items():
            p = np.array(joints[bone].PositionWorld)
            worst = max(worst, float(np.linalg.norm(C.T @ p - xpos[truth.model.body(body).id])))
        ground = C.T @ np.array(joints["root"].PositionWorld)  # the hips' horizontal position, on the floor
        np.testing.assert_allclose(ground, [*xpos[truth.model.body("pelvis").id][:2], 0.0], atol=1e-5)
    assert worst < 1 * MM, f"worst joint error {worst * 1e3:.3f} mm"


def test_head_end_site_is_the_top_of_the_head(run_dir: Path, truth: Truth) -> None:
    # The head's End Site is as high as the head's highest geom surface, found by MuJoCo's own ray
    # casts (mju_rayGeom) straight down onto each of the head's visible geoms.
    bvh = bvhio.readAsBvh(str(run_dir / "climb.bvh"))
    stack, head = [bvh.Root], None
    while stack:
        j = stack.pop()
        head = j if j.Name == "head" else head
        stack.extend(j.Children)
    assert head is not None
    top = C.T @ np.array(head.EndSite)  # in the head's frame (the model rest pose has identity rotations)
    model = truth.model
    b = model.body("head").id
    geoms = np.flatnonzero((model.geom_bodyid == b) & (model.geom_group <= 2))
    assert top[2] == pytest.approx(max(_top_z(model, int(g)) for g in geoms), abs=0.5 * MM)
    assert top[2] > 0.2  # well above the neck joint: the head's whole height


def _top_z(model: mujoco.MjModel, g: int) -> float:
    """The highest z of geom ``g`` in its body's frame: rays cast down on a 5 mm grid (``mju_rayGeom``)."""
    pos, mat, size, kind = model.geom_pos[g], np.empty(9), model.geom_size[g], int(model.geom_type[g])
    mujoco.mju_quat2Mat(mat, model.geom_quat[g])
    best = -np.inf
    down = np.array([0.0, 0.0, -1.0])
    for x in np.arange(-0.15, 0.1501, 0.005):
        for y in np.arange(-0.15, 0.1501, 0.005):
            dist = mujoco.mju_rayGeom(pos, mat, size, np.array([x, y, 1.0]), down, kind)
            if dist >= 0:
                best = max(best, 1.0 - dist)
    return float(best)
