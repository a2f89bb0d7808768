"""Trajectory recording with memory that does not grow with the run's length.

Samples are collected in a small in-memory block of :data:`_CHUNK_ROWS` rows per field; each full
block is appended to a raw file in a temporary folder beside the output. :meth:`TrajectoryRecorder.save`
streams the rows actually recorded into ``trajectory.npz`` (see ``docs/trajectory-format.md``), block
by block. Peak memory is therefore a few MB whatever the duration (an earlier version wrote into
memory-mapped files, whose touched pages counted in the resident set and grew with the run).

The temporary folder is also what a killed run leaves behind (``kill -9``, a power cut): every block
is written to every field's file unbuffered, one field after another, so after a flush all files
hold the same number of rows; ``fields.json`` (each field's row shape and dtype) and, once
:meth:`TrajectoryRecorder.write_header` was called, ``header.npz`` (the constants and the metadata of
the run's start) let :mod:`wallclimb.simulation.recovery` rebuild a valid ``trajectory.npz`` up to the
last block that every file holds.
"""

from __future__ import annotations

import json
import shutil
import tempfile
import zipfile
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import IO, Any

import numpy as np

from wallclimb.outputs.atomic import atomic_path, write_error
from wallclimb.outputs.run_dir import REC_PREFIX

FORMAT_VERSION = 1
_CHUNK_ROWS = 1024
"""Name prefix of the recorder's temporary folder beside the output."""
FIELDS_FILE = "fields.json"
HEADER_FILE = "header.npz"


