"""``wallclimb compare``: several strategies, each in its own process, side by side.

Each strategy runs without video in a worker process and writes ``DIR/<strategy>/`` (``summary.json``,
``trajectory.npz``, ``climb.png``); the parent then writes ``compare.md``, ``compare.csv`` and
``compare.png``. A strategy that fails is a row saying why, not the end of the comparison.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import re
import signal
import sys
import time
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass
from pathlib import Path
from types import FrameType
from typing import Any

from wallclimb.cli.options import add_sim_options, control_rate_type, wall_height_type
from wallclimb.errors import InvalidParameterError, WallclimbError
from wallclimb.model.mjcf import WALL_HEIGHT_RANGE_M, WallSpec
from wallclimb.simulation.config import DEFAULT_CONTROL_RATE_HZ

PAPER_STRATEGIES: tuple[str, ...] = ("crosswise", "frog", "three-to-one", "async-frog", "leg-waiting-frog")
"""The five strategies of the paper (Sec. VI); ``all-at-once`` is available with ``--strategies``."""
DEFAULT_DURATION_S = 30.0


def _cpu_count() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def _jobs_type(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--jobs must be a whole number, got {text!r}") from None
    if not 1 <= n <= 256:
        raise argparse.ArgumentTypeError(f"--jobs={text} is out of range: allowed 1..256")
    return n


def add_parser(sub: Any) -> None:
    """Register ``compare``."""
    p = sub.add_parser(
        "compare",
        help="run several strategies in parallel and compare them",
        description="Run several strategies in parallel processes; write compare.md, compare.csv, compare.png.",
    )
    p.add_argument(
        "--strategies",
        default=",".join(PAPER_STRATEGIES),
        metavar="A,B,...",
        help="comma-separated built-in names or .toml files (default: the paper's five)",
    )
    add_sim_options(p, default_duration=DEFAULT_DURATION_S)
    p.add_argument(
        "--wall-height-m",
        type=wall_height_type,
        default=WallSpec().height_m,
        metavar="H",
        help=f"wall height, {WALL_HEIGHT_RANGE_M[0]:g}-{WALL_HEIGHT_RANGE_M[1]:g} m (default %(default)g m)",
    )
    p.add_argument(
        "--control-rate-hz",
        type=control_rate_type,
        default=DEFAULT_CONTROL_RATE_HZ,
        metavar="HZ",
        help="rate of state machines, strategy and feed-forward torques (default %(default)g Hz)",
    )
    p.add_argument("--out", type=Path, required=True, metavar="DIR", help="output directory")
    p.add_argument(
        "--jobs",
        type=_jobs_type,
        default=None,
        metavar="N",
        help="worker processes (default: one per CPU core, at most one per strategy)",
    )
    p.add_argument(
        "--plots",
        action="store_true",
        help="also draw each strategy's own climb.png (off by default: it costs each worker about a second)",
    )
    p.add_argument("--force", action="store_true", help="write into an existing directory wallclimb did not create")
    p.set_defaults(handler=handle)


@dataclass(frozen=True)
class Job:
    """One strategy's run, as sent to a worker process."""

    name: str
    """Row label and sub-directory name."""
    source: str
    """Built-in name or strategy file path."""
    out: str
    duration_s: float
    timestep_s: float
    height_m: float
    mass_kg: float
    wall_height_m: float
    control_rate_hz: float = DEFAULT_CONTROL_RATE_HZ
    plot: bool = False
    """Also draw the run's own ``climb.png``."""


