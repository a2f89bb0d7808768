"""Route mode's bent-arm pull (``control/route_posture.py`` ``BENT_ARM_SPRING``): an arm in Moving towards the
strategy's bent-arm pose, which the closed chain of the grips cannot reach, pulls with a bounded spring, and the
feet carry the body. Checked on the controls MuJoCo's actuators receive and on MuJoCo's own grip and contact
forces, against the same climb with the spring unbounded."""

from __future__ import annotations

import numpy as np
import pytest

import wallclimb.control.route_posture as route_posture
from wallclimb.climbing.loader import load_strategy
from wallclimb.climbing.states import EndEffectorState
from wallclimb.routes import load_route
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation

HINGE_DOFS = ("elbow_flex", "wrist_flex")


def _climb(bound: float, monkeypatch: pytest.MonkeyPatch) -> tuple[float, float]:
    """Crosswise on ``random:2000`` (vertical wall, 1.75 m), 4 s tick by tick: the largest spring torque of an
    arm's elbow and wrist while its hand is in Moving with another grip holding (a fraction of the joint's
    strength, from the control: :math:`k_p (u - L) - \\tau_{ff}`), and the feet's mean share of what holds the
    body up from 1 s on (MuJoCo's grip constraint and contact forces, world z)."""
    monkeypatch.setattr(route_posture, "BENT_ARM_SPRING", bound)
    sim = ClimbSimulation(
        SimulationConfig(strategy=load_strategy("crosswise"), route=load_route("random:2000"), duration_s=4.0)
    )
    m, d, c = sim.model, sim.data, sim.controller
    strength = c.strength
    assert strength is not None
    kp, limit = m.actuator_gainprm[:, 0], m.actuator_forcerange[:, 1]
    arms = [
        np.array([a for a in e.chain if m.actuator(int(a)).name.endswith(HINGE_DOFS)]) for e in c.climber.effectors[:2]
    ]
    largest, feet, moving_ticks = 0.0, [], 0
    while d.time < 4.0 and sim.advance(None, 1):
        for i, acts in enumerate(arms):
            if c.fsms[i].state is EndEffectorState.MOVING and c.holding[i] and c.holding.sum() >= 2:
                spring = kp[acts] * (d.ctrl[acts] - d.actuator_length[acts]) - c.feedforward[acts]
                largest = max(largest, float(np.max(np.abs(spring) / limit[acts])))
                moving_ticks += 1
        if d.time > 1.0:
            up_n = (strength.load.grip_n + strength.load.contact_n)[:, 2]
            feet.append(up_n[2:].sum() / c.weight_n)
    assert not sim.metrics.fell
    assert moving_ticks > 500  # the hands spend much of the climb in Moving
    return largest, float(np.mean(feet))


def test_an_arm_pulling_towards_the_bent_arm_pose_is_bounded_and_the_feet_carry_the_body(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    bounded_spring, bounded_feet = _climb(route_posture.BENT_ARM_SPRING, monkeypatch)
    free_spring, free_feet = _climb(1.0, monkeypatch)
    assert bounded_spring <= route_posture.BENT_ARM_SPRING * (1 + 1e-9), bounded_spring
    assert free_spring > 0.5  # unbounded, the pose the grips cannot reach draws over half a joint's strength
    assert bounded_feet >= 0.85, bounded_feet
    assert free_feet <= 0.8, free_feet  # and the pull lifts the body off its legs onto the hands
