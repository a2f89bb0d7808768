"""MJCF text of the climber (``climber.xml``) and its scene (``scene.xml``), menagerie style.

``climber.xml`` holds the figure: default classes, 15 bodies, 14 joints (6 ball, 8 hinge) with
26 DOF, one PD actuator per DOF, the end-effector sites and the grips: site-form ``connect``
equalities to world sites, one point per hand (the hand may rotate about it) and two per foot, toe
and heel (a foot on a foothold bears on its sole, so it resists pitching but may roll about its
long axis). ``scene.xml`` includes it and adds the wall, the floor, lights, the tracking camera and
the ``start`` keyframe. The keyframe is solved numerically by :mod:`wallclimb.model.keyframe`.

Geometry: the wall's climbing face is the plane :math:`x = 0`; the wall extends into :math:`x > 0`
and the climber hangs in :math:`x < 0`, facing :math:`+x`.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

from wallclimb.errors import InvalidParameterError
from wallclimb.model import anthropometry as A
from wallclimb.model import figure
from wallclimb.model.anthropometry import BodyDimensions
from wallclimb.model.skeleton import EFFECTORS, HINGES, SIDES, Hinge, ball_limit_deg, joint_type

WALL_HEIGHT_RANGE_M = (2.0, 100.0)
WALL_SOLREF = (0.005, 1.0)
"""Contact time constant (s) and damping ratio of the wall: stiffer than MuJoCo's default 0.02 s so
that a heavy climber leaning on it sinks in less than 2 cm (MuJoCo raises the time constant to
twice the time step when the step is larger)."""


@dataclass(frozen=True)
class WallSpec:
    """The vertical wall the climber climbs."""

    height_m: float = 10.0
    """Height of the wall's top edge above the floor."""
    width_m: float = 6.0
    """Extent along y, centred on the climber."""
    thickness_m: float = 0.3
    """Extent into the wall (+x)."""
    friction: float = 1.0
    """Sliding friction coefficient of the wall surface."""
    angle_deg: float = 0.0
    r"""Tilt about the bottom edge (the world's y axis): 0 vertical, > 0 overhanging (the top leans
    over the climber), < 0 slab. Up the face is :math:`(-\sin a, 0, \cos a)`."""

    def __post_init__(self) -> None:
        A.check_range("wall height_m", self.height_m, WALL_HEIGHT_RANGE_M, "m")
        A.check_range("wall angle_deg", self.angle_deg, (-30.0, 30.0), "degrees")
        if not (self.width_m > 0 and self.thickness_m > 0 and self.friction >= 0):
            raise InvalidParameterError("wall width, thickness must be > 0 and friction >= 0")


@dataclass(frozen=True)
class StartLayout:
    """Where the start pose puts the figure, as fractions of body height (scaled with it)."""

    pelvis_x: float = -0.21
    """Pelvis origin distance in front of the wall."""
    pelvis_z: float = 0.62
    """Pelvis origin height above the floor."""
    hand_y: float = 0.16
    """Hand grips' distance from the body's mid-plane."""
    hand_above_shoulder: float = 0.32
    """Hand grips' height above the shoulder joints."""
    foot_y: float = 0.10
    """Foot grips' distance from the body's mid-plane."""
    foot_below_hip: float = 0.44
    """Foot grips' depth below the hip joints."""


def _f(x: float) -> str:
    return f"{x:.6g}"


def _vec(v: Iterable[float]) -> str:
    return " ".join(_f(x) for x in v)


class _Writer:
    def __init__(self) -> None:
        self.lines: list[str] = []
        self.depth = 0

    def add(self, text: str) -> None:
        self.lines.append("  " * self.depth + text)

    def open(self, text: str) -> None:
        self.add(text)
        self.depth += 1

    def close(self, tag: str) -> None:
        self.depth -= 1
        self.add(f"</{tag}>")

    def text(self) -> str:
        return "\n".join(self.lines) + "\n"


def _inertial(w: _Writer, dims: BodyDimensions, name: str, pos: Sequence[float]) -> None:
    seg = dims.segment(name)
    w.add(f'<inertial pos="{_vec(pos)}" mass="{_f(seg.mass_kg)}" diaginertia="{_vec(seg.inertia_kg_m2)}"/>')


