"""glTF 2.0 binary (``.glb``) export through ``pygltflib``: a skinned character on the wall.

Scene (every node at the top level; no rotated root node: the data are y-up)::

    wall, mark_1m, ..., hold_*, floor   static meshes, one node each, posed in the world
    climber                             the rig: an identity node that importers make the armature object
      root | pelvis | Hips              the skeleton (:mod:`~wallclimb.outputs.export.skeleton`): joint nodes,
        ...                             rest pose in their TRS, the climb as translation / rotation animation
    climber_mesh                        one mesh, skinned to the joints (skin ``climber``)
    right_hand_grip, ..., left_foot_grip  locator nodes: the grip point of each effector (STEP animation)

Axes: glTF is y-up with the front of an asset facing +Z; every vector is written as :math:`C v`
with :math:`C` = :data:`~wallclimb.outputs.export.rotations.Z_UP_TO_Y_UP` (MuJoCo :math:`(x, y,
z)` becomes :math:`(y, z, x)`), every rotation as :math:`C R C^\\top`. Lengths are metres.

The mesh is the figure's visible geoms (trimesh's capsules, ellipsoids, boxes, ...) merged, in the
rest pose (the bind pose), with normals, spherical UVs and one primitive per material. Skinning is
rigid per part: each vertex has weight 1.0 on one joint, the bone of its body whose segment is
nearest (a body with several bones, as the torso under Mixamo naming, splits its vertices among
them; they move together). The inverse bind matrices are the inverses of the joints' rest world
matrices, which are pure translations because every bone's rest frame is the world's.

One animation ``climb``: ``LINEAR`` samplers, one key per exported frame at :math:`t_k - t_\\text{start}`
seconds, on every joint whose local rotation (or translation) changes; ``STEP`` samplers on the
locators (translation: the grip point while holding, else the effector's own position; scale 1
while holding, 0 while not). Contact data, frame rate and frame range are also in ``extras``
(:func:`file_extras`).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from wallclimb.outputs.atomic import write_with_atomic
from wallclimb.outputs.export.geoms import Shape, static_shapes
from wallclimb.outputs.export.meshes import figure_parts, shape_mesh
from wallclimb.outputs.export.motion import ExportOptions, Motion
from wallclimb.outputs.export.rotations import Z_UP_TO_Y_UP, Z_UP_TO_Y_UP_QUAT, quat_mul, to_y_up_quat
from wallclimb.outputs.export.skeleton import Skeleton, build_skeleton

RIG_NODE = "climber"
"""The node above the skeleton's root joint (identity transform): importers make it the armature object."""
MESH_NODE = "climber_mesh"


def _xyzw(q: np.ndarray) -> list[float]:
    return [float(q[1]), float(q[2]), float(q[3]), float(q[0])]


def _list(v: np.ndarray) -> list[float]:
    return [float(x) for x in v]


class _Builder:
    """Accumulates the binary buffer, buffer views, accessors, materials and meshes of one file."""

    def __init__(self) -> None:
        import pygltflib as g

        self.g = g
        self.blob = bytearray()
        self.doc = g.GLTF2(asset=g.Asset(version="2.0", generator="wallclimb"))
        self._materials: dict[tuple[str | float, ...], int] = {}

    def accessor(self, array: np.ndarray, kind: str, target: int | None = None, bounds: bool = False) -> int:
        g = self.g
        data = np.ascontiguousarray(array)
        while len(self.blob) % 4:
            self.blob.append(0)
        view = g.BufferView(buffer=0, byteOffset=len(self.blob), byteLength=data.nbytes, target=target)
        self.blob.extend(data.tobytes())
        self.doc.bufferViews.append(view)
        component = {np.dtype(np.uint32): g.UNSIGNED_INT, np.dtype(np.uint16): g.UNSIGNED_SHORT}.get(
            data.dtype, g.FLOAT
        )
        acc = g.Accessor(bufferView=len(self.doc.bufferViews) - 1, componentType=component, count=len(data), type=kind)
        if bounds:
            flat = data.reshape(len(data), -1)
            acc.min = [float(x) for x in flat.min(axis=0)]
            acc.max = [float(x) for x in flat.max(axis=0)]
        self.doc.accessors.append(acc)
        return len(self.doc.accessors) - 1

    def material(self, shape: Shape) -> int:
        """Index of the material of ``shape``'s colour: named like its MuJoCo material, else ``rgba<n>``."""
        g = self.g
        colour = tuple(round(float(x), 4) for x in shape.linear_rgba)
        key: tuple[str | float, ...] = (shape.material, *colour)
        if key not in self._materials:
            pbr = g.PbrMetallicRoughness(baseColorFactor=list(colour), metallicFactor=0.0, roughnessFactor=0.8)
            blend = g.BLEND if colour[3] < 1.0 else g.OPAQUE
            name = shape.material or f"rgba{len(self._materials)}"
            self.doc.materials.append(g.Material(name=name, pbrMetallicRoughness=pbr, alphaMode=blend))
            self._materials[key] = len(self.doc.materials) - 1
        return self._materials[key]

    def primitive(self, v: np.ndarray, n: np.ndarray, f: np.ndarray, material: int, **extra: int) -> Any:
        g = self.g
        attributes = g.Attributes(
            POSITION=self.accessor(v.astype(np.float32), g.VEC3, g.ARRAY_BUFFER, bounds=True),
            NORMAL=self.accessor(n.astype(np.float32), g.VEC3, g.ARRAY_BUFFER),
            **extra,
        )
        idx = self.accessor(f.astype(np.uint32).reshape(-1), g.SCALAR, g.ELEMENT_ARRAY_BUFFER)
        return g.Primitive(attributes=attributes, indices=idx, material=material)

    def node(self, **kwargs: Any) -> int:
        self.doc.nodes.append(self.g.Node(**kwargs))
        return len(self.doc.nodes) - 1


