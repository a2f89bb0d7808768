"""Shared command-line options and their validation (one clear line on bad input)."""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from typing import Any

from wallclimb.model.anthropometry import DEFAULT_HEIGHT_M, DEFAULT_MASS_KG, HEIGHT_RANGE_M, MASS_RANGE_KG
from wallclimb.model.mjcf import WALL_HEIGHT_RANGE_M
from wallclimb.routes.route import WALL_ANGLE_RANGE_DEG
from wallclimb.simulation.config import (
    DEFAULT_TIMESTEP_S,
    MAX_DURATION_S,
    MAX_TIMESTEP_S,
    MIN_CONTROL_RATE_HZ,
    MIN_TIMESTEP_S,
)


def number_type(name: str, low: float, high: float, low_open: bool, unit: str) -> Callable[[str], float]:
    """An argparse ``type`` accepting a finite number in the range (messages name the value and the range)."""

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
        ok = math.isfinite(value) and (value > low if low_open else value >= low) and value <= high
        if not ok:
            lo = f"> {low:g}" if low_open else f">= {low:g}"
            raise argparse.ArgumentTypeError(f"{text} is out of range; allowed: {lo} and <= {high:g} {unit}")
        return value

    return parse


duration_type = number_type("--duration", 0.0, MAX_DURATION_S, True, "s")
timestep_type = number_type("--timestep", MIN_TIMESTEP_S, MAX_TIMESTEP_S, False, "s")
height_type = number_type("--height-m", HEIGHT_RANGE_M[0], HEIGHT_RANGE_M[1], False, "m")
control_rate_type = number_type("--control-rate-hz", MIN_CONTROL_RATE_HZ, 1e5, False, "Hz")
mass_type = number_type("--mass-kg", MASS_RANGE_KG[0], MASS_RANGE_KG[1], False, "kg")
wall_angle_type = number_type("--wall-angle-deg", WALL_ANGLE_RANGE_DEG[0], WALL_ANGLE_RANGE_DEG[1], False, "degrees")
wall_height_type = number_type("--wall-height-m", WALL_HEIGHT_RANGE_M[0], WALL_HEIGHT_RANGE_M[1], False, "m")


def add_body_options(p: argparse.ArgumentParser) -> None:
    """``--height-m`` and ``--mass-kg``."""
    p.add_argument(
        "--height-m",
        type=height_type,
        default=DEFAULT_HEIGHT_M,
        metavar="H",
        help=f"climber height, {HEIGHT_RANGE_M[0]:g}-{HEIGHT_RANGE_M[1]:g} m (default {DEFAULT_HEIGHT_M:g})",
    )
    p.add_argument(
        "--mass-kg",
        type=mass_type,
        default=DEFAULT_MASS_KG,
        metavar="M",
        help=f"climber mass, {MASS_RANGE_KG[0]:g}-{MASS_RANGE_KG[1]:g} kg (default {DEFAULT_MASS_KG:g})",
    )


def add_sim_options(p: argparse.ArgumentParser, default_duration: float = 60.0) -> None:
    """``--duration``, ``--timestep``, the body options and ``--controller``."""
    p.add_argument(
        "--duration",
        type=duration_type,
        default=default_duration,
        metavar="S",
        help=f"simulated seconds (default {default_duration:g})",
    )
    p.add_argument(
        "--timestep",
        type=timestep_type,
        default=DEFAULT_TIMESTEP_S,
        metavar="DT",
        help=f"physics step, {MIN_TIMESTEP_S:g} <= DT <= {MAX_TIMESTEP_S:g} s (default {DEFAULT_TIMESTEP_S:g}; "
        "the paper's is 1e-4); at most 1e9 steps in --duration",
    )
    add_body_options(p)
    add_controller_option(p)


def add_route_options(p: argparse.ArgumentParser) -> None:
    """``--route`` and ``--wall-angle-deg``."""
    p.add_argument(
        "--route",
        metavar="NAME|FILE",
        help="climb a route of holds: a built-in route (`wallclimb routes`), random:SEED, or a .toml route file "
        "(default: the paper's free wall, any point grips)",
    )
    p.add_argument(
        "--wall-angle-deg",
        type=wall_angle_type,
        default=None,
        metavar="A",
        help=f"wall tilt about its bottom edge, {WALL_ANGLE_RANGE_DEG[0]:g} to {WALL_ANGLE_RANGE_DEG[1]:g} degrees "
        "(> 0 overhanging); default the route's angle, or 0",
    )


def add_grip_limits_option(p: argparse.ArgumentParser) -> None:
    """``--grip-limits``."""
    p.add_argument(
        "--grip-limits",
        action="store_true",
        help="grip strength on the free wall: a hand holds at most what a jug holds (1 body weight), a foot "
        "only pushes (always on with --route). A blank wall has nothing to hold: expect falls",
    )


