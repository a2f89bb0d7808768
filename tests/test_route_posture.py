"""Route mode's holding pose fitted to the grips, against MuJoCo's own kinematics and dynamics: the
solved poses keep every foot's grip with the body moved, a leg's Moving ends on time, and on the
overhang the centre of mass stays near its start distance from the face."""

from __future__ import annotations

import mujoco
import numpy as np

from _climber_helpers import write_limb_pose
from wallclimb.climbing.loader import load_strategy
from wallclimb.control.holding_posture import FEASIBLE_MISS_M, LIMITING, HoldingPosture
from wallclimb.control.reach_pose import ReachPose
from wallclimb.control.route_posture import MOVING_RAMP_S, SETTLE_S
from wallclimb.routes import load_route
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation


def _sim(route: str = "ladder", duration_s: float = 4.0, **kw: object) -> ClimbSimulation:
    config = SimulationConfig(
        strategy=load_strategy("crosswise"),
        duration_s=duration_s,
        route=load_route(route),
        **kw,  # type: ignore[arg-type]
    )
    return ClimbSimulation(config)


def test_the_fitted_poses_keep_every_limiting_grip_with_the_root_moved_up_the_face() -> None:
    sim = _sim(duration_s=0.1, wall_angle_deg=15.0)
    m, d = sim.model, sim.data
    mujoco.mj_forward(m, d)
    rc = sim.route_holds
    assert rc is not None
    frame = rc.setup.frame
    posture = HoldingPosture(sim.climber, ReachPose(sim.climber))
    holding = np.ones(4, dtype=bool)
    shift = posture.shift(d, holding, frame.normal, frame.up, 0.3)
    assert float(shift @ frame.up) > 0.0  # the start pose leaves room to rise
    # Independent check: every limb's solved pose written into one copy with the root shifted, MuJoCo's kinematics.
    check = mujoco.MjData(m)
    check.qpos[:] = d.qpos
    check.qpos[:3] += shift
    for i in range(4):
        hinges, balls = posture.pose(d, i, shift)
        write_limb_pose(m, check.qpos, hinges, balls, [b.qposadr for b in sim.climber.ball_joints])
    mujoco.mj_kinematics(m, check)
    for e in sim.climber.effectors:
        if any(e.name.endswith(end) for end in LIMITING):
            assert np.linalg.norm(check.site_xpos[e.site] - d.site_xpos[e.site]) <= FEASIBLE_MISS_M + 1e-6, e.name
    # the pelvis moved by the shift, up the tilted face
    np.testing.assert_allclose(check.xpos[sim.climber.root_body] - d.xpos[sim.climber.root_body], shift, atol=1e-9)


def test_a_legs_moving_ends_at_the_latest_when_the_ramp_to_the_fitted_pose_has_settled() -> None:
    sim = _sim(duration_s=6.0)
    sim.run()
    events = sim.controller.events
    entered: dict[str, float] = {}
    lengths = []
    for t, name, ev in events:
        if not name.endswith("foot"):  # on a vertical wall only the legs take the fitted pose
            continue
        if ev == "fixed" and name in entered:  # Moving -> Fixed, with nothing (a broken grip) between
            lengths.append(t - entered[name])
        entered.pop(name, None)
        if ev == "moving":
            entered[name] = t
    tick = sim.config.control_dt_s
    # no leg's Moving outlasts its ramp and settling (the strategy's move_limit is 1.5 s); those that
    # do not reach the strategy's own holding pose earlier end right then
    assert len(lengths) >= 4
    assert max(lengths) <= MOVING_RAMP_S + SETTLE_S + 2 * tick + 1e-9
    assert any(abs(x - (MOVING_RAMP_S + SETTLE_S)) <= 2 * tick + 1e-9 for x in lengths)


def test_on_the_overhang_the_centre_of_mass_stays_near_its_start_distance_from_the_face() -> None:
    # With the paper's fixed holding pose the centre of mass of this run drifted from 0.30 m to 0.94 m
    # from the face (and the climber fell at 7.2 s); with the fitted legs at most to 0.50 m (docs/routes.md).
    sim = _sim(route="beginner", duration_s=8.0, wall_angle_deg=15.0)
    rc = sim.route_holds
    assert rc is not None
    n = rc.setup.frame.normal
    mujoco.mj_forward(sim.model, sim.data)
    start = float(sim.data.subtree_com[sim.climber.root_body] @ n)
    farthest = start
    for _ in range(round(sim.config.duration_s / sim.config.control_dt_s)):
        if not sim.advance(None):
            break
        farthest = max(farthest, float(sim.data.subtree_com[sim.climber.root_body] @ n))
    assert farthest - start < 0.25, (start, farthest)
