"""The C hot path (``control/_hotpath.c``) equals the Python reference classes, which the other
tests check against MuJoCo itself (mj_jac, mj_jacSite, mj_rne, mju_subQuat).

Checked on live climbing states: several instants of a crosswise climb, so that Fixed, Moving,
Swinging and Reached / Gave-Up limbs, two to four grips and the touch-wall force all occur.
"""

from __future__ import annotations

import numpy as np
import pytest

from wallclimb.climbing.loader import load_strategy
from wallclimb.climbing.states import EndEffectorState
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation

SAMPLE_TIMES_S = np.arange(0.1, 4.0, 0.13)


@pytest.fixture(scope="module")
def states() -> list[tuple[float, np.ndarray, np.ndarray]]:
    """(time, feed-forward from C, controls from C) and the simulation at each sample time."""
    sim = ClimbSimulation(SimulationConfig(strategy=load_strategy("crosswise"), duration_s=5.0))
    out = []
    seen = set()
    for t in SAMPLE_TIMES_S:
        while sim.data.time < t:
            sim.step_tick()
        c = sim.controller
        seen.update(f.state for f in c.fsms)
        out.append(_compare(sim))
    # the samples must cover every kind of limb state, or the comparison proves less than it claims
    assert {EndEffectorState.FIXED, EndEffectorState.MOVING, EndEffectorState.SWINGING} <= seen
    assert seen & {EndEffectorState.REACHED, EndEffectorState.GAVE_UP}
    return out


def _compare(sim: ClimbSimulation) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    c = sim.controller
    d = sim.data
    hot = c.hot
    # Pose metrics.
    c_metrics = np.array(hot.pose_metrics())
    py_metrics = np.array([mt[k](d.xquat) for mt in c._metrics for k in ("swing", "hold")])
    # Feed-forward and controls, from the same state.
    ctrl_before = d.ctrl.copy()
    hot.tick()
    c_ff = hot.feedforward.copy()
    c_ctrl = d.ctrl.copy()
    c_grip = hot.grip_force.copy()
    py_ff = c.gravity.limb_torques(d).copy() + c.support.torques(d, None, c.holding)
    for i, f in enumerate(c.fsms):
        if f.state.is_reaching:
            e = c.climber.effectors[i]
            py_ff[e.chain] += c.touch.torques(d, None, e)
    py_ctrl = np.zeros_like(c_ctrl)
    c.pd.compose(py_ff, py_ctrl)
    d.ctrl[:] = ctrl_before
    spring = c_ctrl - d.actuator_length - c_ff / c.pd.kp
    clipped = np.abs(spring) >= c.pd.spring_max * (1 - 1e-9)
    return (
        {"metrics": c_metrics, "ff": c_ff, "ctrl": c_ctrl, "grip": c_grip, "clipped": clipped},
        {"metrics": py_metrics, "ff": py_ff, "ctrl": py_ctrl, "grip": c.support.grip_force.copy()},
    )


@pytest.mark.parametrize("key", ["metrics", "ff", "ctrl", "grip"])
def test_hot_path_equals_python_reference(states: list, key: str) -> None:
    for c_out, py_out in states:
        np.testing.assert_allclose(c_out[key], py_out[key], rtol=1e-9, atol=1e-9)


def test_samples_include_bounded_springs(states: list) -> None:
    """Some sampled states have a DOF at its spring bound, so the comparison covers the clipping."""
    assert any(c_out["clipped"].any() for c_out, _ in states)
    assert not all(c_out["clipped"].all() for c_out, _ in states)


def test_feedforward_is_not_trivial(states: list) -> None:
    """The compared torques are real: the body's weight is being carried (tens of N m)."""
    assert max(float(np.abs(c_out["ff"]).max()) for c_out, _ in states) > 20.0
    assert max(float(np.abs(c_out["grip"][:, 2]).sum()) for c_out, _ in states) > 500.0
