"""Issue 3's acceptance runs: every strategy x three body sizes, 60 s each, as a markdown table.

Usage::

    .venv/bin/python benchmarks/strategy_matrix.py [--duration 60] [--jobs 2] > docs/results.md

Each run is ``wallclimb run --strategy S --duration 60 --no-video`` (the Python API, same code) on
the default wall (10 m: a run stops early when a hand grips near the top).
"""

from __future__ import annotations

import argparse
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

from wallclimb.climbing.loader import load_strategy
from wallclimb.model.anthropometry import BodyDimensions
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation

ROOT = Path(__file__).resolve().parents[1]
STRATEGIES = (
    "crosswise",
    "frog",
    "three-to-one",
    "async-frog",
    "leg-waiting-frog",
    "all-at-once",
    str(ROOT / "examples" / "strategies" / "one-limb-at-a-time.toml"),
)
SIZES = ((1.75, 70.0), (1.55, 50.0), (1.95, 100.0))


def run_one(job: tuple[str, float, float, float]) -> dict[str, Any]:
    """One 60 s run; returns its summary."""
    strategy, height_m, mass_kg, duration_s = job
    config = SimulationConfig(
        strategy=load_strategy(strategy), duration_s=duration_s, body=BodyDimensions(height_m, mass_kg)
    )
    return ClimbSimulation(config).run()


def passes(s: dict[str, Any]) -> bool:
    """Issue 3's criteria for a paper strategy."""
    return bool(
        s["height_gain_m"] >= 3.0
        and not s["fell"]
        and s["max_reach_time_s"] <= 2.0
        and s["max_wall_penetration_m"] <= 0.02
        and s["max_torso_yaw_deg"] < 45
        and s["max_torso_roll_deg"] < 45
        and all(s["peak_torque_nm"][j] <= s["torque_limit_nm"][j] for j in s["peak_torque_nm"])
    )


def _most_saturated(s: dict[str, Any]) -> str:
    joint, fraction = max(s["torque_saturated_fraction"].items(), key=lambda kv: kv[1])
    return f"{joint} {100 * fraction:.0f} %"


def main(argv: list[str] | None = None) -> int:
    """Run the matrix and print the table."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--duration", type=float, default=60.0)
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args(argv)
    jobs = [(s, h, m, args.duration) for h, m in SIZES for s in STRATEGIES]
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        results = list(pool.map(run_one, jobs))
    out = sys.stdout
    print(f"# Climbing results ({args.duration:g} s runs)\n", file=out)
    print(
        "Measured with `.venv/bin/python benchmarks/strategy_matrix.py --duration "
        f"{args.duration:g} > docs/results.md` (same code as `wallclimb run --duration {args.duration:g} "
        "--no-video`; default 2 ms step, 10 m wall: a run that tops out stops early).\n",
        file=out,
    )
    print(
        "*Peak torque / limit* is the largest ratio over the 26 joints of the peak torque to the "
        "strength table (`model/skeleton.py`); torques are clamped there, so 1.00 means some joint "
        "used its full strength at some moment. *Most time at a limit* is the joint that spent the "
        "largest share of the run (sampled every 10 ms) at its strength limit.\n",
        file=out,
    )
    print(
        "| climber | strategy | height gained (m) | simulated (s) | fell | topped out | swings | give-ups "
        "| max reach (s) | max penetration (cm) | max torso yaw / roll (deg) | peak torque / limit "
        "| most time at a limit | passes issue 3 |",
        file=out,
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|", file=out)
    for (_, h, m, _), s in zip(jobs, results, strict=True):
        expected_fall = s["strategy"] == "all-at-once"
        verdict = (
            ("falls, as it should" if s["fell"] else "DOES NOT FALL")
            if expected_fall
            else ("yes" if passes(s) else "NO")
        )
        print(
            f"| {h:g} m / {m:g} kg | {s['strategy']} | {s['height_gain_m']:.2f} | {s['duration_s']:.1f} | "
            f"{'yes' if s['fell'] else 'no'} | {'yes' if s['topped_out'] else 'no'} | {sum(s['swings'].values())} | "
            f"{sum(s['give_ups'].values())} | {s['max_reach_time_s']:.2f} | {100 * s['max_wall_penetration_m']:.1f} | "
            f"{s['max_torso_yaw_deg']:.0f} / {s['max_torso_roll_deg']:.0f} | {s['peak_torque_fraction']:.2f} "
            f"| {_most_saturated(s)} | {verdict} |",
            file=out,
        )
    print(
        "\nRoutes of holds, grip strength and inclined walls (issue 10): [route-results.md](route-results.md), "
        "measured with `benchmarks/route_matrix.py`.",
        file=out,
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
