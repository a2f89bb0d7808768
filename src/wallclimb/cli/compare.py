"""``wallclimb compare``: several strategies, each in its own worker, side by side.

Each strategy runs without video in a worker (local processes, or Ray with ``--ray`` /
``--address``: :mod:`wallclimb.simulation.executor`) and writes ``DIR/<strategy>/`` (``summary.json``,
``trajectory.npz``, ``climb.png``); the parent then writes ``compare.md``, ``compare.csv`` and
``compare.png``. A strategy that fails is a row saying why, not the end of the comparison.
"""

from __future__ import annotations

import argparse
import re
import signal
import sys
import time
from pathlib import Path
from typing import Any

from wallclimb.cli.options import (
    add_control_rate_option,
    add_execution_options,
    add_force_option,
    add_sim_options,
    add_wall_height_option,
)
from wallclimb.errors import InvalidParameterError, WallclimbError
from wallclimb.simulation.executor import Executor, RunSpec, StopSignals, check_engine, make_executor

PAPER_STRATEGIES: tuple[str, ...] = ("crosswise", "frog", "three-to-one", "async-frog", "leg-waiting-frog")
"""The five strategies of the paper (Sec. VI); ``all-at-once`` is available with ``--strategies``."""
DEFAULT_DURATION_S = 30.0


def add_parser(sub: Any) -> None:
    """Register ``compare``."""
    p = sub.add_parser(
        "compare",
        help="run several strategies in parallel and compare them",
        description="Run several strategies in parallel (processes or Ray); write compare.md, .csv and .png.",
    )
    p.add_argument(
        "--strategies",
        default=",".join(PAPER_STRATEGIES),
        metavar="A,B,...",
        help="comma-separated built-in names or .toml files (default: the paper's five)",
    )
    add_sim_options(p, default_duration=DEFAULT_DURATION_S)
    add_wall_height_option(p)
    add_control_rate_option(p)
    p.add_argument("--out", type=Path, required=True, metavar="DIR", help="output directory")
    add_execution_options(p, "worker processes (default: one per CPU core, at most one per strategy)")
    p.add_argument(
        "--plots",
        action="store_true",
        help="also draw each strategy's own climb.png (off by default: it costs each worker about a second)",
    )
    add_force_option(p)
    p.set_defaults(handler=handle)


def _dir_name(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9._-]+", "_", name).strip("._") or "strategy"


def plan_jobs(args: argparse.Namespace, out: Path) -> list[RunSpec]:
    """Check every strategy before starting any (raises WallclimbError)."""
    from wallclimb.climbing.loader import load_strategy

    sources = [s.strip() for s in str(args.strategies).split(",") if s.strip()]
    if not sources:
        raise InvalidParameterError("--strategies: give at least one strategy")
    jobs: list[RunSpec] = []
    seen: dict[str, str] = {}
    for src in sources:
        strategy = load_strategy(src)
        name = _dir_name(strategy.name if Path(src).suffix == ".toml" else src)
        if name in seen:
            raise InvalidParameterError(f"--strategies: {src!r} and {seen[name]!r} are both named {name!r}")
        seen[name] = src
        jobs.append(
            RunSpec(
                name=name,
                source=src,
                out=str(out / name),
                duration_s=args.duration,
                timestep_s=args.timestep,
                height_m=args.height_m,
                mass_kg=args.mass_kg,
                wall_height_m=args.wall_height_m,
                control_rate_hz=args.control_rate_hz,
                plot=bool(getattr(args, "plots", False)),
                controller=args.controller,
            )
        )
    return jobs


def run_all(jobs: list[RunSpec], executor: Executor, log: Any) -> tuple[dict[str, dict[str, Any]], int | None]:
    """Run the jobs on ``executor``; results by name, and the signal that stopped them (if any)."""
    results: dict[str, dict[str, Any]] = {}
    start = time.perf_counter()
    with StopSignals() as stop:
        try:
            for n_done, (i, res) in enumerate(executor.imap_unordered(jobs), start=1):
                if n_done == 1:  # the workers are running; load matplotlib for compare.png meanwhile
                    import wallclimb.outputs.plots  # noqa: F401
                results[jobs[i].name] = res
                _log_result(log, len(results), len(jobs), jobs[i].name, res, time.perf_counter() - start)
        except KeyboardInterrupt:
            executor.terminate()
            for j in jobs:
                results.setdefault(j.name, {"error": "interrupted"})
            return results, stop.signum or signal.SIGINT
    return results, None


def _log_result(log: Any, i: int, n: int, name: str, res: dict[str, Any], elapsed: float) -> None:
    s = res.get("summary")
    if s is None:
        what = f"failed: {res.get('error')}"
    else:
        what = f"height gained {s['height_gain_m']:+.2f} m{', FELL' if s['fell'] else ''}"
    print(f"[{i}/{n}] {name}: {what} ({elapsed:.0f} s)", file=log, flush=True)


def handle(args: argparse.Namespace) -> int:
    """Run the strategies and write the comparison."""
    from wallclimb.outputs.comparison import (
        COMPARE_CSV,
        COMPARE_MD,
        COMPARE_PLOT_FILE,
        StrategyResult,
        write_comparison,
    )
    from wallclimb.outputs.run_dir import RUN_OUTPUTS, prepare_output_dir
    from wallclimb.outputs.trajectory import Trajectory, load_trajectory

    out = Path(args.out)
    jobs = plan_jobs(args, out)
    check_engine(args.address, args.ray)
    out = prepare_output_dir(out, force=args.force, outputs=(COMPARE_MD, COMPARE_CSV, COMPARE_PLOT_FILE))
    for j in jobs:
        prepare_output_dir(Path(str(j.out)), force=args.force, outputs=RUN_OUTPUTS)
    with make_executor(args.workers, args.address, args.ray, jobs=len(jobs)) as executor:
        where = executor.describe()
        print(f"comparing {len(jobs)} strategies for {args.duration:g} s on {where}", file=sys.stderr, flush=True)
        raw, signum = run_all(jobs, executor, sys.stderr)

    results: list[StrategyResult] = []
    trajs: dict[str, Trajectory] = {}
    failed: dict[str, str] = {}
    for j in jobs:
        r = raw[j.name]
        results.append(StrategyResult(j.name, r.get("summary"), r.get("error")))
        if r.get("summary") is None:
            failed[j.name] = str(r.get("error"))
            continue
        try:
            trajs[j.name] = load_trajectory(Path(str(j.out)) / "trajectory.npz")
        except WallclimbError as exc:
            failed[j.name] = str(exc)
    settings = {
        "duration": f"{args.duration:g} s",
        "timestep": f"{args.timestep:g} s",
        "climber": f"{args.height_m:g} m / {args.mass_kg:g} kg",
        "wall": f"{args.wall_height_m:g} m",
        "executed on": where,
    }
    from wallclimb.outputs.plots import plot_compare  # matplotlib, only now: the workers are done

    plot = plot_compare(trajs, out / COMPARE_PLOT_FILE, failed=failed)
    per_run_files = "summary.json, trajectory.npz" + (", climb.png" if args.plots else "")
    per_run = [f"{j.name}/: {per_run_files}" for j in jobs if j.name in trajs]
    md, csv_path = write_comparison(out, results, settings, [COMPARE_PLOT_FILE, *per_run])
    print(md.read_text(encoding="utf-8"), end="", file=sys.stdout)
    for f in (md, csv_path, plot):
        print(f"  wrote {f}", file=sys.stdout)
    if signum is not None:
        return 128 + signum
    return 0
