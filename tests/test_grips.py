"""Holding (issue item 4, paper Sec. VI): a runtime-switched point constraint freezes the effector.

Truths: MuJoCo's ``site_xpos`` / ``xquat`` while it simulates the body hanging and being pushed, its
constraint list (``efc_type``), and its applied-force buffers (``qfrc_applied``, ``xfrc_applied``,
``qfrc_actuator`` on the free root's DOFs) during a climbing run.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from _climber_helpers import fresh_model, grip_equalities, keyframe_data, quat_mul, rotation_vector, warnings_set
from wallclimb.climbing.loader import load_strategy
from wallclimb.control.grips import Grips
from wallclimb.control.pd import apply_gains, reference_scaled_gains
from wallclimb.model.climber import ClimberModel
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation


def _hanging(effector: str) -> tuple[mujoco.MjModel, mujoco.MjData, ClimberModel, Grips]:
    model = fresh_model()
    apply_gains(model, reference_scaled_gains(model))
    data = keyframe_data(model)
    climber = ClimberModel(model)
    grips = Grips(climber)
    for e in climber.effectors:
        grips.release(data, e)
    data.ctrl[:] = data.actuator_length  # PD holds the start posture; nothing carries the body but the grip
    return model, data, climber, grips


def _rotation_axis(q0: np.ndarray, q1: np.ndarray) -> tuple[np.ndarray, float]:
    """World-frame axis and angle of the rotation from orientation q0 to q1."""
    inv = np.array([q0[0], -q0[1], -q0[2], -q0[3]])
    rv = rotation_vector(quat_mul(q1, inv))
    angle = float(np.linalg.norm(rv))
    return rv / max(angle, 1e-12), angle


@pytest.mark.parametrize("effector", ["right_hand", "left_hand", "right_foot", "left_foot"])
def test_holding_freezes_the_grip_while_the_body_swings_and_is_pushed(effector: str) -> None:
    model, data, climber, grips = _hanging(effector)
    e = climber.effector(effector)
    point = grips.hold(data, e)
    np.testing.assert_allclose(point, data.site_xpos[e.site])
    np.testing.assert_allclose(grips.grip_point(e), point)
    assert grips.is_holding(data, e)
    eqs = grip_equalities(model, effector)
    assert sorted(eqs) == sorted(e.grip_eqs)
    assert all(data.eq_active[eqs]) and sum(data.eq_active) == len(eqs)
    held_sites = [model.eq_obj1id[i] for i in eqs]
    held_at = data.site_xpos[held_sites].copy()
    mujoco.mj_forward(model, data)
    assert np.sum(data.efc_type[: data.nefc] == mujoco.mjtConstraint.mjCNSTR_EQUALITY) == 3 * len(eqs)
    quat0 = data.xquat[e.body].copy()
    com0 = data.subtree_com[climber.root_body].copy()
    worst = 0.0
    turned = []
    for i in range(500):
        # 0.5 s hanging from one grip under gravity, pushed sideways for the first 0.2 s.
        data.xfrc_applied[climber.root_body] = (0.0, 100.0, 0.0, 0.0, 0.0, 0.0) if i < 200 else 0.0
        mujoco.mj_step(model, data)
        worst = max(worst, float(np.abs(data.site_xpos[held_sites] - held_at).max()))
        turned.append(_rotation_axis(quat0, data.xquat[e.body]))
    assert warnings_set(data) == {}
    assert np.linalg.norm(data.subtree_com[climber.root_body] - com0) > 0.05  # the body did move a lot
    assert worst < 5e-3, f"the grip let a held point slide {worst * 1000:.1f} mm"
    axis, angle = max(turned, key=lambda t: t[1])
    if len(eqs) == 1:
        # A hand is held at one point: it turns freely about the grip (a point constraint, not a weld).
        assert np.degrees(angle) > 5.0
    else:
        # A foot is held at toe and heel: it may only roll about the line through them.
        assert np.degrees(angle) > 1.0
        line = held_at[0] - held_at[1]
        assert abs(axis @ line) / np.linalg.norm(line) > 0.99, (axis, line)
    # On release the effector moves away freely.
    grips.release(data, e)
    assert not grips.is_holding(data, e)
    assert not data.eq_active[eqs].any()
    data.xfrc_applied[:] = 0.0
    at_release = data.site_xpos[e.site].copy()
    mujoco.mj_step(model, data, nstep=200)
    assert np.linalg.norm(data.site_xpos[e.site] - at_release) > 0.05
    mujoco.mj_forward(model, data)
    assert np.sum(data.efc_type[: data.nefc] == mujoco.mjtConstraint.mjCNSTR_EQUALITY) == 0


def test_hold_at_a_given_point_pulls_the_site_there() -> None:
    model, data, climber, grips = _hanging("right_hand")
    e = climber.effector("right_hand")
    left = climber.effector("left_hand")
    grips.hold(data, left)  # a second grip, so the body hangs still
    target = data.site_xpos[e.site] + (0.0, 0.004, -0.004)
    np.testing.assert_allclose(grips.hold(data, e, target), target)
    mujoco.mj_step(model, data, nstep=300)
    np.testing.assert_allclose(data.site_xpos[e.site], target, atol=2e-3)
    np.testing.assert_allclose(data.site_xpos[e.grip_site], target, atol=1e-12)


def test_grips_only_switch_their_own_constraint() -> None:
    model = fresh_model()
    data = keyframe_data(model)
    climber = ClimberModel(model)
    grips = Grips(climber)
    before = data.eq_active.copy()
    e = climber.effector("left_foot")
    grips.release(data, e)
    changed = np.flatnonzero(data.eq_active != before)
    np.testing.assert_array_equal(changed, sorted(grip_equalities(model, "left_foot")))
    grips.hold(data, e)
    np.testing.assert_array_equal(data.eq_active, before)


def test_no_force_on_the_root_or_any_body_during_a_climb() -> None:
    """The climber moves by joint torques only: nothing is applied to the free root or to a body."""
    sim = ClimbSimulation(SimulationConfig(strategy=load_strategy("crosswise"), duration_s=1.2))
    d = sim.data
    holding_changes = 0
    last = sim.controller.holding.copy()
    for _ in range(round(1.2 / sim.config.control_dt_s)):
        assert sim.step_tick()
        assert not d.qfrc_applied.any()
        assert not d.xfrc_applied.any()
        holding_changes += int(np.any(sim.controller.holding != last))
        last = sim.controller.holding.copy()
    assert holding_changes >= 1  # grips were switched during the run (released for a swing)


def test_no_actuator_can_act_on_the_root() -> None:
    """Structurally: every actuator drives one hinge or ball joint of the body, none the free root
    (so no controller output, whatever its value, can push the root; a root motor fails this)."""
    model = fresh_model()
    free = [j for j in range(model.njnt) if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE]
    assert len(free) == 1
    for a in range(model.nu):
        assert int(model.actuator_trntype[a]) == int(mujoco.mjtTrn.mjTRN_JOINT), model.actuator(a).name
        j = model.actuator_trnid[a, 0]
        assert int(model.jnt_type[j]) in (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_BALL)), (
            model.actuator(a).name
        )
        assert j not in free
