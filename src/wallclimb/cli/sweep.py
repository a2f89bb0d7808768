"""``wallclimb sweep``: a grid of runs (strategies x bodies x routes x wall angles) on processes or Ray.

The grid is strategy x (height x mass) x route x wall angle: ``--routes`` (built-in names, route
files, ``random:SEED``) and ``--wall-angles`` add the last two axes (without ``--routes``: the free
wall, which is vertical). Writes ``sweep.csv`` (one row per run, with its route and angle),
``sweep.md`` (height gained, one row per strategy x route x angle, one column per body),
``sweep.json`` (every run's full summary and where it ran) and the heatmap ``sweep.png`` (the same
table). A run that fails is a cell saying so, not the end of the sweep; Ctrl-C keeps what finished
(exit 130).
"""

from __future__ import annotations

import argparse
import itertools
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from wallclimb.cli.options import (
    add_control_rate_option,
    add_controller_option,
    add_execution_options,
    add_force_option,
    add_wall_height_option,
    duration_type,
    height_type,
    mass_type,
    timestep_type,
    wall_angle_type,
)
from wallclimb.errors import InvalidParameterError
from wallclimb.model.anthropometry import DEFAULT_HEIGHT_M, DEFAULT_MASS_KG
from wallclimb.simulation.config import DEFAULT_TIMESTEP_S


def _list_of(flag: str, parse: Callable[[str], float]) -> Callable[[str], tuple[float, ...]]:
    def parse_list(text: str) -> tuple[float, ...]:
        items = [t.strip() for t in text.split(",") if t.strip()]
        if not items:
            raise argparse.ArgumentTypeError("give at least one value")
        return tuple(dict.fromkeys(parse(t) for t in items))

    return parse_list


def add_parser(sub: Any) -> None:
    """Register ``sweep``."""
    p = sub.add_parser(
        "sweep",
        help="run a grid of strategies x body sizes (x routes x wall angles) in parallel (processes or Ray)",
        description="Run every strategy for every height x mass (x route x wall angle); write sweep.csv, "
        "sweep.md, sweep.json, sweep.png.",
    )
    p.add_argument("--strategies", default="crosswise,frog", metavar="A,B,...", help="built-in names or .toml files")
    p.add_argument(
        "--heights",
        type=_list_of("--heights", height_type),
        default=(DEFAULT_HEIGHT_M,),
        metavar="H,...",
        help=f"climber heights in m (default {DEFAULT_HEIGHT_M:g})",
    )
    p.add_argument(
        "--masses",
        type=_list_of("--masses", mass_type),
        default=(DEFAULT_MASS_KG,),
        metavar="M,...",
        help=f"climber masses in kg (default {DEFAULT_MASS_KG:g})",
    )
    p.add_argument("--duration", type=duration_type, default=30.0, metavar="S", help="simulated seconds (default 30)")
    add_controller_option(p)
    p.add_argument(
        "--timestep",
        type=timestep_type,
        default=DEFAULT_TIMESTEP_S,
        metavar="DT",
        help=f"physics step (default {DEFAULT_TIMESTEP_S:g} s)",
    )
    p.add_argument(
        "--routes",
        default=None,
        metavar="R,...",
        help="routes to climb: built-in names (`wallclimb routes`), random:SEED, or .toml route files "
        "(default: the paper's free wall)",
    )
    p.add_argument(
        "--wall-angles",
        type=_list_of("--wall-angles", wall_angle_type),
        default=None,
        metavar="A,...",
        help="wall tilts in degrees (> 0 overhanging; needs --routes unless 0); default each route's own angle",
    )
    add_wall_height_option(p, routes=True)
    add_control_rate_option(p)
    add_execution_options(p, "worker processes (default: one per CPU core)")
    p.add_argument("--out", type=Path, required=True, metavar="DIR", help="output directory")
    add_force_option(p)
    p.set_defaults(handler=handle)


def _routes(args: argparse.Namespace) -> list[str | None]:
    """The route axis: ``[None]`` (free wall) or each ``--routes`` item, loaded once here to check it."""
    from wallclimb.routes import load_route

    if args.routes is None:
        return [None]
    items = [r.strip() for r in str(args.routes).split(",") if r.strip()]
    if not items:
        raise InvalidParameterError("--routes: give at least one route (a built-in name, random:SEED or a .toml file)")
    for item in dict.fromkeys(items):
        load_route(item)  # RouteError: one line naming the route and what is allowed
    return list(dict.fromkeys(items))


