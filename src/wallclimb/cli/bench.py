"""``wallclimb bench``: bare physics vs the full climbing simulation (see docs/performance.md)."""

from __future__ import annotations

import argparse
import json
from typing import Any

from wallclimb.cli.options import add_control_rate_option, duration_type, timestep_type
from wallclimb.errors import InvalidParameterError
from wallclimb.simulation.config import DEFAULT_TIMESTEP_S


def add_parser(sub: Any) -> None:
    """Register ``bench``."""
    p = sub.add_parser("bench", help="measure simulation speed", description="Bare physics vs full simulation speed.")
    p.add_argument(
        "--timestep",
        type=timestep_type,
        default=DEFAULT_TIMESTEP_S,
        metavar="DT",
        help=f"physics step (default {DEFAULT_TIMESTEP_S:g}; the paper's is 1e-4)",
    )
    p.add_argument("--seconds", type=duration_type, default=5.0, metavar="S", help="simulated seconds per measurement")
    add_control_rate_option(p)
    p.add_argument(
        "--repeat",
        type=int,
        default=3,
        metavar="N",
        help="measure N times and report the fastest of each (default %(default)s)",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(handler=handle)


def handle(args: argparse.Namespace) -> int:
    """Run and print."""
    from wallclimb.simulation.bench import best_of, run_bench

    if args.repeat < 1:
        raise InvalidParameterError(f"--repeat={args.repeat} must be at least 1")
    runs = [
        run_bench(timestep_s=args.timestep, seconds=args.seconds, control_rate_hz=args.control_rate_hz)
        for _ in range(args.repeat)
    ]
    r = best_of(runs)
    if args.json:
        print(json.dumps(r.as_dict()))
        return 0
    print(f"timestep {r.timestep_s:g} s, control {r.control_rate_hz:g} Hz, {r.seconds:g} s simulated per run")
    print(f"  bare physics : {r.bare_steps_per_s:10.0f} steps/s  {r.bare_rtf:6.2f}x real time")
    print(f"  full climbing: {r.full_steps_per_s:10.0f} steps/s  {r.full_rtf:6.2f}x real time")
    print(f"  ratio full/bare: {r.ratio:.3f}")
    return 0
