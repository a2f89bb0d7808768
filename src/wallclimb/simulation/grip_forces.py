"""Grip forces: what the wall's holds exert on each end effector, from MuJoCo's constraint solver.

Each gripping point is a site-form ``connect`` equality (``control/grips.py``) between a site on the
effector and a world site. Its residual is :math:`r = p_{site} - p_{world}`, so its constraint
Jacobian is the effector site's translational Jacobian :math:`J_s` and MuJoCo's generalized
constraint force of its three rows is

.. math:: \\tau = J_s^T f, \\qquad f = \\text{efc\\_force}[\\text{rows}]

i.e. :math:`f` is the world-frame force the hold exerts on the effector at that point. An
effector's grip force is the vector sum over its gripping points (a hand has one, a foot two: toe
and heel), :math:`F_e = \\sum_k f_{e,k}`, and the figures reported are

.. math::

    \\text{peak\\_grip\\_force\\_bw}_e = \\max_t \\frac{|F_e(t)|}{M g}, \\qquad
    \\text{peak\\_grip\\_force\\_0p5s\\_bw}_e = \\max_t \\frac{1}{N M g}
    \\sum_{k=0}^{N-1} |F_e(t - k\\,\\Delta t)|

over the run's control ticks (:math:`\\Delta t` the control period, :math:`N = \\mathrm{round}(0.5\\,
\\mathrm{s} / \\Delta t)`; an effector that does not hold contributes 0 to the window). Equality rows
come first in MuJoCo's constraint arrays (``data.ne`` of them), three per active ``connect``.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from wallclimb.model.climber import GRAVITY_MPS2, ClimberModel

AVERAGE_WINDOW_S = 0.5
"""Length of the moving average of :attr:`GripForceMeter.peak_average_bw`."""


def grip_forces(data: mujoco.MjData, eq_effector: np.ndarray, n_effectors: int) -> np.ndarray:
    """World-frame force (N) of every effector's grip constraints on it, shape ``(n_effectors, 3)``.

    The reference decoding (row by row, through ``efc_id``) of what :class:`GripForceMeter` sums.

    Args:
        data: Data after a step (``efc_force`` of the last solve).
        eq_effector: Per equality id, the effector index it grips for, or -1.
        n_effectors: Number of effectors.
    """
    out = np.zeros((n_effectors, 3))
    ne = int(data.ne)
    if ne == 0:
        return out
    rows = data.efc_force[:ne].reshape(-1, 3)
    ids = data.efc_id[:ne:3]
    eff = eq_effector[ids]
    keep = eff >= 0
    np.add.at(out, eff[keep], rows[keep])
    return out


class GripForceMeter:
    """Peak grip force per effector, and peak of its moving average, in body weights.

    Per tick the equality rows are summed per effector by one small matrix product (cached per set
    of active grips, checked against ``efc_id``); the rest is plain floats for four effectors.
    """

    def __init__(self, climber: ClimberModel, data: mujoco.MjData, control_dt_s: float) -> None:
        m = climber.model
        self._data = data
        self._active = data.eq_active  # live view
        self.names = [e.name for e in climber.effectors]
        k = len(self.names)
        self._eq_effector = np.full(m.neq, -1, dtype=np.int64)
        for i, e in enumerate(climber.effectors):
            self._eq_effector[list(e.grip_eqs)] = i
            if m.eq_type[e.grip_eq] != mujoco.mjtEq.mjEQ_CONNECT:
                raise ValueError(f"grip equality of {e.name} is not a connect constraint")
        self._weight_n = climber.total_mass_kg * GRAVITY_MPS2
        self._window = max(1, round(AVERAGE_WINDOW_S / control_dt_s))
        self._ring = [[0.0] * k for _ in range(self._window)]
        self._sum = [0.0] * k
        self._slot = 0
        self._ticks = 0
        self._maps: dict[bytes, tuple[int, np.ndarray]] = {}
        self.peak_n = [0.0] * k
        self.peak_average_n = [0.0] * k

    def _map(self, key: bytes) -> tuple[int, np.ndarray]:
        """``ne`` and the (3 k, ne) matrix summing the equality rows into each effector's force."""
        d, ne, k = self._data, int(self._data.ne), len(self.names)
        if (
            ne != 3 * int(self._active.sum())
            or d.efc_type[:ne].tolist() != [int(mujoco.mjtConstraint.mjCNSTR_EQUALITY)] * ne
        ):
            raise ValueError("grip equality rows are not the first rows of the constraint arrays")
        out = np.zeros((3 * k, ne))
        for r, eq in enumerate(d.efc_id[:ne:3].tolist()):
            i = int(self._eq_effector[eq])
            if i >= 0:
                out[3 * i : 3 * i + 3, 3 * r : 3 * r + 3] = np.eye(3)
        self._maps[key] = (ne, out)
        return ne, out

    def update(self) -> None:
        """Read this tick's grip forces (call once per control tick, after the step)."""
        k = len(self.names)
        key = self._active.tobytes()
        cached = self._maps.get(key)
        ne, mat = self._map(key) if cached is None else cached
        if ne:
            f = (mat @ self._data.efc_force[:ne]).tolist()
            mags = [math.sqrt(f[3 * i] ** 2 + f[3 * i + 1] ** 2 + f[3 * i + 2] ** 2) for i in range(k)]
        else:
            mags = [0.0] * k
        old = self._ring[self._slot]
        self._ring[self._slot] = mags
        self._slot = (self._slot + 1) % self._window
        self._ticks += 1
        full = self._ticks >= self._window  # a whole 0.5 s window
        peak, peak_avg, total = self.peak_n, self.peak_average_n, self._sum
        for i in range(k):
            v = mags[i]
            if v > peak[i]:
                peak[i] = v
            total[i] += v - old[i]
            if full and total[i] > peak_avg[i] * self._window:
                peak_avg[i] = total[i] / self._window

    def peak_bw(self) -> dict[str, float]:
        """``{effector: peak |F_e| / (M g)}``."""
        return {n: v / self._weight_n for n, v in zip(self.names, self.peak_n, strict=True)}

    def peak_average_bw(self) -> dict[str, float]:
        """``{effector: peak 0.5 s average of |F_e| / (M g)}`` (0 for a run shorter than 0.5 s)."""
        return {n: v / self._weight_n for n, v in zip(self.names, self.peak_average_n, strict=True)}
