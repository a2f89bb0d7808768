"""Configuration of one climbing simulation, validated when built."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from wallclimb.climbing.strategy import Strategy
from wallclimb.control.config import DISTRIBUTIONS, ControllerConfig, controller_config
from wallclimb.errors import InvalidParameterError, RouteError
from wallclimb.model.anthropometry import BodyDimensions
from wallclimb.model.mjcf import WallSpec
from wallclimb.outputs.trajectory import MAX_TIME_S
from wallclimb.routes.route import WALL_ANGLE_RANGE_DEG, Route

PAPER_TIMESTEP_S = 1e-4
"""The paper's Bullet time step (Sec. VI); always available with ``--timestep 1e-4``."""
DEFAULT_TIMESTEP_S = 2e-3
"""Default physics step; docs/performance.md shows it climbs like the paper's step."""
MAX_TIMESTEP_S = 0.01
MIN_TIMESTEP_S = 1e-6
"""Smallest physics step: 100 times finer than the paper's 1e-4 s."""
DEFAULT_CONTROL_RATE_HZ = 1000.0
"""State machines, strategy and feed-forward torques run at this rate (PD runs every step)."""
MIN_CONTROL_RATE_HZ = 1e-3
"""Slowest control rate (one tick per 1000 s): slower rates give a control period that no run's
duration reaches, and a rate near 0 would make the physics steps per tick infinite."""
MAX_DURATION_S = MAX_TIME_S
"""Longest run: a day of simulated time, the most a trajectory file holds."""
MAX_PHYSICS_STEPS = 1_000_000_000
"""Most physics steps one run may ask for (``duration_s / timestep_s``): a day at the paper's 1e-4 s step
is 8.64e8, so every run that finishes within days fits, and a typo such as ``--timestep 1e-9`` with a
minute's duration is refused instead of running for years."""


def _positive(name: str, value: float, unit: str, upper: float | None = None) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
        raise InvalidParameterError(f"{name}={value!r} must be a finite number > 0 {unit}")
    if upper is not None and value > upper:
        raise InvalidParameterError(f"{name}={value!r} must be at most {upper:g} {unit}")


