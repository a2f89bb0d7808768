"""``wallclimb export FILE --format bvh|glb|usd|fbx --out OUT``: a saved climb for animation tools (docs/export.md)."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any

from wallclimb.errors import ExportError, OutputDirectoryError
from wallclimb.outputs.export.formats import FORMATS, ExportFormat, format_for_suffix, get_format
from wallclimb.outputs.export.motion import FPS_RANGE, REST_POSES, SKELETON_NAMINGS, UNIT_SCALE

DEFAULT_FPS = 30.0


def fps_type(text: str) -> float:
    """``--fps``: a number in :data:`FPS_RANGE`."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
    if not FPS_RANGE[0] <= value <= FPS_RANGE[1]:  # also refuses nan
        raise argparse.ArgumentTypeError(f"{text} is out of range; allowed: {FPS_RANGE[0]:g}-{FPS_RANGE[1]:g} fps")
    return value


def seconds_type(text: str) -> float:
    """``--start`` / ``--end``: a finite number of seconds."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number of seconds, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a finite number of seconds, got {text}")
    return value


def export_list_type(text: str) -> tuple[str, ...]:
    """``run --export bvh,glb,usd``: known formats whose libraries are installed (checked before simulating)."""
    names = tuple(dict.fromkeys(n.strip().lower() for n in text.split(",") if n.strip()))
    if not names:
        raise argparse.ArgumentTypeError(f"give one or more of {','.join(FORMATS)}")
    for name in names:
        if name not in FORMATS:
            raise argparse.ArgumentTypeError(f"unknown format {name!r}; allowed: {', '.join(FORMATS)}")
        try:
            FORMATS[name].check_available()
        except ExportError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None
    return names


def add_export_option(p: argparse.ArgumentParser) -> None:
    """``--export FORMATS`` of ``wallclimb run``."""
    files = ", ".join(f"{f.run_file}" for f in FORMATS.values())
    p.add_argument(
        "--export",
        type=export_list_type,
        default=(),
        metavar="FORMATS",
        help=f"also write the motion for animation tools, comma-separated {','.join(FORMATS)} "
        f"({files}; 30 fps, metres; `wallclimb export` for other options)",
    )


def add_parser(sub: Any) -> None:
    """Register ``export``."""
    formats = "; ".join(f"{f.name}: {f.description}" for f in FORMATS.values())
    p = sub.add_parser(
        "export",
        help="export a saved trajectory.npz as BVH, glTF (.glb), USD or FBX",
        description=f"Export a saved trajectory.npz for animation tools ({formats}). See docs/export.md.",
    )
    p.add_argument("trajectory", type=Path, metavar="FILE", help="a trajectory.npz written by wallclimb run")
    p.add_argument(
        "--format",
        choices=tuple(FORMATS),
        default=None,
        help="output format (default: from the --out suffix: .bvh, .glb, .usda/.usdc/.usd, .fbx)",
    )
    p.add_argument("--out", type=Path, required=True, metavar="FILE", help="file to write")
    p.add_argument(
        "--fps", type=fps_type, default=DEFAULT_FPS, metavar="FPS", help="frames per second (default %(default)g)"
    )
    p.add_argument("--start", type=seconds_type, default=None, metavar="S", help="first frame's time (default: start)")
    p.add_argument("--end", type=seconds_type, default=None, metavar="S", help="last time exported (default: end)")
    p.add_argument(
        "--units",
        choices=tuple(UNIT_SCALE),
        default="m",
        help="length unit of BVH and USD files (default m; glTF is always metres, FBX states its unit scale)",
    )
    p.add_argument(
        "--skeleton",
        choices=SKELETON_NAMINGS,
        default="mjcf",
        help="bone names: mjcf (one bone per body, named like it) or mixamo (Hips, Spine, Spine1, Spine2, Neck, "
        "Head, LeftShoulder, LeftArm, LeftForeArm, LeftHand, LeftUpLeg, LeftLeg, LeftFoot, LeftToeBase, Right*; "
        "22 bones, the extra ones fixed) (default %(default)s)",
    )
    p.add_argument(
        "--rest",
        choices=REST_POSES,
        default="model",
        help="rest (bind) pose: model (the MJCF reference pose, arms down) or tpose (arms straight out) "
        "(default %(default)s)",
    )
    p.add_argument(
        "--root-motion",
        action="store_true",
        help="add a ground bone 'root' under the hips that carries their horizontal motion (for engines' root motion)",
    )
    p.add_argument("--force", action="store_true", help="overwrite --out if it exists")
    p.set_defaults(handler=handle)


def _format_and_out(args: argparse.Namespace) -> tuple[ExportFormat, Path]:
    path: Path = args.out
    fmt = get_format(args.format) if args.format else format_for_suffix(path)
    if fmt is None:
        raise OutputDirectoryError(
            f"--out {path}: cannot tell the format from the suffix {path.suffix!r}; "
            f"pass --format ({', '.join(FORMATS)}) or use .bvh, .glb, .usda, .fbx"
        )
    if path.suffix.lower() not in fmt.suffixes:
        raise OutputDirectoryError(f"--out {path}: a {fmt.name} file name must end in {' or '.join(fmt.suffixes)}")
    if fmt.name == "glb" and args.units != "m":
        raise OutputDirectoryError("--units cm: glTF is in metres by specification; drop --units for glb")
    if fmt.name == "fbx" and args.units != "m":
        raise OutputDirectoryError(
            "--units cm: FBX is converted from the metre glb and states its own unit scale; drop --units for fbx"
        )
    if path.is_dir():
        raise OutputDirectoryError(f"--out {path}: is a directory; give a file name such as {path / fmt.run_file}")
    if path.exists() and not args.force:
        raise OutputDirectoryError(f"--out {path}: exists; pass --force to overwrite it")
    return fmt, path


def handle(args: argparse.Namespace) -> int:
    """Load, resample, write, report."""
    from wallclimb.outputs.export import export_motion
    from wallclimb.outputs.export.motion import ExportOptions, sample_motion
    from wallclimb.outputs.trajectory import load_trajectory

    fmt, out = _format_and_out(args)
    fmt.check_available()
    options = ExportOptions(
        fps=args.fps,
        start_s=args.start,
        end_s=args.end,
        units=args.units,
        skeleton=args.skeleton,
        rest=args.rest,
        root_motion=args.root_motion,
    )
    traj = load_trajectory(args.trajectory)
    motion = sample_motion(traj, options)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputDirectoryError(f"--out {out}: cannot create its directory ({exc.strerror or exc})") from None
    export_motion(motion, out, fmt.name, options)
    units = "m" if fmt.name == "glb" else options.units
    print(
        f"{traj.strategy}: {motion.times_s[0]:.2f}-{motion.times_s[-1]:.2f} s as {motion.frames} frames "
        f"({options.fps:g} fps, {len(motion.bodies)} bodies, {options.skeleton} skeleton, {options.rest} rest, "
        f"{fmt.name}, {units})",
        file=sys.stdout,
    )
    print(f"  wrote {out}", file=sys.stdout)
    return 0
