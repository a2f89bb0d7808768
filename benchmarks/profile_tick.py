"""Where the time of one control tick goes (the profile table of docs/performance.md).

Usage::

    .venv/bin/python benchmarks/profile_tick.py [--timestep 0.002] [--strategy crosswise]

Climbs for 3 s, then times each part of the per-tick work on the live climbing state with
``timeit`` (best of 5 repeats, microseconds per call) and the physics of one tick.
"""

from __future__ import annotations

import argparse
import timeit
from collections.abc import Callable

import mujoco

from wallclimb.climbing.loader import load_strategy
from wallclimb.simulation.config import DEFAULT_TIMESTEP_S, SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation


def best_us(fn: Callable[[], object], number: int = 2000) -> float:
    """Best-of-5 time of one call, microseconds."""
    return min(timeit.repeat(fn, number=number, repeat=5)) / number * 1e6


def main(argv: list[str] | None = None) -> int:
    """Print the table."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--timestep", type=float, default=DEFAULT_TIMESTEP_S)
    parser.add_argument("--strategy", default="crosswise")
    args = parser.parse_args(argv)
    sim = ClimbSimulation(
        SimulationConfig(strategy=load_strategy(args.strategy), duration_s=10, timestep_s=args.timestep)
    )
    while sim.data.time < 3.0:
        sim.step_tick()
    m, d, c = sim.model, sim.data, sim.controller
    n = sim.config.substeps
    snapshot = mujoco.MjData(m)
    mujoco.mj_copyData(snapshot, m, d)

    def physics() -> None:
        mujoco.mj_copyData(d, m, snapshot)
        mujoco.mj_step(m, d, nstep=n)

    copy_only = best_us(lambda: mujoco.mj_copyData(d, m, snapshot), 500)
    rows = [
        (f"physics: mj_step x {n}", best_us(physics, 500) - copy_only),
        (
            "state machines + strategy (4 FSM updates)",
            best_us(lambda: [f.update(d.time, s) for f, s in zip(c.fsms, c._sensors, strict=True)]),
        ),
        ("gravity compensation (mj_jacSubtreeCom)", best_us(lambda: c.gravity.limb_torques(d))),
        ("grip support (solve + mj_applyFT per grip point)", best_us(lambda: c.support.torques(d, None, c.holding))),
        ("PD targets -> ctrl (geodesic ball error)", best_us(lambda: c.pd.compose(c.feedforward, d.ctrl))),
        ("whole control tick (ClimbController.tick)", best_us(c.tick)),
        ("per-tick metrics (height, fall, peak torque)", best_us(lambda: sim.metrics.update(d))),
        ("per-sample metrics + recording (every 10 ms)", best_us(lambda: sim.metrics.sample(d))),
    ]
    mujoco.mj_copyData(d, m, snapshot)
    print(f"timestep {args.timestep:g} s, {n} physics step(s) per control tick, strategy {args.strategy}\n")
    print("| part | us per call |")
    print("|---|---|")
    for name, us in rows:
        print(f"| {name} | {us:.1f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
