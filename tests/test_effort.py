"""Effort and positive joint work, against MuJoCo's own actuator forces and an energy balance."""

from __future__ import annotations

import mujoco
import numpy as np

from oracles.effort import EffortReference
from wallclimb.climbing.loader import load_strategy
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation


def test_effort_and_work_follow_the_actuators() -> None:
    """Per tick: RMS of force / forcerange and max(0, force * velocity) dt, summed independently.

    MuJoCo evaluates the actuator force of a step at the state the step starts from, so the joint
    velocity of the power is the one before the step (one physics step per tick at the default).
    """
    sim = ClimbSimulation(SimulationConfig(strategy=load_strategy("frog"), duration_s=2.0))
    m, d = sim.model, sim.data
    assert sim.config.substeps == 1
    limit = m.actuator_forcerange[:, 1]
    rms, work = [], 0.0
    reference = EffortReference(sim.climber, sim.config.control_dt_s)
    for _ in range(round(2.0 / sim.config.control_dt_s)):
        qvel = d.qvel.copy()
        assert sim.step_tick()
        reference.update(d)
        rms.append(np.sqrt(np.mean((d.actuator_force / limit) ** 2)))
        # power: force times the joint's angular velocity along the actuator's gear axis
        power = 0.0
        for a in range(m.nu):
            j = m.actuator_trnid[a, 0]
            v = m.jnt_dofadr[j]
            if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE:
                power += max(0.0, d.actuator_force[a] * qvel[v])
            else:
                power += max(0.0, d.actuator_force[a] * float(m.actuator_gear[a, :3] @ qvel[v : v + 3]))
        work += power * sim.config.control_dt_s
    s = sim.summary()
    # the C accumulator equals its numpy reference
    assert sim.effort.ticks == reference.ticks
    np.testing.assert_allclose(sim.effort.effort, reference.effort, rtol=1e-12)
    np.testing.assert_allclose(sim.effort.positive_work_j, reference.positive_work_j, rtol=1e-12)
    assert 0.0 < s["effort"] < 1.0
    np.testing.assert_allclose(s["effort"], np.mean(rms), rtol=1e-12)
    gain = s["height_gain_m"]
    assert gain > 0.05
    np.testing.assert_allclose(s["work_per_potential"], work / (sim.climber.total_mass_kg * 9.81 * gain), rtol=1e-9)
    # Lifting the body by `gain` takes at least m g gain of positive work from the joints.
    assert s["work_per_potential"] > 1.0


def test_no_height_gained_has_no_work_ratio() -> None:
    sim = ClimbSimulation(SimulationConfig(strategy=load_strategy("all-at-once"), duration_s=1.5))
    s = sim.run()
    assert s["fell"] and s["work_per_potential"] is None
