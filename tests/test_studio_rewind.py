"""The live session's rewind, drag, steps and end of a climb, without a front-end (ticks on this thread).

The truth for a rewind is the uninterrupted climb: a climb put back at a checkpoint and continued must
give exactly (bit for bit) the ``qpos`` the climb had the first time, on the free wall and on a route
(whose controller holds more state: targets, planner, grip strength). A drag's force is read back
from MuJoCo's own ``xfrc_applied``; a top-out comes from the simulation's own check on a low wall.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from wallclimb.climbing.loader import load_strategy
from wallclimb.errors import InvalidParameterError
from wallclimb.model.mjcf import WallSpec
from wallclimb.routes import load_route
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.live import ClimbEndedError, LiveSession
from wallclimb.simulation.live_drag import DRAG_MAX_N


def _config(route: str | None = None) -> SimulationConfig:
    return SimulationConfig(
        strategy=load_strategy("crosswise"),
        duration_s=3600.0,
        route=None if route is None else load_route(route),
    )


def _qpos_ticks(session: LiveSession, n: int) -> np.ndarray:
    rows = []
    for _ in range(n):
        session.tick(1)
        rows.append(session.data.qpos.copy())
    return np.array(rows)


@pytest.mark.parametrize("route", [None, "beginner"])
def test_a_rewound_climb_continues_exactly_as_the_first_time(route: str | None, tmp_path) -> None:
    with LiveSession(_config(route), out_dir=tmp_path) as s:
        s.tick(s.ticks_for(1.0))
        first = _qpos_ticks(s, s.ticks_for(0.6))
        assert s.rewind(1.0).result() == pytest.approx(1.0, abs=1e-12)
        assert s.paused and s.snapshot.time_s == pytest.approx(1.0, abs=1e-12)
        again = _qpos_ticks(s, s.ticks_for(0.6))
    assert np.array_equal(first, again)


def test_a_branch_records_the_climb_to_the_rewind_then_the_branch(tmp_path) -> None:
    with LiveSession(_config(), out_dir=tmp_path / "a") as a, LiveSession(_config(), out_dir=tmp_path / "b") as b:
        a.tick(a.ticks_for(0.6))  # a checkpoint's time (one every 0.2 s)
        a.set_timing("right_hand", "give_up", 0.5)
        a.tick(a.ticks_for(0.7))
        b.tick(b.ticks_for(1.0))
        b.set_timing("left_hand", "give_up", 0.9)  # an edit on the old branch, after the rewind's moment
        b.tick(b.ticks_for(0.5))
        assert b.rewind(0.6).result() == pytest.approx(0.6, abs=1e-12)
        b.set_timing("left_hand", "give_up", a.strategy.timing("left_hand").give_up)
        b.set_timing("right_hand", "give_up", 0.5)
        b.tick(b.ticks_for(0.7))
        ra, rb = np.load(a.record().result() / "trajectory.npz"), np.load(b.record().result() / "trajectory.npz")
        assert [e["edit"] for e in b.edits] == ["strategy", "limb.left_hand.give_up", "limb.right_hand.give_up"]
    assert np.array_equal(ra["time_s"], rb["time_s"]) and np.array_equal(ra["qpos"], rb["qpos"])


def test_a_drag_pulls_the_grabbed_point_and_ends_on_release(tmp_path) -> None:
    with LiveSession(_config(), out_dir=tmp_path) as s:
        torso = s.sim.climber.torso_body
        grab = s.data.xipos[torso].copy()
        s.drag_start(torso, grab).result()
        s.drag_to(grab + np.array([-0.3, 0.0, 0.0])).result()  # 30 cm away from the wall
        start = s.data.xipos[torso].copy()
        s.tick(1)
        force = s.data.xfrc_applied[torso, :3].copy()
        assert force[0] < -300.0 and np.linalg.norm(force) <= DRAG_MAX_N + 1e-9
        assert not np.delete(s.data.xfrc_applied, torso, axis=0).any()  # on no other body
        s.tick(s.ticks_for(0.3))
        assert s.data.xipos[torso][0] < start[0] - 0.02  # it moved towards the pointer
        s.drag_to(grab + np.array([-5.0, 0.0, 0.0])).result()
        s.tick(1)
        assert np.linalg.norm(s.data.xfrc_applied[torso, :3]) == pytest.approx(DRAG_MAX_N)
        s.drag_end().result()
        assert not s.data.xfrc_applied.any() and s.snapshot.drag is None
        with pytest.raises(InvalidParameterError):
            s.drag_start(0, grab)  # the world is not a body of the climber


def test_steps_and_the_end_of_a_climb(tmp_path) -> None:
    with LiveSession(_config(), out_dir=tmp_path) as s:
        s.pause().result()
        for seconds in (0.0, 0.01, 0.1):
            t = s.snapshot.time_s
            s.step(s.ticks_for(seconds)).result()
            assert s.snapshot.time_s - t == pytest.approx(max(seconds, s.control_dt_s), abs=1e-12)
    config = replace(_config(), wall=WallSpec(height_m=2.5))
    with LiveSession(config, out_dir=tmp_path) as s:
        s.tick(s.ticks_for(60.0))
        assert s.ended in ("topped out", "fell") and s.snapshot.status == s.ended
        for refused in (lambda: s.push("back", 100.0), lambda: s.step(1), s.resume):
            with pytest.raises(ClimbEndedError, match="press Reset"):
                refused()
        ended_at = s.snapshot.time_s
        s.rewind(ended_at / 2).result()  # a rewind goes back into the climb
        assert s.ended is None
        s.reset().result()
        assert s.ended is None and s.snapshot.time_s == 0.0