def _hinges_of(body: str) -> list[Hinge]:
    return [h for h in HINGES if h.body == body]


def _joints(w: _Writer, body: str) -> None:
    dofs = _hinges_of(body)
    joint = dofs[0].joint
    if joint_type(joint) == "ball":
        w.add(f'<joint name="{joint}" type="ball" range="0 {_f(ball_limit_deg(joint))}"/>')
    else:
        lo, hi = dofs[0].range_deg
        w.add(f'<joint name="{joint}" type="hinge" axis="{_vec(dofs[0].axis)}" range="{_f(lo)} {_f(hi)}"/>')


def _capsule(w: _Writer, name: str, a: Sequence[float], b: Sequence[float], radius: float, cls: str) -> None:
    w.add(f'<geom name="{name}" class="{cls}" fromto="{_vec(a)} {_vec(b)}" size="{_f(radius)}"/>')


def _visual(w: _Writer, geoms: list[str]) -> None:
    for g in geoms:
        w.add(g)


def grip_pairs(effector: str | None = None) -> list[tuple[str, str]]:
    """``(site on the effector, world grip site)`` pairs; the equality is named like the world site."""
    out = []
    for e in EFFECTORS if effector is None else (effector,):
        out.append((e, f"{e}_grip"))
        if e.endswith("foot"):
            out.append((f"{e}_heel", f"{e}_heel_grip"))
    return out