class TrajectoryRecorder:
    """Fixed-rate samples of named arrays."""

    def __init__(self, fields: Mapping[str, tuple[tuple[int, ...], Any]], max_rows: int, workdir: Path | None = None):
        """``fields``: ``{name: (row_shape, dtype)}``; ``max_rows``: capacity."""
        try:
            self._dir = Path(tempfile.mkdtemp(prefix=REC_PREFIX, dir=workdir))
        except OSError as exc:
            raise write_error(Path(workdir or tempfile.gettempdir()) / f"{REC_PREFIX}*", exc) from None
        self.max_rows = max_rows
        self.rows = 0
        self._flushed = 0
        self._shapes: dict[str, tuple[int, ...]] = {}
        self._dtypes: dict[str, np.dtype[Any]] = {}
        self._blocks: dict[str, np.ndarray] = {}
        self._files: dict[str, IO[bytes]] = {}
        self._block_rows = block_rows = max(1, min(_CHUNK_ROWS, max_rows))
        for name, (shape, dtype) in fields.items():
            self._shapes[name] = tuple(shape)
            self._dtypes[name] = np.dtype(dtype)
            self._blocks[name] = np.zeros((block_rows, *shape), dtype=dtype)
        try:
            layout = {
                n: {"shape": list(s), "descr": np.lib.format.dtype_to_descr(self._dtypes[n])}
                for n, s in self._shapes.items()
            }
            (self._dir / FIELDS_FILE).write_text(json.dumps(layout), encoding="utf-8")
            for name in self._shapes:
                self._files[name] = (self._dir / f"{name}.raw").open("w+b", buffering=0)
        except OSError as exc:
            self.close()
            raise write_error(self._dir, exc) from None

    @property
    def folder(self) -> Path:
        """The temporary folder (what a killed run leaves: :mod:`wallclimb.simulation.recovery`)."""
        return self._dir

    def write_header(self, metadata: Mapping[str, Any], constants: Mapping[str, np.ndarray]) -> None:
        """Store the run's constants and start metadata in the folder, for recovery after a kill."""
        with atomic_path(self._dir / HEADER_FILE, suffix=".npz") as tmp, zipfile.ZipFile(tmp, "w") as zf:
            for name, arr in constants.items():
                write_npy(zf, name, np.asarray(arr))
            write_npy(zf, "metadata", np.array(json.dumps(dict(metadata), sort_keys=True)))

    def append(self, **values: Any) -> None:
        """Store one row; silently ignored once full."""
        if self.rows >= self.max_rows:
            return
        r = self.rows - self._flushed
        for name, value in values.items():
            self._blocks[name][r] = value
        self.rows += 1
        if self.rows - self._flushed == self._block_rows:
            self._flush()

    def _flush(self) -> None:
        n = self.rows - self._flushed
        if n <= 0:
            return
        try:
            for name, block in self._blocks.items():
                _write_all(self._files[name], block[:n].tobytes())
        except OSError as exc:
            raise write_error(self._dir / f"{name}.raw", exc) from None
        self._flushed = self.rows

    def _iter_blocks(self, name: str) -> Iterator[np.ndarray]:
        """The recorded rows of one field, block by block (at most a block in memory at a time)."""
        f = self._files[name]
        f.flush()
        dtype, shape = self._dtypes[name], self._shapes[name]
        row_bytes = dtype.itemsize * int(np.prod(shape, dtype=np.int64))
        f.seek(0)
        remaining = self._flushed
        while remaining > 0:
            n = min(remaining, _CHUNK_ROWS)
            data = f.read(n * row_bytes)
            yield np.frombuffer(data, dtype=dtype).reshape((n, *shape))
            remaining -= n
        f.seek(0, 2)
        pending = self.rows - self._flushed
        if pending:
            yield self._blocks[name][:pending]

    def column(self, name: str) -> np.ndarray:
        """Rows recorded so far of one field (a new array)."""
        parts = list(self._iter_blocks(name))
        if not parts:
            return np.zeros((0, *self._shapes[name]), dtype=self._dtypes[name])
        return np.concatenate(parts)

    def last(self, name: str) -> np.ndarray | None:
        """The latest row of one field, or ``None`` before the first."""
        if self.rows == 0:
            return None
        if self.rows > self._flushed:
            return self._blocks[name][self.rows - self._flushed - 1].copy()
        return self.column(name)[-1]

    def save(self, path: Path, metadata: Mapping[str, Any], constants: Mapping[str, np.ndarray] | None = None) -> None:
        """Write ``trajectory.npz`` atomically: the recorded rows, ``constants`` and ``metadata`` (JSON)."""
        with (
            atomic_path(Path(path), suffix=".npz") as tmp,
            zipfile.ZipFile(tmp, "w", zipfile.ZIP_STORED, allowZip64=True) as zf,
        ):
            for name in self._blocks:
                write_npy_blocks(
                    zf, name, self._dtypes[name], (self.rows, *self._shapes[name]), self._iter_blocks(name)
                )
            for name, arr in (constants or {}).items():
                write_npy(zf, name, np.asarray(arr))
            write_npy(zf, "metadata", np.array(json.dumps(dict(metadata), sort_keys=True)))

    def close(self) -> None:
        """Delete the temporary folder."""
        for f in self._files.values():
            f.close()
        self._files.clear()
        self._blocks.clear()
        shutil.rmtree(self._dir, ignore_errors=True)


def _write_all(f: IO[bytes], data: bytes) -> None:
    """All of ``data`` to an unbuffered file (a raw write may take fewer bytes)."""
    view = memoryview(data)
    while view:
        written = f.write(view)
        if not written:
            raise OSError("short write")
        view = view[written:]


def write_npy_blocks(
    zf: zipfile.ZipFile, name: str, dtype: np.dtype[Any], shape: tuple[int, ...], blocks: Iterator[np.ndarray]
) -> None:
    with zf.open(f"{name}.npy", "w", force_zip64=True) as f:
        header = {"descr": np.lib.format.dtype_to_descr(dtype), "fortran_order": False, "shape": shape}
        np.lib.format.write_array_header_2_0(f, header)
        for block in blocks:
            f.write(np.ascontiguousarray(block).tobytes())


def write_npy(zf: zipfile.ZipFile, name: str, arr: np.ndarray) -> None:
    with zf.open(f"{name}.npy", "w", force_zip64=True) as f:
        header = {"descr": np.lib.format.dtype_to_descr(arr.dtype), "fortran_order": False, "shape": arr.shape}
        np.lib.format.write_array_header_2_0(f, header)
        if arr.ndim == 0:
            f.write(arr.tobytes())
            return
        for start in range(0, arr.shape[0], _CHUNK_ROWS):
            f.write(np.ascontiguousarray(arr[start : start + _CHUNK_ROWS]).tobytes())