def _static_nodes(b: _Builder, model: Any) -> list[int]:
    """One node per static geom: its mesh in the geom's frame (positions and normals; they carry no
    texture, so no UVs), the node at the geom's world pose (y-up)."""
    nodes = []
    for s in static_shapes(model):
        v, n, f = shape_mesh(model, s)
        prim = b.primitive(v, n, f, b.material(s))
        b.doc.meshes.append(b.g.Mesh(name=s.name, primitives=[prim]))
        rotation = quat_mul(Z_UP_TO_Y_UP_QUAT, s.quat)
        nodes.append(
            b.node(
                name=s.name,
                mesh=len(b.doc.meshes) - 1,
                translation=_list(Z_UP_TO_Y_UP @ s.pos),
                rotation=_xyzw(rotation / np.linalg.norm(rotation)),
            )
        )
    return nodes


def _skinned_mesh(b: _Builder, motion: Motion, skeleton: Skeleton) -> int:
    """The merged, skinned mesh of the figure: one primitive per material."""
    g, c = b.g, Z_UP_TO_Y_UP
    groups: dict[int, list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]]] = {}
    for s, v, n, uv, f, bone in figure_parts(motion, skeleton):
        groups.setdefault(b.material(s), []).append((v @ c.T, n @ c.T, uv, f, bone))
    primitives = []
    for material, parts in groups.items():
        offsets = np.cumsum([0] + [len(p[0]) for p in parts[:-1]])
        v = np.concatenate([p[0] for p in parts])
        n = np.concatenate([p[1] for p in parts])
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        uv = np.concatenate([p[2] for p in parts])
        f = np.concatenate([p[3] + o for p, o in zip(parts, offsets, strict=True)])
        joints = np.zeros((len(v), 4), dtype=np.uint16)
        joints[:, 0] = np.concatenate([p[4] for p in parts])
        weights = np.zeros((len(v), 4), dtype=np.float32)
        weights[:, 0] = 1.0
        extra = {
            "TEXCOORD_0": b.accessor(uv.astype(np.float32), g.VEC2, g.ARRAY_BUFFER),
            "JOINTS_0": b.accessor(joints, g.VEC4, g.ARRAY_BUFFER),
            "WEIGHTS_0": b.accessor(weights, g.VEC4, g.ARRAY_BUFFER),
        }
        primitives.append(b.primitive(v, n, f, material, **extra))
    b.doc.meshes.append(g.Mesh(name=MESH_NODE, primitives=primitives))
    return len(b.doc.meshes) - 1


def file_extras(motion: Motion, skeleton: Skeleton, options: ExportOptions) -> dict[str, Any]:
    """What the file says about itself (glTF ``extras`` of the asset and the scene; USD custom data).

    Frame rate and range (frames ``0 .. F-1``, frame ``k`` at ``k / fps`` seconds of the animation,
    trajectory time ``start + k / fps``), the skeleton's naming, rest pose and root bone, and the
    axes and unit.
    """
    return {
        "fps": float(motion.fps),
        "frame_start": 0,
        "frame_end": int(motion.frames - 1),
        "frames": int(motion.frames),
        "trajectory_start_s": float(motion.times_s[0]),
        "trajectory_end_s": float(motion.times_s[-1]),
        "skeleton": skeleton.naming,
        "rest": skeleton.rest,
        "root_motion": skeleton.root_motion,
    }


def contact_extras(motion: Motion, axes: np.ndarray, scale: float = 1.0) -> dict[str, Any] | None:
    """Per frame and effector: the held hold (index and id) and the grip point (in ``axes``, ``scale``)."""
    contacts = motion.contacts
    if contacts is None:
        return None
    points = np.einsum("ij,fej->fei", axes, contacts.grip_point_m) * scale
    return {
        "effectors": list(contacts.effector_names),
        "hold_ids": list(contacts.hold_ids) if contacts.hold_ids is not None else None,
        "holding": contacts.holding.astype(int).tolist(),
        "held_hold": contacts.held_hold.astype(int).tolist(),
        "grip_point": [
            [None if not math.isfinite(float(p[0])) else [round(float(x), 7) for x in p] for p in frame]
            for frame in points
        ],
        "trajectory_sample": contacts.sample.astype(int).tolist(),
    }


