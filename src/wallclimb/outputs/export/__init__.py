"""Motion export for animation tools: BVH, glTF 2.0 binary (``.glb``), USD and FBX (docs/export.md).

Every format is written from the same :class:`~wallclimb.outputs.export.motion.Motion`: the
trajectory resampled at ``fps`` and run through MuJoCo's own kinematics (``mj_kinematics``) on the
model rebuilt from the MJCF stored in ``trajectory.npz``, with the grip data of each frame; and
with the same skeleton (:mod:`~wallclimb.outputs.export.skeleton`: ``mjcf`` or ``mixamo`` names,
``model`` or ``tpose`` rest, an optional ground ``root`` bone). Python API::

    from wallclimb.outputs.export import ExportOptions, export_trajectory
    export_trajectory("out/demo/trajectory.npz", "climb.glb", "glb", ExportOptions(fps=30, skeleton="mixamo"))

BVH needs nothing beyond wallclimb's own dependencies; glb, USD and FBX need the optional extra
``pip install 'wallclimb[export]'`` (pygltflib, trimesh, usd-core); FBX also needs Blender.
"""

from __future__ import annotations

import sys
from collections.abc import Iterable
from pathlib import Path
from typing import IO

from wallclimb.errors import WallclimbError
from wallclimb.outputs.export.formats import FORMATS, INSTALL_HINT, ExportFormat, format_for_suffix, get_format
from wallclimb.outputs.export.motion import Contacts, ExportOptions, Motion, sample_motion
from wallclimb.outputs.trajectory import Trajectory, load_trajectory

RUN_EXPORT_FILES: tuple[str, ...] = tuple(f.run_file for f in FORMATS.values())
"""Files ``wallclimb run --export`` may write into its output directory."""


def export_motion(motion: Motion, out: Path | str, fmt: str, options: ExportOptions | None = None) -> Path:
    """Write an already sampled ``motion`` in format ``fmt`` to ``out`` (atomically); return the path."""
    return get_format(fmt).writer()(motion, Path(out), options or ExportOptions())


def export_trajectory(
    trajectory: Trajectory | Path | str, out: Path | str, fmt: str, options: ExportOptions | None = None
) -> Path:
    """Export a trajectory (a loaded one or a ``trajectory.npz`` path) as ``fmt`` (``bvh``, ``glb``, ``usd``, ``fbx``).

    Raises:
        WallclimbError: A bad file, format, time range, or a missing optional library.
    """
    options = options or ExportOptions()
    get_format(fmt).check_available()
    traj = trajectory if isinstance(trajectory, Trajectory) else load_trajectory(trajectory)
    return export_motion(sample_motion(traj, options), out, fmt, options)


def write_run_exports(out_dir: Path, formats: Iterable[str], log: IO[str] | None = None) -> list[Path]:
    """``wallclimb run --export``: write ``climb.<ext>`` of each format from ``out_dir/trajectory.npz``.

    Defaults (30 fps, metres, the whole run). A format that fails leaves a warning on ``log`` and
    the other files; an export file of a format not asked for now (left by an earlier run into this
    directory, which wallclimb owns) is removed so that the directory holds one run.
    """
    log = log or sys.stderr
    out_dir = Path(out_dir)
    wanted = [get_format(f) for f in formats]
    for f in FORMATS.values():
        stale = out_dir / f.run_file
        if f not in wanted and stale.is_file():
            stale.unlink()
    path = out_dir / "trajectory.npz"
    if not wanted or not path.is_file():
        return []
    written: list[Path] = []
    try:
        options = ExportOptions()
        motion = sample_motion(load_trajectory(path), options)
    except WallclimbError as exc:
        print(f"wallclimb: warning: no export: {exc}", file=log, flush=True)
        return written
    for f in wanted:
        try:
            written.append(export_motion(motion, out_dir / f.run_file, f.name, options))
        except WallclimbError as exc:
            print(f"wallclimb: warning: no {f.run_file}: {exc}", file=log, flush=True)
    return written


__all__ = [
    "FORMATS",
    "INSTALL_HINT",
    "RUN_EXPORT_FILES",
    "Contacts",
    "ExportFormat",
    "ExportOptions",
    "Motion",
    "export_motion",
    "export_trajectory",
    "format_for_suffix",
    "get_format",
    "sample_motion",
    "write_run_exports",
]
