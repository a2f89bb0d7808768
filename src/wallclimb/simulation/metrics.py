"""Per-tick measurements of a run: height, falls, penetration, torso attitude, torques, grip forces.

A hand's grip force is the force of its ``connect`` equality constraint (MuJoCo's ``efc_force`` rows
of that constraint: the wall's reaction at the grip, three components in the world frame), reported
as a multiple of the body weight :math:`m g`.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from wallclimb.model.climber import ClimberModel

_EQUALITY = int(mujoco.mjtConstraint.mjCNSTR_EQUALITY)


class ClimbMetrics:
    """Accumulates the numbers that ``summary.json`` reports."""

    def __init__(self, climber: ClimberModel, data: mujoco.MjData, fall_drop_m: float) -> None:
        self._c = climber
        self._fall_drop_m = fall_drop_m
        self.start_com_z = float(data.subtree_com[climber.root_body][2])
        self.max_com_z = self.start_com_z
        self.com_z = self.start_com_z
        self.fell = False
        self.fall_time_s: float | None = None
        self.max_wall_penetration_m = 0.0
        self.max_torso_yaw_deg = 0.0
        self.max_torso_roll_deg = 0.0
        self.peak_torque = np.zeros(climber.nu)
        self._wall = climber.wall_geom
        self._com = data.subtree_com[climber.root_body]  # live view
        self._abs_force = np.zeros(climber.nu)
        self._saturation_nm = 0.999 * climber.model.actuator_forcerange[:, 1]
        self.samples = 0
        self.saturated_samples = np.zeros(climber.nu, dtype=np.int64)
        self.body_weight_n = float(np.sum(climber.model.body_mass) * -climber.model.opt.gravity[2])

    def update(self, data: mujoco.MjData) -> None:
        """Read one tick's state: height, fall, peak torques (every control tick)."""
        z = float(self._com[2])
        self.com_z = z
        if z > self.max_com_z:
            self.max_com_z = z
        if not self.fell and z < self.max_com_z - self._fall_drop_m:
            self.fell = True
            self.fall_time_s = float(data.time)
        np.abs(data.actuator_force, out=self._abs_force)
        np.maximum(self.peak_torque, self._abs_force, out=self.peak_torque)

    def sample(self, data: mujoco.MjData) -> None:
        """Wall penetration, torso attitude, torque saturation (at the recording rate)."""
        c = self._c
        self.samples += 1
        self.saturated_samples += np.abs(data.actuator_force) >= self._saturation_nm
        if data.ncon:
            con = data.contact
            g = con.geom
            wall = (g[:, 0] == self._wall) | (g[:, 1] == self._wall)
            if wall.any():
                pen = -float(con.dist[wall].min())
                if pen > self.max_wall_penetration_m:
                    self.max_wall_penetration_m = pen
        R = data.xmat[c.torso_body]  # row-major 3x3: R[0], R[3], R[6] is the torso's x axis
        fx, fy = R[0], R[3]
        yaw = math.degrees(math.atan2(abs(fy), fx))  # forward axis turned away from +x (the wall)
        roll = math.degrees(math.asin(min(1.0, abs(R[7]))))  # lateral (y) axis tilted out of the horizontal
        if yaw > self.max_torso_yaw_deg:
            self.max_torso_yaw_deg = yaw
        if roll > self.max_torso_roll_deg:
            self.max_torso_roll_deg = roll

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
