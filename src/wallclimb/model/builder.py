"""Build the climber scene for a body size and wall: MJCF text, compiled model, start keyframe."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

from wallclimb.model import anthropometry as A
from wallclimb.model.anthropometry import BodyDimensions
from wallclimb.model.keyframe import grip_targets, solve_start_pose
from wallclimb.model.mjcf import StartLayout, WallSpec, climber_xml, grip_pairs, scene_xml
from wallclimb.model.skeleton import EFFECTORS

CLIMBER_FILE = "climber.xml"
SCENE_FILE = "scene.xml"


@dataclass(frozen=True)
class SceneSpec:
    """Everything that determines the compiled scene."""

    body: BodyDimensions = field(default_factory=BodyDimensions)
    """Height and mass of the climber."""
    wall: WallSpec = field(default_factory=WallSpec)
    """The wall."""
    layout: StartLayout = field(default_factory=StartLayout)
    """Where the start pose puts the figure."""
    timestep_s: float = 1e-3
    """Physics time step written into the model."""
    holds_xml: str = ""
    """MJCF geoms of a route's holds, added to the scene's worldbody."""
    start_grips: Mapping[str, tuple[float, float, float]] | None = None
    """World point on the wall face of each effector's start hold (route mode); ``None``: the layout's."""


@dataclass(frozen=True)
class BuiltScene:
    """The two MJCF files' text and the model compiled from them."""

    spec: SceneSpec
    climber_xml: str
    scene_xml: str
    model: mujoco.MjModel
    start_qpos: np.ndarray
    """``qpos`` of the ``start`` keyframe."""
    grip_points: dict[str, np.ndarray]
    """World position of each effector site in the start pose."""

    def write(self, directory: Path) -> tuple[Path, Path]:
        """Write ``climber.xml`` and ``scene.xml`` into ``directory``; return their paths."""
        from wallclimb.outputs.atomic import write_text_atomic  # local: outputs is a leaf module

        directory.mkdir(parents=True, exist_ok=True)
        climber = directory / CLIMBER_FILE
        scene = directory / SCENE_FILE
        write_text_atomic(climber, self.climber_xml)
        write_text_atomic(scene, self.scene_xml)
        return climber, scene


def compile_scene(climber: str, scene: str) -> mujoco.MjModel:
    """Compile ``scene.xml`` text that includes ``climber.xml`` text."""
    return mujoco.MjModel.from_xml_string(scene, assets={CLIMBER_FILE: climber.encode()})


def _solve_on_holds(
    model: mujoco.MjModel,
    root: np.ndarray,
    quat: tuple[float, float, float, float],
    layout: dict[str, np.ndarray],
    holds: dict[str, np.ndarray],
) -> tuple[np.ndarray, np.ndarray]:
    """Start pose on the start holds: the layout moved by the holds' mean offset from it, or else by the
    hands' or the feet's offset, or halfway between, then also nudged up to 6 cm towards the wall and
    12 cm up or down; the first the limbs can reach with no part of the body in the wall
    (:func:`_out_of_the_wall`, which also tries each with the root moved out from the face); if there is
    none, the first the limbs reach solved with the limbs kept out of the wall, or else the one least in it;
    ``(qpos, root)``.

    Raises:
        RuntimeError: if no such root position lets every limb reach its hold.
    """
    off = {e: holds[e] - layout[e] for e in EFFECTORS}
    mean = np.mean(list(off.values()), axis=0)
    hands = np.mean([off[e] for e in EFFECTORS if e.endswith("hand")], axis=0)
    feet = np.mean([off[e] for e in EFFECTORS if e.endswith("foot")], axis=0)
    error: RuntimeError | None = None
    best: tuple[float, np.ndarray, np.ndarray] | None = None
    first: tuple[np.ndarray, np.ndarray] | None = None  # the first pose the limbs reach, and its root
    nudges = [np.array([dx, 0.0, dz]) for dx in (0.0, 0.06) for dz in (0.0, 0.06, -0.06, 0.12, -0.12)]
    for nudge in nudges:  # then a little closer to the wall, higher or lower (in the layout's frame)
        for shift in (mean, 0.5 * (mean + hands), 0.5 * (mean + feet), hands, feet):
            at = root + shift + _turned(quat, nudge)
            try:
                qpos = solve_start_pose(model, at, holds, root_quat=quat)
            except RuntimeError as exc:
                error = exc
                continue
            found = _out_of_the_wall(model, qpos, at, holds, quat, None)
            if found[0] <= START_WALL_DEPTH_M:
                return found[1], found[2]
            if first is None:
                first = (qpos, at)
            if best is None or found[0] < best[0]:
                best = found
    if best is None or first is None:
        assert error is not None
        raise error
    found = _out_of_the_wall(model, *first, holds, quat, model.geom("wall").id)  # the limbs kept out of it
    return (found[1], found[2]) if found[0] < best[0] else (best[1], best[2])


START_WALL_DEPTH_M = 0.005
"""The deepest any part of the body may lie inside the wall in a route's start pose (MuJoCo's contact
distance at the keyframe): a part pressed into the face is pushed out by the wall's contact while the
grips hold the effectors on their holds, and the two fight from the first step. 5 mm is the gap within
which a hand's grip is taken as touching its hold: a body resting on the face, not sunk into it."""
OUT_STEP_M = 0.03
"""Step by which :func:`_out_of_the_wall` moves the root out from the face."""
OUT_STEPS = 6


