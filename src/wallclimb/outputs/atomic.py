"""Atomic file writes: a temporary file in the same directory, then ``os.replace``.

A crash or a signal at any moment leaves either the old file or the complete new one, never half.
An ``OSError`` while writing (a full disk: ``ENOSPC``; a quota; a read-only or failing device) becomes
:class:`~wallclimb.errors.OutputWriteError`, one line naming the file, and the partial file is removed.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

from wallclimb.errors import OutputWriteError

TEMP_PREFIX = "."
"""Temporary files are named ``.<final name>.<random><suffix>`` beside the final file."""


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _fsync(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


@contextmanager
def atomic_path(path: Path, suffix: str | None = None) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success it is flushed to disk and renamed onto ``path``.

    If the body raises (or a signal interrupts it) the temporary file is removed and ``path`` keeps
    its old content, if any. The final file gets the usual permissions (``0o666`` minus the umask),
    not ``mkstemp``'s private ``0o600``.
    """
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp_name = tempfile.mkstemp(
            prefix=f"{TEMP_PREFIX}{path.name}.", suffix=suffix or path.suffix or ".tmp", dir=path.parent
        )
        os.close(fd)
    except OSError as exc:
        raise write_error(path, exc) from None
    tmp = Path(tmp_name)
    try:
        yield tmp
        os.chmod(tmp, 0o666 & ~_umask())
        _fsync(tmp)
        os.replace(tmp, path)
    except OSError as exc:
        raise write_error(path, exc) from None
    finally:
        if tmp.exists():
            tmp.unlink()


def write_error(path: Path, exc: OSError) -> OutputWriteError:
    """The one-line error for an ``OSError`` while writing ``path``."""
    reason = exc.strerror or str(exc) or type(exc).__name__
    return OutputWriteError(
        f"{path}: cannot write ({reason}); nothing of it is left; the files written before it are complete"
    )


def write_text_atomic(path: Path, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


def write_with_atomic(path: Path, writer: Callable[[Path], None]) -> None:
    """Call ``writer(tmp)`` then move ``tmp`` onto ``path``."""
    with atomic_path(path) as tmp:
        writer(tmp)
