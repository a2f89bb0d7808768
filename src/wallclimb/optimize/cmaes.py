"""CMA-ES over a strategy's parameters (PyPI ``cma``), evaluated in batches on an executor.

Each generation, CMA-ES proposes ``popsize`` scaled vectors (:mod:`wallclimb.optimize.params`); each
becomes a strategy, is simulated by the executor (local processes or Ray) and scored by
:func:`wallclimb.outputs.objective.objective`; CMA-ES is told :math:`-J` (it minimises). The first
evaluation is the start strategy itself, so ``start_objective`` is measured like every candidate.
Everything is deterministic for a seed: the same candidates, in the same order, with the same
scores, whichever engine runs them. Ctrl-C / SIGTERM stop the batch at once; every evaluation that
finished is kept.

A search resumes (:class:`SearchState`, saved as ``search.json`` after every generation) without
any pickled object: a new CMA-ES of the same seed is asked for each saved generation again and told
the saved scores, which puts it in exactly the state the interrupted search had (CMA-ES's only
randomness is its seeded generator); each asked generation is checked against the saved candidates.
The search then goes on as if it had never stopped, so its files, ``best.toml`` included, are the
uninterrupted search's byte for byte.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from wallclimb.climbing.strategy import Strategy
from wallclimb.climbing.writer import dump_strategy
from wallclimb.control.config import controller_config, dump_controller
from wallclimb.errors import InvalidParameterError, WallclimbError
from wallclimb.optimize.params import DEFAULT_GROUPS, ParameterSpace
from wallclimb.outputs.objective import ObjectiveWeights, mean_saturation, objective
from wallclimb.simulation.executor import Executor, RunSpec, StopSignals, require

DEFAULT_POPSIZE = 8
"""Candidates per generation: fewer than CMA-ES's own :math:`4 + \\lfloor 3 \\ln n \\rfloor` (15 for
crosswise's 47 parameters), so that a budget of a few hundred evaluations gives CMA-ES twice the
generations to adapt its step and covariance. Measured on ``crosswise`` (budget 200, 30 s, seed 1,
first step 0.07): 15 per generation found 1.23x the built-in's climb rate over 60 s, 8 found 1.44x,
both with no more joint saturation (docs/optimize.md)."""
DEFAULT_SIGMA0 = 0.07
"""Initial CMA-ES step in scaled units: 7 % of every parameter's range. A search near the start: with
compliant Holding the built-in ``crosswise`` hardly saturates a joint, and a wider first
step (0.15) found faster strategies only by putting joints at their strength limit (docs/optimize.md)."""


@dataclass(frozen=True)
class OptimizeSettings:
    """What to optimise and how (every run of the search uses the same body, wall and duration)."""

    source: str
    """Built-in name or file of the start strategy."""
    budget: int = 200
    """Evaluations in all, the start strategy's included."""
    duration_s: float = 30.0
    groups: tuple[str, ...] = DEFAULT_GROUPS
    seed: int = 1
    sigma0: float = DEFAULT_SIGMA0
    popsize: int | None = DEFAULT_POPSIZE
    """Candidates per generation (``None``: CMA-ES's :math:`4 + \\lfloor 3 \\ln n \\rfloor`)."""
    height_m: float = 1.75
    mass_kg: float = 70.0
    timestep_s: float = 2e-3
    wall_height_m: float = 10.0
    control_rate_hz: float = 1000.0
    route: str | None = None
    """A route (built-in name, ``random:SEED`` or file, as ``--route`` takes); ``None``: the free wall."""
    wall_angle_deg: float | None = None
    """Wall tilt (needs ``route``); ``None``: the route's own angle, or 0."""
    controller: str = "default"
    """The start controller: a preset or a controller file (``control/config.py``); every evaluation runs
    with it, its searched fields (the ``controller`` group) set to the candidate's."""
    weights: ObjectiveWeights = field(default_factory=ObjectiveWeights)

    def __post_init__(self) -> None:
        if not 2 <= self.budget <= 1_000_000:
            raise InvalidParameterError(f"--budget={self.budget} is out of range; allowed: 2..1000000 evaluations")
        if not 0 <= self.seed < 2**31:
            raise InvalidParameterError(f"--seed={self.seed} is out of range; allowed: 0..{2**31 - 1}")
        if not 0 < self.sigma0 <= 1:
            raise InvalidParameterError(f"sigma0={self.sigma0} is out of range; allowed: 0 < sigma0 <= 1")
        if self.popsize is not None and not 2 <= self.popsize <= 10_000:
            raise InvalidParameterError(f"--popsize={self.popsize} is out of range; allowed: 2..10000")
        if self.route is None and self.wall_angle_deg not in (None, 0.0):
            raise InvalidParameterError(
                f"--wall-angle-deg {self.wall_angle_deg:g}: a tilted wall needs --route (the paper's free wall is "
                "vertical); allowed without --route: 0"
            )


