"""Try-to-touch-wall control (paper Sec. V-D, Eq. 3).

In Reached and Gave-Up the effector is driven to the closest point of the wall, the projection
:math:`p_w` of its current position :math:`p_e` on the wall face :math:`x = 0` (clamped to the face's
extent, so near an edge it is the nearest point of the face), by a virtual PD force

.. math:: F_v = k_p (p_w - p_e) - k_d \\dot p_e

emulated through the limb's Jacobian-transpose chain (Eq. 2). The paper leaves the gains free ("tuned
to the desired speed of the end effector towards the wall"); ours are per kilogram of limb mass.

The force, its torques and their strength bound run in the C kernel (``wc_touch``); this module holds
their constants. ``tests/oracles/touch_wall.py`` is the numpy version the tests check it against.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from wallclimb.model.climber import ClimberModel

WALL_PLANE_X_M = 0.0
"""The wall's climbing face."""
TOUCH_STRENGTH_SHARE = 0.8
"""With effort shaping (free wall): the touch-wall force needs at most this share of a chain joint's
strength (the kernel's ``touch_scale``)."""


@dataclass(frozen=True)
class TouchWallGains:
    """Gains of Eq. 3, per kilogram of the limb's mass."""

    kp_per_kg: float = 150.0
    """N/m per kg."""
    kd_per_kg: float = 12.0
    """N s/m per kg."""


class TouchWallControl:
    """The constants of Eq. 3 per effector: its gains and the face's extent (the law itself runs in the C kernel)."""

    def __init__(self, climber: ClimberModel, gains: TouchWallGains | None = None) -> None:
        self._c = climber
        gains = gains or TouchWallGains()
        m = climber.model
        self._kp = {}
        self._kd = {}
        for e in climber.effectors:
            limb_mass = float(m.body_subtreemass[e.limb_bodies[0]])
            self._kp[e.name] = gains.kp_per_kg * limb_mass
            self._kd[e.name] = gains.kd_per_kg * limb_mass
        wall = climber.wall_geom
        half = m.geom_size[wall]
        centre = m.geom_pos[wall]
        margin = 0.05
        self._y_range = (centre[1] - half[1] + margin, centre[1] + half[1] - margin)
        self._z_range = (centre[2] - half[2] + margin, centre[2] + half[2] - margin)
        n = len(climber.effectors)
        self._target_given = np.zeros(n, dtype=np.uint8)
        self._target_point = np.zeros((n, 3))
        self._target_normal = np.zeros((n, 3))

    approach_m = 0.0
    """The target law's approach distance along the face (:mod:`wallclimb.control.touch_target`; unused here)."""
    standoff_m = 0.0
    """The target law's standoff from the face (unused here)."""

    def target_arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per effector: whether it has a target point, the point and the face normal (the kernel reads them)."""
        return self._target_given, self._target_point, self._target_normal
