"""The PD spring's share of each actuator's force after every control tick, from MuJoCo's own state.

Not a test module; the compliant-Holding, release-ramp and spring-bound tests import it. The spring
term is what is left of MuJoCo's ``actuator_force`` (a probe copy, ``mj_forward``) after the
controller's feed-forward and the (bounded, change 9) damping ``-clip(kd dq, +-d_max)``.
"""

from __future__ import annotations

from collections.abc import Iterator

import mujoco
import numpy as np

from wallclimb.simulation.simulator import ClimbSimulation


def springs(sim: ClimbSimulation, seconds: float) -> Iterator[tuple]:
    """Yield (holding, states, spring / strength, its one-step slack, clamped) after each control tick."""
    m, d, c = sim.model, sim.data, sim.controller
    kd = -m.actuator_biasprm[:, 2]
    kp = m.actuator_gainprm[:, 0]
    limit = m.actuator_forcerange[:, 1]
    probe = mujoco.MjData(m)
    for _ in range(round(seconds / sim.config.control_dt_s)):
        assert sim.step_tick()
        mujoco.mj_copyData(probe, m, d)
        mujoco.mj_forward(m, probe)
        f = probe.actuator_force
        dmax = c.pd.damping_max  # bounded damping (change 9): the excess is carried by the control
        damping = -np.clip(kd * probe.actuator_velocity, -dmax, dmax)
        spring = (f - c.feedforward - damping) / limit
        slack = kp * np.abs(probe.actuator_length - d.actuator_length) / limit + 1e-9
        yield c.holding.copy(), c.states, spring, slack, np.abs(f) >= 0.999 * limit
