"""Joint strength (issue item 5): the documented torque table, its scaling, and the recorded peak torques.

Truths: MuJoCo's ``actuator_forcerange`` and ``actuator_force`` (read in the test while it steps the
simulation itself), and the size scaling law :math:`\\tau \\propto m\\, g\\, h` (Hof 1996).
"""

from __future__ import annotations

import numpy as np
import pytest

from _climber_helpers import fresh_model
from wallclimb.climbing.loader import load_strategy
from wallclimb.model.skeleton import HINGES
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation


def test_torque_limits_are_the_documented_table_for_the_reference_adult() -> None:
    model = fresh_model(1.75, 70.0)
    for h in HINGES:
        a = model.actuator(h.name).id
        assert model.actuator_forcelimited[a]
        np.testing.assert_allclose(model.actuator_forcerange[a], (-h.strength_nm, h.strength_nm), rtol=1e-5)


@pytest.mark.parametrize(("height_m", "mass_kg"), [(1.4, 40.0), (2.1, 130.0), (1.4, 130.0), (2.1, 40.0)])
def test_torque_limits_scale_with_mass_times_height(height_m: float, mass_kg: float) -> None:
    ref = fresh_model(1.75, 70.0).actuator_forcerange
    scaled = fresh_model(height_m, mass_kg).actuator_forcerange
    np.testing.assert_allclose(scaled, ref * (mass_kg * height_m) / (70.0 * 1.75), rtol=1e-5)


def test_strength_table_is_humanly_plausible() -> None:
    """Orders of magnitude of young adults' peak isometric torques (N m), and their ordering."""
    s = {h.name.removeprefix("right_"): h.strength_nm for h in HINGES if not h.name.startswith("left_")}
    assert all(10.0 <= v <= 300.0 for v in s.values())
    assert s["knee_flex"] > s["elbow_flex"] > s["wrist_flex"]
    assert s["hip_flex"] > s["shoulder_flex"]
    assert s["ankle_flex"] > s["wrist_flex"]
    assert s["spine_flex"] > s["neck_flex"]
    left = {h.name.removeprefix("left_"): h.strength_nm for h in HINGES if h.name.startswith("left_")}
    assert all(left[k] == s[k] for k in left)  # symmetric


def test_peak_torque_is_the_largest_actuator_force_and_within_the_limit() -> None:
    sim = ClimbSimulation(SimulationConfig(strategy=load_strategy("crosswise"), duration_s=1.0))
    peak = np.zeros(sim.model.nu)
    for _ in range(round(1.0 / sim.config.control_dt_s)):
        assert sim.step_tick()
        np.maximum(peak, np.abs(sim.data.actuator_force), out=peak)
    summary = sim.summary()
    names = [sim.model.actuator(a).name for a in range(sim.model.nu)]
    recorded = np.array([summary["peak_torque_nm"][n] for n in names])
    limits = np.array([summary["torque_limit_nm"][n] for n in names])
    np.testing.assert_allclose(limits, sim.model.actuator_forcerange[:, 1])
    np.testing.assert_allclose(recorded, peak, rtol=1e-12)
    assert np.all(recorded <= limits + 1e-9)
    assert recorded.max() > 1.0  # the joints did work
    np.testing.assert_allclose(summary["peak_torque_fraction"], np.max(peak / limits), rtol=1e-12)
    assert any(ev == "swinging" for _, _, ev in sim.controller.events)  # the run got past the first swing
