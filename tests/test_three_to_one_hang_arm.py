"""Issue 13, control change 12: three-to-one's right arm gives on both hands alone.

three-to-one's ``[limb.right_hand] hang_arm_spring = 0.3`` bounds the right arm's springs while the
body hangs on both hands alone with the right hand in Moving (the left hand has just caught; the
right one carries the hang). Truth: MuJoCo's own actuator force after each tick (``mj_forward`` on
the unchanged state, the decoding and one-step tolerance of ``tests/test_moving_arm_spring.py``) and
its strength (``actuator_forcerange``): the springs stay within 0.3 and reach it, and the right
shoulder's abduction, the joint at its limit longest in this strategy, is at its strength on fewer
of those ticks than without the key.
"""

from __future__ import annotations

import numpy as np

from _spring_probe import springs
from test_moving_arm_spring import _sim, _text
from wallclimb.climbing.loader import builtin_text
from wallclimb.climbing.states import EndEffectorState

SECONDS = 4.0  # the first two-hand hang (from about 1.55 s) and the one-hand hang before it
BOUND = 0.3


def _hang(text: str) -> tuple[int, int, int, int]:
    """Over the ticks on both hands alone with the right hand in Moving: (ticks, ticks with an arm
    spring over the bound by more than its slack, ticks with one at the bound, right shoulder abduction
    clamped at its strength)."""
    sim = _sim(text, SECONDS)
    names = [e.name for e in sim.climber.effectors]
    right = names.index("right_hand")
    chain = sim.climber.effectors[right].chain
    hands = np.array([n.endswith("hand") for n in names])
    abd = sim.model.actuator("right_shoulder_abd").id
    ticks = over = at_bound = clamped_abd = 0
    for holding, states, spring, slack, clamped in springs(sim, SECONDS):
        if not (np.all(holding == hands) and states[right] == EndEffectorState.MOVING):
            continue
        ticks += 1
        free = ~clamped[chain]
        s, sl = np.abs(spring[chain])[free], slack[chain][free]
        over += int(np.any(s > BOUND + sl))
        at_bound += int(np.any(s > BOUND - sl))
        clamped_abd += int(clamped[abd])
    return ticks, over, at_bound, clamped_abd


def test_the_right_arm_gives_on_both_hands_and_its_shoulder_saturates_less() -> None:
    """With the key the right arm's springs stay within 0.3 of strength on every hang tick and reach
    it; without it they exceed 0.3, and the shoulder's abduction is clamped on more of those ticks."""
    assert f"hang_arm_spring = {BOUND}" in builtin_text("three-to-one")
    ticks, over, at_bound, clamped_with = _hang(builtin_text("three-to-one"))
    off = _text("three-to-one", ((f"hang_arm_spring = {BOUND}", "hang_arm_spring = 1"),))
    ticks_off, over_off, _, clamped_without = _hang(off)
    assert ticks > 100 and ticks_off > 100, (ticks, ticks_off)  # the hang was reached (0.5 s at 500 Hz)
    assert over == 0, over
    assert at_bound > 0, "the bound never acted: the test proved nothing"
    assert over_off > ticks_off // 2, (over_off, ticks_off)
    assert clamped_with < clamped_without / 2, (clamped_with, clamped_without)
