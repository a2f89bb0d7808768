"""The studio's 3-D scene: the MJCF's own geometry in viser, a readable wall, grips, forces and drags.

Every geom of the compiled model becomes a viser mesh of its real size and shape (capsules,
ellipsoids, boxes, the floor) through ``mjviser``, a MuJoCo scene layer for viser, and is posed from
the bodies' ``xpos`` / ``xquat``. On top of that the studio draws:

- the wall's face as the scene file's 0.5 m checker (its two colours and dark edges), with a line
  and a label at every metre of height;
- the holds of a route in their own palette by kind (:data:`HOLD_RGB`: violet jugs, magenta
  crimps, brown foot holds), apart from the limb-state colours, a white ring and the limb's short
  name around each start hold, and a gold ring around the hold selected for editing
  (:meth:`StudioScene.show_holds`: the holds of a route edited in the browser);
- the four end effectors (hands and feet) in the colour of their state (the video's colours,
  :mod:`wallclimb.outputs.palette`), a white marker at each grip point while the effector holds, and
  on a route a ring in the limb's colour around the hold each limb reaches for;
- on the ``Forces`` toggle, the grip forces (black) and the contact forces (purple) on the climber
  as arrows, :data:`ARROW_M_PER_BW` metres per body weight;
- while a body is dragged with the mouse, the spring from the grabbed point to the pointer (red)
  and its force (an arrow on the same scale).

Camera: ``follow`` shifts the whole scene so that the pelvis stays at the centre of the viewer's
orbit (every tab sees it the same way, each user may still orbit and zoom); ``free`` leaves the world
where it is.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import mujoco
import numpy as np
import trimesh
import viser
from mjviser import ViserMujocoScene
from mjviser.conversions import merge_geoms

from wallclimb.model.climber import ClimberModel
from wallclimb.model.figure import state_geoms
from wallclimb.model.skeleton import EFFECTORS
from wallclimb.outputs.palette import EFFECTOR_SHORT, rgb255, state_rgb
from wallclimb.routes.geometry import HOLD_HALF_SIZE_M, WallFrame
from wallclimb.routes.route import HOLD_KINDS, Hold, Route
from wallclimb.simulation.live_snapshot import LiveSnapshot

HOLD_RGB: dict[str, tuple[float, float, float]] = {
    "jug": (0.55, 0.3, 0.8),
    "crimp": (0.85, 0.25, 0.65),
    "foot": (0.45, 0.3, 0.2),
}
"""The studio's hold colours by kind: none of them is a limb-state colour (green, blue, orange, yellow, red)."""
CHECKER_RGB = ((0.78, 0.72, 0.62), (0.68, 0.62, 0.52))
"""The two colours of the wall's checker (those of the scene file's texture)."""
CHECKER_M = 0.5
ARROW_M_PER_BW = 0.5
"""Length of a force arrow per body weight of force."""
GRIP_ARROW_RGB = (20, 20, 20)
CONTACT_ARROW_RGB = (150, 40, 200)
DRAG_RGB = (220, 30, 30)
_GRIP_RADIUS_M = 0.022
_TARGET_RING_M = (0.09, 0.012)
"""Major and minor radius of the ring drawn around a limb's target hold."""
_START_RING_M = (0.075, 0.008)

DragCallback = Callable[[str, int, np.ndarray], None]
"""``(phase, body, world point)``: ``start`` (the grabbed point), ``update`` (the pointer), ``end``."""
HoldDragCallback = Callable[[str, str, np.ndarray, np.ndarray], None]
"""``(phase, hold id, ray origin, ray direction)`` in world coordinates: the ray from the camera through
the pointer (``start``, ``update``, ``end``)."""
SELECTED_RGB = (255, 215, 0)
_SELECTED_RING_M = (0.1, 0.014)


def _quat_to_mat(quats: np.ndarray) -> np.ndarray:
    out = np.empty((len(quats), 9))
    for i, q in enumerate(quats):
        mujoco.mju_quat2Mat(out[i], q)
    return out.reshape(-1, 3, 3)


