"""Shared runs of the summary-figure tests: each simulated once per process (per xdist worker).

Under mutation testing (``make mutation``, mutmut) a run is cached per active mutant (mutmut's
``MUTANT_UNDER_TEST``), so a mutant's tests see a run made with that mutant; during mutmut's
``stats`` pass, which records which test executes which function, nothing is cached, so every test
that uses a run is seen to execute the code the run executes.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import Any

import pytest

from _independent import RecordedRun, load_run
from wallclimb.climbing.loader import load_strategy
from wallclimb.model.mjcf import WallSpec
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation

LOW_WALL_M = 2.8
"""A wall low enough that crosswise tops out in a few seconds (its hands start at about 2.1 m)."""
LOW_WALL_MARGIN_M = 0.5


def _run(tmp: Path, config: SimulationConfig) -> RecordedRun:
    sim = ClimbSimulation(config)
    start = time.perf_counter()
    summary = sim.run(out_dir=tmp)
    elapsed = time.perf_counter() - start
    return load_run(summary, tmp, config, elapsed)


_SHARED: dict[tuple[str, str], Any] = {}


def per_mutant(name: str, make: Callable[[], Any]) -> Any:
    """``make()`` once per process and active mutant; anew each call during mutmut's stats pass."""
    mutant = os.environ.get("MUTANT_UNDER_TEST", "")
    key = (name, mutant)
    if mutant == "stats" or key not in _SHARED:
        _SHARED[key] = make()
    return _SHARED[key]


def _shared(name: str, factory: pytest.TempPathFactory, config: Callable[[], SimulationConfig]) -> RecordedRun:
    return per_mutant(name, lambda: _run(factory.mktemp(name), config()))


def _climb() -> SimulationConfig:
    return SimulationConfig(strategy=load_strategy("crosswise"), duration_s=4.0)


def _fall() -> SimulationConfig:
    return SimulationConfig(strategy=load_strategy("all-at-once"), duration_s=2.0)


def _give_up() -> SimulationConfig:
    base = load_strategy("crosswise")
    strategy = replace(
        base, name="crosswise-gives-up", defaults=replace(base.defaults, give_up=0.4, reach_tolerance=1e-3)
    )
    return SimulationConfig(strategy=strategy, duration_s=3.0)


def _top() -> SimulationConfig:
    return SimulationConfig(
        strategy=load_strategy("crosswise"),
        duration_s=12.0,
        wall=WallSpec(height_m=LOW_WALL_M),
        top_margin_m=LOW_WALL_MARGIN_M,
    )


@pytest.fixture
def climb_run(tmp_path_factory: pytest.TempPathFactory) -> RecordedRun:
    """4 s of crosswise on the default 10 m wall: swings, reaches, contact, torque limits all occur."""
    return _shared("climb", tmp_path_factory, _climb)


@pytest.fixture
def fall_run(tmp_path_factory: pytest.TempPathFactory) -> RecordedRun:
    """all-at-once lets go with all four limbs and falls within a second."""
    return _shared("fall", tmp_path_factory, _fall)


@pytest.fixture
def give_up_run(tmp_path_factory: pytest.TempPathFactory) -> RecordedRun:
    """crosswise with a pose tolerance no swing meets and a short give-up time: every swing gives up."""
    return _shared("give_up", tmp_path_factory, _give_up)


@pytest.fixture
def top_run(tmp_path_factory: pytest.TempPathFactory) -> RecordedRun:
    """crosswise on a low wall, long enough to reach its top."""
    return _shared("top", tmp_path_factory, _top)
