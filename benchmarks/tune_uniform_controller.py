"""Effort goals and climb rates of some strategies on three bodies for one controller configuration.

Usage::

    .venv/bin/python benchmarks/tune_uniform_controller.py [strategies=crosswise,frog,async-frog]
        [sizes=0,1,2] [FIELD=VALUE ...]

``FIELD=VALUE`` changes a numeric field of the ``default`` preset (``control/config.py``), e.g.
``hang_effort_weight=0``. Each run is 60 s on the free wall; a row says ``ok`` when the run meets the
effort goals of docs/effort.md (at most 4 joints ever at a limit, none for more than 2 % of the run,
hand peak <= 1.2, foot peak <= 1.5, hands' 0.5 s average <= 0.8 body weights).
"""

from __future__ import annotations

import sys
from concurrent.futures import ProcessPoolExecutor
from typing import Any

from wallclimb.climbing.loader import load_strategy
from wallclimb.control.config import PRESETS
from wallclimb.model.anthropometry import BodyDimensions
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation

SIZES = ((1.75, 70.0), (1.55, 50.0), (1.95, 100.0))


def run(job: tuple[str, float, float, dict[str, float]]) -> dict[str, Any]:
    strategy, height_m, mass_kg, values = job
    config = SimulationConfig(
        strategy=load_strategy(strategy),
        duration_s=60.0,
        body=BodyDimensions(height_m, mass_kg),
        controller=PRESETS["default"].with_values(**values),
    )
    return ClimbSimulation(config).run()


def _peak(s: dict[str, Any], key: str, part: str) -> float:
    return max(v for k, v in s[key].items() if k.endswith(part))


def main() -> int:
    values: dict[str, float] = {}
    strategies = ["crosswise", "frog", "async-frog"]
    sizes = list(SIZES)
    for arg in sys.argv[1:]:
        key, _, value = arg.partition("=")
        if key == "sizes":
            sizes = [SIZES[int(i)] for i in value.split(",")]
        elif key == "strategies":
            strategies = value.split(",")
        else:
            values[key] = float(value)
    jobs = [(s, h, m, values) for s in strategies for h, m in sizes]
    with ProcessPoolExecutor(2) as pool:
        runs = list(pool.map(run, jobs))
    failing = 0
    for (strategy, height_m, _, _), r in zip(jobs, runs, strict=True):
        sat = max(r["torque_saturated_fraction"].values())
        hand = _peak(r, "peak_grip_force_bw", "hand")
        foot = _peak(r, "peak_grip_force_bw", "foot")
        hand_avg = _peak(r, "peak_grip_force_0p5s_bw", "hand")
        ok = sat <= 0.02 and r["joints_at_limit"] <= 4 and hand <= 1.2 and foot <= 1.5 and hand_avg <= 0.8
        failing += not ok
        print(
            f"{strategy:17s} {height_m:.2f} m  rate {100 * r['climb_rate_mps']:.2f} cm/s  "
            f"gain {r['height_gain_m']:.2f} m  fell {r['fell']}  joints {r['joints_at_limit']}  "
            f"at limit {100 * sat:.2f} %  hand {hand:.2f}  foot {foot:.2f}  hand 0.5 s {hand_avg:.2f}  "
            f"{'ok' if ok else 'FAIL'}"
        )
    print("values", values, "failing", failing)
    return 0


if __name__ == "__main__":
    sys.exit(main())