@dataclass(frozen=True)
class SimulationConfig:
    """Everything one run depends on. Two equal configs give bit-identical trajectories."""

    strategy: Strategy
    """The climbing strategy (rules, timings, pose overrides)."""
    duration_s: float = 60.0
    """Simulated time to run, unless the climber falls or tops out first."""
    timestep_s: float = DEFAULT_TIMESTEP_S
    """Physics step, 0 < dt <= 0.01 s."""
    control_rate_hz: float = DEFAULT_CONTROL_RATE_HZ
    """Rate of the controller (rounded to a whole number of physics steps, at most one per step)."""
    body: BodyDimensions = field(default_factory=BodyDimensions)
    """Climber height and mass."""
    wall: WallSpec = field(default_factory=WallSpec)
    """The wall."""
    record_rate_hz: float = 100.0
    """Rate of the trajectory samples."""
    fall_drop_m: float = 0.5
    """A fall: the centre of mass more than this below the highest it had reached."""
    stop_on_fall: bool = True
    """End the run when the climber falls."""
    top_margin_m: float = 0.6
    """Topped out: a hand grips within this distance of the wall's top edge (free wall)."""
    route: Route | None = None
    """A route of holds (route mode: target holds, capture radius, grip strength); ``None``: the free wall.
    The route's ``[wall] height_m`` applies unless ``wall`` is given (differs from the default)."""
    wall_angle_deg: float | None = None
    """Wall tilt about its bottom edge (> 0 overhanging); ``None``: the route's, or 0."""
    grip_limits: bool = False
    """Grip strength on the free wall (hands as on jugs, feet one-sided); always on in route mode."""
    grip_distribution: str | None = None
    """How the holding grips share the body's load (``control/support.py``): ``"effort"`` (the grip
    forces that need the least joint torque relative to strength, with compliant Holding and the
    strategy's ``swing_ramp``; docs/effort.md) or ``"least-norm"`` (the weighted least-norm split,
    the paper's springs and step). ``None``: each mode's own, effort on the free wall, least-norm on
    a route (docs/routes.md)."""

    controller: ControllerConfig | str = "default"
    """The controller's tuning: a :class:`~wallclimb.control.config.ControllerConfig` or a preset name
    (``"default"``: effort-shaped, ``"paper"``: the paper's laws; ``control/config.py``). Stored as the
    configuration itself."""

    @property
    def effective_wall(self) -> WallSpec:
        """The wall the run uses: a route's height when ``wall`` was left at its default, and the angle."""
        wall = self.wall
        if self.route is not None and self.route.wall_height_m is not None and wall == WallSpec():
            wall = WallSpec(height_m=self.route.wall_height_m)
        angle = self.effective_wall_angle_deg
        return wall if angle == wall.angle_deg else replace(wall, angle_deg=angle)

    @property
    def effective_wall_angle_deg(self) -> float:
        """The wall angle the run uses."""
        if self.wall_angle_deg is not None:
            return float(self.wall_angle_deg)
        if self.route is not None and self.route.angle_deg is not None:
            return float(self.route.angle_deg)
        return float(self.wall.angle_deg)

    def __post_init__(self) -> None:
        object.__setattr__(self, "controller", controller_config(self.controller))
        _positive("duration_s", self.duration_s, "s", MAX_DURATION_S)
        _positive("timestep_s", self.timestep_s, "s", MAX_TIMESTEP_S)
        if self.timestep_s < MIN_TIMESTEP_S:
            raise InvalidParameterError(f"timestep_s={self.timestep_s!r} must be at least {MIN_TIMESTEP_S:g} s")
        if self.duration_s / self.timestep_s > MAX_PHYSICS_STEPS:
            raise InvalidParameterError(
                f"duration_s / timestep_s = {self.duration_s:g} / {self.timestep_s:g} asks for "
                f"{self.duration_s / self.timestep_s:.3g} physics steps; allowed: at most {MAX_PHYSICS_STEPS:.0e} "
                "(a longer step or a shorter duration)"
            )
        _positive("control_rate_hz", self.control_rate_hz, "Hz", 1e5)
        if self.control_rate_hz < MIN_CONTROL_RATE_HZ:
            raise InvalidParameterError(
                f"control_rate_hz={self.control_rate_hz!r} must be at least {MIN_CONTROL_RATE_HZ:g} Hz"
            )
        _positive("record_rate_hz", self.record_rate_hz, "Hz", 1e4)
        _positive("fall_drop_m", self.fall_drop_m, "m")
        _positive("top_margin_m", self.top_margin_m, "m")
        a = self.wall_angle_deg
        if a is not None and (
            isinstance(a, bool)
            or not isinstance(a, (int, float))
            or not WALL_ANGLE_RANGE_DEG[0] <= a <= WALL_ANGLE_RANGE_DEG[1]
        ):
            raise InvalidParameterError(
                f"wall_angle_deg={a!r} must be a number from {WALL_ANGLE_RANGE_DEG[0]:g} to "
                f"{WALL_ANGLE_RANGE_DEG[1]:g} degrees"
            )
        if self.grip_distribution is not None:
            self._check_distribution()
        if self.route is not None:
            self._check_route_on_wall()
        if self.effective_wall_angle_deg != 0.0 and self.route is None:
            raise InvalidParameterError(
                f"wall_angle_deg={self.effective_wall_angle_deg:g}: a tilted wall needs a route (--route); "
                "the paper's free wall is vertical"
            )

    def _check_route_on_wall(self) -> None:
        """Every hold lies on the wall's face: a hold above the top (``--wall-height-m``) cannot be climbed."""
        assert self.route is not None
        top = self.effective_wall.height_m
        for i, hold in enumerate(self.route.holds):
            if hold.z_m > top:
                raise RouteError(
                    f"route {self.route.name!r}: hold[{i}] ({hold.id!r}) at z = {hold.z_m:g} m is above the top of "
                    f"the {top:g} m wall (--wall-height-m); allowed: holds at z <= the wall's height (a higher wall, "
                    "or the route's own [wall] height_m)"
                )

    def _check_distribution(self) -> None:

        if self.grip_distribution not in DISTRIBUTIONS:
            raise InvalidParameterError(
                f"grip_distribution={self.grip_distribution!r}; allowed: {', '.join(DISTRIBUTIONS)} (or None)"
            )

    @property
    def controller_config(self) -> ControllerConfig:
        """:attr:`controller` as a :class:`~wallclimb.control.config.ControllerConfig`."""
        return controller_config(self.controller)

    @property
    def substeps(self) -> int:
        """Physics steps per control tick."""
        return max(1, round(1.0 / (self.control_rate_hz * self.timestep_s)))

    @property
    def control_dt_s(self) -> float:
        """Actual control period."""
        return self.substeps * self.timestep_s

    @property
    def effective_control_rate_hz(self) -> float:
        """Actual control rate after rounding to whole physics steps."""
        return 1.0 / self.control_dt_s

    @property
    def ticks_per_record(self) -> int:
        """Control ticks between two trajectory samples."""
        return max(1, round(1.0 / (self.record_rate_hz * self.control_dt_s)))
