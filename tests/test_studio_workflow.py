"""The studio's working loop in a real browser (Debian's chromium through playwright), as a user works.

One studio (in this process, so that the tests can compare with the session's own climb) and one
browser page serve the whole module. Each test checks, from the page, one thing a user does:

- a number typed key by key applies once, on Enter, exactly as typed (the saved strategy says so),
  and a refused value is marked in its field with the value in force in ``Message``;
- Space pauses, the step keys step by one tick / 10 ms / 100 ms, and keys on a slider never reach
  the camera;
- after the top, Push, Step and Resume are refused with the reason, and ``Loop`` climbs again;
- the ``Time`` slider goes back to 2.0 s, and the branch recorded from there equals a fresh climb
  of the same strategy with the same edits (the whole ``qpos`` trajectory, bit for bit);
- dragging the torso with the mouse pulls it (MuJoCo's ``xfrc_applied``) towards the pointer, and
  the pull ends on release;
- a tab whose page is blocked for 4 s then applies a few of the frames the server drew meanwhile,
  not all of them, and goes on to the present.
"""

from __future__ import annotations

import contextlib
import importlib.util
import json
import math
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from _live_helpers import CHROMIUM, CHROMIUM_ARGS, free_port, need_chromium, readme_image
from wallclimb.climbing.loader import load_strategy
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.live import LiveSession

pytestmark = pytest.mark.slow


def _wait(condition: Callable[[], object], what: str, timeout_s: float = 45.0) -> Any:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        value = condition()
        if value:
            return value
        time.sleep(0.05)
    raise AssertionError(f"not within {timeout_s} s: {what}")


@pytest.fixture(scope="module")
def studio(tmp_path_factory: pytest.TempPathFactory) -> Iterator[dict[str, Any]]:
    need_chromium()
    root = tmp_path_factory.mktemp("studio")
    config = SimulationConfig(strategy=load_strategy("crosswise"), duration_s=3600.0)
    session = LiveSession(config, strategies_dir=root / "strategies", out_dir=root / "runs")
    with studio_in_chromium(session) as (server, page, _):
        yield {"session": session, "studio": server, "page": page, "root": root, "config": config}


@contextlib.contextmanager
def studio_in_chromium(session: LiveSession) -> Iterator[tuple[Any, Any, Any]]:
    """``(studio, page, browser)``: ``session``'s studio on a free port and one chromium page on it, connected
    and settled; on exit the browser, the studio and the session are closed."""
    from playwright.sync_api import sync_playwright

    from wallclimb.studio.web import Studio

    server = Studio(session, port=free_port())
    server.start()
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
            page = browser.new_page(viewport={"width": 1280, "height": 800})
            page.set_default_timeout(90_000)  # a loaded machine's software WebGL stalls the page for many seconds
            page.goto(server.url)
            page.wait_for_selector("canvas", timeout=60_000)
            _field(page, "Simulated time").wait_for(timeout=60_000)
            _wait(lambda: server.server.get_clients(), "the page connects")
            time.sleep(2.0)  # the scene arrives, the software renderer settles
            yield server, page, browser
            browser.close()
    finally:
        server.stop()
        session.close()


def _field(page: Any, label: str) -> Any:
    return page.get_by_text(label, exact=True).first.locator("xpath=following::input[1]")


def _message(page: Any, contains: str, timeout_s: float = 45.0) -> str:
    return str(
        _wait(
            lambda: (text := _field(page, "Message").input_value()) and contains in text and text,
            f"Message contains {contains!r} (it is {_field(page, 'Message').input_value()!r})",
            timeout_s,
        )
    )


def _button(page: Any, name: str) -> Any:
    return page.get_by_role("button", name=name, exact=True)


def _start_over(page: Any, session: LiveSession) -> None:
    """Reset from the page, running at x1."""
    _button(page, "Reset").click()
    _message(page, "climbing again from the start")
    if session.paused:
        _button(page, "Resume").click()
        _wait(lambda: not session.paused, "the climb runs")


def _blur(page: Any) -> None:
    page.evaluate("document.activeElement && document.activeElement.blur()")


def _open_folder(page: Any, label: str) -> None:
    page.get_by_text(label, exact=True).first.click()


