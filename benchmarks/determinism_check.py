"""Re-run a fixed set of climbs and compare them bit for bit with reference runs.

Record references with the code you trust, then compare after a change that
must not alter behaviour::

    python benchmarks/determinism_check.py record /tmp/ref
    python benchmarks/determinism_check.py check /tmp/ref

Each case runs ``wallclimb run --no-video`` in a subprocess; the check compares
every array of ``trajectory.npz`` with ``np.array_equal`` (bit-identical
floats, same shapes and dtypes) and ``summary.json`` key for key, ignoring
keys that measure wall time.  Exit status 0 when every case matches, 1 otherwise.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

CASES: dict[str, list[str]] = {
    "crosswise": ["--strategy", "crosswise", "--duration", "20"],
    "frog": ["--strategy", "frog", "--duration", "20"],
    "three-to-one": ["--strategy", "three-to-one", "--duration", "20"],
    "async-frog": ["--strategy", "async-frog", "--duration", "20"],
    "leg-waiting-frog": ["--strategy", "leg-waiting-frog", "--duration", "20"],
    "all-at-once": ["--strategy", "all-at-once", "--duration", "20"],
    "crosswise-grip-limits": ["--strategy", "crosswise", "--duration", "20", "--grip-limits"],
    "crosswise-least-norm": ["--strategy", "crosswise", "--duration", "20", "--grip-distribution", "least-norm"],
    "frog-small": ["--strategy", "frog", "--duration", "20", "--height-m", "1.55", "--mass-kg", "55"],
    "route-ladder": ["--route", "ladder", "--duration", "30"],
    "route-beginner-15": ["--route", "beginner", "--wall-angle-deg", "15", "--duration", "30"],
    "route-random2-m20": ["--route", "random:2", "--wall-angle-deg", "-20", "--duration", "30"],
}

# Summary keys that depend on the machine, not on the simulation.
WALL_TIME_KEYS = ("wall_time", "real_time")


def _run(out: Path, name: str, extra: list[str]) -> None:
    exe = Path(sys.executable).with_name("wallclimb")
    cmd = [str(exe), "run", *CASES[name], "--no-video", "--out", str(out / name), "--force", *extra]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)


def _strip(value: object) -> object:
    if isinstance(value, dict):
        return {k: _strip(v) for k, v in value.items() if not any(w in k.lower() for w in WALL_TIME_KEYS)}
    if isinstance(value, list):
        return [_strip(v) for v in value]
    return value


def _compare(ref: Path, new: Path) -> list[str]:
    problems = []
    a = np.load(ref / "trajectory.npz")
    b = np.load(new / "trajectory.npz")
    if sorted(a.files) != sorted(b.files):
        problems.append(f"array names differ: {sorted(set(a.files) ^ set(b.files))}")
    for key in sorted(set(a.files) & set(b.files)):
        x, y = a[key], b[key]
        if key == "metadata":  # a JSON text that carries the run's wall time
            if _strip(json.loads(str(x))) != _strip(json.loads(str(y))):
                problems.append("metadata differs")
            continue
        if x.shape != y.shape or x.dtype != y.dtype:
            problems.append(f"{key}: shape/dtype {x.shape}/{x.dtype} vs {y.shape}/{y.dtype}")
        elif not np.array_equal(x, y, equal_nan=x.dtype.kind == "f"):
            problems.append(f"{key}: values differ")
    sa = _strip(json.loads((ref / "summary.json").read_text()))
    sb = _strip(json.loads((new / "summary.json").read_text()))
    if sa != sb:
        assert isinstance(sa, dict) and isinstance(sb, dict)
        keys = sorted(k for k in set(sa) | set(sb) if sa.get(k) != sb.get(k))
        problems.append(f"summary.json differs at {keys}")
    return problems


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mode", choices=("record", "check"))
    parser.add_argument("ref", type=Path, help="reference directory")
    parser.add_argument("--new", type=Path, default=Path("/tmp/determinism-new"))
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--only", nargs="*", default=list(CASES))
    parser.add_argument("extra", nargs="*", help="extra `wallclimb run` options for every case")
    args = parser.parse_args()
    out = args.ref if args.mode == "record" else args.new
    out.mkdir(parents=True, exist_ok=True)
    with ThreadPoolExecutor(args.jobs) as pool:
        list(pool.map(lambda n: _run(out, n, args.extra), args.only))
    if args.mode == "record":
        print(f"recorded {len(args.only)} cases under {out}")
        return 0
    failed = 0
    for name in args.only:
        problems = _compare(args.ref / name, out / name)
        print(f"{name}: {'identical' if not problems else 'DIFFERENT'}")
        for p in problems:
            print(f"    {p}")
        failed += bool(problems)
    print(f"{len(args.only) - failed} of {len(args.only)} bit-identical")
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
