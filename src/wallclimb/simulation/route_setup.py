"""Place a route on the wall: the scene's hold geoms and each effector's start hold.

Start holds are the route's ``start`` list, or else, effector by effector (right hand, left hand,
right foot, left foot), the usable hold nearest (on the face) to where the default start layout
puts that effector for this body size, each hold used once; the feet look as much higher (or lower)
than the layout as the hands' holds turned out to be, so that the body keeps its span. The start
pose is then solved onto them (:mod:`wallclimb.model.keyframe`); a layout the limbs cannot reach is
a :class:`RouteError`.
"""

from __future__ import annotations

import numpy as np

from wallclimb.errors import RouteError
from wallclimb.model.builder import SceneSpec
from wallclimb.model.keyframe import grip_targets
from wallclimb.model.mjcf import StartLayout
from wallclimb.model.skeleton import EFFECTORS
from wallclimb.routes.geometry import WallFrame, hold_points, holds_xml
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.route_planning import RouteSetup


def start_holds(config: SimulationConfig, frame: WallFrame) -> tuple[int, int, int, int]:
    """Index of each effector's start hold."""
    route = config.route
    assert route is not None
    if route.start is not None:
        a, b, c, d = (route.index(h) for h in route.start)
        return a, b, c, d
    layout = grip_targets(config.body, StartLayout(), dict.fromkeys(EFFECTORS, 0.0))
    yz = np.array([[h.y_m, h.z_m] for h in route.holds])
    taken: set[int] = set()
    out = []
    lift = 0.0  # how much higher than the layout the hands' holds are: the feet's targets move with them
    for e in EFFECTORS:
        want = np.array([layout[e][1], layout[e][2] + (lift if e.endswith("foot") else 0.0)])
        order = np.argsort(np.hypot(*(yz - want).T))
        pick = next((int(j) for j in order if int(j) not in taken and route.holds[j].usable_by(e)), None)
        if pick is None:
            raise RouteError(f"route {route.name!r}: no free hold for {e}'s start")
        taken.add(pick)
        out.append(pick)
        if e.endswith("hand"):
            lift += 0.5 * (route.holds[pick].z_m - layout[e][2])
    return out[0], out[1], out[2], out[3]


def route_scene(config: SimulationConfig) -> tuple[SceneSpec, RouteSetup]:
    """The scene spec (holds, start grips) and the route setup of a route-mode config."""
    route = config.route
    assert route is not None
    frame = WallFrame(config.effective_wall_angle_deg)
    start = start_holds(config, frame)
    points = hold_points(route, frame)
    grips = {
        e: (float(points[j][0]), float(points[j][1]), float(points[j][2]))
        for e, j in zip(EFFECTORS, start, strict=True)
    }
    spec = SceneSpec(
        body=config.body,
        wall=config.effective_wall,
        timestep_s=config.timestep_s,
        holds_xml=holds_xml(route, frame),
        start_grips=grips,
    )
    return spec, RouteSetup(route, frame, start)
