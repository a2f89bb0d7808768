"""Route mode against MuJoCo's own data: holds in the scene, the start on the start holds, grip loads
that add up to MuJoCo's constraint force, capture radius, weak holds breaking and the limb reaching
again, a foot that cannot pull, a fall when no hold is strong enough, a limb with nowhere to go."""

from __future__ import annotations

import json
from pathlib import Path

import mujoco
import numpy as np
import pytest

from wallclimb.cli.main import main
from wallclimb.climbing.loader import load_strategy, parse_strategy
from wallclimb.control.grip_load import GripLoad
from wallclimb.routes import load_route, parse_route
from wallclimb.routes.route import KIND_COLOURS, Route
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation

STILL = parse_strategy('name = "still"\n[[rule]]\nwhen = ["start"]\ndelay = 1000\nthen = ["right_hand:swing"]\n')
"""A strategy that never swings within a test: every effector keeps holding."""


def _grid(kinds: str = "", extra: str = "", rows: int = 12, height_m: float = 4.0) -> Route:
    """A small ladder (4 columns, a row every 25 cm) on a low wall; ``kinds``: TOML ``[kinds.*]``."""
    holds = "".join(
        f'[[hold]]\nid = "r{r}c{c}"\ny = {y}\nz = {0.25 + 0.25 * r}\n'
        f'kind = "{"crimp" if (r, c) == (7, 0) else "jug"}"\n'
        for r in range(rows)
        for c, y in enumerate((-0.3, -0.15, 0.15, 0.3))
    )
    return parse_route(f'name = "grid"\n[wall]\nheight_m = {height_m}\n{kinds}{extra}{holds}')


def _sim(route: Route, strategy: str = "crosswise", duration_s: float = 2.0, **kw: object) -> ClimbSimulation:
    strat = STILL if strategy == "still" else load_strategy(strategy)
    return ClimbSimulation(SimulationConfig(strategy=strat, duration_s=duration_s, route=route, **kw))  # type: ignore[arg-type]


def _distance_to_hold(sim: ClimbSimulation, i: int, j: int) -> float:
    rc = sim.route_holds
    assert rc is not None
    e = sim.climber.effectors[i]
    radius = sim.model.geom_size[e.geom, 0]
    point = rc.hold_points[j] + radius * rc.setup.frame.normal
    return float(np.linalg.norm(sim.data.site_xpos[e.site] - point))


def test_holds_are_geoms_of_the_scene_coloured_by_kind_and_the_start_is_on_the_start_holds() -> None:
    route = load_route("beginner")
    sim = _sim(route, duration_s=0.1)
    m = sim.model
    for i, h in enumerate(route.holds):
        g = m.geom(f"hold_{i}")
        np.testing.assert_allclose(g.rgba[:3], KIND_COLOURS[h.kind], atol=1e-6)
        assert abs(g.pos[1] - h.y_m) < 1e-9 and abs(g.pos[2] - h.z_m) < 1e-9 and g.pos[0] < 0  # on the face
        assert g.contype == 0 and g.conaffinity == 0  # drawn only: the grips are constraints
    data = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, data, m.key("start").id)
    mujoco.mj_forward(m, data)
    rc = sim.route_holds
    assert rc is not None
    for i, j in enumerate(rc.setup.start):
        e = sim.climber.effectors[i]
        assert route.holds[j].usable_by(e.name)
        point = rc.hold_points[j] + m.geom_size[e.geom, 0] * rc.setup.frame.normal
        assert np.linalg.norm(data.site_xpos[e.site] - point) < 3e-3


def test_grip_and_contact_forces_add_up_to_mujocos_constraint_force_on_the_root() -> None:
    """The free joint's translational constraint force is the sum of every constraint force on the body."""
    sim = _sim(_grid(), duration_s=0.5)
    load = GripLoad(sim.climber)
    checked = 0
    for k in range(200):
        sim.step_tick()
        if k % 20:
            continue
        load.update(sim.data)
        total = load.grip_n.sum(axis=0) + load.contact_n.sum(axis=0)
        others = sum(
            1
            for c in sim.data.contact[: sim.data.ncon]
            if sim.climber.wall_geom not in (c.geom1, c.geom2)
            or {c.geom1, c.geom2} - {sim.climber.wall_geom} - {e.geom for e in sim.climber.effectors}
        )
        if others:
            continue  # a knee or the floor on the wall: not part of the effectors' loads
        np.testing.assert_allclose(total, sim.data.qfrc_constraint[:3], atol=1e-6 * sim.controller.weight_n)
        checked += 1
    assert checked >= 5