@dataclass
class Evaluation:
    """One simulated candidate."""

    index: int
    generation: int
    values: list[float]
    objective: float
    strategy_toml: str
    summary: dict[str, Any] | None = None
    error: str | None = None
    controller_toml: str = ""
    """The candidate's controller as a controller file (``controller.toml`` of the best)."""


@dataclass
class OptimizationResult:
    """Every evaluation so far and whether the search was stopped early."""

    space: ParameterSpace
    evaluations: list[Evaluation]
    interrupted: bool = False
    signum: int | None = None
    reference_saturation: float | None = None
    """The start strategy's mean joint saturation, :math:`\\bar s_0` of every later candidate's objective."""
    asked: dict[int, list[list[float]]] = field(default_factory=dict)
    """The scaled candidates of every generation whose evaluations all finished (0: the start vector)."""

    @property
    def best(self) -> Evaluation:
        """The highest objective (the earliest of equals)."""
        return max(self.evaluations, key=lambda e: (e.objective, -e.index))

    @property
    def start(self) -> Evaluation:
        """Evaluation 0: the start strategy."""
        return self.evaluations[0]


def _spec(settings: OptimizeSettings, index: int, toml: str, controller_toml: str) -> RunSpec:
    s = settings
    return RunSpec(
        name=f"eval-{index}",
        source=s.source,
        strategy_toml=toml,
        duration_s=s.duration_s,
        timestep_s=s.timestep_s,
        height_m=s.height_m,
        mass_kg=s.mass_kg,
        wall_height_m=s.wall_height_m,
        control_rate_hz=s.control_rate_hz,
        route=s.route,
        wall_angle_deg=s.wall_angle_deg,
        controller=s.controller,
        controller_toml=controller_toml,
    )


@dataclass(frozen=True)
class SearchState:
    """What a search needs to go on: its complete generations (candidates and evaluations)."""

    asked: dict[int, list[list[float]]]
    evaluations: list[Evaluation]
    reference_saturation: float | None


