"""Start-up cost of ``wallclimb run --duration 0.01 --no-video`` (set-up and every output included).

Runs the command ``--runs`` times, alternating with a baseline checkout if ``--base SRC`` is given
(a ``src`` folder of another commit, put first on ``PYTHONPATH``), and prints the minimum and median
wall time and CPU time (user + sys of the command and its children) of each. On a shared machine the
minimum is the least disturbed figure; alternating keeps both sides under the same load::

    git archive f4633e8 src | tar -x -C /tmp/base
    cp src/wallclimb/control/_hotpath*.so /tmp/base/src/wallclimb/control/
    nice -n 10 .venv/bin/python benchmarks/startup.py --runs 15 --base /tmp/base/src
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time


def one(env: dict[str, str], out: str) -> tuple[float, float]:
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(
        [
            sys.executable,
            "-m",
            "wallclimb.cli.main",
            "run",
            "--duration",
            "0.01",
            "--no-video",
            "--out",
            out,
            "--force",
        ],
        env=env,
        check=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", type=int, default=10)
    p.add_argument("--base", default=None, help="src folder of a baseline commit")
    args = p.parse_args()
    sides = {"this commit": dict(os.environ)}
    if args.base:
        sides["baseline"] = {**os.environ, "PYTHONPATH": args.base}
    results: dict[str, list[tuple[float, float]]] = {k: [] for k in sides}
    with tempfile.TemporaryDirectory() as tmp:
        for name, env in sides.items():  # warm the file cache once
            one(env, f"{tmp}/{name[:4]}")
        for _ in range(args.runs):
            for name, env in sides.items():
                results[name].append(one(env, f"{tmp}/{name[:4]}"))
    print(f"load average before the last run: {os.getloadavg()[0]:.1f} (2 cores)")
    for name, rs in results.items():
        walls, cpus = [r[0] for r in rs], [r[1] for r in rs]
        print(
            f"{name:12s} wall min {min(walls):.3f} s, median {statistics.median(walls):.3f} s; "
            f"cpu min {min(cpus):.3f} s, median {statistics.median(cpus):.3f} s ({len(rs)} runs)"
        )


if __name__ == "__main__":
    main()
