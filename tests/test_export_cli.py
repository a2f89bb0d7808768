"""``wallclimb export`` and ``run --export``: bad input is one line and exit 2; files are written
atomically (no temporary left, an old file kept when the export fails); stale and foreign files."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from _export_helpers import climb_run
from test_cli_errors import assert_one_error_line, run_cli

BAD: list[tuple[str, list[str], tuple[str, ...]]] = [
    ("missing-file", ["{dir}/nope.npz", "--out", "{tmp}/a.bvh"], ("nope.npz: no such file",)),
    ("foreign-file", ["{dir}/summary.json", "--out", "{tmp}/a.bvh"], ("not a readable .npz trajectory",)),
    ("unknown-format", ["{npz}", "--out", "{tmp}/a.obj", "--format", "obj"], ("invalid choice: 'obj'",)),
    ("unknown-suffix", ["{npz}", "--out", "{tmp}/a.obj"], ("cannot tell the format", "use .bvh, .glb, .usda")),
    ("fbx-suffix", ["{npz}", "--out", "{tmp}/a.glb", "--format", "fbx"], ("a fbx file name must end in .fbx",)),
    ("bad-skeleton", ["{npz}", "--out", "{tmp}/a.bvh", "--skeleton", "ue5"], ("invalid choice: 'ue5'",)),
    ("bad-rest", ["{npz}", "--out", "{tmp}/a.bvh", "--rest", "apose"], ("invalid choice: 'apose'",)),
    ("suffix-mismatch", ["{npz}", "--out", "{tmp}/a.glb", "--format", "usd"], ("must end in .usda or .usdc",)),
    ("empty-range", ["{npz}", "--out", "{tmp}/a.bvh", "--start", "6", "--end", "5"], ("empty time range",)),
    ("equal-range", ["{npz}", "--out", "{tmp}/a.bvh", "--start", "5", "--end", "5"], ("empty time range",)),
    ("past-end", ["{npz}", "--out", "{tmp}/a.bvh", "--end", "11"], ("--end 11 s is outside the trajectory (0-10 s)",)),
    ("before-start", ["{npz}", "--out", "{tmp}/a.bvh", "--start", "-1"], ("--start -1 s is outside",)),
    ("nan-start", ["{npz}", "--out", "{tmp}/a.bvh", "--start", "nan"], ("must be a finite number",)),
    ("zero-fps", ["{npz}", "--out", "{tmp}/a.bvh", "--fps", "0"], ("--fps: 0 is out of range; allowed: 1-1000",)),
    ("bad-units", ["{npz}", "--out", "{tmp}/a.bvh", "--units", "mm"], ("invalid choice: 'mm'",)),
    ("glb-in-cm", ["{npz}", "--out", "{tmp}/a.glb", "--units", "cm"], ("glTF is in metres by specification",)),
    ("fbx-in-cm", ["{npz}", "--out", "{tmp}/a.fbx", "--units", "cm"], ("FBX is converted from the metre glb",)),
    ("out-is-dir", ["{npz}", "--out", "{tmp}"], ("cannot tell the format",)),
    ("exists", ["{npz}", "--out", "{dir}/climb.bvh"], ("exists; pass --force",)),
]


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return climb_run(tmp_path_factory)


@pytest.mark.parametrize(("case", "args", "parts"), BAD, ids=[b[0] for b in BAD])
def test_bad_input_is_one_line_and_exit_2(
    case: str,
    args: list[str],
    parts: tuple[str, ...],
    run_dir: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    argv = [a.format(dir=run_dir, tmp=tmp_path, npz=run_dir / "trajectory.npz") for a in args]
    code, out, err = run_cli(["export", *argv], capsys)
    assert code == 2, (out, err)
    assert_one_error_line(err, *parts)
    assert list(tmp_path.iterdir()) == []  # nothing written, no temporary left


def test_failed_export_keeps_the_old_file(run_dir: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "keep.usda"
    code, _, _ = run_cli(["export", str(run_dir / "trajectory.npz"), "--out", str(out), "--end", "1"], capsys)
    assert code == 0
    before = out.read_bytes()
    code, _, err = run_cli(
        ["export", str(run_dir / "trajectory.npz"), "--out", str(out), "--force", "--end", "99"], capsys
    )
    assert code == 2 and "outside the trajectory" in err
    assert out.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.usda"]


def test_run_export_files_reported_and_no_temporaries(run_dir: Path) -> None:
    stdout = (run_dir / "run-stdout.txt").read_text()
    for name in ("climb.bvh", "climb.glb", "climb.usda"):
        assert f"wrote {run_dir / name}" in stdout
    assert not [p.name for p in run_dir.iterdir() if p.name.startswith(".climb")]


def test_run_export_unknown_format_fails_before_simulating(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = run_cli(["run", "--duration", "0.5", "--out", str(tmp_path / "r"), "--export", "bvh,obj"], capsys)
    assert code == 2
    assert_one_error_line(err, "--export: unknown format 'obj'; allowed: bvh, glb, usd, fbx")
    assert not (tmp_path / "r").exists()


def test_missing_optional_library_is_one_line(tmp_path: Path, run_dir: Path) -> None:
    # A Python without usd-core (import of pxr blocked): the user is told what to install, exit 2.
    code = "import sys; sys.modules['pxr'] = None\nfrom wallclimb.cli.main import main\nsys.exit(main(sys.argv[1:]))\n"
    for args in (
        ["export", str(run_dir / "trajectory.npz"), "--out", str(tmp_path / "a.usda")],
        ["run", "--duration", "0.5", "--out", str(tmp_path / "r"), "--export", "usd"],
    ):
        done = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, timeout=120)
        assert done.returncode == 2, done.stderr
        line = assert_one_error_line(done.stderr, "needs usd-core", "pip install 'wallclimb[export]'")
        assert "Traceback" not in line
    assert list(tmp_path.iterdir()) == []


def test_rerun_without_export_removes_stale_and_refuses_foreign(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "run"
    run = ["run", "--duration", "0.3", "--no-video", "--out"]
    assert run_cli([*run, str(out), "--export", "bvh"], capsys)[0] == 0
    assert (out / "climb.bvh").is_file()
    assert run_cli([*run, str(out)], capsys)[0] == 0
    assert not (out / "climb.bvh").exists()  # from the earlier run: gone, the directory holds one run
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "climb.glb").write_bytes(b"not ours")
    code, _, err = run_cli([*run, str(foreign), "--force", "--export", "bvh"], capsys)
    assert code == 2
    assert_one_error_line(err, "climb.glb already exists and was not written by wallclimb")
    assert (foreign / "climb.glb").read_bytes() == b"not ours"


def test_missing_blender_is_one_line(tmp_path: Path, run_dir: Path) -> None:
    # No `blender` on PATH (an empty directory) and no WALLCLIMB_BLENDER: --format fbx and
    # run --export fbx stop with one line that names Blender and how to install it, exit 2.
    empty = tmp_path / "bin"
    empty.mkdir()
    env = {k: v for k, v in os.environ.items() if k != "WALLCLIMB_BLENDER"} | {"PATH": str(empty)}
    code = "import sys\nfrom wallclimb.cli.main import main\nsys.exit(main(sys.argv[1:]))\n"
    for args in (
        ["export", str(run_dir / "trajectory.npz"), "--out", str(tmp_path / "a.fbx")],
        ["run", "--duration", "0.5", "--out", str(tmp_path / "r"), "--export", "fbx"],
    ):
        done = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, timeout=120, env=env)
        assert done.returncode == 2, done.stderr
        line = assert_one_error_line(done.stderr, "needs Blender (the `blender` command), which is not found")
        assert "apt-get install blender" in line and "Traceback" not in line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bin"]


def test_failing_blender_is_one_line_and_leaves_no_file(tmp_path: Path, run_dir: Path) -> None:
    # WALLCLIMB_BLENDER names a program that fails (`false`): one line, exit 2, no FBX nor temporary left.
    env = os.environ | {"WALLCLIMB_BLENDER": "false"}
    code = "import sys\nfrom wallclimb.cli.main import main\nsys.exit(main(sys.argv[1:]))\n"
    args = ["export", str(run_dir / "trajectory.npz"), "--out", str(tmp_path / "a.fbx")]
    done = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, timeout=120, env=env)
    assert done.returncode == 2, done.stderr
    assert_one_error_line(done.stderr, "--format fbx: Blender (false) could not convert the glb")
    assert list(tmp_path.iterdir()) == []


def test_mixamo_and_tpose_need_the_figure_s_bodies(tmp_path: Path, run_dir: Path) -> None:
    # A figure whose torso is called otherwise: --skeleton mixamo and --rest tpose refuse it in one
    # sentence that names the missing bodies and the option that works; --skeleton mjcf exports it.
    import dataclasses

    from wallclimb.errors import ExportError
    from wallclimb.outputs.export import ExportOptions, export_trajectory
    from wallclimb.outputs.trajectory import load_trajectory

    traj = load_trajectory(run_dir / "trajectory.npz")
    assert traj.climber_xml is not None and traj.climber_xml.count('<body name="torso"') == 1
    renamed = dataclasses.replace(
        traj, climber_xml=traj.climber_xml.replace('<body name="torso"', '<body name="chest"')
    )
    short = {"end_s": 0.2}
    with pytest.raises(ExportError, match=r"--skeleton mixamo needs .* lacks the bodies torso \(use --skeleton mjcf\)"):
        export_trajectory(renamed, tmp_path / "a.bvh", "bvh", ExportOptions(skeleton="mixamo", **short))
    no_arm = dataclasses.replace(
        traj, climber_xml=traj.climber_xml.replace('<body name="left_upper_arm"', '<body name="left_wing"')
    )
    with pytest.raises(ExportError, match=r"--rest tpose needs the bodies left_upper_arm and left_forearm"):
        export_trajectory(no_arm, tmp_path / "b.bvh", "bvh", ExportOptions(rest="tpose", **short))
    assert sorted(p.name for p in tmp_path.iterdir()) == []
    export_trajectory(renamed, tmp_path / "c.bvh", "bvh", ExportOptions(**short))
    assert "JOINT chest" in (tmp_path / "c.bvh").read_text()
