r"""The export skeleton that BVH, glTF and USD share: bones, their names, rest pose and motion.

A bone follows one body of the figure rigidly. Its *rest* frame is aligned with the world axes
(every bone's rest rotation is the identity, as BVH requires), its head at a point of its body in
the rest pose; at frame :math:`k` the bone turns with its body:

.. math::

    Q_j(t) = q_b(t) \otimes \bar q_b^\text{rest}, \qquad
    P_j(t) = x_b(t) + Q_j(t)\,(P_j^\text{rest} - x_b^\text{rest})

with :math:`(x_b, q_b)` MuJoCo's ``xpos`` / ``xquat`` of body :math:`b` and :math:`(x_b^\text{rest},
q_b^\text{rest})` the same in the rest pose. A bone on a body origin (every body has one) therefore
has its head exactly on ``xpos`` at every frame. Each file writes a bone's pose relative to its
parent bone, :math:`\bar Q_p (P_j - P_p)` and :math:`\bar Q_p Q_j`.

Namings (``--skeleton``):

- ``mjcf``: one bone per body, named like the body (``pelvis``, ``torso``, ``head``, ...).
- ``mixamo``: Mixamo's humanoid names, 22 bones: ``Hips`` (pelvis), ``Spine`` (torso), ``Spine1``,
  ``Spine2`` (fixed on the torso at 1/3 and 2/3 of the way to the neck), ``Neck`` (the head body,
  whose joint is the neck), ``Head`` (fixed on the head at 40 % of the way from the neck joint to
  the top of the head), ``Left/RightShoulder`` (clavicles, fixed on the torso), ``Left/RightArm``,
  ``ForeArm``, ``Hand``, ``Left/RightUpLeg``, ``Leg``, ``Foot`` and ``Left/RightToeBase`` (fixed on
  the foot at the ball, 60 % of the way to the toe). The fixed bones have no joint of their own in
  the model, so their rotation relative to their parent stays the identity.

Rest poses (``--rest``): ``model``, the MJCF's reference pose (arms and legs straight down, facing
+x), or ``tpose``, the same with both shoulders turned so that the arms point straight out
sideways. Either way the rest pose stands with the pelvis above the world origin.

``root_motion`` adds a bone ``root`` on the ground (z = 0) under the hips, parent of the hips,
that carries their horizontal motion (x, y) and no rotation; the hips keep the height and turns.

End Sites (the far ends of leaf bones, which BVH stores): a body's effector site named like it
(a hand's grip point in the palm, a foot's toe), else the farthest point of its geoms along the
direction from its parent joint to its own (for the head: the top of the head).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from wallclimb.errors import ExportError
from wallclimb.outputs.export.geoms import body_shapes, support
from wallclimb.outputs.export.motion import ExportOptions, Motion
from wallclimb.outputs.export.rotations import continuous_quats, quat_between, quat_conj, quat_mul, quat_rotate

ROOT_BONE = "root"
MOVES = 1e-7
"""A local translation or rotation that changes more than this over the frames is animated."""

_Place = Callable[["_Rest"], np.ndarray]


@dataclass(frozen=True)
class Bone:
    """One bone of the export skeleton."""

    name: str
    parent: int
    """Index of the parent bone, -1 for the skeleton's root."""
    body: int
    """Index (into ``Motion.bodies``) of the body the bone follows; -1 for the ground ``root`` bone."""
    rest_m: np.ndarray
    """(3,) head in the rest pose, world (MuJoCo axes, metres)."""
    end_m: np.ndarray | None
    """(3,) a leaf's End Site relative to its head in the rest pose (world axes); ``None`` for others."""


