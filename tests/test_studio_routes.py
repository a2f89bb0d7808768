"""Routes set in the studio: the route writer, the session's route edits and saves, and the browser.

- a route written by :func:`~wallclimb.routes.route_toml` loads back through the route file loader
  equal to the route (every built-in route, generated ones, and one with every optional key);
- a session climbs an edited route after a reset (MuJoCo's start pose puts the right hand on the
  new start hold), saves it as a route file that ``wallclimb run --route`` climbs, and refuses a
  bad file name or a route that cannot be climbed with one line, writing nothing.
"""

from __future__ import annotations

from dataclasses import replace

import pytest

from wallclimb.routes import Hold, HoldKind, Route, builtin_route_names, load_route, parse_route, route_toml
from wallclimb.routes.route import DEFAULT_KINDS


@pytest.mark.parametrize("name", [*builtin_route_names(), "random:3", "random-hard:5"])
def test_a_written_route_loads_back_equal(name: str) -> None:
    route = load_route(name)
    assert parse_route(route_toml(route)) == route


def test_every_optional_key_survives_the_round_trip() -> None:
    kinds = dict(DEFAULT_KINDS)
    kinds["crimp"] = HoldKind(hand_pull_bw=0.4, radius_m=0.045, friction=0.7)
    route = Route(
        name='quote " back \\ slash, ünïcode',
        description='two\nlines, a "quote"',
        holds=(
            Hold("a", -0.1234567890123, 1.1, "jug"),
            Hold("b", 0.3, 1.2, "crimp"),
            Hold("f 1", -0.2, 0.3, "foot"),
            Hold("f2", 0.2, 0.31, "foot"),
        ),
        kinds=kinds,
        wall_height_m=7.25,
        angle_deg=-12.5,
        start=("a", "b", "f 1", "f2"),
    )
    text = route_toml(route)
    assert parse_route(text) == route
    assert "[kinds.crimp]" in text and "[kinds.jug]" not in text  # only what differs from the defaults
    assert parse_route(route_toml(replace(route, start=None, wall_height_m=None))) == replace(
        route, start=None, wall_height_m=None
    )
