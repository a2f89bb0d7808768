"""glTF 2.0 binary (``.glb``) export through ``pygltflib``: the scene as meshes, the climber animated.

Node tree::

    wallclimb           rotation C (z-up to glTF's y-up, -90 degrees about x)
      scene             the static geoms, one node each (wall, metre marks, holds), posed in the world
      pelvis            animated translation + rotation (its world pose in MuJoCo's axes)
        torso           animated rotation (translation too, where the body's origin moves in its parent)
          ...           one node per body; its mesh has one primitive per geom, in the body's frame

The node of body :math:`i` carries :math:`(p^\\text{loc}_i, q^\\text{loc}_i)` of
:func:`~wallclimb.outputs.export.motion.local_poses`, so glTF's node transforms compose to
:math:`M_i = C \\cdot [R(x\\text{quat}_i) \\mid x\\text{pos}_i]`, the body's MuJoCo pose seen in y-up
axes. Animation samplers are ``LINEAR`` (glTF slerps rotations) with one key per exported frame at
:math:`t_k - t_\\text{start}` seconds. Materials are unlit-looking PBR (metallic 0, roughness 0.8) with
the geoms' colours (converted to linear light, as glTF specifies). glTF lengths are metres by specification.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from wallclimb.outputs.atomic import write_with_atomic
from wallclimb.outputs.export.geoms import Shape, body_shapes, static_shapes
from wallclimb.outputs.export.meshes import shape_mesh
from wallclimb.outputs.export.motion import ExportOptions, Motion, local_poses, translating
from wallclimb.outputs.export.rotations import Z_UP_TO_Y_UP_QUAT, quat_to_mat


def _xyzw(q: np.ndarray) -> list[float]:
    return [float(q[1]), float(q[2]), float(q[3]), float(q[0])]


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
        component = g.UNSIGNED_INT if data.dtype == np.uint32 else g.FLOAT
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

    def mesh(self, model: Any, name: str, shapes: list[Shape], in_body_frame: bool) -> int | None:
        """A mesh with one primitive per shape (vertices moved into the body frame if ``in_body_frame``)."""
        g = self.g
        primitives = []
        for s in shapes:
            v, n, f = shape_mesh(model, s)
            if in_body_frame:
                r = quat_to_mat(s.quat)
                v, n = v @ r.T + s.pos, n @ r.T
            pos = self.accessor(v.astype(np.float32), g.VEC3, g.ARRAY_BUFFER, bounds=True)
            nrm = self.accessor(n.astype(np.float32), g.VEC3, g.ARRAY_BUFFER)
            idx = self.accessor(f.astype(np.uint32).reshape(-1), g.SCALAR, g.ELEMENT_ARRAY_BUFFER)
            primitives.append(
                g.Primitive(
                    attributes=g.Attributes(POSITION=pos, NORMAL=nrm),
                    indices=idx,
                    material=self.material(s),
                )
            )
        if not primitives:
            return None
        self.doc.meshes.append(g.Mesh(name=name, primitives=primitives))
        return len(self.doc.meshes) - 1

    def node(self, **kwargs: Any) -> int:
        self.doc.nodes.append(self.g.Node(**kwargs))
        return len(self.doc.nodes) - 1


def build_gltf(motion: Motion) -> Any:
    """The ``pygltflib.GLTF2`` document of ``motion`` (binary blob attached)."""
    b = _Builder()
    g, model = b.g, motion.model
    root = b.node(name="wallclimb", rotation=_xyzw(Z_UP_TO_Y_UP_QUAT), children=[])
    scene_children = []
    for s in static_shapes(model):
        mesh = b.mesh(model, s.name, [s], in_body_frame=False)
        scene_children.append(
            b.node(name=s.name, mesh=mesh, translation=[float(x) for x in s.pos], rotation=_xyzw(s.quat))
        )
    scene_node = b.node(name="scene", children=scene_children)
    loc_pos, loc_quat = local_poses(motion)
    body_nodes: list[int] = []
    for i, body in enumerate(motion.bodies):
        mesh = b.mesh(model, motion.names[i], body_shapes(model, body), in_body_frame=True)
        node = b.node(
            name=motion.names[i],
            mesh=mesh,
            translation=[float(x) for x in loc_pos[0, i]],
            rotation=_xyzw(loc_quat[0, i]),
            children=[],
        )
        body_nodes.append(node)
        parent = motion.parent_index(i)
        (b.doc.nodes[body_nodes[parent]] if parent >= 0 else b.doc.nodes[root]).children.append(node)
    b.doc.nodes[root].children.insert(0, scene_node)

    times = (motion.times_s - motion.times_s[0]).astype(np.float32)
    t_acc = b.accessor(times, g.SCALAR, bounds=True)
    samplers, channels = [], []
    moves = translating(motion, loc_pos)
    for i, node in enumerate(body_nodes):
        targets = [("rotation", loc_quat[:, i][:, [1, 2, 3, 0]], g.VEC4)]
        if moves[i]:
            targets.insert(0, ("translation", loc_pos[:, i], g.VEC3))
        for path, values, kind in targets:
            out = b.accessor(values.astype(np.float32), kind)
            samplers.append(g.AnimationSampler(input=t_acc, output=out, interpolation=g.ANIM_LINEAR))
            channels.append(
                g.AnimationChannel(sampler=len(samplers) - 1, target=g.AnimationChannelTarget(node=node, path=path))
            )
    b.doc.animations.append(g.Animation(name="climb", samplers=samplers, channels=channels))
    b.doc.scenes.append(g.Scene(name="wallclimb", nodes=[root]))
    b.doc.scene = 0
    b.doc.buffers.append(g.Buffer(byteLength=len(b.blob)))
    b.doc.set_binary_blob(bytes(b.blob))
    return b.doc


def write_glb(motion: Motion, path: Path, options: ExportOptions) -> Path:
    """Write ``motion`` as a ``.glb`` at ``path`` (atomically; always metres); return ``path``."""
    doc = build_gltf(motion)
    write_with_atomic(path, lambda tmp: doc.save_binary(str(tmp)))
    return path
