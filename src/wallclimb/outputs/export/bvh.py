"""BVH (Biovision hierarchy) export: one joint per body of the figure, Euler channels at ``fps``.

Layout of the file::

    HIERARCHY
    ROOT pelvis                     OFFSET 0 0 0, CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
      JOINT torso                   OFFSET = the body's position in its parent (MuJoCo ``body_pos``)
        CHANNELS 3 Zrotation Xrotation Yrotation
        ...  End Site at the far end of each leaf body (hands, feet, head)
    MOTION
    Frames: F
    Frame Time: 1/fps

Axes: BVH is y-up; every vector is written as :math:`C v` with :math:`C` =
:data:`~wallclimb.outputs.export.rotations.Z_UP_TO_Y_UP` (MuJoCo :math:`(x, y, z)` becomes BVH
:math:`(x, z, -y)`), every rotation as :math:`C R C^\\top`. Forward kinematics of the file then gives
:math:`C\\,x_i` for each body origin :math:`x_i` (``data.xpos``):

.. math:: P_i = P_p + R^{bvh}_p\\,\\text{OFFSET}_i, \\qquad R^{bvh}_i = R^{bvh}_p\\, R_z(a_i) R_x(b_i) R_y(c_i)

with :math:`R_z R_x R_y = C (R_p^\\top R_i) C^\\top`, the body's rotation relative to its parent (for a
hinge, a rotation about its own axis; for a ball joint, any rotation). Lengths are multiplied by the
unit scale (1 for metres, 100 for centimetres). A body whose origin moves in its parent's frame
(a slide joint, an off-centre hinge) also gets position channels.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from wallclimb.outputs.atomic import write_text_atomic
from wallclimb.outputs.export.geoms import body_shapes, far_end, largest_shape
from wallclimb.outputs.export.motion import ExportOptions, Motion, local_poses, translating
from wallclimb.outputs.export.rotations import Z_UP_TO_Y_UP, euler_zxy_deg, quat_to_mat

ROTATION_CHANNELS = ("Zrotation", "Xrotation", "Yrotation")
POSITION_CHANNELS = ("Xposition", "Yposition", "Zposition")


def _fmt(v: np.ndarray) -> str:
    return " ".join(f"{x:.6f}" for x in v)


def bvh_text(motion: Motion, options: ExportOptions) -> str:
    """The BVH file's text for ``motion``."""
    model, c, scale = motion.model, Z_UP_TO_Y_UP, options.scale
    loc_pos, loc_quat = local_poses(motion)  # (F, B, 3) metres, (F, B, 4)
    n = len(motion.bodies)
    children: dict[int, list[int]] = {i: [] for i in range(-1, n)}
    for i in range(n):
        children[motion.parent_index(i)].append(i)
    rest = np.array([model.body_pos[b] for b in motion.bodies])
    moves = translating(motion, loc_pos)

    lines = ["HIERARCHY"]

    def joint(i: int, depth: int) -> None:
        pad = "  " * depth
        kind = "ROOT" if depth == 0 else "JOINT"
        offset = np.zeros(3) if i == 0 else c @ rest[i] * scale
        channels = (*POSITION_CHANNELS, *ROTATION_CHANNELS) if moves[i] else ROTATION_CHANNELS
        lines.extend([f"{pad}{kind} {motion.names[i]}", f"{pad}{{", f"{pad}  OFFSET {_fmt(offset)}"])
        lines.append(f"{pad}  CHANNELS {len(channels)} {' '.join(channels)}")
        for child in children[i]:
            joint(child, depth + 1)
        if not children[i]:
            end = _end_site(model, motion.bodies[i], motion.names[i])
            lines.extend([f"{pad}  End Site", f"{pad}  {{", f"{pad}    OFFSET {_fmt(c @ end * scale)}", f"{pad}  }}"])
        lines.append(f"{pad}}}")

    joint(0, 0)
    order = _depth_first(children)
    rot = c @ quat_to_mat(loc_quat) @ c.T  # (F, B, 3, 3) in BVH axes
    euler = euler_zxy_deg(rot)
    euler = np.degrees(np.unwrap(np.radians(euler), axis=0))  # no 360-degree jumps between frames
    lines.extend(["MOTION", f"Frames: {motion.frames}", f"Frame Time: {1.0 / motion.fps:.8f}"])
    pos_bvh = np.einsum("ij,fbj->fbi", c, loc_pos) * scale
    for k in range(motion.frames):
        row: list[np.ndarray] = []
        for i in order:
            if moves[i]:
                row.append(pos_bvh[k, i])
            row.append(euler[k, i])
        lines.append(_fmt(np.concatenate(row)))
    return "\n".join(lines) + "\n"


def _depth_first(children: dict[int, list[int]]) -> list[int]:
    out: list[int] = []
    stack = list(reversed(children[-1]))
    while stack:
        i = stack.pop()
        out.append(i)
        stack.extend(reversed(children[i]))
    return out


def write_bvh(motion: Motion, path: Path, options: ExportOptions) -> Path:
    """Write ``motion`` as a BVH file at ``path`` (atomically); return ``path``."""
    write_text_atomic(path, bvh_text(motion, options))
    return path


def _end_site(model: Any, body: int, name: str) -> np.ndarray:
    """A leaf body's End Site in its frame: its effector site (a hand's grip point, a foot's toe) when it
    has one named like the body, else the far end of its largest geom (the head)."""
    try:
        site = model.site(name).id
    except KeyError:
        site = -1
    if site >= 0 and int(model.site_bodyid[site]) == body:
        return np.array(model.site_pos[site], dtype=np.float64)
    shape = largest_shape(body_shapes(model, body))
    return far_end(shape) if shape is not None else np.zeros(3)
