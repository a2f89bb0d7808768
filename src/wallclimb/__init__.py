"""wallclimb: physics-based vertical wall climbing on MuJoCo.

A 15-part, 26-DOF figure climbs a wall under per-effector state machines, a strategy manager and
PD + gravity compensation + Jacobian-transpose control (*Physics-based vertical climbing control*).
The package root exports the public API; everything else lives in the subpackages (``model``,
``control``, ``climbing``, ``routes``, ``simulation``, ``outputs``, ``optimize``, ``gym``,
``studio``, ``cli``)::

    import wallclimb

    summary = wallclimb.simulate(strategy="frog", duration_s=30, height_m=1.6, mass_kg=55)
    print(summary["height_gain_m"], summary["swings"])

Running a climb

* :func:`simulate`: run one climb from keyword arguments (or a :class:`SimulationConfig`) and
  return its summary (the content of ``summary.json``).
* :class:`SimulationConfig`: everything one run depends on (frozen; equal configs give
  bit-identical runs).
* :class:`ClimbSimulation`: one run of a config, stepped tick by tick or run to the end.
* :class:`BodyDimensions`: the climber's height and mass; every length, mass and gain follows.
* :class:`ControllerConfig`: how the controller computes its torques, one configuration for every
  strategy; presets ``"default"`` (effort-shaped) and ``"paper"`` (the paper's laws), or a
  controller file, as ``SimulationConfig(controller=...)`` takes (docs/effort.md).

Strategies (docs/strategies.md)

* :func:`load_strategy`: a built-in strategy by name (``crosswise``, ``frog``, ...) or a strategy file.
* :class:`Strategy`, :class:`Rule`, :class:`LimbTiming`: a strategy built in code: its rules, its
  per-limb timers and desired poses.
* :func:`dump_strategy`: a strategy written back as strategy-file text (TOML).

Routes (docs/routes.md)

* :func:`load_route`: a built-in route (``ladder``, ``beginner``), a generated one
  (``random:SEED``) or a route file.
* :class:`Route`: holds on the wall, their kinds and strength.

Outputs (docs/export.md)

* :func:`export_trajectory`: a ``trajectory.npz`` written as BVH, glTF binary or USD.
* :class:`ExportOptions`: frame rate, units and time range of an export.

Errors

* :class:`WallclimbError`: the root of every error wallclimb raises on purpose (bad input).

``__version__`` is the package's version. ``import wallclimb`` stays cheap (it does not import
MuJoCo or numpy): each name above is imported on first use (a module-level ``__getattr__``).
"""

from __future__ import annotations

import importlib

from wallclimb.outputs.gl import configure_default as _configure_gl

_configure_gl()  # MUJOCO_GL=egl by default on Linux: must happen before anything imports mujoco

__version__ = "0.1.0"

TYPE_CHECKING = False  # typing.TYPE_CHECKING without importing typing (mypy and ruff read it the same way)
if TYPE_CHECKING:
    from pathlib import Path
    from typing import Any

    from wallclimb.climbing.loader import load_strategy
    from wallclimb.climbing.strategy import LimbTiming, Rule, Strategy
    from wallclimb.climbing.writer import dump_strategy
    from wallclimb.control.config import ControllerConfig
    from wallclimb.errors import WallclimbError
    from wallclimb.model.anthropometry import BodyDimensions
    from wallclimb.outputs.export import ExportOptions, export_trajectory
    from wallclimb.routes.loader import load_route
    from wallclimb.routes.route import Route
    from wallclimb.simulation.config import SimulationConfig
    from wallclimb.simulation.simulator import ClimbSimulation

_LAZY: dict[str, str] = {
    "BodyDimensions": "wallclimb.model.anthropometry",
    "ClimbSimulation": "wallclimb.simulation.simulator",
    "ControllerConfig": "wallclimb.control.config",
    "ExportOptions": "wallclimb.outputs.export",
    "LimbTiming": "wallclimb.climbing.strategy",
    "Route": "wallclimb.routes.route",
    "Rule": "wallclimb.climbing.strategy",
    "SimulationConfig": "wallclimb.simulation.config",
    "Strategy": "wallclimb.climbing.strategy",
    "WallclimbError": "wallclimb.errors",
    "dump_strategy": "wallclimb.climbing.writer",
    "export_trajectory": "wallclimb.outputs.export",
    "load_route": "wallclimb.routes.loader",
    "load_strategy": "wallclimb.climbing.loader",
}
"""Each public name and the module that defines it, imported on first access."""

