"""The C hot path (``control/_hotpath.c``) equals the Python reference classes, which the other
tests check against MuJoCo itself (mj_jac, mj_jacSite, mj_rne, mju_subQuat), and the PD targets'
ramps equal the numpy ramp of ``oracles/move_ramp.py`` (which tests/test_move_ramp.py checks against the pose).

Checked on live climbing states: several instants of a crosswise climb, so that Fixed, Moving,
Swinging and Reached / Gave-Up limbs, two to four grips and the touch-wall force all occur.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from conftest import per_mutant
from oracles.gravity import GravityCompensation
from oracles.move_ramp import advance as advance_reference
from oracles.pd import compose
from oracles.pose_metric import pose_metric
from oracles.support import SupportOracle
from oracles.touch_wall import TouchWallOracle, strength_scale
from wallclimb.climbing.loader import load_strategy
from wallclimb.climbing.states import EndEffectorState
from wallclimb.control.move_ramp import LINEAR, MINIMUM_JERK, MoveRamp
from wallclimb.control.pd import PdTargets
from wallclimb.control.support import SupportGains
from wallclimb.control.touch_wall import TOUCH_STRENGTH_SHARE
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation

SAMPLE_TIMES_S = np.arange(0.1, 4.0, 0.13)


@pytest.fixture(params=["free wall", "grip limits"])
def states(request: pytest.FixtureRequest) -> list[tuple[float, np.ndarray, np.ndarray]]:
    """(time, feed-forward from C, controls from C) and the simulation at each sample time (computed
    once per process, see ``conftest.per_mutant``). With grip limits the effort solve has the hands'
    caps of a jug (``--grip-limits``) and the feet's ledge rows (``HoldPolicy.foot_ledge_rows``)."""
    limits = request.param == "grip limits"
    return per_mutant(f"hotpath-states-{request.param}", lambda: _live_states(limits))


def _live_states(grip_limits: bool = False) -> list[tuple[float, np.ndarray, np.ndarray]]:
    sim = ClimbSimulation(
        SimulationConfig(strategy=load_strategy("crosswise"), duration_s=5.0, grip_limits=grip_limits)
    )
    if grip_limits:  # the feet's one-sided ledge rows too, as in route mode
        sim.controller.holds.foot_ledge_rows = True
        sim.controller._grips_changed()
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
    py_metrics = np.array([pose_metric(mt[k], d.xquat) for mt in c.metrics for k in ("swing", "hold")])
    # Feed-forward and controls, from the same state.
    ctrl_before = d.ctrl.copy()
    hot.tick()
    c_ff = hot.feedforward.copy()
    c_ctrl = d.ctrl.copy()
    c_grip = hot.grip_force.copy()
    support = SupportOracle(c.support, hot.caps_n)
    py_ff = GravityCompensation(c.climber).limb_torques(d).copy() + support.torques(d, c.holding)
    for i, f in enumerate(c.fsms):
        if f.state.is_reaching:
            e = c.climber.effectors[i]
            py_ff[e.chain] += TouchWallOracle(c.touch).torques(d, e, hot.touch_bound)
    py_ctrl = np.zeros_like(c_ctrl)
    compose(c.pd, py_ff, py_ctrl)
    d.ctrl[:] = ctrl_before
    spring = c_ctrl - d.actuator_length - c_ff / c.pd.kp
    clipped = np.abs(spring) >= c.pd.spring_max * (1 - 1e-9)
    # Limits the effort solve had to respect (a linear row or a cap): its active set took rows in.
    bound = hot._h.sweeps > 0
    return (
        {"metrics": c_metrics, "ff": c_ff, "ctrl": c_ctrl, "grip": c_grip, "clipped": clipped, "bound": bound},
        {"metrics": py_metrics, "ff": py_ff, "ctrl": py_ctrl, "grip": support.grip_force.copy()},
    )


