"""glTF 2.0 export: the Khronos validator reports no error; read back (``pygltflib``, ``trimesh``), the
nodes' world transforms match MuJoCo's ``xpos`` / ``xquat`` (1 mm, 0.5 degree) and the static scene's
meshes sit where MuJoCo has the wall; static geoms added to the scene (holds) are exported too."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import mujoco
import numpy as np
import pygltflib
import pytest
import trimesh

from _export_helpers import C, Truth, angle_deg, climb_run, gltf_validator, truth_of
from wallclimb.outputs.export import ExportOptions, export_trajectory
from wallclimb.outputs.trajectory import load_trajectory

MM = 1e-3
_COMPONENTS = {pygltflib.FLOAT: np.float32, pygltflib.UNSIGNED_INT: np.uint32, pygltflib.UNSIGNED_SHORT: np.uint16}
_WIDTH = {"SCALAR": 1, "VEC3": 3, "VEC4": 4}


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return climb_run(tmp_path_factory)


@pytest.fixture(scope="module")
def truth(run_dir: Path) -> Truth:
    return truth_of(run_dir)


def accessor(doc: pygltflib.GLTF2, index: int) -> np.ndarray:
    """An accessor's data as numpy, read from the file's binary chunk."""
    acc = doc.accessors[index]
    view = doc.bufferViews[acc.bufferView]
    blob = doc.binary_blob()
    width = _WIDTH[acc.type]
    dtype = np.dtype(_COMPONENTS[acc.componentType])
    start = (view.byteOffset or 0) + (acc.byteOffset or 0)
    data = np.frombuffer(blob, dtype=dtype, count=acc.count * width, offset=start)
    return data.reshape(acc.count, width) if width > 1 else data


def quat_xyzw_to_mat(q: np.ndarray) -> np.ndarray:
    m = np.empty(9)
    mujoco.mju_quat2Mat(m, np.array([q[3], q[0], q[1], q[2]], dtype=np.float64))
    return m.reshape(3, 3)


def node_matrix(node: pygltflib.Node, translation: np.ndarray | None, rotation: np.ndarray | None) -> np.ndarray:
    """glTF's local matrix T * R * S of a node, with animated values where given."""
    m = np.eye(4)
    t = translation if translation is not None else np.array(node.translation or [0.0, 0.0, 0.0])
    r = rotation if rotation is not None else np.array(node.rotation or [0.0, 0.0, 0.0, 1.0])
    m[:3, :3] = quat_xyzw_to_mat(r) * np.array(node.scale or [1.0, 1.0, 1.0])
    m[:3, 3] = t
    return m


def world_at_key(doc: pygltflib.GLTF2, key: int) -> dict[str, np.ndarray]:
    """World matrix of every node at animation key ``key`` (the sampler's ``key``-th time)."""
    animated: dict[tuple[int, str], np.ndarray] = {}
    for ch in doc.animations[0].channels:
        sampler = doc.animations[0].samplers[ch.sampler]
        animated[(ch.target.node, ch.target.path)] = accessor(doc, sampler.output)[key]
    parent = {c: i for i, n in enumerate(doc.nodes) for c in n.children or []}
    out: dict[str, np.ndarray] = {}

    def world(i: int) -> np.ndarray:
        n = doc.nodes[i]
        local = node_matrix(n, animated.get((i, "translation")), animated.get((i, "rotation")))
        return world(parent[i]) @ local if i in parent else local

    for i, n in enumerate(doc.nodes):
        out[n.name] = world(i)
    return out


def test_khronos_validator_reports_no_errors(run_dir: Path, tmp_path_factory: pytest.TempPathFactory) -> None:
    validate = gltf_validator(tmp_path_factory)
    report = validate(run_dir / "climb.glb")
    issues = report["issues"]
    assert issues["numErrors"] == 0, issues["messages"]
    assert issues["numWarnings"] == 0, issues["messages"]
    assert report["info"]["animationCount"] == 1


def test_node_world_transforms_match_mujoco(run_dir: Path, truth: Truth) -> None:
    doc = pygltflib.GLTF2().load(str(run_dir / "climb.glb"))
    sampler = doc.animations[0].samplers[0]
    times = accessor(doc, sampler.input)
    assert len(times) == 301 and times[-1] == pytest.approx(10.0, abs=1e-5)
    names = truth.figure()
    for key in (0, 75, 150, 299, 300):  # 30 fps keys on 100 Hz samples: t = key / 30, a sample when key % 3 == 0
        if key % 3:
            continue
        world = world_at_key(doc, key)
        row = truth.row(float(times[key]))
        xpos, _ = truth.poses(row)
        xmat = truth.xmat(row)
        for name in names:
            b = truth.model.body(name).id
            m = world[name]
            assert np.linalg.norm(m[:3, 3] - C @ xpos[b]) < 1 * MM, (name, key)
            assert angle_deg(m[:3, :3], C @ xmat[b]) < 0.5, (name, key)


