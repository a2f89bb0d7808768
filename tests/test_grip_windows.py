"""Grip force over 20 ms windows (``control/grip_windows.py``) against MuJoCo's own constraint forces:
the test decodes ``efc_force`` of each effector's grip rows after every step by itself and compares the
sliding 20 ms means' peak, 99th percentile and ratio to each bound with ``summary.json``'s."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from wallclimb.climbing.loader import load_strategy
from wallclimb.model.climber import GRAVITY_MPS2
from wallclimb.routes import load_route
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation


def _grip_forces(model: mujoco.MjModel, data: mujoco.MjData, names: list[str]) -> tuple[np.ndarray, np.ndarray]:
    """(k,) |sum of the grip equality rows' efc_force| per effector, and (k,) whether it has grip rows."""
    out = np.zeros((len(names), 3))
    active = np.zeros(len(names), dtype=bool)
    eq_names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_EQUALITY, q) for q in range(model.neq)]
    for r in range(0, data.nefc):
        if data.efc_type[r] != mujoco.mjtConstraint.mjCNSTR_EQUALITY or r % 3:
            continue
        name = eq_names[data.efc_id[r]].removesuffix("_heel_grip").removesuffix("_grip")
        out[names.index(name)] += data.efc_force[r : r + 3]
        active[names.index(name)] = True
    return np.linalg.norm(out, axis=1), active


def test_the_20ms_grip_force_figures_are_mujocos_constraint_forces_averaged() -> None:
    sim = ClimbSimulation(
        SimulationConfig(strategy=load_strategy("crosswise"), duration_s=3.0, route=load_route("ladder"))
    )
    rc = sim.route_holds
    assert rc is not None
    names = [e.name for e in sim.climber.effectors]
    weight = sim.climber.total_mass_kg * GRAVITY_MPS2
    n = round(0.02 / sim.config.control_dt_s)
    f, active = _grip_forces(sim.model, sim.data, names)  # the start's tick judged the start state's forces
    rows, held_rows, bounds = (
        [f],
        [active],
        [[rc.hold_pull_n[j] if k < 2 else 2.0 * weight for k, j in enumerate(rc.held)]],
    )
    for _ in range(1500):
        held = rc.held.copy()  # the grips the next step runs with
        bounds.append([rc.hold_pull_n[j] if k < 2 else 2.0 * weight for k, j in enumerate(held)])
        assert sim.step_tick()
        f, active = _grip_forces(sim.model, sim.data, names)
        rows.append(f)
        held_rows.append(active)
    forces = np.array(rows)  # each tick's judge rated the step just taken, with the grips it ran with
    holding = np.array(held_rows)
    bound = np.array(bounds)
    summary = sim.summary()
    for k, name in enumerate(names):
        means, ratios = [], []
        for t in range(n - 1, len(forces)):
            w = forces[t - n + 1 : t + 1, k]
            if holding[t - n + 1 : t + 1, k].all():  # held through the whole window
                means.append(w.mean())
                ratios.append(w.mean() / bound[t - n + 1 : t + 1, k].min())
        assert len(means) > 100, name
        assert summary["grip_force_peak_20ms_bw"][name] == pytest.approx(max(means) / weight, rel=1e-9)
        assert summary["grip_force_p99_bw"][name] == pytest.approx(np.percentile(means, 99) / weight, rel=1e-9)
        assert summary["grip_force_peak_20ms_over_bound"][name] == pytest.approx(max(ratios), rel=1e-9)
        # a 20 ms mean never exceeds the instant's peak, which the run's meter also reports
        assert summary["grip_force_peak_20ms_bw"][name] <= summary["peak_grip_force_bw"][name] + 1e-12
