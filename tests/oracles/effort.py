"""The effort meter in numpy: the oracle of the kernel's ``wc_effort_update``."""

from __future__ import annotations

import mujoco
import numpy as np

from wallclimb.model.climber import GRAVITY_MPS2, ClimberModel


class EffortReference:
    """The numpy version of :class:`~wallclimb.simulation.effort.EffortMeter`."""

    def __init__(self, climber: ClimberModel, control_dt_s: float) -> None:
        self._inv_limit = 1.0 / climber.model.actuator_forcerange[:, 1]
        self._nu = climber.nu
        self._dt = control_dt_s
        self._weight_n = climber.total_mass_kg * GRAVITY_MPS2
        self._ratio = np.zeros(climber.nu)
        self._power = np.zeros(climber.nu)
        self.ticks = 0
        self.rms_sum = 0.0
        self.positive_work_j = 0.0

    def update(self, data: mujoco.MjData) -> None:
        """Read one control tick's torques and joint velocities."""
        r = np.multiply(data.actuator_force, self._inv_limit, out=self._ratio)
        self.rms_sum += float(np.sqrt(np.dot(r, r) / self._nu))
        p = np.multiply(data.actuator_force, data.actuator_velocity, out=self._power)
        np.maximum(p, 0.0, out=p)
        self.positive_work_j += float(p.sum()) * self._dt
        self.ticks += 1

    @property
    def effort(self) -> float:
        """Time-averaged RMS over the joints of torque / strength limit (0 to 1)."""
        return self.rms_sum / max(self.ticks, 1)

    def work_per_potential(self, height_gain_m: float) -> float | None:
        """:math:`W^+ / (M g \\Delta h)`, or None when the body gained no height."""
        if height_gain_m <= 1e-6:
            return None
        return self.positive_work_j / (self._weight_n * height_gain_m)
