"""A hand's grip closes onto its hold: a hand caught at its hold is drawn onto it.

On a route a reaching effector's grip forms once its site is within its target hold's capture radius
(:mod:`wallclimb.control.holds`), a few centimetres in front of the hold, as fingers first catch a
hold. A hand's grip then closes, over :data:`GRIP_CLOSE_S`: the anchor of its ``connect`` constraint
(its world grip site) moves from where the grip formed, :math:`p_0`, by the gap :math:`\\Delta` to the
hold, along the minimum-jerk profile,

.. math:: p(t) = p_0 + s(\\tau)\\, \\Delta, \\qquad \\tau = \\min(1, (t - t_0) / T), \\qquad
          s(\\tau) = 10 \\tau^3 - 15 \\tau^4 + 6 \\tau^5,

and the arm's PD targets ramp along the same profile to the pose that puts the hand there
(:class:`~wallclimb.control.reach_pose.ReachPose`): the fingers draw the hand onto the hold with the
arm. The grip's site is the centre of the sphere that ends the hand's capsule (the fingers), about
which the hand turns; :math:`\\Delta` takes that sphere along the line to the hold's centre until it
touches the hold's geom (MuJoCo's ``mju_rayGeom``), so that the hand stays on the hold however it turns
about the grip; its part towards the wall is at most the hand's clearance from the wall's face
(``mj_geomDistance``), so that the grip never presses the hand into the wall (the grip's constraint
and the wall's contact would squeeze it between them). The constraint's force is the hold's force on
the hand, measured and judged against the hold's limit like any other. The anchor and the ramp move in
the C kernel's control tick (``wc_control_tick``); once the grip has closed the arm holds the pose it
has on the hold (Python, at the closing's end).

A foot's grip does not close (:class:`~wallclimb.control.holds.RouteHolds`): a foothold is a ledge
that only pushes, and an anchor drawing the foot in pulls it off the ledge.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from wallclimb.control.hotpath import ClosingEntry, HotPath
from wallclimb.model.climber import ClimberModel, EffectorIndex

GRIP_CLOSE_S = 0.15
"""How long a hand's grip takes to close onto its hold (s): about as long as a hand takes to close on a hold."""


class GripClosing:
    """The grips closing onto their holds now, as the kernel's closing entries (``HotPath.set_closings``)."""

    def __init__(self, climber: ClimberModel, hot: HotPath, wall_normal: np.ndarray) -> None:
        self._climber = climber
        self._hot = hot
        self._normal = np.asarray(wall_normal, dtype=float)
        """The wall face's outward normal (world)."""
        self._closing: dict[int, tuple[list[ClosingEntry], float]] = {}
        """Per closing effector: its entries and when it has closed (s)."""
        self.gap_m = np.full(len(climber.effectors), np.nan)
        """Each effector's gap to its hold when its latest grip formed (m)."""

    def gap(self, e: EffectorIndex, data: mujoco.MjData, hold_geom: int) -> float:
        """How far effector ``e``'s tip (the sphere about its site) is from the hold whose geom is ``hold_geom``,
        along the line to the hold's centre (m; <= 0: touching or inside)."""
        m = self._climber.model
        site = data.site_xpos[e.site]
        towards = data.geom_xpos[hold_geom] - site
        towards /= np.linalg.norm(towards)
        to_surface_m = mujoco.mju_rayGeom(
            data.geom_xpos[hold_geom],
            data.geom_xmat[hold_geom],
            m.geom_size[hold_geom],
            site,
            towards,
            int(m.geom_type[hold_geom]),
        )
        if to_surface_m < 0.0:  # the site is inside the hold
            return -float(m.geom_size[e.geom, 0])
        return to_surface_m - float(m.geom_size[e.geom, 0])

    def close(self, i: int, e: EffectorIndex, data: mujoco.MjData, hold_geom: int, t_s: float) -> np.ndarray | None:
        """Effector ``i``'s grip has just formed on the hold whose geom is ``hold_geom``: close it from now.

        Returns the shift its site makes onto the hold (world, m), or ``None`` (it touches it already).
        """
        gap_m = self.gap(e, data, hold_geom)
        self.gap_m[i] = gap_m
        if not gap_m > 0.0:
            self.cancel(i)
            return None
        towards = data.geom_xpos[hold_geom] - data.site_xpos[e.site]
        shift = gap_m * towards / np.linalg.norm(towards)
        m, n = self._climber.model, self._normal
        clearance_m = max(0.0, mujoco.mj_geomDistance(m, data, e.geom, self._climber.wall_geom, 1.0, None))
        into_wall_m = -float(shift @ n)
        if into_wall_m > clearance_m:  # not into the wall: as far towards it as the hand is clear of it
            shift += (into_wall_m - clearance_m) * n
        t1 = t_s + GRIP_CLOSE_S
        site_pos = self._climber.model.site_pos
        entries: list[ClosingEntry] = []
        for world_site in e.grip_world_sites:
            p0 = site_pos[world_site].copy()
            entries.append((int(world_site), p0, p0 + shift, t_s, t1))
        self._closing[i] = (entries, t1)
        self._sync()
        return shift

    def cancel(self, i: int) -> None:
        """Effector ``i`` let go: its grip stops closing where it is."""
        if self._closing.pop(i, None) is not None:
            self._sync()

    def next_end_s(self) -> float:
        """When the next grip has closed (s; infinity: none is closing)."""
        return min((t1 for _, t1 in self._closing.values()), default=math.inf)

    def closed(self, t_s: float) -> list[int]:
        """End the closings that are over at ``t_s`` (each anchor on its hold); return their effectors."""
        done = [i for i, (_, t1) in self._closing.items() if t_s >= t1 - 1e-9]
        if not done:
            return done
        site_pos = self._climber.model.site_pos
        for i in done:
            for world_site, _, p1, _, _ in self._closing.pop(i)[0]:
                site_pos[world_site] = p1
        self._sync()
        return done

    def _sync(self) -> None:
        self._hot.set_closings([entry for entries, _ in self._closing.values() for entry in entries])
