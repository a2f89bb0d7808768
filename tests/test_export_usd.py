"""USD export: ``pxr.Usd.Stage.Open`` opens it; stage metadata (up axis, units, time codes) as asked;
``UsdSkel`` reads the skeleton and its animation, and its joint transforms at sampled time codes put
the bones on MuJoCo's ``xpos`` (1 mm); pxr's own skinning of the mesh lies on MuJoCo's geoms; the
materials are UsdPreviewSurface; the contact attributes are the trajectory's."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import mujoco
import numpy as np
import pytest
from pxr import Usd, UsdGeom, UsdShade, UsdSkel

from _export_helpers import Truth, angle_deg, climb_run, truth_of
from test_export_gltf import HOLDS, MIXAMO_BODY, ON_ORIGIN, _inside_body_geoms
from wallclimb.cli.main import main
from wallclimb.outputs.export import ExportOptions, export_trajectory
from wallclimb.outputs.trajectory import load_trajectory

MM = 1e-3


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return climb_run(tmp_path_factory)


@pytest.fixture(scope="module")
def truth(run_dir: Path) -> Truth:
    return truth_of(run_dir)


def skel_query(stage: Usd.Stage) -> tuple[UsdSkel.Cache, UsdSkel.Root, UsdSkel.SkeletonQuery]:
    root = UsdSkel.Root(stage.GetPrimAtPath("/World/Climber"))
    assert root
    cache = UsdSkel.Cache()
    cache.Populate(root, Usd.PrimDefaultPredicate)
    query = cache.GetSkelQuery(UsdSkel.Skeleton(stage.GetPrimAtPath("/World/Climber/Skeleton")))
    assert query and query.GetAnimQuery()
    return cache, root, query


def check_joints(
    stage: Usd.Stage, truth: Truth, codes: list[int], start_s: float, fps: float, scale: float, body_of: dict
) -> None:
    """Joints on body origins (``body_of``: joint -> body) at MuJoCo's xpos; with the model rest pose
    (``body_of`` maps bodies to themselves) also at its xmat."""
    _, _, query = skel_query(stage)
    names = [p.rsplit("/", 1)[-1] for p in query.GetJointOrder()]
    assert set(body_of) <= set(names)
    for code in codes:
        row = truth.row(start_s + code / fps)
        xpos, _ = truth.poses(row)
        xmat = truth.xmat(row)
        world = query.ComputeJointSkelTransforms(Usd.TimeCode(code))  # the skeleton prim is the world frame
        for j, name in enumerate(names):
            if name not in body_of:
                continue
            a = np.array(world[j])  # USD matrices are row-vector: rotation transposed, translation in the last row
            b = truth.model.body(body_of[name]).id
            assert np.linalg.norm(a[3, :3] / scale - xpos[b]) < 1 * MM, (name, code)
            if name == body_of[name]:  # the model rest pose: a joint's rotation is its body's
                assert angle_deg(a[:3, :3].T, xmat[b]) < 0.5, (name, code)


def test_run_export_opens_with_stage_metadata(run_dir: Path, truth: Truth) -> None:
    stage = Usd.Stage.Open(str(run_dir / "climb.usda"))
    assert stage is not None
    assert UsdGeom.GetStageUpAxis(stage) == UsdGeom.Tokens.z
    assert UsdGeom.GetStageMetersPerUnit(stage) == 1.0
    assert stage.GetTimeCodesPerSecond() == 30.0 == stage.GetFramesPerSecond()
    assert (stage.GetStartTimeCode(), stage.GetEndTimeCode()) == (0.0, 300.0)
    data = stage.GetDefaultPrim().GetCustomData()
    assert data["wallclimb:fps"] == 30.0 and data["wallclimb:frame_end"] == 300
    check_joints(stage, truth, [0, 3, 150, 297, 300], 0.0, 30.0, 1.0, {n: n for n in truth.figure()})
    # The wall: USD's own bounding box of the scene prim is MuJoCo's wall box; the floor is a mesh at z = 0.
    bbox = UsdGeom.BBoxCache(Usd.TimeCode.Default(), ["default"])
    box = bbox.ComputeWorldBound(stage.GetPrimAtPath("/World/Scene/wall")).ComputeAlignedRange()
    g = truth.model.geom("wall").id
    np.testing.assert_allclose(np.array(box.GetMin()), truth.model.geom_pos[g] - truth.model.geom_size[g], atol=1e-6)
    np.testing.assert_allclose(np.array(box.GetMax()), truth.model.geom_pos[g] + truth.model.geom_size[g], atol=1e-6)
    floor = bbox.ComputeWorldBound(stage.GetPrimAtPath("/World/Scene/floor")).ComputeAlignedRange()
    assert floor.GetMin()[2] == pytest.approx(0.0, abs=1e-9) == floor.GetMax()[2]


def test_materials_are_preview_surfaces(run_dir: Path, truth: Truth) -> None:
    stage = Usd.Stage.Open(str(run_dir / "climb.usda"))
    body = stage.GetPrimAtPath("/World/Climber/Body")
    subsets = UsdGeom.Subset.GetGeomSubsets(UsdGeom.Imageable(body), UsdGeom.Tokens.face, "materialBind")
    model = truth.model
    names = set()
    for subset in subsets:
        material, _ = UsdShade.MaterialBindingAPI(subset.GetPrim()).ComputeBoundMaterial()
        shader = material.ComputeSurfaceSource()[0]
        assert shader.GetIdAttr().Get() == "UsdPreviewSurface"
        names.add(material.GetPrim().GetName())
        mat = model.mat(material.GetPrim().GetName())
        linear = np.array(shader.GetInput("diffuseColor").Get())
        srgb = np.where(linear <= 0.0031308, 12.92 * linear, 1.055 * linear ** (1 / 2.4) - 0.055)
        np.testing.assert_allclose(srgb, np.array(mat.rgba[:3]), atol=2e-3)  # MuJoCo's colour, linear in USD
    assert {"skin", "shirt", "pants", "shoe", "hair"} <= names
    wall, _ = UsdShade.MaterialBindingAPI(stage.GetPrimAtPath("/World/Scene/wall")).ComputeBoundMaterial()
    assert wall.GetPrim().GetName() == "wall"


def test_pxr_skins_the_mesh_onto_mujoco_bodies(tmp_path: Path, run_dir: Path) -> None:
    # Mixamo names, T-pose bind, root motion: pxr's own linear-blend skinning (UsdSkel.SkinningQuery)
    # of the body mesh at a time code lies inside MuJoCo's geom boxes of each vertex's bone's body.
    out = tmp_path / "mixamo.usda"
    args = ["--skeleton", "mixamo", "--rest", "tpose", "--root-motion", "--end", "2", "--fps", "25"]
    assert main(["export", str(run_dir / "trajectory.npz"), "--out", str(out), *args]) == 0
    truth = truth_of(run_dir)
    stage = Usd.Stage.Open(str(out))
    check_joints(stage, truth, [0, 25, 50], 0.0, 25.0, 1.0, {b: MIXAMO_BODY[b] for b in ON_ORIGIN})
    cache, root, query = skel_query(stage)
    binding = cache.ComputeSkelBindings(root, Usd.PrimDefaultPredicate)[0]
    skinning = binding.GetSkinningTargets()[0]
    assert skinning.HasJointInfluences() and skinning.GetNumInfluencesPerComponent() == 1
    mesh = UsdGeom.Mesh(skinning.GetPrim())
    names = [p.rsplit("/", 1)[-1] for p in query.GetJointOrder()]
    indices, weights = skinning.ComputeJointInfluences()
    indices, weights = np.array(indices), np.array(weights)
    np.testing.assert_allclose(weights, 1.0)
    model = truth.model
    for code in (0, 50):
        xpos, _ = truth.poses(truth.row(code / 25))
        xmat = truth.xmat(truth.row(code / 25))
        points = mesh.GetPointsAttr().Get()
        assert skinning.ComputeSkinnedPoints(query.ComputeSkinningTransforms(Usd.TimeCode(code)), points, code)
        posed = np.array(points)
        for j in np.unique(indices):
            body = model.body(MIXAMO_BODY[names[j]]).id
            local = (posed[indices == j] - xpos[body]) @ xmat[body]
            assert _inside_body_geoms(model, body, local, 2 * MM).all(), (names[j], code)


def test_contact_attributes_are_the_trajectory_s(tmp_path: Path) -> None:
    run = tmp_path / "route"
    assert main(["run", "--duration", "1", "--route", "ladder", "--no-video", "--out", str(run)]) == 0
    out = tmp_path / "route.usda"
    assert main(["export", str(run / "trajectory.npz"), "--out", str(out), "--fps", "50"]) == 0
    z = np.load(run / "trajectory.npz")
    stage = Usd.Stage.Open(str(out))
    for e, name in enumerate(str(n) for n in z["effector_names"]):
        prim = stage.GetPrimAtPath(f"/World/Contacts/{name}")
        for code in range(0, 51, 5):
            row = 2 * code  # 50 fps frames on 100 Hz samples
            assert prim.GetAttribute("wallclimb:heldHold").Get(code) == z["held_hold"][row, e]
            assert prim.GetAttribute("wallclimb:holding").Get(code) == bool(z["holding"][row, e])
            h = int(z["held_hold"][row, e])
            assert prim.GetAttribute("wallclimb:holdId").Get(code) == (str(z["hold_ids"][h]) if h >= 0 else "")
            grip = np.array(prim.GetAttribute("wallclimb:gripPoint").Get(code))
            expect = z["grip_point_m"][row, e]
            if math.isnan(expect[0]):
                assert np.isnan(grip).all()
            else:
                np.testing.assert_allclose(grip, expect, atol=1e-9)
                m = np.array(UsdGeom.Xformable(prim).ComputeLocalToWorldTransform(Usd.TimeCode(code)))
                np.testing.assert_allclose(m[3, :3], expect, atol=1e-9)


def test_centimetres_and_a_time_range(run_dir: Path, truth: Truth, tmp_path: Path) -> None:
    out = tmp_path / "part.usda"
    args = ["--out", str(out), "--fps", "25", "--start", "2", "--end", "8", "--units", "cm"]
    assert main(["export", str(run_dir / "trajectory.npz"), *args]) == 0
    stage = Usd.Stage.Open(str(out))
    assert UsdGeom.GetStageMetersPerUnit(stage) == pytest.approx(0.01)
    assert stage.GetTimeCodesPerSecond() == 25.0
    assert stage.GetEndTimeCode() == 150.0
    check_joints(stage, truth, [0, 1, 75, 150], 2.0, 25.0, 100.0, {n: n for n in truth.figure()})


def test_static_geoms_of_the_scene_are_exported(run_dir: Path, tmp_path: Path) -> None:
    # Holds as a route would add them (a world geom, a static body's box, a mesh): prims at MuJoCo's geom_xpos.
    traj = load_trajectory(run_dir / "trajectory.npz")
    assert traj.scene_xml is not None and traj.climber_xml is not None
    mesh = '<mesh name="pinch" vertex="0 0 0  0.05 0 0  0 0.05 0  0 0 0.05"/>'
    xml = traj.scene_xml.replace("<worldbody>", "<worldbody>" + HOLDS, 1).replace("<asset>", "<asset>" + mesh, 1)
    out = export_trajectory(
        dataclasses.replace(traj, scene_xml=xml), tmp_path / "h.usda", "usd", ExportOptions(end_s=1)
    )
    model = mujoco.MjModel.from_xml_string(xml, assets={"climber.xml": traj.climber_xml.encode()})
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    stage = Usd.Stage.Open(str(out))
    for name, kind in (("hold_jug", UsdGeom.Sphere), ("hold_crimp", UsdGeom.Cube), ("hold_pinch", UsdGeom.Mesh)):
        prim = stage.GetPrimAtPath(f"/World/Scene/{name}")
        assert prim.IsA(kind), name
        m = np.array(UsdGeom.Xformable(prim).ComputeLocalToWorldTransform(Usd.TimeCode.Default()))
        np.testing.assert_allclose(m[3, :3], data.geom_xpos[model.geom(name).id], atol=1e-9)
    assert len(UsdGeom.Mesh(stage.GetPrimAtPath("/World/Scene/hold_pinch")).GetFaceVertexCountsAttr().Get()) == 4
