"""Grip strength on a hold: how much a hand can pull, and why a foot cannot pull at all.

The wall's force on a holding effector is its grip force plus its wall contact force
(:mod:`wallclimb.control.grip_load`), :math:`F`. In the wall's frame (outward normal :math:`\\hat n`,
up the face :math:`\\hat u`) split it into the normal part :math:`F_n = F \\cdot \\hat n` (> 0: the
hold pushes the effector out, i.e. the effector presses on it; < 0: the hold pulls it in) and the
part along the face :math:`F_t = F - F_n \\hat n`.

- **Hand** on a hold of pull strength :math:`P = ` ``hand_pull_bw`` :math:`\\cdot m g` and friction
  :math:`\\mu`: the hold carries a pull up to :math:`P`, and pressing on it adds friction:

  .. math:: \\sqrt{|F_t|^2 + \\max(0, -F_n)^2} \\le P + \\mu \\max(0, F_n)

- **Foot**: a foothold is a ledge: its top pushes the foot up the face (:math:`F_u = F_t \\cdot \\hat u`),
  the face pushes it out (:math:`F_n`), and each surface holds by friction in its own plane. It never
  pulls: the foot comes off when it is pulled from the face by more than the ledge's friction holds,
  and slides when pushed down or sideways by more than friction holds,

  .. math:: \\text{off: } -F_n > \\mu F_u^+ + \\epsilon

  .. math:: \\text{slide: } -F_u > \\mu F_n^+ + \\epsilon \\quad\\text{or}\\quad
            |F_t \\cdot \\hat y| > \\mu (F_n^+ + F_u^+) + \\epsilon

  with a tolerance :math:`\\epsilon` = :data:`FOOT_TOLERANCE_BW` :math:`m g` for the solver's noise.

A hand grip whose condition fails for longer than :data:`HAND_BREAK_S` breaks. A foot pulled off
for longer than :data:`FOOT_BREAK_S` comes off (breaks); a foot that slides for that long settles
where it is now (its grip moves with it), and breaks once it has slid out of the hold's capture
radius (stick-slip friction).
"""

from __future__ import annotations

import math

import numpy as np

HAND_BREAK_S = 0.1
"""A hand's sustained over-load breaks its grip after this long."""
FOOT_BREAK_S = 0.1
"""A foot pulled (or sliding) for longer than this comes off (or settles): a foot does not pull. The
same time as a hand's, so that the constraint solver's transients when a grip changes do not count."""
FOOT_TOLERANCE_BW = 0.02
"""Force (body weights) below which a foot's pull or slip counts as the solver's noise."""


def hand_excess(force_n: np.ndarray, normal: np.ndarray, pull_limit_n: float, friction: float) -> float:
    """How far (N) a hand's load exceeds what the hold carries (<= 0: it holds)."""
    fn = float(force_n @ normal)
    ft = force_n - fn * normal
    load = math.sqrt(float(ft @ ft) + max(0.0, -fn) ** 2)
    return load - pull_limit_n - friction * max(0.0, fn)


def foot_excess(
    force_n: np.ndarray, normal: np.ndarray, up: np.ndarray, friction: float, tolerance_n: float
) -> tuple[float, float]:
    """``(pull, slip)``: how far (N) a foot's load is from what a ledge does (<= 0: it holds).

    ``pull`` > 0: the foot is pulled from the face by more than the ledge's friction holds (it comes off).
    ``slip`` > 0: the load along the face exceeds the ledge's push plus friction (the foot slides).
    """
    fn = float(force_n @ normal)
    fu = float(force_n @ up)
    lateral = abs(float(force_n[1]))  # the across-face axis is the world's y for any tilt
    push_face, push_ledge = max(0.0, fn), max(0.0, fu)
    off = -fn - friction * push_ledge
    slip = max(-fu - friction * push_face, lateral - friction * (push_face + push_ledge))
    return off - tolerance_n, slip - tolerance_n
