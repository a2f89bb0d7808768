"""Output directories that wallclimb owns.

A directory wallclimb writes into gets a marker file :data:`MARKER`. ``--out`` into an existing
non-empty directory without the marker is refused unless ``force`` is given. Even with ``force``,
a file in such a directory that has the name of an output is never replaced (the run is refused).
wallclimb only ever replaces the files it writes itself and never deletes anything else; every
file is written atomically (:mod:`wallclimb.outputs.atomic`).
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable
from pathlib import Path

from wallclimb.errors import OutputDirectoryError
from wallclimb.outputs.atomic import write_text_atomic
from wallclimb.outputs.lock import lock_output_dir

MARKER = ".wallclimb-output"
REC_PREFIX = ".wallclimb-rec-"
"""Name prefix of the recorder's working folder inside a run directory (a killed run leaves it behind)."""


RUN_OUTPUTS: tuple[str, ...] = ("summary.json", "trajectory.npz", "climb.png", "climb.mp4")
"""The files ``wallclimb run`` writes (``--force`` never lets them replace a file wallclimb did not write)."""


def is_ours(path: Path) -> bool:
    """Whether ``path`` is a directory that carries wallclimb's marker file."""
    return (Path(path) / MARKER).is_file()


def _check_recordings(path: Path, force: bool) -> None:
    """A recorder folder left by a killed run (we hold the lock: no live run writes here).

    Refused, so that a new run does not silently replace what ``wallclimb recover`` can still
    save; ``force`` discards it (wallclimb wrote it).
    """
    import shutil

    stale = sorted(p for p in path.glob(f"{REC_PREFIX}*") if p.is_dir())
    if stale and not force:
        raise OutputDirectoryError(
            f"--out {path}: holds the recording of a run that was killed ({stale[0].name}); run `wallclimb recover "
            f"{path}` to save its trajectory.npz and summary.json, or pass --force to discard it"
        )
    for folder in stale:
        shutil.rmtree(folder, ignore_errors=True)


def prepare_output_dir(path: Path, force: bool = False, outputs: Iterable[str] = ()) -> Path:
    """Create ``path`` or check that wallclimb may write into it; return it.

    Args:
        path: The ``--out`` directory.
        force: Allow an existing non-empty directory that wallclimb did not create.
        outputs: Names of the files the command will write. In a directory wallclimb did not create,
            an existing file of one of these names is never replaced, even with ``force``.

    The directory's lock (:mod:`wallclimb.outputs.lock`) is taken for this process before anything
    is written into it.

    Raises:
        OutputDirectoryError: ``path`` is a file, a foreign non-empty directory (without ``force``),
            holds a foreign file that would be replaced, is being written by another process, or
            cannot be created or written.
    """
    path = Path(path)
    try:
        if path.exists() and not path.is_dir():
            raise OutputDirectoryError(f"--out {path}: exists and is not a directory; give a directory")
        if path.is_dir() and not is_ours(path):
            entries = sorted(p.name for p in path.iterdir() if p.name != MARKER)
            if entries and not force:
                raise OutputDirectoryError(
                    f"--out {path}: directory is not empty and was not created by wallclimb; "
                    "choose another directory or pass --force (wallclimb never deletes files it did not write)"
                )
            clash = [name for name in outputs if (path / name).exists()]
            if clash:
                raise OutputDirectoryError(
                    f"--out {path}: {', '.join(clash)} already exists and was not written by wallclimb; "
                    "wallclimb never replaces files it did not write: move it away or choose another directory"
                )
        for name in outputs:
            if (path / name).is_dir() and not (path / name).is_symlink():
                raise OutputDirectoryError(
                    f"--out {path}: {name} is a directory, where wallclimb writes a file; move it away or choose "
                    "another directory"
                )
        path.mkdir(parents=True, exist_ok=True)
        if not os.access(path, os.W_OK | os.X_OK):
            raise OutputDirectoryError(f"--out {path}: directory is not writable")
        lock_output_dir(path)  # one writer per directory: a second process is refused here
        _check_recordings(path, force)
        if not is_ours(path):
            write_text_atomic(path / MARKER, json.dumps({"written_by": "wallclimb"}) + "\n")
    except OSError as exc:
        raise OutputDirectoryError(f"--out {path}: cannot create or write ({exc.strerror or exc})") from None
    return path
