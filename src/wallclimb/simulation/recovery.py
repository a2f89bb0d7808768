"""``wallclimb recover DIR``: the outputs of a run that was killed (``kill -9``, a power cut, an OOM kill).

A killed run leaves its recorder's temporary folder ``DIR/.wallclimb-rec-*/``
(:mod:`wallclimb.simulation.recorder`): one raw file per recorded field, each a whole number of
1024-row blocks (written unbuffered, one field after another), ``fields.json`` (each field's row
shape and dtype) and ``header.npz`` (the run's constants and its start metadata). Recovery keeps
the rows that every field's file holds in full (the last complete block), writes ``summary.json``
(first) and ``trajectory.npz`` as a finished run would, both marked ``"recovered": true``, checks
the new file with :func:`~wallclimb.outputs.trajectory.load_trajectory`, and removes the folder.

The summary holds what the file itself shows (the time reached, the centre of mass's heights and
climb rate) and the run's settings; counts the simulation kept in memory (swings, give-ups, effort,
peak torques, grip forces, whether it fell) died with the process and are absent.
"""

from __future__ import annotations

import json
import math
import shutil
import zipfile
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from wallclimb.errors import TrajectoryFileError
from wallclimb.outputs.atomic import atomic_path, write_text_atomic
from wallclimb.simulation.recorder import FIELDS_FILE, HEADER_FILE, REC_PREFIX, write_npy, write_npy_blocks

TRAJECTORY_FILE = "trajectory.npz"
SUMMARY_FILE = "summary.json"
_SETTINGS = (
    "strategy",
    "requested_duration_s",
    "timestep_s",
    "control_rate_hz",
    "height_m",
    "mass_kg",
    "wall_height_m",
    "wall_angle_deg",
    "route",
    "grip_distribution",
)
"""Keys of the start summary that a killed run keeps (its settings, known before the first step)."""
_BLOCK_ROWS = 1024


@dataclass(frozen=True)
class Recovered:
    """What :func:`recover` wrote."""

    folder: Path
    """The recording it read (now removed)."""
    rows: int
    """Samples kept."""
    dropped_rows: int
    """Rows some field's file held beyond the last complete row of every field."""
    summary: dict[str, Any]
    files: tuple[Path, ...]


def recordings(out: Path) -> list[Path]:
    """The recorder folders in ``out``, newest first."""
    found = [p for p in Path(out).glob(f"{REC_PREFIX}*") if p.is_dir()]
    return sorted(found, key=lambda p: p.stat().st_mtime, reverse=True)


def _layout(folder: Path) -> dict[str, tuple[tuple[int, ...], np.dtype[Any]]]:
    try:
        raw = json.loads((folder / FIELDS_FILE).read_text(encoding="utf-8"))
        return {
            name: (tuple(int(n) for n in f["shape"]), np.dtype(np.lib.format.descr_to_dtype(f["descr"])))
            for name, f in raw.items()
        }
    except (OSError, ValueError, TypeError, KeyError, AttributeError) as exc:
        raise TrajectoryFileError(f"{folder}: the recording's {FIELDS_FILE} is missing or damaged ({exc})") from None


def _header(folder: Path) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    try:
        with np.load(folder / HEADER_FILE, allow_pickle=False) as z:
            constants = {k: z[k] for k in z.files if k != "metadata"}
            metadata = json.loads(str(z["metadata"][()]))
    except (OSError, ValueError, KeyError, zipfile.BadZipFile, EOFError) as exc:
        raise TrajectoryFileError(
            f"{folder}: the recording has no readable {HEADER_FILE} (the run was killed while it started: "
            f"nothing to recover) ({exc})"
        ) from None
    if not isinstance(metadata, dict):
        raise TrajectoryFileError(f"{folder}: the recording's metadata is not a JSON object")
    return constants, metadata


def _row_bytes(shape: tuple[int, ...], dtype: np.dtype[Any]) -> int:
    return dtype.itemsize * math.prod(shape)


