"""Segment masses, lengths, centres of mass and inertias of the climber (paper Sec. III).

Source: D. A. Winter, *Biomechanics and Motor Control of Human Movement*, 4th ed., Wiley, 2009,
Table 4.1 (segment mass fractions, centre-of-mass location, radius of gyration about the centre of
mass) and Fig. 4.1 (segment lengths as fractions of body height, after Drillis & Contini, 1966).

Everything scales with two numbers: lengths with ``height_m`` and masses with ``mass_kg``. Inertias
follow as :math:`I = m (\\rho L)^2` about the transverse axes (Winter's radius of gyration
:math:`\\rho` times segment length :math:`L`) and :math:`I = m r^2 / 2` about the long axis, with
:math:`r` the segment's collision radius.

Frame: the figure stands in the anatomical reference pose facing :math:`+x` (the wall), :math:`+y` is
its left, :math:`+z` up; all fractions below are of body height, measured from the floor.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from wallclimb.errors import InvalidParameterError

DEFAULT_HEIGHT_M = 1.75
DEFAULT_MASS_KG = 70.0
HEIGHT_RANGE_M = (1.4, 2.1)
MASS_RANGE_KG = (40.0, 130.0)

# Winter (2009) Table 4.1: fraction of total body mass. Torso = thorax + abdomen (0.216 + 0.139);
# pelvis 0.142; head = head and neck. The fifteen fractions sum to exactly 1.
MASS_FRACTION: dict[str, float] = {
    "pelvis": 0.142,
    "torso": 0.355,
    "head": 0.081,
    "upper_arm": 0.028,
    "forearm": 0.016,
    "hand": 0.006,
    "thigh": 0.100,
    "shank": 0.0465,
    "foot": 0.0145,
}

# Winter (2009) Table 4.1: radius of gyration about the segment's centre of mass / segment length.
RADIUS_OF_GYRATION: dict[str, float] = {
    "pelvis": 0.31,
    "torso": 0.31,
    "head": 0.495,
    "upper_arm": 0.322,
    "forearm": 0.303,
    "hand": 0.297,
    "thigh": 0.323,
    "shank": 0.302,
    "foot": 0.475,
}

# Winter (2009) Table 4.1: centre of mass from the proximal joint / segment length.
COM_FROM_PROXIMAL: dict[str, float] = {
    "upper_arm": 0.436,
    "forearm": 0.430,
    "hand": 0.506,
    "thigh": 0.433,
    "shank": 0.433,
    "foot": 0.50,
}

# Winter (2009) Fig. 4.1 (Drillis & Contini): landmark heights / body height.
SHOULDER_HEIGHT = 0.818
NECK_HEIGHT = 0.845  # C7/T1, just above the shoulder joints
SPINE_HEIGHT = 0.600  # L4/L5, the pelvis-torso joint
HIP_HEIGHT = 0.530
KNEE_HEIGHT = 0.285
ANKLE_HEIGHT = 0.039
UPPER_ARM_LENGTH = 0.186
FOREARM_LENGTH = 0.146
HAND_LENGTH = 0.108
FOOT_LENGTH = 0.152
FOOT_HEEL_BEHIND_ANKLE = 0.039  # part of the foot length behind the ankle joint
HEAD_LENGTH = 1.0 - NECK_HEIGHT
# Joint centres from the mid-sagittal plane (half the centre-to-centre distance).
SHOULDER_HALF_WIDTH = 0.108
HIP_HALF_WIDTH = 0.050


@dataclass(frozen=True)
class Segment:
    """One rigid body part.

    Lengths are metres, mass kilograms, inertia kg m^2 in the body frame (principal axes aligned with
    the body frame in the reference pose).
    """

    name: str
    """Body part, e.g. ``"upper_arm"`` (side-free)."""
    length_m: float
    """Distance from the proximal to the distal joint (or the segment's extent)."""
    mass_kg: float
    """Winter's mass fraction times the body mass."""
    radius_m: float
    """Radius of the collision capsule."""
    inertia_kg_m2: tuple[float, float, float]
    """Diagonal inertia about the centre of mass (x, y, z of the body frame)."""


@dataclass(frozen=True)
class BodyDimensions:
    """The climber's size: every length and mass of the model follows from these two numbers."""

    height_m: float = DEFAULT_HEIGHT_M
    """Standing height, metres; allowed range :data:`HEIGHT_RANGE_M`."""
    mass_kg: float = DEFAULT_MASS_KG
    """Total body mass, kilograms; allowed range :data:`MASS_RANGE_KG`."""

    def __post_init__(self) -> None:
        check_range("height_m", self.height_m, HEIGHT_RANGE_M, "m")
        check_range("mass_kg", self.mass_kg, MASS_RANGE_KG, "kg")

    def length(self, fraction: float) -> float:
        """A length given as a fraction of body height, in metres."""
        return fraction * self.height_m

    def segment(self, name: str) -> Segment:
        """Mass, length, radius and inertia of one body part."""
        length_fraction, radius_fraction = _SEGMENT_SIZE[name]
        length = self.length(length_fraction)
        radius = self.length(radius_fraction)
        mass = MASS_FRACTION[name] * self.mass_kg
        transverse = mass * (RADIUS_OF_GYRATION[name] * length) ** 2
        axial = 0.5 * mass * radius**2
        if name == "foot":  # the foot's long axis is x
            inertia = (axial, transverse, transverse)
        elif name in ("pelvis", "torso"):  # wide segments: the y extent dominates the x inertia
            width = self.length(2 * SHOULDER_HALF_WIDTH if name == "torso" else 2 * HIP_HALF_WIDTH + 0.06)
            inertia = (
                transverse + mass * width**2 / 12,
                transverse,
                mass * (width**2 + (2 * radius) ** 2) / 12,
            )
        else:
            inertia = (transverse, transverse, axial)
        return Segment(name, length, mass, radius, inertia)


# (length, collision radius) as fractions of height.
_SEGMENT_SIZE: dict[str, tuple[float, float]] = {
    "pelvis": (SPINE_HEIGHT - HIP_HEIGHT + 0.03, 0.060),
    "torso": (NECK_HEIGHT - SPINE_HEIGHT, 0.070),
    "head": (HEAD_LENGTH, 0.056),
    "upper_arm": (UPPER_ARM_LENGTH, 0.024),
    "forearm": (FOREARM_LENGTH, 0.020),
    "hand": (HAND_LENGTH, 0.014),
    "thigh": (HIP_HEIGHT - KNEE_HEIGHT, 0.036),
    "shank": (KNEE_HEIGHT - ANKLE_HEIGHT, 0.028),
    "foot": (FOOT_LENGTH, 0.016),
}


def check_range(name: str, value: float, allowed: tuple[float, float], unit: str) -> None:
    """Raise :class:`InvalidParameterError` unless ``allowed[0] <= value <= allowed[1]``."""
    low, high = allowed
    if not (isinstance(value, (int, float)) and math.isfinite(value) and low <= value <= high):
        raise InvalidParameterError(f"{name}={value!r} is outside the allowed range {low:g}..{high:g} {unit}")
