"""Every bad-input path of the CLI exits with status 2 and exactly one line on stderr, no traceback."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from wallclimb.cli.main import EXIT_USAGE, main

OK = 'name = "t"\n[[rule]]\nwhen = ["start"]\nthen = ["left_hand:swing"]\n'


def run_cli(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    """``main(args)`` in-process: (exit status, stdout, stderr); argparse's SystemExit becomes the status."""
    try:
        code = main(args)
    except SystemExit as exc:
        code = int(exc.code or 0)
    out, err = capsys.readouterr()
    return code, out, err


def assert_one_error_line(err: str, *parts: str) -> str:
    lines = err.splitlines()
    assert len(lines) == 1, err
    line = lines[0]
    assert line.startswith("wallclimb: error: "), line
    assert "Traceback" not in err
    for part in parts:
        assert part in line, f"{part!r} not in {line!r}"
    return line


# (id, file content (str or bytes), parts of the message after the file name)
STRATEGY_FILES: list[tuple[str, str | bytes, tuple[str, ...]]] = [
    ("toml-syntax", 'name = "t\n', ("line 1, column 10: TOML syntax error",)),
    ("unknown-top-level-key", 'nmae = "t"\n' + OK, ("nmae (line 1): unknown top-level key (did you mean 'name'?)",)),
    ("unknown-effector", OK.replace("left_hand:", "left_hnad:"), ("(line 4)", "did you mean 'left_hand'?", "allowed:")),
    (
        "unknown-state",
        OK.replace('"start"', '"start", "left_foot:hold"'),
        ("rule[0].when[1] (line 3): unknown state 'hold' (did you mean 'holding'?)",),
    ),
    (
        "unknown-action",
        OK.replace(":swing", ":mvoe"),
        ("unknown action 'mvoe' (did you mean 'move'?)", "allowed: swing"),
    ),
    ("wrong-type", OK + 'delay = "x"\n', ("rule[0].delay (line 5): must be a number of seconds",)),
    ("wrong-type-when", OK.replace('["start"]', '"start"'), ("rule[0].when (line 3): must be a list",)),
    ("wrong-type-give-up", OK + "[defaults]\ngive_up = true\n", ("defaults.give_up (line 6)",)),
    ("wrong-type-rule", 'name = "t"\nrule = 3\n', ("rule (line 2): must be an array of tables",)),
    ("wrong-type-limb", OK + "[limb]\nright_hand = 1\n", ("limb.right_hand (line 6): must be a table",)),
    ("wrong-type-pose", OK + "[pose]\nhands = 1\n", ("pose.hands (line 6): must be a table",)),
    ("negative-duration", OK + "delay = -0.5\n", ("rule[0].delay (line 5): -0.5 is out of range",)),
    ("nan-duration", OK + "[defaults]\nmove_limit = nan\n", ("defaults.move_limit (line 6): must be finite",)),
    ("infinite-duration", OK + "[defaults]\ngive_up = inf\n", ("defaults.give_up (line 6): must be finite",)),
    ("empty-when", OK.replace('["start"]', "[]"), ("rule[0].when (line 3): must not be empty",)),
    ("empty-then", OK.replace('["left_hand:swing"]', "[ ]"), ("rule[0].then (line 4): must not be empty",)),
    ("limb-for-unknown-effector", OK + "[limb.tail]\ngive_up = 1\n", ("limb.tail (line 5): unknown effector",)),
    ("duplicate-rules", OK + OK[11:], ("rule[1] (line 5): duplicates rule[0]",)),
    ("duplicate-keys", OK + "[defaults]\ngive_up = 1\ngive_up = 2\n", ("line 7", "'give_up' is defined twice")),
    ("not-utf8", b'name = "caf\xe9"\n', ("line 1: not UTF-8 text",)),
    ("empty-file", "", ("file is empty",)),
    ("whitespace-file", "\n \n", ("file is empty",)),
    ("huge-number", OK + "delay = 1" + "0" * 500 + "\n", ("rule[0].delay (line 5)", "out of range")),
    ("deep-nesting", "x = " + "[" * 5000 + "]" * 5000 + "\n", ("nested too deeply",)),
]


