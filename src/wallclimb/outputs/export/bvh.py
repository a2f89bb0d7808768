"""BVH (Biovision hierarchy) export: the export skeleton (:mod:`.skeleton`) and Euler channels at ``fps``.

Layout of the file::

    HIERARCHY
    ROOT pelvis | Hips | root       OFFSET 0 0 0, CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
      JOINT ...                     OFFSET = the bone's head relative to its parent's in the rest pose
        CHANNELS 3 Zrotation Xrotation Yrotation
        ...  End Site at the far end of each leaf bone (hands, toes, the top of the head)
    MOTION
    Frames: F
    Frame Time: 1/fps

Axes: BVH is y-up; every vector is written as :math:`C v` with :math:`C` =
:data:`~wallclimb.outputs.export.rotations.Z_UP_TO_Y_UP` (MuJoCo :math:`(x, y, z)` becomes BVH
:math:`(y, z, x)`: up +Y, the climber facing +Z), every rotation as :math:`C R C^\\top`. The rest pose
(all channels zero) is the skeleton's rest pose (``--rest model`` or ``tpose``), whose bone frames
are the world axes; forward kinematics of the file then gives :math:`C P_j` for each bone head
:math:`P_j` (a body's ``xpos`` for a bone on a body origin):

.. math:: P_j = P_p + R^{bvh}_p\\,\\text{OFFSET}_j, \\qquad R^{bvh}_j = R^{bvh}_p\\, R_z(a_j) R_x(b_j) R_y(c_j)

with :math:`R_z R_x R_y = C (\\bar Q_p Q_j) C^\\top`, the bone's rotation relative to its parent. Lengths
are multiplied by the unit scale (1 for metres, 100 for centimetres). A bone whose head moves in its
parent's frame (the hips under a ``root`` bone, a slide joint) also gets position channels.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from wallclimb.outputs.atomic import write_text_atomic
from wallclimb.outputs.export.motion import ExportOptions, Motion
from wallclimb.outputs.export.rotations import Z_UP_TO_Y_UP, euler_zxy_deg, quat_to_mat
from wallclimb.outputs.export.skeleton import build_skeleton

ROTATION_CHANNELS = ("Zrotation", "Xrotation", "Yrotation")
POSITION_CHANNELS = ("Xposition", "Yposition", "Zposition")


def _fmt(v: np.ndarray) -> str:
    return " ".join(f"{x:.6f}" for x in v)


def bvh_text(motion: Motion, options: ExportOptions) -> str:
    """The BVH file's text for ``motion``."""
    c, scale = Z_UP_TO_Y_UP, options.scale
    skeleton = build_skeleton(motion, options)
    loc_pos, loc_quat = skeleton.local_poses(motion)  # (F, J, 3) metres, (F, J, 4)
    offsets = skeleton.rest_offsets_m()
    moves = [m for m, _ in skeleton.animated(loc_pos, loc_quat)]
    names = skeleton.names

    lines = ["HIERARCHY"]
    order: list[int] = []

    def joint(i: int, depth: int) -> None:
        order.append(i)
        pad = "  " * depth
        kind = "ROOT" if depth == 0 else "JOINT"
        offset = np.zeros(3) if depth == 0 else c @ offsets[i] * scale
        channels = (*POSITION_CHANNELS, *ROTATION_CHANNELS) if moves[i] else ROTATION_CHANNELS
        lines.extend([f"{pad}{kind} {names[i]}", f"{pad}{{", f"{pad}  OFFSET {_fmt(offset)}"])
        lines.append(f"{pad}  CHANNELS {len(channels)} {' '.join(channels)}")
        kids = skeleton.children(i)
        for child in kids:
            joint(child, depth + 1)
        end = skeleton.bones[i].end_m
        if not kids:
            tip = c @ (end if end is not None else np.zeros(3)) * scale
            lines.extend([f"{pad}  End Site", f"{pad}  {{", f"{pad}    OFFSET {_fmt(tip)}", f"{pad}  }}"])
        lines.append(f"{pad}}}")

    joint(0, 0)
    rot = c @ quat_to_mat(loc_quat) @ c.T  # (F, J, 3, 3) in BVH axes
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


def write_bvh(motion: Motion, path: Path, options: ExportOptions) -> Path:
    """Write ``motion`` as a BVH file at ``path`` (atomically); return ``path``."""
    write_text_atomic(path, bvh_text(motion, options))
    return path
