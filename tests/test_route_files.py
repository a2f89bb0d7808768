"""Route files: every kind of mistake gives one RouteError line (file, key path, line, what is allowed);
the built-in and generated routes load, and `wallclimb routes` lists them."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from wallclimb.cli.main import main
from wallclimb.errors import RouteError
from wallclimb.routes import builtin_route_names, load_route, parse_route
from wallclimb.routes.route import HAND_KINDS

OK = 'name = "t"\n[[hold]]\ny = 0.2\nz = 1.0\n'
"""The smallest valid route: one jug."""


def _err(text: str, source: str = "r.toml") -> str:
    with pytest.raises(RouteError) as info:
        parse_route(text, source=source)
    message = str(info.value)
    assert "\n" not in message and "\r" not in message, message
    assert message.startswith(f"{source}: "), message
    return message


# (id, document, substrings the message must contain, in order)
CASES: list[tuple[str, str, tuple[str, ...]]] = [
    ("syntax", 'name = "t\n', ("TOML syntax error",)),
    ("unknown-top", 'nmae = "t"\n' + OK, ("nmae (line 1): unknown top-level key (did you mean 'name'?)", "allowed:")),
    ("missing-name", "[[hold]]\ny = 0\nz = 1\n", ("name: missing",)),
    ("no-holds", 'name = "t"\n', ("hold: missing", "[[hold]]")),
    ("hold-not-array", 'name = "t"\n[hold]\ny = 0\nz = 1\n', ("hold", "[[hold]] (two brackets)")),
    ("missing-z", 'name = "t"\n[[hold]]\ny = 0\n', ("hold[0].z (line 2): missing",)),
    ("unknown-hold-key", OK + "colour = 1\n", ("hold[0].colour (line 5): unknown key", "allowed: id, y, z, kind")),
    ("y-not-number", 'name = "t"\n[[hold]]\ny = "left"\nz = 1\n', ("hold[0].y (line 3): must be a number",)),
    ("y-out-of-wall", 'name = "t"\n[[hold]]\ny = 4.0\nz = 1\n', ("hold[0].y (line 3): 4.0 is out of range", "-3 to 3")),
    (
        "z-above-wall",
        'name = "t"\n[wall]\nheight_m = 3.0\n[[hold]]\ny = 0\nz = 3.5\n',
        ("hold[0].z (line 6): 3.5 is out of range", "0 to 3"),
    ),
    ("unknown-kind", OK + 'kind = "jugg"\n', ("hold[0].kind (line 5): unknown kind 'jugg' (did you mean 'jug'?)",)),
    ("duplicate-id", OK + 'id = "a"\n[[hold]]\nid = "a"\ny = 0\nz = 2\n', ("hold[1].id", "already the id of hold[0]")),
    ("empty-id", OK + 'id = ""\n', ("hold[0].id (line 5): must be a non-empty string",)),
    ("angle-range", 'name = "t"\n[wall]\nangle_deg = 45\n' + OK[10:], ("wall.angle_deg (line 3): 45 is out of range",)),
    ("wall-key", 'name = "t"\n[wall]\nwidth_m = 3\n' + OK[10:], ("wall.width_m (line 3): unknown key", "height_m")),
    ("kind-table", 'name = "t"\n[kinds.sloper]\nradius_m = 1\n' + OK[10:], ("kinds.sloper", "unknown key", "jug")),
    (
        "kind-value",
        'name = "t"\n[kinds.jug]\nhand_pull_bw = -1\n' + OK[10:],
        ("kinds.jug.hand_pull_bw (line 3)", "0 to 5"),
    ),
    ("kind-key", 'name = "t"\n[kinds.jug]\nstrength = 1\n' + OK[10:], ("kinds.jug.strength (line 3): unknown key",)),
    ("start-length", 'start = ["a"]\n' + OK, ("start (line 1): must be four hold ids",)),
    (
        "start-unknown",
        'start = ["0", "x", "0", "0"]\n' + OK,
        (
            "start",
            "left_hand's hold 'x' is not the id of any hold",
        ),
    ),
    (
        "start-foot-for-hand",
        'start = ["f", "a", "b", "c"]\nname = "t"\n'
        + "".join(
            f'[[hold]]\nid = "{i}"\ny = {k * 0.1}\nz = 1\nkind = "{"foot" if i == "f" else "jug"}"\n'
            for k, i in enumerate("fabc")
        ),
        (
            "start",
            "right_hand cannot use hold 'f'",
        ),
    ),
    ("start-same-hold", 'start = ["0", "0", "0", "0"]\n' + OK, ("start", "four different holds")),
    ("only-foot-holds", OK + 'kind = "foot"\n', ("hold", "no hold a hand can use")),
]


@pytest.mark.parametrize(("text", "expected"), [(c[1], c[2]) for c in CASES], ids=[c[0] for c in CASES])
def test_each_mistake_is_one_line_naming_where_and_what(text: str, expected: tuple[str, ...]) -> None:
    message = _err(text)
    at = 0
    for part in expected:
        found = message.find(part, at)
        assert found >= 0, f"{part!r} not in {message!r}"
        at = found + len(part)


def test_cli_refuses_a_broken_route_file_with_one_line_and_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text(OK + 'kind = "sloper"\n')
    assert main(["run", "--route", str(bad), "--out", str(tmp_path / "o"), "--no-video", "--duration", "0.1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert f"{bad}: hold[0].kind (line 5): unknown kind 'sloper'" in err
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize(
    ("name", "expected"),
    [("ladderr", "unknown route 'ladderr' (did you mean 'ladder'?)"), ("random:x", "seed must be a whole number")],
)
def test_unknown_names_and_bad_seeds(name: str, expected: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["routes", "--show", name]) == 2
    assert expected in capsys.readouterr().err


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(RouteError, match="no such file"):
        load_route(tmp_path / "nope.toml")


def test_builtins_and_the_example_load_and_are_listed(capsys: pytest.CaptureFixture[str]) -> None:
    assert set(builtin_route_names()) >= {"ladder", "beginner"}
    example = Path(__file__).parent.parent / "examples" / "routes" / "my-route.toml"
    assert load_route(example).holds
    assert main(["routes"]) == 0
    out = capsys.readouterr().out
    for name in ("ladder", "beginner", "random:SEED", "random-hard:SEED"):
        assert name in out


@pytest.mark.parametrize("seed", [0, 1, 2, 99])
def test_random_routes_are_reproducible_and_climbable(seed: int) -> None:
    a, b = load_route(f"random:{seed}"), load_route(f"random:{seed}")
    assert a == b
    assert a != load_route(f"random:{seed + 1}")
    # Climbable: on each side the hand holds and the foot holds rise in steps of at most 0.40 m from
    # the start region to the top, and the highest hand hold is within 0.6 m of the wall's top edge.
    assert a.wall_height_m is not None
    for side in (-1.0, 1.0):
        for hand in (True, False):
            z = sorted(h.z_m for h in a.holds if np.sign(h.y_m) == side and (h.kind in HAND_KINDS) == hand)
            assert z[0] < (2.0 if hand else 0.3)
            assert max(np.diff(z)) <= 0.40 + 1e-9
            assert z[-1] >= a.wall_height_m - 0.6 - 0.4
    assert a.holds[a.top_index].z_m >= a.wall_height_m - 0.6 - 0.4


@pytest.mark.parametrize("seed", [0, 1, 1000])
def test_hard_routes_are_sparse_columns_that_walk_sideways(seed: int) -> None:
    hard, easy = load_route(f"random-hard:{seed}"), load_route(f"random:{seed}")
    assert hard == load_route(f"random-hard:{seed}") and hard != load_route(f"random-hard:{seed + 1}")
    assert len(hard.holds) < len(easy.holds)
    for column, base_y in (("rh", -0.27), ("lh", 0.27), ("rf", -0.16), ("lf", 0.16)):
        col = sorted((h for h in hard.holds if h.id.startswith(column)), key=lambda h: h.z_m)
        z = np.array([h.z_m for h in col])
        y = np.array([h.y_m for h in col])
        # each step within any body's reach (ids are rounded to the millimetre); sideways by up to 10 cm
        assert max(np.diff(z)) <= (0.50 if column.endswith("f") else 0.45) + 1e-3
        assert max(abs(np.diff(y))) <= 0.10 + 1e-3
        assert max(abs(y - base_y)) <= 0.22 + 1e-3
        assert np.ptp(y) > 0.05
    assert hard.holds[hard.top_index].z_m >= 5.0


def test_hard_routes_have_more_crimps() -> None:
    def crimp_share(name: str) -> float:
        hands = [h for h in load_route(name).holds if h.kind in HAND_KINDS]
        return sum(h.kind == "crimp" for h in hands) / len(hands)

    hard = np.mean([crimp_share(f"random-hard:{s}") for s in range(40)])
    easy = np.mean([crimp_share(f"random:{s}") for s in range(40)])
    assert hard > 1.5 * easy


def test_show_writes_route_files_that_load_back(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    for name in ("beginner", "random:5", "random-hard:5"):
        assert main(["routes", "--show", name]) == 0
        path = tmp_path / "r.toml"
        path.write_text(capsys.readouterr().out)
        assert load_route(path).holds == load_route(name).holds
