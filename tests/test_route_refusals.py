"""Routes that cannot be climbed are refused with one line and exit status 2, before ``--out`` exists:
holds that cannot be told apart (all at one height, four start holds at one point), a top hold within
reach of the start, a start hold a limb cannot reach (named), a start that puts the body into the floor."""

from __future__ import annotations

from pathlib import Path

import pytest

from wallclimb.cli.main import main


def _route(name: str, holds: list[tuple[str, float, float]], start: bool = True) -> str:
    head = f'name = "{name}"\n' + ('start = ["a", "b", "c", "d"]\n' if start else "")
    return head + "".join(f'[[hold]]\nid = "{i}"\ny = {y}\nz = {z}\n' for i, y, z in holds)


STANCE = [("a", -0.27, 1.6), ("b", 0.27, 1.6), ("c", -0.16, 0.3), ("d", 0.16, 0.3)]
"""The 1.75 m climber's start layout on the face (hands at 1.6 m, feet at 0.3 m)."""

CASES = [
    (
        "all-at-z-0",
        _route("flat", [("a", -0.3, 0.0), ("b", 0.3, 0.0), ("c", -0.1, 0.0), ("d", 0.1, 0.0)], start=False),
        ("hold (line 2): all 4 holds lie at one height (z = 0 m)",),
    ),
    (
        "start-at-one-point",
        _route("point", [(i, 0.0, 1.5) for i in "abcd"] + [("top", 0.0, 3.5)]),
        ("hold[1] (line ", "at the same point as hold[0]", "0.0 cm apart"),
    ),
    (
        "unreachable-start",
        _route("far", [("a", -0.27, 3.2), *STANCE[1:], ("top", 0.0, 5.0)]),
        ("route 'far': the start holds are out of reach: right_hand cannot reach start hold 'a'",),
    ),
    (
        "top-within-reach",
        _route("low", [*STANCE, ("top", 0.0, 1.85)]),
        ("route 'low': its top hold 'top' (z = 1.85 m) is within reach of the start",),
    ),
    ("top-is-a-start-hold", _route("short", STANCE), ("route 'short': its top hold", "is a start hold")),
    (
        "start-in-the-floor",
        _route("low30", [*STANCE[:2], ("c", -0.16, 0.15), ("d", 0.16, 0.15), ("top", 0.0, 4.0)]).replace(
            "[[hold]]", "[wall]\nangle_deg = 30.0\n[[hold]]", 1
        ),
        ("route 'low30': the start pose puts the ", " cm into the floor (", "start hold ", "higher holds"),
    ),
]


@pytest.mark.parametrize(("text", "expected"), [(c[1], c[2]) for c in CASES], ids=[c[0] for c in CASES])
def test_a_route_that_cannot_be_climbed_is_refused_with_one_line_before_out(
    text: str, expected: tuple[str, ...], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    route = tmp_path / "r.toml"
    route.write_text(text)
    out = tmp_path / "o"
    assert main(["run", "--route", str(route), "--out", str(out), "--no-video", "--duration", "0.1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    at = 0
    for part in expected:
        found = err.find(part, at)
        assert found >= 0, f"{part!r} not in {err!r}"
        at = found + len(part)
    assert not out.exists()


def test_the_same_start_with_its_top_out_of_reach_is_climbed(tmp_path: Path) -> None:
    """The refusals' counterpart: the stance above with the top hold 3 m up runs (exit 0)."""
    route = tmp_path / "r.toml"
    route.write_text(_route("ok", [*STANCE, ("top", 0.0, 4.0)]))
    assert main(["run", "--route", str(route), "--out", str(tmp_path / "o"), "--no-video", "--duration", "0.05"]) == 0


def test_wallclimb_model_refuses_the_same_way(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    route = tmp_path / "r.toml"
    route.write_text(_route("far", [("a", -0.27, 3.2), *STANCE[1:], ("top", 0.0, 5.0)]))
    assert main(["model", "--route", str(route), "--out", str(tmp_path / "m")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "cannot reach start hold 'a'" in err
    assert not (tmp_path / "m").exists()
