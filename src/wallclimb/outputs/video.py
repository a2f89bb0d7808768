"""``climb.mp4``: a recorded trajectory rendered frame by frame and encoded as H.264.

``wallclimb run`` and ``wallclimb replay`` share this code: the video is always made from
``trajectory.npz``, never from the live simulation. Frame ``i`` shows the sample nearest to
``t0 + i * speed / fps``; a run of ``T`` simulated seconds gives ``round(T * fps / speed)`` frames.
"""

from __future__ import annotations

import math
import subprocess
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import IO, TYPE_CHECKING

import numpy as np

from wallclimb.errors import InvalidParameterError, WallclimbError
from wallclimb.outputs import gl
from wallclimb.outputs.atomic import atomic_path
from wallclimb.outputs.trajectory import Trajectory, load_trajectory

if TYPE_CHECKING:
    from wallclimb.outputs.frames import ClimbRenderer

VIDEO_FILE = "climb.mp4"
FPS_RANGE = (1.0, 120.0)
WIDTH_RANGE = (64, 3840)
HEIGHT_RANGE = (64, 2160)
SPEED_RANGE = (0.01, 100.0)
_X264_PARAMS = ["-preset", "veryfast", "-crf", "23", "-movflags", "+faststart"]


class VideoError(WallclimbError):
    """The video could not be rendered or encoded."""


class VideoCancelledError(VideoError):
    """Rendering was asked to stop (``cancel()`` returned true); no video file was written."""


@dataclass(frozen=True)
class VideoOptions:
    """Frame rate, size and playback speed of a video."""

    fps: float = 30.0
    """Frames per second of the file."""
    width: int = 640
    """Pixels; even (H.264 with 4:2:0 chroma)."""
    height: int = 480
    """Pixels; even."""
    speed: float = 1.0
    """Simulated seconds per second of video (2 = twice as fast as real time)."""
    overlay: bool = True
    """Draw the status box and the state legend over the frames."""

    def __post_init__(self) -> None:
        if not (math.isfinite(self.fps) and FPS_RANGE[0] <= self.fps <= FPS_RANGE[1]):
            raise InvalidParameterError(f"fps={self.fps:g} must be within {FPS_RANGE[0]:g}..{FPS_RANGE[1]:g}")
        for name, value, (lo, hi) in (("width", self.width, WIDTH_RANGE), ("height", self.height, HEIGHT_RANGE)):
            if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi or value % 2:
                raise InvalidParameterError(f"{name}={value!r} must be an even number of pixels within {lo}..{hi}")
        if not (math.isfinite(self.speed) and SPEED_RANGE[0] <= self.speed <= SPEED_RANGE[1]):
            raise InvalidParameterError(f"speed={self.speed:g} must be within {SPEED_RANGE[0]:g}..{SPEED_RANGE[1]:g}")

    @property
    def frame_dt_s(self) -> float:
        """Simulated seconds between two frames."""
        return self.speed / self.fps


FrameProgress = Callable[[int, int], None]
"""Called with (frames done, frames in all) after each frame."""


def frame_times(traj: Trajectory, options: VideoOptions) -> np.ndarray:
    """Simulated time shown by each frame."""
    n = max(1, round(traj.duration_s / options.frame_dt_s))
    return traj.start_s + np.arange(n) * options.frame_dt_s


def render_video(
    trajectory: Path | Trajectory,
    out_path: Path,
    options: VideoOptions | None = None,
    progress: FrameProgress | None = None,
    log: IO[str] | None = None,
    cancel: Callable[[], bool] | None = None,
) -> int:
    """Render ``trajectory`` into ``out_path`` (written atomically); return the number of frames.

    When no OpenGL context can be made in this process, the video is rendered by a child process
    with the next headless backend (EGL, then OSMesa). ``cancel`` is asked before each frame.

    Raises:
        TrajectoryFileError: The trajectory cannot be read or its scene rebuilt.
        VideoCancelledError: ``cancel()`` returned true; nothing was written.
        VideoError: No backend could render, or the encoder failed.
    """
    from wallclimb.outputs.frames import ClimbRenderer, RendererUnavailableError  # mujoco's renderer: when used

    options = options or VideoOptions()
    traj = trajectory if isinstance(trajectory, Trajectory) else load_trajectory(trajectory)
    try:
        renderer = ClimbRenderer(traj, options.width, options.height)
    except RendererUnavailableError as exc:
        return _render_in_child(traj, Path(out_path), options, str(exc), log or sys.stderr)
    with renderer:
        return _encode(traj, renderer, Path(out_path), options, progress, cancel)


def _encode(
    traj: Trajectory,
    renderer: ClimbRenderer,
    out_path: Path,
    options: VideoOptions,
    progress: FrameProgress | None,
    cancel: Callable[[], bool] | None = None,
) -> int:
    import imageio_ffmpeg

    from wallclimb.outputs.frames import camera_targets

    times = frame_times(traj, options)
    rows = traj.nearest_rows(times)
    targets = camera_targets(traj, rows, options.frame_dt_s, renderer.camera_spec)
    n = len(rows)
    try:
        with atomic_path(out_path, suffix=".mp4") as tmp:
            writer = imageio_ffmpeg.write_frames(
                str(tmp),
                (options.width, options.height),
                fps=options.fps,
                codec="libx264",
                pix_fmt_out="yuv420p",
                quality=None,
                macro_block_size=2,
                ffmpeg_log_level="error",
                output_params=_X264_PARAMS,
            )
            try:
                writer.send(None)
                for i, (row, target) in enumerate(zip(rows, targets, strict=True)):
                    if cancel is not None and cancel():
                        raise VideoCancelledError(f"{out_path}: stopped after {i} of {n} frames")
                    writer.send(np.ascontiguousarray(renderer.frame(int(row), target, overlay=options.overlay)))
                    if progress is not None:
                        progress(i + 1, n)
            except (OSError, RuntimeError) as exc:
                raise VideoError(f"{out_path}: encoding failed ({exc})") from None
            finally:
                writer.close()
    except OSError as exc:  # the temporary file beside out_path could not be made or renamed
        raise VideoError(f"{out_path}: cannot write ({exc.strerror or exc})") from None
    return n


def _render_in_child(traj: Trajectory, out_path: Path, options: VideoOptions, reason: str, log: IO[str]) -> int:
    backends = gl.fallback_backends()
    if not backends:
        raise VideoError(f"{reason}; {gl.INSTALL_HINT}")
    n = len(frame_times(traj, options))
    for backend in backends:
        print(f"wallclimb: {reason}; rendering with MUJOCO_GL={backend} in a child process", file=log, flush=True)
        cmd = [
            sys.executable,
            "-m",
            "wallclimb.cli.main",
            "replay",
            str(traj.path),
            "--out",
            str(out_path),
            "--force",
            "--fps",
            repr(options.fps),
            "--width",
            str(options.width),
            "--height",
            str(options.height),
            "--speed",
            repr(options.speed),
            *([] if options.overlay else ["--no-overlay"]),
        ]
        done = subprocess.run(cmd, env=gl.backend_env(backend), stdout=subprocess.DEVNULL, check=False)
        if done.returncode == 0:
            return n
        if done.returncode not in (1, 2):  # interrupted or killed: do not try further backends
            raise VideoError(f"rendering with MUJOCO_GL={backend} stopped (exit status {done.returncode})")
    raise VideoError(f"no OpenGL backend could render ({', '.join(backends)} tried); {gl.INSTALL_HINT}")