def test_a_typed_number_applies_once_on_enter_and_a_bad_one_is_marked(studio: dict[str, Any]) -> None:
    page, session = studio["page"], studio["session"]
    _start_over(page, session)
    _open_folder(page, "Timings")
    field = _field(page, "give_up")  # right_hand's, the first folder, open
    field.wait_for(timeout=10_000)
    before = len(session.edits)
    field.click()
    page.keyboard.press("Control+A")
    page.keyboard.press("Backspace")
    for key in "0.5":
        page.keyboard.press(key)
        time.sleep(0.15)  # a person's typing: every keystroke reaches the server before the next
    time.sleep(0.3)
    assert len(session.edits) == before, f"a value reached the climb while typing: {session.edits[before:]}"
    assert session.strategy.timing("right_hand").give_up != 0.5
    page.keyboard.press("Enter")
    _message(page, "right_hand give_up = 0.5")
    assert [(e["edit"], e["value"]) for e in session.edits[before:]] == [("limb.right_hand.give_up", 0.5)]

    # A value that is no number stays in its field, marked; Message says why and what is in force.
    field.click()
    page.keyboard.press("Control+A")
    page.keyboard.type("0.5x", delay=50)
    page.keyboard.press("Tab")  # leaving the field commits it
    _message(page, "'0.5x' is not a number; in force: 0.5")
    _wait(lambda: field.get_attribute("data-wallclimb-invalid") is not None, "the field is marked")
    assert field.input_value() == "0.5x"
    readme_image_of(page, "studio-commit.png")
    field.click()
    page.keyboard.press("Control+A")
    page.keyboard.press("Backspace")
    page.keyboard.press("Enter")
    _message(page, "give_up: the field is empty; in force: 0.5")
    assert len(session.edits) == before + 1 and session.strategy.timing("right_hand").give_up == 0.5

    name = _field(page, "File name")
    name.fill("typed")
    _button(page, "Save strategy").click()
    _message(page, "saved")
    assert load_strategy(studio["root"] / "strategies" / "typed.toml").timing("right_hand").give_up == 0.5
    _open_folder(page, "Timings")  # closed again for the next tests


def test_space_pauses_step_keys_step_and_slider_keys_leave_the_camera(studio: dict[str, Any]) -> None:
    page, session, server = studio["page"], studio["session"], studio["studio"]
    _start_over(page, session)
    _blur(page)
    page.keyboard.press("Space")
    _wait(lambda: session.paused, "Space pauses")
    readme_image_of(page, "studio-keys.png")
    t0 = session.snapshot.time_s
    page.keyboard.press("3")
    _wait(lambda: session.snapshot.time_s > t0, "key 3 steps")
    assert session.snapshot.time_s - t0 == pytest.approx(0.1, abs=1e-9)
    t1 = session.snapshot.time_s
    page.keyboard.press("1")
    _wait(lambda: session.snapshot.time_s > t1, "key 1 steps")
    assert session.snapshot.time_s - t1 == pytest.approx(session.control_dt_s, abs=1e-12)

    client = next(iter(server.server.get_clients().values()))
    camera = np.array(client.camera.position)
    slider = page.get_by_role("slider").first  # the Time slider
    slider.focus()
    t2 = session.snapshot.time_s
    for _ in range(3):
        page.keyboard.press("ArrowLeft")  # rewinds by 0.2 s each, and must not orbit the camera
        time.sleep(0.1)
    page.keyboard.press("Space")  # on a slider: not the pause shortcut
    _wait(lambda: session.snapshot.time_s < t2 - 0.35, "the slider's keys rewind")
    time.sleep(0.5)
    assert np.allclose(np.array(client.camera.position), camera, atol=1e-6), "slider keys moved the camera"
    assert session.paused
    _blur(page)
    page.keyboard.press("Space")
    _wait(lambda: not session.paused, "Space resumes")


