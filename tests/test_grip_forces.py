"""Grip forces decoded from MuJoCo's constraint solver, checked against Newton's law on the root.

With contacts disabled, the only external forces on the body besides gravity are the grips', and
joint limits act inside the body: the free root's three translational rows of MuJoCo's
``qfrc_constraint`` are exactly the vector sum of every world-frame constraint force on the body.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from _climber_helpers import fresh_model, keyframe_data
from oracles.grip_forces import grip_forces
from wallclimb.climbing.loader import load_strategy
from wallclimb.model.climber import GRAVITY_MPS2, ClimberModel
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.grip_forces import AVERAGE_WINDOW_S
from wallclimb.simulation.simulator import ClimbSimulation


def _eq_effector(climber: ClimberModel) -> np.ndarray:
    out = np.full(climber.model.neq, -1)
    for i, e in enumerate(climber.effectors):
        out[list(e.grip_eqs)] = i
    return out


@pytest.mark.parametrize("holding", [(0,), (2,), (0, 1, 2, 3), (1, 2)])
def test_grip_forces_sum_to_the_roots_constraint_force(holding: tuple[int, ...]) -> None:
    """Sum of decoded grip forces = qfrc_constraint[0:3]; with one grip, that grip alone."""
    model = fresh_model()
    model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    data = keyframe_data(model)
    climber = ClimberModel(model)
    for i, e in enumerate(climber.effectors):
        for eq in e.grip_eqs:
            data.eq_active[eq] = int(i in holding)
    for _ in range(50):  # let it swing: velocities and accelerations are not zero
        mujoco.mj_step(model, data)
    forces = grip_forces(data, _eq_effector(climber), len(climber.effectors))
    np.testing.assert_allclose(forces.sum(axis=0), data.qfrc_constraint[0:3], rtol=1e-9, atol=1e-9)
    for i in range(len(climber.effectors)):
        if i not in holding:
            assert not forces[i].any()
    assert np.linalg.norm(forces.sum(axis=0)) > 10.0  # a real load (a limp body swinging on its grips)


def test_grip_force_acts_at_the_grip_point() -> None:
    """The decoded force, applied at the effector's site (mj_applyFT), is the grip rows' J^T f."""
    model = fresh_model()
    model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    data = keyframe_data(model)
    climber = ClimberModel(model)
    hand = climber.effector("left_hand")
    for e in climber.effectors:
        for eq in e.grip_eqs:
            data.eq_active[eq] = int(e is hand)
    mujoco.mj_step(model, data, nstep=20)
    force = grip_forces(data, _eq_effector(climber), 4)[1]
    applied = np.zeros(model.nv)
    mujoco.mj_applyFT(model, data, force, np.zeros(3), data.site_xpos[hand.site], hand.body, applied)
    # Every constraint besides the grip (joint limits) acts on joint DOFs only: compare the root's six.
    np.testing.assert_allclose(applied[:6], data.qfrc_constraint[:6], rtol=1e-7, atol=1e-7)


def test_meter_reports_peaks_and_half_second_averages_of_a_climb() -> None:
    """The summary's figures equal the peak and the 0.5 s moving-average peak of the tick forces."""
    sim = ClimbSimulation(SimulationConfig(strategy=load_strategy("crosswise"), duration_s=3.0))
    meter = sim.grip_meter
    eq_eff = _eq_effector(sim.climber)
    mags = []
    for _ in range(round(3.0 / sim.config.control_dt_s)):
        assert sim.step_tick()
        # efc_* still hold the step's solve (the controller's tick after it changes only eq_active, ctrl)
        mags.append(np.linalg.norm(grip_forces(sim.data, eq_eff, 4), axis=1))
    mags_n = np.array(mags)
    weight = sim.climber.total_mass_kg * GRAVITY_MPS2
    window = round(AVERAGE_WINDOW_S / sim.config.control_dt_s)
    averages = np.array([np.convolve(mags_n[:, i], np.ones(window) / window, mode="valid") for i in range(4)]).T
    np.testing.assert_allclose(list(meter.peak_bw().values()), mags_n.max(axis=0) / weight, rtol=1e-12)
    np.testing.assert_allclose(list(meter.peak_average_bw().values()), averages.max(axis=0) / weight, rtol=1e-9)
    assert (mags_n.max(axis=0) > 0.1 * weight).all()  # every effector held some load
    summary = sim.summary()
    assert set(summary["peak_grip_force_bw"]) == {e.name for e in sim.climber.effectors}
