"""A hand's grip closes onto its hold (control/grip_closing.py), checked against MuJoCo's own geometry: once
closed, every hand's collision geom touches its hold's geom (``mj_geomDistance``), and the kernel moves the
grip's anchor along the minimum-jerk profile written out here."""

from __future__ import annotations

import mujoco
import numpy as np

from wallclimb.climbing.loader import load_strategy
from wallclimb.control.grip_closing import GRIP_CLOSE_S
from wallclimb.routes import load_route
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation

HANDS = (0, 1)  # the climber's effectors: right hand, left hand, right foot, left foot


def _sim(route: str, duration_s: float, angle_deg: float | None = None) -> ClimbSimulation:
    config = SimulationConfig(
        strategy=load_strategy("crosswise"), duration_s=duration_s, route=load_route(route), wall_angle_deg=angle_deg
    )
    return ClimbSimulation(config)


def _hold_distance_m(sim: ClimbSimulation, i: int, j: int) -> float:
    m, d = sim.model, sim.data
    hold = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"hold_{j}")
    return float(mujoco.mj_geomDistance(m, d, sim.climber.effectors[i].geom, hold, 1.0, None))


def test_a_hand_grip_that_forms_in_front_of_its_hold_closes_onto_it_and_stays_on_it() -> None:
    for route, angle in (("ladder", None), ("random:7", 15.0)):  # routes no tuning looked at closely
        sim = _sim(route, 10.0, angle)
        holds = sim.route_holds
        assert holds is not None
        formed_s = np.full(4, -np.inf)
        held = holds.held.copy()
        gaps_at_forming: list[float] = []
        checked = 0
        while sim.data.time < sim.config.duration_s and sim.advance(None, 5):  # every 10 ms
            t = sim.data.time
            for i in HANDS:
                if holds.held[i] != held[i]:
                    formed_s[i] = t
                    if holds.held[i] >= 0:
                        gaps_at_forming.append(float(holds.closing.gap_m[i]))
            held = holds.held.copy()
            for i in HANDS:
                j = int(held[i])
                if j >= 0 and t - formed_s[i] > GRIP_CLOSE_S + 0.01:
                    # MuJoCo's distance between the effector's collision geom and its hold's geom: on it
                    assert _hold_distance_m(sim, i, j) <= 0.01, (route, i, j, t)
                    checked += 1
        assert checked > 500
        # The grips formed centimetres in front of their holds: the closing is what brought them on.
        assert len(gaps_at_forming) >= 4 and max(gaps_at_forming) > 0.02, (route, gaps_at_forming)


def test_a_closing_grip_never_presses_the_hand_into_the_wall() -> None:
    # random:2001 at +15 degrees: a hand grips resting 0.5 mm from the face (diagnosed: a closing towards the
    # hold's centre drove it 1 cm into the wall, its grip and the wall's contact squeezing it with 3.7 body weights).
    sim = _sim("random:2001", 9.5, 15.0)  # the hand resting on the face grips at 6.0 s
    holds = sim.route_holds
    assert holds is not None
    m, d = sim.model, sim.data
    wall = sim.climber.wall_geom
    grip_load = sim.controller.strength.load if sim.controller.strength is not None else None
    assert grip_load is not None
    weight_n = sim.controller.weight_n
    held = holds.held.copy()
    closed = 0
    formed: dict[int, tuple[float, float]] = {}  # hand -> (when its grip formed, its clearance from the wall then)
    while d.time < sim.config.duration_s and sim.advance(None, 1):
        t = float(d.time)
        for i in HANDS:
            if holds.held[i] != held[i] and holds.held[i] >= 0:
                clearance = mujoco.mj_geomDistance(m, d, sim.climber.effectors[i].geom, wall, 1.0, None)
                formed[i] = (t, clearance)
            start = formed.get(i)
            if start is not None and t - start[0] >= GRIP_CLOSE_S:
                # MuJoCo's distance from the hand's geom to the wall's: no deeper than when the grip formed
                depth = mujoco.mj_geomDistance(m, d, sim.climber.effectors[i].geom, wall, 1.0, None)
                assert depth >= min(start[1], 0.0) - 0.002, (i, t, depth, start)
                # and the grip's constraint force is not a squeeze against the wall's contact
                assert np.linalg.norm(grip_load.contact_n[i]) < 0.5 * weight_n, (i, t)
                del formed[i]
                closed += 1
        held = holds.held.copy()
    assert closed >= 3


def test_the_kernel_moves_a_closing_grips_anchor_along_the_minimum_jerk_profile() -> None:
    sim = _sim("ladder", 1.0)
    m, d = sim.model, sim.data
    e = sim.climber.effectors[0]
    site = int(e.grip_world_sites[0])
    p0 = m.site_pos[site].copy()
    p1 = p0 + np.array([0.03, -0.01, 0.02])
    t0 = float(d.time)
    hot = sim.controller.hot
    hot.set_closings([(site, p0, p1, t0, t0 + 0.2)])
    for tau in (0.0, 0.25, 0.5, 0.8, 1.0, 1.5):
        d.time = t0 + 0.2 * tau
        hot.control_tick()
        x = min(tau, 1.0)
        s = 10 * x**3 - 15 * x**4 + 6 * x**5
        np.testing.assert_allclose(m.site_pos[site], p0 + s * (p1 - p0), atol=1e-12)
    hot.set_closings([])
    m.site_pos[site] = p0
    hot.control_tick()
    np.testing.assert_array_equal(m.site_pos[site], p0)  # no closing: the anchor stays
