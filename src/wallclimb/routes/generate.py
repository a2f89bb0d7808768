"""Generated routes: ``random:SEED`` (irregular, climbable), ``random-hard:SEED`` (sparser, more crimps,
sideways moves) and the regular grid of ``ladder``.

A random route has, on each side of the start line, a column of hand holds (jugs, one in five a
crimp) and a column of foot holds, each column rising by a random 0.25-0.40 m step and wandering
sideways by up to +-8 cm (hands) or +-6 cm (feet) around the layout of the 1.75 m climber's start
pose (hands 0.27 m, feet 0.16 m from the line). Every step is shorter than any climber's reach
(docs/routes.md), and the lowest holds sit where each body size's start pose can take them, which
is what makes it climbable. The same seed always gives the same route (NumPy's PCG64 generator).

A hard route (:func:`random_hard_route`) keeps that layout but is sparser (steps of 0.30-0.45 m for
hands, 0.30-0.50 m for feet), has two crimps in five hand holds above the third, and lets each column
walk sideways: every step moves it by up to +-10 cm, within 0.22 m of its start-pose line, so that
limbs reach up and across. Its steps stay under the smallest body's reach (0.45 m against the
1.55 m climber's arm of about 0.6 m).
"""

from __future__ import annotations

import math

import numpy as np

from wallclimb.routes.route import MIN_HOLD_SEPARATION_M, Hold, Route

ROUTE_HEIGHT_M = 6.0
TOP_HOLD_MAX_M = 5.5
"""The highest hand hold of a generated route lies at most this high (0.5 m below the top edge)."""


def _column(rng: np.random.Generator, prefix: str, y_m: float, jitter_m: float, z0_m: float, kinds: str) -> list[Hold]:
    out = []
    z = z0_m
    k = 0
    while z <= TOP_HOLD_MAX_M:
        y = y_m + float(rng.uniform(-jitter_m, jitter_m))
        kind = "foot" if kinds == "foot" else ("crimp" if rng.random() < 0.2 and k > 2 else "jug")
        out.append(Hold(id=f"{prefix}{k}", y_m=round(y, 3), z_m=round(z, 3), kind=kind))
        z += float(rng.uniform(0.25, 0.40))
        k += 1
    return out


HARD_HAND_STEP_M = (0.30, 0.45)
HARD_FOOT_STEP_M = (0.30, 0.50)
HARD_CRIMP_SHARE = 0.4
HARD_SIDE_STEP_M = 0.10
HARD_SIDE_RANGE_M = 0.22


def _hard_column(rng: np.random.Generator, prefix: str, y_m: float, z0_m: float, kinds: str) -> list[Hold]:
    out = []
    z, y = z0_m, y_m
    k = 0
    step = HARD_FOOT_STEP_M if kinds == "foot" else HARD_HAND_STEP_M
    while z <= TOP_HOLD_MAX_M:
        kind = "foot" if kinds == "foot" else ("crimp" if rng.random() < HARD_CRIMP_SHARE and k > 2 else "jug")
        out.append(Hold(id=f"{prefix}{k}", y_m=round(y, 3), z_m=round(z, 3), kind=kind))
        z += float(rng.uniform(*step))
        y = float(
            np.clip(
                y + rng.uniform(-HARD_SIDE_STEP_M, HARD_SIDE_STEP_M), y_m - HARD_SIDE_RANGE_M, y_m + HARD_SIDE_RANGE_M
            )
        )
        k += 1
    return out


def _apart(holds: list[Hold]) -> tuple[Hold, ...]:
    """The holds less each foot hold that lands on a hand hold or on a foot hold before it (closer than
    :data:`~wallclimb.routes.route.MIN_HOLD_SEPARATION_M`: one point to a shoe, which uses the other)."""
    kept = [h for h in holds if h.kind != "foot"]
    for h in holds:
        if h.kind == "foot" and all(math.hypot(h.y_m - o.y_m, h.z_m - o.z_m) >= MIN_HOLD_SEPARATION_M for o in kept):
            kept.append(h)
    ids = {h.id for h in kept}
    return tuple(h for h in holds if h.id in ids)


def random_route(seed: int) -> Route:
    """A climbable irregular route on a 6 m wall, the same for the same ``seed``."""
    rng = np.random.default_rng(seed)
    holds: list[Hold] = []
    for side, s in (("r", -1.0), ("l", 1.0)):
        holds += _column(rng, f"{side}h", s * 0.27, 0.08, 1.60 + float(rng.uniform(0.0, 0.15)), "hand")
        holds += _column(rng, f"{side}f", s * 0.16, 0.06, 0.15 + float(rng.uniform(0.0, 0.1)), "foot")
    return Route(
        name=f"random:{seed}",
        description=f"Generated irregular route (seed {seed}): hand and foot columns, steps of 0.25-0.40 m.",
        holds=_apart(holds),
        wall_height_m=ROUTE_HEIGHT_M,
    )


def random_hard_route(seed: int) -> Route:
    """A sparser generated route with more crimps and sideways moves, the same for the same ``seed``."""
    rng = np.random.default_rng(seed)
    holds: list[Hold] = []
    for side, s in (("r", -1.0), ("l", 1.0)):
        holds += _hard_column(rng, f"{side}h", s * 0.27, 1.60 + float(rng.uniform(0.0, 0.15)), "hand")
        holds += _hard_column(rng, f"{side}f", s * 0.16, 0.15 + float(rng.uniform(0.0, 0.1)), "foot")
    return Route(
        name=f"random-hard:{seed}",
        description=(
            f"Generated hard route (seed {seed}): sparse hand and foot columns that walk sideways, "
            "steps of 0.30-0.50 m, two crimps in five hand holds."
        ),
        holds=_apart(holds),
        wall_height_m=ROUTE_HEIGHT_M,
    )
