"""Draw ``climb.png`` in a forked helper that loads matplotlib while the parent simulates.

Importing matplotlib costs a short run about as much as everything else together. ``wallclimb run``
forks this helper first; the helper imports :mod:`wallclimb.outputs.plots` on the other core while
the parent imports MuJoCo, builds the scene and climbs, then draws the plot of the trajectory file
the parent names (the same :func:`~wallclimb.outputs.plots.plot_climb`, so the same file). Where
``fork`` is missing, or the helper fails, the parent draws the plot itself.

The helper ignores SIGINT / SIGTERM (the parent owns them) and exits when its request pipe closes;
:meth:`PlotPrefetch.close` reaps it (and kills it, by its pid, if it is still there).
"""

from __future__ import annotations

import contextlib
import os
import select
import signal
from pathlib import Path

REPLY_TIMEOUT_S = 60.0
"""How long the parent waits for the helper's plot before drawing it itself."""


class PlotPrefetch:
    """One forked helper; :meth:`plot` asks it for one ``climb.png``."""

    def __init__(self, pid: int, requests: int, replies: int) -> None:
        self.pid = pid
        self._requests = requests
        self._replies = replies

    @classmethod
    def start(cls) -> PlotPrefetch | None:
        """Fork the helper (``None`` where ``fork`` is unavailable or fails)."""
        if not hasattr(os, "fork"):
            return None
        req_r, req_w = os.pipe()
        rep_r, rep_w = os.pipe()
        try:
            pid = os.fork()
        except OSError:
            for fd in (req_r, req_w, rep_r, rep_w):
                os.close(fd)
            return None
        if pid == 0:  # the helper: never returns
            os.close(req_w)
            os.close(rep_r)
            _serve(req_r, rep_w)
        os.close(req_r)
        os.close(rep_w)
        return cls(pid, req_w, rep_r)

    def plot(self, trajectory: Path, png: Path, timeout_s: float = REPLY_TIMEOUT_S) -> bool:
        """Ask the helper to draw ``png`` from ``trajectory``; whether it did (within ``timeout_s``)."""
        try:
            os.write(self._requests, f"{trajectory}\0{png}\n".encode())
            os.close(self._requests)
            self._requests = -1
            ready, _, _ = select.select([self._replies], [], [], timeout_s)
            if not ready:
                return False  # stuck: close() kills it, and the caller draws the plot itself
            with os.fdopen(self._replies, "rb") as f:
                self._replies = -1
                return f.read().strip() == b"ok"
        except OSError:
            return False

    def close(self) -> None:
        """Close the pipes and reap the helper (killing it if it is still running)."""
        for fd in (self._requests, self._replies):
            if fd >= 0:
                with contextlib.suppress(OSError):
                    os.close(fd)
        self._requests = self._replies = -1
        with contextlib.suppress(ChildProcessError, ProcessLookupError):
            pid, _ = os.waitpid(self.pid, os.WNOHANG)
            if pid == 0:
                os.kill(self.pid, signal.SIGKILL)
                os.waitpid(self.pid, 0)


def _serve(requests: int, replies: int) -> None:
    """The helper's life: import matplotlib, wait for one request, draw, reply, exit."""
    status = 1
    try:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        from wallclimb.outputs.plots import plot_climb
        from wallclimb.outputs.trajectory import load_trajectory

        with os.fdopen(requests, "rb") as f:
            line = f.read().rstrip(b"\n")
        if line:
            traj, png = line.decode().split("\0")
            plot_climb(load_trajectory(Path(traj)), Path(png))
            os.write(replies, b"ok")
            status = 0
    except BaseException:  # the parent draws the plot itself when the reply is not "ok"
        status = 1
    finally:
        os._exit(status)