def climber_xml(
    dims: BodyDimensions,
    gains: Mapping[str, tuple[float, float]] | None = None,
    torque_limits: Mapping[str, float] | None = None,
    root_pos: Iterable[float] = (0.0, 0.0, 1.0),
    grip_points: Mapping[str, Iterable[float]] | None = None,
    grips_active: bool = False,
) -> str:
    """MJCF of the figure alone (``climber.xml``).

    Args:
        dims: Body height and mass.
        gains: ``{hinge: (kp, kd)}`` PD gains of each hinge's actuator; zero if omitted (the
            simulation sets them on the compiled model, see :mod:`wallclimb.control.pd`).
        torque_limits: ``{hinge: N m}`` actuator force range; defaults to the scaled strength table.
        root_pos: Pelvis position in the reference configuration ``qpos0``.
        grip_points: World position of each world grip site, keyed by its name (see :func:`grip_pairs`).
        grips_active: Whether the four grip constraints start active.
    """
    L = dims.length
    strength_scale = (dims.mass_kg / A.DEFAULT_MASS_KG) * (dims.height_m / A.DEFAULT_HEIGHT_M)
    limits = dict(torque_limits or {h.name: h.strength_nm * strength_scale for h in HINGES})
    gains = dict(gains or {})
    pelvis_z = L(0.5 * (A.SPINE_HEIGHT + A.HIP_HEIGHT))
    rel = lambda frac: L(frac) - pelvis_z  # noqa: E731 - height relative to the pelvis origin
    w = _Writer()
    w.open('<mujoco model="climber">')
    w.add('<compiler angle="degree" autolimits="true"/>')
    w.open("<default>")
    w.open('<default class="climber">')
    w.add('<joint limited="true" damping="0" armature="0.005"/>')
    w.add('<general biastype="affine" gaintype="fixed" gainprm="0" biasprm="0 0 0"/>')
    w.add('<site size="0.015" rgba="1 0.5 0 1" group="4"/>')
    w.open('<default class="collision">')
    w.add(
        '<geom type="capsule" contype="1" conaffinity="2" condim="3" friction="1 0.005 0.0001" '
        f'group="{figure.COLLISION_GROUP}" material="skin" density="0"/>'
    )
    w.close("default")
    w.open('<default class="visual">')
    w.add(f'<geom contype="0" conaffinity="0" group="{figure.VISUAL_GROUP}" density="0" material="dark"/>')
    w.close("default")
    w.close("default")
    w.close("default")
    w.open("<asset>")
    for name, rgba in figure.MATERIALS.items():
        w.add(f'<material name="{name}" rgba="{rgba}"/>')
    w.close("asset")

    w.open("<worldbody>")
    for _, world_site in grip_pairs():
        p = (grip_points or {}).get(world_site, (0.0, 0.0, 0.0))
        w.add(f'<site name="{world_site}" pos="{_vec(p)}" size="0.02" rgba="0.1 0.9 0.1 0.6" group="5"/>')
    w.open(f'<body name="pelvis" childclass="climber" pos="{_vec(root_pos)}">')
    w.add('<freejoint name="root"/>')
    w.add('<site name="pelvis" pos="0 0 0"/>')
    w.add(tracking_camera_xml())
    _inertial(w, dims, "pelvis", (0, 0, 0))
    pelvis = dims.segment("pelvis")
    hip_y = L(A.HIP_HALF_WIDTH)
    _capsule(w, "pelvis", (0, -hip_y, 0), (0, hip_y, 0), pelvis.radius_m, "collision")
    _visual(w, figure.pelvis(dims, hip_y))

    # Torso and head.
    torso = dims.segment("torso")
    spine_z = rel(A.SPINE_HEIGHT)
    w.open(f'<body name="torso" pos="0 0 {_f(spine_z)}">')
    _joints(w, "torso")
    shoulder_z = L(A.SHOULDER_HEIGHT - A.SPINE_HEIGHT)
    neck_z = L(A.NECK_HEIGHT - A.SPINE_HEIGHT)
    _inertial(w, dims, "torso", (0, 0, 0.45 * neck_z))
    sh_y = L(A.SHOULDER_HALF_WIDTH)
    _capsule(w, "abdomen", (0, 0, 0.12 * neck_z), (0, 0, 0.55 * neck_z), torso.radius_m, "collision")
    _capsule(w, "chest", (0, -0.65 * sh_y, 0.72 * neck_z), (0, 0.65 * sh_y, 0.72 * neck_z), torso.radius_m, "collision")
    _visual(w, figure.torso(dims, neck_z, sh_y))
    w.add('<site name="torso" pos="0 0 0"/>')
    head = dims.segment("head")
    w.open(f'<body name="head" pos="0 0 {_f(neck_z)}">')
    _joints(w, "head")
    head_c = 0.55 * head.length_m
    _inertial(w, dims, "head", (0, 0, head_c))
    w.add(f'<geom name="head" class="collision" type="sphere" pos="0 0 {_f(head_c)}" size="{_f(head.radius_m)}"/>')
    _visual(w, figure.head(dims, head_c))
    w.close("body")

    for side in SIDES:
        s = 1.0 if side == "left" else -1.0
        ua, fa, ha = dims.segment("upper_arm"), dims.segment("forearm"), dims.segment("hand")
        w.open(f'<body name="{side}_upper_arm" pos="0 {_f(s * sh_y)} {_f(shoulder_z)}">')
        _joints(w, f"{side}_upper_arm")
        _inertial(w, dims, "upper_arm", (0, 0, -A.COM_FROM_PROXIMAL["upper_arm"] * ua.length_m))
        _capsule(w, f"{side}_upper_arm", (0, 0, 0), (0, 0, -ua.length_m), ua.radius_m, "collision")
        _visual(w, figure.upper_arm(dims, side, ua.length_m))
        w.open(f'<body name="{side}_forearm" pos="0 0 {_f(-ua.length_m)}">')
        _joints(w, f"{side}_forearm")
        _inertial(w, dims, "forearm", (0, 0, -A.COM_FROM_PROXIMAL["forearm"] * fa.length_m))
        _capsule(w, f"{side}_forearm", (0, 0, 0), (0, 0, -fa.length_m), fa.radius_m, "collision")
        _visual(w, figure.forearm(dims, side, fa.length_m))
        w.open(f'<body name="{side}_hand" pos="0 0 {_f(-fa.length_m)}">')
        _joints(w, f"{side}_hand")
        _inertial(w, dims, "hand", (0, 0, -0.4 * ha.length_m))
        tip = ha.length_m - ha.radius_m
        _capsule(w, f"{side}_hand", (0, 0, -0.15 * ha.length_m), (0, 0, -tip), ha.radius_m, "collision")
        _visual(w, figure.hand(dims, side, ha.length_m))
        w.add(f'<site name="{side}_hand" pos="0 0 {_f(-tip)}"/>')
        w.close("body")
        w.close("body")
        w.close("body")
    w.close("body")  # torso

    for side in SIDES:
        s = 1.0 if side == "left" else -1.0
        th, sk, ft = dims.segment("thigh"), dims.segment("shank"), dims.segment("foot")
        hip_z = rel(A.HIP_HEIGHT)
        w.open(f'<body name="{side}_thigh" pos="0 {_f(s * hip_y)} {_f(hip_z)}">')
        _joints(w, f"{side}_thigh")
        _inertial(w, dims, "thigh", (0, 0, -A.COM_FROM_PROXIMAL["thigh"] * th.length_m))
        _capsule(w, f"{side}_thigh", (0, 0, 0), (0, 0, -th.length_m), th.radius_m, "collision")
        _visual(w, figure.thigh(dims, side, th.length_m))
        w.open(f'<body name="{side}_shank" pos="0 0 {_f(-th.length_m)}">')
        _joints(w, f"{side}_shank")
        _inertial(w, dims, "shank", (0, 0, -A.COM_FROM_PROXIMAL["shank"] * sk.length_m))
        _capsule(w, f"{side}_shank", (0, 0, 0), (0, 0, -sk.length_m), sk.radius_m, "collision")
        _visual(w, figure.shank(dims, side, sk.length_m))
        w.open(f'<body name="{side}_foot" pos="0 0 {_f(-sk.length_m)}">')
        _joints(w, f"{side}_foot")
        heel = L(A.FOOT_HEEL_BEHIND_ANKLE)
        toe = ft.length_m - heel - ft.radius_m
        sole = -L(A.ANKLE_HEIGHT) + ft.radius_m
        _inertial(w, dims, "foot", (0.5 * (toe - heel), 0, 0.5 * sole))
        _capsule(w, f"{side}_foot", (-heel + ft.radius_m, 0, sole), (toe, 0, sole), ft.radius_m, "collision")
        _visual(w, figure.foot(dims, side, -heel, toe + ft.radius_m, sole - ft.radius_m))
        w.add(f'<site name="{side}_foot" pos="{_f(toe)} 0 {_f(sole)}"/>')
        w.add(f'<site name="{side}_foot_heel" pos="{_f(-heel + ft.radius_m)} 0 {_f(sole)}"/>')
        w.close("body")
        w.close("body")
        w.close("body")
    w.close("body")  # pelvis
    w.close("worldbody")

    w.open("<equality>")
    active = "true" if grips_active else "false"
    for body_site, world_site in grip_pairs():
        w.add(
            f'<connect name="{world_site}" site1="{body_site}" site2="{world_site}" active="{active}" solref="0.01 1"/>'
        )
    w.close("equality")

    w.open("<actuator>")
    for h in HINGES:
        kp, kd = gains.get(h.name, (0.0, 0.0))
        lim = limits[h.name]
        gear = f' gear="{_vec(h.axis)} 0 0 0"' if joint_type(h.joint) == "ball" else ""
        w.add(
            f'<general name="{h.name}" class="climber" joint="{h.joint}"{gear} gainprm="{_f(kp)}" '
            f'biasprm="0 {_f(-kp)} {_f(-kd)}" forcerange="{_f(-lim)} {_f(lim)}"/>'
        )
    w.close("actuator")
    w.close("mujoco")
    return w.text()


