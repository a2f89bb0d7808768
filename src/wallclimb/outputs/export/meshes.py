r"""Triangle meshes of geom shapes, in the geom's own frame (metres), through ``trimesh.creation``.

A capsule of MuJoCo size :math:`(r, h)` is a cylinder of half-length :math:`h` along the geom's z
axis capped by two hemispheres of radius :math:`r`; an ellipsoid of size :math:`(a, b, c)` is the
unit sphere scaled by :math:`\operatorname{diag}(a, b, c)`; a box's size is its half-extents.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from wallclimb.outputs.export.geoms import Shape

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
    import trimesh

    r = shape.size
    smooth = True
    if shape.kind == "sphere":
        mesh = trimesh.creation.uv_sphere(radius=r[0], count=[SEGMENTS, SEGMENTS])
    elif shape.kind == "ellipsoid":
        mesh = trimesh.creation.uv_sphere(radius=1.0, count=[SEGMENTS, SEGMENTS])
        mesh.apply_scale(r[:3])
    elif shape.kind == "capsule":
        mesh = trimesh.creation.capsule(height=2.0 * r[1], radius=r[0], count=[SEGMENTS, SEGMENTS])
    elif shape.kind == "cylinder":
        mesh = trimesh.creation.cylinder(radius=r[0], height=2.0 * r[1], sections=SEGMENTS)
        smooth = False
    elif shape.kind == "box":
        mesh = trimesh.creation.box(extents=2.0 * r[:3])
        smooth = False
    else:
        vertices, faces = shape.mesh_arrays(model)
        mesh = trimesh.Trimesh(vertices=vertices, faces=faces, process=False)
        smooth = False
    if smooth:
        v = np.asarray(mesh.vertices, dtype=np.float64)
        if shape.kind == "ellipsoid":
            n = v / r[:3] ** 2
        elif shape.kind == "capsule":
            n = v - np.outer(np.clip(v[:, 2], -r[1], r[1]), [0.0, 0.0, 1.0])
        else:
            n = v
        return v, n / np.linalg.norm(n, axis=1, keepdims=True), np.asarray(mesh.faces)
    tris = np.asarray(mesh.faces)
    vertices = np.asarray(mesh.vertices)[tris.reshape(-1)]
    normals = np.repeat(np.asarray(mesh.face_normals), 3, axis=0)
    return vertices, normals, np.arange(len(vertices)).reshape(-1, 3)
