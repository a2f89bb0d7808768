"""Holding (paper Sec. VI): a holding effector is frozen at its point on the wall.

Each gripping point is a site-form ``connect`` equality between a site on the effector and a world
grip site: one point for a hand (a ball joint: the hand may rotate about the grip), two for a foot,
toe and heel (a foot on a foothold bears on its sole: it resists pitching and may roll about its
long axis). Holding moves each world grip site to its point's current position and activates the
constraint; releasing deactivates it. The constraint
force is the wall's reaction at the grip; nothing else holds the body.
"""

from __future__ import annotations

import mujoco
import numpy as np

from wallclimb.model.climber import ClimberModel, EffectorIndex


class Grips:
    """Runtime switching of the four grip constraints."""

    def __init__(self, climber: ClimberModel) -> None:
        self._c = climber

    def hold(self, data: mujoco.MjData, effector: EffectorIndex, point: np.ndarray | None = None) -> np.ndarray:
        """Freeze ``effector`` at ``point`` (default: where its site is now); return the grip point."""
        site_pos = self._c.model.site_pos
        main = data.site_xpos[effector.site].copy()
        offset = np.zeros(3) if point is None else np.asarray(point, dtype=float) - main
        for body_site, world_site, eq in zip(
            effector.grip_body_sites, effector.grip_world_sites, effector.grip_eqs, strict=True
        ):
            grip = data.site_xpos[body_site] + offset
            site_pos[world_site] = grip
            data.site_xpos[world_site] = grip
            data.eq_active[eq] = 1
        return main + offset

    def release(self, data: mujoco.MjData, effector: EffectorIndex) -> None:
        """Let go."""
        for eq in effector.grip_eqs:
            data.eq_active[eq] = 0

    def is_holding(self, data: mujoco.MjData, effector: EffectorIndex) -> bool:
        """Whether the grip constraint is active."""
        return bool(data.eq_active[effector.grip_eq])

    def grip_point(self, effector: EffectorIndex) -> np.ndarray:
        """World point the grip holds (meaningful while holding)."""
        return self._c.model.site_pos[effector.grip_site]