def test_after_the_top_push_is_refused_and_loop_climbs_again(studio: dict[str, Any]) -> None:
    page, session = studio["page"], studio["session"]
    _start_over(page, session)
    _button(page, "Pause").click()
    _wait(lambda: session.paused or session.ended, "paused")
    if session.ended is None:  # (a loaded machine's page may take the whole climb to pause it)
        session.step(session.ticks_for(60.0)).result(timeout=60)  # climb on at full speed (it stops at the top)
    assert session.ended == "topped out"
    _wait(lambda: _button(page, "Push").is_disabled(), "Push is disabled after the top")
    assert _button(page, "Step").is_disabled() and _button(page, "Resume").is_disabled()
    status = _field(page, "Status").input_value()
    assert status.startswith("topped out at") and status.endswith("press Reset")
    _blur(page)
    page.keyboard.press("2")  # the step key is refused too, with the reason
    _message(page, "step: the climb has ended (topped out); press Reset")
    readme_image_of(page, "studio-top-out.png")
    page.get_by_text("Loop", exact=True).first.locator("xpath=following::input[1]").check()
    _wait(lambda: session.ended is None and 0 < session.snapshot.time_s < 5.0, "Loop climbs again", 20.0)
    assert not session.paused
    _wait(lambda: not _button(page, "Push").is_disabled(), "Push is enabled again")
    page.get_by_text("Loop", exact=True).first.locator("xpath=following::input[1]").uncheck()
    _wait(lambda: not session.loop, "Loop off")


def test_the_time_slider_rewinds_and_the_branch_equals_a_fresh_climb(studio: dict[str, Any], tmp_path: Path) -> None:
    page, session, config = studio["page"], studio["session"], studio["config"]
    _start_over(page, session)
    _wait(lambda: session.snapshot.time_s > 2.6, "the climb passes 2.6 s")
    _button(page, "Pause").click()
    _wait(lambda: session.paused, "paused")
    # The Time slider's own number box.
    box = page.get_by_role("slider").first.locator("xpath=following::input[not(@type='hidden')][1]")
    box.fill("2")
    _wait(lambda: abs(session.snapshot.time_s - 2.0) < 1e-9, "the climb is back at 2.0 s")
    _message(page, "back at 2.00 s")
    readme_image_of(page, "studio-rewind.png")

    _open_folder(page, "Timings")
    field = _field(page, "give_up")
    field.fill("0.7")
    field.press("Enter")
    _message(page, "right_hand give_up = 0.7")
    _open_folder(page, "Timings")
    _button(page, "Resume").click()
    _wait(lambda: session.snapshot.time_s > 3.2, "the branch climbs on")
    _button(page, "Pause").click()
    _button(page, "Record").click()
    folder = Path(_message(page, "recorded", 60.0).split("recorded ", 1)[1])

    # The independent run: the strategy the recorded run started with, the same edits at the same times.
    edits = json.loads((folder / "edits.json").read_text())
    assert [(e["edit"], e["value"]) for e in edits] == [("limb.right_hand.give_up", 0.7)]
    assert edits[0]["time_s"] == pytest.approx(2.0, abs=1e-9)
    recorded = np.load(folder / "trajectory.npz")
    from dataclasses import replace

    fresh_config = replace(config, strategy=load_strategy(folder / "strategy.toml"))
    with LiveSession(fresh_config, out_dir=tmp_path) as fresh:
        for edit in edits:
            fresh.tick(round(edit["time_s"] / fresh.control_dt_s) - fresh.sim.ticks)
            effector, key = edit["edit"].split(".")[1:]
            fresh.set_timing(effector, key, edit["value"])
        end_s = float(recorded["time_s"][-1])
        fresh.tick(round(end_s / fresh.control_dt_s) - fresh.sim.ticks)
        mine = np.load(fresh.record().result(timeout=60) / "trajectory.npz")
    assert recorded["qpos"].shape == mine["qpos"].shape
    assert np.array_equal(recorded["time_s"], mine["time_s"])
    assert np.array_equal(recorded["qpos"], mine["qpos"]), "the branch is not the fresh climb from 2.0 s"


def _screen_point(client: Any, world_m: np.ndarray, width: int, height: int) -> tuple[float, float]:
    """Pixel of a world point in the client's camera (OpenCV convention: x right, y down, z forward)."""
    import mujoco

    cam = client.camera
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, np.array(cam.wxyz, dtype=float))
    p = rot.reshape(3, 3).T @ (world_m - np.array(cam.position))
    f = 0.5 * height / math.tan(0.5 * cam.fov)
    return width / 2 + f * p[0] / p[2], height / 2 + f * p[1] / p[2]


