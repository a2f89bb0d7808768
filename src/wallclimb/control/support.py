"""Grip support: the holding limbs carry the trunk and keep it facing the wall (extends paper Sec. V-C).

The paper compensates gravity limb by limb. A climber's trunk, though, is a floating root held up
only through its grips, so the limbs that hold must also carry it. We ask the grips for the forces
:math:`f_e` (wall on effector, world frame) that would give the whole body a desired wrench about
its centre of mass :math:`c`:

.. math::

    \\sum_e f_e = M g_{up} + F_p, \\qquad \\sum_e (p_e - c) \\times f_e = T_p

i.e. carry the full weight :math:`M g_{up}` plus a posture correction: :math:`F_p` keeps the centre
of mass at its start distance from the wall and over its start line (the climb goes straight up),
:math:`T_p` keeps the torso upright and facing the wall,

.. math::

    F_{p,x} = -k_x (c_x - x^*) - d_x \\dot c_x, \\quad F_{p,y} = -k_y (c_y - y^*) - d_y \\dot c_y,
    \\quad T_p = k_r\\, e_R - d_r\\, \\omega_{torso}

with :math:`e_R = \\tfrac12 \\sum_i R_i \\times \\hat e_i` the small-angle rotation from the torso's
frame :math:`R` to the wall-facing frame. We take the weighted least-norm solution
:math:`f = W A^T (A W A^T + \\epsilon I)^{-1} b` (one point per hand grip, two per foot grip,
toe and heel; feet weighted :attr:`SupportGains.leg_weight` times the hands: legs are stronger)
and emulate the *reaction* through every DOF between the root and each grip (Eq. 2):

.. math:: \\tau^s = -\\sum_e J_e^T f_e

These are joint torques only: nothing is applied to the root. With one or two grips the equations
hold only in the least-squares sense (no moment about the line through two grips), and the wall's
contact carries the rest.

That weighted least-norm distribution is :attr:`SupportGains.distribution` ``"least-norm"``. The
default, ``"effort"``, takes instead the grip forces that need the least joint effort relative to
each joint's strength, within each grip's limits (:mod:`wallclimb.control.grip_distribution`).

:class:`GripSupport` holds the gains, the targets and the grip layouts (:meth:`GripSupport.layout`,
built when a grip is taken or released); the per-tick law runs in the C kernel (``wc_wrench``,
``wc_support``, ``wc_distribute``). ``tests/oracles/support.py`` writes it out in numpy.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wallclimb.control import grip_distribution as gd
from wallclimb.control.config import DISTRIBUTIONS
from wallclimb.control.grip_distribution import EffectorLimit
from wallclimb.control.grip_layout import GripLayout
from wallclimb.errors import InvalidParameterError
from wallclimb.model.climber import GRAVITY_MPS2, ClimberModel


@dataclass(frozen=True)
class SupportGains:
    """Posture gains of the grip support (per kg of body mass, so any size behaves alike)."""

    leg_weight: float = 3.0
    """How much more of the load a holding foot is asked to carry than a holding hand."""
    wall_distance_kp: float = 20.0
    """:math:`k_x` per kg, N/m/kg: keeps the centre of mass at its start distance from the wall."""
    wall_distance_kd: float = 6.0
    """:math:`d_x` per kg, N s/m/kg."""
    lateral_kp: float = 10.0
    """:math:`k_y` per kg, N/m/kg: keeps the centre of mass over its start line (the climb goes up)."""
    lateral_kd: float = 6.0
    """:math:`d_y` per kg, N s/m/kg."""
    orientation_kp: float = 12.0
    """:math:`k_r` per kg, N m/rad/kg: keeps the torso upright and facing the wall."""
    orientation_kd: float = 2.4
    """:math:`d_r` per kg, N m s/rad/kg."""
    distribution: str = "effort"
    """``"effort"``: least joint effort within the grips' limits; ``"least-norm"``: the weighted
    least-norm forces (legs :attr:`leg_weight` times the hands), closest to the paper."""
    support_priority: float = 1000.0
    """:math:`\\pi` of the vertical force row of the effort solve (carrying the weight comes first)."""
    posture_priority: float = 300.0
    """:math:`\\pi` of the horizontal force rows (posture: wall distance, start line)."""
    moment_priority: float = 30.0
    """:math:`\\pi` of the moment rows (posture: the torso upright and facing the wall)."""
    force_regularisation: float = 1e-3
    """:math:`\\rho`: cost of a force of one body weight at a point, in the units of a joint at its strength."""
    hand_cap_bw: float = 1.0
    """Largest force the effort solve asks of a hand, body weights (goal: peaks <= 1.2, docs/effort.md; inf: none)."""
    foot_cap_bw: float = 1.3
    """Largest force the effort solve asks of a foot, body weights (goal: peaks <= 1.5, docs/effort.md; inf: none)."""
    effort_weight: float = 1.0
    """:math:`\\alpha` of the effort term while three or four effectors hold (0: least-norm within the limits)."""
    two_grip_effort_weight: float = 1.0
    """:math:`\\alpha` of the effort term while only two effectors hold (1: effort-optimal as with three
    or four; 0: least-norm within the limits)."""
    hold_margin: float = 0.8
    """With grip strength: a hand is asked at most this share of its hold's pull, a foot's ledge
    friction is this share of the hold's."""

    def __post_init__(self) -> None:
        if self.distribution not in DISTRIBUTIONS:
            raise InvalidParameterError(
                f"support distribution must be one of {', '.join(DISTRIBUTIONS)}, got {self.distribution!r}"
            )
        for name in (
            "support_priority",
            "posture_priority",
            "moment_priority",
            "force_regularisation",
            "hand_cap_bw",
            "foot_cap_bw",
        ):
            if not getattr(self, name) > 0.0:
                raise InvalidParameterError(f"support gain {name} must be > 0, got {getattr(self, name)}")
        for name in ("effort_weight", "two_grip_effort_weight"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise InvalidParameterError(f"support {name} must lie in [0, 1], got {getattr(self, name)}")
        if not 0.0 < self.hold_margin <= 1.0:
            raise InvalidParameterError(f"support hold_margin must lie in (0, 1], got {self.hold_margin}")


class GripSupport:
    """The grip support's gains, targets and layouts (the kernel computes :math:`f_e` and :math:`\\tau^s`)."""

    def __init__(self, climber: ClimberModel, gains: SupportGains | None = None, wall_distance_m: float = 0.3) -> None:
        self._c = climber
        self.gains = gains or SupportGains()
        mass = climber.total_mass_kg
        self._weight_n = GRAVITY_MPS2 * mass
        self._kx = self.gains.wall_distance_kp * mass
        self._dx = self.gains.wall_distance_kd * mass
        self._ky = self.gains.lateral_kp * mass
        self._dy = self.gains.lateral_kd * mass
        self._kr = self.gains.orientation_kp * mass
        self._dr = self.gains.orientation_kd * mass
        self.wall_distance_m = wall_distance_m
        """:math:`-x^*`: desired distance of the centre of mass in front of the wall."""
        self.line_y_m = 0.0
        """:math:`y^*`: the vertical line the centre of mass is kept over."""
        self.hands_only_effort_weight = 0.0
        """The effort weight :math:`\\alpha` while both hands and no foot grip (0: ``two_grip_effort_weight``;
        the controller configuration's ``hang_effort_weight`` while its effort shaping says so; call
        :meth:`invalidate` after a change)."""
        self._hands_only = tuple(e.name.endswith("hand") for e in climber.effectors)
        leg = np.array([e.name.endswith("foot") for e in climber.effectors])
        # Gripping points per effector: (world grip site, body, weight); a foot's weight is split over
        # its toe and heel.
        self._points: list[list[tuple[int, int, float]]] = []
        for e, is_leg in zip(climber.effectors, leg, strict=True):
            weight = (self.gains.leg_weight if is_leg else 1.0) / len(e.grip_world_sites)
            self._points.append([(site, e.body, weight) for site in e.grip_world_sites])
        self._layouts: dict[tuple[bool, ...], GripLayout | None] = {}
        # The effort solve (grip_distribution): strengths, wrench weights, limits, wall frame.
        self.inv_limit = 1.0 / climber.model.actuator_forcerange[:, 1].copy()
        self.wrench_weights = gd.wrench_weights(
            self._weight_n, self.gains.support_priority, self.gains.posture_priority, self.gains.moment_priority
        )
        self.regularisation = self.gains.force_regularisation / self._weight_n**2
        self.human_caps_n = np.where(leg, self.gains.foot_cap_bw, self.gains.hand_cap_bw) * self._weight_n
        """The human caps on what the solve asks of each effector (N)."""
        self.limits: list[EffectorLimit] = [EffectorLimit(float(cap)) for cap in self.human_caps_n]
        """What the solve may ask of each effector now (:meth:`set_limits`)."""
        self.normal = np.array([-1.0, 0.0, 0.0])
        self.up = np.array([0.0, 0.0, 1.0])
        self.lateral = np.array([0.0, 1.0, 0.0])

    def set_limits(self, holds: list[EffectorLimit | None], normal: np.ndarray, up: np.ndarray) -> None:
        """Grip strength for the effort solve: per effector its hold's limit (None: the human cap only).

        A hold's cap is combined with the human cap (the smaller counts); call before the grips' layout
        is taken (it invalidates the cached layouts).
        """
        self.normal = np.asarray(normal, dtype=float).copy()
        self.up = np.asarray(up, dtype=float).copy()
        self.limits = [
            EffectorLimit(float(cap))
            if hold is None
            else EffectorLimit(min(float(cap), hold.cap_n), hold.ledge_friction)
            for cap, hold in zip(self.human_caps_n, holds, strict=True)
        ]
        self.invalidate()

    def invalidate(self) -> None:
        """Forget the cached grip layouts (call whenever a grip is taken or released)."""
        self._layouts.clear()

    def layout(self, holding: tuple[bool, ...]) -> GripLayout | None:
        """The gripping points of a holding pattern and everything of the solve that depends only on them."""
        cached = self._layouts.get(holding)
        if cached is None and any(holding):
            site_pos = self._c.model.site_pos
            points: list[list[float]] = []
            weights: list[float] = []
            groups: list[tuple[int, int, int, int]] = []
            for i, held in enumerate(holding):
                if held:
                    groups.append((i, self._points[i][0][1], len(points), len(self._points[i])))
                    for grip_site, _, w in self._points[i]:
                        points.append(site_pos[grip_site].tolist())
                        weights.append(w)
            cached = GripLayout(points, weights, groups)
            effector_of_point = np.zeros(len(points), dtype=np.int32)
            for i, _, first, count in groups:
                effector_of_point[first : first + count] = i
            cached.point_effector = effector_of_point
            cached.rows = [
                (i, direction, bound)
                for i, held in enumerate(holding)
                if held
                for direction, bound in gd.effector_rows(self.limits[i], self.normal, self.up, self.lateral)
            ]
            cached.effort_weight = self.gains.effort_weight if sum(holding) >= 3 else self.gains.two_grip_effort_weight
            if self.hands_only_effort_weight and holding == self._hands_only:
                cached.effort_weight = self.hands_only_effort_weight
            cached.caps = np.array(
                [lim.cap_n if held else math.inf for lim, held in zip(self.limits, holding, strict=True)]
            )
            self._layouts[holding] = cached
        return cached
