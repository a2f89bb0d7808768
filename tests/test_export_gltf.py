"""glTF 2.0 export: the Khronos validator reports no error and no warning; read back (``pygltflib``,
``trimesh``), the joints' world transforms match MuJoCo's ``xpos`` / ``xquat`` (1 mm, 0.5 degree), the
skinned mesh posed by glTF's own skinning formula lies on MuJoCo's geoms of each vertex's body, the
static scene sits where MuJoCo has it, and the contact data are the trajectory's."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import mujoco
import numpy as np
import pygltflib
import pytest
import trimesh

from _export_helpers import C, Truth, angle_deg, climb_run, gltf_validator, truth_of
from _outputs_helpers import ok
from wallclimb.cli.main import main
from wallclimb.outputs.export import ExportOptions, export_trajectory
from wallclimb.outputs.trajectory import load_trajectory

MM = 1e-3
_COMPONENTS = {pygltflib.FLOAT: np.float32, pygltflib.UNSIGNED_INT: np.uint32, pygltflib.UNSIGNED_SHORT: np.uint16}
_WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}
MIXAMO_BODY = {
    "Hips": "pelvis",
    **dict.fromkeys(("Spine", "Spine1", "Spine2", "LeftShoulder", "RightShoulder"), "torso"),
    **dict.fromkeys(("Neck", "Head"), "head"),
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
            ("ToeBase", "foot"),
        )
    },
}
"""Each Mixamo bone and the MJCF body it belongs to (the brief's table)."""
ON_ORIGIN = {b for b in MIXAMO_BODY if b not in ("Spine1", "Spine2", "LeftShoulder", "RightShoulder", "Head")}
ON_ORIGIN -= {"LeftToeBase", "RightToeBase"}


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return climb_run(tmp_path_factory)


@pytest.fixture(scope="module")
def truth(run_dir: Path) -> Truth:
    return truth_of(run_dir)


@pytest.fixture(scope="module")
def route_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A 2 s run on the ladder route (it has held_hold), exported as a Mixamo T-pose glb with root motion."""
    out = tmp_path_factory.mktemp("route") / "run"
    ok("run", "--duration", 2, "--route", "ladder", "--no-video", "--out", out, timeout=120)
    args = ["--skeleton", "mixamo", "--rest", "tpose", "--root-motion", "--fps", "25"]
    assert main(["export", str(out / "trajectory.npz"), "--out", str(out / "mixamo.glb"), *args]) == 0
    return out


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


def node_matrix(node: pygltflib.Node, animated: dict[str, np.ndarray]) -> np.ndarray:
    """glTF's local matrix T * R * S of a node, with animated values where given."""
    m = np.eye(4)
    t = animated.get("translation", np.array(node.translation or [0.0, 0.0, 0.0]))
    r = animated.get("rotation", np.array(node.rotation or [0.0, 0.0, 0.0, 1.0]))
    s = animated.get("scale", np.array(node.scale or [1.0, 1.0, 1.0]))
    m[:3, :3] = quat_xyzw_to_mat(r) * s
    m[:3, 3] = t
    return m


def world_at_key(doc: pygltflib.GLTF2, key: int | None) -> dict[str, np.ndarray]:
    """World matrix of every node at animation key ``key`` (``None``: the nodes' own TRS, the rest pose)."""
    animated: dict[int, dict[str, np.ndarray]] = {}
    if key is not None:
        for ch in doc.animations[0].channels:
            sampler = doc.animations[0].samplers[ch.sampler]
            animated.setdefault(ch.target.node, {})[ch.target.path] = accessor(doc, sampler.output)[key]
    parent = {c: i for i, n in enumerate(doc.nodes) for c in n.children or []}

    def world(i: int) -> np.ndarray:
        local = node_matrix(doc.nodes[i], animated.get(i, {}))
        return world(parent[i]) @ local if i in parent else local

    return {n.name: world(i) for i, n in enumerate(doc.nodes)}


def validate_clean(path: Path, factory: pytest.TempPathFactory) -> dict:
    report = gltf_validator(factory)(path)
    issues = report["issues"]
    assert issues["numErrors"] == 0, issues["messages"]
    assert issues["numWarnings"] == 0, issues["messages"]
    assert not issues["truncated"]
    return report


def test_khronos_validator_reports_no_errors(
    run_dir: Path, route_run: Path, tmp_path_factory: pytest.TempPathFactory
) -> None:
    report = validate_clean(run_dir / "climb.glb", tmp_path_factory)
    assert report["info"]["animationCount"] == 1
    assert report["info"]["hasSkins"] and report["info"]["maxUVs"] == 1
    assert validate_clean(route_run / "mixamo.glb", tmp_path_factory)["info"]["hasSkins"]


def test_joint_world_transforms_match_mujoco(run_dir: Path, truth: Truth) -> None:
    doc = pygltflib.GLTF2().load(str(run_dir / "climb.glb"))
    times = accessor(doc, doc.animations[0].samplers[0].input)
    assert len(times) == 301 and times[-1] == pytest.approx(10.0, abs=1e-5)
    assert doc.asset.extras["fps"] == 30.0 and doc.asset.extras["frame_end"] == 300
    skin = doc.skins[0]
    assert sorted(doc.nodes[j].name for j in skin.joints) == sorted(truth.figure())  # one joint per body
    for key in (0, 75, 150, 297, 300):  # 30 fps keys on 100 Hz samples: a sample when key % 3 == 0
        if key % 3:
            continue
        world = world_at_key(doc, key)
        row = truth.row(float(times[key]))
        xpos, _ = truth.poses(row)
        xmat = truth.xmat(row)
        for name in truth.figure():
            b = truth.model.body(name).id
            m = world[name]
            assert np.linalg.norm(m[:3, 3] - C @ xpos[b]) < 1 * MM, (name, key)
            # the model rest pose has identity body rotations: a joint's world rotation is the body's, y-up
            assert angle_deg(m[:3, :3], C @ xmat[b] @ C.T) < 0.5, (name, key)
    # y-up in the data: no node above the skeleton turns it (the rig node is the identity)
    rig = next(n for n in doc.nodes if n.name == "climber")
    assert rig.rotation is None and rig.translation is None and rig.matrix is None


def _inside_body_geoms(model: mujoco.MjModel, body: int, points_b: np.ndarray, tol: float) -> np.ndarray:
    """Per point (body frame): inside the union of the body's visible geoms' boxes (MuJoCo ``geom_aabb``)."""
    inside = np.zeros(len(points_b), dtype=bool)
    for g in np.flatnonzero((model.geom_bodyid == body) & (model.geom_group <= 2)):
        r = np.empty(9)
        mujoco.mju_quat2Mat(r, model.geom_quat[g])
        local = (points_b - model.geom_pos[g]) @ r.reshape(3, 3)  # into the geom's frame
        centre, half = model.geom_aabb[g, :3], model.geom_aabb[g, 3:]
        inside |= np.all(np.abs(local - centre) <= half + tol, axis=1)
    return inside


def skinned_vertices(doc: pygltflib.GLTF2, key: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """Per primitive of the skinned mesh: glTF's skinning at ``key`` (sum of w_i * joint_i * IBM_i * v), and
    the first joint of each vertex."""
    world = world_at_key(doc, key)
    skin = doc.skins[0]
    ibm = accessor(doc, skin.inverseBindMatrices).reshape(-1, 4, 4).transpose(0, 2, 1)  # column-major
    joints = [world[doc.nodes[j].name] @ ibm[i] for i, j in enumerate(skin.joints)]
    mesh = doc.meshes[next(n.mesh for n in doc.nodes if n.skin is not None)]
    out = []
    for prim in mesh.primitives:
        v = accessor(doc, prim.attributes.POSITION).astype(np.float64)
        jt = accessor(doc, prim.attributes.JOINTS_0)
        w = accessor(doc, prim.attributes.WEIGHTS_0)
        np.testing.assert_allclose(w.sum(axis=1), 1.0, atol=1e-6)
        posed = np.zeros_like(v)
        for k in range(4):
            m = np.stack([joints[j] for j in jt[:, k]])
            posed += w[:, k : k + 1] * (np.einsum("vij,vj->vi", m[:, :3, :3], v) + m[:, :3, 3])
        out.append((posed, jt[:, 0]))
    return out


@pytest.mark.parametrize("skeleton", ["mjcf", "mixamo"])
def test_skinned_mesh_follows_mujoco_bodies(
    skeleton: str, run_dir: Path, route_run: Path, truth: Truth, tmp_path: Path
) -> None:
    # The merged mesh, posed by glTF's skinning formula at a key, lies inside MuJoCo's geom boxes of
    # the body of each vertex's joint (at that instant, from mj_kinematics): the skin follows the climb.
    if skeleton == "mjcf":
        doc, t = pygltflib.GLTF2().load(str(run_dir / "climb.glb")), truth
        body_of = {n: n for n in truth.figure()}
        keys = [0, 150, 300]
    else:
        doc, t = pygltflib.GLTF2().load(str(route_run / "mixamo.glb")), truth_of(route_run)
        body_of = MIXAMO_BODY
        keys = [0, 25, 50]
    skin = doc.skins[0]
    names = [doc.nodes[j].name for j in skin.joints]
    assert set(body_of) <= set(names)
    times = accessor(doc, doc.animations[0].samplers[0].input)
    mesh = doc.meshes[next(n.mesh for n in doc.nodes if n.skin is not None)]
    model = t.model
    materials = {doc.materials[p.material].name for p in mesh.primitives}
    figure = {
        model.mat(int(model.geom_matid[g])).name
        for g in range(model.ngeom)
        if model.geom_group[g] <= 2 and model.body_rootid[model.geom_bodyid[g]] == model.body("pelvis").id
    }
    assert materials == figure  # one primitive per MuJoCo material of the figure, named like it
    assert all(p.attributes.NORMAL is not None and p.attributes.TEXCOORD_0 is not None for p in mesh.primitives)
    for key in keys:
        row = t.row(float(times[key]) + float(t.traj.time_s[0]))
        xpos, _ = t.poses(row)
        xmat = t.xmat(row)
        used = set()
        for posed, first in skinned_vertices(doc, key):
            for j in np.unique(first):
                body = model.body(body_of[names[j]]).id
                p = (posed[first == j] @ C) - xpos[body]  # y-up -> MuJoCo, relative to the body origin
                inside = _inside_body_geoms(model, body, p @ xmat[body], 2 * MM)
                assert inside.all(), (names[j], key, int((~inside).sum()))
                used.add(names[j])
        assert set(body_of) <= used  # every bone of a body holds vertices


def test_static_scene_wall_and_floor(run_dir: Path, truth: Truth) -> None:
    doc = pygltflib.GLTF2().load(str(run_dir / "climb.glb"))
    model = truth.model
    scene = trimesh.load(run_dir / "climb.glb", force="scene")
    transform, geom_name = scene.graph["wall"]
    wall = scene.geometry[geom_name].copy().apply_transform(transform)
    g = model.geom("wall").id
    lo, hi = model.geom_pos[g] - model.geom_size[g], model.geom_pos[g] + model.geom_size[g]
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]) @ C.T
    np.testing.assert_allclose(wall.bounds, [corners.min(axis=0), corners.max(axis=0)], atol=1e-5)
    transform, geom_name = scene.graph["floor"]
    floor = scene.geometry[geom_name].copy().apply_transform(transform)
    assert floor.bounds[0][1] == pytest.approx(0.0, abs=1e-6) == floor.bounds[1][1]  # at height 0, level
    assert floor.bounds[1][0] - floor.bounds[0][0] > 5.0
    names = {n.name for n in doc.nodes}
    assert {"wall", "floor", "mark_1m"} <= names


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
    validate_clean(out, tmp_path_factory)


