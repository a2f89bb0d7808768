"""``wallclimb run`` with video: climb.mp4 decodes to duration x fps frames of the asked size that
show a changing scene, progress lines without a terminal, the end report, ``--no-video``."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from _outputs_helpers import frames, ok, summary, video_meta
from wallclimb.cli.main import main

DURATION_S = 2.0


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str, str]:
    out = tmp_path_factory.mktemp("run") / "climb"
    done = ok("run", "--strategy", "crosswise", "--duration", DURATION_S, "--out", out)
    return out, done.stdout, done.stderr


@pytest.fixture(scope="module")
def video(run_dir: tuple[Path, str, str]) -> np.ndarray:
    return frames(run_dir[0] / "climb.mp4")


def test_video_frame_count_matches_duration_times_fps(run_dir: tuple[Path, str, str], video: np.ndarray) -> None:
    out, _, _ = run_dir
    expected = summary(out)["duration_s"] * 30
    assert abs(len(video) - expected) <= 1, (len(video), expected)


def test_video_is_h264_640x480_at_30_fps(run_dir: tuple[Path, str, str], video: np.ndarray) -> None:
    out, _, _ = run_dir
    meta = video_meta(out / "climb.mp4")
    assert meta["codec"] == "h264"
    assert meta["fps"] == pytest.approx(30.0)
    assert tuple(meta["size"]) == (640, 480)
    assert video.shape[1:] == (480, 640, 3)


def test_video_frames_are_not_blank_and_change(video: np.ndarray) -> None:
    v = video[:, ::2, ::2].astype(np.int16)  # every other pixel is plenty
    per_frame_std = v.reshape(len(v), -1).std(axis=1)
    assert per_frame_std.min() > 20.0, "a frame is (nearly) one flat colour"
    means = v.mean(axis=(1, 2, 3))
    assert means.min() > 20.0 and means.max() < 235.0, "a frame is black or white"
    first_last = np.abs(v[0] - v[-1]).mean()
    assert first_last > 2.0, "the climber and camera did not move"
    steps = np.abs(np.diff(v, axis=0)).mean(axis=(1, 2, 3))
    assert (steps > 0.05).sum() >= len(steps) // 2, "most consecutive frames are identical"


def test_run_reports_progress_and_files_without_terminal(run_dir: tuple[Path, str, str]) -> None:
    out, stdout, stderr = run_dir
    sim_lines = [ln for ln in stderr.splitlines() if ln.startswith("t=")]
    assert 1 <= len(sim_lines) <= 6, stderr  # a few lines however long the run; the last at the end
    assert sim_lines[-1].startswith(f"t=   {DURATION_S:.2f}/{DURATION_S:g} s")
    assert all("rtf=" in ln and "com=" in ln and "RH=" in ln for ln in sim_lines)
    assert "\r" not in stderr, "a bar was drawn although stderr is not a terminal"
    video_lines = [ln for ln in stderr.splitlines() if ln.startswith("video: frame")]
    assert 1 <= len(video_lines) <= 5 and video_lines[-1].startswith("video: frame 60/60")
    s = summary(out)
    assert f"height gained {s['height_gain_m']:.2f} m" in stdout
    assert f"climb rate {s['climb_rate_mps'] * 100:.1f} cm/s" in stdout
    for limb in ("right_hand", "left_hand", "right_foot", "left_foot"):
        assert f"{limb:<11} swings {s['swings'][limb]:3d}  give-ups {s['give_ups'][limb]:3d}" in stdout
    for name in ("summary.json", "trajectory.npz", "climb.png", "climb.mp4"):
        assert f"wrote {out / name}" in stdout


def test_no_video_skips_the_video_and_removes_a_stale_one(tmp_path: Path) -> None:
    out = tmp_path / "run"
    out.mkdir()
    (out / ".wallclimb-output").write_text("{}\n")
    (out / "climb.mp4").write_bytes(b"old video of another run")
    done = ok("run", "--duration", "0.3", "--out", out, "--no-video")
    assert not (out / "climb.mp4").exists()
    assert (out / "climb.png").is_file() and (out / "trajectory.npz").is_file()
    assert "video: frame" not in done.stderr


@pytest.mark.parametrize(
    ("option", "value"),
    [("--fps", "0"), ("--fps", "abc"), ("--width", "641"), ("--height", "10"), ("--speed", "-1")],
)
def test_bad_video_options_are_one_line_errors(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], option: str, value: str
) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["run", "--duration", "0.1", "--out", str(tmp_path / "x"), option, value])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and option in err
    assert not (tmp_path / "x").exists()


@pytest.mark.parametrize("backend", ["osmesa", ""])
def test_video_is_made_whichever_headless_backend_is_asked_for(
    run_dir: tuple[Path, str, str], tmp_path: Path, backend: str
) -> None:
    """MUJOCO_GL=osmesa renders with OSMesa if installed, else in an EGL child; unset means EGL."""
    out = tmp_path / "v.mp4"
    env = {"MUJOCO_GL": backend, "PYOPENGL_PLATFORM": ""}
    done = ok(
        "replay", run_dir[0] / "trajectory.npz", "--out", out, "--fps", "10", "--width", "96", "--height", "64", env=env
    )
    video = frames(out)
    assert video.shape == (round(summary(run_dir[0])["duration_s"] * 10), 64, 96, 3)
    assert video.reshape(len(video), -1).std(axis=1).min() > 10.0
    assert "wrote" in done.stdout


def test_a_signal_while_rendering_leaves_no_partial_video(tmp_path: Path) -> None:
    """summary.json and trajectory.npz are written before rendering; a signal then stops at once."""
    out = tmp_path / "run"
    cmd = [sys.executable, "-m", "wallclimb.cli.main", "run", "--duration", "4", "--out", str(out)]
    cmd += ["--fps", "120", "--width", "96", "--height", "64"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60
        # The video's temporary file appears when the first frames are being encoded.
        while not (out.is_dir() and any(p.name.startswith(".climb.mp4") for p in out.iterdir())):
            assert proc.poll() is None and time.monotonic() < deadline, proc.stderr and proc.stderr.read()
            time.sleep(0.02)
        time.sleep(0.2)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, err
    assert "video stopped by a signal" in err and "interrupted by SIGINT" in err
    assert (out / "summary.json").is_file() and (out / "climb.png").is_file()
    assert not (out / "climb.mp4").exists()
    assert not [p.name for p in out.iterdir() if p.name.startswith(".climb.mp4")], "a temporary video was left"
