"""What a live session publishes for its front-ends: snapshots, the real-time factor, the COM history."""

from __future__ import annotations

import collections
import math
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
    """``climbing``, ``paused``, ``fell``, ``topped out``, ``diverged`` or ``error``."""
    strategy: str
    pushing: bool = False
    target_points: tuple[tuple[float, float, float] | None, ...] = ()
    """Route mode: world point of the hold each effector reaches for (``None``: no target; empty off routes)."""
    frame: int = 0
    """Increases with every snapshot published."""
    grip_forces_n: np.ndarray | None = None
    """Force of each effector's grip on the effector (neff, 3), world, N (zero rows: not holding)."""
    contact_points_m: np.ndarray | None = None
    """Points of the climber's contacts (k, 3), world, m."""
    contact_forces_n: np.ndarray | None = None
    """Force of each contact on the climber (k, 3), world, N."""
    drag: tuple[tuple[float, float, float], tuple[float, float, float], tuple[float, float, float]] | None = None
    """While dragging: grabbed point (m), pointer (m) and the spring's force (N), world frame."""
    weight_n: float = 0.0
    """The climber's weight, N (to draw forces in body weights)."""
    rewind_range_s: tuple[float, float] = (0.0, 0.0)
    """The times a rewind can go back to (since the last reset)."""
    loop: bool = False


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
    """The plotted series of the last :data:`HISTORY_S` simulated seconds, safe across threads.

    Each row: simulated time (s), COM height (m), each effector's grip force (body weights) and the
    real-time factor at that moment (NaN until it is known).
    """

    def __init__(self) -> None:
        self._rows: collections.deque[tuple[float, ...]] = collections.deque()
        self._lock = threading.Lock()
        self._width = 2

    def restart(self, com_z_m: float, n_effectors: int = 4) -> None:
        """Forget everything; the climb starts again at time 0 with the COM at ``com_z_m``."""
        with self._lock:
            self._rows.clear()
            self._width = 3 + n_effectors
            self._rows.append((0.0, com_z_m, *([0.0] * n_effectors), float("nan")))

    def add(
        self, time_s: float, com_z_m: float, grip_forces_bw: tuple[float, ...] = (), real_time_factor: float = math.nan
    ) -> None:
        row = (time_s, com_z_m, *grip_forces_bw, real_time_factor)
        with self._lock:
            if len(row) != self._width:
                row = (time_s, com_z_m, *([0.0] * (self._width - 3)), real_time_factor)
            self._rows.append(row)
            while self._rows[-1][0] - self._rows[0][0] > HISTORY_S:
                self._rows.popleft()

    def truncate(self, time_s: float) -> None:
        """Drop the rows after ``time_s`` (a rewind)."""
        with self._lock:
            while len(self._rows) > 1 and self._rows[-1][0] > time_s + 1e-12:
                self._rows.pop()

    def table(self, seconds: float = HISTORY_S) -> np.ndarray:
        """The rows over the last ``seconds`` (rows x (3 + effectors))."""
        with self._lock:
            rows = list(self._rows)
        if not rows:
            return np.zeros((0, self._width))
        arr = np.array(rows, dtype=float)
        return arr[arr[:, 0] >= arr[-1, 0] - seconds]

    def window(self, seconds: float = HISTORY_S) -> tuple[np.ndarray, np.ndarray]:
        """``(time_s, com_height_m)`` arrays over the last ``seconds``."""
        arr = self.table(seconds)
        return arr[:, 0], arr[:, 1]
