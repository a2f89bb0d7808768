"""Cost against simulated duration, and against the number of holds: wall time and peak memory of
``wallclimb run --no-video``.

Usage::

    .venv/bin/python benchmarks/scaling.py [--durations 15,30,60,120] [--strategy crosswise]
    .venv/bin/python benchmarks/scaling.py --routes ladder,beginner,random:1,random-hard:1000 --durations 30

Each run is a separate process on a 100 m wall (so it never tops out; with ``--routes``, the route's
wall), timed by its own summary (``wall_time_s``, the simulation loop) and by the process
(``os.wait4``: elapsed and peak RSS). With ``--routes``, one run per route at the first duration.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def run(duration_s: float, strategy: str, route: str | None = None) -> tuple[float, float, float, float]:
    """(loop seconds, process seconds, peak RSS MiB, height gained) of one run."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "run"
        wall = ["--wall-height-m", "100"] if route is None else ["--route", route]
        cmd = [
            sys.executable,
            "-m",
            "wallclimb.cli.main",
            "run",
            "--strategy",
            strategy,
            "--duration",
            str(duration_s),
            "--no-video",
            *wall,
            "--out",
            str(out),
        ]
        start = time.perf_counter()
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        _, status, usage = os.wait4(proc.pid, 0)
        elapsed = time.perf_counter() - start
        if status not in (0, 256):  # 1: the climb ended without topping out (a fall, a stuck limb)
            raise SystemExit(f"run failed with status {status}: {' '.join(cmd)}")
        summary = json.loads((out / "summary.json").read_text())
        return summary["wall_time_s"], elapsed, usage.ru_maxrss / 1024.0, summary["height_gain_m"]


def main(argv: list[str] | None = None) -> int:
    """Print the table."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--durations", default="15,30,60,120")
    parser.add_argument("--strategy", default="crosswise")
    parser.add_argument("--routes", default="", help="comma-separated routes: cost against the number of holds")
    args = parser.parse_args(argv)
    if args.routes:
        from wallclimb.routes import load_route

        d = float(args.durations.split(",")[0])
        print("| route | holds | simulated (s) | loop wall time (s) | loop s per simulated s | peak RSS (MiB) |")
        print("|---|---|---|---|---|---|")
        for name in args.routes.split(","):
            holds = len(load_route(name).holds)
            loop, _, rss, _ = run(d, args.strategy, name)
            print(f"| {name} | {holds} | {d:g} | {loop:.2f} | {loop / d:.4f} | {rss:.0f} |")
        return 0
    print(
        "| simulated (s) | loop wall time (s) | loop s per simulated s | process wall time (s) "
        "| peak RSS (MiB) | height gained (m) |"
    )
    print("|---|---|---|---|---|---|")
    for d in (float(x) for x in args.durations.split(",")):
        loop, total, rss, gain = run(d, args.strategy)
        print(f"| {d:g} | {loop:.2f} | {loop / d:.4f} | {total:.2f} | {rss:.0f} | {gain:.2f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