def test_dragging_the_torso_pulls_it_and_the_pull_ends_on_release(studio: dict[str, Any]) -> None:
    page, session, server = studio["page"], studio["session"], studio["studio"]
    _start_over(page, session)
    _button(page, "Reset view").click()
    client = next(iter(server.server.get_clients().values()))
    from wallclimb.studio.web import CAMERA_VIEWS

    start_view = np.array(CAMERA_VIEWS["reset"][0])
    _wait(lambda: np.allclose(client.camera.position, start_view, atol=1e-3), "the page shows the start view")
    torso = session.sim.climber.torso_body
    geoms = [g for g in range(session.model.ngeom) if session.model.geom_bodyid[g] == torso]
    biggest = max(geoms, key=lambda g: float(np.prod(session.model.geom_size[g][:2])))
    for attempt in range(3):  # a loaded machine's page may draw the climber where it was a while ago
        with session.lock:
            point = session.data.geom_xpos[biggest].copy()
        x, y = _screen_point(client, point + server.scene.offset, 1280, 800)
        page.mouse.move(x, y)
        page.mouse.down()
        for k in range(1, 4):  # to the climber's right
            page.mouse.move(x + 60 * k, y)
            time.sleep(0.1)
        try:
            drag = _wait(lambda: session._drag, "the drag reaches the session", 20.0)
            break
        except AssertionError:
            page.mouse.up()
            if attempt == 2:
                raise
    assert drag.body == torso
    start = session.data.xpos[torso].copy()
    time.sleep(1.0)
    snap = session.snapshot
    assert snap.drag is not None and np.linalg.norm(snap.drag[2]) > 100.0
    grabbed, target = np.array(snap.drag[0]), np.array(snap.drag[1])
    towards = (target - grabbed) / np.linalg.norm(target - grabbed)
    with session.lock:  # the force MuJoCo applies to the torso pulls it towards the pointer
        applied = session.data.xfrc_applied[torso, :3].copy()
        moved = session.data.xpos[torso] - start
    assert np.linalg.norm(applied) > 100.0 and applied @ towards > 0.9 * np.linalg.norm(applied), applied
    # The torso's own climbing sway is of the size of what the pull moves it against four grips, so
    # how far the pull moves it is checked without a browser (tests/test_studio_rewind.py).
    assert np.linalg.norm(moved) > 0.0
    readme_image_of(page, "studio-drag.png")
    page.mouse.up()
    _wait(lambda: session._drag is None, "the drag ends on release")
    _wait(lambda: session.snapshot.drag is None, "the snapshot shows no drag")
    assert not session.data.xfrc_applied.any()


def readme_image_of(page: Any, name: str) -> None:
    """A screenshot of the page into docs/images/ (when the README images are asked for)."""
    import os
    import tempfile

    from _live_helpers import README_IMAGES_ENV

    if os.environ.get(README_IMAGES_ENV) != "1":
        return
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / name
        page.screenshot(path=str(path))
        readme_image(path, name)


def _studio_bench() -> Any:
    """``benchmarks/studio_bench.py``, whose :func:`stalled_tab` the stalled-tab test uses."""
    spec = importlib.util.spec_from_file_location(
        "studio_bench", Path(__file__).resolve().parents[1] / "benchmarks" / "studio_bench.py"
    )
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


STALL_S = 4.0


def test_a_stalled_tab_gets_the_newest_pose_not_a_queue_of_old_frames(studio: dict[str, Any]) -> None:
    """The page's thread is blocked for 4 s (a page busy loading, a slow machine). The frames the
    server draws meanwhile are not queued to it: once free, it applies a few of them (each frame
    carries its marker, which the page's script records as it applies it), not every one, and then
    a frame drawn after the stall."""
    from wallclimb.studio.flow import HOLD_MAX_S, MAX_FRAMES_IN_FLIGHT
    from wallclimb.studio.web import SCENE_HZ

    page, session, server = studio["page"], studio["session"], studio["studio"]
    _start_over(page, session)
    result = _studio_bench().stalled_tab(page, server, STALL_S, window_s=1.0)
    drawn = result["drawn_during_stall"]
    assert drawn > 0.5 * SCENE_HZ * STALL_S, f"the server drew only {drawn:.0f} frames during the stall"
    # Of the frames drawn during the stall the page gets the frames the gate lets go before it holds,
    # then the newest each HOLD_MAX_S; every one of them, without the gate.
    bound = MAX_FRAMES_IN_FLIGHT + STALL_S / HOLD_MAX_S + 2
    old = result["old_frames"]
    assert 0 < old <= min(bound, drawn / 2), f"the page applied {old:.0f} of the {drawn:.0f} frames of the stall"
    assert math.isfinite(result["present_after_s"]), "the page never applied a frame drawn after the stall"
