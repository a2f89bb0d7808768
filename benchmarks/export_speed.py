"""How long an export takes and how big the files are (docs/export.md, "Cost").

Usage::

    .venv/bin/python benchmarks/export_speed.py RUN_DIR/trajectory.npz [--fps 30] [--repeat 3]

Prints, for the trajectory's whole duration, the time to resample it and run MuJoCo's kinematics
(shared by all formats), then each format's write time (best of ``--repeat``) and file size.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from wallclimb.outputs.export import FORMATS, ExportOptions, export_motion, sample_motion
from wallclimb.outputs.trajectory import load_trajectory


def main(argv: list[str] | None = None) -> int:
    """Print the table."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("trajectory", type=Path)
    parser.add_argument("--fps", type=float, default=30.0)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args(argv)
    traj = load_trajectory(args.trajectory)
    options = ExportOptions(fps=args.fps)
    best = float("inf")
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        motion = sample_motion(traj, options)
        best = min(best, time.perf_counter() - t0)
    print(f"{traj.duration_s:.1f} s of climbing, {motion.frames} frames at {args.fps:g} fps")
    print(f"| step | time (best of {args.repeat}) | file size |")
    print("|---|---|---|")
    print(f"| resample + mj_kinematics | {best * 1e3:.0f} ms | |")
    with tempfile.TemporaryDirectory() as tmp:
        for f in FORMATS.values():
            out = Path(tmp) / f.run_file
            best = float("inf")
            for _ in range(args.repeat):
                t0 = time.perf_counter()
                export_motion(motion, out, f.name, options)
                best = min(best, time.perf_counter() - t0)
            print(f"| write {f.run_file} | {best * 1e3:.0f} ms | {out.stat().st_size / 1e3:.0f} kB |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