@dataclass(frozen=True)
class Skeleton:
    """Bones (parents before children), the rest pose and how to pose them from a :class:`Motion`."""

    bones: tuple[Bone, ...]
    naming: str
    rest: str
    root_motion: bool
    rest_xpos_m: np.ndarray
    """(B, 3) body origins in the rest pose, in ``Motion.bodies`` order."""
    rest_xquat: np.ndarray
    """(B, 4) body orientations in the rest pose."""

    @property
    def names(self) -> tuple[str, ...]:
        """Bone names."""
        return tuple(b.name for b in self.bones)

    def children(self, i: int) -> list[int]:
        """Indices of the bones whose parent is ``i`` (``-1``: the root)."""
        return [j for j, b in enumerate(self.bones) if b.parent == i]

    def rest_offsets_m(self) -> np.ndarray:
        """(J, 3) each head relative to its parent's head in the rest pose (the root: its head)."""
        return np.array([b.rest_m - (self.bones[b.parent].rest_m if b.parent >= 0 else 0.0) for b in self.bones])

    def world_poses(self, motion: Motion) -> tuple[np.ndarray, np.ndarray]:
        """(F, J, 3) heads and (F, J, 4) rotations of the bones in the world (MuJoCo axes) at every frame."""
        frames = motion.frames
        pos = np.empty((frames, len(self.bones), 3))
        quat = np.empty((frames, len(self.bones), 4))
        for j, bone in enumerate(self.bones):
            if bone.body < 0:  # the ground root under the hips
                hips = next(k for k, b in enumerate(self.bones) if b.parent == j)
                body = self.bones[hips].body
                pos[:, j] = np.concatenate([motion.xpos_m[:, body, :2], np.zeros((frames, 1))], axis=1)
                quat[:, j] = [1.0, 0.0, 0.0, 0.0]
                continue
            q = quat_mul(motion.xquat[:, bone.body], quat_conj(self.rest_xquat[bone.body]))
            quat[:, j] = q / np.linalg.norm(q, axis=-1, keepdims=True)
            lever = np.broadcast_to(bone.rest_m - self.rest_xpos_m[bone.body], (frames, 3))
            pos[:, j] = motion.xpos_m[:, bone.body] + quat_rotate(quat[:, j], lever)
        return pos, quat

    def local_poses(self, motion: Motion) -> tuple[np.ndarray, np.ndarray]:
        """(F, J, 3) translations and (F, J, 4) rotations of each bone relative to its parent bone.

        The root's are its world pose. Quaternions are sign-continuous over frames.
        """
        world_pos, world_quat = self.world_poses(motion)
        pos, quat = world_pos.copy(), world_quat.copy()
        for j, bone in enumerate(self.bones):
            if bone.parent < 0:
                continue
            inv = quat_conj(world_quat[:, bone.parent])
            pos[:, j] = quat_rotate(inv, world_pos[:, j] - world_pos[:, bone.parent])
            quat[:, j] = quat_mul(inv, world_quat[:, j])
        quat /= np.linalg.norm(quat, axis=-1, keepdims=True)
        return pos, continuous_quats(quat)

    def animated(self, local_pos: np.ndarray, local_quat: np.ndarray) -> list[tuple[bool, bool]]:
        """Per bone: does its local translation / rotation change over the frames or differ from the rest?

        The root's translation always counts as animated (it is the climb).
        """
        offsets = self.rest_offsets_m()
        out = []
        for j in range(len(self.bones)):
            moves = j == 0 or float(np.abs(local_pos[:, j] - offsets[j]).max()) > MOVES
            turns = float(np.abs(np.abs(local_quat[:, j, 0]) - 1.0).max()) > MOVES
            out.append((moves, turns))
        return out

    def body_bones(self, body: int) -> list[int]:
        """Bones that follow body ``body`` (an index into ``Motion.bodies``)."""
        return [j for j, b in enumerate(self.bones) if b.body == body]

    def nearest_bone(self, body: int, points_m: np.ndarray) -> np.ndarray:
        """For rest-pose points of body ``body``: the bone of that body whose segment (head to its first
        child's head, or to its End Site) is nearest, an index per point."""
        candidates = self.body_bones(body)
        dist = np.empty((len(points_m), len(candidates)))
        for c, j in enumerate(candidates):
            a = self.bones[j].rest_m
            kids = self.children(j)
            end = (
                self.bones[kids[0]].rest_m
                if kids
                else a + (self.bones[j].end_m if self.bones[j].end_m is not None else 0)
            )
            seg = end - a
            length2 = float(seg @ seg)
            w = np.clip((points_m - a) @ seg / length2, 0.0, 1.0) if length2 > 1e-18 else np.zeros(len(points_m))
            dist[:, c] = np.linalg.norm(points_m - (a + w[:, None] * seg), axis=1)
        return np.asarray(candidates)[np.argmin(dist, axis=1)]


