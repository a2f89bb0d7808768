"""Where the time of one control tick goes (the profile table of docs/performance.md).

Usage::

    .venv/bin/python benchmarks/profile_tick.py [--timestep 0.002] [--seconds 4] [--strategy crosswise]

Climbs for 2 s, then runs the real loop (physics, tick, metrics) for ``--seconds`` of simulated
time with a ``perf_counter`` around each part, and prints the mean microseconds per control tick.
Timing in the loop, not in a ``timeit`` of one part alone, keeps the caches as cold as they really
are after ``mj_step``.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from typing import Any

import mujoco

from wallclimb.climbing.loader import load_strategy
from wallclimb.simulation.config import DEFAULT_TIMESTEP_S, SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation


def _timed(acc: dict[str, float], key: str, fn: Callable[..., Any]) -> Callable[..., Any]:
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        t0 = time.perf_counter()
        out = fn(*args, **kwargs)
        acc[key] = acc.get(key, 0.0) + time.perf_counter() - t0
        return out

    return wrapper


def main(argv: list[str] | None = None) -> int:
    """Print the table."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--timestep", type=float, default=DEFAULT_TIMESTEP_S)
    parser.add_argument("--seconds", type=float, default=4.0)
    parser.add_argument("--strategy", default="crosswise")
    args = parser.parse_args(argv)
    config = SimulationConfig(
        strategy=load_strategy(args.strategy), duration_s=args.seconds + 2.0, timestep_s=args.timestep
    )
    sim = ClimbSimulation(config)
    while sim.data.time < 2.0:
        sim.step_tick()
    m, d, c = sim.model, sim.data, sim.controller
    acc: dict[str, float] = {}
    hot = c.hot
    hot.pose_metrics = _timed(acc, "pose metrics, all eight (C)", hot.pose_metrics)  # type: ignore[method-assign]
    hot.tick = _timed(acc, "frames, gravity, grip support, touch-wall, controls (C)", hot.tick)  # type: ignore[method-assign]
    n = config.substeps
    ticks = round(args.seconds / config.control_dt_s)
    clock = time.perf_counter
    for _ in range(ticks):
        t0 = clock()
        mujoco.mj_step(m, d, nstep=n)
        t1 = clock()
        c.tick()
        t2 = clock()
        sim.metrics.update(d)
        t3 = clock()
        acc["physics"] = acc.get("physics", 0.0) + t1 - t0
        acc["tick"] = acc.get("tick", 0.0) + t2 - t1
        acc["metrics"] = acc.get("metrics", 0.0) + t3 - t2
    python = acc["tick"] - sum(v for k, v in acc.items() if "(C)" in k)
    rows = [
        (f"physics: mj_step x {n} (PD inside)", acc["physics"]),
        ("control tick, Python part: state machines, strategy, contacts, bookkeeping", python),
        *[(k, v) for k, v in acc.items() if "(C)" in k],
        ("control tick, total", acc["tick"]),
        ("per-tick metrics (height, fall, peak torque)", acc["metrics"]),
    ]
    total = acc["physics"] + acc["tick"] + acc["metrics"]
    print(f"timestep {args.timestep:g} s, {n} physics step(s) per control tick, {ticks} ticks of {args.strategy}\n")
    print("| part | us per tick | share |")
    print("|---|---|---|")
    for name, seconds in rows:
        print(f"| {name} | {seconds / ticks * 1e6:.1f} | {100 * seconds / total:.0f} % |")
    print(f"| **all of the above** | {total / ticks * 1e6:.1f} | 100 % |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
