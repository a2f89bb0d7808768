"""``wallclimb sweep``: a grid of runs (strategies x heights x masses) on local processes or Ray.

Writes ``sweep.csv`` (one row per run), ``sweep.md`` (height gained, strategy x body), ``sweep.json``
(every run's full summary and where it ran) and the heatmap ``sweep.png``. A run that fails is a cell
saying so, not the end of the sweep; Ctrl-C keeps what finished (exit 130).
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
    add_execution_options,
    add_wall_height_option,
    duration_type,
    height_type,
    mass_type,
    timestep_type,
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
        help="run a grid of strategies x body sizes in parallel (processes or Ray)",
        description="Run every strategy for every height x mass; write sweep.csv, sweep.md, sweep.json, sweep.png.",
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
    p.add_argument(
        "--timestep",
        type=timestep_type,
        default=DEFAULT_TIMESTEP_S,
        metavar="DT",
        help=f"physics step (default {DEFAULT_TIMESTEP_S:g} s)",
    )
    add_wall_height_option(p)
    add_control_rate_option(p)
    add_execution_options(p, "worker processes (default: one per CPU core)")
    p.add_argument("--out", type=Path, required=True, metavar="DIR", help="output directory")
    p.add_argument("--force", action="store_true", help="write into an existing directory wallclimb did not create")
    p.set_defaults(handler=handle)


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
    cells = []
    for src, h, m in itertools.product(labels, args.heights, args.masses):
        spec = RunSpec(
            name=f"{labels[src]} {h:g} m / {m:g} kg",
            source=src,
            duration_s=args.duration,
            timestep_s=args.timestep,
            height_m=h,
            mass_kg=m,
            wall_height_m=args.wall_height_m,
            control_rate_hz=args.control_rate_hz,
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
        SweepCell(label, spec.height_m, spec.mass_kg, results.get(i, {"error": "interrupted"}))
        for i, (label, spec) in enumerate(cells)
    ]
    settings = {
        "duration": f"{args.duration:g} s",
        "timestep": f"{args.timestep:g} s",
        "wall": f"{args.wall_height_m:g} m",
        "executed on": where,
        "wall time": f"{time.perf_counter() - start:.1f} s",
    }
    paths = write_sweep(out, done, settings)
    print((out / "sweep.md").read_text(encoding="utf-8"), end="")
    for p in paths:
        print(f"  wrote {p}")
    return 0 if signum is None else 128 + signum
