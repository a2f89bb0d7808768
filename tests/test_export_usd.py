"""USD export: ``pxr.Usd.Stage.Open`` opens it; stage metadata (up axis, units, time codes) as asked; each
body's composed xform at sampled time codes is MuJoCo's ``xpos`` / ``xquat`` (1 mm, 0.5 degree)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from pxr import Usd, UsdGeom

from _export_helpers import Truth, angle_deg, climb_run, truth_of
from wallclimb.cli.main import main

MM = 1e-3


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return climb_run(tmp_path_factory)


@pytest.fixture(scope="module")
def truth(run_dir: Path) -> Truth:
    return truth_of(run_dir)


def body_prims(stage: Usd.Stage) -> dict[str, Usd.Prim]:
    return {
        p.GetName(): p
        for p in stage.Traverse()
        if p.IsA(UsdGeom.Xform) and p.GetPath().pathString.startswith("/World/Climber/")
    }


def check_bodies(stage: Usd.Stage, truth: Truth, codes: list[int], start_s: float, fps: float, scale: float) -> None:
    prims = body_prims(stage)
    assert sorted(prims) == sorted(truth.figure())
    for code in codes:
        row = truth.row(start_s + code / fps)
        xpos, _ = truth.poses(row)
        xmat = truth.xmat(row)
        for name, prim in prims.items():
            m = UsdGeom.Xformable(prim).ComputeLocalToWorldTransform(Usd.TimeCode(code))
            a = np.array(m)  # USD matrices are row-vector: rotation transposed, translation in the last row
            b = truth.model.body(name).id
            assert np.linalg.norm(a[3, :3] / scale - xpos[b]) < 1 * MM, (name, code)
            rot = a[:3, :3].T / np.linalg.norm(a[:3, :3], axis=1)
            assert angle_deg(rot, xmat[b]) < 0.5, (name, code)


def test_run_export_opens_with_stage_metadata(run_dir: Path, truth: Truth) -> None:
    stage = Usd.Stage.Open(str(run_dir / "climb.usda"))
    assert stage is not None
    assert UsdGeom.GetStageUpAxis(stage) == UsdGeom.Tokens.z
    assert UsdGeom.GetStageMetersPerUnit(stage) == 1.0
    assert stage.GetTimeCodesPerSecond() == 30.0
    assert (stage.GetStartTimeCode(), stage.GetEndTimeCode()) == (0.0, 300.0)
    check_bodies(stage, truth, [0, 3, 150, 297, 300], 0.0, 30.0, 1.0)
    # The wall: USD's own bounding box of the scene prim is MuJoCo's wall box.
    wall = stage.GetPrimAtPath("/World/Scene/wall")
    box = UsdGeom.BBoxCache(Usd.TimeCode.Default(), ["default"]).ComputeWorldBound(wall).ComputeAlignedRange()
    g = truth.model.geom("wall").id
    np.testing.assert_allclose(np.array(box.GetMin()), truth.model.geom_pos[g] - truth.model.geom_size[g], atol=1e-6)
    np.testing.assert_allclose(np.array(box.GetMax()), truth.model.geom_pos[g] + truth.model.geom_size[g], atol=1e-6)
    assert not stage.GetPrimAtPath("/World/Scene/floor")


def test_centimetres_and_a_time_range(run_dir: Path, truth: Truth, tmp_path: Path) -> None:
    out = tmp_path / "part.usda"
    assert (
        main(
            [
                "export",
                *map(
                    str,
                    [
                        run_dir / "trajectory.npz",
                        "--out",
                        out,
                        "--fps",
                        "25",
                        "--start",
                        "2",
                        "--end",
                        "8",
                        "--units",
                        "cm",
                    ],
                ),
            ]
        )
        == 0
    )
    stage = Usd.Stage.Open(str(out))
    assert UsdGeom.GetStageMetersPerUnit(stage) == pytest.approx(0.01)
    assert stage.GetTimeCodesPerSecond() == 25.0
    assert stage.GetEndTimeCode() == 150.0
    check_bodies(stage, truth, [0, 1, 75, 150], 2.0, 25.0, 100.0)


def test_static_geoms_of_the_scene_are_exported(run_dir: Path, tmp_path: Path) -> None:
    # Holds as a route would add them (a world geom, a static body's box, a mesh): prims at MuJoCo's geom_xpos.
    import dataclasses

    import mujoco

    from test_export_gltf import HOLDS
    from wallclimb.outputs.export import ExportOptions, export_trajectory
    from wallclimb.outputs.trajectory import load_trajectory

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
