"""Throughput of many short runs: simulated climber-seconds per wall second, 8 runs of 30 s.

Engines: ``processes`` and ``ray`` (a local Ray instance) through :mod:`wallclimb.simulation.executor`,
summaries only (what ``sweep`` and ``optimize`` do), and ``compare``: the same executor writing each
run's ``trajectory.npz`` + ``summary.json`` as ``wallclimb compare`` does. With ``PYTHONPATH`` set to an
older checkout's ``src`` that has no executor, ``compare`` runs that checkout's own ``compare`` worker
pool (``run_all``) instead, for a baseline. Each engine is timed ``--repeats`` times, each time in a
fresh interpreter, pool start-up included, and the best is reported (the machine is shared). For the
process pools it also reports climber-seconds per CPU-second of the workers, which another
engineer's load disturbs far less than wall time: on an idle machine, N workers give about N times
that figure::

    nice -n 10 .venv/bin/python benchmarks/throughput.py --engine processes --engine ray --engine compare
    PYTHONPATH=/tmp/base/src nice -n 10 .venv/bin/python benchmarks/throughput.py --engine compare
"""

from __future__ import annotations

import argparse
import io
import json
import math
import os
import resource
import subprocess
import sys
import tempfile
import time
from typing import Any

RUNS: tuple[tuple[str, float, float], ...] = (
    ("crosswise", 1.75, 70.0),
    ("frog", 1.75, 70.0),
    ("three-to-one", 1.75, 70.0),
    ("async-frog", 1.75, 70.0),
    ("leg-waiting-frog", 1.75, 70.0),
    ("crosswise", 1.55, 50.0),
    ("frog", 1.95, 100.0),
    ("three-to-one", 1.55, 50.0),
)
"""Eight climbing runs (no strategy that falls: every run simulates its full duration)."""


def _children_cpu_s() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _new_api(engine: str, duration: float, workers: int, tmp: str) -> tuple[float, float]:
    from wallclimb.simulation.executor import ProcessExecutor, RunSpec
    from wallclimb.simulation.ray_executor import RayExecutor

    specs = [
        RunSpec(
            name=f"{i}",
            source=s,
            height_m=h,
            mass_kg=m,
            duration_s=duration,
            out=f"{tmp}/{i}" if engine == "compare" else None,
        )
        for i, (s, h, m) in enumerate(RUNS)
    ]
    cpu0 = _children_cpu_s()
    start = time.perf_counter()  # pool start-up included, as in a command
    ex = RayExecutor(num_cpus=workers) if engine == "ray" else ProcessExecutor(workers)
    with ex:
        results = ex.map(specs)
        wall = time.perf_counter() - start
    cpu = _children_cpu_s() - cpu0  # the pool's workers (reaped at close); Ray's are not our children
    simulated = sum(r["summary"]["duration_s"] for r in results)
    return simulated / wall, (simulated / cpu if engine != "ray" and cpu > 0 else float("nan"))


def _old_compare(duration: float, workers: int, tmp: str) -> tuple[float, float]:
    from wallclimb.cli.compare import Job, run_all  # a checkout from before the executor

    jobs = [
        Job(
            name=f"{i}",
            source=s,
            out=f"{tmp}/{i}",
            duration_s=duration,
            timestep_s=2e-3,
            height_m=h,
            mass_kg=m,
            wall_height_m=10.0,
        )
        for i, (s, h, m) in enumerate(RUNS)
    ]
    for j in jobs:
        os.makedirs(j.out, exist_ok=True)
    cpu0 = _children_cpu_s()
    start = time.perf_counter()
    results, _ = run_all(jobs, workers, io.StringIO())
    wall = time.perf_counter() - start
    simulated = sum(r["summary"]["duration_s"] for r in results.values())
    return simulated / wall, simulated / (_children_cpu_s() - cpu0)


def measure(engine: str, duration: float, workers: int) -> tuple[float, float]:
    with tempfile.TemporaryDirectory() as tmp:
        try:
            return _new_api(engine, duration, workers, tmp)
        except ImportError:
            if engine != "compare":
                raise
            return _old_compare(duration, workers, tmp)


def _in_child(engine: str, duration: float, workers: int) -> tuple[float, float]:
    """One measurement in a fresh interpreter (a process that ran Ray must not fork workers)."""
    code = f"import benchmarks_throughput as b; print(*b.measure({engine!r}, {duration!r}, {workers!r}))"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([os.path.dirname(__file__), os.environ.get("PYTHONPATH", "")])}
    cmd = [sys.executable, "-c", code.replace("benchmarks_throughput", "throughput")]
    done = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True)
    wall_rate, cpu_rate = done.stdout.strip().splitlines()[-1].split()
    return float(wall_rate), float(cpu_rate)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--engine", action="append", choices=("processes", "ray", "compare"), required=True)
    p.add_argument("--duration", type=float, default=30.0)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--repeats", type=int, default=3)
    args = p.parse_args()
    out: dict[str, Any] = {}
    for engine in args.engine:
        pairs = [_in_child(engine, args.duration, args.workers) for _ in range(args.repeats)]
        rates, per_cpu = [p[0] for p in pairs], [p[1] for p in pairs]
        out[engine] = {"best": max(rates), "all": rates, "per_cpu_s": per_cpu, "load_average": os.getloadavg()[0]}
        listed = ", ".join(f"{r:.1f}" for r in rates)
        cpu_note = "" if math.isnan(per_cpu[0]) else f"; per CPU-second of the workers: {max(per_cpu):.1f}"
        load = os.getloadavg()[0]
        print(f"{engine:10s} best {max(rates):6.1f} climber-s per wall-s (all: {listed}; load {load:.1f}){cpu_note}")
    print(json.dumps(out))


if __name__ == "__main__":
    main()