class StudioScene:
    """Builds the scene once for a model, then poses it from :class:`LiveSnapshot` objects."""

    def __init__(
        self,
        server: viser.ViserServer,
        model: mujoco.MjModel,
        wall_angle_deg: float = 0.0,
        route: Route | None = None,
        on_drag: DragCallback | None = None,
        on_hold_drag: HoldDragCallback | None = None,
    ) -> None:
        self.server = server
        climber = ClimberModel(model)
        self._root = climber.root_body
        self._frame = WallFrame(wall_angle_deg)
        self.show_forces = False
        """Whether the grip and contact force arrows are drawn."""
        self._on_drag = on_drag
        self._offset = np.zeros(3)
        effector_bodies = [int(model.geom_bodyid[e.geom]) for e in climber.effectors]
        shown = copy.copy(model)  # colours may change here without touching the simulation's model
        # Each effector's visible geoms (the hand or shoe) are drawn here in its state colour; the rest
        # of its body, if any, stays with mjviser. The wall's face and its metre marks are drawn here
        # too (a checker and labelled lines); mjviser skips geoms of alpha 0.
        self._effector_geoms = [[int(g) for g in state_geoms(model, e.name)] for e in climber.effectors]
        for geoms in self._effector_geoms:
            shown.geom_rgba[geoms, 3] = 0.0
        for g in range(model.ngeom):
            name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or ""
            if name == "wall" or (name.startswith("mark_") and name.endswith("m")):
                shown.geom_rgba[g, 3] = 0.0
            if name.startswith("hold_"):  # drawn here (show_holds): a route edited in the studio changes them
                shown.geom_rgba[g, 3] = 0.0
        self.mj = ViserMujocoScene(server, shown, num_envs=1)
        self._add_wall(model)
        self._on_hold_drag = on_hold_drag
        self._hold_nodes: list[Any] = []
        self._hold_ids_by_kind: dict[str, list[str]] = {}
        self._shown_holds: tuple[object, ...] | None = None
        if route is not None:
            self.show_holds(route.holds, dict(zip(EFFECTORS, route.start or (), strict=False)), None)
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
            self._draggable(handle, self._effector_bodies[np.array(members)])
        for group in self.mj._mesh_groups:  # the climber's other bodies
            self._draggable(group.handle, np.asarray(group.body_ids))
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
        self._targets = server.scene.add_batched_meshes_simple(
            "/wallclimb/targets",
            np.asarray(ring.vertices, dtype=np.float32),
            np.asarray(ring.faces, dtype=np.uint32),
            batched_wxyzs=np.tile(self._face_wxyz(), (n, 1)),
            batched_positions=np.zeros((n, 3)),
            batched_scales=np.zeros(n),
            batched_colors=np.full((n, 3), 255, dtype=np.uint8),
            lod="off",
        )
        self._arrows = server.scene.add_arrows(
            "/wallclimb/forces",
            np.zeros((1, 2, 3), dtype=np.float32),
            (0, 0, 0),
            shaft_radius=0.008,
            head_radius=0.02,
            head_length=0.04,
            visible=False,
        )
        self._drag_line = server.scene.add_line_segments(
            "/wallclimb/drag", np.zeros((1, 2, 3), dtype=np.float32), DRAG_RGB, thickness=0.01, visible=False
        )
        self._drag_arrow = server.scene.add_arrows(
            "/wallclimb/drag_force",
            np.zeros((1, 2, 3), dtype=np.float32),
            DRAG_RGB,
            shaft_radius=0.012,
            head_radius=0.03,
            head_length=0.06,
            visible=False,
        )
        self._states: tuple[int, ...] = ()
        self._holding: tuple[bool, ...] = ()
        self._targeted: tuple[bool, ...] = ()
        self._grip_positions = np.zeros((n, 3))
        self._target_positions = np.zeros((n, 3))
        self._arrows_shown = False
        self._drag_shown = False

    # ------------------------------------------------------------------ building
    def _face_wxyz(self) -> np.ndarray:
        """The rotation that turns a shape's z axis onto the wall's outward normal."""
        wxyz = np.zeros(4)
        mujoco.mju_quatZ2Vec(wxyz, self._frame.normal)
        return wxyz

    def _add_wall(self, model: mujoco.MjModel) -> None:
        """The wall's face as a checker, and a labelled line at every metre of height."""
        wall = model.geom("wall")
        half_w, half_h = float(wall.size[1]), float(wall.size[2])
        f = self._frame
        ny, nz = max(1, round(2 * half_w / CHECKER_M)), max(1, round(2 * half_h / CHECKER_M))
        ys = np.linspace(-half_w, half_w, ny + 1)
        zs = np.linspace(0.0, 2 * half_h, nz + 1)
        vertices: list[np.ndarray] = []
        faces: list[tuple[int, int, int]] = []
        colours: list[tuple[int, int, int, int]] = []
        for i in range(ny):
            for j in range(nz):
                k = len(vertices)
                for y, z in ((ys[i], zs[j]), (ys[i + 1], zs[j]), (ys[i + 1], zs[j + 1]), (ys[i], zs[j + 1])):
                    vertices.append(f.world(y, z, 0.0015))
                # Both windings: the face shows from the front and from behind the climber's side.
                faces += [(k, k + 1, k + 2), (k, k + 2, k + 3), (k, k + 2, k + 1), (k, k + 3, k + 2)]
                rgb = rgb255(CHECKER_RGB[(i + j) % 2])
                colours += [(*rgb, 255)] * 4  # one per vertex: each square has its own four
        mesh = trimesh.Trimesh(np.array(vertices), np.array(faces), process=False)
        mesh.visual = trimesh.visual.ColorVisuals(mesh, vertex_colors=np.array(colours, dtype=np.uint8))
        self.server.scene.add_mesh_trimesh("/fixed_bodies/wallclimb_wall", mesh, cast_shadow=False, receive_shadow=0.3)
        edges = [(f.world(y, 0.0, 0.002), f.world(y, 2 * half_h, 0.002)) for y in ys]
        edges += [(f.world(-half_w, z, 0.002), f.world(half_w, z, 0.002)) for z in zs]
        self.server.scene.add_line_segments(
            "/fixed_bodies/wallclimb_checker_edges", np.array(edges), (90, 77, 64), thickness=0.004
        )
        metres = [(f.world(-half_w, z, 0.003), f.world(half_w, z, 0.003)) for z in range(1, int(2 * half_h) + 1)]
        if metres:
            self.server.scene.add_line_segments(
                "/fixed_bodies/wallclimb_metres", np.array(metres), (200, 30, 30), thickness=0.012
            )
        for z in range(1, int(2 * half_h) + 1):
            for side, y in (("left", 0.45 * half_w), ("right", -0.45 * half_w)):
                self.server.scene.add_label(
                    f"/fixed_bodies/wallclimb_metre_{z}_{side}",
                    f"{z} m",
                    position=f.world(y, z + 0.05, 0.01),
                    font_screen_scale=1.2,
                    anchor="bottom-center",
                )

    def show_holds(self, holds: Sequence[Hold], start: Mapping[str, str], selected: str | None) -> None:
        """Draw ``holds`` (an ellipsoid of each kind's size and colour, on the face), a white ring and the
        limb's short name around each start hold (``start``: effector -> hold id) and a gold ring
        around the ``selected`` one. A hold is dragged with the left button while holds are edited."""
        key = (tuple(holds), tuple(sorted(start.items())), selected)
        if key == self._shown_holds:
            return
        self._shown_holds = key
        with self.server.atomic():
            for node in self._hold_nodes:
                node.remove()
            self._hold_nodes = []
            self._hold_ids_by_kind = {}
            f = self._frame
            for kind in HOLD_KINDS:
                members = [h for h in holds if h.kind == kind]
                if not members:
                    continue
                sx, sy, sz = HOLD_HALF_SIZE_M[kind]
                ball: trimesh.Trimesh = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
                v = np.asarray(ball.vertices)
                # The ellipsoid's axes: into the face, across it, up it (a right-handed frame, so that the
                # faces keep their winding), its sizes those of the scene file's hold geoms.
                vertices = np.outer(sx * v[:, 0], -f.normal) + np.outer(sy * v[:, 1], [0.0, 1.0, 0.0])
                vertices += np.outer(sz * v[:, 2], f.up)
                handle = self.server.scene.add_batched_meshes_simple(
                    f"/fixed_bodies/wallclimb_holds_{kind}",
                    vertices.astype(np.float32),
                    np.asarray(ball.faces, dtype=np.uint32),
                    batched_wxyzs=np.tile([1.0, 0.0, 0.0, 0.0], (len(members), 1)),
                    batched_positions=np.array([f.world(h.y_m, h.z_m, 0.4 * sx) for h in members]),
                    batched_colors=np.full((len(members), 3), rgb255(HOLD_RGB[kind]), dtype=np.uint8),
                    lod="off",
                )
                self._hold_nodes.append(handle)
                self._hold_ids_by_kind[kind] = [h.id for h in members]
                self._hold_draggable(handle, [h.id for h in members])
            by_id = {h.id: h for h in holds}
            rings = [(e, by_id[i]) for e, i in start.items() if i in by_id]
            if rings:
                ring: trimesh.Trimesh = trimesh.creation.torus(*_START_RING_M, major_sections=32, minor_sections=8)
                self._hold_nodes.append(
                    self.server.scene.add_batched_meshes_simple(
                        "/fixed_bodies/wallclimb_start_holds",
                        np.asarray(ring.vertices, dtype=np.float32),
                        np.asarray(ring.faces, dtype=np.uint32),
                        batched_wxyzs=np.tile(self._face_wxyz(), (len(rings), 1)),
                        batched_positions=np.array([f.world(h.y_m, h.z_m, 0.005) for _, h in rings]),
                        batched_colors=np.full((len(rings), 3), 255, dtype=np.uint8),
                        lod="off",
                    )
                )
                for e, h in rings:
                    self._hold_nodes.append(
                        self.server.scene.add_label(
                            f"/fixed_bodies/wallclimb_start_{e}",
                            EFFECTOR_SHORT[e],
                            position=f.world(h.y_m + 0.09, h.z_m, 0.02),
                            font_screen_scale=0.9,
                            anchor="center-left",
                        )
                    )
            if selected in by_id:
                h = by_id[selected]
                ring = trimesh.creation.torus(*_SELECTED_RING_M, major_sections=32, minor_sections=8)
                self._hold_nodes.append(
                    self.server.scene.add_batched_meshes_simple(
                        "/fixed_bodies/wallclimb_selected_hold",
                        np.asarray(ring.vertices, dtype=np.float32),
                        np.asarray(ring.faces, dtype=np.uint32),
                        batched_wxyzs=self._face_wxyz()[None],
                        batched_positions=f.world(h.y_m, h.z_m, 0.008)[None],
                        batched_colors=np.array([SELECTED_RGB], dtype=np.uint8),
                        lod="off",
                    )
                )
        self.server.flush()

    def _hold_draggable(self, handle: Any, ids: list[str]) -> None:
        """Dragging an instance of ``handle`` (hold ``ids[i]``) with the left button moves that hold."""
        if self._on_hold_drag is None:
            return
        on_hold_drag = self._on_hold_drag

        @handle.on_drag("left")
        def _(event: viser.SceneNodeDragEvent[Any]) -> None:
            index = event.instance_index or 0
            if not 0 <= index < len(ids):
                return
            # The pointer lies on a plane facing the camera: the ray from the camera through it meets
            # the wall's face where the hold goes. Both back from the drawn (shifted) scene to the world.
            origin = np.asarray(event.client.camera.position, dtype=float) - self._offset
            pointer = np.asarray(event.end_position, dtype=float) - self._offset
            on_hold_drag(event.phase, ids[index], origin, pointer - origin)

    def _draggable(self, handle: Any, bodies: np.ndarray) -> None:
        """Dragging an instance of ``handle`` (body ``bodies[i]``) with the left button pulls that body."""
        if self._on_drag is None:
            return
        on_drag = self._on_drag

        @handle.on_drag("left")
        def _(event: viser.SceneNodeDragEvent[Any]) -> None:
            index = event.instance_index or 0
            if not 0 <= index < len(bodies):
                return
            body = int(bodies[index])
            # The scene is drawn shifted by the follow camera's offset: back to world coordinates.
            if event.phase == "start":
                on_drag("start", body, np.asarray(event.start_position) - self._offset)
            elif event.phase == "update":
                on_drag("update", body, np.asarray(event.end_position) - self._offset)
            else:
                on_drag("end", body, np.asarray(event.end_position) - self._offset)

    # ------------------------------------------------------------------ camera
    @property
    def follow(self) -> bool:
        """Whether the scene follows the pelvis (``follow``) or stays in world coordinates (``free``)."""
        return bool(self.mj.camera_tracking_enabled)

    @follow.setter
    def follow(self, value: bool) -> None:
        self.mj.camera_tracking_enabled = bool(value)

    @property
    def frame(self) -> WallFrame:
        """The wall's face axes."""
        return self._frame

    @property
    def offset(self) -> np.ndarray:
        """The shift of the drawn scene from world coordinates (``-pelvis`` while following, else 0)."""
        return self._offset

    # ------------------------------------------------------------------ frames
    def update(self, snap: LiveSnapshot) -> None:
        """Pose every body from ``snap``, colour the limbs by state, draw grips, forces and a drag."""
        xmat = _quat_to_mat(snap.xquat)
        # The follow camera is a shift of the whole scene by -pelvis. It is added to every instance
        # position here, as mjviser does for the bodies, and not to a parent frame: viser's clients
        # apply frame poses and instance poses at different moments, which would tear a moving
        # climber apart.
        offset = -snap.xpos[self._root] if self.follow else np.zeros(3)
        self._offset = offset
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
            self._draw_forces(snap, offset)
            self._draw_drag(snap, offset)
            self._states, self._holding = snap.states, holding
        self.server.flush()

    def _draw_forces(self, snap: LiveSnapshot, offset: np.ndarray) -> None:
        if not self.show_forces or snap.weight_n <= 0:
            if self._arrows_shown:
                self._arrows.visible = False
                self._arrows_shown = False
            return
        scale = ARROW_M_PER_BW / snap.weight_n
        starts, vectors, colours = [], [], []
        if snap.grip_forces_n is not None:
            for p, force in zip(snap.grip_points, snap.grip_forces_n, strict=True):
                if p is not None and np.linalg.norm(force) > 1e-6:
                    starts.append(p)
                    vectors.append(force)
                    colours.append(GRIP_ARROW_RGB)
        if snap.contact_points_m is not None and snap.contact_forces_n is not None:
            for p, force in zip(snap.contact_points_m, snap.contact_forces_n, strict=True):
                if np.linalg.norm(force) > 1e-6:
                    starts.append(p)
                    vectors.append(force)
                    colours.append(CONTACT_ARROW_RGB)
        if not starts:
            self._arrows.visible = False
            self._arrows_shown = False
            return
        a = np.array(starts) + offset
        b = a + scale * np.array(vectors)
        self._arrows.points = np.stack([a, b], axis=1).astype(np.float32)
        self._arrows.colors = np.array(colours, dtype=np.uint8)
        if not self._arrows_shown:
            self._arrows.visible = True
            self._arrows_shown = True

    def _draw_drag(self, snap: LiveSnapshot, offset: np.ndarray) -> None:
        if snap.drag is None:
            if self._drag_shown:
                self._drag_line.visible = False
                self._drag_arrow.visible = False
                self._drag_shown = False
            return
        grab, pointer, force = (np.array(v) for v in snap.drag)
        self._drag_line.points = np.array([[grab + offset, pointer + offset]], dtype=np.float32)
        scale = ARROW_M_PER_BW / snap.weight_n if snap.weight_n > 0 else 0.0
        if math.isfinite(float(np.linalg.norm(force))) and np.linalg.norm(force) > 1e-6:
            self._drag_arrow.points = np.array([[grab + offset, grab + offset + scale * force]], dtype=np.float32)
        if not self._drag_shown:
            self._drag_line.visible = True
            self._drag_arrow.visible = True
            self._drag_shown = True
