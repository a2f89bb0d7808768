"""The studio's 3-D scene: the MJCF's own geometry in viser, limbs coloured by state, grip points.

Every geom of the compiled model becomes a viser mesh of its real size and shape (capsules,
ellipsoids, boxes, the wall and the floor) through ``mjviser``, a MuJoCo scene layer for viser, and is
posed from the bodies' ``xpos`` / ``xquat``. The bodies of the four end effectors (hands and feet) are
drawn here instead, one mesh per geom, so that their colour can follow the effector's state (the
video's colours, :mod:`wallclimb.outputs.palette`). A grip point is a small disc-like sphere on the
wall while the effector holds; on a route, a ring in the limb's colour lies on the face around the
hold each limb reaches for, as in the video.

The camera follows the climber: the whole scene is shifted so that the pelvis stays at the origin of
the viewer's orbit (mjviser's body tracking), which every browser tab sees the same way and which
leaves each user free to orbit and zoom.
"""

from __future__ import annotations

import mujoco
import numpy as np
import trimesh
import viser
from mjviser import ViserMujocoScene
from mjviser.conversions import merge_geoms

from wallclimb.model.climber import ClimberModel
from wallclimb.model.figure import state_geoms
from wallclimb.outputs.palette import rgb255, state_rgb
from wallclimb.routes.geometry import WallFrame
from wallclimb.simulation.live_snapshot import LiveSnapshot

_GRIP_RADIUS_M = 0.03
_TARGET_RING_M = (0.09, 0.012)
"""Major and minor radius of the ring drawn around a limb's target hold."""


def _quat_to_mat(quats: np.ndarray) -> np.ndarray:
    out = np.empty((len(quats), 9))
    for i, q in enumerate(quats):
        mujoco.mju_quat2Mat(out[i], q)
    return out.reshape(-1, 3, 3)


