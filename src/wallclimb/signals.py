"""SIGINT / SIGTERM as a request to stop: one base for the CLI's runs, its batches and the live front-ends.

A command that is interrupted must still leave its outputs whole (a run's files, the evaluations of a
batch so far, the live session's recording). Each context manager here routes the two signals to its
own :meth:`SignalHandlers._handle` while it is entered, remembers the first signal, and puts the
previous handlers back on exit. The exit status of an interrupted command is ``128 + signal number``
(130 for Ctrl-C, 143 for SIGTERM), as a shell reports it.
"""

from __future__ import annotations

import signal
import threading
from types import FrameType
from typing import Any, Self

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class SignalHandlers:
    """While entered, SIGINT and SIGTERM call :meth:`_handle` (which subclasses define)."""

    def __init__(self) -> None:
        self.signum: int | None = None
        """The first stop signal that came (``None``: none)."""
        self._old: dict[int, Any] = {}

    def _handle(self, signum: int, frame: FrameType | None) -> None:
        raise NotImplementedError

    def _handlers(self) -> dict[int, Any]:
        """Signal -> handler to install on entry (subclasses may add to it)."""
        return dict.fromkeys(STOP_SIGNALS, self._handle)

    def __enter__(self) -> Self:
        for s, handler in self._handlers().items():
            self._old[s] = signal.signal(s, handler)
        return self

    def __exit__(self, *exc: object) -> None:
        for s, h in self._old.items():
            signal.signal(s, h)
        self._old.clear()

    @property
    def exit_code(self) -> int | None:
        """``128 + signal number`` once a signal came, else ``None``."""
        return None if self.signum is None else 128 + self.signum


class StopEvent(SignalHandlers):
    """A signal sets :attr:`event` instead of raising: a loop polls it and stops cleanly (the live front-ends)."""

    def __init__(self) -> None:
        super().__init__()
        self.event = threading.Event()

    def _handle(self, signum: int, frame: FrameType | None) -> None:
        self.signum = signum
        self.event.set()


class StopByKeyboardInterrupt(SignalHandlers):
    """The first signal unwinds the main thread with ``KeyboardInterrupt`` (a batch keeps what it has)."""

    def _handle(self, signum: int, frame: FrameType | None) -> None:
        if self.signum is None:
            self.signum = signum
            raise KeyboardInterrupt
