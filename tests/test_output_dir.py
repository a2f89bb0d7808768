"""``--out`` rules and atomic writes: wallclimb writes only its own files, never half of one, deletes nothing else."""

from __future__ import annotations

import json
import os
import stat
from pathlib import Path

import pytest

from wallclimb.cli.main import EXIT_USAGE, main
from wallclimb.errors import OutputDirectoryError
from wallclimb.outputs.atomic import atomic_path, write_text_atomic, write_with_atomic
from wallclimb.outputs.run_dir import MARKER, RUN_OUTPUTS, is_ours, prepare_output_dir

RUN = ["run", "--duration", "0.1", "--no-video"]


def snapshot(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in folder.iterdir() if p.is_file()}


def temp_leftovers(folder: Path) -> list[str]:
    """Temporary files of atomic writes (``.<name>.*``) and recorder folders left behind."""
    return sorted(p.name for p in folder.iterdir() if p.name.startswith(".") and p.name != MARKER)


def test_new_directory_is_created_and_marked(tmp_path: Path) -> None:
    out = tmp_path / "a" / "b"
    assert prepare_output_dir(out) == out
    assert is_ours(out)
    assert json.loads((out / MARKER).read_text()) == {"written_by": "wallclimb"}


def test_empty_existing_directory_is_accepted(tmp_path: Path) -> None:
    prepare_output_dir(tmp_path)
    assert is_ours(tmp_path)


def test_foreign_directory_is_refused_without_force(tmp_path: Path) -> None:
    (tmp_path / "thesis.tex").write_text("precious")
    with pytest.raises(
        OutputDirectoryError, match="not created by wallclimb; choose another directory or pass --force"
    ):
        prepare_output_dir(tmp_path)
    assert not (tmp_path / MARKER).exists()


def test_force_never_replaces_a_foreign_file_with_an_output_name(tmp_path: Path) -> None:
    (tmp_path / "summary.json").write_text("not ours")
    with pytest.raises(OutputDirectoryError, match=r"summary\.json already exists and was not written by wallclimb"):
        prepare_output_dir(tmp_path, force=True, outputs=RUN_OUTPUTS)
    assert (tmp_path / "summary.json").read_text() == "not ours"
    assert not (tmp_path / MARKER).exists()


def test_out_pointing_at_a_file_or_below_one(tmp_path: Path) -> None:
    f = tmp_path / "f"
    f.write_text("x")
    with pytest.raises(OutputDirectoryError, match="exists and is not a directory"):
        prepare_output_dir(f)
    with pytest.raises(OutputDirectoryError, match="cannot create or write"):
        prepare_output_dir(f / "sub")
    assert f.read_text() == "x"


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write anywhere")
def test_unwritable_directory(tmp_path: Path) -> None:
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(stat.S_IRUSR | stat.S_IXUSR)
    try:
        with pytest.raises(OutputDirectoryError, match=r"not writable|cannot create or write"):
            prepare_output_dir(ro / "out")
    finally:
        ro.chmod(stat.S_IRWXU)


def test_unwritable_directory_any_user(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import wallclimb.outputs.run_dir as run_dir

    monkeypatch.setattr(run_dir.os, "access", lambda *a, **k: False)
    with pytest.raises(OutputDirectoryError, match=r"directory is not writable"):
        prepare_output_dir(tmp_path / "out")


def test_cli_force_keeps_foreign_files_and_reuse_of_own_directory(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / "notes.txt").write_text("keep")
    (out / "data").mkdir()
    (out / "data" / "raw.bin").write_bytes(b"\x00\x01")
    assert main([*RUN, "--out", str(out)]) == EXIT_USAGE
    assert "pass --force" in capsys.readouterr().err
    assert main([*RUN, "--out", str(out), "--force"]) == 0
    names = {p.name for p in out.iterdir()}
    assert {"notes.txt", "data", "summary.json", "trajectory.npz", MARKER} <= names
    assert (out / "notes.txt").read_text() == "keep"
    assert (out / "data" / "raw.bin").read_bytes() == b"\x00\x01"
    assert temp_leftovers(out) == []
    # The directory is now wallclimb's: a second run needs no --force, replaces its own outputs only.
    first = json.loads((out / "summary.json").read_text())
    assert main([*RUN, "--duration", "0.2", "--out", str(out)]) == 0
    second = json.loads((out / "summary.json").read_text())
    assert first["requested_duration_s"] == 0.1 and second["requested_duration_s"] == 0.2
    assert (out / "notes.txt").read_text() == "keep"
    assert temp_leftovers(out) == []


def test_output_files_have_normal_permissions(tmp_path: Path) -> None:
    old = os.umask(0o022)
    try:
        write_text_atomic(tmp_path / "a.txt", "x")
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "a.txt").stat().st_mode) == 0o644


def test_atomic_write_leaves_old_file_on_failure(tmp_path: Path) -> None:
    target = tmp_path / "summary.json"
    target.write_text("old")

    def half_then_crash(tmp: Path) -> None:
        tmp.write_text("half")
        raise KeyboardInterrupt  # e.g. a second Ctrl-C while writing

    with pytest.raises(KeyboardInterrupt):
        write_with_atomic(target, half_then_crash)
    assert target.read_text() == "old"
    assert temp_leftovers(tmp_path) == []
    with pytest.raises(RuntimeError), atomic_path(tmp_path / "new.npz") as tmp:
        tmp.write_bytes(b"partial")
        raise RuntimeError
    assert not (tmp_path / "new.npz").exists()
    assert temp_leftovers(tmp_path) == []


def test_atomic_write_replaces_whole_file(tmp_path: Path) -> None:
    target = tmp_path / "t.txt"
    write_text_atomic(target, "a" * 10_000)
    write_text_atomic(target, "b")
    assert target.read_text() == "b"
    assert temp_leftovers(tmp_path) == []


def test_model_subcommand_respects_the_rules(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "x").write_text("x")
    assert main(["model", "--out", str(tmp_path)]) == EXIT_USAGE
    assert "pass --force" in capsys.readouterr().err
    assert snapshot(tmp_path) == {"x": b"x"}
