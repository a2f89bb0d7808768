"""Route mode's reaching against MuJoCo's own data: the pose aimed at a hold puts the effector there,
a limb lets go only while three others hold, and a reaching hand takes a higher hold."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from _climber_helpers import write_limb_pose
from wallclimb.climbing.loader import load_strategy
from wallclimb.control.reach_pose import ReachPose
from wallclimb.routes import load_route
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation


def _sim(route: str = "ladder", strategy: str = "crosswise", duration_s: float = 4.0, **kw: object) -> ClimbSimulation:
    config = SimulationConfig(strategy=load_strategy(strategy), duration_s=duration_s, route=load_route(route), **kw)  # type: ignore[arg-type]
    return ClimbSimulation(config)


@pytest.mark.parametrize("effector", [0, 3])
def test_the_pose_aimed_at_a_point_puts_the_effector_there_and_moves_only_its_limb(effector: int) -> None:
    sim = _sim(duration_s=0.1)
    m, d = sim.model, sim.data
    mujoco.mj_forward(m, d)
    e = sim.climber.effectors[effector]
    aim = d.site_xpos[e.site] + np.array([-0.05, 0.04, 0.10])  # 10 cm up, 4 cm across, 5 cm off the wall
    hinges, balls, miss = ReachPose(sim.climber).solve(d, effector, aim)
    assert miss < 3e-3
    # Independent check: write the solved joint values into a copy of the pose, run MuJoCo's kinematics.
    check = mujoco.MjData(m)
    check.qpos[:] = d.qpos
    write_limb_pose(m, check.qpos, hinges, balls, [b.qposadr for b in sim.climber.ball_joints])
    mujoco.mj_kinematics(m, check)
    assert np.linalg.norm(check.site_xpos[e.site] - aim) < 3e-3
    others = [o for o in sim.climber.effectors if o.name != e.name]
    for o in others:  # the rest of the body stays where it is
        np.testing.assert_allclose(check.site_xpos[o.site], d.site_xpos[o.site], atol=1e-9)
    for act, _ in hinges:  # within the joints' ranges
        lo, hi = m.jnt_range[m.actuator_trnid[act, 0]]
        assert lo - 1e-9 <= check.qpos[m.jnt_qposadr[m.actuator_trnid[act, 0]]] <= hi + 1e-9


@pytest.mark.parametrize("effector", [1, 2])
def test_a_straight_limb_aimed_nearer_its_root_bends_to_the_point(effector: int) -> None:
    """A straight limb is singular for shortening it: no first-order step moves the effector along the limb,
    and the hinge in its middle sits at its straight limit. Aimed at a point on the line from the limb's
    root to its effector, 15 cm nearer the root, the solve still puts the effector there (MuJoCo's kinematics)."""
    sim = _sim(duration_s=0.1)
    m, d = sim.model, sim.data
    e = sim.climber.effectors[effector]
    middle = next(
        int(sim.climber.dof_joint[a])
        for a in e.chain
        if m.jnt_type[sim.climber.dof_joint[a]] == mujoco.mjtJoint.mjJNT_HINGE
    )
    d.qpos[m.jnt_qposadr[middle]] = m.jnt_range[middle][0]  # the elbow / knee straight
    mujoco.mj_forward(m, d)
    root = d.xanchor[int(sim.climber.dof_joint[e.chain[0]])].copy()
    tip = d.site_xpos[e.site].copy()
    aim = tip + 0.15 * (root - tip) / np.linalg.norm(root - tip)
    hinges, balls, miss = ReachPose(sim.climber).solve(d, effector, aim)
    check = mujoco.MjData(m)
    check.qpos[:] = d.qpos
    write_limb_pose(m, check.qpos, hinges, balls, [b.qposadr for b in sim.climber.ball_joints])
    mujoco.mj_kinematics(m, check)
    assert np.linalg.norm(check.site_xpos[e.site] - aim) < 3e-3
    assert miss < 3e-3
    assert check.qpos[m.jnt_qposadr[middle]] > 0.3  # bent, within its range
    assert check.qpos[m.jnt_qposadr[middle]] <= m.jnt_range[middle][1] + 1e-9


def test_a_limb_lets_go_only_while_three_others_hold() -> None:
    for strategy in ("crosswise", "frog"):
        sim = _sim(strategy=strategy, duration_s=5.0)
        c = sim.controller
        names = [e.name for e in sim.climber.effectors]
        seen = 0
        checked = 0
        for _ in range(round(sim.config.duration_s / sim.config.control_dt_s)):
            if not sim.advance(None):
                break
            for t, name, ev in c.events[seen:]:
                if ev != "swinging" or t != sim.data.time:
                    continue
                # MuJoCo's own grip constraints: which of the other effectors hold now
                holding = [
                    o
                    for o, e in zip(names, sim.climber.effectors, strict=True)
                    if o != name and all(sim.data.eq_active[q] for q in e.grip_eqs)
                ]
                assert len(holding) >= 3, (t, name, holding)
                checked += 1
            seen = len(c.events)
        assert checked >= 3, strategy


@pytest.mark.parametrize("angle_deg", [0.0, 15.0])
def test_the_first_reaching_foot_takes_its_target_hold_within_a_second(angle_deg: float) -> None:
    sim = _sim(duration_s=4.0, wall_angle_deg=angle_deg)
    rc = sim.route_holds
    assert rc is not None
    i = 2  # the right foot: crosswise's first pair is the left hand and the right foot
    chosen = -1
    t_reached = None
    while sim.advance(None) and (t_reached is None or sim.controller.fsms[i].state.name != "FIXED"):
        if t_reached is None and sim.controller.fsms[i].state.name == "REACHED":
            t_reached, chosen = float(sim.data.time), int(rc.target[i])
    assert t_reached is not None and sim.data.time < 4.0
    assert chosen >= 0 and rc.setup.route.holds[chosen].z_m > rc.setup.route.holds[rc.setup.start[i]].z_m  # a step up
    assert sim.data.time - t_reached < 1.0 and rc.rereaches[i] == 0
    assert int(rc.held[i]) == chosen
    # the grip formed within the hold's capture radius, measured on MuJoCo's site and grip point
    e = sim.climber.effectors[i]
    point = rc.hold_points[chosen] + sim.model.geom_size[e.geom, 0] * rc.setup.frame.normal
    assert np.linalg.norm(sim.data.site_xpos[e.site] - point) <= rc.hold_radius_m[chosen]
