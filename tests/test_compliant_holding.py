"""Compliant Holding: a holding arm's PD spring is bounded while another effector grips too.

Truth: MuJoCo's own actuator force. After a control tick, ``mj_forward`` on the unchanged state
evaluates every actuator as the next physics step will, ``f = clamp(kp (u - L) - kd qdot)``; where it
is not clamped, ``f - tau_ff + kd qdot`` is the spring the joint exerts, which must stay within the
bound (a fraction of the joint's strength from ``model/skeleton.py``) exactly when the rule says so.
The controller computes ``u`` from the lengths ``L`` MuJoCo had at the start of the step just taken
(``data.actuator_length`` after ``mj_step``), so the spring may exceed its bound by ``kp`` times the
change of ``L`` over that step (``mj_forward`` gives the new ``L``): the tolerance.
"""

from __future__ import annotations

import mujoco
import numpy as np

from _spring_probe import springs
from wallclimb.climbing.loader import load_strategy
from wallclimb.control.config import PRESETS
from wallclimb.control.controller import ClimbController
from wallclimb.control.pd import HOLDING_SPRING_BOUNDS, TWO_GRIP_TRUNK_BOUNDS
from wallclimb.control.support import SupportGains
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation


def test_holding_arms_springs_are_bounded_only_in_a_closed_loop() -> None:
    # Without crosswise's lower bound in Moving (tests/test_moving_arm_spring.py): compliant Holding alone.
    controller = PRESETS["default"].with_values(moving_arm_spring=1.0)
    sim = ClimbSimulation(SimulationConfig(strategy=load_strategy("crosswise"), duration_s=4.0, controller=controller))
    c = sim.controller
    assert c.effort_shaping
    bound_seen = free_seen = 0
    for holding, states, spring, slack, clamped in springs(sim, 4.0):
        closed = holding.sum() >= 2
        for i, e in enumerate(c.climber.effectors):
            if not e.name.endswith("hand"):
                continue
            for a in e.chain:
                name = sim.model.actuator(int(a)).name
                if clamped[a]:
                    continue
                if closed and holding[i] and states[i].is_holding:
                    assert abs(spring[a]) <= HOLDING_SPRING_BOUNDS[name] + slack[a], (name, spring[a])
                    bound_seen += abs(spring[a]) > HOLDING_SPRING_BOUNDS[name] - slack[a]
                elif abs(spring[a]) > HOLDING_SPRING_BOUNDS[name] + 0.05:
                    free_seen += 1  # a swinging arm's spring is the paper's, unbounded
    assert bound_seen > 0, "the bound never acted: the test proved nothing"
    assert free_seen > 0, "no arm outside Holding exceeded the bound: the rule is not selective"


def test_the_trunks_spring_is_bounded_while_exactly_two_effectors_grip() -> None:
    # Without crosswise's release ramp, which bounds the trunk from the start of a pair's unloading
    # (tests/test_release_ramp.py): here the rule of exactly two grips alone.
    controller = PRESETS["default"].with_values(release_ramp_s=0.0)
    sim = ClimbSimulation(SimulationConfig(strategy=load_strategy("crosswise"), duration_s=4.0, controller=controller))
    acts = {sim.model.actuator(n).id: bound for n, bound in TWO_GRIP_TRUNK_BOUNDS.items()}
    bound_seen = free_seen = 0
    for holding, _, spring, slack, clamped in springs(sim, 4.0):
        for a, bound in acts.items():
            if clamped[a]:
                continue
            if holding.sum() == 2:
                assert abs(spring[a]) <= bound + slack[a], (a, spring[a])
                bound_seen += abs(spring[a]) > bound - slack[a]
            else:
                free_seen += abs(spring[a]) > bound + 0.05
    assert bound_seen > 0, "the trunk's bound never acted: the test proved nothing"
    assert free_seen > 0, "with three or four grips the trunk keeps the paper's spring, which exceeded the bound"


def test_a_lone_holding_hand_keeps_its_full_spring() -> None:
    """Three-to-one hangs on its right hand alone while the three other limbs swing: an open chain,
    whose holding pose is reachable, keeps the paper's spring (it exceeds the bound there)."""
    sim = ClimbSimulation(SimulationConfig(strategy=load_strategy("three-to-one"), duration_s=6.0))
    right = sim.controller.climber.effectors[0]
    assert right.name == "right_hand"
    over = 0
    for holding, _, spring, _, clamped in springs(sim, 6.0):
        if holding.sum() == 1 and holding[0]:
            over += int(np.any((np.abs(spring[right.chain]) > 0.6 + 0.05) & ~clamped[right.chain]))
    assert over > 0


def test_least_norm_support_keeps_the_papers_springs_and_step() -> None:
    """Route mode's least-norm split (``ROUTE_SUPPORT``) turns the shaping off: no bound ever changes."""
    sim = ClimbSimulation(SimulationConfig(strategy=load_strategy("crosswise"), duration_s=2.0))
    c = ClimbController(
        sim.climber, sim.data, load_strategy("crosswise"), support_gains=SupportGains(distribution="least-norm")
    )
    assert not c.effort_shaping
    before = c.pd.spring_max.copy()
    c.start()
    for _ in range(2000):
        mujoco.mj_step(sim.model, sim.data)
        c.tick()
    np.testing.assert_array_equal(c.pd.spring_max, before)
