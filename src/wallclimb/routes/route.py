"""Route data: holds on the wall face, hold kinds and their strength, the wall's size and angle.

A hold's position is given in the wall's own frame: ``y_m`` across the face (0 = the climber's start
line, +y the climber's left) and ``z_m`` up the face from its bottom edge. The wall is tilted about its
bottom edge by ``angle_deg`` (0 vertical, > 0 overhanging, < 0 slab).

Default hold strength (:data:`DEFAULT_KINDS`). ``hand_pull_bw`` is the largest pull one hand sustains on
the hold, in body weights, for a recreational climber:

- ``jug`` 1.0: on a large hold a one-arm hang carries about the whole body weight.
- ``crimp`` 0.5: on a 20-25 mm edge, finger strength of lower-grade and intermediate climbers is
  about half their body weight per hand.

These are round values chosen by us inside the ranges of the climbing-physiology literature (Watts
2004, "Physiology of difficult rock climbing", Eur J Appl Physiol 91:361-372; Balas et al. 2012,
"Hand-arm strength and endurance as predictors of climbing performance", Eur J Sport Sci 12:16-25);
a route file may override them (``[kinds.<kind>]``).
- ``foot`` 0: a foothold only takes a push (feet never pull, whatever the kind).

``radius_m`` is the capture radius (a grip forms only within it) and ``friction`` the coefficient of
the hold's friction cone along the wall face.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

from wallclimb.errors import RouteError

HOLD_KINDS: tuple[str, ...] = ("jug", "crimp", "foot")
"""Kinds of holds; the integer code of a kind in trajectory files is its index here."""
HAND_KINDS: tuple[str, ...] = ("jug", "crimp")
"""Kinds a hand can use (feet use every kind)."""
WALL_ANGLE_RANGE_DEG = (-30.0, 30.0)
MIN_HOLD_SEPARATION_M = 0.01
"""Two holds whose points on the face lie closer than this cannot be told apart: a grip stays within
1 cm of its hold, so such a grip would be on both. A route with such a pair is refused, and so is a
route whose holds all lie within this of one height (it has no way up)."""
KIND_COLOURS: Mapping[str, tuple[float, float, float]] = MappingProxyType(
    {"jug": (0.15, 0.65, 0.25), "crimp": (0.95, 0.6, 0.1), "foot": (0.2, 0.4, 0.9)}
)
"""RGB of each kind's hold geoms."""


@dataclass(frozen=True)
class HoldKind:
    """Strength and size of one kind of hold."""

    hand_pull_bw: float
    """Largest pull one hand can sustain on it, in body weights (0: hands cannot use it)."""
    radius_m: float
    """Capture radius: an effector grips only within this distance of the hold."""
    friction: float
    """Friction coefficient of the hold along the wall face."""

    def __post_init__(self) -> None:
        for name, value, low, high in (
            ("hand_pull_bw", self.hand_pull_bw, 0.0, 5.0),
            ("radius_m", self.radius_m, 0.01, 0.3),
            ("friction", self.friction, 0.0, 3.0),
        ):
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise RouteError(f"{name}: must be a number, got {value!r}; allowed: {low:g} to {high:g}")
            if not low <= value <= high:
                raise RouteError(f"{name}: {value!r} is out of range; allowed: {low:g} to {high:g}")


DEFAULT_KINDS: Mapping[str, HoldKind] = MappingProxyType(
    {
        "jug": HoldKind(hand_pull_bw=1.0, radius_m=0.08, friction=1.0),
        "crimp": HoldKind(hand_pull_bw=0.5, radius_m=0.05, friction=0.8),
        "foot": HoldKind(hand_pull_bw=0.0, radius_m=0.07, friction=0.9),
    }
)


@dataclass(frozen=True)
class Hold:
    """One hold on the wall face."""

    id: str
    y_m: float
    """Across the wall face (m), 0 = the start line, +y the climber's left."""
    z_m: float
    """Up the wall face from its bottom edge (m)."""
    kind: str = "jug"

    def usable_by(self, effector: str) -> bool:
        """Hands use jugs and crimps, feet every kind."""
        return effector.endswith("foot") or self.kind in HAND_KINDS