def add_grip_distribution_option(p: argparse.ArgumentParser) -> None:
    """``--grip-distribution``."""
    p.add_argument(
        "--grip-distribution",
        choices=("effort", "least-norm"),
        default=None,
        help="how the holding grips share the body's load: effort (least joint torque for the strength, with "
        "compliant Holding and the strategy's swing ramps) or least-norm (the weighted least-norm split, the "
        "paper's springs and step); default effort on the free wall, least-norm on a route (docs/effort.md)",
    )


def controller_type(text: str) -> str:
    """``--controller``: a preset name or a controller file, checked now (the value is passed on as given)."""
    from wallclimb.control.config import controller_config
    from wallclimb.errors import InvalidParameterError

    try:
        controller_config(text)
    except InvalidParameterError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return text


def add_controller_option(p: argparse.ArgumentParser) -> None:
    """``--controller``: a preset of the controller's tuning or a controller file (``control/config.py``)."""
    p.add_argument(
        "--controller",
        type=controller_type,
        default="default",
        metavar="{default,paper,FILE}",
        help="the controller's tuning: default (effort-shaped: effort-optimal grip split, compliant Holding, "
        "ramps, release ramp, hang settings), paper (the paper's laws: plain PD, gravity compensation, "
        "Eq. 3 touch-wall, steps, least-norm grip support), or a controller file (.toml: preset = NAME and "
        "the fields it changes, e.g. an optimiser's controller.toml); docs/effort.md",
    )


def workers_type(text: str) -> int:
    """``--workers`` / ``--jobs``: a whole number from 1 to 256."""
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number, got {text!r}") from None
    if not 1 <= n <= 256:
        raise argparse.ArgumentTypeError(f"{text} is out of range: allowed 1..256")
    return n


def add_force_option(p: argparse.ArgumentParser) -> None:
    """``--force``: write into an output directory that wallclimb did not create (``outputs.run_dir``)."""
    p.add_argument("--force", action="store_true", help="write into an existing directory wallclimb did not create")


def add_execution_options(p: argparse.ArgumentParser, workers_help: str) -> None:
    """``--workers`` (alias ``--jobs``), ``--address`` and ``--ray``: where the runs execute."""
    p.add_argument(
        "--workers", "--jobs", dest="workers", type=workers_type, default=None, metavar="N", help=workers_help
    )
    p.add_argument(
        "--address",
        default=None,
        metavar="ADDR",
        help="run on a Ray cluster: 'auto' (the cluster this machine belongs to) or HOST:PORT of its head",
    )
    p.add_argument("--ray", action="store_true", help="run on a local Ray instance instead of local processes")


def add_wall_height_option(p: argparse.ArgumentParser, routes: bool = False) -> None:
    """``--wall-height-m`` with the default wall's height (``run`` has its own: a route may set it).

    ``routes``: the command takes routes, whose own height applies while the option keeps its default.
    """
    from wallclimb.model.mjcf import WallSpec

    note = "; on a route: the route's own height unless given" if routes else ""
    p.add_argument(
        "--wall-height-m",
        type=wall_height_type,
        default=WallSpec().height_m,
        metavar="H",
        help=f"wall height, {WALL_HEIGHT_RANGE_M[0]:g}-{WALL_HEIGHT_RANGE_M[1]:g} m (default %(default)g m{note})",
    )


def add_climb_wall_height_option(p: argparse.ArgumentParser) -> None:
    """``--wall-height-m`` of one climb (``run``, ``studio``, ``view``): default the route's height, or the
    default wall's; :func:`climb_wall_height_m` resolves it."""
    from wallclimb.model.mjcf import WallSpec

    p.add_argument(
        "--wall-height-m",
        type=wall_height_type,
        default=None,
        metavar="H",
        help=f"wall height, {WALL_HEIGHT_RANGE_M[0]:g}-{WALL_HEIGHT_RANGE_M[1]:g} m (default the route's, or "
        f"{WallSpec().height_m:g} m); the climb ends when a hand grips near the top (on a route: the highest hold)",
    )


def climb_wall_height_m(args: argparse.Namespace, route: Any) -> float:
    """The wall height ``--wall-height-m`` asks for: given, else the route's, else the default wall's."""
    from wallclimb.model.mjcf import WallSpec

    if args.wall_height_m is not None:
        return float(args.wall_height_m)
    if route is not None and route.wall_height_m is not None:
        return float(route.wall_height_m)
    return WallSpec().height_m


def add_control_rate_option(p: argparse.ArgumentParser) -> None:
    """``--control-rate-hz``."""
    from wallclimb.simulation.config import DEFAULT_CONTROL_RATE_HZ

    p.add_argument(
        "--control-rate-hz",
        type=control_rate_type,
        default=DEFAULT_CONTROL_RATE_HZ,
        metavar="HZ",
        help="rate of state machines, strategy and feed-forward torques (default %(default)g Hz, at most one "
        "tick per physics step; PD runs every step)",
    )
