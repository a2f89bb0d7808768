"""``wallclimb replay FILE --out VIDEO.mp4``: render a saved ``trajectory.npz`` without re-simulating."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from wallclimb.cli.video_options import add_video_options, video_options_from
from wallclimb.errors import OutputDirectoryError


def add_parser(sub: Any) -> None:
    """Register ``replay``."""
    p = sub.add_parser(
        "replay",
        help="render a saved trajectory.npz as a video",
        description="Render a saved trajectory.npz as an H.264 video, without re-simulating.",
    )
    p.add_argument("trajectory", type=Path, metavar="FILE", help="a trajectory.npz written by wallclimb run")
    p.add_argument("--out", type=Path, required=True, metavar="VIDEO.mp4", help="video file to write")
    add_video_options(p, speed=True)
    p.add_argument("--force", action="store_true", help="overwrite --out if it exists")
    p.set_defaults(handler=handle)


def _check_out(path: Path, force: bool) -> Path:
    if path.suffix.lower() != ".mp4":
        raise OutputDirectoryError(f"--out {path}: the video file name must end in .mp4")
    if path.is_dir():
        raise OutputDirectoryError(f"--out {path}: is a directory; give a file name such as {path / 'replay.mp4'}")
    if path.exists() and not force:
        raise OutputDirectoryError(f"--out {path}: exists; pass --force to overwrite it")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputDirectoryError(f"--out {path}: cannot create its directory ({exc.strerror or exc})") from None
    return path


def handle(args: argparse.Namespace) -> int:
    """Load the trajectory, render, report."""
    from wallclimb.outputs.progress import make_frame_progress
    from wallclimb.outputs.trajectory import load_trajectory
    from wallclimb.outputs.video import render_video

    options = video_options_from(args)
    traj = load_trajectory(args.trajectory)  # bad file: a clear error before touching --out
    out = _check_out(args.out, args.force)
    frames = render_video(traj, out, options, progress=make_frame_progress(sys.stderr, "replay"))
    print(
        f"{traj.strategy}: {traj.duration_s:.2f} s replayed as {frames} frames "
        f"({options.width}x{options.height}, {options.fps:g} fps, x{options.speed:g})",
        file=sys.stdout,
    )
    print(f"  wrote {out}", file=sys.stdout)
    return 0
