"""Options and set-up shared by the live front-ends, ``wallclimb studio`` and ``wallclimb view``."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from wallclimb.cli.options import (
    add_body_options,
    add_climb_wall_height_option,
    add_controller_option,
    add_grip_distribution_option,
    add_grip_limits_option,
    add_route_options,
    climb_wall_height_m,
    timestep_type,
)
from wallclimb.simulation.config import DEFAULT_TIMESTEP_S, MAX_DURATION_S

DEFAULT_STRATEGY = "crosswise"


def add_live_options(p: argparse.ArgumentParser) -> None:
    """``--strategy``, the body, ``--route`` / ``--wall-angle-deg`` / ``--grip-limits``, ``--timestep``,
    ``--strategies-dir`` and ``--out`` (the same meaning as in ``wallclimb run``)."""
    p.add_argument(
        "--strategy",
        default=DEFAULT_STRATEGY,
        metavar="NAME|FILE",
        help=f"built-in strategy name or a .toml file to start with (default {DEFAULT_STRATEGY})",
    )
    add_body_options(p)
    add_route_options(p)
    add_climb_wall_height_option(p)
    add_grip_limits_option(p)
    add_grip_distribution_option(p)
    add_controller_option(p)
    p.add_argument(
        "--timestep",
        type=timestep_type,
        default=DEFAULT_TIMESTEP_S,
        metavar="DT",
        help=f"physics step (default {DEFAULT_TIMESTEP_S:g} s; the paper's 1e-4 also runs in real time)",
    )
    p.add_argument(
        "--strategies-dir",
        type=Path,
        default=Path("strategies"),
        metavar="DIR",
        help="strategy files offered besides the built-ins, and where 'Save strategy' writes (default ./strategies)",
    )
    p.add_argument(
        "--out",
        type=Path,
        default=Path("studio-runs"),
        metavar="DIR",
        help="where 'Record' (and Ctrl-C) write the run since the last reset (default ./studio-runs)",
    )


def session_from(args: argparse.Namespace) -> Any:
    """The :class:`~wallclimb.simulation.live.LiveSession` the options describe (raises WallclimbError)."""
    from wallclimb.climbing.loader import load_strategy
    from wallclimb.errors import InvalidParameterError
    from wallclimb.model.anthropometry import BodyDimensions
    from wallclimb.model.mjcf import WallSpec
    from wallclimb.outputs.report import plot_run
    from wallclimb.routes import load_route
    from wallclimb.simulation.config import SimulationConfig
    from wallclimb.simulation.live import LiveSession

    if args.strategies_dir.exists() and not args.strategies_dir.is_dir():
        raise InvalidParameterError(f"--strategies-dir {args.strategies_dir}: not a folder")
    if args.out.exists() and not args.out.is_dir():
        raise InvalidParameterError(f"--out {args.out}: not a folder")
    route = load_route(args.route) if args.route is not None else None
    wall = WallSpec(height_m=climb_wall_height_m(args, route))
    config = SimulationConfig(
        strategy=load_strategy(args.strategy),
        duration_s=MAX_DURATION_S,  # a live session has no end of its own
        timestep_s=args.timestep,
        body=BodyDimensions(args.height_m, args.mass_kg),
        wall=wall,
        route=route,
        wall_angle_deg=args.wall_angle_deg,
        grip_limits=args.grip_limits,
        grip_distribution=args.grip_distribution,
        controller=args.controller,
    )
    return LiveSession(
        config, strategy_source=str(args.strategy), strategies_dir=args.strategies_dir, out_dir=args.out, plot=plot_run
    )


def save_on_exit(session: Any) -> str:
    """Record the run since the last reset (nothing is lost on Ctrl-C); one line saying where."""
    try:
        folder = session.record().result(timeout=120.0)
    except Exception as exc:
        return f"wallclimb: could not record the last run: {exc}"
    return f"wallclimb: recorded the run since the last reset in {folder}"
