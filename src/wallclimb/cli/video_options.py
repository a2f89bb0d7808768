"""Command-line options of the video (``--fps``, ``--width``, ``--height``, ``--speed``), validated on parse."""

from __future__ import annotations

import argparse
import math

from wallclimb.outputs.video import FPS_RANGE, HEIGHT_RANGE, SPEED_RANGE, WIDTH_RANGE, VideoOptions


def _float_in(name: str, lo: float, hi: float):
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be a number, got {text!r}") from None
        if not (math.isfinite(value) and lo <= value <= hi):
            raise argparse.ArgumentTypeError(f"{name}={text} is out of range: allowed {lo:g}..{hi:g}")
        return value

    return parse


def _even_int_in(name: str, lo: int, hi: int):
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be a whole number of pixels, got {text!r}") from None
        if not lo <= value <= hi or value % 2:
            raise argparse.ArgumentTypeError(f"{name}={text} must be an even number within {lo}..{hi}")
        return value

    return parse


def add_video_options(p: argparse.ArgumentParser, speed: bool = False) -> None:
    """``--fps``, ``--width``, ``--height``, ``--no-overlay`` and (if asked) ``--speed``; see :class:`VideoOptions`."""
    d = VideoOptions()
    p.add_argument(
        "--fps",
        type=_float_in("--fps", *FPS_RANGE),
        default=d.fps,
        help=f"video frames per second (default {d.fps:g})",
    )
    p.add_argument(
        "--width", type=_even_int_in("--width", *WIDTH_RANGE), default=d.width, help=f"video width (default {d.width})"
    )
    p.add_argument(
        "--height",
        type=_even_int_in("--height", *HEIGHT_RANGE),
        default=d.height,
        help=f"video height (default {d.height})",
    )
    if speed:
        p.add_argument(
            "--speed",
            type=_float_in("--speed", *SPEED_RANGE),
            default=d.speed,
            help="simulated seconds per video second (default 1: real time)",
        )
    p.add_argument("--no-overlay", action="store_true", help="no text or legend over the video frames")


def video_options_from(args: argparse.Namespace) -> VideoOptions:
    """The :class:`VideoOptions` of parsed arguments."""
    return VideoOptions(
        fps=args.fps,
        width=args.width,
        height=args.height,
        speed=getattr(args, "speed", 1.0),
        overlay=not args.no_overlay,
    )
