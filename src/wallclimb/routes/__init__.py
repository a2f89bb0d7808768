"""Climbing routes: holds on the wall, their kinds and strength, route files and the hold planner.

``load_route(name_or_path) -> Route`` loads a built-in route (``ladder``, ``beginner``), a generated
one (``random:SEED``) or a route file; errors are :class:`~wallclimb.errors.RouteError`.
``route_toml(route)`` writes the route file that loads back as ``route``.
"""

from __future__ import annotations

from wallclimb.routes.loader import builtin_route_names, load_route, parse_route
from wallclimb.routes.route import DEFAULT_KINDS, HOLD_KINDS, Hold, HoldKind, Route
from wallclimb.routes.writer import route_toml

__all__ = [
    "DEFAULT_KINDS",
    "HOLD_KINDS",
    "Hold",
    "HoldKind",
    "Route",
    "builtin_route_names",
    "load_route",
    "parse_route",
    "route_toml",
]
