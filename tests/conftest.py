"""Shared runs of the summary-figure tests: each simulated once per test session (per xdist worker)."""

from __future__ import annotations

import os
import time
from dataclasses import replace
from pathlib import Path

import pytest

from _independent import RecordedRun, load_run
from wallclimb.climbing.loader import load_strategy
from wallclimb.model.mjcf import WallSpec
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation


def _scope(fixture_name: str, config: pytest.Config) -> str:
    """Session scope (one simulation per worker), or one per test under ``make mutation``, which sets
    ``WALLCLIMB_FIXTURE_SCOPE=function`` so that mutmut sees which test runs which code."""
    return os.environ.get("WALLCLIMB_FIXTURE_SCOPE", "session")


LOW_WALL_M = 2.8
"""A wall low enough that crosswise tops out in a few seconds (its hands start at about 2.1 m)."""
LOW_WALL_MARGIN_M = 0.5


def _run(tmp: Path, config: SimulationConfig) -> RecordedRun:
    sim = ClimbSimulation(config)
    start = time.perf_counter()
    summary = sim.run(out_dir=tmp)
    elapsed = time.perf_counter() - start
    return load_run(summary, tmp, config, elapsed)


@pytest.fixture(scope=_scope)
def climb_run(tmp_path_factory: pytest.TempPathFactory) -> RecordedRun:
    """4 s of crosswise on the default 10 m wall: swings, reaches, contact, torque limits all occur."""
    return _run(tmp_path_factory.mktemp("climb"), SimulationConfig(strategy=load_strategy("crosswise"), duration_s=4.0))


@pytest.fixture(scope=_scope)
def fall_run(tmp_path_factory: pytest.TempPathFactory) -> RecordedRun:
    """all-at-once lets go with all four limbs and falls within a second."""
    return _run(
        tmp_path_factory.mktemp("fall"), SimulationConfig(strategy=load_strategy("all-at-once"), duration_s=2.0)
    )


@pytest.fixture(scope=_scope)
def give_up_run(tmp_path_factory: pytest.TempPathFactory) -> RecordedRun:
    """crosswise with a pose tolerance no swing meets and a short give-up time: every swing gives up."""
    base = load_strategy("crosswise")
    strategy = replace(
        base, name="crosswise-gives-up", defaults=replace(base.defaults, give_up=0.4, reach_tolerance=1e-3)
    )
    return _run(tmp_path_factory.mktemp("give_up"), SimulationConfig(strategy=strategy, duration_s=3.0))


@pytest.fixture(scope=_scope)
def top_run(tmp_path_factory: pytest.TempPathFactory) -> RecordedRun:
    """crosswise on a low wall, long enough to reach its top."""
    config = SimulationConfig(
        strategy=load_strategy("crosswise"),
        duration_s=12.0,
        wall=WallSpec(height_m=LOW_WALL_M),
        top_margin_m=LOW_WALL_MARGIN_M,
    )
    return _run(tmp_path_factory.mktemp("top"), config)