class _Rest:
    """The figure's rest pose: body poses from ``mj_kinematics`` on the rest ``qpos``."""

    def __init__(self, model: Any, bodies: tuple[int, ...], rest: str) -> None:
        self.model = model
        self.bodies = bodies
        data = mujoco.MjData(model)
        qpos = np.array(model.qpos0, dtype=np.float64)
        root = model.body_jntadr[bodies[0]]
        if root >= 0 and int(model.jnt_type[root]) == int(mujoco.mjtJoint.mjJNT_FREE):
            adr = int(model.jnt_qposadr[root])
            qpos[adr : adr + 2] = 0.0  # stand above the world origin, upright
            qpos[adr + 3 : adr + 7] = [1.0, 0.0, 0.0, 0.0]
        if rest == "tpose":
            for side in ("left", "right"):
                self._arm_out(qpos, side)
        data.qpos[:] = qpos
        mujoco.mj_kinematics(model, data)
        index = np.asarray(bodies)
        self.xpos = data.xpos[index].copy()
        self.xquat = data.xquat[index].copy()

    def _arm_out(self, qpos: np.ndarray, side: str) -> None:
        model = self.model
        try:
            arm, forearm = model.body(f"{side}_upper_arm").id, model.body(f"{side}_forearm").id
        except KeyError:
            raise ExportError(
                f"--rest tpose needs the bodies {side}_upper_arm and {side}_forearm of wallclimb's figure; "
                "this model lacks them (use --rest model)"
            ) from None
        joint = int(model.body_jntadr[arm])
        if joint < 0 or int(model.jnt_type[joint]) != int(mujoco.mjtJoint.mjJNT_BALL):
            raise ExportError(f"--rest tpose needs a ball joint at {side}_upper_arm; use --rest model")
        down = np.array(model.body_pos[forearm], dtype=np.float64)  # the upper arm's length, in its frame
        out = np.array([0.0, float(np.sign(model.body_pos[arm][1])), 0.0])  # sideways, in the torso's frame
        adr = int(model.jnt_qposadr[joint])
        qpos[adr : adr + 4] = quat_between(down, out)

    def index(self, name: str) -> int:
        """Index in ``bodies`` of the body called ``name``."""
        return self.bodies.index(self.model.body(name).id)

    def origin(self, name: str) -> np.ndarray:
        return np.array(self.xpos[self.index(name)])

    def point(self, name: str, local: np.ndarray) -> np.ndarray:
        """A point given in body ``name``'s frame, in the world at rest."""
        i = self.index(name)
        return np.array(self.xpos[i] + quat_rotate(self.xquat[i], np.asarray(local, dtype=np.float64)))

    def end_site(self, name: str, parent: str | None) -> np.ndarray:
        """The End Site of body ``name`` at rest (world): its site named like it, else its geoms' far end."""
        model, body = self.model, self.model.body(name).id
        try:
            site = model.site(name).id
        except KeyError:
            site = -1
        if site >= 0 and int(model.site_bodyid[site]) == body:
            return self.point(name, model.site_pos[site])
        shapes = body_shapes(model, body)
        i = self.index(name)
        if parent is None or not shapes:
            return self.origin(name)
        away = self.xpos[i] - self.origin(parent)
        local = quat_rotate(quat_conj(self.xquat[i]), away / np.linalg.norm(away))
        reach = max(support(model, s, local) for s in shapes)
        return self.point(name, local * reach)


def _site_local(model: Any, name: str) -> np.ndarray:
    return np.array(model.site_pos[model.site(name).id], dtype=np.float64)


