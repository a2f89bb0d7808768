"""Route mode's automatic start holds: the feet keep the body's span, and no leg starts stretched beyond
:data:`~wallclimb.simulation.route_setup.STRETCHED_LEG_FRACTION` of its length where the route has holds
that avoid it (the keyframe's layout, :func:`wallclimb.model.keyframe.grip_targets`, is the reference)."""

from __future__ import annotations

import pytest

from wallclimb.climbing.loader import load_strategy
from wallclimb.model.anthropometry import HIP_HEIGHT, BodyDimensions
from wallclimb.model.keyframe import grip_targets
from wallclimb.model.mjcf import StartLayout
from wallclimb.model.skeleton import EFFECTORS
from wallclimb.routes import load_route
from wallclimb.routes.geometry import WallFrame
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.route_setup import STRETCHED_LEG_FRACTION, start_holds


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
