"""The live session behind the studio and the viewer, driven directly (no front-end).

Edits take effect when the issue says (a delay at the rule's next firing, a timing at the limb's next
state change, a pose at the next entry into its state), a push is a 0.2 s force on the torso only,
a recorded run is a trajectory `wallclimb replay` reads, and a saved strategy replays the session's
climb from a reset bit for bit through `wallclimb run`.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from wallclimb.climbing.loader import load_strategy
from wallclimb.climbing.states import EndEffectorState
from wallclimb.control.config import PRESETS
from wallclimb.control.controller import ClimbController
from wallclimb.errors import WallclimbError
from wallclimb.outputs.report import plot_run
from wallclimb.outputs.trajectory import load_trajectory
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.live import LiveSession
from wallclimb.simulation.push import PUSH_DURATION_S
from wallclimb.simulation.simulator import ClimbSimulation

S = EndEffectorState


def _session(tmp_path: Path, strategy: str = "crosswise") -> LiveSession:
    config = SimulationConfig(strategy=load_strategy(strategy), duration_s=3600.0)
    return LiveSession(config, strategies_dir=tmp_path / "strategies", out_dir=tmp_path / "runs", plot=plot_run)


def _tick_until(s: LiveSession, condition, limit: int = 5000) -> None:  # type: ignore[no-untyped-def]
    for _ in range(limit):
        if condition():
            return
        assert s.tick(1) == 1, "the climb ended before the condition held"
    raise AssertionError("condition never held")


def test_saved_strategy_replays_the_session_climb_exactly(tmp_path: Path) -> None:
    with _session(tmp_path) as s:
        s.set_rule_delay(1, 0.35)
        s.set_timing("left_foot", "give_up", 1.1)
        s.set_pose_angle("hands", "swing", "elbow_flex", 25.0)
        s.tick(200)  # the edits act on the running climb too
        s.reset()
        assert s.snapshot.time_s == 0.0
        ticks = 1200
        assert s.tick(ticks) == ticks
        saved = s.save_strategy("edited")
        folder = s.record().result(timeout=60)
    assert saved == tmp_path / "strategies" / "edited.toml"
    duration = ticks * s._config.control_dt_s
    out = tmp_path / "cli-run"
    subprocess.run(
        [sys.executable, "-m", "wallclimb.cli.main", "run", "--strategy", str(saved), "--duration", repr(duration),
         "--no-video", "--out", str(out)],
        check=True, capture_output=True, text=True,
    )  # fmt: skip
    studio = load_trajectory(folder / "trajectory.npz")
    batch = load_trajectory(out / "trajectory.npz")
    assert studio.time_s[-1] == batch.time_s[-1] == pytest.approx(duration)
    assert studio.qpos.tobytes() == batch.qpos.tobytes()  # bit-identical climbs
    # ... and the edits mattered: the built-in strategy climbs differently.
    plain = ClimbSimulation(SimulationConfig(strategy=load_strategy("crosswise"), duration_s=duration))
    plain.run()
    assert not np.array_equal(plain.data.qpos, batch.qpos[-1])


def test_rule_delay_edit_applies_at_the_rules_next_firing(tmp_path: Path) -> None:
    with _session(tmp_path) as s:
        c = s.sim.controller
        s.set_rule_delay(1, 0.9)  # crosswise rule 2: when left_hand + right_foot hold, wait, swing the others
        _tick_until(s, lambda: any(i == 1 for _, i in c.manager.fired))
        fired_s = next(t for t, i in c.manager.fired if i == 1)
        held = [t for t, e, ev in c.events if ev == "holding" and e in ("left_hand", "right_foot")]
        assert fired_s - max(held) == pytest.approx(0.9, abs=s._config.control_dt_s + 1e-9)


def test_timing_edit_waits_for_the_limbs_next_state_change(tmp_path: Path) -> None:
    with _session(tmp_path) as s:
        fsm = s.sim.controller.fsms[1]  # left_hand, which crosswise swings first
        _tick_until(s, lambda: fsm.state is S.SWINGING)
        before = fsm.timing
        s.set_timing("left_hand", "give_up", 0.05)
        s.tick(50)  # 0.1 s into the swing: the old give_up (1.5 s) still rules it
        assert fsm.timing is before
        assert fsm.give_ups == 0
        _tick_until(s, lambda: fsm.state is not S.SWINGING)
        assert fsm.timing.give_up == 0.05
        assert s.strategy.timing("left_hand").give_up == 0.05


def _swing_goal(c: ClimbController, effector: int, actuator: int) -> float:
    """The PD target effector ``effector``'s Swinging heads for at ``actuator`` (the end of its ramp)."""
    acts, angles, _, _ = c._pose_targets[effector]["swing"]
    return float(angles[list(acts).index(actuator)])


