"""One writer per output directory: an advisory lock (``flock``) on the directory itself.

Every command that writes into an ``--out`` directory (``run``, ``compare``, ``sweep``,
``optimize``, ``model``; the studio's record folders) takes the lock before it writes anything and
holds it until it ends; a second process that targets the same directory is refused with one line.
The kernel drops the lock when the holder exits in any way (``kill -9`` included), so a lock is
never stale, and no lock file is left in the directory. The lock is advisory: it keeps wallclimb
processes apart, not other programs.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
from collections.abc import Iterator
from pathlib import Path

from wallclimb.errors import OutputDirectoryError

_held: dict[str, int] = {}
"""Directories this process holds (real path -> the directory's descriptor)."""


def lock_output_dir(path: Path) -> bool:
    """Take ``path``'s lock for this process (``path`` exists); ``False`` if this process already held it.

    Raises:
        OutputDirectoryError: another process holds it, or the directory cannot be opened.
    """
    key = os.path.realpath(path)
    if key in _held:
        return False
    try:
        fd = os.open(path, os.O_RDONLY | os.O_DIRECTORY | os.O_CLOEXEC)
    except OSError as exc:
        raise OutputDirectoryError(f"--out {path}: cannot open the directory ({exc.strerror or exc})") from None
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        os.close(fd)
        raise OutputDirectoryError(
            f"--out {path}: another wallclimb process is writing into it; wait for it to end or choose another "
            "directory"
        ) from None
    _held[key] = fd
    return True


def unlock_output_dir(path: Path) -> None:
    """Release ``path``'s lock if this process holds it."""
    fd = _held.pop(os.path.realpath(path), None)
    if fd is not None:
        os.close(fd)  # closing the descriptor releases the flock


def release_output_locks() -> None:
    """Release every lock this process holds (the command is over)."""
    for key in list(_held):
        os.close(_held.pop(key))


@contextlib.contextmanager
def output_lock(path: Path) -> Iterator[None]:
    """Hold ``path``'s lock for the ``with`` body (released after, unless it was held before)."""
    taken = lock_output_dir(path)
    try:
        yield
    finally:
        if taken:
            unlock_output_dir(path)