def test_meshes_are_the_model_geoms(run_dir: Path, truth: Truth) -> None:
    doc = pygltflib.GLTF2().load(str(run_dir / "climb.glb"))
    model = truth.model
    by_name = {n.name: n for n in doc.nodes}
    for body in truth.figure():
        b = model.body(body).id
        visible = [g for g in range(model.ngeom) if model.geom_bodyid[g] == b and model.geom_group[g] <= 2]
        assert len(doc.meshes[by_name[body].mesh].primitives) == len(visible), body
    torso = model.body("torso").id
    first = next(g for g in range(model.ngeom) if model.geom_bodyid[g] == torso and model.geom_group[g] <= 2)
    material = model.mat(int(model.geom_matid[first]))  # the torso's first visible geom's MuJoCo material
    mat = doc.materials[doc.meshes[by_name["torso"].mesh].primitives[0].material]
    assert mat.name == material.name  # named like the MuJoCo material
    linear = np.array(mat.pbrMetallicRoughness.baseColorFactor[:3])
    srgb = 1.055 * linear ** (1 / 2.4) - 0.055  # glTF colours are linear; MuJoCo's are display (sRGB) values
    np.testing.assert_allclose(srgb, np.array(material.rgba[:3]), atol=1e-3)
    # trimesh reads the static scene: the wall's mesh spans MuJoCo's wall box (y-up axes); no floor plane.
    scene = trimesh.load(run_dir / "climb.glb", force="scene")
    assert "floor" not in {n.name for n in doc.nodes}
    wall_node = next(n for n in scene.graph.nodes_geometry if n == "wall")
    transform, geom_name = scene.graph[wall_node]
    wall = scene.geometry[geom_name].copy().apply_transform(transform)
    g = model.geom("wall").id
    lo, hi = model.geom_pos[g] - model.geom_size[g], model.geom_pos[g] + model.geom_size[g]
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]) @ C.T
    np.testing.assert_allclose(wall.bounds, [corners.min(axis=0), corners.max(axis=0)], atol=1e-5)


HOLDS = """
    <geom name="hold_jug" type="ellipsoid" pos="-0.04 0.3 2.4" size="0.06 0.09 0.04" rgba="0.9 0.2 0.1 1"/>
    <body name="route" pos="-0.02 -0.4 3.1">
      <geom name="hold_crimp" type="box" size="0.03 0.1 0.02" euler="0 0 20" rgba="0.1 0.4 0.9 1"/>
      <geom name="hold_pinch" type="mesh" mesh="pinch" pos="0 0.5 0.2" rgba="0.2 0.8 0.3 1"/>
    </body>
"""


def test_static_geoms_of_the_scene_are_exported(
    run_dir: Path, truth: Truth, tmp_path: Path, tmp_path_factory: pytest.TempPathFactory
) -> None:
    # Holds as a route would add them: world geoms, a static body, a mesh. They appear without any
    # change to the exporter, at MuJoCo's geom_xpos, and the file still validates.
    traj = load_trajectory(run_dir / "trajectory.npz")
    assert traj.scene_xml is not None
    mesh = '<mesh name="pinch" vertex="0 0 0  0.05 0 0  0 0.05 0  0 0 0.05"/>'
    xml = traj.scene_xml.replace("<worldbody>", "<worldbody>" + HOLDS, 1).replace("<asset>", "<asset>" + mesh, 1)
    with_holds = dataclasses.replace(traj, scene_xml=xml)
    out = export_trajectory(with_holds, tmp_path / "holds.glb", "glb", ExportOptions(fps=10, end_s=1.0))
    model = mujoco.MjModel.from_xml_string(xml, assets={"climber.xml": traj.climber_xml.encode()})
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    doc = pygltflib.GLTF2().load(str(out))
    world = world_at_key(doc, 0)
    for name in ("hold_jug", "hold_crimp", "hold_pinch"):
        g = model.geom(name).id
        assert np.linalg.norm(world[name][:3, 3] - C @ data.geom_xpos[g]) < 1e-6, name
        assert angle_deg(world[name][:3, :3], C @ data.geom_xmat[g].reshape(3, 3)) < 0.01, name
    assert gltf_validator(tmp_path_factory)(out)["issues"]["numErrors"] == 0
