"""Route mode's one-sided feet in the least-norm split (control/route_support.py), against the physics
of the split (the kept grips still give the body its desired force) and the C hot path's own output."""

from __future__ import annotations

import mujoco
import numpy as np

from oracles.support import SupportOracle
from test_route_mode import STILL
from wallclimb.climbing.loader import load_strategy
from wallclimb.routes import load_route
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation

FOOT = (2, 3)


def _sim() -> ClimbSimulation:
    config = SimulationConfig(strategy=load_strategy("crosswise"), duration_s=0.1, route=load_route("ladder"))
    return ClimbSimulation(config)


def _off_ledge(forces: list[tuple[float, float, float]], first: int, count: int, frame: object, mu: float) -> float:
    """How far (N) a foot's summed force would pull it off its ledge: -F_n - mu F_u+ (issue 10's foot rule)."""
    f = np.sum([forces[k] for k in range(first, first + count)], axis=0)
    return float(-(f @ frame.normal) - mu * max(0.0, f @ frame.up))  # type: ignore[attr-defined]


def _friction(rc: object) -> list[float]:
    return [float(rc.hold_friction[j]) for j in rc.held]  # type: ignore[attr-defined]


def test_a_foot_the_split_would_ask_to_pull_is_left_out_and_the_others_still_carry_the_body() -> None:
    sim = _sim()
    m, d = sim.model, sim.data
    mujoco.mj_forward(m, d)
    mujoco.mj_subtreeVel(m, d)
    rc = sim.route_holds
    assert rc is not None
    frame = rc.setup.frame
    mu = _friction(rc)
    support = sim.controller.support
    # Ask for the centre of mass 1 m behind the face: the split pulls the body hard towards the wall.
    sim.controller.hot.set_wall_distance(-1.0)
    full = (True, True, True, True)
    b = SupportOracle(support).desired_wrench(d)
    com = d.subtree_com[sim.climber.root_body].tolist()
    layout = support.layout(full)
    assert layout is not None
    forces = layout.forces(com, b)
    pulled = [
        i for i, _, first, count in layout.groups if i in FOOT and _off_ledge(forces, first, count, frame, mu[i]) > 0.0
    ]
    assert pulled, "the plain least-norm split should ask some foot to pull off its ledge here"
    key = rc.one_sided.active(d, full, frame.normal, frame.up, mu)
    assert all(not key[i] for i in pulled)
    assert key[0] and key[1]  # the hands stay
    kept = support.layout(key)
    assert kept is not None
    forces = kept.forces(com, b)
    # Independent truth: Newton's law for the kept grips, and no kept foot pulls.
    np.testing.assert_allclose(np.sum(forces, axis=0), b[:3], rtol=1e-9, atol=1e-6)
    for i, _, first, count in kept.groups:
        if i in FOOT:
            assert _off_ledge(forces, first, count, frame, mu[i]) <= 0.0


def test_the_hot_path_asks_a_dropped_foot_for_nothing() -> None:
    sim = _sim()
    rc = sim.route_holds
    assert rc is not None
    sim.controller.hot.set_wall_distance(-1.0)  # as above: the split would pull the feet off
    sim.step_tick()
    dropped = [i for i in FOOT if rc.one_sided.dropped_ticks[i] > 0]
    assert dropped
    for i in dropped:
        assert np.allclose(sim.controller.hot.grip_force[i], 0.0)  # the C solve's own per-effector force
    assert not np.allclose(sim.controller.hot.grip_force[0], 0.0)


def test_with_the_body_at_its_start_distance_no_foot_is_left_out() -> None:
    sim = _sim()
    rc = sim.route_holds
    assert rc is not None
    mujoco.mj_forward(sim.model, sim.data)
    full = (True, True, True, True)
    # Ask for the body farther from the wall than it is: every foot pushes.
    sim.controller.hot.set_wall_distance(0.6)
    frame = rc.setup.frame
    assert rc.one_sided.active(sim.data, full, frame.normal, frame.up, _friction(rc)) == full


def test_on_a_route_the_feet_carry_the_body_and_the_hands_little_more_than_its_balance() -> None:
    """``ROUTE_LEG_WEIGHT``: in a four-grip stance held still (from 1 s to 3 s, so the start has settled),
    MuJoCo's own grip constraint and contact forces hold at least 90 % of the body's weight up at the feet,
    on a vertical wall and on a +25 degree overhang (with the free wall's weight of 3 the hands carried 28 %
    and 18 %)."""
    for angle_deg in (0.0, 25.0):
        config = SimulationConfig(
            strategy=STILL, route=load_route("random:2000"), wall_angle_deg=angle_deg, duration_s=3.0
        )
        sim = ClimbSimulation(config)
        strength = sim.controller.strength
        assert strength is not None
        load = strength.load
        feet_share, hands_share = [], []
        while sim.data.time < 3.0 and sim.advance(None, 1):
            if sim.data.time > 1.0:
                up_n = (load.grip_n + load.contact_n)[:, 2]  # world z: what holds the body up
                hands_share.append(up_n[:2].sum() / sim.controller.weight_n)
                feet_share.append(up_n[2:].sum() / sim.controller.weight_n)
        assert sim.controller.holding.all()
        assert np.mean(feet_share) >= 0.9, (angle_deg, np.mean(feet_share))
        assert np.mean(hands_share) <= 0.1, (angle_deg, np.mean(hands_share))