@pytest.mark.parametrize("key", ["metrics", "ff", "ctrl", "grip"])
def test_hot_path_equals_python_reference(states: list, key: str) -> None:
    # The effort solve's linear algebra (Cholesky, elimination) runs in another order in C than in
    # numpy: their forces agree to rounding (well under 1e-6 N), not to the last bit.
    tol = 1e-9 if key == "metrics" else 1e-6
    for c_out, py_out in states:
        np.testing.assert_allclose(c_out[key], py_out[key], rtol=tol, atol=tol)


def test_samples_include_bound_grip_forces() -> None:
    """With grip limits some sampled states have a grip at a limit (a cap or a ledge row), so the
    comparison covers the constrained solve, and some have none."""
    states = per_mutant("hotpath-states-grip limits", lambda: _live_states(True))
    bound = [c_out["bound"] for c_out, _ in states]
    assert any(bound) and not all(bound)


def test_least_norm_distribution_equals_python_reference() -> None:
    """``SupportGains(distribution="least-norm")``: the C hot path's other support solve."""
    sim = _edge_sim()
    c = sim.controller
    c.support.gains = SupportGains(distribution="least-norm")
    c.hot._h.distribution = 0
    for _ in range(30):
        sim.step_tick()
    _assert_same(sim)


def test_samples_include_bounded_springs(states: list) -> None:
    """Some sampled states have a DOF at its spring bound, so the comparison covers the clipping."""
    assert any(c_out["clipped"].any() for c_out, _ in states)
    assert not all(c_out["clipped"].all() for c_out, _ in states)


def test_feedforward_is_not_trivial(states: list) -> None:
    """The compared torques are real: the body's weight is being carried (tens of N m)."""
    assert max(float(np.abs(c_out["ff"]).max()) for c_out, _ in states) > 20.0
    assert max(float(np.abs(c_out["grip"][:, 2]).sum()) for c_out, _ in states) > 500.0


# --------------------------------------------------------------------------- edge cases, built states
def _edge_sim() -> ClimbSimulation:
    return ClimbSimulation(SimulationConfig(strategy=load_strategy("crosswise"), duration_s=1.0))


def _assert_same(sim: ClimbSimulation) -> None:
    c_out, py_out = _compare(sim)
    for key in ("ff", "ctrl", "grip", "metrics"):
        scale = max(1.0, float(np.abs(py_out[key]).max()))
        np.testing.assert_allclose(c_out[key], py_out[key], rtol=1e-6, atol=1e-9 * scale, err_msg=key)


@pytest.mark.parametrize("angle_deg", [170.0, 181.0, 200.0, 270.0, 350.0, 359.0])
def test_ball_targets_beyond_pi_take_the_short_way(angle_deg: float) -> None:
    """A ball joint's target turned more than 180 degrees from its pose: the error is the geodesic
    (MuJoCo's ``mju_subQuat``, through the Python reference), not the long way round."""
    from _climber_helpers import axis_angle_quat, quat_mul

    sim = _edge_sim()
    pd = sim.controller.pd
    rng = np.random.default_rng(int(angle_deg))
    balls = sim.climber.ball_joints
    pd.follow(np.arange(sim.climber.nu), False)  # every ball tracks its target
    for k, b in enumerate(balls):
        q = sim.data.qpos[b.qposadr : b.qposadr + 4]
        pd.quat[k] = quat_mul(q, axis_angle_quat(rng.normal(size=3), np.radians(angle_deg)))
    assert pd.ball_active.all()
    _assert_same(sim)
    # Beyond pi the two directions differ: the controls are not those of the long way round.
    if angle_deg > 180.0:
        assert np.abs(sim.data.ctrl).max() > 0.0


@pytest.mark.parametrize(
    "holding",
    [
        (True, False, False, False),  # one hand: a single point, the moment equations are singular
        (False, False, False, True),  # one foot: toe and heel, a line
        (True, True, False, False),  # two hands: a line
        (False, False, True, True),  # two feet
        (True, False, False, True),
        (False, False, False, False),  # nothing holds: no support at all
    ],
)
def test_singular_and_single_grip_layouts(holding: tuple[bool, ...]) -> None:
    sim = _edge_sim()
    c = sim.controller
    c.holding[:] = holding
    c._grips_changed()
    _assert_same(sim)
    c_out, _ = _compare(sim)
    if any(holding):
        assert np.abs(c_out["grip"][:, 2]).sum() > 100.0  # the weight is asked of the grips that hold
        assert np.all(c_out["grip"][~np.array(holding)] == 0.0)
    else:
        assert np.all(c_out["grip"] == 0.0)


