"""The target-hold planner on hand-built layouts whose answer is plain geometry, and the reach it uses
measured on the model (it scales with the body)."""

from __future__ import annotations

import numpy as np

from wallclimb.climbing.loader import load_strategy
from wallclimb.model.anthropometry import BodyDimensions
from wallclimb.routes import load_route
from wallclimb.routes.planner import REACH_FRACTION, STUCK_REACH_FRACTION, LimbGeometry, choose_hold
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation

R = 0.75
HAND = LimbGeometry("left_hand", root_yz=(0.2, 1.5), root_out_m=0.3, effector_yz=(0.3, 1.9), reach_m=R, body_y_m=0.0)
FOOT = LimbGeometry(
    "right_foot", root_yz=(-0.1, 1.0), root_out_m=0.3, effector_yz=(-0.15, 0.4), reach_m=0.9, body_y_m=0.0
)


def _within(limb: LimbGeometry, y: float, z: float) -> bool:
    ry, rz = limb.root_yz
    return bool(np.sqrt((y - ry) ** 2 + (z - rz) ** 2 + limb.root_out_m**2) <= REACH_FRACTION * limb.reach_m)


def _pick(
    limb: LimbGeometry,
    holds: list[tuple[float, float]],
    usable: list[bool] | None = None,
    free: list[bool] | None = None,
) -> int | None:
    yz = np.array(holds)
    n = len(holds)
    return choose_hold(
        limb,
        yz,
        np.ones(n, bool) if usable is None else np.array(usable),
        np.ones(n, bool) if free is None else np.array(free),
    )


def test_the_hand_takes_the_highest_hold_within_reach_not_one_beyond_it() -> None:
    near, far = (0.25, 1.5 + 0.55), (0.25, 1.5 + 0.85)  # 0.55 m up: within reach; 0.85 m: beyond 1.1 R
    assert _within(HAND, *near) and not _within(HAND, *far)
    assert _pick(HAND, [near, far]) == 0
    higher = (0.25, 1.5 + 0.6)
    assert _within(HAND, *higher)
    assert _pick(HAND, [near, far, higher]) == 2  # the higher of two in reach, same line


def test_the_hand_skips_holds_it_cannot_use_or_another_limb_has_or_across_the_body_line() -> None:
    good, taken, foot_only, across = (0.25, 2.0), (0.3, 2.05), (0.22, 2.08), (-0.15, 2.1)
    holds = [good, taken, foot_only, across]
    assert all(_within(HAND, *h) for h in holds)
    assert _pick(HAND, holds, usable=[True, True, False, True], free=[True, False, True, True]) == 0


def test_a_foot_only_takes_a_hold_well_below_its_hip() -> None:
    high, low = (-0.15, 0.85), (-0.15, 0.55)  # the hip is at 1.0 m: 0.15 m and 0.45 m below it
    assert _within(FOOT, *high) and _within(FOOT, *low)
    assert _pick(FOOT, [high, low]) == 1


def test_nothing_in_reach_is_none() -> None:
    assert _pick(HAND, [(0.25, 3.0), (0.2, 0.2)]) is None


def test_the_reach_is_measured_on_the_model_and_scales_with_the_body() -> None:
    reach = {}
    for h, m in ((1.75, 70.0), (1.95, 100.0)):
        config = SimulationConfig(
            strategy=load_strategy("crosswise"), duration_s=0.01, body=BodyDimensions(h, m), route=load_route("ladder")
        )
        sim = ClimbSimulation(config)
        rc = sim.route_holds
        assert rc is not None
        reach[h] = rc.reach_m
        # the arm's reach is at least the shoulder-to-hand distance of the (bent) start pose, in MuJoCo's data
        d = sim.data
        for i, e in enumerate(sim.climber.effectors):
            now = np.linalg.norm(d.site_xpos[e.site] - d.xanchor[rc._root_joint[i]])
            assert now <= reach[h][i] + 1e-9
    np.testing.assert_allclose(reach[1.95] / reach[1.75], 1.95 / 1.75, rtol=0.02)  # the body scales with height


def test_the_routes_top_hold_is_taken_once_in_reach_even_off_the_limbs_line() -> None:
    on_line, top = (0.28, 2.0), (0.55, 2.0)  # the same height; the top hold 0.27 m off the hand's line
    assert _within(HAND, *on_line) and _within(HAND, *top)
    yz, ones = np.array([on_line, top]), np.ones(2, bool)
    assert choose_hold(HAND, yz, ones, ones) == 0  # the planner's score alone: the hold on its line
    assert choose_hold(HAND, yz, ones, ones, goal=1) == 1  # the top hold (topped out = a hand holds it)
    beyond = np.array([on_line, (0.25, 2.5)])  # a top hold out of reach is not taken
    assert not _within(HAND, 0.25, 2.5)
    assert choose_hold(HAND, beyond, ones, ones, goal=1) == 0
    assert choose_hold(HAND, yz, ones, np.array([True, False]), goal=1) == 0  # nor one another limb has


def test_a_swing_looks_as_far_as_its_reach_fraction_says() -> None:
    ry, rz = HAND.root_yz
    gap = float(np.sqrt((1.15 * R) ** 2 - HAND.root_out_m**2))  # a hold 1.15 R from the shoulder in 3-D
    yz, ones = np.array([(ry, rz + gap)]), np.ones(1, bool)
    assert choose_hold(HAND, yz, ones, ones) is None  # beyond the swing's 1.1 R
    assert choose_hold(HAND, yz, ones, ones, reach_fraction=STUCK_REACH_FRACTION) == 0  # within 1.2 R
