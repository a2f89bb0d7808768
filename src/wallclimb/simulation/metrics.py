"""Per-tick measurements of a run: height, falls, penetration, torso attitude, torques, grip forces.

A hand's grip force is the force of its ``connect`` equality constraint (MuJoCo's ``efc_force`` rows
of that constraint: the wall's reaction at the grip, three components in the world frame), reported
as a multiple of the body weight :math:`m g`.
"""

from __future__ import annotations

import ctypes

import mujoco
import numpy as np

from wallclimb.control.kernel import MetricsState, library, ptr
from wallclimb.model.climber import ClimberModel

_EQUALITY = int(mujoco.mjtConstraint.mjCNSTR_EQUALITY)


class ClimbMetrics:
    """Accumulates the numbers that ``summary.json`` reports."""

    def __init__(self, climber: ClimberModel, data: mujoco.MjData, fall_drop_m: float) -> None:
        self._c = climber
        self._fall_drop_m = fall_drop_m
        self.start_com_z = float(data.subtree_com[climber.root_body][2])
        self.peak_torque = np.zeros(climber.nu)
        self._com = data.subtree_com[climber.root_body]  # live view
        self._saturation_nm = np.ascontiguousarray(0.999 * climber.model.actuator_forcerange[:, 1])
        self.saturated_samples = np.zeros(climber.nu, dtype=np.dtype("l"))
        """Per joint, the samples at which its torque was at the strength limit."""
        self.body_weight_n = float(np.sum(climber.model.body_mass) * -climber.model.opt.gravity[2])
        s = MetricsState()
        s.nu = climber.nu
        s.com, s.actuator_force, s.peak_torque = ptr(self._com), ptr(data.actuator_force), ptr(self.peak_torque)
        s.fall_drop_m = fall_drop_m
        s.com_z = s.max_com_z = self.start_com_z
        s.saturation, s.saturated_samples = ptr(self._saturation_nm), ptr(self.saturated_samples)
        s.wall_geom, s.torso_body = climber.wall_geom, climber.torso_body
        self._s = s
        self._ref = ctypes.byref(s)
        self._fn = library().wc_metrics_update
        self._sample = library().wc_metrics_sample

    @property
    def address(self) -> int:
        """The address of the C struct (``wc_metrics*``), for the stepping loop."""
        return ctypes.addressof(self._s)

    def update(self, data: mujoco.MjData) -> None:
        """Read one tick's state: height, fall, peak torques (every control tick; ``wc_metrics_update`` in C)."""
        self._fn(self._ref, data.time)

    @property
    def com_z(self) -> float:
        """The centre of mass height at the last tick (m)."""
        return float(self._s.com_z)

    @property
    def max_com_z(self) -> float:
        """The highest centre of mass so far (m)."""
        return float(self._s.max_com_z)

    @property
    def fell(self) -> bool:
        """Whether the centre of mass has dropped more than the fall distance below its highest."""
        return bool(self._s.fell)

    @property
    def fall_time_s(self) -> float | None:
        """When the fall was seen (``None``: no fall)."""
        return float(self._s.fall_time_s) if self._s.fell else None

    def sample(self, data: mujoco.MjData) -> None:
        """Wall penetration, torso attitude, torque saturation (at the recording rate; ``wc_metrics_sample`` in C)."""
        self._sample(self._ref, data._address)

    @property
    def samples(self) -> int:
        """Samples taken so far."""
        return int(self._s.samples)

    @property
    def max_wall_penetration_m(self) -> float:
        """Deepest contact of any geom with the wall so far (m; 0: none below the face)."""
        return float(self._s.max_wall_penetration_m)

    @property
    def max_torso_yaw_deg(self) -> float:
        """Largest angle of the torso's forward axis away from the wall's normal so far (deg)."""
        return float(self._s.max_torso_yaw_deg)

    @property
    def max_torso_roll_deg(self) -> float:
        """Largest tilt of the torso's lateral axis out of the horizontal so far (deg)."""
        return float(self._s.max_torso_roll_deg)

    @property
    def saturated_fraction(self) -> np.ndarray:
        """Per joint, the fraction of samples at which its torque was at the strength limit."""
        return self.saturated_samples / max(self.samples, 1)

    @property
    def height_gain_m(self) -> float:
        """Whole-body COM height now minus at the start."""
        return self.com_z - self.start_com_z

    @property
    def max_height_gain_m(self) -> float:
        """Highest COM height reached minus the start."""
        return self.max_com_z - self.start_com_z
