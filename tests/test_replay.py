"""``wallclimb replay``: renders a saved trajectory without re-simulating, to the frame count and
pixels of the run's own video; effectors are coloured by their recorded state; bad input is one line."""

from __future__ import annotations

import colorsys
from pathlib import Path

import numpy as np
import pytest

from _outputs_helpers import frames, ok, summary, video_meta
from wallclimb.cli.main import main
from wallclimb.climbing.states import EndEffectorState
from wallclimb.outputs.trajectory import load_trajectory

DURATION_S = 1.5
SIZE = ("--width", "320", "--height", "240")


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("replay") / "run"
    ok("run", "--strategy", "frog", "--duration", DURATION_S, "--out", out, *SIZE)
    return out


def test_replay_matches_the_runs_own_video(run_dir: Path, tmp_path: Path) -> None:
    again = tmp_path / "again.mp4"
    done = ok("replay", run_dir / "trajectory.npz", "--out", again, *SIZE)
    original, replayed = frames(run_dir / "climb.mp4"), frames(again)
    expected = round(summary(run_dir)["duration_s"] * 30)
    assert len(original) == len(replayed) == expected
    assert replayed.shape[1:] == (240, 320, 3)
    diff = np.abs(original.astype(np.int16) - replayed.astype(np.int16)).mean(axis=(1, 2, 3))
    assert diff.max() < 1.0, "replay does not show what the run's video showed"
    assert f"{expected} frames" in done.stdout and str(again) in done.stdout


def test_replay_speed_and_fps_set_the_frame_count(run_dir: Path, tmp_path: Path) -> None:
    out = tmp_path / "fast.mp4"
    ok(
        "replay",
        run_dir / "trajectory.npz",
        "--out",
        out,
        "--fps",
        "20",
        "--speed",
        "2",
        "--width",
        "160",
        "--height",
        "120",
    )
    traj = load_trajectory(run_dir / "trajectory.npz")
    video = frames(out)
    assert abs(len(video) - traj.duration_s * 20 / 2) <= 1
    assert video_meta(out)["fps"] == pytest.approx(20.0)
    assert video.shape[1:] == (120, 160, 3)


def _orange_pixels(frame: np.ndarray) -> int:
    """Strongly saturated orange (the Swinging colour), not skin, wall, floor or the red marks."""
    rgb = frame.reshape(-1, 3) / 255.0
    mx, mn = rgb.max(axis=1), rgb.min(axis=1)
    sat = np.where(mx > 0, (mx - mn) / np.maximum(mx, 1e-9), 0.0)
    cand = np.flatnonzero((sat > 0.6) & (mx > 0.35))
    hues = np.array([colorsys.rgb_to_hsv(*rgb[i])[0] * 360 for i in cand])
    return int(((hues > 18) & (hues < 42)).sum()) if len(hues) else 0


def _green_pixels(frame: np.ndarray) -> int:
    """The Fixed colour: green clearly above red and blue."""
    f = frame.astype(np.int16)
    return int(((f[..., 1] - f[..., 0] > 60) & (f[..., 1] - f[..., 2] > 50)).sum())


def test_effectors_are_coloured_by_recorded_state(run_dir: Path, tmp_path: Path) -> None:
    out = tmp_path / "plain.mp4"
    ok("replay", run_dir / "trajectory.npz", "--out", out, "--no-overlay", "--fps", "10", *SIZE)
    video = frames(out)
    traj = load_trajectory(run_dir / "trajectory.npz")
    t = np.asarray(traj.time_s)
    rows = [int(np.argmin(np.abs(t - (t[0] + i / 10)))) for i in range(len(video))]
    swinging = np.array([(traj.state[r] == EndEffectorState.SWINGING).any() for r in rows])
    assert swinging.any() and not swinging.all(), "the test run needs frames with and without a swing"
    orange = np.array([_orange_pixels(f) for f in video])
    assert orange[swinging].mean() > 10 * max(orange[~swinging].mean(), 0.5), (orange, swinging)
    assert (traj.state[rows[0]] == EndEffectorState.FIXED).all()
    assert _green_pixels(video[0]) > 20, "the four fixed effectors of the start are not green"


def test_replay_of_a_missing_or_bad_file_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["replay", str(tmp_path / "nope.npz"), "--out", str(tmp_path / "v.mp4")]) == 2
    assert "no such file" in capsys.readouterr().err
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a zip file at all")
    assert main(["replay", str(bad), "--out", str(tmp_path / "v.mp4")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "not a readable .npz trajectory" in err
    assert not (tmp_path / "v.mp4").exists()


def test_replay_refuses_to_overwrite_or_write_non_mp4(
    run_dir: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    existing = tmp_path / "mine.mp4"
    existing.write_bytes(b"precious")
    assert main(["replay", str(run_dir / "trajectory.npz"), "--out", str(existing)]) == 2
    assert "--force" in capsys.readouterr().err and existing.read_bytes() == b"precious"
    assert main(["replay", str(run_dir / "trajectory.npz"), "--out", str(tmp_path / "v.avi")]) == 2
    assert ".mp4" in capsys.readouterr().err
