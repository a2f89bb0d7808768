"""The studio's 3-D scene: the MJCF's own geometry in viser, limbs coloured by state, grip points.

Every geom of the compiled model becomes a viser mesh of its real size and shape (capsules,
ellipsoids, boxes, the wall and the floor) through ``mjviser``, a MuJoCo scene layer for viser, and is
posed from the bodies' ``xpos`` / ``xquat``. The bodies of the four end effectors (hands and feet) are
drawn here instead, one mesh per geom, so that their colour can follow the effector's state (the
video's colours, :mod:`wallclimb.outputs.palette`). A grip point is a small disc-like sphere on the
wall while the effector holds.

The camera follows the climber: the whole scene is shifted so that the pelvis stays at the origin of
the viewer's orbit (mjviser's body tracking), which every browser tab sees the same way and which
leaves each user free to orbit and zoom.
"""

from __future__ import annotations

import mujoco
import numpy as np
import viser
from mjviser import ViserMujocoScene
from mjviser.conversions import create_primitive_mesh

from wallclimb.model.climber import ClimberModel
from wallclimb.outputs.palette import rgb255, state_rgb
from wallclimb.simulation.live import LiveSnapshot

_GRIP_RADIUS_M = 0.03
_VISIBLE_GROUPS = 3  # geom groups 0-2 are drawn (mjviser's default), as in MuJoCo's viewer


def _quat_to_mat(quats: np.ndarray) -> np.ndarray:
    out = np.empty((len(quats), 9))
    for i, q in enumerate(quats):
        mujoco.mju_quat2Mat(out[i], q)
    return out.reshape(-1, 3, 3)


class StudioScene:
    """Builds the scene once for a model, then poses it from :class:`LiveSnapshot` objects."""

    def __init__(self, server: viser.ViserServer, model: mujoco.MjModel) -> None:
        self.server = server
        climber = ClimberModel(model)
        self._root = climber.root_body
        effector_bodies = [int(model.geom_bodyid[e.geom]) for e in climber.effectors]
        shown = _copy_model(model)
        self._effector_geoms: list[list[int]] = []
        for body in effector_bodies:
            geoms = [
                g
                for g in range(model.ngeom)
                if model.geom_bodyid[g] == body and model.geom_rgba[g, 3] > 0 and model.geom_group[g] < _VISIBLE_GROUPS
            ]
            self._effector_geoms.append(geoms)
            shown.geom_rgba[geoms, 3] = 0.0  # mjviser skips these; they are drawn below in state colours
        self.mj = ViserMujocoScene(server, shown, num_envs=1)
        self._overlay = server.scene.add_frame("/wallclimb", show_axes=False)
        self._effector_bodies = effector_bodies
        self._limb_frames = [
            server.scene.add_frame(f"/wallclimb/limb{k}", show_axes=False) for k in range(len(effector_bodies))
        ]
        self._limb_meshes: list[list[viser.MeshHandle]] = []
        self._colours: list[tuple[int, int, int] | None] = [None] * len(effector_bodies)
        for k, geoms in enumerate(self._effector_geoms):
            handles = []
            for g in geoms:
                mesh = create_primitive_mesh(model, g)
                local = np.eye(4)
                rot = np.empty(9)
                mujoco.mju_quat2Mat(rot, model.geom_quat[g])
                local[:3, :3] = rot.reshape(3, 3)
                local[:3, 3] = model.geom_pos[g]
                mesh.apply_transform(local)
                handles.append(
                    server.scene.add_mesh_simple(
                        f"/wallclimb/limb{k}/geom{g}",
                        np.asarray(mesh.vertices, dtype=np.float32),
                        np.asarray(mesh.faces, dtype=np.uint32),
                        color=(128, 128, 128),
                    )
                )
            self._limb_meshes.append(handles)
        self._grips = [
            server.scene.add_icosphere(
                f"/wallclimb/grip{k}", radius=_GRIP_RADIUS_M, color=(255, 255, 255), visible=False
            )
            for k in range(len(effector_bodies))
        ]
        self._grip_colours: list[tuple[int, int, int] | None] = [None] * len(effector_bodies)

    def update(self, snap: LiveSnapshot) -> None:
        """Pose every body from ``snap`` and colour the limbs by state."""
        xmat = _quat_to_mat(snap.xquat)
        self.mj.update_from_arrays(snap.xpos[None], xmat[None])
        offset = -snap.xpos[self._root]
        with self.server.atomic():
            self._overlay.position = offset
            for k, body in enumerate(self._effector_bodies):
                frame = self._limb_frames[k]
                frame.position = snap.xpos[body]
                frame.wxyz = snap.xquat[body]
                colour = rgb255(state_rgb(snap.states[k]))
                if colour != self._colours[k]:
                    self._colours[k] = colour
                    for h in self._limb_meshes[k]:
                        h.color = colour
                grip = snap.grip_points[k]
                handle = self._grips[k]
                if grip is None:
                    if handle.visible:
                        handle.visible = False
                else:
                    handle.position = grip
                    if not handle.visible:
                        handle.visible = True
                    if colour != self._grip_colours[k]:
                        self._grip_colours[k] = colour
                        handle.color = colour
        self.server.flush()


def _copy_model(model: mujoco.MjModel) -> mujoco.MjModel:
    """A copy of ``model`` whose colours the scene may change without touching the simulation's."""
    import copy

    return copy.copy(model)
