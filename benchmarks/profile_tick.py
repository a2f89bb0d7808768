"""Where the time of a climb goes (the profile tables of docs/performance.md).

Usage::

    .venv/bin/python benchmarks/profile_tick.py [--timestep 0.002] [--seconds 20] [--strategy crosswise]

Climbs for 2 s, then climbs ``--seconds`` more as ``wallclimb run`` does (the stepping loop), saving the
state at every hand-back to Python, and splits the CPU time into

- *physics*: bare ``mj_step`` from the saved states over the same ticks (PD inside, as in the climb);
- *control in C*: the rest of the stepping loop's time (meters, ramps, gravity compensation, grip
  support, touch-wall, controls, the wake checks), i.e. the loop's time less the physics;
- *Python at events*: everything outside the C calls (state machines, strategy, grips, targets,
  the wake conditions, samples).

A second table times each kernel law alone on the climb's last state (``--calls`` calls each, less an
empty call's cost): what one tick of each costs. CPU time (``time.process_time``) keeps the figures
apart from other processes on the machine.
"""

from __future__ import annotations

import argparse
import ctypes
import time

import mujoco
import numpy as np

from wallclimb.climbing.loader import load_strategy
from wallclimb.control.kernel import library
from wallclimb.model.mjcf import WallSpec
from wallclimb.simulation import stepping
from wallclimb.simulation.config import DEFAULT_TIMESTEP_S, SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation


def main(argv: list[str] | None = None) -> int:
    """Print the tables."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--timestep", type=float, default=DEFAULT_TIMESTEP_S)
    parser.add_argument("--seconds", type=float, default=20.0)
    parser.add_argument("--strategy", default="crosswise")
    parser.add_argument("--calls", type=int, default=20000)
    args = parser.parse_args(argv)
    config = SimulationConfig(
        strategy=load_strategy(args.strategy),
        duration_s=args.seconds + 2.0,
        timestep_s=args.timestep,
        wall=WallSpec(height_m=100.0),
    )
    sim = ClimbSimulation(config)
    warm = round(2.0 / config.control_dt_s)
    while sim.ticks < warm and sim.advance(None, warm - sim.ticks):
        pass
    m, d = sim.model, sim.data
    clock = time.process_time
    in_c = [0.0]
    pieces: list[
        tuple[np.ndarray, np.ndarray, int, int]
    ] = []  # (state, from tick, to tick) of each stretch the loop ran in C
    run = stepping.SteppingLoop.run
    spec = mujoco.mjtState.mjSTATE_INTEGRATION
    size = mujoco.mj_stateSize(m, spec)

    def timed_run(self: stepping.SteppingLoop, ticks: int, max_ticks: int) -> tuple[int, int]:
        state = np.empty(size)  # the state the stretch starts from, and where the grips hold
        mujoco.mj_getState(m, d, state, spec)
        sites = m.site_pos.copy()
        t0 = clock()
        out = run(self, ticks, max_ticks)
        in_c[0] += clock() - t0
        pieces.append((state, sites, ticks, out[1]))
        return out

    stepping.SteppingLoop.run = timed_run  # type: ignore[method-assign]
    target = sim.ticks + round(args.seconds / config.control_dt_s)
    start_ticks = sim.ticks
    t0 = clock()
    while sim.ticks < target and sim.advance(None, target - sim.ticks):
        pass
    total = clock() - t0
    stepping.SteppingLoop.run = run  # type: ignore[method-assign]
    ticks = sim.ticks - start_ticks
    bare = mujoco.MjData(m)
    physics = 0.0
    for state, sites, first, last in pieces:
        mujoco.mj_setState(m, bare, state, spec)
        m.site_pos[:] = sites
        mujoco.mj_forward(m, bare)
        steps = (last - first) * config.substeps + 1  # the stretch's ticks, and the physics of the tick handed back
        t1 = clock()
        mujoco.mj_step(m, bare, nstep=steps)
        physics += clock() - t1
    python = total - in_c[0]
    rows = [
        (f"physics: mj_step x {config.substeps} (PD inside), bare from the same states", physics),
        ("control in C: meters, ramps, gravity, grip support, touch-wall, controls, wake checks", in_c[0] - physics),
        ("Python at events: state machines, strategy, grips, targets, wake conditions, samples", python),
    ]
    print(f"timestep {args.timestep:g} s, {config.substeps} physics step(s) per control tick, {ticks} ticks of")
    print(f"{args.strategy}; {len(pieces)} hand-backs to Python ({100 * len(pieces) / ticks:.1f} % of the ticks)\n")
    print("| part | us per tick | share |")
    print("|---|---|---|")
    for name, seconds in rows:
        print(f"| {name} | {seconds / ticks * 1e6:.1f} | {100 * seconds / total:.0f} % |")
    print(f"| **the climb** | {total / ticks * 1e6:.1f} | 100 % |")
    print(f"\nfull / bare: {physics / total:.3f}\n")

    # Each law in the order of the tick, timed as the growing prefix of the tick (frames, then frames and
    # gravity, ...): every law then reads what the ones before it wrote, as in a tick.
    lib = library()
    h = ctypes.c_void_p(ctypes.addressof(sim.controller.hot._h))
    split = "wc_distribute" if sim.controller.hot._h.distribution else "wc_support"
    order = ["wc_frames", "wc_gravity", "wc_wrench", split, "wc_touch", "wc_compose"]
    fns = [getattr(lib, name) for name in order]
    for fn in fns:
        fn.argtypes = [ctypes.c_void_p]
    mujoco.mj_subtreeVel(m, d)
    before = 0.0
    print("| kernel law (per call, on the climb's last state; the tick's order) | us |")
    print("|---|---|")
    for k, name in enumerate(order):
        prefix = fns[: k + 1]
        t1 = clock()
        for _ in range(args.calls):
            for fn in prefix:
                fn(h)
        spent = (clock() - t1) / args.calls
        print(f"| `{name}` | {(spent - before) * 1e6:.2f} |")
        before = spent
    metrics, hot = lib.wc_pose_metrics, sim.controller.hot._ref
    t1 = clock()
    for _ in range(args.calls):
        metrics(hot)
    print(f"| `wc_pose_metrics` (all {sim.controller.hot._h.npose}) | {(clock() - t1) / args.calls * 1e6:.2f} |")
    t1 = clock()
    for _ in range(args.calls):
        mujoco.mj_subtreeVel(m, d)
    print(f"| `mj_subtreeVel` | {(clock() - t1) / args.calls * 1e6:.2f} |")
    print("\n(each figure includes one ctypes call from Python, about 0.1-0.2 us, which the loop does not pay)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