def _blocks(path: Path, shape: tuple[int, ...], dtype: np.dtype[Any], rows: int) -> Iterator[np.ndarray]:
    row_bytes = _row_bytes(shape, dtype)
    with open(path, "rb") as f:
        left = rows
        while left > 0:
            n = min(left, _BLOCK_ROWS)
            yield np.frombuffer(f.read(n * row_bytes), dtype=dtype).reshape((n, *shape))
            left -= n


def recovered_summary(start: dict[str, Any], time_s: np.ndarray, com_z_m: np.ndarray, rows: int) -> dict[str, Any]:
    """The summary of a recovered run: its settings and what its recorded rows show."""
    duration = float(time_s[-1])
    gain = float(com_z_m[-1] - com_z_m[0])
    summary = {k: start[k] for k in _SETTINGS if k in start}
    return summary | {
        "duration_s": duration,
        "start_com_height_m": float(com_z_m[0]),
        "height_gain_m": gain,
        "max_height_gain_m": float(np.max(com_z_m) - com_z_m[0]),
        "climb_rate_mps": gain / duration if duration > 0 else 0.0,
        "interrupted": True,
        "diverged": False,
        "recovered": True,
        "recovered_rows": rows,
    }


def recover(out: Path) -> Recovered:
    """Rebuild ``out``'s ``trajectory.npz`` and ``summary.json`` from the newest recorder folder in it.

    The caller holds ``out``'s lock (:mod:`wallclimb.outputs.lock`), so no live run writes there.

    Raises:
        TrajectoryFileError: no recording, or one with no complete row, or a damaged one.
    """
    from wallclimb.outputs.trajectory import load_trajectory

    out = Path(out)
    found = recordings(out)
    if not found:
        raise TrajectoryFileError(
            f"{out}: no recording of a killed run here ({REC_PREFIX}* folder); nothing to recover"
        )
    folder = found[0]
    layout = _layout(folder)
    constants, metadata = _header(folder)
    held: dict[str, int] = {}
    for name, (shape, dtype) in layout.items():
        path = folder / f"{name}.raw"
        size = path.stat().st_size if path.is_file() else 0
        held[name] = size // _row_bytes(shape, dtype)
    rows = min(held.values(), default=0)
    if rows < 1 or "time_s" not in layout or "com_m" not in layout:
        raise TrajectoryFileError(
            f"{folder}: the recording holds no complete block (the run was killed within its first "
            f"{_BLOCK_ROWS} samples); nothing to recover"
        )
    time_s = np.concatenate(list(_blocks(folder / "time_s.raw", *layout["time_s"], rows)))
    com_z = np.concatenate([b[:, 2] for b in _blocks(folder / "com_m.raw", *layout["com_m"], rows)])
    summary = recovered_summary(dict(metadata.get("summary") or {}), time_s, com_z, rows)
    metadata = {**metadata, "summary": summary}
    write_text_atomic(out / SUMMARY_FILE, json.dumps(summary, indent=2, sort_keys=True) + "\n")
    with (
        atomic_path(out / TRAJECTORY_FILE, suffix=".npz") as tmp,
        zipfile.ZipFile(tmp, "w", zipfile.ZIP_STORED, allowZip64=True) as zf,
    ):
        for name, (shape, dtype) in layout.items():
            write_npy_blocks(zf, name, dtype, (rows, *shape), _blocks(folder / f"{name}.raw", shape, dtype, rows))
        for name, arr in constants.items():
            write_npy(zf, name, arr)
        write_npy(zf, "metadata", np.array(json.dumps(metadata, sort_keys=True)))
    load_trajectory(out / TRAJECTORY_FILE)  # the file is a valid trajectory (raises otherwise)
    shutil.rmtree(folder, ignore_errors=True)
    return Recovered(
        folder=folder,
        rows=rows,
        dropped_rows=max(held.values()) - rows,
        summary=summary,
        files=(out / SUMMARY_FILE, out / TRAJECTORY_FILE),
    )
