"""Route mode's automatic start holds: the feet keep the body's span, and no leg starts stretched beyond
:data:`~wallclimb.simulation.route_setup.STRETCHED_LEG_FRACTION` of its length where the route has holds
that avoid it (the keyframe's layout, :func:`wallclimb.model.keyframe.grip_targets`, is the reference)."""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
import pytest

from wallclimb.climbing.loader import load_strategy
from wallclimb.model.anthropometry import HIP_HEIGHT, BodyDimensions
from wallclimb.model.builder import START_WALL_DEPTH_M, build_scene
from wallclimb.model.keyframe import grip_targets
from wallclimb.model.mjcf import StartLayout
from wallclimb.model.skeleton import EFFECTORS
from wallclimb.routes import load_route
from wallclimb.routes.geometry import WallFrame
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.route_setup import STRETCHED_LEG_FRACTION, route_scene, start_holds


def _span_excess(height_m: float, mass_kg: float, route_name: str) -> tuple[list[float], tuple[int, ...]]:
    """Each side's hand-to-foot height on its start holds less the layout's, over the leg's length."""
    config = SimulationConfig(
        strategy=load_strategy("crosswise"), body=BodyDimensions(height_m, mass_kg), route=load_route(route_name)
    )
    route = config.route
    assert route is not None
    start = start_holds(config, WallFrame(0.0))
    layout = grip_targets(config.body, StartLayout(), dict.fromkeys(EFFECTORS, 0.0))
    excess = []
    for side, hand, foot in (("right", start[0], start[2]), ("left", start[1], start[3])):
        span = route.holds[hand].z_m - route.holds[foot].z_m
        layout_span = layout[f"{side}_hand"][2] - layout[f"{side}_foot"][2]
        excess.append((span - layout_span) / (HIP_HEIGHT * height_m))
    return excess, start


@pytest.mark.parametrize("body", [(1.55, 50.0), (1.75, 70.0), (1.95, 100.0)])
@pytest.mark.parametrize("route_name", ["ladder", "random:1", "random:2"])
def test_no_start_leg_is_stretched_where_the_route_allows_it(body: tuple[float, float], route_name: str) -> None:
    excess, start = _span_excess(*body, route_name)
    assert len(set(start)) == 4
    # the 1.95 m climber on random:1 and the 1.55 m one on random:2 had a leg 19 % and 25 % stretched
    assert max(excess) <= STRETCHED_LEG_FRACTION


@pytest.mark.parametrize(
    ("route", "height_m", "mass_kg"), [("random:1001", 1.55, 50.0), ("random-hard:1000", 1.55, 50.0)]
)
def test_on_a_steep_overhang_the_start_feet_take_holds_that_keep_the_body_out_of_the_floor(
    route: str, height_m: float, mass_kg: float
) -> None:
    """At +30 degrees the lowest foot holds of these routes, nearest the start layout, leave the shoes (and
    the 1.55 m climber's shins) under the floor, where the foot grips would pull against the floor's contact
    force. The start moves those feet to other holds: MuJoCo's own contacts at the start keyframe show no
    geom of the body below the floor, while the layout's nearest feet, given as the route's start, do."""
    config = SimulationConfig(
        strategy=load_strategy("crosswise"),
        body=BodyDimensions(height_m, mass_kg),
        route=load_route(route),
        wall_angle_deg=30.0,
    )
    assert config.route is not None
    nearest = start_holds(config, WallFrame(30.0))
    spec, setup = route_scene(config)
    assert _under_floor(build_scene(spec).model) == []
    assert setup.start[:2] == nearest[:2]  # the hands keep their holds
    assert setup.start[2:] != nearest[2:]
    given = dataclasses.replace(config.route, start=tuple(config.route.holds[j].id for j in nearest))
    spec_nearest, _ = route_scene(dataclasses.replace(config, route=given))
    assert min(_under_floor(build_scene(spec_nearest).model)) < -0.005


def _under_floor(model: mujoco.MjModel) -> list[float]:
    """MuJoCo's contact distance (m) of every geom in contact with the floor at the start keyframe, if below it."""
    d = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, d, model.key("start").id)
    mujoco.mj_forward(model, d)
    floor = model.geom("floor").id
    return [float(c.dist) for c in d.contact[: d.ncon] if floor in (c.geom1, c.geom2) and c.dist < 0.0]


@pytest.mark.parametrize(
    ("route", "angle_deg", "height_m", "mass_kg"),
    [
        ("random:2003", 0.0, 1.55, 50.0),  # the low left hand's bent forearm lay 8.9 cm inside the wall
        ("random-hard:2001", 25.0, 1.75, 70.0),  # forearms, hands, thigh and shank 2-7.5 cm inside
        ("random:2000", 30.0, 1.75, 70.0),
        ("random:2000", -30.0, 1.55, 50.0),
    ],
)
def test_the_start_pose_keeps_the_body_out_of_the_wall(
    route: str, angle_deg: float, height_m: float, mass_kg: float
) -> None:
    """A part of the body inside the wall at the start keyframe is pushed out by the wall's contact while the
    grips hold the effectors on their holds: the two fight from the first step (on these routes the feet's
    grips took 5-10 body weights in the first 10 ms). MuJoCo's own contacts at the keyframe show no geom of
    the body deeper than START_WALL_DEPTH_M in the wall, and every effector still on its start hold."""
    config = SimulationConfig(
        strategy=load_strategy("crosswise"),
        body=BodyDimensions(height_m, mass_kg),
        route=load_route(route),
        wall_angle_deg=angle_deg,
    )
    spec, _ = route_scene(config)
    scene = build_scene(spec)
    d = mujoco.MjData(scene.model)
    mujoco.mj_resetDataKeyframe(scene.model, d, scene.model.key("start").id)
    mujoco.mj_forward(scene.model, d)
    wall = scene.model.geom("wall").id
    depths = [-float(c.dist) for c in d.contact[: d.ncon] if wall in (c.geom1, c.geom2)]
    assert max(depths, default=0.0) <= START_WALL_DEPTH_M
    assert spec.start_grips is not None
    for e in EFFECTORS:  # each effector's site one capsule radius out from its start hold's point on the face
        hold = np.asarray(spec.start_grips[e])
        radius = float(scene.model.geom_size[scene.model.geom(e).id, 0])
        assert np.linalg.norm(d.site(e).xpos - hold) == pytest.approx(radius, abs=2e-3)
