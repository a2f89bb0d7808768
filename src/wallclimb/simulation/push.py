"""A user's push: the one external force wallclimb applies, and only when a person asks for it.

A push is ``data.xfrc_applied`` on the torso (never the root) for :data:`PUSH_DURATION_S` of simulated
time. The studio's ``Push``, the desktop viewer's keys and the tests make pushes; the controller never
does.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wallclimb.errors import InvalidParameterError

PUSH_DURATION_S = 0.2
"""Simulated time a push acts on the torso."""
MAX_PUSH_N = 2000.0
"""Largest push force accepted, N (about three body weights of the reference adult)."""
PUSH_DIRECTIONS: dict[str, tuple[float, float, float]] = {
    "back": (-1.0, 0.0, 0.0),
    "left": (0.0, 1.0, 0.0),
    "right": (0.0, -1.0, 0.0),
    "down": (0.0, 0.0, -1.0),
}
"""World directions of a push, as the climber sees them (facing the wall at +x, z up, left = +y)."""


@dataclass(frozen=True)
class Push:
    """A force on one body until a time."""

    body: int
    force_n: np.ndarray
    """World force, N."""
    until_s: float
    """Simulated time at which it stops."""


def push_force(direction: str, force_n: float) -> np.ndarray:
    """The world force of a push ``direction`` with magnitude ``force_n`` N.

    Raises:
        InvalidParameterError: an unknown direction, or a force that is not in (0, :data:`MAX_PUSH_N`].
    """
    if direction not in PUSH_DIRECTIONS:
        raise InvalidParameterError(f"push direction {direction!r} is not known; allowed: {', '.join(PUSH_DIRECTIONS)}")
    if (
        isinstance(force_n, bool)
        or not isinstance(force_n, (int, float))
        or not math.isfinite(force_n)
        or not 0 < force_n <= MAX_PUSH_N
    ):
        raise InvalidParameterError(f"push force {force_n!r} N must be a number > 0 and <= {MAX_PUSH_N:g} N")
    return float(force_n) * np.array(PUSH_DIRECTIONS[direction])