def optimize(
    settings: OptimizeSettings,
    base: Strategy,
    executor: Executor,
    on_generation: Callable[[OptimizationResult], None] | None = None,
    name: str | None = None,
    resume: SearchState | None = None,
) -> OptimizationResult:
    """Run CMA-ES from ``base`` for ``settings.budget`` evaluations (or until interrupted).

    ``resume``: go on from a saved search of the same settings and start strategy (raises
    :class:`~wallclimb.errors.InvalidParameterError` if its candidates are not this search's).
    """
    cma = require("cma", "optimize")
    space = ParameterSpace(
        base,
        settings.groups,
        name=name or f"{base.name}-optimized",
        controller=controller_config(settings.controller),
        distribution="effort" if settings.route is None else "least-norm",
    )
    if len(space) == 0:
        raise InvalidParameterError(f"--params {','.join(settings.groups)}: the strategy has no such parameters")
    result = OptimizationResult(space, [])
    description = (
        f"CMA-ES from {base.name!r} ({settings.budget} evaluations of {settings.duration_s:g} s, seed {settings.seed}, "
        f"{settings.height_m:g} m / {settings.mass_kg:g} kg"
        + (f", route {settings.route}" if settings.route else "")
        + (f" at {settings.wall_angle_deg:g} deg" if settings.wall_angle_deg is not None else "")
        + ")"
    )
    opts: dict[str, Any] = {
        "bounds": [0.0, 1.0],
        "seed": settings.seed + 1,  # cma reads 0 as "seed from the clock"
        "verbose": -9,
        "maxfevals": settings.budget,
    }
    if settings.popsize:
        opts["popsize"] = settings.popsize
    es = cma.CMAEvolutionStrategy(space.start_vector(), settings.sigma0, opts)

    reference: list[float | None] = [None]  # the start strategy's mean saturation, once evaluated

    def evaluate(xs: list[np.ndarray], generation: int) -> list[Evaluation]:
        first = len(result.evaluations)
        tomls = [dump_strategy(space.strategy(np.asarray(x), description)) for x in xs]
        controllers = [dump_controller(space.controller(np.asarray(x))) for x in xs]
        specs = [_spec(settings, first + k, t, controllers[k]) for k, t in enumerate(tomls)]
        done: dict[int, Evaluation] = {}
        for k, res in executor.imap_unordered(specs):
            summary = res.get("summary")
            done[k] = Evaluation(
                index=first + k,
                generation=generation,
                values=space.values(np.asarray(xs[k])),
                objective=objective(summary, settings.weights, reference[0]),
                strategy_toml=tomls[k],
                controller_toml=controllers[k],
                summary=summary,
                error=res.get("error"),
            )
            result.evaluations.append(done[k])
        result.evaluations.sort(key=lambda e: e.index)
        result.asked[generation] = [[float(v) for v in x] for x in xs]
        return [done[k] for k in range(len(xs))]

    with StopSignals() as stop:
        try:
            if resume is None:
                (start,) = evaluate([space.start_vector()], 0)
                if start.summary is None and not stop.signum:
                    # e.g. a route whose start holds are out of reach: every candidate would fail the same way
                    raise WallclimbError(f"the start strategy's run failed, nothing to optimise from: {start.error}")
                if start.summary is not None:
                    reference[0] = result.reference_saturation = mean_saturation(start.summary)
                generation = 0
            else:
                generation = _replay(es, resume, result)
                reference[0] = result.reference_saturation
            while len(result.evaluations) < settings.budget:
                generation += 1
                xs = es.ask()
                left = settings.budget - len(result.evaluations)
                evals = evaluate(xs[:left], generation)
                if len(evals) == len(xs):
                    es.tell(xs, [-e.objective for e in evals])
                if on_generation is not None:
                    on_generation(result)
        except KeyboardInterrupt:
            executor.terminate()
            result.interrupted = True
            result.signum = stop.signum
    return result


def _replay(es: Any, state: SearchState, result: OptimizationResult) -> int:
    """Ask and tell ``es`` every saved generation again; fill ``result``; return the last generation."""
    by_generation: dict[int, list[Evaluation]] = {}
    for e in sorted(state.evaluations, key=lambda e: e.index):
        by_generation.setdefault(e.generation, []).append(e)
    if 0 not in state.asked or len(by_generation.get(0, [])) != 1:
        raise InvalidParameterError("the saved search has no start evaluation; start a new search (--force)")
    result.evaluations.extend(by_generation[0])
    result.asked[0] = state.asked[0]
    result.reference_saturation = state.reference_saturation
    generation = 0
    for generation in range(1, max(state.asked) + 1):
        saved = state.asked.get(generation)
        evals = by_generation.get(generation, [])
        if saved is None or len(evals) != len(saved):
            raise InvalidParameterError(f"the saved search lacks generation {generation}; start a new search (--force)")
        xs = es.ask()
        if any(not np.array_equal(np.asarray(a, dtype=float), x) for a, x in zip(saved, xs, strict=False)):
            raise InvalidParameterError(
                f"the saved search's generation {generation} is not what CMA-ES asks with these settings "
                "(another cma version?); start a new search (--force)"
            )
        result.evaluations.extend(evals)
        result.asked[generation] = saved
        if len(evals) == len(xs):
            es.tell(xs, [-e.objective for e in evals])
    return generation