class StudioScene:
    """Builds the scene once for a model, then poses it from :class:`LiveSnapshot` objects."""

    def __init__(self, server: viser.ViserServer, model: mujoco.MjModel, wall_angle_deg: float = 0.0) -> None:
        self.server = server
        climber = ClimberModel(model)
        self._root = climber.root_body
        effector_bodies = [int(model.geom_bodyid[e.geom]) for e in climber.effectors]
        shown = _copy_model(model)
        # Each effector's visible geoms (the hand or shoe) are drawn here in its state colour; the rest
        # of its body, if any, stays with mjviser.
        self._effector_geoms = [[int(g) for g in state_geoms(model, e.name)] for e in climber.effectors]
        for geoms in self._effector_geoms:
            shown.geom_rgba[geoms, 3] = 0.0  # mjviser skips these
        self.mj = ViserMujocoScene(server, shown, num_envs=1)
        self._effector_bodies = np.array(effector_bodies)
        n = len(effector_bodies)
        # One batched mesh per distinct limb shape (the two hands share one, the two feet another), so
        # that a frame costs a few messages whatever the number of limbs; colours are per instance.
        self._limbs: list[tuple[viser.BatchedMeshHandle, np.ndarray]] = []
        shapes: list[tuple[np.ndarray, np.ndarray, list[int]]] = []
        for k, geoms in enumerate(self._effector_geoms):
            mesh = merge_geoms(model, geoms)  # in the body's frame
            vertices = np.asarray(mesh.vertices, dtype=np.float32)
            faces = np.asarray(mesh.faces, dtype=np.uint32)
            for v, f, members in shapes:
                if v.shape == vertices.shape and np.allclose(v, vertices, atol=1e-6) and np.array_equal(f, faces):
                    members.append(k)
                    break
            else:
                shapes.append((vertices, faces, [k]))
        for i, (vertices, faces, members) in enumerate(shapes):
            handle = server.scene.add_batched_meshes_simple(
                f"/wallclimb/limbs{i}",
                vertices,
                faces,
                batched_wxyzs=np.tile([1.0, 0.0, 0.0, 0.0], (len(members), 1)),
                batched_positions=np.zeros((len(members), 3)),
                batched_colors=np.full((len(members), 3), 128, dtype=np.uint8),
                lod="off",
            )
            self._limbs.append((handle, np.array(members)))
        sphere: trimesh.Trimesh = trimesh.creation.icosphere(subdivisions=2, radius=_GRIP_RADIUS_M)
        self._grips = server.scene.add_batched_meshes_simple(
            "/wallclimb/grips",
            np.asarray(sphere.vertices, dtype=np.float32),
            np.asarray(sphere.faces, dtype=np.uint32),
            batched_wxyzs=np.tile([1.0, 0.0, 0.0, 0.0], (n, 1)),
            batched_positions=np.zeros((n, 3)),
            batched_scales=np.zeros(n),
            batched_colors=np.full((n, 3), 255, dtype=np.uint8),
            lod="off",
        )
        ring: trimesh.Trimesh = trimesh.creation.torus(*_TARGET_RING_M, major_sections=32, minor_sections=8)
        # The torus lies in its xy plane: turn its axis (z) onto the wall's outward normal.
        wxyz = np.zeros(4)
        mujoco.mju_quatZ2Vec(wxyz, WallFrame(wall_angle_deg).normal)
        self._target_wxyz = wxyz
        self._targets = server.scene.add_batched_meshes_simple(
            "/wallclimb/targets",
            np.asarray(ring.vertices, dtype=np.float32),
            np.asarray(ring.faces, dtype=np.uint32),
            batched_wxyzs=np.tile(wxyz, (n, 1)),
            batched_positions=np.zeros((n, 3)),
            batched_scales=np.zeros(n),
            batched_colors=np.full((n, 3), 255, dtype=np.uint8),
            lod="off",
        )
        self._states: tuple[int, ...] = ()
        self._holding: tuple[bool, ...] = ()
        self._targeted: tuple[bool, ...] = ()
        self._grip_positions = np.zeros((n, 3))
        self._target_positions = np.zeros((n, 3))

    def update(self, snap: LiveSnapshot) -> None:
        """Pose every body from ``snap`` and colour the limbs by state."""
        xmat = _quat_to_mat(snap.xquat)
        # The follow camera is a shift of the whole scene by -pelvis. It is added to every instance
        # position here, as mjviser does for the bodies, and not to a parent frame: viser's clients
        # apply frame poses and instance poses at different moments, which would tear a moving
        # climber apart.
        offset = -snap.xpos[self._root]
        with self.server.atomic():  # one group for mjviser's bodies and the limbs
            self.mj.update_from_arrays(snap.xpos[None], xmat[None])
            recolour = snap.states != self._states
            colours = np.array([rgb255(state_rgb(c)) for c in snap.states], dtype=np.uint8)
            for handle, members in self._limbs:
                bodies = self._effector_bodies[members]
                handle.batched_positions = (snap.xpos[bodies] + offset).astype(np.float32)
                handle.batched_wxyzs = snap.xquat[bodies].astype(np.float32)
                if recolour:
                    handle.batched_colors = colours[members]
            holding = tuple(p is not None for p in snap.grip_points)
            for k, p in enumerate(snap.grip_points):
                if p is not None:
                    self._grip_positions[k] = p
            self._grips.batched_positions = (self._grip_positions + offset).astype(np.float32)
            if holding != self._holding:
                self._grips.batched_scales = np.array(holding, dtype=np.float32)
            if recolour:
                self._grips.batched_colors = colours
            if snap.target_points:  # route mode
                targeted = tuple(p is not None for p in snap.target_points)
                for k, p in enumerate(snap.target_points):
                    if p is not None:
                        self._target_positions[k] = p
                self._targets.batched_positions = (self._target_positions + offset).astype(np.float32)
                if targeted != self._targeted:
                    self._targets.batched_scales = np.array(targeted, dtype=np.float32)
                    self._targeted = targeted
                if recolour:
                    self._targets.batched_colors = colours
            self._states, self._holding = snap.states, holding
        self.server.flush()


def _copy_model(model: mujoco.MjModel) -> mujoco.MjModel:
    """A copy of ``model`` whose colours the scene may change without touching the simulation's."""
    import copy

    return copy.copy(model)