def scene_xml(
    wall: WallSpec,
    climber_file: str = "climber.xml",
    keyframe_qpos: Iterable[float] | None = None,
    timestep_s: float = 1e-3,
    extra_worldbody: str = "",
) -> str:
    """MJCF of the scene (``scene.xml``): includes ``climber_file`` and adds wall, floor, light, camera.

    Args:
        wall: The wall's size and friction.
        climber_file: File name of the figure's MJCF, relative to the scene file.
        keyframe_qpos: ``qpos`` of the ``start`` keyframe, if known.
        timestep_s: Physics time step written into ``<option>``.
        extra_worldbody: MJCF lines added to the worldbody after the wall (a route's holds).
    """
    half_w, half_t = 0.5 * wall.width_m, 0.5 * wall.thickness_m
    half_h = 0.5 * wall.height_m
    w = _Writer()
    w.open('<mujoco model="wallclimb scene">')
    w.add(f'<include file="{climber_file}"/>')
    w.add('<statistic center="0 0 1.5" extent="3"/>')
    w.add(f'<option timestep="{_f(timestep_s)}" integrator="implicitfast" cone="pyramidal"/>')
    w.open("<visual>")
    w.add('<headlight diffuse="0.5 0.5 0.5" ambient="0.3 0.3 0.3" specular="0 0 0"/>')
    w.add('<global offwidth="1920" offheight="1080" azimuth="210" elevation="-10"/>')
    w.add('<quality shadowsize="2048"/>')
    w.close("visual")
    w.open("<asset>")
    w.add(
        '<texture name="sky" type="skybox" builtin="gradient" rgb1="0.55 0.7 0.9" rgb2="0.1 0.15 0.25" '
        'width="256" height="256"/>'
    )
    w.add(
        '<texture name="floor" type="2d" builtin="checker" rgb1="0.35 0.4 0.35" rgb2="0.28 0.32 0.28" '
        'width="256" height="256" mark="edge" markrgb="0.2 0.2 0.2"/>'
    )
    w.add('<material name="floor" texture="floor" texrepeat="8 8" reflectance="0.05"/>')
    w.add(
        '<texture name="wall" type="2d" builtin="checker" rgb1="0.78 0.72 0.62" rgb2="0.68 0.62 0.52" '
        'width="256" height="256" mark="edge" markrgb="0.35 0.3 0.25"/>'
    )
    w.add(
        f'<material name="wall" texture="wall" texrepeat="{_f(wall.width_m / 0.5)} {_f(wall.height_m / 0.5)}" '
        'texuniform="false"/>'
    )
    w.close("asset")
    w.open("<worldbody>")
    w.add(
        '<light name="sun" pos="-4 -3 8" dir="0.5 0.35 -1" directional="true" diffuse="0.6 0.6 0.6" castshadow="true"/>'
    )
    w.add('<geom name="floor" type="plane" size="0 0 0.05" material="floor" contype="2" conaffinity="1" condim="3"/>')
    # The wall's climbing face is x = 0 (tilted: rotated about its bottom edge, the y axis); the texture
    # (0.5 m checker) shows height climbed.
    a = math.radians(wall.angle_deg)
    tilt = f' euler="0 {_f(-wall.angle_deg)} 0"' if wall.angle_deg else ""

    def on_face(into_m: float, up_m: float) -> tuple[str, str]:  # x, z of a point into_m behind the face, up_m up it
        return _f(into_m * math.cos(a) - up_m * math.sin(a)), _f(into_m * math.sin(a) + up_m * math.cos(a))

    cx, cz = on_face(half_t, half_h) if wall.angle_deg else (_f(half_t), _f(half_h))
    w.add(
        f'<geom name="wall" type="box" pos="{cx} 0 {cz}"{tilt} size="{_f(half_t)} {_f(half_w)} {_f(half_h)}" '
        f'material="wall" contype="2" conaffinity="1" condim="3" friction="{_f(wall.friction)} 0.005 0.0001" '
        f'solref="{_f(WALL_SOLREF[0])} {_f(WALL_SOLREF[1])}" solimp="0.95 0.99 0.001"/>'
    )
    for z in range(1, int(wall.height_m) + 1):  # a thin ruler of metre marks on the wall face
        mx, mz = on_face(-0.001, z) if wall.angle_deg else ("-0.001", str(z))
        w.add(
            f'<geom name="mark_{z}m" type="box" pos="{mx} {_f(-0.45 * half_w)} {mz}"{tilt} size="0.001 0.15 0.01" '
            'rgba="0.8 0.1 0.1 1" contype="0" conaffinity="0" group="1"/>'
        )
    for line in extra_worldbody.splitlines():
        w.add(line)
    w.add('<camera name="side" pos="-3.2 -2.6 2.0" xyaxes="0.63 -0.776 0 0.2 0.16 0.966" mode="fixed"/>')
    w.close("worldbody")
    if keyframe_qpos is not None:
        w.open("<keyframe>")
        w.add(f'<key name="start" qpos="{" ".join(f"{x:.12g}" for x in keyframe_qpos)}"/>')
        w.close("keyframe")
    w.close("mujoco")
    return w.text()


def tracking_camera_xml() -> str:
    """Camera that follows the climber's centre of mass (``trackcom`` on the pelvis subtree)."""
    return '<camera name="track" pos="-3.4 -2.2 0.6" xyaxes="0.55 -0.835 0 0.25 0.165 0.954" mode="trackcom"/>'
