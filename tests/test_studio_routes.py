"""Routes set in the studio: the route writer, the session's route edits and saves, and the browser.

- a route written by :func:`~wallclimb.routes.route_toml` loads back through the route file loader
  equal to the route (every built-in route, generated ones, and one with every optional key);
- a session climbs an edited route after a reset (MuJoCo's start pose puts the right hand on the
  new start hold), saves it as a route file that ``wallclimb run --route`` climbs, and refuses a
  bad file name or a route that cannot be climbed with one line, writing nothing.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from _live_helpers import free_port, need_chromium, wallclimb
from test_studio_workflow import _button, _field, _message, _screen_point, _wait, readme_image_of, studio_in_chromium
from wallclimb.climbing.loader import load_strategy
from wallclimb.errors import InvalidParameterError, RouteError
from wallclimb.routes import Hold, HoldKind, Route, builtin_route_names, load_route, parse_route, route_toml
from wallclimb.routes.geometry import WallFrame
from wallclimb.routes.route import DEFAULT_KINDS
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.live import LiveSession
from wallclimb.simulation.simulator import ClimbSimulation


@pytest.mark.parametrize("name", [*builtin_route_names(), "random:3", "random-hard:5"])
def test_a_written_route_loads_back_equal(name: str) -> None:
    route = load_route(name)
    assert parse_route(route_toml(route)) == route


def test_every_optional_key_survives_the_round_trip() -> None:
    kinds = dict(DEFAULT_KINDS)
    kinds["crimp"] = HoldKind(hand_pull_bw=0.4, radius_m=0.045, friction=0.7)
    route = Route(
        name='quote " back \\ slash, ünïcode',
        description='two\nlines, a "quote"',
        holds=(
            Hold("a", -0.1234567890123, 1.1, "jug"),
            Hold("b", 0.3, 1.2, "crimp"),
            Hold("f 1", -0.2, 0.3, "foot"),
            Hold("f2", 0.2, 0.31, "foot"),
        ),
        kinds=kinds,
        wall_height_m=7.25,
        angle_deg=-12.5,
        start=("a", "b", "f 1", "f2"),
    )
    text = route_toml(route)
    assert parse_route(text) == route
    assert "[kinds.crimp]" in text and "[kinds.jug]" not in text  # only what differs from the defaults
    assert parse_route(route_toml(replace(route, start=None, wall_height_m=None))) == replace(
        route, start=None, wall_height_m=None
    )


def _session(tmp_path: Path) -> LiveSession:
    config = SimulationConfig(strategy=load_strategy("crosswise"), route=load_route("ladder"), duration_s=3600.0)
    return LiveSession(config, routes_dir=tmp_path / "routes", out_dir=tmp_path / "runs")


def test_a_session_climbs_an_edited_route_after_reset_and_saves_it(tmp_path: Path) -> None:
    with _session(tmp_path) as session:
        start, ladder = session.start_hold_ids, session.route
        assert start is not None and ladder is not None
        right = ladder.holds[ladder.index(start[0])]
        new = Hold("new", right.y_m - 0.06, right.z_m + 0.05, "crimp")
        edited = replace(ladder, holds=(*ladder.holds, new), start=("new", start[1], start[2], start[3]))
        session.set_route(edited)
        assert session.route != edited and session.next_route == edited  # the climb under way is unchanged
        session.reset()
        assert session.route == edited and session.start_hold_ids == ("new", *start[1:])
        point = WallFrame(session.wall_angle_deg).world(new.y_m, new.z_m)
        assert np.linalg.norm(_right_hand_xpos(session.sim) - point) < 0.03  # MuJoCo's start pose
        hold_geom = session.model.geom(f"hold_{len(edited.holds) - 1}")  # the new scene has its geom
        assert np.linalg.norm(session.data.geom_xpos[hold_geom.id] - point) < 0.05
        assert session.tick(200) == 200
        path = session.save_route("edited")
        assert path == tmp_path / "routes" / "edited.toml"
        assert load_route(path) == replace(edited, name="edited")


def test_bad_names_and_routes_that_cannot_be_climbed_are_refused_and_write_nothing(tmp_path: Path) -> None:
    with _session(tmp_path) as session:
        for name in ("", "../evil", ".hidden", "a/b"):
            with pytest.raises(InvalidParameterError, match="file name"):
                session.save_route(name)
        # A control character in an id (the route file loader's check); start holds out of reach (the run's).
        ladder = session.route
        assert ladder is not None
        escape = replace(ladder, holds=(*ladder.holds, Hold("x\x1b[31m", 0.5, 1.0)))
        far = replace(ladder, start=("r0cR", "r21cL", "r0cr", "r0cl"))
        for route, says in ((escape, "control characters"), (far, "out of reach")):
            with pytest.raises(RouteError, match=says) as caught:
                session.save_route("bad", route)
            assert "\n" not in str(caught.value)
            with pytest.raises(RouteError):
                session.set_route(route)
        assert session.next_route == session.route  # a refused route is not the next
        assert not (tmp_path / "routes").exists() or not any((tmp_path / "routes").iterdir())


def test_a_routes_dir_that_is_a_file_is_one_line_and_exit_2(tmp_path: Path) -> None:
    not_a_folder = tmp_path / "routes"
    not_a_folder.write_text("x")
    proc = wallclimb("studio", "--routes-dir", str(not_a_folder), "--port", str(free_port()))
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 2
    assert err.count("\n") == 1 and "--routes-dir" in err and "not a folder" in err, err


# ---------------------------------------------------------------------------------------------- browser
RIGHT_HAND_HOLD_YZ_M = (-0.37, 2.05)
"""Where the test clicks a crimp onto ``ladder``: 8.6 cm from the right hand's start hold (-0.30, 2.00)."""


