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

import mujoco
import numpy as np

from wallclimb.model.climber import GRAVITY_MPS2, ClimberModel

AVERAGE_WINDOW_S = 0.5
"""Length of the moving average of :attr:`GripForceMeter.peak_average_bw`."""


def grip_forces(model: mujoco.MjModel, data: mujoco.MjData, eq_effector: np.ndarray, n_effectors: int) -> np.ndarray:
    """World-frame force (N) of every effector's grip constraints on it, shape ``(n_effectors, 3)``.

    Args:
        model: The compiled scene (unused but for symmetry with MuJoCo's API).
        data: Its data after a step (``efc_force`` of the last solve).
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
    """Peak grip force per effector, and peak of its moving average, in body weights."""

    def __init__(self, climber: ClimberModel, control_dt_s: float) -> None:
        m = climber.model
        self._model = m
        self.names = [e.name for e in climber.effectors]
        k = len(self.names)
        self._eq_effector = np.full(m.neq, -1, dtype=np.int64)
        for i, e in enumerate(climber.effectors):
            self._eq_effector[list(e.grip_eqs)] = i
            if m.eq_type[e.grip_eq] != mujoco.mjtEq.mjEQ_CONNECT:
                raise ValueError(f"grip equality of {e.name} is not a connect constraint")
        self._weight_n = climber.total_mass_kg * GRAVITY_MPS2
        self._window = max(1, round(AVERAGE_WINDOW_S / control_dt_s))
        self._ring = np.zeros((self._window, k))
        self._sum = np.zeros(k)
        self._slot = 0
        self._ticks = 0
        self.force = np.zeros((k, 3))
        """This tick's grip force of each effector (N, world frame)."""
        self.peak_n = np.zeros(k)
        self.peak_average_n = np.zeros(k)

    def update(self, data: mujoco.MjData) -> None:
        """Read this tick's grip forces (call once per control tick, after the step)."""
        self.force = grip_forces(self._model, data, self._eq_effector, len(self.names))
        mag = np.sqrt((self.force * self.force).sum(axis=1))
        np.maximum(self.peak_n, mag, out=self.peak_n)
        slot = self._slot
        self._sum += mag - self._ring[slot]
        self._ring[slot] = mag
        self._slot = (slot + 1) % self._window
        self._ticks += 1
        if self._ticks >= self._window:  # a full 0.5 s window
            np.maximum(self.peak_average_n, self._sum / self._window, out=self.peak_average_n)

    def peak_bw(self) -> dict[str, float]:
        """``{effector: peak |F_e| / (M g)}``."""
        return {n: float(v / self._weight_n) for n, v in zip(self.names, self.peak_n, strict=True)}

    def peak_average_bw(self) -> dict[str, float]:
        """``{effector: peak 0.5 s average of |F_e| / (M g)}`` (0 for a run shorter than 0.5 s)."""
        return {n: float(v / self._weight_n) for n, v in zip(self.names, self.peak_average_n, strict=True)}