__all__ = [
    "BodyDimensions",
    "ClimbSimulation",
    "ControllerConfig",
    "ExportOptions",
    "LimbTiming",
    "Route",
    "Rule",
    "SimulationConfig",
    "Strategy",
    "WallclimbError",
    "__version__",
    "dump_strategy",
    "export_trajectory",
    "load_route",
    "load_strategy",
    "simulate",
]


def __getattr__(name: str) -> Any:
    """Import a public name from its module on first access (keeps ``import wallclimb`` cheap)."""
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'wallclimb' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *_LAZY})


def simulate(
    config: SimulationConfig | None = None,
    /,
    *,
    strategy: str | Path | Strategy | None = None,
    route: str | Path | Route | None = None,
    height_m: float | None = None,
    mass_kg: float | None = None,
    out_dir: str | Path | None = None,
    **config_fields: Any,
) -> dict[str, Any]:
    """Run one climb and return its summary (the content of ``summary.json``, docs/outputs.md).

    Either pass a :class:`SimulationConfig`, or describe the run with keyword arguments:

    Args:
        config: A complete configuration; then only ``out_dir`` may be given besides it.
        strategy: A built-in strategy's name, a strategy file's path, or a :class:`Strategy`;
            ``None``: ``crosswise``.
        route: A built-in route's name, ``random:SEED``, a route file's path, a :class:`Route`, or
            ``None`` for the paper's free wall.
        height_m: The climber's standing height (default 1.75 m).
        mass_kg: The climber's mass (default 70 kg).
        out_dir: A directory to write ``trajectory.npz`` into; ``None`` writes nothing.
        **config_fields: Any other field of :class:`SimulationConfig` (``duration_s``,
            ``timestep_s``, ``wall_angle_deg``, ``grip_limits``, ...).

    Equal arguments give bit-identical summaries (apart from ``wall_time_s`` and
    ``real_time_factor``), the same as ``ClimbSimulation(config).run(out_dir)`` and
    ``wallclimb run`` with the same settings.

    Raises:
        WallclimbError: A bad strategy, route or parameter (one line saying what is allowed).
    """
    from dataclasses import fields
    from pathlib import Path

    from wallclimb.climbing.loader import load_strategy
    from wallclimb.errors import InvalidParameterError
    from wallclimb.model.anthropometry import BodyDimensions
    from wallclimb.routes.loader import load_route
    from wallclimb.simulation.config import SimulationConfig
    from wallclimb.simulation.simulator import ClimbSimulation

    source = ""
    if config is None:
        allowed = {f.name for f in fields(SimulationConfig)} - {"strategy", "route", "body"}
        unknown = sorted(set(config_fields) - allowed)
        if unknown:
            raise InvalidParameterError(
                f"simulate(): unknown argument {', '.join(unknown)}; allowed: strategy, route, height_m, "
                f"mass_kg, out_dir, {', '.join(sorted(allowed))}"
            )
        if strategy is None:
            strategy = "crosswise"
        if isinstance(strategy, (str, Path)):
            source = str(strategy)
            strategy = load_strategy(strategy)
        if isinstance(route, (str, Path)):
            route = load_route(route)
        size = {k: v for k, v in (("height_m", height_m), ("mass_kg", mass_kg)) if v is not None}
        config = SimulationConfig(strategy=strategy, route=route, body=BodyDimensions(**size), **config_fields)
    elif not isinstance(config, SimulationConfig):
        raise InvalidParameterError(f"simulate(): config must be a SimulationConfig, not {type(config).__name__}")
    elif config_fields or any(v is not None for v in (strategy, route, height_m, mass_kg)):
        raise InvalidParameterError("simulate(): give either a SimulationConfig or keyword arguments, not both")
    return ClimbSimulation(config, strategy_source=source).run(out_dir=None if out_dir is None else Path(out_dir))
