"""`wallclimb view` opens MuJoCo's viewer on a real X display (Xvfb) and shows the climb; its keys
drive the live session; with no display it is one line and exit 2."""

from __future__ import annotations

import os
import signal
import subprocess
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from _live_helpers import need_xvfb, readme_image, wallclimb
from wallclimb.climbing.loader import load_strategy
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.live import LiveSession
from wallclimb.studio import keys
from wallclimb.studio.desktop import DesktopView

SCREEN = (1280, 800)


@pytest.fixture
def display() -> Iterator[str]:
    xvfb = need_xvfb()
    for number in range(60, 100):
        if not Path(f"/tmp/.X11-unix/X{number}").exists() and not Path(f"/tmp/.X{number}-lock").exists():
            break
    name = f":{number}"
    proc = subprocess.Popen([xvfb, name, "-screen", "0", f"{SCREEN[0]}x{SCREEN[1]}x24", "-nolisten", "tcp"])
    try:
        deadline = time.monotonic() + 20
        while not Path(f"/tmp/.X11-unix/X{number}").exists():
            assert time.monotonic() < deadline and proc.poll() is None, "Xvfb did not start"
            time.sleep(0.1)
        yield name
    finally:
        proc.terminate()
        proc.wait(timeout=10)


def _screenshot(display: str, path: Path) -> np.ndarray:
    import imageio_ffmpeg

    ffmpeg = imageio_ffmpeg.get_ffmpeg_exe()
    size = f"{SCREEN[0]}x{SCREEN[1]}"
    subprocess.run(
        [ffmpeg, "-y", "-loglevel", "error", "-f", "x11grab", "-video_size", size, "-i", display,
         "-frames:v", "1", str(path)],
        check=True,
    )  # fmt: skip
    return np.asarray(Image.open(path).convert("RGB"), dtype=float)


def _skin(image: np.ndarray) -> float:
    """Share of the window's pixels in the climber's skin colour (not the beige wall, not its red marks)."""
    window = image[: SCREEN[1] * 2 // 3, : SCREEN[0] * 2 // 3]
    r, g, b = window[..., 0], window[..., 1], window[..., 2]
    return float(((r > 170) & (r - b > 70) & (g > 0.65 * r)).mean())


@pytest.mark.slow
def test_view_shows_the_climb_in_a_window_and_ctrl_c_records_it(display: str, tmp_path: Path) -> None:
    proc = wallclimb(
        "view", "--out", str(tmp_path / "runs"), "--strategies-dir", str(tmp_path), env={"DISPLAY": display}
    )
    try:
        deadline = time.monotonic() + 90.0  # the window opens within seconds; a loaded machine is slower
        while True:
            assert proc.poll() is None, proc.stderr.read() if proc.stderr else ""
            first = _screenshot(display, tmp_path / "view-a.png")
            if _skin(first) > 0.001:
                break
            assert time.monotonic() < deadline, "no climber in the window"
            time.sleep(1.0)
        time.sleep(1.5)
        second = _screenshot(display, tmp_path / "view-b.png")
        readme_image(tmp_path / "view-b.png", "view.png")
        assert _skin(second) > 0.001, "the climber left the window"
        assert (np.abs(second - first).max(axis=2) > 10).mean() > 0.001, "the window did not change"
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    assert len(list((tmp_path / "runs").iterdir())) == 1


def test_view_without_a_display_is_one_line_and_exit_2() -> None:
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    done = subprocess.run([*wallclimb_cmd(), "view"], capture_output=True, text=True, env=env, timeout=60)
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and "no display" in done.stderr, done.stderr


def wallclimb_cmd() -> list[str]:
    import sys

    return [sys.executable, "-m", "wallclimb.cli.main"]


def test_the_viewers_keys_drive_the_session(tmp_path: Path) -> None:
    config = SimulationConfig(strategy=load_strategy("crosswise"), duration_s=3600.0)
    with LiveSession(config, strategies_dir=tmp_path, out_dir=tmp_path / "runs") as s:
        actions = DesktopView(s)._actions()
        s.tick(100)
        actions[keys._SPACE]()
        assert s.paused
        t0 = s.snapshot.time_s
        actions[keys._RIGHT]()
        assert s.snapshot.time_s == pytest.approx(t0 + config.control_dt_s)
        actions[keys._MINUS]()
        assert s.speed == 0.5
        actions[keys._EQUAL]()
        assert s.speed == 1.0
        actions[56]()  # the key 8: push right
        assert s.snapshot.pushing
        actions[keys._BACKSPACE]()
        assert s.snapshot.time_s == 0.0
        actions[keys._N]()
        assert s.strategy.name != "crosswise"
        actions[keys._SPACE]()
        assert not s.paused


@pytest.mark.slow
def test_the_viewers_mouse_perturbation_pushes_the_selected_body_only_while_dragging(
    display: str, tmp_path: Path
) -> None:
    import json
    import sys

    env = {**os.environ, "DISPLAY": display}
    script = Path(__file__).with_name("_view_perturb.py")
    done = subprocess.run(
        [sys.executable, str(script), str(tmp_path)], env=env, capture_output=True, text=True, timeout=180
    )
    assert done.returncode == 0, done.stderr
    got = json.loads(done.stdout.strip().splitlines()[-1])
    assert got["on_body_n"] > 1.0, got  # the drag reaches the torso as a force ...
    assert got["direction"][0] < -0.7, got  # ... towards where the mouse dragged it (away from the wall)
    assert got["other_n"] == 0.0, got  # on no other body
    assert got["after_n"] == 0.0, got  # and none once it is released ...
    assert got["released_s"] < 10.0, got  # ... within a moment (typically the next viewer frame)