@dataclass(frozen=True)
class Route:
    """A climbing route: holds, kinds, and optionally the wall and the start holds."""

    name: str
    holds: tuple[Hold, ...]
    description: str = ""
    kinds: Mapping[str, HoldKind] = field(default_factory=lambda: DEFAULT_KINDS)
    wall_height_m: float | None = None
    """Wall height the route is set on (``None``: the command line's or the default)."""
    angle_deg: float | None = None
    """Wall angle the route is set on (``None``: the command line's or 0)."""
    start: tuple[str, str, str, str] | None = None
    """Start hold ids of right hand, left hand, right foot, left foot (``None``: chosen automatically)."""

    def __post_init__(self) -> None:
        if not self.holds:
            raise RouteError(f"route {self.name!r}: has no holds; add at least one [[hold]]")
        seen: dict[str, int] = {}
        for i, h in enumerate(self.holds):
            if h.id in seen:
                raise RouteError(f"hold[{i}].id: {h.id!r} is already the id of hold[{seen[h.id]}]; ids must be unique")
            seen[h.id] = i
            if h.kind not in HOLD_KINDS:
                raise RouteError(f"hold[{i}].kind: unknown kind {h.kind!r}; allowed: {', '.join(HOLD_KINDS)}")
        if set(self.kinds) != set(HOLD_KINDS):
            raise RouteError(f"kinds: must define exactly {', '.join(HOLD_KINDS)}")
        if self.angle_deg is not None and not WALL_ANGLE_RANGE_DEG[0] <= self.angle_deg <= WALL_ANGLE_RANGE_DEG[1]:
            raise RouteError(
                f"wall.angle_deg: {self.angle_deg!r} is out of range; allowed: "
                f"{WALL_ANGLE_RANGE_DEG[0]:g} to {WALL_ANGLE_RANGE_DEG[1]:g} degrees"
            )
        if self.start is not None:
            for effector, hold_id in zip(
                ("right_hand", "left_hand", "right_foot", "left_foot"), self.start, strict=True
            ):
                if hold_id not in seen:
                    raise RouteError(f"start: {effector}'s hold {hold_id!r} is not the id of any hold")
                if not self.holds[seen[hold_id]].usable_by(effector):
                    raise RouteError(
                        f"start: {effector} cannot use hold {hold_id!r} (a foot hold); hands use jug, crimp"
                    )
            if len(set(self.start)) != 4:
                raise RouteError("start: the four effectors need four different holds")
        self._check_apart()

    def _check_apart(self) -> None:
        """Refuse holds that cannot be told apart: two at one point, or all at one height."""
        yz = [(h.y_m, h.z_m) for h in self.holds]
        order = sorted(range(len(yz)), key=lambda i: yz[i][1])
        for a, i in enumerate(order):  # sweep up the face: only pairs within the separation in z
            for j in order[a + 1 :]:
                if yz[j][1] - yz[i][1] >= MIN_HOLD_SEPARATION_M:
                    break
                gap = math.hypot(yz[j][0] - yz[i][0], yz[j][1] - yz[i][1])
                if gap < MIN_HOLD_SEPARATION_M:
                    first, second = sorted((i, j))
                    raise RouteError(
                        f"hold[{second}]: at the same point as hold[{first}] ({self.holds[second].id!r} and "
                        f"{self.holds[first].id!r}, {gap * 100:.1f} cm apart); holds must be at least "
                        f"{MIN_HOLD_SEPARATION_M * 100:g} cm apart on the face"
                    )
        if len(yz) > 1:
            low, high = yz[order[0]][1], yz[order[-1]][1]
            if high - low < MIN_HOLD_SEPARATION_M:
                raise RouteError(
                    f"hold: all {len(yz)} holds lie at one height (z = {low:g} m); a route climbs up the face, "
                    f"so its holds need different heights (z)"
                )

    def index(self, hold_id: str) -> int:
        """Index of the hold with ``hold_id``."""
        for i, h in enumerate(self.holds):
            if h.id == hold_id:
                return i
        raise KeyError(hold_id)

    @property
    def top_index(self) -> int:
        """The highest hold a hand can use (topped out = a hand holds it)."""
        hand = [i for i, h in enumerate(self.holds) if h.kind in HAND_KINDS]
        if not hand:
            raise RouteError(f"route {self.name!r}: has no hand hold (jug or crimp)")
        return max(hand, key=lambda i: self.holds[i].z_m)
