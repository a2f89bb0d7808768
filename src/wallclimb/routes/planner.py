"""Contact before motion: which hold a swinging limb reaches for (chosen when the swing starts).

Everything is measured in the wall's face coordinates :math:`(y, z)` (:mod:`wallclimb.routes.geometry`).
For a limb with root joint (shoulder or hip) at :math:`r`, current effector point :math:`p` and reach
:math:`R` (the distance from the root joint to the effector site with the limb straight, measured on
the compiled model), a hold :math:`h` is a candidate when

- the limb can use it (hands: jug, crimp; feet: any) and no other limb holds or reaches for it;
- it is within reach: :math:`|h - r| \\le \\rho R` in 3-D, :math:`\\rho` = :data:`REACH_FRACTION`
  (:data:`REREACH_FRACTION` for a re-reach, which skips the next condition);
- it keeps the body supported: a hand's hold is not below its shoulder by more than
  :math:`0.3 R`, a foot's is at least :data:`FOOT_BELOW_HIP` :math:`R` below its hip (the knee
  stays off the wall), and both stay on the limb's own side of the body line (no crossing).

Among the candidates the planner takes the one that best moves the climb upward,

.. math:: s(h) = h_z - w_y\\, |h_y - y^*|,

where :math:`y^*` is the limb's own line (its root joint's :math:`y`, or for the hands a little
outside the shoulder) and :math:`w_y` = :data:`LATERAL_WEIGHT`; but a hand takes the route's top hold
whenever it is a candidate (topped out = a hand holds it: on a route whose top row has several holds at
the same height, the score alone kept the hands on the row's holds nearest their lines, off the top
hold, for the rest of the run). A re-reach (after a broken grip or a
reach that did not arrive) takes the candidate nearest the effector instead. ``None``: no hold.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

REACH_FRACTION = 1.1
"""A hold is within reach up to this fraction of the straight limb's length from the root joint where it
is now: the body moves towards the hold while the limb swings and reaches (the spine bends, the other
limbs' Moving lifts it), which the straight limb from the root joint's current position does not count.
Measured on the route matrix: 0.9 and 1.0 reached for holds too close to climb well (3 and 12 of 60 runs
passed), 1.1 and 1.2 passed 24 and 25 (docs/routes.md)."""
STUCK_REACH_FRACTION = 1.2
"""A hand whose swing finds no hold but its own within :data:`REACH_FRACTION` looks this far (a
deadlock on the route otherwise: measured on the route matrix, 3 of its 4 runs out of time topped out,
docs/routes.md)."""
REREACH_FRACTION = 1.15
"""A re-reach (the body may move towards the hold while it reaches) looks this far."""
FOOT_BELOW_HIP = 0.35
"""A foot's hold lies at least this fraction of the leg's reach below the hip."""
HAND_BELOW_SHOULDER = 0.3
"""A hand's hold lies at most this fraction of the arm's reach below the shoulder."""
LATERAL_WEIGHT = 0.6
"""Metres of height a hold is worth per metre it lies off the limb's own line."""
HAND_LINE_OFFSET_M = 0.08
"""The hands' own line lies this far outside the shoulders."""


@dataclass(frozen=True)
class LimbGeometry:
    """Where a limb is now, in face coordinates (m), and how far it reaches."""

    effector: str
    root_yz: tuple[float, float]
    root_out_m: float
    """The root joint's distance in front of the face."""
    effector_yz: tuple[float, float]
    reach_m: float
    body_y_m: float
    """The body's line (the pelvis's y)."""


def candidates(
    limb: LimbGeometry,
    hold_yz: np.ndarray,
    usable: np.ndarray,
    free: np.ndarray,
    rereach: bool = False,
    reach_fraction: float = REACH_FRACTION,
) -> np.ndarray:
    """Boolean mask of the holds the limb may reach for now (``rereach``: within reach only).

    ``reach_fraction``: the reach :math:`\\rho` of a swing (a re-reach uses :data:`REREACH_FRACTION`).
    """
    ry, rz = limb.root_yz
    d = np.sqrt((hold_yz[:, 0] - ry) ** 2 + (hold_yz[:, 1] - rz) ** 2 + limb.root_out_m**2)
    ok = usable & free & (d <= (REREACH_FRACTION if rereach else reach_fraction) * limb.reach_m)
    if rereach:
        return ok
    side = 1.0 if limb.effector.startswith("left") else -1.0
    ok &= side * (hold_yz[:, 0] - limb.body_y_m) >= -0.05  # its own side of the body line (5 cm slack)
    if limb.effector.endswith("hand"):
        ok &= hold_yz[:, 1] >= rz - HAND_BELOW_SHOULDER * limb.reach_m
    else:
        ok &= hold_yz[:, 1] <= rz - FOOT_BELOW_HIP * limb.reach_m
    return ok


def choose_hold(
    limb: LimbGeometry,
    hold_yz: np.ndarray,
    usable: np.ndarray,
    free: np.ndarray,
    nearest: bool = False,
    goal: int = -1,
    reach_fraction: float = REACH_FRACTION,
) -> int | None:
    """Index of the hold the limb reaches for, or ``None`` if no hold is within reach.

    Args:
        limb: The limb's geometry now.
        hold_yz: (n, 2) face coordinates of every hold.
        usable: (n,) whether this limb can use each hold (by kind).
        free: (n,) whether no other limb holds or reaches for it.
        nearest: Re-reach: the candidate nearest the effector, not the best for the climb.
        goal: The route's top hold (-1: none): taken first whenever it is a candidate.
        reach_fraction: A swing's reach as a fraction of the straight limb (not for a re-reach).
    """
    ok = candidates(limb, hold_yz, usable, free, rereach=nearest, reach_fraction=reach_fraction)
    if not ok.any():
        return None
    if not nearest and goal >= 0 and ok[goal]:
        return goal
    idx = np.flatnonzero(ok)
    if nearest:
        ey, ez = limb.effector_yz
        dist = np.hypot(hold_yz[idx, 0] - ey, hold_yz[idx, 1] - ez)
        return int(idx[int(np.argmin(dist))])
    side = 1.0 if limb.effector.startswith("left") else -1.0
    line = limb.root_yz[0] + (side * HAND_LINE_OFFSET_M if limb.effector.endswith("hand") else 0.0)
    score = hold_yz[idx, 1] - LATERAL_WEIGHT * np.abs(hold_yz[idx, 0] - line)
    return int(idx[int(np.argmax(score))])
