"""Regenerate the README's images in ``docs/images/`` (``make images``).

Runs ``wallclimb run`` (no video) and ``wallclimb compare`` into ``out/readme/``, then writes

- ``docs/images/climb_frame.png``: one frame of the run's video, rendered from its trajectory by the
  same code as ``climb.mp4`` (at ``--frame-at`` of the run, default 80 %),
- ``docs/images/climb.png``: the run's plot,
- ``docs/images/compare.png``: the comparison plot of the five paper strategies.

Usage: ``python scripts/make_readme_images.py [--duration 30] [--frame-at 0.8]``.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
IMAGES = ROOT / "docs" / "images"
WORK = ROOT / "out" / "readme"


def _wallclimb(*args: str) -> None:
    cmd = [sys.executable, "-m", "wallclimb.cli.main", *args]
    print("+ wallclimb", " ".join(args), flush=True)
    subprocess.run(cmd, check=True, cwd=ROOT)


def main() -> int:
    """Run, render one frame, copy the plots."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=30.0, help="simulated seconds (default 30)")
    p.add_argument("--strategy", default="crosswise", help="strategy of the frame and climb.png")
    p.add_argument("--frame-at", type=float, default=0.8, help="fraction of the run shown by the frame")
    args = p.parse_args()

    from PIL import Image

    from wallclimb.outputs.frames import CameraSpec, ClimbRenderer, camera_targets
    from wallclimb.outputs.trajectory import load_trajectory
    from wallclimb.outputs.video import VideoOptions, frame_times

    run_dir, compare_dir = WORK / "run", WORK / "compare"
    d = f"{args.duration:g}"
    _wallclimb("run", "--strategy", args.strategy, "--duration", d, "--out", str(run_dir), "--no-video", "--force")
    _wallclimb("compare", "--duration", d, "--out", str(compare_dir), "--force")

    IMAGES.mkdir(parents=True, exist_ok=True)
    traj = load_trajectory(run_dir / "trajectory.npz")
    options = VideoOptions()
    times = frame_times(traj, options)
    rows = traj.nearest_rows(times)
    targets = camera_targets(traj, rows, options.frame_dt_s, CameraSpec())
    i = min(len(rows) - 1, max(0, round(args.frame_at * (len(rows) - 1))))
    with ClimbRenderer(traj, options.width, options.height) as r:
        Image.fromarray(r.frame(int(rows[i]), targets[i])).save(IMAGES / "climb_frame.png", optimize=True)
    shutil.copyfile(run_dir / "climb.png", IMAGES / "climb.png")
    shutil.copyfile(compare_dir / "compare.png", IMAGES / "compare.png")
    for name in ("climb_frame.png", "climb.png", "compare.png"):
        print(f"wrote {(IMAGES / name).relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
