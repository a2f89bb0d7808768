"""``wallclimb routes``: list the built-in routes, or print one route file."""

from __future__ import annotations

import argparse
import json
from typing import Any

from wallclimb.routes import builtin_route_names, load_route
from wallclimb.routes.loader import builtin_route_text


def add_parser(sub: Any) -> None:
    """Register ``routes``."""
    p = sub.add_parser(
        "routes",
        help="list built-in routes",
        description=(
            "List the built-in routes (random:SEED and random-hard:SEED generate more). "
            "Use one with `wallclimb run --route NAME`."
        ),
    )
    p.add_argument("--show", metavar="NAME", help="print one built-in route's TOML (a file to copy and edit)")
    p.set_defaults(handler=handle)


def handle(args: argparse.Namespace) -> int:
    """One line per route (name, holds, description), or one route's text."""
    if args.show:
        load_route(args.show)  # validates the name (suggests the nearest)
        if args.show not in builtin_route_names():  # generated: written out as a route file to keep
            r = load_route(args.show)
            print(f"# {args.show} written out as a route file\nname = {json.dumps(r.name)}")
            print(f"description = {json.dumps(r.description)}\n\n[wall]\nheight_m = {r.wall_height_m or 6.0:g}\n")
            for h in r.holds:
                print(f'[[hold]]\nid = "{h.id}"\ny = {h.y_m:g}\nz = {h.z_m:g}\nkind = "{h.kind}"\n')
            return 0
        print(builtin_route_text(args.show), end="")
        return 0
    names = [*builtin_route_names(), "random:SEED", "random-hard:SEED"]
    width = max(map(len, names))
    for name in builtin_route_names():
        r = load_route(name)
        print(f"{name:<{width}}  {len(r.holds):3d} holds  {r.description}")
    example = load_route("random:1")
    print(f"{'random:SEED':<{width}}  {len(example.holds):3d} holds  a generated irregular route, e.g. random:1")
    hard = load_route("random-hard:1")
    print(
        f"{'random-hard:SEED':<{width}}  {len(hard.holds):3d} holds  a generated hard route (sparser, more crimps, "
        "sideways moves), e.g. random-hard:1"
    )
    return 0
