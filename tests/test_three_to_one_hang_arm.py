"""three-to-one's right arm gives on both hands alone (the controller's ``hang_arm_spring``).

The default controller's ``hang_arm_spring`` bounds the right arm's springs while the body hangs on
both hands alone with the right hand in Moving, if it entered Moving while another grip held its
captured pose (Fixed): then it pulls the body against a limb held still (the left hand has just
caught; the right one carries the hang). The test tracks that entry from the states itself.
Truth: MuJoCo's own actuator force after each tick (``mj_forward`` on
the unchanged state, the decoding and one-step tolerance of ``tests/test_moving_arm_spring.py``) and
its strength (``actuator_forcerange``): the springs stay within the bound and reach it, and the right
shoulder's abduction, the joint at its limit longest in this strategy, is at its strength on fewer
of those ticks than without the bound.
"""

from __future__ import annotations

import numpy as np

from _spring_probe import springs
from test_moving_arm_spring import DEFAULT, _sim
from wallclimb.climbing.states import EndEffectorState
from wallclimb.control.config import ControllerConfig

SECONDS = 4.0  # the first two-hand hang (from about 1.55 s) and the one-hand hang before it
BOUND = DEFAULT.hang_arm_spring


def _hang(controller: ControllerConfig) -> tuple[int, int, int, int]:
    """Over the ticks on both hands alone with the right hand in Moving, entered while another grip was
    Fixed: (ticks, ticks with an arm spring over the bound by more than its slack, ticks with one at the
    bound, right shoulder abduction clamped at its strength on any hang tick of the right hand in Moving)."""
    sim = _sim("three-to-one", SECONDS, controller=controller)
    names = [e.name for e in sim.climber.effectors]
    right = names.index("right_hand")
    chain = sim.climber.effectors[right].chain
    hands = np.array([n.endswith("hand") for n in names])
    abd = sim.model.actuator("right_shoulder_abd").id
    ticks = over = at_bound = clamped_abd = 0
    moving = pulling = False
    for holding, states, spring, slack, clamped in springs(sim, SECONDS):
        if states[right] == EndEffectorState.MOVING and not moving:  # entered Moving this tick
            pulling = any(holding[k] and states[k] == EndEffectorState.FIXED for k in range(len(names)) if k != right)
        moving = states[right] == EndEffectorState.MOVING
        if not (np.all(holding == hands) and moving):
            continue
        clamped_abd += int(clamped[abd])
        if not pulling:
            continue
        ticks += 1
        free = ~clamped[chain]
        s, sl = np.abs(spring[chain])[free], slack[chain][free]
        over += int(np.any(s > BOUND + sl))
        at_bound += int(np.any(s > BOUND - sl))
    return ticks, over, at_bound, clamped_abd


def test_the_right_arm_gives_on_both_hands_and_its_shoulder_saturates_less() -> None:
    """With the bound the right arm's springs stay within it on every hang tick and reach it; without
    it they exceed it, and the shoulder's abduction is clamped on more of those ticks."""
    ticks, over, at_bound, clamped_with = _hang(DEFAULT)
    ticks_off, over_off, _, clamped_without = _hang(DEFAULT.with_values(hang_arm_spring=1.0))
    assert ticks > 50 and ticks_off > 50, (ticks, ticks_off)  # such a hang was reached (0.1 s at 500 Hz)
    assert over == 0, over
    assert at_bound > 0, "the bound never acted: the test proved nothing"
    assert over_off > ticks_off // 2, (over_off, ticks_off)
    assert clamped_with < clamped_without / 2, (clamped_with, clamped_without)
