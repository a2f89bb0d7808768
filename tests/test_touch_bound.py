"""The touch-wall force bounded by the chain's strength (issue 13, free wall).

Truth: MuJoCo. The torques a force needs are ``mj_applyFT``'s generalized forces (Eq. 2 by
MuJoCo's own Jacobian transpose), mapped to the chain's actuators; the joints' real torques are
MuJoCo's ``actuator_force``, clamped at the strength table's limits.
"""

from __future__ import annotations

import mujoco
import numpy as np

from oracles.touch_wall import strength_scale
from wallclimb.climbing.loader import load_strategy
from wallclimb.climbing.states import EndEffectorState
from wallclimb.control.touch_wall import TOUCH_STRENGTH_SHARE
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation


def test_the_scaled_force_needs_at_most_the_share_of_each_joints_strength() -> None:
    sim = ClimbSimulation(SimulationConfig(strategy=load_strategy("crosswise"), duration_s=1.0))
    m, d, c = sim.model, sim.data, sim.controller
    e = c.climber.effectors[0]
    limit = m.actuator_forcerange[e.chain, 1]

    def needs(f: np.ndarray) -> np.ndarray:
        qfrc = np.zeros(m.nv)
        mujoco.mj_applyFT(m, d, f, np.zeros(3), d.site_xpos[e.site], e.body, qfrc)
        return c.climber.dof_to_actuator[e.chain] @ qfrc[6:]

    rng = np.random.default_rng(3)
    scaled = 0
    for _ in range(50):
        f = rng.normal(0.0, 150.0, 3)
        other = rng.normal(0.0, 0.2, len(limit)) * limit
        s = strength_scale(needs(f), other, limit, 0.8)
        assert 0.0 <= s <= 1.0
        tau = needs(s * f)  # MuJoCo's torques of the scaled force
        side = np.sign(tau)
        over = side * other + np.abs(tau) - 0.8 * limit
        if s < 1.0:
            scaled += 1
            # Within the share on the side it pushes to (unless the other torque alone is over it) ...
            assert np.all((over <= 1e-6) | (side * other >= 0.8 * limit))
            # ... and tight: a larger force would take some joint past it.
            assert s == 0.0 or np.max(over) > -1e-6
        else:
            assert np.max(over) <= 1e-6
    assert 5 < scaled < 50


def _reaching_hand_at_strength(bound: bool) -> tuple[int, int]:
    """(ticks a reaching hand's chain joint was at its strength, ticks a hand was in Reached) over 2.5 s."""
    sim = ClimbSimulation(SimulationConfig(strategy=load_strategy("crosswise"), duration_s=2.5))
    m, d, c = sim.model, sim.data, sim.controller
    assert c.hot.touch_bound == TOUCH_STRENGTH_SHARE
    if not bound:
        c.hot.touch_bound = None
    limit = m.actuator_forcerange[:, 1]
    at = reached = 0
    probe = mujoco.MjData(m)
    for _ in range(round(2.5 / sim.config.control_dt_s)):
        assert sim.step_tick()
        for i, e in enumerate(c.climber.effectors[:2]):
            if c.states[i] is EndEffectorState.REACHED:
                reached += 1
                mujoco.mj_copyData(probe, m, d)
                mujoco.mj_forward(m, probe)  # the actuator forces of the next physics step
                at += bool(np.any(np.abs(probe.actuator_force[e.chain]) >= 0.999 * limit[e.chain]))
    return at, reached


def test_a_reaching_hand_no_longer_hits_its_strength() -> None:
    at, reached = _reaching_hand_at_strength(bound=True)
    assert reached > 20 and at == 0
    at_unbounded, _ = _reaching_hand_at_strength(bound=False)
    assert at_unbounded > 0  # Eq. 3 as in the paper drives the shoulder and wrist to their strength