def _worker_init() -> None:
    """Workers leave SIGINT / SIGTERM to the parent, which stops them."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def run_job(job: Job) -> dict[str, Any]:
    """Worker: simulate one strategy into ``job.out``; ``{"summary": ...}`` or ``{"error": ...}``."""
    from wallclimb.climbing.loader import load_strategy
    from wallclimb.model.anthropometry import BodyDimensions
    from wallclimb.outputs.atomic import write_text_atomic
    from wallclimb.simulation.config import SimulationConfig
    from wallclimb.simulation.simulator import ClimbSimulation

    try:
        config = SimulationConfig(
            strategy=load_strategy(job.source),
            duration_s=job.duration_s,
            timestep_s=job.timestep_s,
            body=BodyDimensions(job.height_m, job.mass_kg),
            wall=WallSpec(height_m=job.wall_height_m),
            control_rate_hz=job.control_rate_hz,
        )
        out = Path(job.out)
        sim = ClimbSimulation(config, strategy_source=job.source)
        summary = sim.run(out_dir=out)
        traj_path = out / "trajectory.npz"
        if job.plot and traj_path.is_file():
            from wallclimb.outputs.plots import PLOT_FILE, plot_climb  # matplotlib: only when asked
            from wallclimb.outputs.trajectory import load_trajectory

            plot_climb(load_trajectory(traj_path), out / PLOT_FILE)
        write_text_atomic(out / "summary.json", json.dumps(summary, indent=2, sort_keys=True) + "\n")
        return {"summary": summary}
    except WallclimbError as exc:
        return {"error": str(exc)}
    except Exception as exc:  # one strategy's crash is its row, not the comparison's end
        return {"error": f"{type(exc).__name__}: {exc}"}


def _dir_name(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9._-]+", "_", name).strip("._") or "strategy"


def plan_jobs(args: argparse.Namespace, out: Path) -> list[Job]:
    """Check every strategy before starting any (raises WallclimbError)."""
    from wallclimb.climbing.loader import load_strategy

    sources = [s.strip() for s in str(args.strategies).split(",") if s.strip()]
    if not sources:
        raise InvalidParameterError("--strategies: give at least one strategy")
    jobs: list[Job] = []
    seen: dict[str, str] = {}
    for src in sources:
        strategy = load_strategy(src)
        name = _dir_name(strategy.name if Path(src).suffix == ".toml" else src)
        if name in seen:
            raise InvalidParameterError(f"--strategies: {src!r} and {seen[name]!r} are both named {name!r}")
        seen[name] = src
        jobs.append(
            Job(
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
            )
        )
    return jobs


class _Stop:
    """SIGINT / SIGTERM in the parent: remember the signal and unwind with KeyboardInterrupt."""

    def __init__(self) -> None:
        self.signum: int | None = None
        self._old: dict[int, Any] = {}

    def _handle(self, signum: int, frame: FrameType | None) -> None:
        if self.signum is None:
            self.signum = signum
            raise KeyboardInterrupt

    def __enter__(self) -> _Stop:
        for s in (signal.SIGINT, signal.SIGTERM):
            self._old[s] = signal.signal(s, self._handle)
        return self

    def __exit__(self, *exc: object) -> None:
        for s, h in self._old.items():
            signal.signal(s, h)


def _terminate(pool: ProcessPoolExecutor) -> None:
    """Stop the workers now (the executor has no public way to kill running tasks)."""
    procs = list(getattr(pool, "_processes", {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for p in procs:
        if p.is_alive():
            p.terminate()
    for p in procs:
        p.join(timeout=5)


def run_all(jobs: list[Job], workers: int, log: Any) -> tuple[dict[str, dict[str, Any]], int | None]:
    """Run the jobs on ``workers`` processes; results by name, and the signal that stopped them (if any)."""
    from concurrent.futures.process import BrokenProcessPool

    results: dict[str, dict[str, Any]] = {}
    start = time.perf_counter()
    # fork where there is one: the workers start with everything already imported (no GL context or
    # thread exists yet in this process), which is most of a short run's cost; spawn elsewhere.
    method = "fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn"
    ctx = multiprocessing.get_context(method)
    with _Stop() as stop:
        pool = ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_worker_init)
        try:
            pending: dict[Future[dict[str, Any]], Job] = {pool.submit(run_job, j): j for j in jobs}
            # The workers are forked now; load matplotlib for compare.png while they climb.
            import wallclimb.outputs.plots  # noqa: F401

            while pending:
                done, _ = wait(pending, return_when=FIRST_COMPLETED)
                for fut in done:
                    job = pending.pop(fut)
                    try:
                        res = fut.result()
                    except BrokenProcessPool:
                        res = {"error": "worker process died (crashed or killed)"}
                    results[job.name] = res
                    _log_result(log, len(results), len(jobs), job.name, res, time.perf_counter() - start)
            pool.shutdown(wait=True)
        except KeyboardInterrupt:
            _terminate(pool)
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
    from wallclimb.simulation import simulator  # noqa: F401 - imported once here, inherited by forked workers

    out = Path(args.out)
    jobs = plan_jobs(args, out)
    out = prepare_output_dir(out, force=args.force, outputs=(COMPARE_MD, COMPARE_CSV, COMPARE_PLOT_FILE))
    for j in jobs:
        prepare_output_dir(Path(j.out), force=args.force, outputs=RUN_OUTPUTS)
    workers = min(args.jobs or _cpu_count(), len(jobs))
    print(
        f"comparing {len(jobs)} strategies for {args.duration:g} s on {workers} process{'es' * (workers > 1)}",
        file=sys.stderr,
        flush=True,
    )
    raw, signum = run_all(jobs, workers, sys.stderr)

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
            trajs[j.name] = load_trajectory(Path(j.out) / "trajectory.npz")
        except WallclimbError as exc:
            failed[j.name] = str(exc)
    settings = {
        "duration": f"{args.duration:g} s",
        "timestep": f"{args.timestep:g} s",
        "climber": f"{args.height_m:g} m / {args.mass_kg:g} kg",
        "wall": f"{args.wall_height_m:g} m",
        "processes": workers,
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
