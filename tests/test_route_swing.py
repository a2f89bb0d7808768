"""Route mode's aimed swing against MuJoCo's own data: a swinging hand's PD targets take it towards its
target hold, and its swing ends (Reached, not Gave-Up) once its site is near the point in front of it."""

from __future__ import annotations

import numpy as np
import pytest

from wallclimb.climbing.loader import load_strategy
from wallclimb.control.holds import SWING_AIM_OUT_M, SWING_CLEAR_M, SWING_NEAR_M
from wallclimb.routes import load_route
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation


@pytest.mark.parametrize("angle_deg", [-20.0, 0.0])  # with the paper's fixed swing pose both fail
def test_a_swinging_hand_arrives_in_front_of_its_target_hold(angle_deg: float) -> None:
    config = SimulationConfig(
        strategy=load_strategy("crosswise"), duration_s=8.0, route=load_route("ladder"), wall_angle_deg=angle_deg
    )
    sim = ClimbSimulation(config)
    rc = sim.route_holds
    assert rc is not None
    n = rc.setup.frame.normal
    hands = [i for i, e in enumerate(sim.climber.effectors) if e.name.endswith("hand")]
    last_held = {i: int(rc.held[i]) for i in hands}
    swing: tuple[int, int, float] | None = None  # (hand, hold chosen at swing start, gap then)
    while sim.advance(None) and sim.data.time < 8.0:
        if swing is None:
            for i in hands:
                state = sim.controller.fsms[i].state.name
                if state == "SWINGING" and int(rc.target[i]) not in (-1, last_held[i]):
                    e = sim.climber.effectors[i]
                    aim = rc.hold_points[rc.target[i]] + (sim.model.geom_size[e.geom, 0] + SWING_AIM_OUT_M) * n
                    swing = i, int(rc.target[i]), float(np.linalg.norm(sim.data.site_xpos[e.site] - aim))
                    break
                if rc.held[i] >= 0:
                    last_held[i] = int(rc.held[i])
        elif sim.controller.fsms[swing[0]].state.name != "SWINGING":
            break
    assert swing is not None
    i, chosen, start_gap = swing
    assert start_gap > 2 * SWING_NEAR_M  # a real move to another hold
    assert sim.controller.fsms[i].state.name == "REACHED"  # arrived, not given up
    e = sim.climber.effectors[i]
    aim = rc.hold_points[chosen] + (sim.model.geom_size[e.geom, 0] + SWING_AIM_OUT_M) * n
    # MuJoCo's site at the end of the swing: near the point in front of the hold chosen at swing start
    assert np.linalg.norm(sim.data.site_xpos[e.site] - aim) < SWING_NEAR_M + 0.01


def test_a_swinging_hand_leaves_the_face_before_it_travels_along_it() -> None:
    config = SimulationConfig(strategy=load_strategy("crosswise"), duration_s=8.0, route=load_route("beginner"))
    sim = ClimbSimulation(config)
    rc = sim.route_holds
    assert rc is not None
    n = rc.setup.frame.normal
    hands = [i for i, e in enumerate(sim.climber.effectors) if e.name.endswith("hand")]
    last_held = {i: int(rc.held[i]) for i in hands}
    start: tuple[int, np.ndarray] | None = None  # (hand, its site when its swing to another hold started near the face)
    swinging = dict.fromkeys(hands, False)
    out = 0.0
    while sim.advance(None) and sim.data.time < 8.0:
        if start is None:
            for i in hands:
                e = sim.climber.effectors[i]
                target = rc.target_touch.targets.get(e.name)
                now = sim.controller.fsms[i].state.name == "SWINGING"
                if now and not swinging[i] and int(rc.target[i]) not in (-1, last_held[i]):  # the swing's first tick
                    assert target is not None
                    site = sim.data.site_xpos[e.site].copy()
                    if float((site - target) @ n) < SWING_CLEAR_M:  # it lets go short of clear of the face
                        start = i, site
                        break
                swinging[i] = now
                if rc.held[i] >= 0:
                    last_held[i] = int(rc.held[i])
            continue
        i, p0 = start
        e = sim.climber.effectors[i]
        if sim.controller.fsms[i].state.name != "SWINGING":
            break
        p = sim.data.site_xpos[e.site]
        out = float((p - rc.target_touch.targets[e.name]) @ n)
        if out >= SWING_CLEAR_M:
            break
    assert start is not None
    i, p0 = start
    p = sim.data.site_xpos[sim.climber.effectors[i].site]
    along = (p - p0) - float((p - p0) @ n) * n
    # MuJoCo's site: SWING_CLEAR_M out from the face having moved along it less than half as far (the body
    # under it moves too: 2.1 cm along for 5.0 cm out on this swing)
    assert out >= SWING_CLEAR_M and float(np.linalg.norm(along)) < 0.5 * out
