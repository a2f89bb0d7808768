"""The controller's ``hang_m`` (``ControllerConfig``): on its hands alone the body hangs nearer the wall.

Truth: MuJoCo's own state. While both hands and no foot grip, half the body weight hangs from each
hand, and its moment about the shoulder's flexion axis has the lever of the shoulder's distance
from its grip across the wall (``xanchor`` of the shoulder joint against the grip site, both from
MuJoCo's kinematics). frog with ``hang_m = 0.1`` must hang with the centre of mass
(``subtree_com``) and the shoulders nearer the wall, and so with a shorter lever and a smaller
shoulder flexion torque (``actuator_force``), than the same strategy with ``hang_m = 0`` (both
without the default's ``hang_effort_weight``, which trades the posture rows for the joints' effort:
``tests/test_hang_effort.py``).
"""

from __future__ import annotations

import numpy as np
import pytest

from wallclimb.climbing.loader import builtin_text, load_strategy, parse_strategy
from wallclimb.control.config import PRESETS
from wallclimb.errors import InvalidParameterError, StrategyError
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation

SECONDS = 3.2
"""Two of frog's hangs on its hands (0.5 s start delay, both feet swing after the hands' catch)."""


def _hanging(hang_m: float, grip_distribution: str = "effort") -> tuple[ClimbSimulation, np.ndarray]:
    """Per control tick on both hands alone: COM x, shoulder-to-grip lever (m), |shoulder flexion torque| (N m)."""
    controller = PRESETS["default"].with_values(hang_m=hang_m, hang_effort_weight=0.0)  # hang_m alone
    sim = ClimbSimulation(
        SimulationConfig(
            strategy=load_strategy("frog"),
            duration_s=SECONDS,
            grip_distribution=grip_distribution,
            controller=controller,
        )
    )
    m, d, c = sim.model, sim.data, sim.controller
    shoulder = m.joint("right_shoulder").id
    flex = m.actuator("right_shoulder_flex").id
    site = c.climber.effectors[0].site
    rows = []
    for _ in range(round(SECONDS / sim.config.control_dt_s)):
        assert sim.step_tick()
        h = c.holding
        if h[:2].all() and not h[2:].any():
            lever = d.site_xpos[site][0] - d.xanchor[shoulder][0]
            rows.append((d.subtree_com[0][0], lever, abs(d.actuator_force[flex])))
    return sim, np.array(rows)


def test_frog_hangs_nearer_the_wall_with_a_shorter_shoulder_lever() -> None:
    sim, near = _hanging(0.1)
    assert sim.controller.hang_m == pytest.approx(0.1)
    _, far = _hanging(0.0)
    assert len(near) > 250 and len(far) > 250  # two hangs of about 0.7 s at 500 Hz control
    com_near, lever_near, tau_near = np.median(near, axis=0)
    com_far, lever_far, tau_far = np.median(far, axis=0)
    # The wall is the plane x = 0, the climber in front of it (x < 0).
    assert com_near > com_far + 0.01, (com_near, com_far)
    assert lever_near < lever_far - 0.02, (lever_near, lever_far)
    assert tau_near < 0.8 * tau_far, (tau_near, tau_far)


def test_the_least_norm_split_ignores_hang() -> None:
    sim, _ = _hanging(0.1, "least-norm")
    assert not sim.controller.effort_shaping
    assert sim.controller.hang_m == 0.0


def test_hang_is_validated() -> None:
    for bad in (-0.1, 0.31, float("nan")):
        with pytest.raises(InvalidParameterError, match=r"hang_m"):
            PRESETS["default"].with_values(hang_m=bad)
    assert PRESETS["default"].hang_m == 0.0 and PRESETS["paper"].hang_m == 0.0
    # A strategy file no longer carries it: one line naming where it lives now.
    with pytest.raises(StrategyError, match=r"limb\.left_hand\.hang_m .*ControllerConfig\.hang_m .*--controller"):
        parse_strategy(builtin_text("frog") + "\n[limb.left_hand]\nhang_m = 0.1\n")