def _mixamo_table() -> list[tuple[str, str | None, str, _Place | None]]:
    """(bone, parent bone, body, placement or None for the body's origin) of the Mixamo skeleton."""

    def lerp(a: str, b: str, w: float) -> _Place:
        return lambda r: (1.0 - w) * r.origin(a) + w * r.origin(b)

    def clavicle(arm: str) -> _Place:
        return lambda r: r.point("torso", np.array(r.model.body(arm).pos) * [1.0, 0.2, 1.0])

    def head(r: _Rest) -> np.ndarray:
        return r.origin("head") + 0.4 * (r.end_site("head", "torso") - r.origin("head"))

    def ball(foot: str) -> _Place:
        return lambda r: r.point(foot, _site_local(r.model, foot) * [0.6, 1.0, 1.0])

    table: list[tuple[str, str | None, str, _Place | None]] = [
        ("Hips", None, "pelvis", None),
        ("Spine", "Hips", "torso", None),
        ("Spine1", "Spine", "torso", lerp("torso", "head", 1.0 / 3.0)),
        ("Spine2", "Spine1", "torso", lerp("torso", "head", 2.0 / 3.0)),
        ("Neck", "Spine2", "head", None),
        ("Head", "Neck", "head", head),
    ]
    for side, s in (("left", "Left"), ("right", "Right")):
        table += [
            (f"{s}Shoulder", "Spine2", "torso", clavicle(f"{side}_upper_arm")),
            (f"{s}Arm", f"{s}Shoulder", f"{side}_upper_arm", None),
            (f"{s}ForeArm", f"{s}Arm", f"{side}_forearm", None),
            (f"{s}Hand", f"{s}ForeArm", f"{side}_hand", None),
        ]
    for side, s in (("left", "Left"), ("right", "Right")):
        table += [
            (f"{s}UpLeg", "Hips", f"{side}_thigh", None),
            (f"{s}Leg", f"{s}UpLeg", f"{side}_shank", None),
            (f"{s}Foot", f"{s}Leg", f"{side}_foot", None),
            (f"{s}ToeBase", f"{s}Foot", f"{side}_foot", ball(f"{side}_foot")),
        ]
    return table


MIXAMO_BODIES: dict[str, str] = {name: body for name, _, body, place in _mixamo_table() if place is None}
"""Mixamo bone -> the MJCF body whose origin it sits on (the bones with a joint of the model)."""


def build_skeleton(motion: Motion, options: ExportOptions) -> Skeleton:
    """The skeleton of ``motion``'s figure for ``options.skeleton`` / ``rest`` / ``root_motion``.

    Raises:
        ExportError: ``mixamo`` naming or a T-pose on a model without wallclimb's body names.
    """
    model, bodies = motion.model, motion.bodies
    rest = _Rest(model, bodies, options.rest)
    names = motion.names
    rows: list[tuple[str, str | None, str, _Place | None]]
    if options.skeleton == "mixamo":
        missing = sorted({body for _, _, body, _ in _mixamo_table()} - set(names))
        if missing:
            raise ExportError(
                f"--skeleton mixamo needs wallclimb's figure; this model lacks the bodies {', '.join(missing)} "
                "(use --skeleton mjcf)"
            )
        rows = _mixamo_table()
    else:
        rows = []
        for i, name in enumerate(names):
            up = motion.parent_index(i)
            rows.append((name, names[up] if up >= 0 else None, name, None))
    bone_names = [r[0] for r in rows]
    parent_body: dict[str, str | None] = {}
    for i, name in enumerate(names):
        p = motion.parent_index(i)
        parent_body[name] = names[p] if p >= 0 else None
    offset = 1 if options.root_motion else 0
    bones: list[Bone] = []
    if options.root_motion:
        hips = rest.origin(rows[0][2])
        bones.append(Bone(ROOT_BONE, -1, -1, np.array([hips[0], hips[1], 0.0]), None))
    has_child = {parent for _, parent, _, _ in rows if parent is not None}
    for name, parent_name, body, place in rows:
        head = place(rest) if place is not None else rest.origin(body)
        end = None
        if name not in has_child:
            end = rest.end_site(body, parent_body[body]) - head
        parent_index = bone_names.index(parent_name) + offset if parent_name is not None else (0 if offset else -1)
        bones.append(Bone(name, parent_index, rest.index(body), np.asarray(head, dtype=np.float64), end))
    return Skeleton(
        bones=tuple(bones),
        naming=options.skeleton,
        rest=options.rest,
        root_motion=options.root_motion,
        rest_xpos_m=rest.xpos,
        rest_xquat=rest.xquat,
    )
