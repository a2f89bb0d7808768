"""Grip force over 20 ms windows: what a hand or a foot sustains, against what a person can make.

A grip's force is the constraint force of its ``connect`` rows (MuJoCo's ``efc_force``, summed over the
effector's gripping points as :mod:`wallclimb.control.grip_load` decodes it), :math:`F_e`. An instant's
peak is mostly the constraint solver's impulse when a grip forms or another lets go; a person's
strength is a force held for a while. So every control tick the mean of :math:`|F_e|` over the last
:data:`WINDOW_S` (a sliding window) is taken while the effector has held for the whole window, and
reported as its peak and its 99th percentile, in body weights, and as its largest ratio to the
effector's bound: a hand's hold's pull limit (``hand_pull_bw``; a hold of no pull strength is not
rated), a foot's :data:`FOOT_BOUND_BW`.
"""

from __future__ import annotations

import ctypes
from typing import Any

import numpy as np

from wallclimb.control.kernel import GripWindowsState, library, ptr

WINDOW_S = 0.02
"""Length of the sliding window the grip force is averaged over."""
FOOT_BOUND_BW = 2.0
"""What a foot's push may reach, in body weights (a person's leg press on one foot)."""
HAND_BOUND_FACTOR = 1.2
"""A hand's 20 ms grip force may reach this multiple of its hold's pull limit."""


class GripForceWindows:
    """Sliding 20 ms means of each effector's grip force (see the module docstring); the meter is the C
    kernel's ``wc_grip_windows_update``, which grip strength calls after its judge at a tick Python runs and
    the stepping loop at every other."""

    CAPACITY = 4096
    """Window means the C meter holds before Python takes them (:meth:`drain`; the loop returns to drain)."""

    def __init__(self, names: list[str], weight_n: float, control_dt_s: float) -> None:
        self.names = names
        self._weight_n = weight_n
        k = len(names)
        n = max(1, round(WINDOW_S / control_dt_s))
        self._ring = np.zeros((n, k))
        self._ring_bound = np.full((n, k), np.inf)
        self._held_ticks = np.zeros(k, dtype=np.int64)
        self.grip_n = np.zeros((k, 3))
        """The grip forces a tick rates (:meth:`bind` points the meter at grip strength's live load instead)."""
        self.holding = np.zeros(k, dtype=bool)
        self.bound_n = np.full(k, np.inf)
        """Each effector's bound now (N): a holding hand's hold's pull, a holding foot's :data:`FOOT_BOUND_BW`."""
        self.peak_n = np.zeros(k)
        """Peak 20 ms mean of :math:`|F_e|` (N)."""
        self.peak_ratio = np.zeros(k)
        """Largest 20 ms mean of :math:`|F_e|` over the effector's bound in that window."""
        self._buffer = np.zeros(self.CAPACITY)
        self._buffer_effector = np.zeros(self.CAPACITY, dtype=np.int32)
        self._chunks: list[tuple[np.ndarray, np.ndarray]] = []
        w = GripWindowsState()
        w.neff, w.window, w.capacity = k, n, self.CAPACITY
        for field, arr in (
            ("grip_n", self.grip_n),
            ("holding", self.holding),
            ("bound_n", self.bound_n),
            ("ring", self._ring),
            ("ring_bound", self._ring_bound),
            ("held_ticks", self._held_ticks),
            ("peak_n", self.peak_n),
            ("peak_ratio", self.peak_ratio),
            ("means", self._buffer),
            ("mean_effector", self._buffer_effector),
        ):
            setattr(w, field, ptr(arr))
        self._w = w
        self._ref = ctypes.byref(w)
        self._update = library().wc_grip_windows_update

    @property
    def address(self) -> int:
        """The address of the C struct, for the stepping loop (:mod:`wallclimb.simulation.stepping`)."""
        return ctypes.addressof(self._w)

    def bind(self, grip_n: np.ndarray, holding: np.ndarray) -> None:
        """Rate the live arrays ``grip_n`` (k, 3) and ``holding`` (k,): grip strength's load, the controller's grips."""
        for a in (grip_n, holding):
            if not a.flags.c_contiguous:
                raise ValueError("the grip windows' arrays must be C-contiguous")
        self.grip_n, self.holding = grip_n, holding
        self._w.grip_n, self._w.holding = ptr(grip_n), ptr(holding)

    def tick(self) -> None:
        """One control tick of the bound arrays (``wc_grip_windows_update``)."""
        self._update(self._ref)
        self.drain()

    def update(self, grip_n: np.ndarray, holding: np.ndarray, bound_n: np.ndarray) -> None:
        """One control tick: ``grip_n`` (k, 3) grip forces, ``holding`` (k,), ``bound_n`` (k,) each bound (N)."""
        self.grip_n[:] = grip_n
        self.holding[:] = holding
        self.bound_n[:] = bound_n
        self.tick()

    def drain(self) -> None:
        """Take the window means the C meter has gathered (for the percentiles)."""
        n = self._w.nmeans
        if n:
            self._chunks.append((self._buffer_effector[:n].copy(), self._buffer[:n].copy()))
            self._w.nmeans = 0

    def means_n(self, k: int) -> np.ndarray:
        """Every 20 ms mean of effector ``k`` so far, in order (N)."""
        self.drain()
        parts = [values[effector == k] for effector, values in self._chunks]
        return np.concatenate(parts) if parts else np.zeros(0)

    def summary(self) -> dict[str, Any]:
        """``summary.json`` keys: per effector the 20 ms peak and 99th percentile (bw), the peak over its bound."""
        w = self._weight_n
        means = [self.means_n(k) for k in range(len(self.names))]
        p99 = [float(np.percentile(m, 99.0)) / w if m.size else 0.0 for m in means]
        return {
            "grip_force_peak_20ms_bw": dict(zip(self.names, (float(v) / w for v in self.peak_n), strict=True)),
            "grip_force_p99_bw": dict(zip(self.names, p99, strict=True)),
            "grip_force_peak_20ms_over_bound": dict(zip(self.names, map(float, self.peak_ratio), strict=True)),
        }