@pytest.fixture(scope="module")
def studio(tmp_path_factory: pytest.TempPathFactory) -> Iterator[dict[str, Any]]:
    need_chromium()
    root = tmp_path_factory.mktemp("studio-routes")
    config = SimulationConfig(strategy=load_strategy("crosswise"), route=load_route("ladder"), duration_s=3600.0)
    session = LiveSession(config, strategies_dir=root / "strategies", out_dir=root / "runs", routes_dir=root / "routes")
    with studio_in_chromium(session) as (server, page, browser):
        yield {"session": session, "studio": server, "page": page, "root": root, "browser": browser}


def _choose(page: Any, label: str, option: str) -> None:
    """Pick ``option`` in the dropdown ``label`` (a Mantine select: its input, then the option)."""
    _field(page, label).click()
    page.get_by_role("option", name=option, exact=True).click()


def _right_hand_xpos(sim: Any) -> np.ndarray:
    """World position of the right hand's grip site (MuJoCo's ``site_xpos``)."""
    effector = sim.climber.effectors[0]
    assert effector.name == "right_hand"
    return np.array(sim.data.site_xpos[effector.grip_site])


@pytest.mark.slow
def test_a_hold_clicked_onto_the_wall_is_saved_and_climbed(studio: dict[str, Any]) -> None:
    page, session, server, root = studio["page"], studio["session"], studio["studio"], studio["root"]
    _button(page, "Pause").click()
    _wait(lambda: session.paused, "the climb pauses")
    old_start = session.start_hold_ids
    assert old_start is not None and old_start[0] == "r7cR"
    _field(page, "Edit holds").check()
    _message(page, "Edit holds: click on the wall")
    _choose(page, "Hold kind", "crimp")
    time.sleep(0.5)
    client = next(iter(server.server.get_clients().values()))
    frame = WallFrame(session.wall_angle_deg)

    def pixel(y_m: float, z_m: float) -> tuple[float, float]:
        return _screen_point(client, frame.world(y_m, z_m) + server.scene.offset, 1280, 800)

    page.mouse.click(*pixel(0.8, 1.4))  # a hold added, selected, then deleted
    stray = _message(page, "added crimp").split()[2]
    _button(page, "Delete hold").click()
    _message(page, f"deleted hold {stray}")
    page.mouse.click(*pixel(RIGHT_HAND_HOLD_YZ_M[0], RIGHT_HAND_HOLD_YZ_M[1] + 0.12))
    added = _message(page, "added crimp")
    hold_id = added.split()[2]
    for attempt in range(3):  # as a user would drag again: on a loaded machine the new hold may not be drawn yet
        page.evaluate("() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r)))")
        x, y = pixel(RIGHT_HAND_HOLD_YZ_M[0], RIGHT_HAND_HOLD_YZ_M[1] + 0.12)  # dragged down the face by 12 cm
        x2, y2 = pixel(*RIGHT_HAND_HOLD_YZ_M)
        page.mouse.move(x, y)
        page.mouse.down()
        for k in range(1, 6):
            page.mouse.move(x + (x2 - x) * k / 5, y + (y2 - y) * k / 5)
            time.sleep(0.1)
        page.mouse.up()
        try:
            _message(page, f"moved {hold_id}", timeout_s=15.0)
            break
        except AssertionError:
            if attempt == 2:
                raise
    _choose(page, "Start hold for", "right_hand")
    _message(page, f"{hold_id} is the start hold of right_hand")
    name = _field(page, "Route file name")
    name.fill("../evil")
    _button(page, "Save route").click()
    _message(page, "not a plain file name")
    name.fill("my-route")
    _button(page, "Save route").click()
    _message(page, "saved the route")
    _button(page, "Reset").click()
    _message(page, "climbing again from the start")
    _wait(lambda: session.start_hold_ids and session.start_hold_ids[0] == hold_id, "the reset climbs the edited route")
    time.sleep(1.0)
    readme_image_of(page, "studio-route.png")  # the right hand starts on the new crimp (the gold ring)

    files = sorted(p.name for p in (root / "routes").iterdir())
    assert files == ["my-route.toml"]  # the refused name wrote nothing, not even a temporary file
    route = load_route(root / "routes" / "my-route.toml")
    new = route.holds[route.index(hold_id)]
    assert new.kind == "crimp"
    # Where the ray through the pointer met the face, at the drag's release (pixels are whole: < 1 cm).
    assert math.hypot(new.y_m - RIGHT_HAND_HOLD_YZ_M[0], new.z_m - RIGHT_HAND_HOLD_YZ_M[1]) < 0.01, new
    assert route.start == (hold_id, *old_start[1:])
    assert {h.id for h in route.holds} == {h.id for h in load_route("ladder").holds} | {hold_id}  # stray: deleted

    # A climb of the file (the Python API, as `wallclimb run --route FILE` builds it) starts with the
    # right hand on the new hold, and holds it (MuJoCo's site position, half a second later).
    sim = ClimbSimulation(SimulationConfig(strategy=load_strategy("crosswise"), route=route, duration_s=1.0))
    point = frame.world(new.y_m, new.z_m)
    assert np.linalg.norm(_right_hand_xpos(sim) - point) < 0.03
    for _ in range(round(0.5 / sim.config.control_dt_s)):
        assert sim.advance()
    assert np.linalg.norm(_right_hand_xpos(sim) - point) < 0.03
    assert sim.route_holds is not None and sim.route_holds.held[0] == route.index(hold_id)
    with session.lock:  # the studio's own climb after Reset: the same start
        assert np.linalg.norm(_right_hand_xpos(session.sim) - point) < 0.03
