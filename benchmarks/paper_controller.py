"""The paper preset's acceptance: ``--controller paper`` climbs with the paper's strategies, all-at-once falls.

Usage::

    .venv/bin/python benchmarks/paper_controller.py [--duration 60] [--jobs 2]

Each of the five paper strategies (crosswise, frog, three-to-one, async-frog, leg-waiting-frog) must
gain at least 3 m in 60 s without a fall on the 1.75 m / 70 kg body; all-at-once must fall. Prints a
markdown table and exits 1 if any row fails (``tests/test_controller_config.py`` runs a 10 s proxy).
"""

from __future__ import annotations

import argparse
import sys
from concurrent.futures import ProcessPoolExecutor
from typing import Any

from wallclimb.climbing.loader import load_strategy
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation

PAPER_STRATEGIES = ("crosswise", "frog", "three-to-one", "async-frog", "leg-waiting-frog")
MIN_GAIN_M = 3.0


def run_one(job: tuple[str, float]) -> dict[str, Any]:
    name, duration_s = job
    return ClimbSimulation(
        SimulationConfig(strategy=load_strategy(name), duration_s=duration_s, controller="paper")
    ).run()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=60.0)
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    names = (*PAPER_STRATEGIES, "all-at-once")
    with ProcessPoolExecutor(args.jobs) as pool:
        runs = list(pool.map(run_one, [(n, args.duration) for n in names]))
    print("| strategy | height gained (m) | simulated (s) | fell | topped out | passes |")
    print("|---|---|---|---|---|---|")
    failed = 0
    for name, s in zip(names, runs, strict=True):
        ok = bool(s["fell"]) if name == "all-at-once" else (s["height_gain_m"] >= MIN_GAIN_M and not s["fell"])
        failed += not ok
        print(
            f"| {name} | {s['height_gain_m']:.2f} | {s['duration_s']:.1f} | {'yes' if s['fell'] else 'no'} | "
            f"{'yes' if s['topped_out'] else 'no'} | {'yes' if ok else 'NO'} |"
        )
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
