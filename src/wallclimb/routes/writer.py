"""Route files from :class:`~wallclimb.routes.route.Route` s: the inverse of :mod:`~wallclimb.routes.loader`.

:func:`route_toml` writes the route file schema that :func:`~wallclimb.routes.loader.parse_route`
reads, so that ``parse_route(route_toml(route)) == route`` for every valid route (numbers are
written as the shortest text that reads back as the same double). A kind's strength is written
only where it differs from :data:`~wallclimb.routes.route.DEFAULT_KINDS`.
"""

from __future__ import annotations

import json

from wallclimb.routes.route import DEFAULT_KINDS, HOLD_KINDS, Route


def _string(text: str) -> str:
    """A TOML basic string (JSON's escapes are TOML's; names and descriptions hold no other control characters)."""
    return json.dumps(text, ensure_ascii=False)


def _number(value: float) -> str:
    return repr(float(value))


def route_toml(route: Route) -> str:
    """The text of a route file that loads back as ``route``."""
    lines = [f"name = {_string(route.name)}"]
    if route.description:
        lines.append(f"description = {_string(route.description)}")
    if route.start is not None:
        lines.append(f"start = [{', '.join(_string(h) for h in route.start)}]")
    wall = []
    if route.wall_height_m is not None:
        wall.append(f"height_m = {_number(route.wall_height_m)}")
    if route.angle_deg is not None:
        wall.append(f"angle_deg = {_number(route.angle_deg)}")
    if wall:
        lines += ["", "[wall]", *wall]
    for kind in HOLD_KINDS:
        k, base = route.kinds[kind], DEFAULT_KINDS[kind]
        changed = [
            f"{key} = {_number(getattr(k, key))}"
            for key in ("hand_pull_bw", "radius_m", "friction")
            if getattr(k, key) != getattr(base, key)
        ]
        if changed:
            lines += ["", f"[kinds.{kind}]", *changed]
    for h in route.holds:
        lines += [
            "",
            "[[hold]]",
            f"id = {_string(h.id)}",
            f"y = {_number(h.y_m)}",
            f"z = {_number(h.z_m)}",
            f"kind = {_string(h.kind)}",
        ]
    return "\n".join(lines) + "\n"
