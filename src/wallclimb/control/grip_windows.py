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

from typing import Any

import numpy as np

WINDOW_S = 0.02
"""Length of the sliding window the grip force is averaged over."""
FOOT_BOUND_BW = 2.0
"""What a foot's push may reach, in body weights (a person's leg press on one foot)."""
HAND_BOUND_FACTOR = 1.2
"""A hand's 20 ms grip force may reach this multiple of its hold's pull limit."""


class GripForceWindows:
    """Sliding 20 ms means of each effector's grip force (see the module docstring)."""

    def __init__(self, names: list[str], weight_n: float, control_dt_s: float) -> None:
        self.names = names
        self._weight_n = weight_n
        k = len(names)
        self._n = max(1, round(WINDOW_S / control_dt_s))
        self._ring = np.zeros((self._n, k))
        self._bound = np.full((self._n, k), np.inf)
        self._held_ticks = np.zeros(k, dtype=np.int64)
        self._at = 0
        self._means: list[list[float]] = [[] for _ in range(k)]
        self.peak_n = np.zeros(k)
        """Peak 20 ms mean of :math:`|F_e|` (N)."""
        self.peak_ratio = np.zeros(k)
        """Largest 20 ms mean of :math:`|F_e|` over the effector's bound in that window."""

    def update(self, grip_n: np.ndarray, holding: np.ndarray, bound_n: np.ndarray) -> None:
        """One control tick: ``grip_n`` (k, 3) grip forces, ``holding`` (k,), ``bound_n`` (k,) each bound (N)."""
        mag = np.sqrt((grip_n * grip_n).sum(axis=1))
        self._ring[self._at] = np.where(holding, mag, 0.0)
        self._bound[self._at] = bound_n
        self._at = (self._at + 1) % self._n
        self._held_ticks = np.where(holding, self._held_ticks + 1, 0)
        full = np.flatnonzero(self._held_ticks >= self._n)
        if full.size == 0:
            return
        mean = self._ring[:, full].mean(axis=0)
        bound = self._bound[:, full].min(axis=0)
        ratio = np.divide(mean, bound, out=np.zeros_like(mean), where=bound > 0.0)  # a hold of no strength: not rated
        for col, k in enumerate(full.tolist()):
            self._means[k].append(float(mean[col]))
        self.peak_n[full] = np.maximum(self.peak_n[full], mean)
        self.peak_ratio[full] = np.maximum(self.peak_ratio[full], ratio)

    def summary(self) -> dict[str, Any]:
        """``summary.json`` keys: per effector the 20 ms peak and 99th percentile (bw), the peak over its bound."""
        w = self._weight_n
        p99 = [float(np.percentile(m, 99.0)) / w if m else 0.0 for m in self._means]
        return {
            "grip_force_peak_20ms_bw": dict(zip(self.names, (float(v) / w for v in self.peak_n), strict=True)),
            "grip_force_p99_bw": dict(zip(self.names, p99, strict=True)),
            "grip_force_peak_20ms_over_bound": dict(zip(self.names, map(float, self.peak_ratio), strict=True)),
        }