def test_every_limb_reaching_at_once() -> None:
    """All four touch-wall forces at once (the chain masks of four effectors)."""
    sim = _edge_sim()
    c = sim.controller
    for i, e in enumerate(c.climber.effectors):
        c.pd.follow(e.chain, True)
        c.fsms[i].state = EndEffectorState.REACHED
    c.hot.set_reaching([0, 1, 2, 3])
    sim.data.qpos[0] -= 0.2  # away from the wall: every touch force is large
    mujoco.mj_forward(sim.model, sim.data)
    _assert_same(sim)
    assert np.abs(c.hot.touch_forces).min(axis=0).max() > 0.0
    assert (c.hot.touch_scale < 1.0).all()  # pulled 0.2 m off the wall: every force is bounded


def test_touch_bound_in_c_equals_python_reference_while_climbing() -> None:
    """Eq. 3's force and its strength bound, computed in C, on the live ticks of a crosswise climb where it
    scales a reaching limb's force: the feed-forward and the controls equal the Python reference
    (``TouchWallOracle.torques(..., bound)``: ``mj_applyFT``'s torques and ``strength_scale``), and the
    factor C reports is the reference's own ``strength_scale`` of the unscaled force."""
    sim = ClimbSimulation(SimulationConfig(strategy=load_strategy("crosswise"), duration_s=1.1))
    c, d, m = sim.controller, sim.data, sim.model
    hot = c.hot
    assert hot.touch_bound == TOUCH_STRENGTH_SHARE
    bounded = unbounded = 0
    while d.time < 1.05:
        assert sim.step_tick()
        reaching = [i for i, f in enumerate(c.fsms) if f.state.is_reaching]
        if not reaching:
            continue
        _assert_same(sim)  # ticks the C path again from this state
        for k, i in enumerate(reaching):
            e = c.climber.effectors[i]
            qfrc = np.zeros(m.nv)
            mujoco.mj_applyFT(
                m, d, TouchWallOracle(c.touch).force(d, e), np.zeros(3), d.site_xpos[e.site], e.body, qfrc
            )
            tau = c.climber.dof_to_actuator[e.chain] @ qfrc[6:]
            damping = m.actuator_biasprm[e.chain, 2] * d.actuator_velocity[e.chain]
            s = strength_scale(tau, damping, m.actuator_forcerange[e.chain, 1], TOUCH_STRENGTH_SHARE)
            assert hot.touch_scale[k] == pytest.approx(s, rel=1e-9, abs=1e-12)
            # Eq. 3's force, computed in C, is the reference's (mj_objectVelocity), times the factor.
            np.testing.assert_allclose(
                hot.touch_forces[k], s * TouchWallOracle(c.touch).force(d, e), rtol=1e-9, atol=1e-9
            )
            np.testing.assert_array_equal(hot.touch_points[k], d.site_xpos[e.site])
            bounded += s < 1.0
            unbounded += s == 1.0
    assert bounded >= 3 and unbounded > 10  # both branches of the bound were compared


