"""The optimize acceptance run on a two-node Ray cluster of this machine, compared with a local run.

Starts the same two-node cluster as the tests (``tests/_ray_cluster.py``: ``ray start --head`` plus
a second ``ray start`` node with resource ``node2``), runs ``wallclimb optimize ... --address`` on it,
stops it, and compares ``history.csv`` and ``best.toml`` with a local run's (``--local DIR``)::

    nice -n 10 .venv/bin/wallclimb optimize --strategy crosswise --budget 200 --duration 30 --out out/opt-crosswise
    nice -n 10 .venv/bin/python benchmarks/optimize_on_cluster.py --local out/opt-crosswise --out out/opt-cluster
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))
from _ray_cluster import two_node_cluster


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--local", type=Path, required=True, help="output folder of the local run to compare with")
    p.add_argument("--out", type=Path, required=True)
    p.add_argument("--budget", default="200")
    p.add_argument("--duration", default="30")
    p.add_argument("--seed", default="1")
    args = p.parse_args()
    wallclimb = str(Path(sys.executable).with_name("wallclimb"))
    with two_node_cluster() as cluster:
        start = time.perf_counter()
        cmd = [wallclimb, "optimize", "--strategy", "crosswise", "--budget", args.budget, "--duration", args.duration,
               "--seed", args.seed, "--address", cluster.address, "--out", str(args.out), "--force"]  # fmt: skip
        subprocess.run(cmd, env={**os.environ, **cluster.env}, check=True)
        wall = time.perf_counter() - start
    same_history = (args.out / "history.csv").read_text() == (args.local / "history.csv").read_text()
    same_best = (args.out / "best.toml").read_text() == (args.local / "best.toml").read_text()
    print(f"cluster run: {wall:.0f} s; history.csv identical: {same_history}; best.toml identical: {same_best}")
    return 0 if same_history and same_best else 1


if __name__ == "__main__":
    sys.exit(main())
