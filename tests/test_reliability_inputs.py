"""Inputs that used to crash or hang: each now gets one line and exit status 2, or a normal run.

Route files nested thousands deep, non-ASCII digits in ``random:SEED``, step counts that overflow or
never end, a FIFO as a route file, an output name that is a directory, holds above the wall, control
characters in names, an empty ``--route``, hand-only keys under a foot, and a signal inside one
very long control period.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from test_cli_errors import assert_one_error_line, run_cli
from wallclimb.cli.main import EXIT_USAGE
from wallclimb.outputs.run_dir import MARKER

ROUTE = 'name = "r"\n[[hold]]\nid = "a"\ny = 0.2\nz = 1.0\n'


def _refused(capsys: pytest.CaptureFixture[str], tmp_path: Path, args: list[str], *parts: str) -> str:
    out = tmp_path / "out"
    code, _, err = run_cli([*args, "--out", str(out)], capsys)
    assert code == EXIT_USAGE, (code, err)
    line = assert_one_error_line(err, *parts)
    assert not out.exists(), "refused input must not create --out"
    return line


@pytest.mark.parametrize("depth", [1_000, 100_000])
@pytest.mark.parametrize("form", ["array", "inline-table"])
def test_deeply_nested_route_file(tmp_path: Path, capsys: pytest.CaptureFixture[str], depth: int, form: str) -> None:
    path = tmp_path / "deep.toml"
    opening, closing = ("[", "]") if form == "array" else ("{a=", "}")
    path.write_text(ROUTE + "x = " + opening * depth + closing * depth + "\n", encoding="utf-8")
    _refused(capsys, tmp_path, ["run", "--route", str(path), "--no-video"], "deep.toml", "nested too deeply")


@pytest.mark.parametrize("seed", ["²", "٣", "７", "1²", " 1", "-1", "1e3"])
@pytest.mark.parametrize("command", ["run", "sweep", "model"])
def test_random_seed_takes_ascii_digits_only(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], seed: str, command: str
) -> None:
    flag = "--routes" if command == "sweep" else "--route"
    _refused(capsys, tmp_path, [command, flag, f"random:{seed}"], "the seed must be a whole number")


@pytest.mark.parametrize(
    ("args", "parts"),
    [
        (["--timestep", "5e-324", "--duration", "1e-300"], ("--timestep", "out of range", ">= 1e-06")),
        (["--timestep", "1e-300"], ("--timestep", "out of range")),
        (["--timestep", "1e-12"], ("--timestep", "out of range")),
        (["--timestep", "1e-5", "--duration", "86400"], ("physics steps", "at most 1e+09")),
    ],
)
def test_step_counts_are_bounded(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], args: list[str], parts: tuple[str, ...]
) -> None:
    _refused(capsys, tmp_path, ["run", *args, "--no-video"], *parts)


def test_a_denormal_duration_runs_and_ends(tmp_path: Path) -> None:
    """``--duration 5e-324`` (the progress display's step is 0): a zero-length run, exit 0, promptly."""
    out = tmp_path / "out"
    proc = subprocess.run(
        [sys.executable, "-m", "wallclimb.cli.main", "run", "--duration", "5e-324", "--no-video", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["duration_s"] == 0.0


def test_fifo_route_file_is_refused_without_opening(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    fifo = tmp_path / "route.toml"
    os.mkfifo(fifo)
    _refused(capsys, tmp_path, ["run", "--route", str(fifo)], "route.toml: is not a regular file")


def test_output_name_that_is_a_directory_is_refused_before_the_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / MARKER).write_text("{}\n")
    (out / "trajectory.npz").mkdir()
    code, _, err = run_cli(["run", "--duration", "0.05", "--no-video", "--out", str(out)], capsys)
    assert code == EXIT_USAGE
    assert_one_error_line(err, "trajectory.npz is a directory")
    assert sorted(p.name for p in out.iterdir()) == [MARKER, "trajectory.npz"], "nothing was written"


def test_route_whose_start_fails_leaves_no_out(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "far.toml"
    path.write_text(
        'name = "far"\nstart = ["a", "b", "c", "d"]\n'
        '[[hold]]\nid = "a"\ny = -2.5\nz = 4.0\n[[hold]]\nid = "b"\ny = 2.5\nz = 4.0\n'
        '[[hold]]\nid = "c"\ny = -2.5\nz = 0.1\nkind = "foot"\n[[hold]]\nid = "d"\ny = 2.5\nz = 0.1\nkind = "foot"\n',
        encoding="utf-8",
    )
    _refused(capsys, tmp_path, ["run", "--route", str(path), "--no-video"], "out of reach")


@pytest.mark.parametrize(
    ("args", "content", "parts"),
    [
        (["--route", "ladder", "--wall-height-m", "2"], None, ("above the top of the 2 m wall",)),
        ([], ROUTE.replace("z = 1.0", "z = 50.0"), ("hold[0] ('a') at z = 50 m is above the top",)),
        ([], ROUTE.replace('"r"', '"\\u001b[31mred"'), ("name (line 1):", "control characters")),
        ([], ROUTE.replace('"a"', '"a\\u0007"'), ("hold[0].id (line 3):", "control characters")),
        ([], ROUTE.replace('"r"', '"two\\nlines"'), ("name (line 1):", "control characters")),
        (["--route", ""], None, ("--route '': empty",)),
    ],
    ids=["ladder-above-2m-wall", "hold-at-50m", "ansi-name", "bell-id", "newline-name", "empty-route"],
)
def test_routes_are_checked_against_the_wall_and_for_printable_names(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    args: list[str],
    content: str | None,
    parts: tuple[str, ...],
) -> None:
    if content is not None:
        path = tmp_path / "r.toml"
        path.write_text(content, encoding="utf-8")
        args = ["--route", str(path)]
    _refused(capsys, tmp_path, ["run", *args, "--no-video", "--duration", "0.1"], *parts)


@pytest.mark.parametrize("key", ["moving_arm_spring", "hang_arm_spring", "hang_trunk_spring", "hang_m", "release_ramp"])
def test_controller_keys_in_a_strategy_file_are_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], key: str
) -> None:
    """Controller tuning in a strategy file (under a foot or a hand): one line saying where it lives now."""
    for effector in ("left_foot", "right_hand"):
        path = tmp_path / "s.toml"
        path.write_text(
            f'name = "s"\n[limb.{effector}]\n{key} = 0.1\n[[rule]]\nwhen = ["start"]\nthen = ["left_hand:swing"]\n',
            encoding="utf-8",
        )
        _refused(
            capsys,
            tmp_path,
            ["run", "--strategy", str(path)],
            f"limb.{effector}.{key} (line 3): controller tuning, no longer a strategy key",
            "--controller",
        )


def test_a_bad_controller_file_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """``--controller FILE``: an unknown key, a value out of range, a missing file: one line each."""
    path = tmp_path / "c.toml"
    for content, part in (
        ("hang_arm_sprin = 0.3\n", "unknown key 'hang_arm_sprin' (did you mean 'hang_arm_spring'?)"),
        ("hang_arm_spring = 1.5\n", "hang_arm_spring=1.5 must lie in (0, 1]"),
        ('preset = "fast"\n', "preset = 'fast'; allowed: 'default', 'paper'"),
        ("ramps = 1\n", "ramps = 1 must be true or false"),
    ):
        path.write_text(content, encoding="utf-8")
        _refused(capsys, tmp_path, ["run", "--controller", str(path)], f"controller file {path}: {part}")
    _refused(capsys, tmp_path, ["run", "--controller", str(tmp_path / "none.toml")], "no such preset or file")
    _refused(capsys, tmp_path, ["run", "--controller", "fast"], "controller 'fast': unknown; allowed: default, paper")


def test_a_signal_inside_one_long_control_period_stops_the_run(tmp_path: Path) -> None:
    """One control period of 500 000 physics steps (seconds of C): SIGINT stops it part-way.

    Before the stepping was capped per C call, the handler ran only after the whole period, so the
    run's simulated time would be a whole period (1000 s).
    """
    out = tmp_path / "out"
    args = ["--control-rate-hz", "1e-3", "--duration", "3000", "--timestep", "0.002", "--no-video"]
    proc = subprocess.Popen(
        [sys.executable, "-m", "wallclimb.cli.main", "run", *args, "--out", str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.monotonic() + 60
    while not any(out.glob(".wallclimb-rec-*")) and time.monotonic() < deadline:  # the loop has started
        time.sleep(0.05)
    time.sleep(0.5)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["interrupted"] is True
    assert 0.0 < summary["duration_s"] < 1000.0, "stopped inside the first control period"