@pytest.mark.parametrize(("content", "parts"), [c[1:] for c in STRATEGY_FILES], ids=[c[0] for c in STRATEGY_FILES])
def test_bad_strategy_file_exits_2_with_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], content: str | bytes, parts: tuple[str, ...]
) -> None:
    path = tmp_path / "bad.toml"
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content, encoding="utf-8")
    out = tmp_path / "out"
    code, stdout, err = run_cli(["run", "--strategy", str(path), "--duration", "0.1", "--out", str(out)], capsys)
    assert code == EXIT_USAGE
    assert_one_error_line(err, f"wallclimb: error: {path}: ", *parts)
    assert stdout == ""
    assert not out.exists(), "bad input must not create the output directory"


def test_directory_and_missing_strategy_paths(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = str(tmp_path / "out")
    code, _, err = run_cli(["run", "--strategy", str(tmp_path), "--out", out], capsys)
    assert code == EXIT_USAGE
    assert_one_error_line(err, str(tmp_path), "is a directory, expected a .toml strategy file")
    code, _, err = run_cli(["run", "--strategy", str(tmp_path / "gone.toml"), "--out", out], capsys)
    assert code == EXIT_USAGE
    assert_one_error_line(err, "gone.toml: no such file")


ARGUMENTS: list[tuple[str, list[str], tuple[str, ...]]] = [
    ("duration-zero", ["--duration", "0"], ("--duration: 0 is out of range; allowed: > 0 and <= 86400 s",)),
    ("duration-negative", ["--duration", "-5"], ("--duration: -5 is out of range",)),
    ("duration-negative-exp", ["--duration", "-1e-3"], ("--duration: -1e-3 is out of range",)),
    ("duration-nan", ["--duration", "nan"], ("--duration: nan is out of range",)),
    ("duration-inf", ["--duration", "inf"], ("--duration: inf is out of range",)),
    ("duration-text", ["--duration", "ten"], ("--duration: must be a number, got 'ten'",)),
    ("duration-too-long", ["--duration", "1e6"], ("--duration: 1e6 is out of range",)),
    ("timestep-zero", ["--timestep", "0"], ("--timestep: 0 is out of range; allowed: >= 1e-06 and <= 0.01 s",)),
    ("timestep-negative", ["--timestep", "-1e-3"], ("--timestep: -1e-3 is out of range",)),
    ("timestep-too-big", ["--timestep", "0.02"], ("--timestep: 0.02 is out of range",)),
    ("height-low", ["--height-m", "1.0"], ("--height-m: 1.0 is out of range; allowed: >= 1.4 and <= 2.1 m",)),
    ("height-high", ["--height-m", "2.5"], ("--height-m: 2.5 is out of range",)),
    ("mass-low", ["--mass-kg", "20"], ("--mass-kg: 20 is out of range; allowed: >= 40 and <= 130 kg",)),
    ("mass-high", ["--mass-kg", "300"], ("--mass-kg: 300 is out of range",)),
    ("wall-low", ["--wall-height-m", "1"], ("--wall-height-m: 1 is out of range; allowed: >= 2 and <= 100 m",)),
    ("wall-nan", ["--wall-height-m", "nan"], ("--wall-height-m: nan is out of range",)),
    ("strategy-typo", ["--strategy", "crosswse"], ("unknown strategy 'crosswse' (did you mean 'crosswise'?)", "frog")),
    ("strategy-typo2", ["--strategy", "threetoone"], ("did you mean 'three-to-one'?",)),
    ("control-rate-zero", ["--control-rate-hz", "0"], ("--control-rate-hz: 0 is out of range",)),
    ("strategy-empty", ["--strategy", ""], ("unknown strategy ''",)),
    ("unknown-option", ["--durtion", "3"], ("unrecognized arguments: --durtion",)),
]


@pytest.mark.parametrize(("extra", "parts"), [a[1:] for a in ARGUMENTS], ids=[a[0] for a in ARGUMENTS])
def test_bad_argument_exits_2_with_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], extra: list[str], parts: tuple[str, ...]
) -> None:
    out = tmp_path / "out"
    code, stdout, err = run_cli(["run", "--out", str(out), *extra], capsys)
    assert code == EXIT_USAGE
    assert_one_error_line(err, *parts)
    assert stdout == ""
    assert not out.exists()


