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

import ctypes

import mujoco
import numpy as np

from wallclimb.control.kernel import MAX_EFFECTORS, GripMeterState, library
from wallclimb.model.climber import GRAVITY_MPS2, ClimberModel

AVERAGE_WINDOW_S = 0.5
"""Length of the moving average of :attr:`GripForceMeter.peak_average_bw`."""


class GripForceMeter:
    """Peak grip force per effector, and peak of its moving average, in body weights.

    Per tick one call into the C hot path (``wc_grip_meter_update``) sums the equality rows per
    effector (the equality of each three-row block from MuJoCo's ``efc_id``) and keeps the peaks and the
    moving sum's ring buffer.
    """

    def __init__(self, climber: ClimberModel, data: mujoco.MjData, control_dt_s: float) -> None:
        m = climber.model
        self._data = data
        self.names = [e.name for e in climber.effectors]
        k = len(self.names)
        if k > MAX_EFFECTORS:
            raise ValueError(f"{k} effectors exceed the grip-force meter's buffer of {MAX_EFFECTORS}")
        self._eq_effector = np.full(m.neq, -1, dtype=np.int32)
        for i, e in enumerate(climber.effectors):
            self._eq_effector[list(e.grip_eqs)] = i
            if m.eq_type[e.grip_eq] != mujoco.mjtEq.mjEQ_CONNECT:
                raise ValueError(f"grip equality of {e.name} is not a connect constraint")
        if (m.eq_type != mujoco.mjtEq.mjEQ_CONNECT).any():
            raise ValueError("every equality of the model must be a grip's connect constraint (three rows each)")
        self._weight_n = climber.total_mass_kg * GRAVITY_MPS2
        self._window = max(1, round(AVERAGE_WINDOW_S / control_dt_s))
        self._ring = np.zeros((self._window, k))
        self._sum = np.zeros(k)
        self.peak_n = np.zeros(k)
        """Peak :math:`|F_e|` so far (N)."""
        self.peak_average_n = np.zeros(k)
        """Peak of the 0.5 s moving average of :math:`|F_e|` so far (N)."""
        g = GripMeterState()
        g.neff, g.window = k, self._window
        g.eq_effector = self._eq_effector.ctypes.data
        g.ring, g.sum = self._ring.ctypes.data, self._sum.ctypes.data
        g.peak, g.peak_average = self.peak_n.ctypes.data, self.peak_average_n.ctypes.data
        self._g = g
        self._ref = ctypes.byref(g)
        self._fn = library().wc_grip_meter_update

    @property
    def address(self) -> int:
        """The address of the C struct, for the stepping loop (:mod:`wallclimb.simulation.stepping`)."""
        return ctypes.addressof(self._g)

    def update(self) -> None:
        """Read this tick's grip forces (call once per control tick, after the step; ``wc_grip_meter_update``)."""
        self._fn(self._ref, self._data._address)

    def peak_bw(self) -> dict[str, float]:
        """``{effector: peak |F_e| / (M g)}``."""
        return {n: v / self._weight_n for n, v in zip(self.names, self.peak_n.tolist(), strict=True)}

    def peak_average_bw(self) -> dict[str, float]:
        """``{effector: peak 0.5 s average of |F_e| / (M g)}`` (0 for a run shorter than 0.5 s)."""
        return {n: v / self._weight_n for n, v in zip(self.names, self.peak_average_n.tolist(), strict=True)}
