"""Climbing routes: holds on the wall, their kinds and strength, route files and the hold planner.

``load_route(name_or_path) -> Route`` loads a built-in route (``ladder``, ``beginner``), a generated
one (``random:SEED``) or a route file; errors are :class:`~wallclimb.errors.RouteError`.
"""

from __future__ import annotations

from wallclimb.routes.loader import builtin_route_names, load_route, parse_route
from wallclimb.routes.route import DEFAULT_KINDS, HOLD_KINDS, Hold, HoldKind, Route

__all__ = [
    "DEFAULT_KINDS",
    "HOLD_KINDS",
    "Hold",
    "HoldKind",
    "Route",
    "builtin_route_names",
    "load_route",
    "parse_route",
]
