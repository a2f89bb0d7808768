"""Progress displays: a one-line bar on a terminal, a few plain lines otherwise (CI, pipes).

:func:`make_progress` follows the simulation (simulated time, real-time factor, COM height and each
effector's state); :func:`make_frame_progress` follows video rendering.
"""

from __future__ import annotations

import math
import time
from typing import IO, Any

from wallclimb.outputs.palette import EFFECTOR_SHORT

_SHORT_STATE = {"fixed": "F", "moving": "M", "swinging": "S", "reached": "R", "gave_up": "G"}
_EFFECTORS = tuple(EFFECTOR_SHORT.values())
_BAR_WIDTH = 24


def _bar(frac: float) -> str:
    filled = round(max(0.0, min(1.0, frac)) * _BAR_WIDTH)
    return "#" * filled + "-" * (_BAR_WIDTH - filled)


class _Plain:
    """About ``lines`` lines over the whole run."""

    def __init__(self, stream: IO[str], duration_s: float, lines: int = 5) -> None:
        self._stream = stream
        self._step = duration_s / lines
        self._next = self._step

    def update(self, p: Any) -> None:
        if p.time_s + 1e-9 >= self._next:
            # The next line's time, computed (a loop adding a tiny step, e.g. of --duration 5e-324, never ends).
            due = math.floor((p.time_s + 1e-9) / self._step) + 1 if self._step > 0 else math.inf
            self._next = due * self._step if math.isfinite(due) else math.inf
            states = " ".join(f"{e}={s}" for e, s in zip(_EFFECTORS, p.states, strict=False))
            print(
                f"t={p.time_s:7.2f}/{p.duration_s:g} s  rtf={p.real_time_factor:5.1f}  "
                f"com={p.com_height_m:5.2f} m  {states}",
                file=self._stream,
                flush=True,
            )

    def close(self) -> None:
        pass


class _Bar(_Plain):
    """Redrawn in place with a carriage return."""

    def update(self, p: Any) -> None:
        frac = min(1.0, p.time_s / p.duration_s) if p.duration_s else 1.0
        states = " ".join(f"{e}:{_SHORT_STATE.get(s, '?')}" for e, s in zip(_EFFECTORS, p.states, strict=False))
        self._stream.write(
            f"\r[{_bar(frac)}] {p.time_s:6.1f}/{p.duration_s:g} s  x{p.real_time_factor:4.1f} real time  "
            f"COM {p.com_height_m:5.2f} m  {states} "
        )
        self._stream.flush()

    def close(self) -> None:
        self._stream.write("\n")
        self._stream.flush()


def make_progress(stream: IO[str], duration_s: float) -> _Plain:
    """Simulation progress: a bar on a terminal, plain lines otherwise.

    The bar shows each effector's state as a letter: Fixed, Moving, Swinging, Reached, Gave-up.
    """
    return _Bar(stream, duration_s) if stream.isatty() else _Plain(stream, duration_s)


class FrameProgress:
    """Rendering progress, called as ``progress(done, total)`` after each frame."""

    def __init__(self, stream: IO[str], label: str = "video", lines: int = 4) -> None:
        self._stream = stream
        self._label = label
        self._tty = stream.isatty()
        self._lines = lines
        self._reported = 0
        self._start = time.perf_counter()
        self._last_draw = 0.0

    def __call__(self, done: int, total: int) -> None:
        now = time.perf_counter()
        rate = done / max(now - self._start, 1e-9)
        if self._tty:
            if done < total and now - self._last_draw < 0.1:
                return
            self._last_draw = now
            self._stream.write(f"\r[{_bar(done / total)}] {self._label}: frame {done}/{total}  {rate:5.1f} frames/s ")
            if done >= total:
                self._stream.write("\n")
            self._stream.flush()
            return
        due = (self._reported + 1) * total / self._lines
        if done >= due or done >= total:
            self._reported = min(self._lines, int(done * self._lines / total))
            print(f"{self._label}: frame {done}/{total}  {rate:5.1f} frames/s", file=self._stream, flush=True)


def make_frame_progress(stream: IO[str], label: str = "video") -> FrameProgress:
    """Rendering progress on ``stream``: a bar on a terminal, a few lines otherwise."""
    return FrameProgress(stream, label)
