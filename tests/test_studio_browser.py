"""The studio in a real browser (Debian's chromium driven by playwright), as a user would use it.

The page shows the climb moving, the panel's Push, rule delay and Save strategy work, a refused
value and a bad file name show a message and change nothing; a busy port and Ctrl-C behave as the
command line promises.
"""

from __future__ import annotations

import signal
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image

from _live_helpers import CHROMIUM, CHROMIUM_ARGS, free_port, need_chromium, readme_image, wait_for_line, wallclimb
from wallclimb.climbing.loader import load_strategy

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def studio(tmp_path_factory: pytest.TempPathFactory) -> Iterator[dict[str, Any]]:
    need_chromium()
    root = tmp_path_factory.mktemp("studio")
    port = free_port()
    proc = wallclimb(
        "studio",
        "--port",
        str(port),
        "--wall-height-m",
        "40",  # no top-out while a slow machine works through the test (the top ends a climb)
        "--strategies-dir",
        str(root / "strategies"),
        "--out",
        str(root / "runs"),
    )
    try:
        line = wait_for_line(proc, "wallclimb studio:")
        yield {"proc": proc, "root": root, "port": port, "url": line.split()[2]}
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.wait(timeout=30)


def _field(page: Any, label: str) -> Any:
    return page.locator(f'text="{label}"').first.locator("xpath=following::input[1]")


def _message(page: Any, contains: str, timeout_s: float = 15.0) -> str:
    deadline = time.monotonic() + timeout_s
    text = ""
    while time.monotonic() < deadline:
        text = _field(page, "Message").input_value()
        if contains in text:
            return text
        time.sleep(0.1)
    raise AssertionError(f"Message is {text!r}, expected it to contain {contains!r}")


def _canvas_pixels(path: Path) -> np.ndarray:
    image = np.asarray(Image.open(path).convert("L"), dtype=float)
    return image[:, : image.shape[1] * 2 // 3]  # the 3-D view, left of the panel


def _sim_time(page: Any) -> float:
    return float(_field(page, "Simulated time").input_value().split()[0])


def _sim_time_after(page: Any, t_s: float, timeout_s: float = 20.0) -> float:
    """The displayed simulated time once it is past ``t_s`` (fails if it is not within ``timeout_s``)."""
    deadline = time.monotonic() + timeout_s
    while (now := _sim_time(page)) <= t_s:
        assert time.monotonic() < deadline, f"the displayed simulated time stayed at {now} s for {timeout_s} s"
        time.sleep(0.1)
    return now


def test_a_user_climbs_pushes_edits_and_saves_in_the_browser(studio: dict[str, Any], tmp_path: Path) -> None:
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        try:
            page = browser.new_page(viewport={"width": 1280, "height": 800})
            page.goto(studio["url"])
            page.wait_for_selector("canvas", timeout=60_000)
            _field(page, "Simulated time").wait_for(timeout=60_000)
            time.sleep(3.0)  # let the scene arrive and the software renderer settle
            first, second = tmp_path / "a.png", tmp_path / "b.png"
            t_first = _sim_time(page)
            page.screenshot(path=str(first))
            time.sleep(1.0)
            _sim_time_after(page, t_first + 0.5)  # the climb runs (a loaded machine may take longer)
            page.screenshot(path=str(second))
            readme_image(second, "studio.png")
            moved = np.abs(_canvas_pixels(second) - _canvas_pixels(first))
            assert (moved > 8).mean() > 0.001, "the 3-D view did not change while 0.5 s were simulated"

            page.get_by_role("button", name="Push", exact=True).click()
            _message(page, "pushed back with 300 N")

            delay = _field(page, "rule 1 delay")
            delay.fill("0.7")
            delay.press("Enter")
            _message(page, "rule 1 delay = 0.7 s")
            delay.fill("-3")
            delay.press("Enter")
            _message(page, "out of range")
            _message(page, "in force: 0.7")  # the refused value is marked in its field, 0.7 stays in force
            assert delay.input_value() == "-3" and delay.get_attribute("data-wallclimb-invalid") is not None

            name = _field(page, "File name")
            name.fill("../evil")
            page.get_by_role("button", name="Save strategy", exact=True).click()
            _message(page, "not a plain file name")
            name.fill("from-browser")
            page.get_by_role("button", name="Save strategy", exact=True).click()
            _message(page, "saved")

            page.get_by_role("button", name="Record", exact=True).click()
            _message(page, "recorded", timeout_s=60.0)

            t_before = _sim_time(page)
            page.get_by_role("button", name="Reset", exact=True).click()
            _message(page, "climbing again from the start")
            # A second tab watches the same session; closing it abruptly leaves the climb running.
            other = browser.new_page(viewport={"width": 800, "height": 600})
            other.goto(studio["url"])
            _field(other, "Simulated time").wait_for(timeout=60_000)
            time.sleep(2.0)
            seen = float(_field(other, "Simulated time").input_value().split()[0])
            assert 0 < seen < t_before  # the climb started again, and the new tab sees it
            other.close()
            page.bring_to_front()  # a background tab is throttled by the browser, not by the studio
            _sim_time_after(page, seen)
        finally:
            browser.close()
    root = studio["root"]
    saved = root / "strategies" / "from-browser.toml"
    strategy = load_strategy(saved)
    assert strategy.rules[0].delay == 0.7
    assert strategy.rules[1:] == load_strategy("crosswise").rules[1:]
    tomls = sorted(p.relative_to(root).as_posix() for p in root.rglob("*.toml"))
    runs = [p for p in (root / "runs").iterdir()]
    assert len(runs) == 1 and (runs[0] / "trajectory.npz").is_file()
    assert tomls == [f"runs/{runs[0].name}/strategy.toml", "strategies/from-browser.toml"]  # nothing elsewhere
    assert studio["proc"].poll() is None  # the studio never crashed


def test_ctrl_c_records_the_run_and_exits_130(tmp_path: Path) -> None:
    port = free_port()
    proc = wallclimb("studio", "--port", str(port), "--out", str(tmp_path / "runs"), "--strategies-dir", str(tmp_path))
    wait_for_line(proc, "wallclimb studio:")
    time.sleep(1.5)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    runs = list((tmp_path / "runs").iterdir())
    assert len(runs) == 1
    assert {p.name for p in runs[0].iterdir()} >= {"trajectory.npz", "summary.json", "climb.png", "strategy.toml"}
    assert "Traceback" not in err


def test_a_busy_port_is_one_line_and_exit_2(studio: dict[str, Any]) -> None:
    proc = wallclimb("studio", "--port", str(studio["port"]))
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 2
    assert err.count("\n") == 1 and "already in use" in err, err