def test_pose_edit_takes_effect_at_the_next_swing(tmp_path: Path) -> None:
    """crosswise ramps Swinging's target (``swing_ramp``): the edit changes where the next swing's ramp
    goes, never the swing under way, and the PD target then arrives at the edited angle."""
    with _session(tmp_path) as s:
        c = s.sim.controller
        fsm = c.fsms[1]
        elbow = s.model.actuator("left_elbow_flex").id
        _tick_until(s, lambda: fsm.state is S.SWINGING)
        old_goal = _swing_goal(c, 1, elbow)
        assert old_goal != pytest.approx(math.radians(60.0))
        s.set_pose_angle("hands", "swing", "elbow_flex", 60.0)
        s.tick(20)
        assert _swing_goal(c, 1, elbow) == old_goal  # not retargeted halfway
        _tick_until(s, lambda: fsm.state is not S.SWINGING)
        _tick_until(s, lambda: fsm.state is S.SWINGING)
        assert _swing_goal(c, 1, elbow) == pytest.approx(math.radians(60.0))
        _tick_until(s, lambda: fsm.state is not S.SWINGING or c.pd.angle[elbow] == pytest.approx(math.radians(60.0)))
        assert fsm.state is S.SWINGING
        assert c.pd.angle[elbow] == pytest.approx(math.radians(60.0))


def test_push_is_a_force_on_the_torso_for_its_duration_only(tmp_path: Path) -> None:
    with _session(tmp_path) as pushed, _session(tmp_path / "twin") as twin:
        for s in (pushed, twin):
            s.tick(500)
        torso = pushed.sim.climber.torso_body
        pushed.push("back", 400.0)
        dt = pushed._config.control_dt_s
        pushed.tick(25)
        twin.tick(25)
        applied = pushed.data.xfrc_applied
        np.testing.assert_array_equal(applied[torso], [-400.0, 0, 0, 0, 0, 0])
        assert not np.delete(applied, torso, axis=0).any()  # no other body, never the root
        assert pushed.snapshot.pushing
        n = round(PUSH_DURATION_S / dt)
        pushed.tick(n - 25)
        twin.tick(n - 25)
        assert not pushed.data.xfrc_applied.any()
        assert not pushed.snapshot.pushing
        com_pushed = pushed.data.subtree_com[0][0]
        com_twin = twin.data.subtree_com[0][0]
        assert com_pushed < com_twin - 0.005  # pushed away from the wall (which is at +x)


def test_pause_step_and_real_time_pacing(tmp_path: Path) -> None:
    with _session(tmp_path) as s:
        s.start()
        s.pause().result(timeout=10)
        t0 = s.snapshot.time_s
        time.sleep(0.3)
        assert s.snapshot.time_s == t0
        s.step().result(timeout=10)
        assert s.snapshot.time_s == pytest.approx(t0 + s._config.control_dt_s)
        s.set_speed(0.5).result(timeout=10)
        s.resume().result(timeout=10)
        wall0, sim0 = time.perf_counter(), s.snapshot.time_s
        time.sleep(1.0)
        wall, sim = time.perf_counter() - wall0, s.snapshot.time_s - sim0
        assert 0 < sim <= 0.5 * wall + 0.05  # paced: never faster than asked (slower only on a loaded machine)
        assert s.running