# --------------------------------------------------------------------------- the PD targets' ramps
def _ramp_outputs(ramp: MoveRamp, pd: PdTargets, t_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(angle, quat) after the C ``advance`` and after the numpy ramp (``oracles/move_ramp.py``), same targets."""
    angle, quat = pd.angle.copy(), pd.quat.copy()
    done_c = ramp.advance(pd, t_s)
    c_out = pd.angle.copy(), pd.quat.copy()
    pd.angle[:], pd.quat[:] = angle, quat
    done_py = advance_reference(ramp, pd, t_s)
    assert done_c == done_py
    return (*c_out, pd.angle.copy(), pd.quat.copy())


def test_move_ramps_in_c_equal_python_reference_while_climbing() -> None:
    """Every Moving and Swinging ramp of a crosswise climb's first 2.5 s, at every tick: C's targets
    are numpy's (``oracles/move_ramp.py``) to rounding."""
    sim = ClimbSimulation(SimulationConfig(strategy=load_strategy("crosswise"), duration_s=2.5))
    c = sim.controller
    compared = moved = 0
    while sim.data.time < 2.5:
        assert sim.step_tick()
        for ramp in list(c._move_ramps.values()):
            before = c.pd.angle.copy()
            a_c, q_c, a_py, q_py = _ramp_outputs(ramp, c.pd, float(sim.data.time) + 0.5 * sim.config.control_dt_s)
            np.testing.assert_allclose(a_c, a_py, rtol=0, atol=1e-14)
            np.testing.assert_allclose(q_c, q_py, rtol=0, atol=1e-14)
            compared += 1
            moved += np.abs(a_c - before).max() > 1e-6
    assert compared > 100 and moved > 50  # real ramps, many ticks


@pytest.mark.parametrize("turn_rad", [0.0, 1e-3, 0.5, 2.5])
@pytest.mark.parametrize("profile", [MINIMUM_JERK, LINEAR])
def test_move_ramp_in_c_equals_python_reference_on_built_ramps(turn_rad: float, profile: int) -> None:
    """Built ramps of every ball joint of the body by ``turn_rad`` about a random axis (0 and 1e-3: the
    normalised blend for nearly the same orientation; 2.5: a goal on the other hemisphere, the short way)
    and every hinge: the C ramp equals the reference over the whole ramp, and arrives at the goal."""
    from _climber_helpers import axis_angle_quat, quat_mul

    sim = _edge_sim()
    pd, nu = sim.controller.pd, sim.climber.nu
    rng = np.random.default_rng(7)
    nb = len(sim.climber.ball_joints)
    qa = [pd.quat[k].copy() for k in range(nb)]
    qb = [-quat_mul(q, axis_angle_quat(rng.normal(size=3), turn_rad)) for q in qa]  # -q: the same rotation
    hinges = np.arange(0, nu, 3)
    start, goal = rng.uniform(-1, 1, len(hinges)), rng.uniform(-1, 1, len(hinges))
    ramp = MoveRamp(1.0, 0.4, hinges, start, goal, list(range(nb)), qa, qb, profile)
    for t_s in np.linspace(0.9, 1.5, 31):
        a_c, q_c, a_py, q_py = _ramp_outputs(ramp, pd, float(t_s))
        np.testing.assert_allclose(a_c, a_py, rtol=0, atol=1e-14)
        np.testing.assert_allclose(q_c, q_py, rtol=0, atol=1e-14)
        pd.angle[:], pd.quat[:] = a_c, q_c
    np.testing.assert_allclose(pd.angle[hinges], goal, atol=1e-15)
    for k in range(nb):
        assert abs(abs(float(pd.quat[k] @ qb[k])) - 1.0) < 1e-12


def test_route_modes_touch_target_force_goes_through_the_c_path() -> None:
    """A route's hold policy gives another force law (``TouchTargetControl``: to the target hold, not the wall):
    the C tick computes it from the target it was given and maps it to torques like the reference."""
    from wallclimb.control.touch_target import TouchTargetControl
    from wallclimb.routes import load_route

    sim = ClimbSimulation(
        SimulationConfig(strategy=load_strategy("crosswise"), duration_s=3.0, route=load_route("ladder"))
    )
    c, d = sim.controller, sim.data
    assert isinstance(c.touch, TouchTargetControl) and c.hot._touch_law is c.touch
    compared = 0
    while d.time < 3.0 - 1e-9 and compared < 40:
        assert sim.step_tick()
        reaching = [i for i, f in enumerate(c.fsms) if f.state.is_reaching]
        if reaching and c.touch.targets.get(c.climber.effectors[reaching[0]].name) is not None:
            _assert_same(sim)
            e = c.climber.effectors[reaching[0]]
            expected = TouchWallOracle(c.touch).force(d, e)
            np.testing.assert_allclose(c.hot.touch_forces[0], expected, rtol=1e-12, atol=1e-12)
            assert np.linalg.norm(expected) > 0.0
            compared += 1
    assert compared >= 10
