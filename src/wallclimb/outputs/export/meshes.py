r"""Triangle meshes of geom shapes, in the geom's own frame (metres), through ``trimesh.creation``.

A capsule of MuJoCo size :math:`(r, h)` is a cylinder of half-length :math:`h` along the geom's z
axis capped by two hemispheres of radius :math:`r`; an ellipsoid of size :math:`(a, b, c)` is the
unit sphere scaled by :math:`\operatorname{diag}(a, b, c)`; a box's size is its half-extents.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from wallclimb.outputs.export.geoms import Shape, body_shapes
from wallclimb.outputs.export.rotations import quat_to_mat

if TYPE_CHECKING:
    from wallclimb.outputs.export.motion import Motion
    from wallclimb.outputs.export.skeleton import Skeleton

SEGMENTS = 16
"""Segments around a round shape (and rings from pole to pole)."""


def shape_mesh(model: Any, shape: Shape) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    r"""Vertices ``(V, 3)``, normals ``(V, 3)`` and triangles ``(T, 3)`` of ``shape`` in its own frame.

    Round shapes get their exact surface normals: :math:`v / r` on a sphere,
    :math:`\operatorname{diag}(a, b, c)^{-2} v` normalised on an ellipsoid, and on a capsule the
    direction from the nearest point of its axis segment, :math:`v - \operatorname{clip}(v_z, -h, h)\,e_z`.
    Boxes, cylinders and meshes get one normal per face (their vertices are split per face so that
    edges stay sharp).
    """
    if shape.kind == "plane":  # a square of the plane's half-sizes, facing +z
        a, b = shape.size[:2]
        quad = np.array([[-a, -b, 0.0], [a, -b, 0.0], [a, b, 0.0], [-a, b, 0.0]])
        return quad, np.tile([0.0, 0.0, 1.0], (4, 1)), np.array([[0, 1, 2], [0, 2, 3]])
    if shape.kind == "mesh":  # the model's own triangles, one normal per face
        vertices, faces = shape.mesh_arrays(model)
        return _flat(vertices, faces)
    import trimesh

    r = shape.size
    if shape.kind in ("sphere", "ellipsoid", "capsule"):
        if shape.kind == "capsule":
            mesh = trimesh.creation.capsule(height=2.0 * r[1], radius=r[0], count=[SEGMENTS, SEGMENTS])
        else:
            mesh = trimesh.creation.uv_sphere(radius=1.0, count=[SEGMENTS, SEGMENTS])
            mesh.apply_scale(r[0] if shape.kind == "sphere" else r[:3])
        v = np.asarray(mesh.vertices, dtype=np.float64)
        if shape.kind == "ellipsoid":
            n = v / r[:3] ** 2
        elif shape.kind == "capsule":
            n = v - np.outer(np.clip(v[:, 2], -r[1], r[1]), [0.0, 0.0, 1.0])
        else:
            n = v
        return v, n / np.linalg.norm(n, axis=1, keepdims=True), np.asarray(mesh.faces)
    if shape.kind == "cylinder":
        mesh = trimesh.creation.cylinder(radius=r[0], height=2.0 * r[1], sections=SEGMENTS)
    else:
        mesh = trimesh.creation.box(extents=2.0 * r[:3])
    return _flat(np.asarray(mesh.vertices, dtype=np.float64), np.asarray(mesh.faces))


def _flat(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Split vertices per triangle and give each the triangle's normal (sharp edges)."""
    v = vertices[faces.reshape(-1)]
    tri = v.reshape(-1, 3, 3)
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
    return v, np.repeat(n, 3, axis=0), np.arange(len(v)).reshape(-1, 3)


def spherical_uv(vertices: np.ndarray) -> np.ndarray:
    r"""Texture coordinates ``(V, 2)`` of vertices in their geom's frame, a spherical projection about its centre.

    :math:`u = \tfrac12 + \operatorname{atan2}(y, x) / 2\pi`, :math:`v = \tfrac12 - \operatorname{asin}(z /
    \lVert x \rVert) / \pi` (glTF's :math:`v` runs downwards), so every vertex has UVs in [0, 1] that an
    artist can paint on or re-unwrap; the vertex at the centre gets (0.5, 0.5).
    """
    radius = np.linalg.norm(vertices, axis=1)
    safe = np.maximum(radius, 1e-12)
    u = 0.5 + np.arctan2(vertices[:, 1], vertices[:, 0]) / (2.0 * np.pi)
    v = 0.5 - np.arcsin(np.clip(vertices[:, 2] / safe, -1.0, 1.0)) / np.pi
    return np.stack([u, v], axis=1)


def figure_parts(
    motion: Motion, skeleton: Skeleton
) -> list[tuple[Shape, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
    """The figure's visible geoms as one mesh each, in the skeleton's rest (bind) pose, world (MuJoCo axes).

    Per shape: ``(shape, vertices (V, 3), normals (V, 3), uvs (V, 2), triangles (T, 3), bone (V,))``;
    ``bone`` is the index of the skeleton bone each vertex is bound to (rigidly, weight 1): the bone
    of the geom's body whose segment is nearest (:meth:`Skeleton.nearest_bone`).
    """
    model = motion.model
    parts = []
    for i, body in enumerate(motion.bodies):
        rest_r = quat_to_mat(skeleton.rest_xquat[i])
        for s in body_shapes(model, body):
            v, n, f = shape_mesh(model, s)
            uv = spherical_uv(v)
            r = rest_r @ quat_to_mat(s.quat)
            world_v = v @ r.T + (rest_r @ s.pos + skeleton.rest_xpos_m[i])
            parts.append((s, world_v, n @ r.T, uv, f, skeleton.nearest_bone(i, world_v)))
    return parts