def test_a_weak_hold_breaks_after_the_break_time_and_the_hand_reaches_another_hold() -> None:
    # The right hand starts on a crimp that holds 0.02 body weights: it breaks once over-loaded > 0.1 s.
    route = _grid(kinds="[kinds.crimp]\nhand_pull_bw = 0.02\n")
    sim = _sim(route, strategy="still", duration_s=3.0)
    rc = sim.route_holds
    assert rc is not None
    weak = route.index("r7c0")
    assert rc.setup.start[0] == weak
    sim.run()
    events = [(t, ev) for t, e, ev in sim.controller.events if e == "right_hand"]
    names = [ev for _, ev in events]
    assert "grip_broke" in names and names.index("gave_up") == names.index("grip_broke") + 1
    t_break = events[names.index("grip_broke")][0]
    assert t_break > 0.1  # over-loaded from the start, it lasted the break time
    assert "holding" in names[names.index("grip_broke") :]
    assert rc.held[0] >= 0 and rc.held[0] != weak  # re-reached: holding another hold now
    assert _distance_to_hold(sim, 0, int(rc.held[0])) <= rc.hold_radius_m[rc.held[0]] + 0.01
    assert sim.summary()["grip_breaks"]["right_hand"] >= 1
    assert not sim.metrics.fell


def _pull_off_the_wall(sim: ClimbSimulation, effector: str, force_bw: float, seconds: float) -> None:
    """A deliberate push (a test's, like a user's in a viewer): pull one effector straight away from the wall."""
    e = sim.climber.effector(effector)
    weight = sim.climber.total_mass_kg * 9.81
    for _ in range(round(seconds / sim.config.control_dt_s)):
        sim.data.xfrc_applied[e.body, 0] = -force_bw * weight
        sim.step_tick()
    sim.data.xfrc_applied[e.body] = 0.0


@pytest.mark.parametrize("mode", ["route", "free wall --grip-limits", "free wall"])
def test_a_foot_cannot_pull_on_a_hold_but_a_hand_can(mode: str) -> None:
    route = _grid() if mode == "route" else None
    limits = mode.endswith("--grip-limits")
    sim = ClimbSimulation(SimulationConfig(strategy=STILL, duration_s=1.0, route=route, grip_limits=limits))
    for _ in range(50):
        sim.step_tick()
    _pull_off_the_wall(sim, "left_hand", 0.3, 0.4)
    broke_before = {e for _, e, ev in sim.controller.events if ev == "grip_broke"}
    _pull_off_the_wall(sim, "left_foot", 1.0, 0.4)
    broke = {e for _, e, ev in sim.controller.events if ev == "grip_broke"}
    if mode != "free wall":
        assert broke_before == set()  # the hand holds its jug under 0.3 bw (its limit: 1.0)
        assert "left_foot" in broke  # the same pull takes the foot off its hold
        assert sim.grip_strength is not None and sim.grip_strength.grip_breaks[3] >= 1
    else:
        assert broke == set() and sim.controller.holding.all()  # the paper's grips hold anything


def test_a_fall_when_no_hold_is_strong_enough_is_a_result() -> None:
    # Too weak: no hand can pull on any hold, and no hold has friction (a foot's sole on a frictional
    # ledge, resisting pitching at toe and heel, could otherwise hold the body by itself). On an overhang:
    # on a vertical wall the feet's two gripping points (toe and heel) carry the body's moment about them,
    # which grip strength's foot rule (the foot's total force) does not rate (docs/routes.md, "What does not work yet").
    weak = "".join(f"[kinds.{k}]\nhand_pull_bw = 0\nfriction = 0\n" for k in ("jug", "crimp", "foot"))
    route = _grid(kinds=weak)
    sim = _sim(route, strategy="still", duration_s=4.0, wall_angle_deg=15.0)
    summary = sim.run()
    assert summary["fell"] and summary["fall_time_s"] is not None
    assert summary["grip_breaks"]["right_hand"] >= 1 and summary["grip_breaks"]["left_hand"] >= 1
    assert not summary["diverged"]


def test_with_no_other_hold_in_reach_the_limb_keeps_its_hold_and_the_run_says_stuck() -> None:
    holds = [("rh", -0.28, 2.05, "jug"), ("lh", 0.28, 2.05, "jug"), ("rf", -0.17, 0.25, "foot")]
    holds += [("lf", 0.17, 0.25, "foot"), ("top", 0.0, 3.7, "jug")]
    text = 'name = "bare"\n[wall]\nheight_m = 4.0\n' + "".join(
        f'[[hold]]\nid = "{i}"\ny = {y}\nz = {z}\nkind = "{k}"\n' for i, y, z, k in holds
    )
    sim = _sim(parse_route(text), duration_s=3.0)
    summary = sim.run()
    assert summary["stuck"] and sum(summary["stuck_swings"].values()) >= 2
    assert summary["holds_used"] == 4 and not summary["fell"] and not summary["topped_out"]


