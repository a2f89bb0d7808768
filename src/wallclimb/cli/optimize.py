"""``wallclimb optimize``: CMA-ES over a strategy's numbers; writes ``best.toml`` and the search's record.

Outputs in ``--out``: ``best.toml`` (a strategy file), ``history.csv`` (every evaluation),
``summary.json`` (``start_objective``, ``best_objective``, ``evaluations``, ``best_summary``) and
``convergence.png``. The objective is documented in :mod:`wallclimb.optimize.objective`, the
parameters and their scaling in :mod:`wallclimb.optimize.params`. Ctrl-C keeps everything evaluated so
far (exit 130).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

from wallclimb.cli.options import (
    add_control_rate_option,
    add_execution_options,
    add_force_option,
    add_route_options,
    add_sim_options,
    add_wall_height_option,
    number_type,
)

DEFAULT_SIGMA0 = 0.07
DEFAULT_POPSIZE = 8
"""Same as :data:`wallclimb.optimize.cmaes.DEFAULT_SIGMA0` and ``DEFAULT_POPSIZE`` (not imported: the parser
must not load the optimiser)."""


def _int_type(flag: str, low: int, high: int) -> Any:
    def parse(text: str) -> int:
        try:
            n = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be a whole number, got {text!r}") from None
        if not low <= n <= high:
            raise argparse.ArgumentTypeError(f"{text} is out of range; allowed: {low}..{high}")
        return n

    return parse


def add_parser(sub: Any) -> None:
    """Register ``optimize``."""
    p = sub.add_parser(
        "optimize",
        help="find a faster strategy with CMA-ES (writes best.toml)",
        description="CMA-ES over a strategy's rule delays, per-limb timings and desired poses, on the free "
        "wall or on a route (--route, --wall-angle-deg); writes best.toml, history.csv, summary.json, "
        "convergence.png.",
    )
    p.add_argument("--strategy", default="crosswise", metavar="NAME|FILE", help="start strategy (default %(default)s)")
    add_sim_options(p, default_duration=30.0)
    add_route_options(p)
    p.add_argument(
        "--budget",
        type=_int_type("--budget", 2, 1_000_000),
        default=200,
        metavar="N",
        help="evaluations in all, the start strategy's included (default %(default)s)",
    )
    p.add_argument(
        "--seed",
        type=_int_type("--seed", 0, 2**31 - 1),
        default=1,
        metavar="K",
        help="CMA-ES seed (default %(default)s)",
    )
    p.add_argument(
        "--params",
        default="delays,timings,poses",
        metavar="GROUPS",
        help="what to optimise: comma-separated delays, timings, poses (default: all three)",
    )
    p.add_argument(
        "--popsize",
        type=_int_type("--popsize", 2, 10_000),
        default=DEFAULT_POPSIZE,
        metavar="P",
        help="candidates per generation (default %(default)s: more generations in a small budget than "
        "CMA-ES's own 4 + 3 ln n, 15 for 47 parameters)",
    )
    p.add_argument(
        "--sigma0",
        type=number_type("--sigma0", 0.0, 1.0, True, "(a fraction of each range)"),
        default=DEFAULT_SIGMA0,
        metavar="S",
        help="CMA-ES's first step, as a fraction of every parameter's range (default %(default)g: a search "
        "near the start strategy; larger explores further, and may trade effort for speed)",
    )
    add_wall_height_option(p, routes=True)
    add_control_rate_option(p)
    add_execution_options(p, "worker processes (default: one per CPU core)")
    p.add_argument("--out", type=Path, required=True, metavar="DIR", help="output directory")
    add_force_option(p)
    p.set_defaults(handler=handle)


def reproduce_command(settings: Any, out: Path) -> str:
    """The ``wallclimb run`` command line that reproduces ``best_summary``."""
    s = settings
    parts = ["wallclimb run", f"--strategy {out / 'best.toml'}", f"--duration {s.duration_s:g}"]
    parts += [f"--height-m {s.height_m:g}", f"--mass-kg {s.mass_kg:g}", f"--timestep {s.timestep_s:g}"]
    from wallclimb.model.mjcf import WallSpec

    # on a route, the default wall height means "the route's own" (as in `wallclimb run`)
    parts += (
        [f"--wall-height-m {s.wall_height_m:g}"] if s.route is None or s.wall_height_m != WallSpec().height_m else []
    )
    parts += [f"--route {s.route}"] if s.route is not None else []
    parts += [f"--wall-angle-deg {s.wall_angle_deg:g}"] if s.wall_angle_deg is not None else []
    parts += [f"--control-rate-hz {s.control_rate_hz:g}", "--no-video", "--out DIR"]
    return " ".join(parts)


def handle(args: argparse.Namespace) -> int:
    """Run the search and write its files."""
    from wallclimb.climbing.loader import load_strategy
    from wallclimb.optimize.cmaes import OptimizationResult, OptimizeSettings, optimize
    from wallclimb.optimize.params import parse_groups
    from wallclimb.optimize.report import CONVERGENCE_FILE, OPTIMIZE_OUTPUTS, plot_convergence, write_results
    from wallclimb.outputs.run_dir import prepare_output_dir
    from wallclimb.simulation.executor import check_engine, make_executor, require

    require("cma", "optimize")
    check_engine(args.address, args.ray)
    base = load_strategy(args.strategy)
    if args.route is not None:
        from wallclimb.routes import load_route

        load_route(args.route)  # a bad route: one line now, not one failed run per candidate
    settings = OptimizeSettings(
        source=str(args.strategy),
        budget=args.budget,
        duration_s=args.duration,
        groups=parse_groups(args.params),
        seed=args.seed,
        popsize=args.popsize,
        sigma0=args.sigma0,
        height_m=args.height_m,
        mass_kg=args.mass_kg,
        timestep_s=args.timestep,
        wall_height_m=args.wall_height_m,
        control_rate_hz=args.control_rate_hz,
        route=args.route,
        wall_angle_deg=args.wall_angle_deg,
        controller=args.controller,
    )
    out = prepare_output_dir(Path(args.out), force=args.force, outputs=OPTIMIZE_OUTPUTS)
    start = time.perf_counter()
    with make_executor(args.workers, args.address, args.ray) as executor:
        where = executor.describe()
        print(
            f"optimizing {base.name!r}: {settings.budget} evaluations of {settings.duration_s:g} s on {where}",
            file=sys.stderr,
            flush=True,
        )

        def progress(r: OptimizationResult) -> None:
            write_results(out, r, settings, where, time.perf_counter() - start)
            g = r.evaluations[-1].generation
            print(
                f"[{len(r.evaluations)}/{settings.budget}] generation {g}: best objective {r.best.objective:+.4f} "
                f"(start {r.start.objective:+.4f}) ({time.perf_counter() - start:.0f} s)",
                file=sys.stderr,
                flush=True,
            )

        result = optimize(settings, base, executor, on_generation=progress)
    if not result.evaluations:
        print("wallclimb: interrupted before any evaluation finished", file=sys.stderr)
        return 128 + int(result.signum or 2)
    write_results(out, result, settings, where, time.perf_counter() - start)
    plot_convergence(result, out / CONVERGENCE_FILE)
    best = result.best
    s = best.summary or {}
    print(
        f"best objective {best.objective:+.4f} (start {result.start.objective:+.4f}) at evaluation {best.index}: "
        f"climb rate {s.get('climb_rate_mps', float('nan')) * 100:.1f} cm/s, "
        f"{len(result.evaluations)} evaluations in {time.perf_counter() - start:.0f} s"
    )
    for name in OPTIMIZE_OUTPUTS:
        print(f"  wrote {out / name}")
    print(f"  reproduce the best run: {reproduce_command(settings, out)}")
    if result.interrupted:
        return 128 + int(result.signum or 2)
    return 0
