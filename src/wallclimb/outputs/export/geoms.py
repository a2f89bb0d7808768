"""The model's geoms as exportable shapes: which ones, their pose in their body, size and colour.

Two groups are exported. The *figure*: every visible geom of the articulated bodies (capsules,
spheres, ellipsoids, boxes, cylinders, meshes), attached to its body. The *static scene*: every
visible geom of the world and of bodies welded to it (the wall, the metre marks, the holds of a
route when the scene has them, and the floor: a plane, exported as a finite square of
:data:`FLOOR_HALF_SIZE_M` where MuJoCo's is infinite). A geom is visible
when its group is one MuJoCo's viewer shows by default (0-2).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from wallclimb.outputs.export.rotations import quat_to_mat

VISIBLE_GROUPS = (0, 1, 2)
FLOOR_HALF_SIZE_M = 5.0
"""Half-size of an infinite plane (MuJoCo size 0) when exported as a mesh."""
_TYPES = {
    int(mujoco.mjtGeom.mjGEOM_PLANE): "plane",
    int(mujoco.mjtGeom.mjGEOM_SPHERE): "sphere",
    int(mujoco.mjtGeom.mjGEOM_CAPSULE): "capsule",
    int(mujoco.mjtGeom.mjGEOM_ELLIPSOID): "ellipsoid",
    int(mujoco.mjtGeom.mjGEOM_CYLINDER): "cylinder",
    int(mujoco.mjtGeom.mjGEOM_BOX): "box",
    int(mujoco.mjtGeom.mjGEOM_MESH): "mesh",
}


@dataclass(frozen=True)
class Shape:
    """One geom, in its body's frame (metres)."""

    geom_id: int
    name: str
    """The geom's name, or ``geom<id>`` when it has none."""
    body_id: int
    kind: str
    """``sphere``, ``capsule``, ``ellipsoid``, ``cylinder``, ``box``, ``mesh`` or ``plane``."""
    size: np.ndarray
    """MuJoCo ``geom_size``: radius (sphere), radius and half-length (capsule, cylinder), half-extents."""
    pos: np.ndarray
    """Position in the body frame."""
    quat: np.ndarray
    """Orientation in the body frame (w, x, y, z)."""
    material: str
    """Name of the geom's MuJoCo material, or ``""``."""
    rgba: np.ndarray
    """Colour as MuJoCo draws it (display values 0-1, which OpenGL shows without conversion: sRGB)."""

    @property
    def linear_rgba(self) -> np.ndarray:
        r"""The colour in linear light, as glTF's ``baseColorFactor`` and USD's ``displayColor`` expect.

        The sRGB transfer function inverted per channel: :math:`c_\text{lin} = c / 12.92` for
        :math:`c \le 0.04045`, else :math:`((c + 0.055) / 1.055)^{2.4}`; alpha unchanged.
        """
        c = np.clip(self.rgba[:3], 0.0, 1.0)
        lin = np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)
        return np.append(lin, self.rgba[3])

    def mesh_arrays(self, model: Any) -> tuple[np.ndarray, np.ndarray]:
        """Vertices ``(V, 3)`` in the geom's own frame and triangles ``(T, 3)`` of a mesh geom."""
        mesh = int(model.geom_dataid[self.geom_id])
        va, vn = int(model.mesh_vertadr[mesh]), int(model.mesh_vertnum[mesh])
        fa, fn = int(model.mesh_faceadr[mesh]), int(model.mesh_facenum[mesh])
        return np.array(model.mesh_vert[va : va + vn], dtype=np.float64), np.array(model.mesh_face[fa : fa + fn])


def geom_rgba(model: Any, g: int) -> np.ndarray:
    """Colour MuJoCo draws geom ``g`` with: the material's (times its texture's mean colour) or the geom's."""
    mat = int(model.geom_matid[g])
    if mat < 0:
        return np.array(model.geom_rgba[g], dtype=np.float64)
    rgba = np.array(model.mat_rgba[mat], dtype=np.float64)
    tex = int(model.mat_texid[mat, int(mujoco.mjtTextureRole.mjTEXROLE_RGB)])
    if tex >= 0:
        adr = int(model.tex_adr[tex])
        n = int(model.tex_width[tex] * model.tex_height[tex])
        ch = int(model.tex_nchannel[tex])
        texels = np.asarray(model.tex_data[adr : adr + n * ch], dtype=np.float64).reshape(n, ch)
        rgba[:3] *= texels[:, :3].mean(axis=0) / 255.0
    return rgba


