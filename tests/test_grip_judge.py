"""Grip strength's judge (``wc_grip_judge`` in the C kernel) against the grip rules written out here as a
readable oracle, on real climbing states: MuJoCo's constraint and contact forces, the wall's frame, each
hold's limit. The stepping loop wakes Python on this judge, so a judge that drifted from the rules would
let an over-loaded grip hold on."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wallclimb.climbing.loader import load_strategy
from wallclimb.routes import load_route
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation


def hand_excess(force_n: np.ndarray, normal: np.ndarray, pull_limit_n: float, friction: float) -> float:
    """How far (N) a hand's load exceeds what the hold carries (<= 0: it holds)."""
    fn = float(force_n @ normal)
    ft = force_n - fn * normal
    load = math.sqrt(float(ft @ ft) + max(0.0, -fn) ** 2)
    return load - pull_limit_n - friction * max(0.0, fn)


def foot_excess(
    force_n: np.ndarray, normal: np.ndarray, up: np.ndarray, friction: float, tolerance_n: float
) -> tuple[float, float]:
    """``(pull, slip)`` (N) of a foot on a ledge: pulled off beyond the ledge's friction, slid beyond friction."""
    fn = float(force_n @ normal)
    fu = float(force_n @ up)
    lateral = abs(float(force_n[1]))  # the across-face axis is the world's y for any tilt
    push_face, push_ledge = max(0.0, fn), max(0.0, fu)
    off = -fn - friction * push_ledge
    slip = max(-fu - friction * push_face, lateral - friction * (push_face + push_ledge))
    return off - tolerance_n, slip - tolerance_n


@pytest.mark.parametrize(
    "changes",
    [
        {"grip_limits": True},
        {"route": load_route("random:1000"), "wall_angle_deg": 25.0},
    ],
    ids=["free wall with grip limits", "a route on a +25 degree overhang"],
)
def test_the_kernels_judge_is_the_grip_rules_on_real_states(changes: dict[str, object]) -> None:
    sim = ClimbSimulation(SimulationConfig(strategy=load_strategy("crosswise"), duration_s=20.0, **changes))  # type: ignore[arg-type]
    strength = sim.controller.strength
    assert strength is not None
    load = strength.load
    frame = sim.controller.holds.frame
    tol = float(load.state.tolerance_n)
    assert tol == pytest.approx(0.02 * sim.controller.weight_n)
    rated = over = 0
    for k in range(6000):
        if not sim.step_tick():
            break
        if k % 7:
            continue
        strength.sync_limits()
        any_over = load.judge(sim.data)
        expect_over = False
        for i, e in enumerate(sim.climber.effectors):
            limit = sim.controller.holds.limits(i)
            if not sim.controller.holding[i] or limit is None:
                assert load.excess[i] == -np.inf and load.slip[i] == -np.inf
                continue
            force = load.grip_n[i] + load.contact_n[i]
            if e.name.endswith("hand"):
                want = (hand_excess(force, frame.normal, *limit), -math.inf)
            else:
                want = foot_excess(force, frame.normal, frame.up, limit[1], tol)
            scale = 1e-9 * (1.0 + float(np.abs(force).sum()))
            assert load.excess[i] == pytest.approx(want[0], abs=scale), (k, e.name)
            assert load.slip[i] == pytest.approx(want[1], abs=scale), (k, e.name)
            expect_over |= want[0] > scale or want[1] > scale
            rated += 1
            over += int(load.excess[i] > 0.0 or load.slip[i] > 0.0)
        if expect_over:
            assert any_over
    assert rated > 1000
    assert over > 0  # the states include over-loaded grips, not only comfortable ones


def test_the_grip_load_puts_each_point_where_its_equality_is() -> None:
    """A foot's toe and heel forces add up to its grip force; a hand has one point."""
    sim = ClimbSimulation(SimulationConfig(strategy=load_strategy("crosswise"), duration_s=2.0, grip_limits=True))
    load = sim.controller.strength.load  # type: ignore[union-attr]
    for _ in range(300):
        sim.step_tick()
    load.update(sim.data)
    np.testing.assert_array_equal(load.point_n.sum(axis=1), load.grip_n)
    feet = 0
    for i, e in enumerate(sim.climber.effectors):
        if e.name.endswith("hand"):
            assert not load.point_n[i, 1].any()
        elif sim.controller.holding[i]:
            assert np.linalg.norm(load.point_n[i], axis=1).min() > 0.0  # toe and heel both carry
            feet += 1
    assert feet