def test_missing_required_arguments(capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = run_cli(["run"], capsys)
    assert code == EXIT_USAGE
    assert_one_error_line(err, "--out")
    code, _, err = run_cli([], capsys)
    assert code == EXIT_USAGE
    assert_one_error_line(err, "command")
    code, _, err = run_cli(["climb"], capsys)
    assert code == EXIT_USAGE
    assert_one_error_line(err, "invalid choice: 'climb'")


def test_out_is_a_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    target = tmp_path / "file.txt"
    target.write_text("keep me")
    code, _, err = run_cli(["run", "--duration", "0.05", "--no-video", "--out", str(target)], capsys)
    assert code == EXIT_USAGE
    assert_one_error_line(err, f"--out {target}: exists and is not a directory")
    assert target.read_text() == "keep me"


def test_out_is_a_foreign_directory(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "notes.txt").write_text("mine")
    code, _, err = run_cli(["run", "--duration", "0.05", "--no-video", "--out", str(tmp_path)], capsys)
    assert code == EXIT_USAGE
    assert_one_error_line(err, "not created by wallclimb", "--force")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt"]


def test_strategies_show(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = run_cli(["strategies", "--show", "crosswse"], capsys)
    assert code == EXIT_USAGE
    assert_one_error_line(err, "did you mean 'crosswise'?")
    bad = tmp_path / "bad.toml"
    bad.write_text(OK.replace("left_hand:", "lefthand:"))
    code, _, err = run_cli(["strategies", "--show", str(bad)], capsys)
    assert code == EXIT_USAGE
    assert_one_error_line(err, f"{bad}: rule[0].then[0] (line 4): unknown effector 'lefthand'")
    good = tmp_path / "good.toml"
    good.write_text(OK)
    code, out, err = run_cli(["strategies", "--show", str(good)], capsys)
    assert (code, out, err) == (0, OK, "")
    code, out, _ = run_cli(["strategies", "--show", "frog"], capsys)
    assert code == 0 and out.startswith('name = "frog"')


@pytest.mark.parametrize(
    "args",
    [
        ["run", "--strategy", "{bad}", "--out", "{out}"],
        ["run", "--timestep", "-1", "--out", "{out}"],
        ["run", "--strategy", "frogg", "--out", "{out}"],
    ],
    ids=["strategy-file", "argument", "strategy-name"],
)
def test_real_process_exit_status(tmp_path: Path, args: list[str]) -> None:
    """The console entry point, as a user runs it: status 2, one line, no traceback."""
    bad = tmp_path / "bad.toml"
    bad.write_text(OK + "[limb.right_han]\n")
    argv = [a.format(bad=bad, out=tmp_path / "out") for a in args]
    proc = subprocess.run(
        [sys.executable, "-m", "wallclimb.cli.main", *argv], capture_output=True, text=True, timeout=60, check=False
    )
    assert proc.returncode == EXIT_USAGE, proc.stderr
    assert_one_error_line(proc.stderr)
    assert proc.stdout == ""


# The live front-ends: (id, arguments, parts of the message). Each fails before any window or server.
LIVE_ARGUMENTS: list[tuple[str, list[str], tuple[str, ...]]] = [
    ("studio-port-zero", ["studio", "--port", "0"], ("--port", "allowed: 1 to 65535")),
    ("studio-port-text", ["studio", "--port", "abc"], ("--port", "whole number")),
    ("studio-host", ["studio", "--host", "no.such.host.invalid"], ("--host", "not an address of this machine")),
    ("studio-strategy", ["studio", "--strategy", "missing.toml"], ("missing.toml: no such file",)),
    ("studio-out-file", ["studio", "--out", "README.md"], ("--out README.md: not a folder",)),
    ("studio-timestep", ["studio", "--timestep", "-1"], ("--timestep", "out of range")),
    ("view-height", ["view", "--height-m", "3"], ("--height-m", "out of range")),
]


@pytest.mark.parametrize(("args", "parts"), [a[1:] for a in LIVE_ARGUMENTS], ids=[a[0] for a in LIVE_ARGUMENTS])
def test_live_front_ends_bad_input(
    args: list[str], parts: tuple[str, ...], capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(Path(__file__).resolve().parents[1])  # README.md: a file, not a folder
    monkeypatch.setenv("DISPLAY", ":0")  # `view` checks its arguments before it looks for a display
    code, _, err = run_cli(args, capsys)
    assert code == EXIT_USAGE
    assert_one_error_line(err, *parts)