def _angles(args: argparse.Namespace, routes: list[str | None]) -> list[float | None]:
    """The wall-angle axis: ``[None]`` (each route's own) or ``--wall-angles``."""
    if args.wall_angles is None:
        return [None]
    if routes == [None] and any(a != 0.0 for a in args.wall_angles):
        raise InvalidParameterError(
            f"--wall-angles {','.join(f'{a:g}' for a in args.wall_angles)}: a tilted wall needs --routes "
            "(the paper's free wall is vertical); allowed without --routes: 0"
        )
    return list(args.wall_angles)


def cell_name(label: str, h: float, m: float, route: str | None, angle: float | None) -> str:
    """A cell's run name, e.g. ``crosswise 1.75 m / 70 kg on ladder at 15 deg``."""
    where = "" if route is None else f" on {route}"
    tilt = "" if angle is None else f" at {angle:g} deg"
    return f"{label} {h:g} m / {m:g} kg{where}{tilt}"


def plan(args: argparse.Namespace) -> list[tuple[str, Any]]:
    """(strategy label, RunSpec) of every cell, checked before any run starts."""
    from wallclimb.climbing.loader import load_strategy
    from wallclimb.simulation.executor import RunSpec

    sources = [s.strip() for s in str(args.strategies).split(",") if s.strip()]
    if not sources:
        raise InvalidParameterError("--strategies: give at least one strategy")
    labels = {}
    for src in dict.fromkeys(sources):
        strategy = load_strategy(src)
        labels[src] = strategy.name if src.endswith(".toml") else src
    routes = _routes(args)
    angles = _angles(args, routes)
    cells = []
    for src, route, angle, h, m in itertools.product(labels, routes, angles, args.heights, args.masses):
        spec = RunSpec(
            name=cell_name(labels[src], h, m, route, angle),
            source=src,
            duration_s=args.duration,
            timestep_s=args.timestep,
            height_m=h,
            mass_kg=m,
            wall_height_m=args.wall_height_m,
            control_rate_hz=args.control_rate_hz,
            route=route,
            wall_angle_deg=angle,
            controller=args.controller,
        )
        cells.append((labels[src], spec))
    return cells


def handle(args: argparse.Namespace) -> int:
    """Run the grid and write the sweep files."""
    from wallclimb.outputs.run_dir import prepare_output_dir
    from wallclimb.outputs.sweep import SWEEP_OUTPUTS, SweepCell, write_sweep
    from wallclimb.simulation.executor import StopSignals, check_engine, make_executor

    cells = plan(args)
    check_engine(args.address, args.ray)
    out = prepare_output_dir(Path(args.out), force=args.force, outputs=SWEEP_OUTPUTS)
    specs = [spec for _, spec in cells]
    results: dict[int, dict[str, Any]] = {}
    signum = None
    start = time.perf_counter()
    with make_executor(args.workers, args.address, args.ray, jobs=len(specs)) as executor, StopSignals() as stop:
        where = executor.describe()
        print(f"sweeping {len(specs)} runs of {args.duration:g} s on {where}", file=sys.stderr, flush=True)
        try:
            for i, res in executor.imap_unordered(specs):
                results[i] = res
                s = res.get("summary")
                what = f"height gained {s['height_gain_m']:+.2f} m" if s else f"failed: {res.get('error')}"
                print(
                    f"[{len(results)}/{len(specs)}] {specs[i].name}: {what} ({time.perf_counter() - start:.0f} s)",
                    file=sys.stderr,
                    flush=True,
                )
        except KeyboardInterrupt:
            executor.terminate()
            signum = stop.signum or 2
    done = [
        SweepCell(
            label,
            spec.height_m,
            spec.mass_kg,
            results.get(i, {"error": "interrupted"}),
            route=spec.route,
            wall_angle_deg=spec.wall_angle_deg,
        )
        for i, (label, spec) in enumerate(cells)
    ]
    settings = {
        "duration": f"{args.duration:g} s",
        "timestep": f"{args.timestep:g} s",
        "wall": f"{args.wall_height_m:g} m" if args.routes is None else "each route's own height",
        **({"routes": str(args.routes)} if args.routes is not None else {}),
        **({"wall angles": ", ".join(f"{a:g} deg" for a in args.wall_angles)} if args.wall_angles else {}),
        "executed on": where,
        "wall time": f"{time.perf_counter() - start:.1f} s",
    }
    paths = write_sweep(out, done, settings)
    print((out / "sweep.md").read_text(encoding="utf-8"), end="")
    for p in paths:
        print(f"  wrote {p}")
    return 0 if signum is None else 128 + signum
