"""The figure's look: visual geoms that make the 15 bodies read as a person (dm_control humanoid style).

These geoms only show the body; they neither collide (``contype = conaffinity = 0``) nor weigh
anything (``density = 0``, and every body has an explicit ``<inertial>`` from
:mod:`~wallclimb.model.anthropometry`, so MuJoCo never derives mass or inertia from geoms). The
collision geoms (simple capsules and a sphere, :mod:`~wallclimb.model.mjcf`) stay as they were, in
geom group 3, hidden by default; the visual geoms are group 2.

Shapes, sized from the segment lengths of the anthropometric tables and body height :math:`H`:
limb segments are capsules (two per segment, thicker near the proximal joint, so the limb tapers),
the trunk an abdomen and a chest ellipsoid over a pelvis ellipsoid, a neck capsule and a head
ellipsoid with a nose that shows where the figure faces, box-like hands (palm, fingers and a thumb)
and feet (a shoe box from heel to toe). Girths are fractions of :math:`H` chosen to match an average
adult's (e.g. chest half-width 0.1 H, thigh radius 0.045 H); they scale with height only, as the
collision radii do.

Each function returns the ``<geom>`` elements of one body, in that body's frame (the figure stands
in the reference pose facing +x, +y its left, +z up).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from wallclimb.model.anthropometry import BodyDimensions

VISUAL_GROUP = 2
COLLISION_GROUP = 3

MATERIALS: dict[str, str] = {
    "skin": "0.85 0.68 0.55 1",
    "shirt": "0.18 0.42 0.68 1",
    "pants": "0.22 0.23 0.3 1",
    "shoe": "0.12 0.12 0.13 1",
    "hair": "0.2 0.14 0.1 1",
    "dark": "0.15 0.15 0.2 1",
}
"""Visual materials (name: rgba)."""


def _v(xs: Sequence[float]) -> str:
    return " ".join(f"{x:.6g}" for x in xs)


def _geom(name: str, kind: str, material: str, size: Sequence[float], **where: Sequence[float]) -> str:
    place = " ".join(f'{k}="{_v(v)}"' for k, v in where.items())
    return f'<geom name="{name}" class="visual" type="{kind}" material="{material}" size="{_v(size)}" {place}/>'


def _capsule(name: str, material: str, a: Sequence[float], b: Sequence[float], radius: float) -> str:
    return _geom(name, "capsule", material, (radius,), fromto=(*a, *b))


def pelvis(dims: BodyDimensions, hip_y_m: float) -> list[str]:
    """Hips and seat: one ellipsoid about the pelvis origin."""
    H = dims.height_m
    return [
        _geom("pelvis_visual", "ellipsoid", "pants", (0.05 * H, hip_y_m + 0.042 * H, 0.058 * H), pos=(-0.008 * H, 0, 0))
    ]


def torso(dims: BodyDimensions, neck_z_m: float, shoulder_y_m: float) -> list[str]:
    """Abdomen and chest ellipsoids, and a shoulder girdle capsule between the shoulder joints."""
    H = dims.height_m
    return [
        _geom("abdomen_visual", "ellipsoid", "shirt", (0.046 * H, 0.07 * H, 0.09 * H), pos=(0, 0, 0.3 * neck_z_m)),
        _geom(
            "chest_visual",
            "ellipsoid",
            "shirt",
            (0.052 * H, shoulder_y_m - 0.012 * H, 0.08 * H),
            pos=(0.004 * H, 0, 0.66 * neck_z_m),
        ),
        _capsule(
            "shoulders_visual",
            "shirt",
            (-0.008 * H, -0.75 * shoulder_y_m, 0.86 * neck_z_m),
            (-0.008 * H, 0.75 * shoulder_y_m, 0.86 * neck_z_m),
            0.035 * H,
        ),
    ]


def head(dims: BodyDimensions, centre_z_m: float) -> list[str]:
    """Neck, head, hair and nose."""
    H = dims.height_m
    r = 0.056 * H
    return [
        _capsule("neck_visual", "skin", (0, 0, -0.01 * H), (0, 0, centre_z_m - 0.5 * r), 0.027 * H),
        _geom("head_visual", "ellipsoid", "skin", (0.95 * r, 0.8 * r, 1.1 * r), pos=(0, 0, centre_z_m)),
        _geom(
            "hair_visual", "ellipsoid", "hair", (0.9 * r, 0.82 * r, 0.6 * r), pos=(-0.12 * r, 0, centre_z_m + 0.55 * r)
        ),
        _geom("nose_visual", "sphere", "skin", (0.18 * r,), pos=(0.95 * r, 0, centre_z_m - 0.05 * r)),
    ]


def upper_arm(dims: BodyDimensions, side: str, length_m: float) -> list[str]:
    """Shoulder cap and a tapering upper arm (sleeve)."""
    H = dims.height_m
    return [
        _geom(f"{side}_shoulder_visual", "sphere", "shirt", (0.029 * H,), pos=(0, 0, -0.008 * H)),
        _capsule(f"{side}_upper_arm_visual", "shirt", (0, 0, -0.01 * H), (0, 0, -0.5 * length_m), 0.027 * H),
        _capsule(f"{side}_upper_arm_lower_visual", "skin", (0, 0, -0.5 * length_m), (0, 0, -length_m), 0.022 * H),
    ]


def forearm(dims: BodyDimensions, side: str, length_m: float) -> list[str]:
    """A forearm thicker below the elbow than at the wrist."""
    H = dims.height_m
    return [
        _capsule(f"{side}_forearm_visual", "skin", (0, 0, 0), (0, 0, -0.45 * length_m), 0.022 * H),
        _capsule(f"{side}_wrist_visual", "skin", (0, 0, -0.45 * length_m), (0, 0, -0.95 * length_m), 0.016 * H),
    ]


def hand(dims: BodyDimensions, side: str, length_m: float) -> list[str]:
    """Palm, fingers and thumb boxes (the hand hangs along -z, palm facing -y on the right side)."""
    H = dims.height_m
    s = 1.0 if side == "left" else -1.0
    palm_h = 0.26 * length_m
    fingers_h = 0.2 * length_m
    return [
        _geom(
            f"{side}_palm_visual", "box", "skin", (0.024 * H, 0.009 * H, palm_h), pos=(0, 0, -0.1 * length_m - palm_h)
        ),
        _geom(
            f"{side}_fingers_visual",
            "box",
            "skin",
            (0.022 * H, 0.007 * H, fingers_h),
            pos=(0, 0, -0.1 * length_m - 2 * palm_h - fingers_h),
        ),
        _capsule(
            f"{side}_thumb_visual",
            "skin",
            (0.018 * H, -s * 0.004 * H, -0.2 * length_m),
            (0.03 * H, -s * 0.008 * H, -0.5 * length_m),
            0.006 * H,
        ),
    ]


def thigh(dims: BodyDimensions, side: str, length_m: float) -> list[str]:
    """A thigh tapering from the hip to the knee."""
    H = dims.height_m
    return [
        _capsule(f"{side}_thigh_visual", "pants", (0, 0, -0.02 * H), (0, 0, -0.5 * length_m), 0.046 * H),
        _capsule(f"{side}_thigh_lower_visual", "pants", (0, 0, -0.5 * length_m), (0, 0, -0.97 * length_m), 0.034 * H),
    ]


def shank(dims: BodyDimensions, side: str, length_m: float) -> list[str]:
    """Calf and a slimmer lower leg down to the ankle."""
    H = dims.height_m
    return [
        _capsule(
            f"{side}_calf_visual", "pants", (-0.004 * H, 0, -0.02 * H), (-0.004 * H, 0, -0.45 * length_m), 0.03 * H
        ),
        _capsule(f"{side}_shin_visual", "pants", (0, 0, -0.45 * length_m), (0, 0, -0.97 * length_m), 0.021 * H),
    ]


def foot(dims: BodyDimensions, side: str, heel_x_m: float, toe_x_m: float, sole_bottom_z_m: float) -> list[str]:
    """A shoe: a box from the heel to the toe, its sole at the collision capsule's bottom."""
    H = dims.height_m
    half_h = 0.02 * H
    return [
        _geom(
            f"{side}_shoe_visual",
            "box",
            "shoe",
            (0.5 * (toe_x_m - heel_x_m), 0.025 * H, half_h),
            pos=(0.5 * (toe_x_m + heel_x_m), 0, sole_bottom_z_m + half_h),
        ),
        _capsule(f"{side}_ankle_visual", "pants", (0, 0, 0.005 * H), (0, 0, sole_bottom_z_m + 1.5 * half_h), 0.02 * H),
    ]


def state_geoms(model: Any, effector: str) -> np.ndarray:
    """The geoms that show an effector's state colour: its body's visual geoms (the hand or shoe), or
    its collision geom in a model (or a trajectory recorded) before the figure had visual geoms."""
    body = model.geom_bodyid[model.geom(effector).id]
    visual = np.flatnonzero((model.geom_bodyid == body) & (model.geom_group == VISUAL_GROUP))
    return visual if len(visual) else np.array([model.geom(effector).id])
