"""The nearest holds of each effector, in the wall's frame: the route part of the gym observation.

For effector :math:`e` at world position :math:`p_e` and each hold :math:`j` it may use
(:meth:`~wallclimb.routes.route.Hold.usable_by`: hands and feet jugs and crimps, feet also foot
holds), the face coordinates (:class:`~wallclimb.routes.geometry.WallFrame`) give the offset

.. math:: \\Delta_j = \\big(y_j - p_e\\cdot\\hat y,\\; z_j - p_e\\cdot\\hat u,\\; -\\,p_e\\cdot\\hat n\\big)

(across the face, up the face, out of the face towards the climber: the hold minus the effector in
the wall's frame; holds lie on the face, out-of-face coordinate 0, so the last is minus the
effector's distance in front of the face).
The :data:`features <FEATURES>` of the ``k`` holds with the smallest on-face distance
:math:`\\lVert(\\Delta_{j,y}, \\Delta_{j,z})\\rVert` (ties: the lower hold index) are, nearest
first: :math:`\\Delta_j` (3, m), the hold's hand pull strength (its kind's ``hand_pull_bw``, body
weights; 0 for a foot hold) and 1 ("present"). When the route has fewer than ``k`` usable holds,
the rest is zeros, "present" included. Effectors in the order of :data:`~wallclimb.model.skeleton.EFFECTORS`.
"""

from __future__ import annotations

import numpy as np

from wallclimb.errors import InvalidParameterError
from wallclimb.model.skeleton import EFFECTORS
from wallclimb.routes.geometry import WallFrame
from wallclimb.routes.route import Route

FEATURES = ("d_across_m", "d_up_m", "d_out_m", "hand_pull_bw", "present")
"""What each observed hold contributes, in order."""
DEFAULT_NEAREST_HOLDS = 3
"""Holds observed per effector."""


class NearestHolds:
    """Observes the ``k`` nearest usable holds of each effector (see the module docstring)."""

    def __init__(self, route: Route, frame: WallFrame, k: int = DEFAULT_NEAREST_HOLDS) -> None:
        if not 1 <= k <= 64:
            raise InvalidParameterError(f"nearest_holds={k} is out of range; allowed: 1..64")
        self.k = k
        self.frame = frame
        self._yz = np.array([[h.y_m, h.z_m] for h in route.holds])
        self._pull = np.array([route.kinds[h.kind].hand_pull_bw for h in route.holds])
        self._usable = [np.flatnonzero([h.usable_by(e) for h in route.holds]) for e in EFFECTORS]
        self._axes = np.stack([np.array([0.0, 1.0, 0.0]), frame.up, frame.normal])

    @property
    def size(self) -> int:
        """Length of :meth:`observe`'s vector."""
        return len(EFFECTORS) * self.k * len(FEATURES)

    def observe(self, effector_pos_m: np.ndarray) -> np.ndarray:
        """Features of each effector's nearest holds, from the (4, 3) world positions of the effectors."""
        out = np.zeros((len(EFFECTORS), self.k, len(FEATURES)))
        face = np.asarray(effector_pos_m) @ self._axes.T  # (4, 3): across, up, out of the face
        for i, usable in enumerate(self._usable):
            d = self._yz[usable] - face[i, :2]
            order = np.argsort(np.hypot(d[:, 0], d[:, 1]), kind="stable")[: self.k]
            n = len(order)
            out[i, :n, 0:2] = d[order]
            out[i, :n, 2] = -face[i, 2]
            out[i, :n, 3] = self._pull[usable[order]]
            out[i, :n, 4] = 1.0
        return out.ravel()
