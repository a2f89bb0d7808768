"""Where the time of ``throughput.py``'s eight runs goes with 1 and with 2 workers, and what two
processes cost each other on this machine with bare MuJoCo.

Usage::

    nice -n 10 .venv/bin/python benchmarks/pool_scaling.py [--repeats 3]

Each measurement runs in a fresh interpreter (as ``throughput.py``), 1 and 2 workers alternating, and
splits the wall time of a pool from ``ProcessExecutor(...)`` to its closing into

- *import*: what the parent imports before it forks (MuJoCo, NumPy, the simulator; inherited by the
  workers);
- *runs*: from the first submit to the last result, of which *to first run* is the fork until a
  worker starts its first run, and *idle tail* the workers' mean idle time at the end (eight runs of
  unequal length on two workers do not end together); beside it the runs' spans in the workers, their
  climbing loops (``wall_time_s``) and the workers' CPU time, each summed over the runs;
- *close*: the pool's shutdown.

The second table steps the climber's model with bare ``mj_step`` (controls held, no controller) in one
process, then in two processes at once, and reports each process's CPU time per step: how much two
busy processes slow each other on this machine whatever the code.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys

_POOL = """
import json, os, resource, sys, time
sys.path.insert(0, {bench!r})
from throughput import RUNS
from wallclimb.simulation.executor import RunSpec
import wallclimb.simulation.executor as executor
specs = [RunSpec(name=str(i), source=s, height_m=h, mass_kg=m, duration_s=30.0) for i, (s, h, m) in enumerate(RUNS)]
run_spec = executor.run_spec
def timed(spec):  # the worker's own span of each run (CLOCK_MONOTONIC: one clock for every process)
    start = time.perf_counter()
    res = run_spec(spec)
    return dict(res, span=(start, time.perf_counter(), os.getpid()))
timed.__module__, timed.__qualname__ = run_spec.__module__, run_spec.__qualname__  # pickled by that name
executor.run_spec = timed
t0 = time.perf_counter()
ex = executor.ProcessExecutor({workers})
t1 = time.perf_counter()
loops, spans = 0.0, []
with ex:
    for _, res in ex.imap_unordered(specs):
        loops += res["summary"]["wall_time_s"]
        spans.append(res["span"])
    t2 = time.perf_counter()
t3 = time.perf_counter()
ru = resource.getrusage(resource.RUSAGE_CHILDREN)
ends = {{}}
for a, b, pid in spans:
    ends[pid] = max(ends.get(pid, 0.0), b)
first = min(a for a, _, _ in spans)
tail = sum(t2 - e for e in ends.values()) / {workers} + ({workers} - len(ends)) * (t2 - t1) / {workers}
print(json.dumps(dict(imp=t1 - t0, fork=first - t1, runs=t2 - t1, tail=tail, close=t3 - t2, loops=loops,
                      busy=sum(b - a for a, b, _ in spans), cpu=ru.ru_utime + ru.ru_stime,
                      simulated=30.0 * len(specs), load=os.getloadavg()[0])))
"""

_BARE = """
import json, os, sys, time
import mujoco
from wallclimb.climbing.loader import load_strategy
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation
sim = ClimbSimulation(SimulationConfig(strategy=load_strategy("crosswise"), duration_s=1.0))
m, d = sim.model, sim.data
mujoco.mj_step(m, d, nstep=100)
procs = int(sys.argv[1])
r, w = os.pipe()
pids = []
for _ in range(procs):
    pid = os.fork()
    if pid == 0:
        os.close(r)
        c0, w0 = time.process_time(), time.perf_counter()
        mujoco.mj_step(m, d, nstep=40000)
        os.write(w, (json.dumps([time.process_time() - c0, time.perf_counter() - w0]) + "\\n").encode())
        os._exit(0)
    pids.append(pid)
os.close(w)
for pid in pids:
    os.waitpid(pid, 0)
print(os.read(r, 10000).decode().strip().replace("\\n", " "))
"""


def _python(code: str, *args: str) -> str:
    done = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, check=True)
    return done.stdout.strip().splitlines()[-1]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=3)
    args = p.parse_args()
    bench = os.path.dirname(os.path.abspath(__file__))
    pools: dict[int, list[dict[str, float]]] = {1: [], 2: []}
    bare: dict[int, list[float]] = {1: [], 2: []}
    for _ in range(args.repeats):
        for workers in (1, 2):
            pools[workers].append(json.loads(_python(_POOL.format(bench=bench, workers=workers))))
            per_proc = [json.loads(x) for x in _python(_BARE, str(workers)).replace("] [", "]\n[").splitlines()]
            bare[workers] += [cpu / 40000 * 1e6 for cpu, _ in per_proc]
    print(f"load average at the end: {os.getloadavg()[0]:.1f} (2 cores); medians of {args.repeats} runs\n")
    print(
        "| workers | wall (s) | import (s) | runs (s) | to first run (s) | idle tail (s) | close (s) "
        "| runs' spans (s) | loops (s) | workers' CPU (s) | climber-s per wall s |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    walls = {}
    for workers, rows in pools.items():

        def med(key: str, rows: list[dict[str, float]] = rows) -> float:
            return statistics.median(r[key] for r in rows)

        wall = med("imp") + med("runs") + med("close")
        walls[workers] = statistics.median(r["imp"] + r["runs"] + r["close"] for r in rows)
        print(
            f"| {workers} | {wall:.2f} | {med('imp'):.2f} | {med('runs'):.2f} | {med('fork'):.2f} | {med('tail'):.2f} "
            f"| {med('close'):.2f} | {med('busy'):.2f} | {med('loops'):.2f} | {med('cpu'):.2f} "
            f"| {rows[0]['simulated'] / walls[workers]:.1f} |"
        )
    print(f"\n2 workers / 1 worker: {walls[1] / walls[2]:.2f}x\n")
    print("| bare mj_step | CPU per step, median (us) |")
    print("|---|---|")
    for procs, values in bare.items():
        print(f"| {procs} process{'es at once' * (procs > 1)} | {statistics.median(values):.1f} |")
    print(f"\ntwo at once / one: {statistics.median(bare[2]) / statistics.median(bare[1]):.2f}x CPU per step")


if __name__ == "__main__":
    main()
