"""The short report ``wallclimb run`` prints at the end, and the run's derived files.

The plot and the video are made from the ``trajectory.npz`` the simulation just wrote (the same
code path as ``wallclimb replay``), so what one sees is what the file holds.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from pathlib import Path
from typing import IO, Any

from wallclimb.errors import WallclimbError
from wallclimb.outputs.progress import make_frame_progress
from wallclimb.outputs.trajectory import load_trajectory
from wallclimb.outputs.video import VIDEO_FILE, VideoOptions

TRAJECTORY_FILE = "trajectory.npz"
PLOT_FILE = "climb.png"
"""``wallclimb.outputs.climb_png.PLOT_FILE``."""


def write_run_artifacts(
    sim: Any,
    summary: dict[str, Any],
    out: Path,
    video: bool,
    video_options: VideoOptions | None = None,
    log: IO[str] | None = None,
    cancel: Callable[[], bool] | None = None,
) -> list[Path]:
    """Plot (and video) of a finished run; returns the files written besides the summary.

    A failed video does not lose the run: a warning goes to ``log`` and the other files stay.
    ``cancel`` (asked before each video frame, e.g. "has a signal come?") drops the video the same way.
    A ``climb.mp4`` left from an earlier run in ``out`` is removed when no video is made now.
    """
    log = log or sys.stderr
    out = Path(out)
    path = out / TRAJECTORY_FILE
    if not path.is_file():
        return []
    files = [path]
    from wallclimb.outputs.climb_png import plot_climb  # Pillow, not matplotlib

    plot_climb(load_trajectory(path), out / PLOT_FILE)
    files.append(out / PLOT_FILE)
    mp4 = out / VIDEO_FILE
    made = False
    if video:
        from wallclimb.outputs.video import VideoCancelledError, render_video

        traj = load_trajectory(path)
        try:
            render_video(traj, mp4, video_options, progress=make_frame_progress(log), log=log, cancel=cancel)
            made = True
            files.append(mp4)
        except VideoCancelledError:
            print(f"wallclimb: video stopped by a signal; no {VIDEO_FILE} written", file=log, flush=True)
        except WallclimbError as exc:
            print(f"wallclimb: warning: no video: {exc}", file=log, flush=True)
    if not made and mp4.is_file():
        mp4.unlink()  # stale: from an earlier run into this directory
    return files


def plot_run(trajectory: Path) -> Path:
    """``climb.png`` beside a ``trajectory.npz``, drawn from the file (what the live session records)."""
    from wallclimb.outputs.climb_png import plot_climb

    path = Path(trajectory)
    return plot_climb(load_trajectory(path), path.parent / PLOT_FILE)


def print_report(summary: dict[str, Any], files: list[Path], stream: IO[str]) -> None:
    """Height gained, climb rate, swings and give-ups per limb, where the files are."""
    s = summary
    status = "FELL" if s["fell"] else ("topped out" if s["topped_out"] else "held on")
    if s["fell"] and s.get("fall_time_s") is not None:
        status += f" at {s['fall_time_s']:.1f} s"
    if s.get("interrupted"):
        status += ", interrupted"
    if s.get("diverged"):
        status += ", DIVERGED"
    print(f"{s['strategy']}: {s['duration_s']:.1f} s simulated, {status}", file=stream)
    print(
        f"  height gained {s['height_gain_m']:.2f} m (max {s['max_height_gain_m']:.2f} m), "
        f"climb rate {s['climb_rate_mps'] * 100:.1f} cm/s, {s['real_time_factor']:.1f}x real time",
        file=stream,
    )
    if "effort" in s:
        wpp = s.get("work_per_potential")
        print(
            f"  effort {s['effort']:.3f} (mean RMS torque / strength), work / potential "
            f"{'-' if wpp is None else f'{wpp:.2f}'}, {s['joints_at_limit']} of {len(s['peak_torque_nm'])} joints "
            "reached their strength",
            file=stream,
        )
    grips = s.get("peak_grip_force_bw", {})
    for e in s["swings"]:
        grip = f"  peak grip {grips[e]:.2f} body weights" if e in grips else ""
        print(f"  {e:<11} swings {s['swings'][e]:3d}  give-ups {s['give_ups'][e]:3d}{grip}", file=stream)
    for f in files:
        print(f"  wrote {f}", file=stream)