def _out_of_the_wall(
    model: mujoco.MjModel,
    qpos: np.ndarray,
    root: np.ndarray,
    holds: dict[str, np.ndarray],
    quat: tuple[float, float, float, float],
    avoid_geom: int | None,
) -> tuple[float, np.ndarray, np.ndarray]:
    """``(depth, qpos, root)`` of a start pose out of the wall: ``qpos`` itself when no part is deeper than
    :data:`START_WALL_DEPTH_M` in the wall; else the pose solved again with the root moved out from the face
    by :data:`OUT_STEP_M` at a time (at most :data:`OUT_STEPS` times), the first that is; where none is, the
    shallowest. ``avoid_geom``: solve these with the limbs pushed out of that geom too
    (:func:`~wallclimb.model.keyframe.solve_start_pose`), starting at the same root."""
    out = _turned(quat, np.array([-1.0, 0.0, 0.0]))  # out of the face, in the layout's frame
    best = (wall_depth_m(model, qpos), qpos, root)
    for k in range(0 if avoid_geom is not None else 1, OUT_STEPS + 1):
        if best[0] <= START_WALL_DEPTH_M:
            break
        at = root + k * OUT_STEP_M * out
        try:
            candidate = solve_start_pose(model, at, holds, root_quat=quat, avoid_geom=avoid_geom)
        except RuntimeError:
            break  # the holds are out of reach from farther out
        depth = wall_depth_m(model, candidate)
        if depth < best[0]:
            best = (depth, candidate, at)
    return best


def sunk_into(model: mujoco.MjModel, qpos: np.ndarray, geom: str) -> list[tuple[str, float]]:
    """The body's geoms inside the geom named ``geom`` (the wall, the floor) at ``qpos``: ``(geom name, depth m)``
    of each of MuJoCo's contacts with it below zero distance (``mj_forward``)."""
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    mujoco.mj_forward(model, data)
    g = model.geom(geom).id
    out = []
    for c in data.contact[: data.ncon]:
        if g in (c.geom1, c.geom2) and c.dist < 0.0:
            other = c.geom2 if c.geom1 == g else c.geom1
            out.append((model.geom(other).name, -float(c.dist)))
    return out


def wall_depth_m(model: mujoco.MjModel, qpos: np.ndarray) -> float:
    """How deep the deepest part of the body lies inside the wall at ``qpos`` (m; 0: none does)."""
    return max((depth for _, depth in sunk_into(model, qpos, "wall")), default=0.0)


def _turned(quat: tuple[float, float, float, float], v: np.ndarray) -> np.ndarray:
    out = np.zeros(3)
    mujoco.mju_rotVecQuat(out, v, np.asarray(quat))
    return out


def build_scene(
    spec: SceneSpec | None = None,
    gains: Mapping[str, tuple[float, float]] | None = None,
) -> BuiltScene:
    """Generate, solve and compile the scene.

    Args:
        spec: Body, wall, start layout and time step; defaults to the 1.75 m / 70 kg adult.
        gains: Optional ``{hinge: (kp, kd)}`` written into the actuators (for exported files).
    """
    spec = spec or SceneSpec()
    dims = spec.body
    L = dims.length
    root = np.array([L(spec.layout.pelvis_x), 0.0, L(spec.layout.pelvis_z)])
    # Pass 1: the figure alone, to solve the start pose against MuJoCo's own kinematics.
    first = climber_xml(dims, root_pos=root)
    probe = compile_scene(first, scene_xml(spec.wall, timestep_s=spec.timestep_s))
    radius = {e: float(probe.geom_size[probe.geom(e).id, 0]) for e in EFFECTORS}
    targets = grip_targets(dims, spec.layout, radius)
    quat = (1.0, 0.0, 0.0, 0.0)
    if spec.start_grips is not None:
        # Route mode: the layout turned with the wall about its bottom edge (the body parallel to the
        # face), then moved along the face onto the start holds.
        a = np.radians(spec.wall.angle_deg)
        turn = np.array([[np.cos(a), 0.0, -np.sin(a)], [0.0, 1.0, 0.0], [np.sin(a), 0.0, np.cos(a)]])
        quat = (float(np.cos(a / 2)), 0.0, float(-np.sin(a / 2)), 0.0)
        normal = turn @ np.array([-1.0, 0.0, 0.0])  # out of the (tilted) face, towards the climber
        root = turn @ root
        targets = {e: turn @ targets[e] for e in EFFECTORS}
        holds = {e: np.asarray(spec.start_grips[e], dtype=float) + radius[e] * normal for e in EFFECTORS}
        qpos, root = _solve_on_holds(probe, root, quat, targets, holds)
        targets = holds
    else:
        qpos = solve_start_pose(probe, root, targets, root_quat=quat)
    data = mujoco.MjData(probe)
    data.qpos[:] = qpos
    mujoco.mj_kinematics(probe, data)
    world = {w: data.site(b).xpos.copy() for b, w in grip_pairs()}
    # Pass 2: grip sites at the start grips, keyframe written.
    climber = climber_xml(dims, gains=gains, root_pos=root, grip_points=world, grips_active=True)
    scene = scene_xml(spec.wall, keyframe_qpos=qpos, timestep_s=spec.timestep_s, extra_worldbody=spec.holds_xml)
    model = compile_scene(climber, scene)
    return BuiltScene(spec, climber, scene, model, qpos, targets)


__all__ = ["A", "BuiltScene", "SceneSpec", "build_scene", "compile_scene", "sunk_into"]
