"""Bounded damping (issue 13, control change 9): the PD's damping torque clipped at a share of strength.

Truth: MuJoCo's own actuator model. The actuator computes ``f = clamp(kp (u - L) - kd v)`` itself; the
control carries the damping's excess back, so where a bound acts MuJoCo's ``actuator_force`` must be
``-clip(kd v, +-beta tau_max)`` (at the target pose, without feed-forward), and ``-kd v`` elsewhere.
The velocity the bound uses is taken from ``qvel``; MuJoCo's ``actuator_velocity`` is the check.
"""

from __future__ import annotations

import mujoco
import numpy as np

from _climber_helpers import fresh_model, random_qpos
from oracles.pd import compose
from wallclimb.climbing.loader import load_strategy
from wallclimb.climbing.states import EndEffectorState
from wallclimb.control.pd import TWO_GRIP_TRUNK_DAMPING_BOUNDS, PdTargets, apply_gains, reference_scaled_gains
from wallclimb.model.climber import ClimberModel
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation


def test_velocity_map_gives_mujocos_actuator_velocity() -> None:
    model = fresh_model()
    apply_gains(model, reference_scaled_gains(model))
    data = mujoco.MjData(model)
    rng = np.random.default_rng(3)
    pd = PdTargets(ClimberModel(model), data)
    for _ in range(3):
        data.qpos[:] = random_qpos(model, rng)
        data.qvel[:] = rng.normal(scale=2.0, size=model.nv)
        mujoco.mj_forward(model, data)
        np.testing.assert_allclose(pd.velocity_map @ data.qvel, data.actuator_velocity, rtol=1e-12, atol=1e-12)


def test_bounded_damping_is_what_mujocos_actuators_exert() -> None:
    model = fresh_model()
    apply_gains(model, reference_scaled_gains(model))
    data = mujoco.MjData(model)
    rng = np.random.default_rng(5)
    data.qpos[:] = random_qpos(model, rng, max_ball_angle_rad=1.0)
    data.qvel[:] = rng.normal(scale=3.0, size=model.nv)
    mujoco.mj_forward(model, data)
    pd = PdTargets(ClimberModel(model), data)
    pd.capture(np.arange(model.nu))  # at the target: no spring
    bounded = np.arange(0, model.nu, 2)
    pd.bound_damping(bounded, np.full(len(bounded), 0.1))
    compose(pd, np.zeros(model.nu), data.ctrl)
    mujoco.mj_forward(model, data)
    limit = model.actuator_forcerange[:, 1]
    damping = -model.actuator_biasprm[:, 2] * data.actuator_velocity  # kd v, MuJoCo's velocity
    expected = -damping
    expected[bounded] = -np.clip(damping[bounded], -0.1 * limit[bounded], 0.1 * limit[bounded])
    expected = np.clip(expected, -limit, limit)
    assert np.sum(np.abs(damping[bounded]) > 0.1 * limit[bounded]) >= 3, "the bound never acted"
    np.testing.assert_allclose(data.actuator_force, expected, rtol=1e-7, atol=1e-7)
    pd.unbound_damping(bounded)
    compose(pd, np.zeros(model.nu), data.ctrl)
    mujoco.mj_forward(model, data)
    np.testing.assert_allclose(data.actuator_force, np.clip(-damping, -limit, limit), rtol=1e-7, atol=1e-7)


def test_c_hot_path_bounds_damping_like_the_python_reference() -> None:
    sim = ClimbSimulation(SimulationConfig(strategy=load_strategy("crosswise"), duration_s=2.0))
    c, d = sim.controller, sim.data
    while d.time < 1.3:
        sim.step_tick()
    everything = np.arange(sim.model.nu)
    c.pd.bound_damping(everything, np.full(sim.model.nu, 0.02))
    c.hot.tick()
    c_ctrl = d.ctrl.copy()
    py_ctrl = np.zeros_like(c_ctrl)
    compose(c.pd, c.hot.feedforward.copy(), py_ctrl)
    np.testing.assert_allclose(c_ctrl, py_ctrl, rtol=1e-9, atol=1e-9)
    c.pd.unbound_damping(everything)
    c.hot.tick()
    carried = np.abs(c_ctrl - d.ctrl) > 1e-9
    assert carried.sum() >= 3, "the bound changed no control: the comparison proved nothing"


def _frog_spine(bounded: bool, seconds: float = 4.0) -> tuple[int, int, int]:
    """(ticks the spine's flexion is at its strength on MuJoCo's actuator force, ticks of the hang
    with both feet in Swinging, of those the ticks the controller bounded the spine's damping)."""
    sim = ClimbSimulation(SimulationConfig(strategy=load_strategy("frog"), duration_s=seconds))
    m, d, c = sim.model, sim.data, sim.controller
    if not bounded:
        c.shaping.trunk_damping = None  # the controller without the bound
    a = m.actuator("spine_flex").id
    limit = m.actuator_forcerange[a, 1]
    probe = mujoco.MjData(m)
    at_limit = hang_ticks = bound_ticks = 0
    hands = np.array([e.name.endswith("hand") for e in c.climber.effectors])
    for _ in range(round(seconds / sim.config.control_dt_s)):
        assert sim.step_tick()
        mujoco.mj_copyData(probe, m, d)
        mujoco.mj_forward(m, probe)
        at_limit += abs(probe.actuator_force[a]) >= 0.999 * limit
        hang = np.array_equal(c.holding, hands) and all(
            f.state == EndEffectorState.SWINGING for f, h in zip(c.fsms, hands, strict=True) if not h
        )
        bound = bool(np.isfinite(c.pd.damping_max[a]))
        assert bound <= hang, f"the spine's damping bounded outside the hang at t = {d.time:.3f} s"
        hang_ticks += hang
        bound_ticks += bound
    return at_limit, hang_ticks, bound_ticks


def test_frogs_hanging_spine_damping_is_bounded_and_less_at_its_strength() -> None:
    """frog hangs on both hands while both legs swing up: the spine's damping is bounded exactly then
    (its value on MuJoCo's force: the test above), and the spine is at its strength less often."""
    assert TWO_GRIP_TRUNK_DAMPING_BOUNDS["spine_flex"] < 1.0
    with_bound, hang, bound = _frog_spine(True)
    without, _, none = _frog_spine(False)
    assert hang > 100, "frog never hung on its hands with the feet swinging: the test proved nothing"
    assert bound > 0.9 * hang  # the tick of a state change itself may precede the update
    assert none == 0
    assert with_bound < without, (with_bound, without)
