"""Effort of a run: how hard the joints work relative to their strength, and the work they do.

Per control tick :math:`t` (period :math:`\\Delta t`), with :math:`\\tau_j` the actuator force of DOF
:math:`j` (``data.actuator_force``), :math:`\\bar\\tau_j` its strength limit and :math:`\\dot q_j` its
velocity along the actuator's axis (``data.actuator_velocity``):

.. math::

    \\text{effort} = \\frac{1}{T} \\sum_t \\sqrt{\\frac{1}{26} \\sum_j \\Big(\\frac{\\tau_j}{\\bar\\tau_j}\\Big)^2},
    \\qquad
    W^+ = \\sum_t \\sum_j \\max(0, \\tau_j \\dot q_j)\\, \\Delta t,
    \\qquad
    \\text{work\\_per\\_potential} = \\frac{W^+}{M g\\, \\Delta h}

(:math:`T` ticks; :math:`\\Delta h` the height the centre of mass gained). A work ratio of 1 would
mean every joule of positive joint work went into lifting the body; the ratio is undefined (None)
when the run gained no height. MuJoCo evaluates a step's actuator force and velocity at the state
the step starts from, so both are taken from the same instant.

:class:`EffortMeter` accumulates in C (``wc_effort_update`` in ``control/_hotpath.c``, one call per
tick); ``tests/oracles/effort.py`` is the numpy version it is tested against.
"""

from __future__ import annotations

import ctypes

import mujoco
import numpy as np

from wallclimb.control.kernel import EffortState, library
from wallclimb.model.climber import GRAVITY_MPS2, ClimberModel


class EffortMeter:
    """Accumulates the time-averaged RMS of torque / limit and the positive joint work, in C."""

    def __init__(self, climber: ClimberModel, data: mujoco.MjData, control_dt_s: float) -> None:
        self._inv_limit = np.ascontiguousarray(1.0 / climber.model.actuator_forcerange[:, 1])
        self._weight_n = climber.total_mass_kg * GRAVITY_MPS2
        self._data = data  # keeps the live arrays the C side reads alive
        s = EffortState()
        s.nu = climber.nu
        s.force = data.actuator_force.ctypes.data
        s.velocity = data.actuator_velocity.ctypes.data
        s.inv_limit = self._inv_limit.ctypes.data
        s.dt = control_dt_s
        self._state = s
        self._ref = ctypes.byref(s)
        self._fn = library().wc_effort_update

    @property
    def address(self) -> int:
        """The address of the C struct, for the stepping loop (:mod:`wallclimb.simulation.stepping`)."""
        return ctypes.addressof(self._state)

    def update(self) -> None:
        """Read this tick's torques and joint velocities (of the ``data`` given at construction)."""
        self._fn(self._ref)

    @property
    def ticks(self) -> int:
        """Ticks read so far."""
        return int(self._state.ticks)

    @property
    def positive_work_j(self) -> float:
        """:math:`W^+`, J."""
        return float(self._state.work)

    @property
    def effort(self) -> float:
        """Time-averaged RMS over the joints of torque / strength limit (0 to 1)."""
        return float(self._state.rms_sum) / max(self.ticks, 1)

    def work_per_potential(self, height_gain_m: float) -> float | None:
        """:math:`W^+ / (M g \\Delta h)`, or None when the body gained no height."""
        if height_gain_m <= 1e-6:
            return None
        return self.positive_work_j / (self._weight_n * height_gain_m)
