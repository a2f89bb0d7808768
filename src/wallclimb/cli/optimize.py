"""``wallclimb optimize``: CMA-ES over a strategy's numbers; writes ``best.toml`` and the search's record.

Outputs in ``--out``: ``best.toml`` (a strategy file), ``controller.toml`` (its controller file, for
``--controller``), ``history.csv`` (every evaluation),
``summary.json`` (``start_objective``, ``best_objective``, ``evaluations``, ``best_summary``) and
``convergence.png``. The objective is documented in :mod:`wallclimb.outputs.objective`, the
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
    add_route_options,
    add_sim_options,
    add_wall_height_option,
    number_type,
)
from wallclimb.errors import InvalidParameterError, OutputDirectoryError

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
        default=None,
        metavar="N",
        help="evaluations in all, the start strategy's included (default 200; with --resume: the saved search's, "
        "or more to extend it)",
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
        help="what to optimise: comma-separated delays, timings, poses (the strategy's), controller (the "
        "controller's effort-shaping fields, written to controller.toml; default: delays,timings,poses)",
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
    p.add_argument("--out", type=Path, default=None, metavar="DIR", help="output directory (a new search)")
    p.add_argument(
        "--resume",
        type=Path,
        default=None,
        metavar="DIR",
        help="go on with the interrupted search in DIR (its search.json): the same candidates and scores as "
        "if it had never stopped; its own settings apply, only --budget and where it runs are read",
    )
    p.add_argument(
        "--force",
        action="store_true",
        help="write into an existing directory wallclimb did not create, or start a new search over the one "
        "in --out (its files are replaced)",
    )
    p.set_defaults(handler=handle)


def reproduce_command(settings: Any, out: Path) -> str:
    """The ``wallclimb run`` command line that reproduces ``best_summary``."""
    s = settings
    parts = ["wallclimb run", f"--strategy {out / 'best.toml'}", f"--controller {out / 'controller.toml'}"]
    parts += [f"--duration {s.duration_s:g}"]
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
    from wallclimb.optimize.cmaes import OptimizeSettings
    from wallclimb.optimize.params import parse_groups
    from wallclimb.simulation.executor import check_engine, require

    require("cma", "optimize")
    check_engine(args.address, args.ray)
    if args.resume is not None:
        return _search(args, *_resumed(args))
    if args.out is None:
        raise InvalidParameterError("optimize: give --out DIR for a new search, or --resume DIR to go on with one")
    base = load_strategy(args.strategy)
    strategy_text = _strategy_text(str(args.strategy))
    if args.route is not None:
        from wallclimb.routes import load_route

        load_route(args.route)  # a bad route: one line now, not one failed run per candidate
    settings = OptimizeSettings(
        source=str(args.strategy),
        budget=args.budget if args.budget is not None else 200,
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
    _refuse_existing_search(Path(args.out), args.force)
    return _search(args, Path(args.out), settings, base, strategy_text, None)


def _strategy_text(source: str) -> str:
    """The text the start strategy was parsed from (kept in search.json for --resume)."""
    from wallclimb.climbing.loader import builtin_names, builtin_text, read_strategy_text

    return builtin_text(source) if source in builtin_names() else read_strategy_text(Path(source))


def _refuse_existing_search(out: Path, force: bool) -> None:
    from wallclimb.optimize.report import HISTORY_FILE, SEARCH_FILE

    if not force and ((out / SEARCH_FILE).is_file() or (out / HISTORY_FILE).is_file()):
        raise OutputDirectoryError(
            f"--out {out}: holds a search already ({HISTORY_FILE}); pass --resume {out} to go on with it, or "
            "--force to start a new one in its place"
        )


def _resumed(args: argparse.Namespace) -> tuple[Path, Any, Any, str, Any]:
    """``(out, settings, base strategy, its text, state)`` of the search saved in ``--resume DIR``."""
    from dataclasses import replace

    from wallclimb.climbing.loader import parse_strategy
    from wallclimb.optimize.report import read_search

    out = Path(args.resume)
    if args.out is not None and Path(args.out).resolve() != out.resolve():
        raise InvalidParameterError(f"--out {args.out} and --resume {out}: a resumed search writes into its own DIR")
    settings, text, state = read_search(out)
    if args.budget is not None:
        settings = replace(settings, budget=args.budget)
    if len(state.evaluations) > settings.budget:
        raise InvalidParameterError(
            f"--budget {settings.budget}: the saved search has {len(state.evaluations)} evaluations already"
        )
    return out, settings, parse_strategy(text, source=settings.source), text, state


def _search(args: argparse.Namespace, out: Path, settings: Any, base: Any, strategy_text: str, state: Any) -> int:
    """Run (or go on with) the search into ``out`` and write its files."""
    from wallclimb.optimize.cmaes import OptimizationResult, optimize
    from wallclimb.optimize.report import (
        CONVERGENCE_FILE,
        OPTIMIZE_OUTPUTS,
        plot_convergence,
        write_results,
        write_search,
    )
    from wallclimb.outputs.run_dir import prepare_output_dir
    from wallclimb.simulation.executor import make_executor

    out = prepare_output_dir(out, force=args.force, outputs=OPTIMIZE_OUTPUTS)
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
            write_search(out, r, settings, strategy_text)
            g = r.evaluations[-1].generation
            print(
                f"[{len(r.evaluations)}/{settings.budget}] generation {g}: best objective {r.best.objective:+.4f} "
                f"(start {r.start.objective:+.4f}) ({time.perf_counter() - start:.0f} s)",
                file=sys.stderr,
                flush=True,
            )

        result = optimize(settings, base, executor, on_generation=progress, resume=state)
    if not result.evaluations:
        print("wallclimb: interrupted before any evaluation finished", file=sys.stderr)
        return 128 + int(result.signum or 2)
    write_results(out, result, settings, where, time.perf_counter() - start)
    write_search(out, result, settings, strategy_text)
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
