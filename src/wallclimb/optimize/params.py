"""A strategy's and its controller's numbers as a vector for an optimiser, and back: the one place that
maps the two.

Four groups of parameters (``--params``), each named by its key path:

- ``delays``: every rule's ``delay`` (``rule[i].delay``), 0 to 2 s;
- ``timings``: per effector ``give_up`` (0.3 to 3 s), ``move_after`` (0 to 2 s; only where the
  strategy sets one), ``move_limit`` (0.2 to 3 s), ``reach_tolerance`` (0.05 to 0.6 rad),
  ``move_ramp`` (0 to 1.5 s) and ``swing_ramp`` (0 to 1 s), written as ``[limb.<effector>]`` tables;
- ``poses``: the desired DOF angles of ``[pose.hands|feet.swing|hold]`` (both sides together), the
  start value +-30 degrees (and within +-360);
- ``controller``: the controller's effort-shaping values (``controller.<field>``, fields of
  :class:`~wallclimb.control.config.ControllerConfig`): ``release_ramp_s`` (0 to 0.5 s),
  ``moving_arm_spring``, ``hang_arm_spring`` and ``hang_trunk_spring`` (0.05 to 1, fractions of
  strength), ``hang_m`` (0 to 0.1 m) and ``touch_strength_share`` (0.5 to 1); only with a controller
  whose effort shaping is on (the free wall's effort split: with the paper's laws they act on
  nothing). ``hang_effort_weight`` is not searched: it weighs two terms over orders of magnitude, which
  a linear range does not search well. They are written to ``controller.toml``, not the strategy.

A range is widened to contain the start value. **Scaling**: the optimiser sees each parameter as

.. math:: x_i = (v_i - \\mathrm{low}_i) / (\\mathrm{high}_i - \\mathrm{low}_i) \\in [0, 1],

so that one step size suits seconds, radians and degrees alike (a CMA-ES step of 0.1 is a tenth of
every range). Going back, :math:`v_i = \\mathrm{low}_i + x_i (\\mathrm{high}_i - \\mathrm{low}_i)`,
clipped to the range and rounded to the parameter's quantum (1 ms, 1 mrad, 0.1 degree): the control
tick is 1 ms, so a finer value changes nothing, and the strategy written to ``best.toml`` is exactly
the one that was evaluated.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from wallclimb.climbing.poses import POSE_KINDS, chain_keys, resolve_poses
from wallclimb.climbing.strategy import Strategy
from wallclimb.control.config import PRESETS, ControllerConfig
from wallclimb.errors import InvalidParameterError
from wallclimb.model.skeleton import EFFECTORS

PARAM_GROUPS: tuple[str, ...] = ("delays", "timings", "poses", "controller")
DEFAULT_GROUPS: tuple[str, ...] = ("delays", "timings", "poses")
"""What ``wallclimb optimize`` searches unless ``--params`` says otherwise: the strategy's numbers. The
controller's are opt-in: measured on crosswise (budget 200, 30 s, seed 1), the strategy's 47
parameters found a strategy 1.14x as fast as the built-in over 60 s (seeds 1-4: 1.14-1.65x), those
and the controller's 6 together (53) one 1.10x as fast (docs/results.md)."""
DELAY_RANGE_S = (0.0, 2.0)
TIMING_RANGES: dict[str, tuple[float, float]] = {
    "give_up": (0.3, 3.0),
    "move_after": (0.0, 2.0),
    "move_limit": (0.2, 3.0),
    "reach_tolerance": (0.05, 0.6),
    "move_ramp": (0.0, 1.5),
    "swing_ramp": (0.0, 1.0),
}
CONTROLLER_RANGES: dict[str, tuple[float, float]] = {
    "release_ramp_s": (0.0, 0.5),
    "moving_arm_spring": (0.05, 1.0),
    "hang_arm_spring": (0.05, 1.0),
    "hang_trunk_spring": (0.05, 1.0),
    "hang_m": (0.0, 0.1),
    "touch_strength_share": (0.5, 1.0),
}
"""The controller fields searched (``controller`` group), with their ranges."""
SPRING_QUANTUM = 1e-3
POSE_SPAN_DEG = 30.0
TIME_QUANTUM_S = 1e-3
ANGLE_QUANTUM_RAD = 1e-3
POSE_QUANTUM_DEG = 0.1
POSE_GROUP_EFFECTOR = {"hands": "right_hand", "feet": "right_foot"}
"""Each pose group's values are read from (and written for) both sides; its right side gives the start."""


@dataclass(frozen=True)
class Parameter:
    """One number of a strategy: its key path, range, start value and rounding quantum."""

    path: str
    low: float
    high: float
    start: float
    quantum: float

    def value(self, x: float) -> float:
        """Scaled ``x`` in [0, 1] -> the parameter's value (clipped, rounded to the quantum)."""
        v = self.low + float(np.clip(x, 0.0, 1.0)) * (self.high - self.low)
        v = round(round(v / self.quantum) * self.quantum, 6)
        return min(max(v, self.low), self.high)

    def scaled(self, v: float) -> float:
        """Value -> scaled ``x`` in [0, 1]."""
        return (v - self.low) / (self.high - self.low)