def test_record_writes_a_run_that_replay_reads(tmp_path: Path) -> None:
    with _session(tmp_path) as s:
        s.tick(250)
        s.push("left", 200.0)
        s.tick(50)
        folder = s.record().result(timeout=60)
    assert folder.parent == tmp_path / "runs"
    summary = json.loads((folder / "summary.json").read_text())
    traj = load_trajectory(folder / "trajectory.npz")
    assert (folder / "climb.png").stat().st_size > 0
    assert load_strategy(folder / "strategy.toml") == s.strategy
    assert traj.time_s[-1] == pytest.approx(300 * s._config.control_dt_s)
    assert summary["duration_s"] == pytest.approx(traj.time_s[-1])
    assert summary["studio"] == {"pushes": 1, "edited_live": False}
    video = tmp_path / "replay.mp4"
    done = subprocess.run(
        [sys.executable, "-m", "wallclimb.cli.main", "replay", str(folder / "trajectory.npz"), "--out", str(video)],
        capture_output=True, text=True,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert video.stat().st_size > 0


def test_strategy_switch_restarts_from_the_start_pose(tmp_path: Path) -> None:
    with _session(tmp_path) as s:
        start_qpos = s.data.qpos.copy()
        s.tick(300)
        s.select_strategy("frog")
        assert s.strategy.name == "frog"
        assert s.snapshot.time_s == 0.0
        np.testing.assert_array_equal(s.data.qpos, start_qpos)
        assert s.sim.controller.strategy == load_strategy("frog")


def test_controller_switch_restarts_with_the_papers_laws(tmp_path: Path) -> None:
    with _session(tmp_path) as s:
        start_qpos = s.data.qpos.copy()
        assert s.controller_name == "default"
        s.tick(300)
        s.select_controller("paper").result(timeout=30)
        assert s.controller_name == "paper" and s.sim.config.controller.name == "paper"
        assert s.snapshot.time_s == 0.0
        np.testing.assert_array_equal(s.data.qpos, start_qpos)
        # the same as a fresh session of the paper's laws, tick for tick
        s.tick(200)
        paper = SimulationConfig(strategy=load_strategy("crosswise"), duration_s=3600.0, controller="paper")
        with LiveSession(paper, strategies_dir=tmp_path / "p", out_dir=tmp_path / "pruns") as fresh:
            fresh.tick(200)
            np.testing.assert_array_equal(s.data.qpos, fresh.data.qpos)
        with pytest.raises(WallclimbError, match="unknown; allowed: default, paper"):
            s.select_controller("papr")
        assert s.controller_name == "paper"


def test_catalogue_offers_the_folders_files(tmp_path: Path) -> None:
    with _session(tmp_path) as s:
        s.save_strategy("mine.toml")
        assert "mine.toml" in s.catalogue.names()
        s.select_strategy("mine.toml")
        assert s.strategy.name == "mine"


@pytest.mark.parametrize(
    ("call", "args"),
    [
        ("set_timing", ("left_hand", "give_up", -1.0)),
        ("set_timing", ("left_hand", "give_up", float("nan"))),
        ("set_timing", ("left_hand", "reach_tolerance", 4.0)),
        ("set_timing", ("left_paw", "give_up", 1.0)),
        ("set_timing", ("left_hand", "give_upp", 1.0)),
        ("set_rule_delay", (0, -0.5)),
        ("set_rule_delay", (7, 0.5)),
        ("set_pose_angle", ("hands", "swing", "elbow_flex", 200.0)),
        ("set_pose_angle", ("hands", "swing", "knee_flex", 20.0)),
        ("set_pose_angle", ("tails", "swing", "elbow_flex", 20.0)),
        ("push", ("up", 100.0)),
        ("push", ("back", 0.0)),
        ("push", ("back", 1e9)),
        ("set_speed", (0.0,)),
        ("save_strategy", ("",)),
        ("save_strategy", ("../outside",)),
        ("save_strategy", ("/tmp/absolute",)),
        ("save_strategy", ("sub/dir",)),
        ("save_strategy", (".hidden",)),
        ("select_strategy", ("no-such-strategy",)),
    ],
)
def test_bad_input_is_refused_and_changes_nothing(tmp_path: Path, call: str, args: tuple[object, ...]) -> None:
    with _session(tmp_path) as s:
        s.tick(10)
        before = s.strategy
        timings = [f.timing for f in s.sim.controller.fsms]
        with pytest.raises(WallclimbError) as info:
            getattr(s, call)(*args)
        assert "\n" not in str(info.value)
        assert s.strategy == before
        assert [f.timing for f in s.sim.controller.fsms] == timings
        assert s.tick(5) == 5  # the session goes on
    assert not (tmp_path / "outside.toml").exists()
    assert not any((tmp_path / "strategies").glob("*")) if (tmp_path / "strategies").exists() else True


def test_a_route_session_replays_after_reset(tmp_path: Path) -> None:
    from wallclimb.routes import load_route

    config = SimulationConfig(strategy=load_strategy("frog"), duration_s=3600.0, route=load_route("ladder"))
    with LiveSession(config, strategies_dir=tmp_path, out_dir=tmp_path / "runs") as s:
        s.tick(300)
        s.reset()
        s.tick(800)
        qpos, t = s.data.qpos.copy(), float(s.data.time)
    batch = ClimbSimulation(SimulationConfig(strategy=load_strategy("frog"), duration_s=t, route=load_route("ladder")))
    batch.run()
    assert batch.data.time == t
    assert batch.data.qpos.tobytes() == qpos.tobytes()


def test_a_route_session_publishes_each_swinging_limbs_target_hold(tmp_path: Path) -> None:
    """On a tilted route the snapshot carries, per limb, the hold it reaches for: a hold of the route on the
    tilted face, usable by that limb; the studio's scene rings exactly those points (scaled 0 elsewhere)."""
    import viser

    from wallclimb.routes import load_route
    from wallclimb.studio.scene import StudioScene

    route = load_route("ladder")
    angle = 15.0
    a = math.radians(angle)
    up, across = np.array([-math.sin(a), 0.0, math.cos(a)]), np.array([0.0, 1.0, 0.0])
    holds = {h.id: h.y_m * across + h.z_m * up for h in route.holds}  # the face tilted about its bottom edge
    config = SimulationConfig(strategy=load_strategy("crosswise"), duration_s=3600.0, route=route, wall_angle_deg=angle)
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        with LiveSession(config, strategies_dir=tmp_path, out_dir=tmp_path / "runs") as s:
            assert s.wall_angle_deg == angle
            scene = StudioScene(server, s.model, s.wall_angle_deg)
            _tick_until(s, lambda: any(p is not None for p in s.snapshot.target_points))
            snap = s.snapshot
            assert len(snap.target_points) == 4
            effectors = [e.name for e in s.sim.climber.effectors]
            for name, state, point in zip(effectors, snap.states, snap.target_points, strict=True):
                if point is None:
                    continue
                assert state in (S.SWINGING, S.REACHED, S.GAVE_UP), (name, state)
                match = [hid for hid, p in holds.items() if np.allclose(point, p, atol=1e-9)]
                assert len(match) == 1, (name, point)
                assert next(h for h in route.holds if h.id == match[0]).usable_by(name)
            scene.update(snap)
            shown = np.asarray(scene._targets.batched_scales)
            assert shown.tolist() == [float(p is not None) for p in snap.target_points]
            pelvis = snap.xpos[s.sim.climber.root_body]
            for k, p in enumerate(snap.target_points):
                if p is not None:  # drawn where the hold is, in the follow camera's shifted scene
                    np.testing.assert_allclose(
                        np.asarray(scene._targets.batched_positions)[k], np.asarray(p) - pelvis, atol=1e-5
                    )
    finally:
        server.stop()


def test_off_routes_there_are_no_targets(tmp_path: Path) -> None:
    with _session(tmp_path) as s:
        s.tick(400)
        assert s.snapshot.target_points == ()


def test_the_desktop_viewer_draws_a_disc_on_the_face_at_each_target_hold(tmp_path: Path) -> None:
    import mujoco

    from wallclimb.routes import load_route
    from wallclimb.studio.desktop import DesktopView

    angle = -20.0
    config = SimulationConfig(
        strategy=load_strategy("frog"), duration_s=3600.0, route=load_route("ladder"), wall_angle_deg=angle
    )
    with LiveSession(config, strategies_dir=tmp_path, out_dir=tmp_path / "runs") as s:
        _tick_until(s, lambda: any(p is not None for p in s.snapshot.target_points))
        scn = mujoco.MjvScene(s.model, maxgeom=16)
        DesktopView(s)._draw_targets(scn)
        targets = [np.asarray(p) for p in s.snapshot.target_points if p is not None]
        assert scn.ngeom == len(targets)
        a = math.radians(angle)
        normal = np.array([-math.cos(a), 0.0, -math.sin(a)])
        for geom, p in zip(scn.geoms[: scn.ngeom], targets, strict=True):
            assert geom.type == mujoco.mjtGeom.mjGEOM_CYLINDER
            assert np.linalg.norm(geom.pos - p) < 0.01  # at the hold, a few mm in front of the face
            np.testing.assert_allclose(geom.mat[:, 2], -normal, atol=1e-9)  # its axis across the face


def test_the_sessions_controller_is_its_configs_like_a_batch_run(tmp_path: Path) -> None:
    """The controller's tuning is the session's ``SimulationConfig.controller``: a frog climb with the
    hang weight off and ``hang_m`` 0.15 is bit for bit the batch run of the same configuration, and
    unlike the default controller's; a moved key is no timing to edit (one line naming where it lives)."""
    ticks = 1500  # 3 s: frog's first hang on its hands alone is at about 1.3-2 s
    controller = PRESETS["default"].with_values(hang_effort_weight=0.0, hang_m=0.15)
    config = SimulationConfig(strategy=load_strategy("frog"), duration_s=3600.0, controller=controller)
    with LiveSession(config, strategies_dir=tmp_path / "strategies", out_dir=tmp_path / "runs", plot=plot_run) as s:
        for key in ("hang_m", "hang_effort_weight"):
            with pytest.raises(WallclimbError, match=rf"{key}.*ControllerConfig\.{key}"):
                s.set_timing("right_hand", key, 0.1)
        assert s.tick(ticks) == ticks
        live_qpos = s.data.qpos.copy()
    dt = config.control_dt_s
    batch = ClimbSimulation(
        SimulationConfig(strategy=load_strategy("frog"), duration_s=ticks * dt, controller=controller)
    )
    batch.run()
    assert batch.data.qpos.tobytes() == live_qpos.tobytes()
    plain = ClimbSimulation(SimulationConfig(strategy=load_strategy("frog"), duration_s=ticks * dt))
    plain.run()
    assert not np.array_equal(plain.data.qpos, live_qpos)


def test_studio_and_view_take_a_wall_height(tmp_path: Path) -> None:
    from wallclimb.cli.live import session_from
    from wallclimb.cli.main import build_parser

    for command in ("studio", "view"):
        args = build_parser(command).parse_args(
            [command, "--wall-height-m", "40", "--out", str(tmp_path / "runs"), "--strategies-dir", str(tmp_path)]
        )
        session = session_from(args)
        try:
            assert session.sim.config.wall.height_m == 40.0
            wall = session.model.geom("wall")
            assert wall.size[2] * 2 == pytest.approx(40.0, rel=0.05)  # the scene's wall is that tall
        finally:
            session.close()