def test_contact_data_are_the_trajectory_s(route_run: Path) -> None:
    # Frames at 25 fps on 100 Hz samples: frame k is sample 4k. The scene's extras and the locator
    # nodes carry held_hold and grip_point_m of exactly those samples (y-up).
    doc = pygltflib.GLTF2().load(str(route_run / "mixamo.glb"))
    z = np.load(route_run / "trajectory.npz")
    contacts = doc.scenes[0].extras["contacts"]
    names = [str(e) for e in z["effector_names"]]
    assert contacts["effectors"] == names
    assert contacts["hold_ids"] == [str(h) for h in z["hold_ids"]]
    rows = np.arange(0, len(z["time_s"]), 4)
    held = np.asarray(contacts["held_hold"])
    assert held.shape == (len(rows), 4)
    np.testing.assert_array_equal(held, z["held_hold"][rows])
    assert (held >= 0).any()  # the route run grips holds
    for k, row in enumerate(rows):
        for e in range(4):
            point = contacts["grip_point"][k][e]
            expect = z["grip_point_m"][row, e]
            if math.isnan(expect[0]):
                assert point is None
            else:
                np.testing.assert_allclose(C.T @ np.array(point), expect, atol=1e-6)
    times = accessor(doc, doc.animations[0].samplers[0].input)
    for key in (0, 20, 40):
        world = world_at_key(doc, key)
        row = rows[key]
        assert times[key] == pytest.approx(z["time_s"][row], abs=1e-6)
        for e, name in enumerate(names):
            node = world[f"{name}_grip"]
            extras = next(n for n in doc.nodes if n.name == f"{name}_grip").extras
            assert extras["held_hold"][key] == z["held_hold"][row, e]
            if z["holding"][row, e]:
                np.testing.assert_allclose(C.T @ node[:3, 3], z["grip_point_m"][row, e], atol=1e-5)
                assert np.allclose(np.linalg.norm(node[:3, :3], axis=0), 1.0)
            else:
                assert np.allclose(node[:3, :3], 0.0)  # scale 0 while not holding