def parse_groups(text: str) -> tuple[str, ...]:
    """``"delays,timings"`` -> ``("delays", "timings")`` (raises on an unknown or empty list)."""
    groups = tuple(g.strip() for g in text.split(",") if g.strip())
    for g in groups:
        if g not in PARAM_GROUPS:
            raise InvalidParameterError(f"--params: unknown group {g!r}; allowed: {', '.join(PARAM_GROUPS)}")
    if not groups:
        raise InvalidParameterError(f"--params: give at least one of {', '.join(PARAM_GROUPS)}")
    return tuple(dict.fromkeys(groups))


def _param(path: str, low: float, high: float, start: float, quantum: float) -> Parameter:
    return Parameter(path, min(low, start), max(high, start), start, quantum)


class ParameterSpace:
    """The parameters of ``base`` in ``groups``; :meth:`strategy` builds the strategy of a vector."""

    def __init__(
        self,
        base: Strategy,
        groups: tuple[str, ...] = PARAM_GROUPS,
        name: str | None = None,
        controller: ControllerConfig | None = None,
        distribution: str = "effort",
    ) -> None:
        """``controller``: the start controller (``None``: the ``default`` preset); ``distribution``: the
        grip split the runs use (the free wall's effort, a route's least-norm), which decides whether
        the controller's effort shaping is on and its fields are searched."""
        self.base = base
        self.groups = groups
        self.name = name or base.name
        self.base_controller = PRESETS["default"] if controller is None else controller
        params: list[Parameter] = []
        if "delays" in groups:
            params += [
                _param(f"rule[{i}].delay", *DELAY_RANGE_S, float(r.delay), TIME_QUANTUM_S)
                for i, r in enumerate(base.rules)
            ]
        if "timings" in groups:
            for e in EFFECTORS:
                timing = base.timing(e)
                for key, (low, high) in TIMING_RANGES.items():
                    start = getattr(timing, key)
                    if start is None:
                        continue  # move_after unset: Fixed -> Moving only when a rule says so
                    q = ANGLE_QUANTUM_RAD if key == "reach_tolerance" else TIME_QUANTUM_S
                    params.append(_param(f"limb.{e}.{key}", low, high, float(start), q))
        if "poses" in groups:
            poses = resolve_poses(base.poses)
            for group, effector in POSE_GROUP_EFFECTOR.items():
                side = effector.split("_")[0]
                for kind in POSE_KINDS:
                    target = poses[effector].pose(kind)
                    for dof in chain_keys(effector):
                        start = round(float(np.degrees(target[f"{side}_{dof}"])), 6)
                        low, high = max(-360.0, start - POSE_SPAN_DEG), min(360.0, start + POSE_SPAN_DEG)
                        params.append(_param(f"pose.{group}.{kind}.{dof}", low, high, start, POSE_QUANTUM_DEG))
        if "controller" in groups and self.base_controller.shaping_on(
            self.base_controller.grip_distribution or distribution
        ):
            for key, (low, high) in CONTROLLER_RANGES.items():
                start = float(getattr(self.base_controller, key))
                q = TIME_QUANTUM_S if key.endswith("_s") else SPRING_QUANTUM
                params.append(_param(f"controller.{key}", low, high, start, q))
        self.parameters: tuple[Parameter, ...] = tuple(params)

    def __len__(self) -> int:
        return len(self.parameters)

    @property
    def names(self) -> list[str]:
        """Key paths, in vector order."""
        return [p.path for p in self.parameters]

    def start_vector(self) -> np.ndarray:
        """The base strategy's values, scaled."""
        return np.array([p.scaled(p.start) for p in self.parameters])

    def values(self, x: np.ndarray) -> list[float]:
        """Scaled vector -> parameter values."""
        return [p.value(float(xi)) for p, xi in zip(self.parameters, x, strict=True)]

    def controller(self, x: np.ndarray) -> ControllerConfig:
        """The controller of scaled vector ``x``: the start controller with the searched fields set."""
        values = {
            path.removeprefix("controller."): v
            for path, v in zip(self.names, self.values(x), strict=True)
            if path.startswith("controller.")
        }
        return self.base_controller.with_values(**values) if values else self.base_controller

    def strategy(self, x: np.ndarray, description: str | None = None) -> Strategy:
        """The strategy of scaled vector ``x`` (validated like any strategy)."""
        vals = dict(zip(self.names, self.values(x), strict=True))
        base = self.base
        rules = tuple(replace(r, delay=vals.get(f"rule[{i}].delay", r.delay)) for i, r in enumerate(base.rules))
        limbs = {e: dict(v) for e, v in base.limbs.items()}
        for path, v in vals.items():
            if path.startswith("limb."):
                _, e, key = path.split(".")
                limbs.setdefault(e, {})[key] = v
        poses = {g: {k: dict(t) for k, t in kinds.items()} for g, kinds in base.poses.items()}
        for path, v in vals.items():
            if path.startswith("pose."):
                _, group, kind, dof = path.split(".")
                poses.setdefault(group, {}).setdefault(kind, {})[dof] = v
        return Strategy(
            name=self.name,
            description=base.description if description is None else description,
            rules=rules,
            defaults=base.defaults,
            limbs=limbs,
            poses=poses,
        )
