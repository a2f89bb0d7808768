"""Same climb at every step and control rate? (docs/performance.md, "Time step and control rate").

Usage::

    .venv/bin/python benchmarks/timestep_equivalence.py [--duration 60] [--strategy crosswise] [--jobs 2]

Runs the strategy at the paper's 1e-4 s step with the controller at 1 kHz (the documented rate) and
at 10 kHz (everything every physics step), and at 1e-3 s and the default 2e-3 s, and prints height
gained, swings and the difference from the 1e-4 s / 10 kHz reference.
"""

from __future__ import annotations

import argparse
from concurrent.futures import ProcessPoolExecutor
from typing import Any

from wallclimb.climbing.loader import load_strategy
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation

CASES = ((1e-4, 10000.0), (1e-4, 1000.0), (1e-3, 1000.0), (2e-3, 1000.0))


def run_case(job: tuple[str, float, float, float]) -> dict[str, Any]:
    """One run; returns its summary."""
    strategy, duration_s, dt, rate = job
    config = SimulationConfig(
        strategy=load_strategy(strategy), duration_s=duration_s, timestep_s=dt, control_rate_hz=rate
    )
    return ClimbSimulation(config).run()


def main(argv: list[str] | None = None) -> int:
    """Print the table."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--duration", type=float, default=60.0)
    parser.add_argument("--strategy", default="crosswise")
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args(argv)
    jobs = [(args.strategy, args.duration, dt, rate) for dt, rate in CASES]
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        results = list(pool.map(run_case, jobs))
    ref = results[0]["height_gain_m"]
    print(f"{args.strategy}, {args.duration:g} s simulated\n")
    print(
        "| step (s) | controller (Hz) | height gained (m) | vs 1e-4 s / 10 kHz | swings | give-ups "
        "| fell | wall time (s) |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for (_, _, dt, _), s in zip(jobs, results, strict=True):
        diff = 100.0 * (s["height_gain_m"] - ref) / ref
        print(
            f"| {dt:g} | {s['control_rate_hz']:g} | {s['height_gain_m']:.3f} | {diff:+.1f} % | "
            f"{sum(s['swings'].values())} | {sum(s['give_ups'].values())} | {'yes' if s['fell'] else 'no'} | "
            f"{s['wall_time_s']:.1f} |"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
