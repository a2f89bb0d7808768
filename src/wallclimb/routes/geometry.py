"""The wall's own frame and the holds' place in the world.

The wall is tilted by :math:`\\alpha` (``angle_deg``) about its bottom edge, the world's y axis
through the origin. Its face is spanned by the across-face axis :math:`\\hat y = (0, 1, 0)` and the
up-face axis :math:`\\hat u`, and its outward normal :math:`\\hat n` points at the climber:

.. math:: \\hat u = (-\\sin\\alpha, 0, \\cos\\alpha), \\qquad \\hat n = (-\\cos\\alpha, 0, -\\sin\\alpha)

so a hold at face coordinates :math:`(y, z)` is at :math:`p = y \\hat y + z \\hat u` (for
:math:`\\alpha = 0`: the plane :math:`x = 0`, up is +z, the climber at :math:`x < 0`). An
overhang (:math:`\\alpha > 0`) leans its top over the climber.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wallclimb.routes.route import HOLD_KINDS, KIND_COLOURS, Route

HOLD_HALF_SIZE_M = {"jug": (0.035, 0.06, 0.04), "crimp": (0.015, 0.05, 0.015), "foot": (0.02, 0.035, 0.02)}
"""Half-sizes of each kind's ellipsoid (out of the face, across, up): drawn only, they do not collide."""


@dataclass(frozen=True)
class WallFrame:
    """Face axes of a wall tilted by ``angle_deg`` about its bottom edge."""

    angle_deg: float = 0.0

    @property
    def up(self) -> np.ndarray:
        """:math:`\\hat u`, up the face."""
        a = math.radians(self.angle_deg)
        return np.array([-math.sin(a), 0.0, math.cos(a)])

    @property
    def normal(self) -> np.ndarray:
        """:math:`\\hat n`, out of the face towards the climber."""
        a = math.radians(self.angle_deg)
        return np.array([-math.cos(a), 0.0, -math.sin(a)])

    @property
    def disc_mat(self) -> np.ndarray:
        """Row-major 3x3 rotation (9 values) with columns :math:`(-\\hat u, \\hat y, -\\hat n)`: a disc's z axis
        onto the face's inward normal, so that a marker lies flat on the face (the video, the viewer)."""
        a = math.radians(self.angle_deg)
        return np.array([[math.sin(a), 0.0, math.cos(a)], [0.0, 1.0, 0.0], [-math.cos(a), 0.0, math.sin(a)]]).ravel()

    def world(self, y_m: float, z_m: float, out_m: float = 0.0) -> np.ndarray:
        """World point at face coordinates ``(y, z)``, ``out_m`` in front of the face."""
        return np.array([0.0, y_m, 0.0]) + z_m * self.up + out_m * self.normal

    def face(self, p: np.ndarray) -> tuple[float, float, float]:
        """``(y, z, out)`` face coordinates of world point ``p``."""
        p = np.asarray(p, dtype=float)
        return float(p[1]), float(p @ self.up), float(p @ self.normal)


@dataclass(frozen=True)
class RouteSetup:
    """A route placed on a wall, with the start hold of each effector."""

    route: Route
    frame: WallFrame
    start: tuple[int, int, int, int]
    """Index of each effector's start hold (effector order)."""


def hold_points(route: Route, frame: WallFrame) -> np.ndarray:
    """(n, 3) world position of each hold's point on the face."""
    return np.array([frame.world(h.y_m, h.z_m) for h in route.holds])


def hold_kind_codes(route: Route) -> np.ndarray:
    """(n,) index of each hold's kind in :data:`~wallclimb.routes.route.HOLD_KINDS`."""
    return np.array([HOLD_KINDS.index(h.kind) for h in route.holds], dtype=np.int8)


def holds_xml(route: Route, frame: WallFrame) -> str:
    """``<geom>`` lines of the holds, coloured by kind, for the scene's worldbody (visual only).

    Each is an ellipsoid half sunk into the face (``contype = conaffinity = 0``: the grips are
    constraints; the wall's face carries the contacts), in group 1 like the wall's metre marks.
    """
    a = frame.angle_deg
    lines = []
    for i, h in enumerate(route.holds):
        sx, sy, sz = HOLD_HALF_SIZE_M[h.kind]
        p = frame.world(h.y_m, h.z_m, 0.4 * sx)
        r, g, b = KIND_COLOURS[h.kind]
        lines.append(
            f'<geom name="hold_{i}" type="ellipsoid" pos="{p[0]:.6g} {p[1]:.6g} {p[2]:.6g}" euler="0 {-a:.6g} 0" '
            f'size="{sx:.6g} {sy:.6g} {sz:.6g}" rgba="{r:g} {g:g} {b:g} 1" contype="0" conaffinity="0" group="1"/>'
        )
    return "\n".join(lines)