def _shape(model: Any, g: int) -> Shape:
    size = np.array(model.geom_size[g], dtype=np.float64)
    if int(model.geom_type[g]) == int(mujoco.mjtGeom.mjGEOM_PLANE):
        size[:2] = np.where(size[:2] > 0, size[:2], FLOOR_HALF_SIZE_M)
    return Shape(
        geom_id=g,
        name=model.geom(g).name or f"geom{g}",
        body_id=int(model.geom_bodyid[g]),
        kind=_TYPES[int(model.geom_type[g])],
        size=size,
        pos=np.array(model.geom_pos[g], dtype=np.float64),
        quat=np.array(model.geom_quat[g], dtype=np.float64),
        material=model.material(int(model.geom_matid[g])).name if model.geom_matid[g] >= 0 else "",
        rgba=geom_rgba(model, g),
    )


def _exportable(model: Any, g: int) -> bool:
    return int(model.geom_type[g]) in _TYPES and int(model.geom_group[g]) in VISIBLE_GROUPS


def body_shapes(model: Any, body: int) -> list[Shape]:
    """The exportable geoms attached to ``body``."""
    return [_shape(model, g) for g in range(model.ngeom) if model.geom_bodyid[g] == body and _exportable(model, g)]


def static_shapes(model: Any) -> list[Shape]:
    """Geoms of the world and of bodies welded to it (not mocap bodies), planes included.

    Their pose is returned in the world frame (the body's fixed pose composed with the geom's).
    """
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    out = []
    for g in range(model.ngeom):
        b = int(model.geom_bodyid[g])
        if model.body_weldid[b] != 0 or model.body_mocapid[b] >= 0 or not _exportable(model, g):
            continue
        s = _shape(model, g)
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, data.geom_xmat[g])
        out.append(dataclasses.replace(s, body_id=0, pos=np.array(data.geom_xpos[g]), quat=quat))
    return out


def largest_shape(shapes: list[Shape]) -> Shape | None:
    """The shape of largest bounding volume (``None`` for no shapes)."""

    def volume(s: Shape) -> float:
        r = s.size
        if s.kind in ("sphere",):
            return float(r[0] ** 3)
        if s.kind in ("capsule", "cylinder"):
            return float(r[0] ** 2 * (r[1] + r[0]))
        return float(np.prod(r))

    return max(shapes, key=volume, default=None)


def far_end(shape: Shape) -> np.ndarray:
    """The point of ``shape`` (in its body's frame) farthest along its long axis from the body origin.

    For a capsule or cylinder: the end cap's tip on the side away from the body origin; for a sphere:
    its surface point away from the origin; otherwise the geom's centre. Used as BVH ``End Site``.
    """
    axis = quat_to_mat(shape.quat)[:, 2]
    if shape.kind in ("capsule", "cylinder"):
        reach = shape.size[1] + (shape.size[0] if shape.kind == "capsule" else 0.0)
        ends = [shape.pos + axis * reach, shape.pos - axis * reach]
        return max(ends, key=lambda p: float(np.linalg.norm(p)))
    if shape.kind == "sphere":
        d = np.linalg.norm(shape.pos)
        direction = shape.pos / d if d > 1e-9 else np.array([0.0, 0.0, 1.0])
        return shape.pos + direction * shape.size[0]
    return shape.pos.copy()


def support(model: Any, shape: Shape, direction: np.ndarray) -> float:
    r"""How far ``shape`` reaches along unit ``direction`` (body frame): :math:`\max_{x \in S} d \cdot x`.

    Exact for every shape: a sphere :math:`d \cdot p + r`; an ellipsoid :math:`d \cdot p + \lVert
    \operatorname{diag}(s) R^\top d \rVert`; a box :math:`d \cdot p + \sum_i s_i |R_i \cdot d|`; a capsule
    :math:`d \cdot p + h |a \cdot d| + r`; a cylinder :math:`d \cdot p + h |a \cdot d| + r \sqrt{1 - (a
    \cdot d)^2}` (:math:`a` its axis); a mesh its farthest vertex.
    """
    d = np.asarray(direction, dtype=np.float64)
    r = quat_to_mat(shape.quat)
    base = float(d @ shape.pos)
    local = r.T @ d
    s = shape.size
    if shape.kind == "sphere":
        return base + float(s[0])
    if shape.kind == "ellipsoid":
        return base + float(np.linalg.norm(s[:3] * local))
    if shape.kind in ("box", "plane"):
        return base + float(np.sum(np.abs(local[:3]) * np.append(s[:2], s[2] if shape.kind == "box" else 0.0)))
    if shape.kind == "capsule":
        return base + float(s[1] * abs(local[2]) + s[0])
    if shape.kind == "cylinder":
        return base + float(s[1] * abs(local[2]) + s[0] * np.sqrt(max(0.0, 1.0 - local[2] ** 2)))
    vertices, _ = shape.mesh_arrays(model)
    return base + float((vertices @ local).max())
