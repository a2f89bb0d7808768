"""A limb's ramp of PD targets in numpy: the oracle of the kernel's ``wc_ramp_advance``."""

from __future__ import annotations

import math

import numpy as np

from wallclimb.control.move_ramp import LINEAR, MINIMUM_JERK, MoveRamp
from wallclimb.control.pd import PdTargets


def profile(code: int, tau: float) -> float:
    """:math:`s(\\tau)` of the ramp's profile: minimum jerk :math:`10\\tau^3 - 15\\tau^4 + 6\\tau^5`, or linear."""
    if code == LINEAR:
        return tau
    assert code == MINIMUM_JERK
    return 10.0 * tau**3 - 15.0 * tau**4 + 6.0 * tau**5


def advance(ramp: MoveRamp, pd: PdTargets, t_s: float) -> bool:
    """:meth:`MoveRamp.advance` in numpy."""
    tau = min(1.0, max(0.0, (t_s - ramp.t0_s) / ramp.length_s))
    s = profile(ramp.profile, tau)
    pd.angle[ramp.hinges] = ramp.start_rad + s * ramp._span_rad
    quat = pd.quat
    for k, (qa, qb, th, sin_th) in zip(ramp.balls, ramp._arcs, strict=True):
        if th == 0.0:  # nearly the same orientation: a normalised linear blend (as slerp)
            q = qa + s * (qb - qa)
            quat[k] = q / np.linalg.norm(q)
        else:
            quat[k] = (math.sin((1.0 - s) * th) * qa + math.sin(s * th) * qb) / sin_th
    return tau >= 1.0