def build_gltf(motion: Motion, options: ExportOptions | None = None) -> Any:
    """The ``pygltflib.GLTF2`` document of ``motion`` (binary blob attached)."""
    options = options or ExportOptions()
    b = _Builder()
    g, c = b.g, Z_UP_TO_Y_UP
    skeleton = build_skeleton(motion, options)
    scene_nodes = _static_nodes(b, motion.model)

    offsets = skeleton.rest_offsets_m()
    joint_nodes = [
        b.node(name=bone.name, translation=_list(c @ offsets[j]), children=[]) for j, bone in enumerate(skeleton.bones)
    ]
    for j, bone in enumerate(skeleton.bones):
        if bone.parent >= 0:
            b.doc.nodes[joint_nodes[bone.parent]].children.append(joint_nodes[j])
    for node in joint_nodes:
        if not b.doc.nodes[node].children:
            b.doc.nodes[node].children = None
    ibm = np.zeros((len(skeleton.bones), 4, 4), dtype=np.float32)
    ibm[:] = np.eye(4, dtype=np.float32)
    ibm[:, :3, 3] = -np.array([c @ bone.rest_m for bone in skeleton.bones])
    ibm_acc = b.accessor(np.transpose(ibm, (0, 2, 1)).reshape(-1, 16), g.MAT4)  # glTF matrices are column-major
    rig_node = b.node(name=RIG_NODE, children=[joint_nodes[0]])
    b.doc.skins.append(g.Skin(name=RIG_NODE, inverseBindMatrices=ibm_acc, joints=joint_nodes, skeleton=joint_nodes[0]))
    mesh_node = b.node(name=MESH_NODE, mesh=_skinned_mesh(b, motion, skeleton), skin=0)

    times = (motion.times_s - motion.times_s[0]).astype(np.float32)
    t_acc = b.accessor(times, g.SCALAR, bounds=True)
    samplers: list[Any] = []
    channels: list[Any] = []

    def animate(node: int, path: str, values: np.ndarray, kind: str, interpolation: str) -> None:
        out = b.accessor(values.astype(np.float32), kind)
        samplers.append(g.AnimationSampler(input=t_acc, output=out, interpolation=interpolation))
        channels.append(
            g.AnimationChannel(sampler=len(samplers) - 1, target=g.AnimationChannelTarget(node=node, path=path))
        )

    loc_pos, loc_quat = skeleton.local_poses(motion)
    for j, (moves, turns) in enumerate(skeleton.animated(loc_pos, loc_quat)):
        if moves:
            animate(joint_nodes[j], "translation", loc_pos[:, j] @ c.T, g.VEC3, g.ANIM_LINEAR)
        if turns:
            animate(joint_nodes[j], "rotation", to_y_up_quat(loc_quat[:, j])[:, [1, 2, 3, 0]], g.VEC4, g.ANIM_LINEAR)

    locators = []
    contacts = motion.contacts
    if contacts is not None:
        for e, name in enumerate(contacts.effector_names):
            holding = contacts.holding[:, e]
            where = np.where(holding[:, None], contacts.grip_point_m[:, e], contacts.effector_pos_m[:, e])
            where = np.where(np.isfinite(where), where, contacts.effector_pos_m[:, e])
            extras = {
                "effector": name,
                "holding": holding.astype(int).tolist(),
                "held_hold": contacts.held_hold[:, e].astype(int).tolist(),
            }
            node = b.node(name=f"{name}_grip", translation=_list(c @ where[0]), extras=extras)
            if not holding[0]:
                b.doc.nodes[node].scale = [0.0, 0.0, 0.0]
            locators.append(node)
            animate(node, "translation", where @ c.T, g.VEC3, g.ANIM_STEP)
            animate(node, "scale", np.repeat(holding[:, None].astype(np.float32), 3, axis=1), g.VEC3, g.ANIM_STEP)

    b.doc.animations.append(g.Animation(name="climb", samplers=samplers, channels=channels))
    info = file_extras(motion, skeleton, options)
    b.doc.asset.extras = {**info, "up": "+Y", "front": "+Z", "units": "m"}
    scene_extras: dict[str, Any] = dict(info)
    contact = contact_extras(motion, c)
    if contact is not None:
        scene_extras["contacts"] = contact
    b.doc.scenes.append(
        g.Scene(name="wallclimb", nodes=[*scene_nodes, rig_node, mesh_node, *locators], extras=scene_extras)
    )
    b.doc.scene = 0
    b.doc.buffers.append(g.Buffer(byteLength=len(b.blob)))
    b.doc.set_binary_blob(bytes(b.blob))
    return b.doc


def write_glb(motion: Motion, path: Path, options: ExportOptions) -> Path:
    """Write ``motion`` as a ``.glb`` at ``path`` (atomically; always metres); return ``path``."""
    doc = build_gltf(motion, options)
    write_with_atomic(path, lambda tmp: doc.save_binary(str(tmp)))
    return path
