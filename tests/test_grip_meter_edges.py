"""The grip-force meter (``simulation/grip_forces.py``, its tick in C) at the edges of a climb: no grip
at all, and grips that change between ticks. Truth: ``grip_forces``, the row-by-row decoding of
MuJoCo's ``efc_force`` through ``efc_id``."""

from __future__ import annotations

import mujoco
import numpy as np

from oracles.grip_forces import grip_forces
from wallclimb.climbing.loader import load_strategy
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.grip_forces import GripForceMeter
from wallclimb.simulation.simulator import ClimbSimulation


def _eq_effector(sim: ClimbSimulation) -> np.ndarray:
    out = np.full(sim.model.neq, -1)
    for i, e in enumerate(sim.climber.effectors):
        out[list(e.grip_eqs)] = i
    return out


def test_meter_follows_grips_taken_and_released_between_ticks() -> None:
    """Grips switched on and off between ticks, none at all among them: each tick's meter reading is the
    reference decoding's (a fresh meter per tick reads that tick alone, so its peak is the tick's |F_e|)."""
    sim = ClimbSimulation(SimulationConfig(strategy=load_strategy("crosswise"), duration_s=1.0))
    m, d = sim.model, sim.data
    for _ in range(20):
        assert sim.step_tick()
    eq_eff = _eq_effector(sim)
    grips = np.flatnonzero(eq_eff >= 0)
    rng = np.random.default_rng(5)
    meter = GripForceMeter(sim.climber, d, sim.config.control_dt_s)
    running = np.zeros(4)
    saw_none = saw_some = False
    for step in range(40):
        d.eq_active[grips] = 0 if step % 7 == 3 else rng.integers(0, 2, len(grips))
        mujoco.mj_forward(m, d)
        truth = np.linalg.norm(grip_forces(d, eq_eff, 4), axis=1)
        one = GripForceMeter(sim.climber, d, sim.config.control_dt_s)
        one.update()
        meter.update()  # the same meter across every grip set (its cached row maps)
        np.testing.assert_allclose(one.peak_n, truth, rtol=1e-12, atol=1e-9)
        running = np.maximum(running, truth)
        np.testing.assert_allclose(meter.peak_n, running, rtol=1e-12, atol=1e-9)
        saw_none |= d.ne == 0
        saw_some |= truth.max() > 10.0
    assert saw_none and saw_some
