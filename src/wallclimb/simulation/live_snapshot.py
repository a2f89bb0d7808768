"""What a live session publishes for its front-ends: snapshots, the real-time factor, the COM history."""

from __future__ import annotations

import collections
import threading
from dataclasses import dataclass, field

import numpy as np

HISTORY_S = 30.0
"""Length of the centre-of-mass history kept for the live plot."""


@dataclass(frozen=True)
class LiveSnapshot:
    """What a front-end shows, copied out of the physics thread after each batch of ticks."""

    time_s: float
    """Simulated time since the last reset."""
    xpos: np.ndarray
    """Body positions (nbody, 3), world frame, m."""
    xquat: np.ndarray
    """Body orientations (nbody, 4), w x y z."""
    states: tuple[int, ...]
    """Each effector's :class:`~wallclimb.climbing.states.EndEffectorState` value, in effector order."""
    grip_points: tuple[tuple[float, float, float] | None, ...]
    """World point each effector holds (``None`` while it does not hold)."""
    com_m: tuple[float, float, float]
    height_gain_m: float
    climb_rate_mps: float
    real_time_factor: float
    """Simulated seconds per wall second over the last second (the target is :attr:`speed`)."""
    busy_fraction: float
    """Share of the wall time the physics thread spent computing over the last second."""
    speed: float
    paused: bool
    status: str
    """``climbing``, ``paused``, ``fell``, ``topped out`` or ``diverged``."""
    strategy: str
    pushing: bool = False
    target_points: tuple[tuple[float, float, float] | None, ...] = ()
    """Route mode: world point of the hold each effector reaches for (``None``: no target; empty off routes)."""
    frame: int = 0
    """Increases with every snapshot published."""


@dataclass
class RateWindow:
    """Real-time factor and busy fraction over a sliding window of about one second."""

    samples: collections.deque[tuple[float, float, float]] = field(default_factory=lambda: collections.deque())

    def add(self, wall_s: float, sim_s: float, busy_s: float) -> tuple[float, float]:
        s = self.samples
        s.append((wall_s, sim_s, busy_s))
        while len(s) > 2 and wall_s - s[1][0] >= 1.0:
            s.popleft()
        if len(s) < 2:
            return 0.0, 0.0
        dw = max(s[-1][0] - s[0][0], 1e-9)
        return (s[-1][1] - s[0][1]) / dw, (s[-1][2] - s[0][2]) / dw

    def clear(self) -> None:
        self.samples.clear()


class ComHistory:
    """``(time_s, com_height_m)`` of the last :data:`HISTORY_S` simulated seconds, safe across threads."""

    def __init__(self) -> None:
        self._rows: collections.deque[tuple[float, float]] = collections.deque()
        self._lock = threading.Lock()

    def restart(self, com_z_m: float) -> None:
        """Forget everything; the climb starts again at time 0 with the COM at ``com_z_m``."""
        with self._lock:
            self._rows.clear()
            self._rows.append((0.0, com_z_m))

    def add(self, time_s: float, com_z_m: float) -> None:
        with self._lock:
            self._rows.append((time_s, com_z_m))
            while self._rows[-1][0] - self._rows[0][0] > HISTORY_S:
                self._rows.popleft()

    def window(self, seconds: float = HISTORY_S) -> tuple[np.ndarray, np.ndarray]:
        """``(time_s, com_height_m)`` arrays over the last ``seconds``."""
        with self._lock:
            rows = list(self._rows)
        if not rows:
            return np.zeros(0), np.zeros(0)
        arr = np.array(rows)
        keep = arr[:, 0] >= arr[-1, 0] - seconds
        return arr[keep, 0], arr[keep, 1]
