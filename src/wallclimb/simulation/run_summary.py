"""A run's figures and file metadata: the content of ``summary.json`` and of ``trajectory.npz``'s header.

Everything here reads a finished (or paused) run and computes nothing per step. The run is seen
through :class:`RunState`, which :class:`~wallclimb.simulation.simulator.ClimbSimulation` satisfies,
so this module does not import the simulator. Derived figures:

* ``climb_rate_mps = height_gain_m / duration_s`` (0 for an empty run);
* ``peak_torque_fraction = max_i peak_i / limit_i`` over the 26 joints;
* ``joints_at_limit = #{i : peak_i >= 0.999 limit_i}``;
* ``real_time_factor = duration_s / wall_time_s`` (wall time floored at 1 ns).
"""

from __future__ import annotations

import dataclasses
from typing import Any, Protocol

import mujoco
import numpy as np

from wallclimb import __version__
from wallclimb.control.controller import ClimbController
from wallclimb.control.grip_strength import GripStrength
from wallclimb.control.holds import RouteHolds
from wallclimb.model.skeleton import HINGES
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.effort import EffortMeter
from wallclimb.simulation.grip_forces import GripForceMeter
from wallclimb.simulation.metrics import ClimbMetrics
from wallclimb.simulation.recorder import FORMAT_VERSION


class RunState(Protocol):
    """What the summary reads of a run (the attributes of ``ClimbSimulation`` of the same names)."""

    @property
    def config(self) -> SimulationConfig: ...
    @property
    def strategy_source(self) -> str: ...
    @property
    def model(self) -> mujoco.MjModel: ...
    @property
    def controller(self) -> ClimbController: ...
    @property
    def route_holds(self) -> RouteHolds | None: ...
    @property
    def grip_strength(self) -> GripStrength | None: ...
    @property
    def metrics(self) -> ClimbMetrics: ...
    @property
    def effort(self) -> EffortMeter: ...
    @property
    def grip_meter(self) -> GripForceMeter: ...
    @property
    def time_s(self) -> float: ...
    @property
    def wall_time_s(self) -> float: ...
    @property
    def topped_out(self) -> bool: ...
    @property
    def interrupted(self) -> bool: ...
    @property
    def diverged(self) -> bool: ...


def run_summary(run: RunState) -> dict[str, Any]:
    """The run's numbers (the content of ``summary.json``)."""
    cfg = run.config
    m = run.metrics
    c = run.controller
    t = run.time_s
    limits = run.model.actuator_forcerange[:, 1]
    names = [h.name for h in HINGES]
    wall = max(run.wall_time_s, 1e-9)
    max_reach = max(max(f.longest_reach_s, f.current_reach_s(t)) for f in c.fsms)
    return {
        "strategy": cfg.strategy.name,
        "duration_s": t,
        "requested_duration_s": cfg.duration_s,
        "timestep_s": cfg.timestep_s,
        "control_rate_hz": cfg.effective_control_rate_hz,
        "height_m": cfg.body.height_m,
        "mass_kg": cfg.body.mass_kg,
        "wall_height_m": cfg.effective_wall.height_m,
        "start_com_height_m": m.start_com_z,
        "height_gain_m": m.height_gain_m,
        "max_height_gain_m": m.max_height_gain_m,
        "climb_rate_mps": m.height_gain_m / t if t > 0 else 0.0,
        "fell": m.fell,
        "fall_time_s": m.fall_time_s,
        "topped_out": run.topped_out,
        "swings": {f.name: f.swings for f in c.fsms},
        "give_ups": {f.name: f.give_ups for f in c.fsms},
        "max_reach_time_s": max_reach,
        "max_wall_penetration_m": m.max_wall_penetration_m,
        "max_torso_yaw_deg": m.max_torso_yaw_deg,
        "max_torso_roll_deg": m.max_torso_roll_deg,
        "peak_torque_nm": dict(zip(names, map(float, m.peak_torque), strict=True)),
        "torque_limit_nm": dict(zip(names, map(float, limits), strict=True)),
        "peak_torque_fraction": float(np.max(m.peak_torque / limits)),
        "torque_saturated_fraction": dict(zip(names, map(float, m.saturated_fraction), strict=True)),
        "joints_at_limit": int(np.sum(m.peak_torque >= 0.999 * limits)),
        "grip_distribution": c.support.gains.distribution,
        "controller": c.config.name,
        "controller_config": dataclasses.asdict(c.config),
        "effort": run.effort.effort,
        "work_per_potential": run.effort.work_per_potential(m.height_gain_m),
        "peak_grip_force_bw": run.grip_meter.peak_bw(),
        "peak_grip_force_0p5s_bw": run.grip_meter.peak_average_bw(),
        "wall_time_s": run.wall_time_s,
        "real_time_factor": t / wall,
        "interrupted": run.interrupted,
        "diverged": run.diverged,
    } | _mode_summary(run, t)


def _mode_summary(run: RunState, t_s: float) -> dict[str, Any]:
    """Route mode's figures, or the free wall's (with the grip-strength figures when grips have one)."""
    grips = {} if run.grip_strength is None else run.grip_strength.summary()
    if run.route_holds is not None:
        return grips | run.route_holds.summary(t_s)
    return {"route": None, "wall_angle_deg": 0.0} | grips


def run_metadata(run: RunState, summary: dict[str, Any]) -> dict[str, Any]:
    """Everything needed to rebuild the scene and interpret the trajectory file."""
    cfg = run.config
    return {
        "format_version": FORMAT_VERSION,
        "wallclimb_version": __version__,
        "mujoco_version": mujoco.__version__,
        "strategy": cfg.strategy.name,
        "strategy_source": run.strategy_source,
        "height_m": cfg.body.height_m,
        "mass_kg": cfg.body.mass_kg,
        "wall_height_m": cfg.effective_wall.height_m,
        "wall_angle_deg": cfg.effective_wall_angle_deg,
        "route": None if cfg.route is None else cfg.route.name,
        "controller": cfg.controller_config.name,
        "wall_width_m": cfg.wall.width_m,
        "wall_thickness_m": cfg.wall.thickness_m,
        "wall_friction": cfg.wall.friction,
        "timestep_s": cfg.timestep_s,
        "control_rate_hz": cfg.effective_control_rate_hz,
        "record_rate_hz": 1.0 / (cfg.ticks_per_record * cfg.control_dt_s),
        "summary": summary,
    }
