"""Issue 10's acceptance runs: routes x wall angles x strategies x body sizes, as a markdown table.

Usage::

    .venv/bin/python benchmarks/route_matrix.py [--duration 120] [--jobs 2] [--runs S:H:M,...] > docs/route-results.md

Each run is ``wallclimb run --route R --wall-angle-deg A --strategy S --duration 120 --no-video``
(the Python API, same code): a 6 m route, grip strength on (route mode always has it). A run passes
when the climber tops out (a hand holds the highest hold) within the duration, with no fall, every
grip formed within its hold's capture radius, and no hand's load over its hold's limit for longer
than the break time (0.1 s).

``--runs`` replaces the climbers and strategies of the matrix (default: :data:`RUNS`), as
``strategy:height_m:mass_kg`` items separated by commas, e.g. ``--runs frog:1.55:50,frog:1.95:100`` for
frog at the issue's small and large body sizes; each is run on every route and wall angle.
"""

from __future__ import annotations

import argparse
import sys
from concurrent.futures import ProcessPoolExecutor
from typing import Any

from wallclimb.climbing.loader import load_strategy
from wallclimb.control.grip_strength import HAND_BREAK_S
from wallclimb.errors import WallclimbError
from wallclimb.model.anthropometry import BodyDimensions
from wallclimb.routes import load_route
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation

ROUTES = ("ladder", "beginner", "random:1", "random:2", "random:3")
ANGLES_DEG = (-20.0, 0.0, 15.0)
RUNS = (("crosswise", 1.75, 70.0), ("frog", 1.75, 70.0), ("crosswise", 1.55, 50.0), ("crosswise", 1.95, 100.0))


def parse_runs(text: str) -> tuple[tuple[str, float, float], ...]:
    """``strategy:height_m:mass_kg[,...]`` as :data:`RUNS` items; :class:`ValueError` with one line if malformed."""
    runs = []
    for item in text.split(","):
        parts = item.strip().split(":")
        if len(parts) != 3 or not parts[0]:
            raise ValueError(f"--runs: {item.strip()!r} is not strategy:height_m:mass_kg (e.g. frog:1.55:50)")
        try:
            height_m, mass_kg = float(parts[1]), float(parts[2])
        except ValueError:
            raise ValueError(f"--runs: {item.strip()!r}: height and mass must be numbers") from None
        runs.append((parts[0], height_m, mass_kg))
    return tuple(runs)


def route_config(job: tuple[str, float, str, float, float, float]) -> SimulationConfig:
    """The climb of one job ``(route, wall angle, strategy, height_m, mass_kg, duration_s)``."""
    route, angle, strategy, height_m, mass_kg, duration_s = job
    return SimulationConfig(
        strategy=load_strategy(strategy),
        duration_s=duration_s,
        body=BodyDimensions(height_m, mass_kg),
        route=load_route(route),
        wall_angle_deg=angle,
    )


def run_one(job: tuple[str, float, str, float, float, float]) -> dict[str, Any]:
    """One run; returns its summary."""
    return ClimbSimulation(route_config(job)).run()


def passes(s: dict[str, Any], control_dt_s: float = 2e-3) -> bool:
    """Issue 10's criteria."""
    hands = [v for k, v in s["max_overload_s"].items() if k.endswith("hand")]
    return bool(
        s["topped_out"]
        and not s["fell"]
        and s["max_capture_ratio"] <= 1.0
        and max(hands) <= HAND_BREAK_S + control_dt_s + 1e-9
    )


def main(argv: list[str] | None = None) -> int:
    """Run the matrix and print the table."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--duration", type=float, default=120.0)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument(
        "--runs",
        default=None,
        help="strategy:height_m:mass_kg items separated by commas (default: the issue's four: "
        + ",".join(f"{s}:{h:g}:{m:g}" for s, h, m in RUNS)
        + ")",
    )
    args = parser.parse_args(argv)
    try:
        runs = RUNS if args.runs is None else parse_runs(args.runs)
        for s, h, m in runs:
            load_strategy(s)
            BodyDimensions(h, m)
    except (ValueError, WallclimbError) as exc:
        print(f"route_matrix: {exc}", file=sys.stderr)
        return 2
    jobs = [(r, a, s, h, m, args.duration) for s, h, m in runs for a in ANGLES_DEG for r in ROUTES]
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        results = list(pool.map(run_one, jobs))
    out = sys.stdout
    runs_opt = "" if args.runs is None else f" --runs {args.runs}"
    print(f"# Route results ({args.duration:g} s runs, grip strength on)\n", file=out)
    print(
        "Measured with `.venv/bin/python benchmarks/route_matrix.py --duration "
        f"{args.duration:g}{runs_opt} > docs/route-results.md` (same code as `wallclimb run --route R "
        "--wall-angle-deg A "
        f"--duration {args.duration:g} --no-video`; 6 m routes; a run that tops out stops early). *Passes*: topped "
        "out, no fall, every grip within its hold's capture radius, no hand over its limit longer than 0.1 s.\n",
        file=out,
    )
    print(
        "| climber | strategy | route | wall (deg) | height gained (m) | simulated (s) | fell | topped out | "
        "holds used | grip breaks (RH LH RF LF) | foot slips | stuck swings | peak grip (bw, RH LH RF LF) | passes |",
        file=out,
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|", file=out)
    passed = 0
    for (route, angle, strategy, h, m, _), s in zip(jobs, results, strict=True):
        ok = passes(s)
        passed += ok
        breaks = " ".join(str(v) for v in s["grip_breaks"].values())
        peaks = " ".join(f"{v:.2f}" for v in s["peak_grip_force_bw"].values())
        print(
            f"| {h:g} m / {m:g} kg | {strategy} | {route} | {angle:+g} | {s['height_gain_m']:.2f} | "
            f"{s['duration_s']:.1f} | {'yes' if s['fell'] else 'no'} | {'yes' if s['topped_out'] else 'no'} | "
            f"{s['holds_used']} | {breaks} | {sum(s['foot_slips'].values())} | {sum(s['stuck_swings'].values())} | "
            f"{peaks} | {'yes' if ok else 'no'} |",
            file=out,
        )
    print(f"\n{passed} of {len(jobs)} runs pass.", file=out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