def test_every_grip_is_within_its_holds_capture_radius_and_the_trajectory_records_holds(tmp_path: Path) -> None:
    code = main(["run", "--route", "ladder", "--duration", "2", "--out", str(tmp_path), "--no-video"])
    assert code == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    for key in ("route", "wall_angle_deg", "holds_used", "grip_breaks", "peak_grip_force_bw", "stuck"):
        assert key in summary
    assert summary["route"] == "ladder" and summary["wall_angle_deg"] == 0.0
    with np.load(tmp_path / "trajectory.npz") as f:
        pos, radius = f["hold_pos_m"], f["hold_radius_m"]
        held, target, holding, grip = f["held_hold"], f["target_hold"], f["holding"], f["grip_point_m"]
        assert len(f["hold_ids"]) == len(pos) == len(f["hold_kind"]) == 88
    assert (held[holding] >= 0).all() and (held[~holding] == -1).all()
    assert ((target == -1) | (held == -1)).all()  # a limb reaches for a hold only while it holds none
    rows, cols = np.nonzero(holding)
    offsets = np.linalg.norm(grip[rows, cols] - pos[held[rows, cols]], axis=1)
    assert (offsets <= radius[held[rows, cols]] + 0.035).all()  # + the effector's radius off the face


@pytest.mark.parametrize("angle_deg", [-20.0, 15.0])
def test_a_tilted_wall_its_holds_and_the_start_pose_share_the_walls_frame(angle_deg: float) -> None:
    route = load_route("ladder")
    sim = _sim(route, strategy="still", duration_s=0.2, wall_angle_deg=angle_deg)
    m, d = sim.model, sim.data
    mujoco.mj_forward(m, d)
    wall = sim.climber.wall_geom
    R = d.geom_xmat[wall].reshape(3, 3)
    face_normal = -R[:, 0]  # the box's -x face is the climbing face
    a = np.radians(angle_deg)
    np.testing.assert_allclose(face_normal, [-np.cos(a), 0.0, -np.sin(a)], atol=1e-9)
    half_thickness = m.geom_size[wall, 0]
    rc = sim.route_holds
    assert rc is not None
    for p in rc.hold_points:  # every hold lies on MuJoCo's wall face
        assert abs(float((d.geom_xpos[wall] - p) @ -face_normal) - half_thickness) < 1e-5  # MJCF numbers carry 6 digits
    for i, j in enumerate(rc.setup.start):  # the start pose holds the start holds
        assert _distance_to_hold(sim, i, j) < 3e-3
    sim.run()
    assert sim.metrics.max_wall_penetration_m < 0.02


def test_a_tilted_free_wall_and_an_angle_out_of_range_are_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["run", "--wall-angle-deg", "10", "--out", str(tmp_path / "a"), "--no-video"]) == 2
    assert "a tilted wall needs a route" in capsys.readouterr().err
    with pytest.raises(SystemExit) as info:
        main(["run", "--route", "ladder", "--wall-angle-deg", "45", "--out", str(tmp_path / "b")])
    assert info.value.code == 2
    assert "--wall-angle-deg: 45 is out of range; allowed: >= -30 and <= 30 degrees" in capsys.readouterr().err


def test_a_reach_that_does_not_arrive_tries_each_hold_in_reach_nearest_first_before_any_again() -> None:
    sim = _sim(load_route("ladder"), duration_s=0.01)
    rc = sim.route_holds
    assert rc is not None
    mujoco.mj_forward(sim.model, sim.data)
    i = 2  # the right foot: the ladder's grid leaves several holds within its reach
    site = sim.data.site_xpos[sim.climber.effectors[i].site]
    start = int(rc.held[i])
    taken = {int(rc.held[k]) for k in range(4) if k != i}
    t = float(sim.data.time)
    assert rc._plan(i, t, nearest=True, avoid=start)
    visited = [int(rc.target[i])]
    for _ in range(40):  # what _observe_reaching does each time a reach has not arrived in time
        rc._tried[i].add(visited[-1])
        assert rc._plan(i, t, nearest=True, avoid=visited[-1])
        visited.append(int(rc.target[i]))
        if visited[-1] in visited[:-1]:
            break
    first_round = visited[:-1]
    assert len(first_round) >= 3 and len(set(first_round)) == len(first_round)  # no hold twice in a round
    assert not taken & set(first_round)  # never another limb's hold
    ey, ez, _ = rc.setup.frame.face(site)
    face = [float(np.hypot(rc.hold_yz[j, 0] - ey, rc.hold_yz[j, 1] - ez)) for j in first_round[1:]]
    assert face == sorted(face)  # each next try the nearest one left (on the face)
    hip = sim.data.xanchor[rc._root_joint[i]]
    assert all(np.linalg.norm(rc.hold_points[j] - hip) <= 1.15 * rc.reach_m[i] + 0.05 for j in first_round)
    assert visited[-1] in first_round and rc._tried[i] == set()  # every one tried: the round starts again
