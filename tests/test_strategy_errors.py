"""Every malformed strategy document and file gives one StrategyError line: file, key path, line, what is allowed."""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

from wallclimb.climbing.loader import (
    MAX_FILE_BYTES,
    builtin_names,
    builtin_text,
    load_strategy,
    locate_key,
    parse_strategy,
    read_strategy_file,
)
from wallclimb.climbing.strategy import LimbTiming, Rule, Strategy, suggest
from wallclimb.errors import StrategyError

OK = 'name = "t"\n[[rule]]\nwhen = ["start"]\nthen = ["left_hand:swing"]\n'
"""The smallest valid strategy: four lines."""


def _err(text: str, source: str = "s.toml") -> str:
    with pytest.raises(StrategyError) as info:
        parse_strategy(text, source=source)
    message = str(info.value)
    assert "\n" not in message and "\r" not in message, message
    assert message.startswith(f"{source}: "), message
    return message


# (id, document, substrings the message must contain, in order)
CASES: list[tuple[str, str, tuple[str, ...]]] = [
    ("syntax", 'name = "t\n[[rule]]\n', ("line 1, column 10: TOML syntax error",)),
    ("syntax-eof", 'name = "t"\nx =', ("TOML syntax error",)),
    ("duplicate-key", 'name = "a"\nname = "b"\n' + OK[10:], ("line 2", "'name' is defined twice")),
    ("duplicate-table", OK + "[defaults]\ngive_up = 1\n[defaults]\nmove_limit = 1\n", ("line 7", "defined twice")),
    (
        "unknown-top",
        'nmae = "x"\n' + OK,
        ("nmae (line 1): unknown top-level key (did you mean 'name'?)", "allowed: name"),
    ),
    ("unknown-top-quoted", '"a:b\\nc" = 1\n' + OK, ('"a:b\\nc" (line 1): unknown top-level key', "allowed:")),
    (
        "unknown-effector",
        OK.replace("left_hand:swing", "left_hnd:swing"),
        ("rule[0].then[0] (line 4): unknown effector 'left_hnd' (did you mean 'left_hand'?)", "allowed: right_hand"),
    ),
    (
        "unknown-state",
        OK + '[[rule]]\nwhen = ["left_hand:holdng"]\nthen = ["left_hand:swing"]\n',
        ("rule[1].when[0] (line 6): unknown state 'holdng' (did you mean 'holding'?)", "allowed: holding, moving"),
    ),
    (
        "unknown-action",
        OK.replace(":swing", ":swng"),
        ("rule[0].then[0] (line 4): unknown action 'swng' (did you mean 'swing'?)", "allowed: swing, move"),
    ),
    (
        "action-no-colon",
        OK.replace('"left_hand:swing"', '"swing"'),
        ("rule[0].then[0] (line 4): 'swing' is not an action",),
    ),
    ("event-no-colon", OK.replace('"start"', '"strat"'), ("rule[0].when[0] (line 3)", "(did you mean 'start'?)")),
    (
        "when-string",
        OK.replace('["start"]', '"start"'),
        ("rule[0].when (line 3): must be a list of strings", "got str"),
    ),
    ("when-int-item", OK.replace('["start"]', "[1]"), ("rule[0].when[0] (line 3): events are strings", "got int 1")),
    ("when-nested", OK.replace('["start"]', '[["start"]]'), ("rule[0].when[0] (line 3)", "got list")),
    ("when-inline-table", OK.replace('["start"]', "[{a = 1}]"), ("rule[0].when[0] (line 3)", "got dict")),
    ("then-table", OK.replace('["left_hand:swing"]', "{a = 1}"), ("rule[0].then (line 4): must be a list",)),
    ("when-empty", OK.replace('["start"]', "[]"), ("rule[0].when (line 3): must not be empty",)),
    ("then-empty", OK.replace('["left_hand:swing"]', "[]"), ("rule[0].then (line 4): must not be empty",)),
    ("when-missing", 'name = "t"\n[[rule]]\nthen = ["left_hand:swing"]\n', ("rule[0].when (line 2): missing",)),
    ("then-missing", 'name = "t"\n[[rule]]\nwhen = ["start"]\n', ("rule[0].then (line 2): missing",)),
    (
        "when-twice",
        OK.replace('["start"]', '["start", "start"]'),
        ("rule[0].when[1] (line 3): 'start' is listed twice",),
    ),
    (
        "delay-string",
        OK + 'delay = "x"\n',
        ("rule[0].delay (line 5): must be a number of seconds, got str 'x'", "allowed"),
    ),
    ("delay-bool", OK + "delay = true\n", ("rule[0].delay (line 5): must be a number of seconds, got bool",)),
    (
        "delay-negative",
        OK + "delay = -1\n",
        ("rule[0].delay (line 5): -1 is out of range", "allowed: a number of seconds >= 0"),
    ),
    ("delay-nan", OK + "delay = nan\n", ("rule[0].delay (line 5): must be finite, got nan",)),
    ("delay-inf", OK + "delay = inf\n", ("rule[0].delay (line 5): must be finite, got inf",)),
    ("delay-neg-inf", OK + "delay = -inf\n", ("rule[0].delay (line 5): must be finite",)),
    ("delay-huge", OK + "delay = 1e308\n", ("rule[0].delay (line 5): 1e+308 is out of range", "<= 86400")),
    ("delay-bigint", OK + "delay = " + "9" * 400 + "\n", ("rule[0].delay (line 5)", "is out of range")),
    ("delay-date", OK + "delay = 1979-05-27\n", ("rule[0].delay (line 5): must be a number of seconds, got date",)),
    (
        "rule-unknown-key",
        OK + "dealy = 1\n",
        ("rule[0].dealy (line 5): unknown key (did you mean 'delay'?)", "allowed: when"),
    ),
    ("rule-int", 'name = "t"\nrule = 3\n', ("rule (line 2): must be an array of tables written [[rule]], got int 3",)),
    ("rule-table", OK.replace("[[rule]]", "[rule]"), ("rule (line 2): must be an array of tables; write [[rule]]",)),
    ("rule-int-list", 'name = "t"\nrule = [1, 2]\n', ("rule[0] (line 2): must be a table, got int 1",)),
    ("rule-empty-list", 'name = "t"\nrule = []\n', ("rule (line 2): is empty",)),
    ("rule-missing", 'name = "t"\n', ("rule: missing",)),
    ("duplicate-rule", OK + OK[11:], ("rule[1] (line 5): duplicates rule[0]",)),
    (
        "duplicate-rule-reordered",
        OK.replace('["left_hand:swing"]', '["left_hand:swing", "left_foot:swing"]')
        + '[[rule]]\nwhen = ["start"]\nthen = ["left_foot:swing", "left_hand:swing"]\n',
        ("rule[1] (line 5): duplicates rule[0]",),
    ),
    ("no-start", OK.replace('"start"', '"left_hand:holding"'), ("rule (line 2): no rule has 'start'",)),
    ("name-missing", OK[11:], ("name: missing",)),
    (
        "name-misplaced",
        "[defaults]\ngive_up = 1\n" + OK,
        ("name: missing", "found defaults.name", "before the first [table]"),
    ),
    ("name-int", OK.replace('"t"', "3"), ("name (line 1): must be a non-empty string, got 3",)),
    ("name-blank", OK.replace('"t"', '"  "'), ("name (line 1): must be a non-empty string",)),
    ("name-newline", OK.replace('"t"', '"a\\nb"'), ("name (line 1): must be one line of printable text",)),
    ("description-int", "description = 5\n" + OK, ("description (line 1): must be a string, got int 5",)),
    (
        "defaults-int",
        "defaults = 5\n" + OK,
        ("defaults (line 1): must be a table, got int 5", "allowed: a [defaults] table"),
    ),
    (
        "defaults-unknown",
        OK + "[defaults]\ngiveup = 1\n",
        ("defaults.giveup (line 6): unknown key (did you mean 'give_up'?)",),
    ),
    (
        "give-up-bool",
        OK + "[defaults]\ngive_up = true\n",
        ("defaults.give_up (line 6): must be a number of seconds, got bool",),
    ),
    ("give-up-zero", OK + "[defaults]\ngive_up = 0\n", ("defaults.give_up (line 6): 0 is out of range", "> 0")),
    ("give-up-negative", OK + "[defaults]\ngive_up = -2.5\n", ("defaults.give_up (line 6): -2.5 is out of range",)),
    ("give-up-nan", OK + "[defaults]\ngive_up = nan\n", ("defaults.give_up (line 6): must be finite, got nan",)),
    ("give-up-inf", OK + "[defaults]\ngive_up = +inf\n", ("defaults.give_up (line 6): must be finite, got inf",)),
    (
        "move-after-negative",
        OK + "[defaults]\nmove_after = -0.1\n",
        ("defaults.move_after (line 6): -0.1 is out of range",),
    ),
    ("move-limit-string", OK + '[defaults]\nmove_limit = "1"\n', ("defaults.move_limit (line 6): must be a number",)),
    (
        "move-ramp-negative",
        OK + "[defaults]\nmove_ramp = -0.3\n",
        ("defaults.move_ramp (line 6): -0.3 is out of range",),
    ),
    (
        "swing-ramp-negative",
        OK + "[defaults]\nswing_ramp = -0.2\n",
        ("defaults.swing_ramp (line 6): -0.2 is out of range",),
    ),
    (
        "release-ramp-negative",
        OK + "[limb.left_hand]\nrelease_ramp = -0.1\n",
        ("limb.left_hand.release_ramp (line 6): controller tuning", "ControllerConfig.release_ramp_s", "--controller"),
    ),
    (
        "hang-too-far",
        OK + "[defaults]\nhang_m = 0.5\n",
        ("defaults.hang_m (line 6): controller tuning, no longer a strategy key", "ControllerConfig.hang_m"),
    ),
    (
        "hang-string",
        OK + '[limb.right_hand]\nhang_m = "0.1"\n',
        ("limb.right_hand.hang_m (line 6): controller tuning", "remove it from the strategy file"),
    ),
    (
        "hang-effort-negative",
        OK + "[limb.left_hand]\nhang_effort_weight = -1\n",
        ("limb.left_hand.hang_effort_weight (line 6): controller tuning", "ControllerConfig.hang_effort_weight"),
    ),
    (
        "reach-negative",
        OK + "[defaults]\nreach_tolerance = -1\n",
        ("defaults.reach_tolerance (line 6)", "allowed: 0 <"),
    ),
    ("reach-too-big", OK + "[defaults]\nreach_tolerance = 4\n", ("defaults.reach_tolerance (line 6)", "(pi)")),
    ("deep-table", OK + "[defaults.a.b.c.d.e.f.g]\nx = 1\n", ("defaults.a (line 5): unknown key",)),
    ("limb-int", "limb = 1\n" + OK, ("limb (line 1): must be a table, got int 1",)),
    ("limb-effector-int", OK + "[limb]\nright_hand = 1\n", ("limb.right_hand (line 6): must be a table, got int 1",)),
    (
        "limb-unknown",
        OK + "[limb.right_hnd]\ngive_up = 1\n",
        ("limb.right_hnd (line 5): unknown effector (did you mean 'right_hand'?)", "allowed: right_hand, left_hand"),
    ),
    ("limb-unknown-int", OK + "[limb]\nhead = 1\n", ("limb.head (line 6): unknown effector",)),
    (
        "limb-key",
        OK + "[limb.left_foot]\ngive_upp = 1\n",
        ("limb.left_foot.give_upp (line 6): unknown key (did you mean",),
    ),
    (
        "limb-value",
        OK + "[limb.left_foot]\nmove_limit = nan\n",
        ("limb.left_foot.move_limit (line 6): must be finite",),
    ),
    ("pose-int", "pose = 3\n" + OK, ("pose (line 1): must be a table, got int 3",)),
    ("pose-group-int", OK + "[pose]\nhands = 3\n", ("pose.hands (line 6): must be a table, got int 3", "allowed:")),
    (
        "pose-group",
        OK + "[pose.handz.swing]\nelbow_flex = 3\n",
        ("pose.handz (line 5): unknown pose table (did you mean 'hands'?)",),
    ),
    (
        "pose-kind",
        OK + "[pose.hands.swng]\nelbow_flex = 3\n",
        ("pose.hands.swng (line 5): unknown pose (did you mean 'swing'?)",),
    ),
    ("pose-kind-int", OK + "[pose.hands]\nswing = 3\n", ("pose.hands.swing (line 6): must be a table of DOF angles",)),
    (
        "pose-dof",
        OK + "[pose.hands.swing]\nelbow_flx = 3\n",
        ("pose.hands.swing.elbow_flx (line 6): unknown DOF for right_hand (did you mean 'elbow_flex'?)", "allowed:"),
    ),
    ("pose-leg-dof-on-arm", OK + "[pose.left_hand.hold]\nknee_flex = 3\n", ("pose.left_hand.hold.knee_flex (line 6)",)),
    (
        "pose-nan",
        OK + "[pose.feet.hold]\nknee_flex = nan\n",
        ("pose.feet.hold.knee_flex (line 6): must be an angle in degrees",),
    ),
    ("pose-huge", OK + "[pose.feet.hold]\nknee_flex = 1e300\n", ("pose.feet.hold.knee_flex (line 6)", "-360 to 360")),
    ("pose-string", OK + '[pose.feet.hold]\nknee_flex = "90"\n', ("pose.feet.hold.knee_flex (line 6)", "got '90'")),
    ("pose-bool", OK + "[pose.feet.hold]\nknee_flex = false\n", ("pose.feet.hold.knee_flex (line 6)",)),
    ("deep-arrays", "x = " + "[" * 3000 + "]" * 3000 + "\n", ("nested too deeply",)),
    ("deep-inline", "x = " + "{a=" * 1000 + "1" + "}" * 1000 + "\n", ("nested too deeply",)),
    ("empty", "", ("file is empty",)),
    ("whitespace", "  \n\t\n \r\n", ("file is empty",)),
    ("comments-only", "# a\n   # b\n", ("file is empty",)),
    ("nul", 'name = "t"\x00\n', ("TOML syntax error",)),
    ("lone-cr", 'name = "t"\r[[rule]]\r', ("TOML syntax error",)),
]


@pytest.mark.parametrize(("doc", "expected"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_malformed_document_gives_one_clear_line(doc: str, expected: tuple[str, ...]) -> None:
    message = _err(doc)
    pos = 0
    for part in expected:
        found = message.find(part, pos)
        assert found >= 0, f"{part!r} not in {message!r}"
        pos = found + len(part)
    assert len(message) < 400, message


def test_huge_values_are_shortened_in_messages() -> None:
    message = _err('name = "t"\n[[rule]]\nwhen = ["' + "x" * 5000 + '"]\nthen = ["left_hand:swing"]\n')
    assert "..." in message and len(message) < 400


@pytest.mark.parametrize("name", builtin_names())
def test_builtin_strategies_load(name: str) -> None:
    strategy = load_strategy(name)
    assert strategy.name == name and strategy.rules


def test_crlf_and_bom_are_accepted(tmp_path: Path) -> None:
    crlf = OK.replace("\n", "\r\n")
    assert parse_strategy(crlf).name == "t"
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf" + crlf.encode())
    strategy = read_strategy_file(path)
    assert strategy.rules[0].then == ("left_hand:swing",)


def test_crlf_line_numbers_are_right() -> None:
    message = _err((OK + "dealy = 1\n").replace("\n", "\r\n"))
    assert "rule[0].dealy (line 5)" in message


@pytest.mark.parametrize(
    ("data", "expected"),
    [
        (b'name = "t\xe9"\n', "line 1: not UTF-8 text (invalid byte 0xe9 at offset 9); save the file as UTF-8"),
        (b"\n\n\xff\xfe", "line 3: not UTF-8 text"),
        (b"\x89PNG\r\n\x1a\n\x00\x00", "not UTF-8 text"),
        (b"", "file is empty"),
        (b"\xef\xbb\xbf", "file is empty"),
    ],
    ids=["latin1", "utf16-bom", "binary", "empty", "bom-only"],
)
def test_bad_files(tmp_path: Path, data: bytes, expected: str) -> None:
    path = tmp_path / "bad.toml"
    path.write_bytes(data)
    with pytest.raises(StrategyError) as info:
        load_strategy(path)
    assert str(info.value).startswith(f"{path}: ")
    assert expected in str(info.value)


def test_directory_missing_and_special_paths(tmp_path: Path) -> None:
    with pytest.raises(StrategyError, match=r"is a directory, expected a \.toml strategy file"):
        load_strategy(tmp_path)
    with pytest.raises(StrategyError, match=r"nope\.toml: no such file"):
        load_strategy(tmp_path / "nope.toml")
    with pytest.raises(StrategyError, match="no such file"):
        load_strategy(str(tmp_path / "nope"))
    fifo = tmp_path / "fifo.toml"
    os.mkfifo(fifo)  # reading it would block forever: must be refused without opening it
    with pytest.raises(StrategyError, match="is not a regular file"):
        load_strategy(fifo)


def test_too_large_file(tmp_path: Path) -> None:
    path = tmp_path / "big.toml"
    path.write_text(OK + "#" * (MAX_FILE_BYTES + 10) + "\n")
    with pytest.raises(StrategyError, match=f"larger than {MAX_FILE_BYTES} bytes"):
        load_strategy(path)


def test_unreadable_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = tmp_path / "secret.toml"
    path.write_text(OK)
    if os.geteuid() != 0:
        path.chmod(0)
    else:  # root reads anything: simulate the permission error

        def refuse(self: Path, *args: object, **kwargs: object) -> None:
            raise PermissionError(13, "Permission denied", str(self))

        monkeypatch.setattr(Path, "open", refuse)
    with pytest.raises(StrategyError, match=r"secret\.toml: cannot read \(Permission denied\)"):
        load_strategy(path)


def test_unknown_strategy_name_suggests_nearest() -> None:
    with pytest.raises(StrategyError) as info:
        load_strategy("crosswse")
    message = str(info.value)
    assert message.startswith("unknown strategy 'crosswse' (did you mean 'crosswise'?)")
    assert "allowed: " in message and all(n in message for n in builtin_names())
    with pytest.raises(StrategyError, match=r"did you mean 'leg-waiting-frog'"):
        load_strategy("leg_waiting_frog")
    with pytest.raises(StrategyError) as info:
        load_strategy("zzzzzzzz")
    assert "did you mean" not in str(info.value)


def test_suggest() -> None:
    assert suggest("rihgt_hand", ("right_hand", "left_hand")) == " (did you mean 'right_hand'?)"
    assert suggest("qqqq", ("right_hand",)) == ""
    assert suggest(3, ("right_hand",)) == ""  # non-strings (TOML keys are str; API users may pass others)


def test_locate_key() -> None:
    text = builtin_text("crosswise")
    lines = text.splitlines()

    def line_of(path: str) -> str:
        n = locate_key(text, path)
        assert n is not None, path
        return lines[n - 1]

    assert line_of("rule[2].then[1]").startswith("then")
    assert locate_key(text, "rule[2].then") == max(i for i, s in enumerate(lines, 1) if s.startswith("then"))
    assert line_of("defaults.move_limit").startswith("move_limit")
    assert line_of("description").startswith("description")
    assert locate_key(text, "nothing") is None
    doc = 'name = "x"\ndescription = """\nrule = 1\n"""\n[limb.left_foot]\n"give_up" = 1\n'
    assert locate_key(doc, "rule") is None  # inside a multi-line string
    assert locate_key(doc, "limb.left_foot.give_up") == 6


def test_api_objects_validate_too() -> None:
    with pytest.raises(StrategyError, match=r"rule\[0\]\.when: must be a list"):
        Strategy(name="x", rules=(Rule(when="start", then=("left_hand:swing",)),))  # type: ignore[arg-type]
    with pytest.raises(StrategyError, match=r"defaults\.give_up: -1 is out of range"):
        LimbTiming(give_up=-1)
    with pytest.raises(StrategyError, match=r"rule\[0\]: must be a Rule"):
        Strategy(name="x", rules=({"when": ["start"]},))  # type: ignore[arg-type]
    with pytest.raises(StrategyError, match=r"limb\.right_hand: must be a table"):
        Strategy(name="x", rules=(Rule(("start",), ("left_hand:swing",)),), limbs={"right_hand": 3})  # type: ignore[dict-item]
    ok = Strategy(name="x", rules=[Rule(("start",), ("left_hand:swing",))])
    assert ok.rules == (Rule(("start",), ("left_hand:swing",)),)


def test_error_lines_are_single_lines_for_every_case() -> None:
    """The CLI prints ``wallclimb: error: <message>``; no message may span lines or carry control characters."""
    for _, doc, _ in CASES:
        message = _err(doc)
        assert re.fullmatch(r"[^\x00-\x1f\x7f]+", message), message


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"name": 123}, "name: must be a non-empty string"),
        ({"name": "   "}, "name: must be a non-empty string"),
        ({"name": "two\nlines"}, "name: must be one line of printable text"),
        ({"description": 5}, "description: must be a string"),
        ({"rules": "start"}, "rule: must be a sequence of Rule objects"),
        ({"rules": ()}, "rule: a strategy needs at least one [[rule]]"),
        ({"rules": ("not a rule",)}, "rule[0]: must be a Rule"),
        ({"defaults": {"give_up": 1.0}}, "defaults: must be a LimbTiming"),
        ({"limbs": []}, "limb: must be a table"),
        ({"poses": []}, "pose: must be a table"),
    ],
)
def test_strategy_objects_built_in_python_are_validated(kwargs: dict[str, object], message: str) -> None:
    """The Python API checks what the TOML loader never lets through (gaps found by mutation testing)."""
    from wallclimb.climbing.strategy import Rule, Strategy
    from wallclimb.errors import StrategyError

    args: dict[str, object] = {"name": "t", "rules": (Rule(when=("start",), then=("left_hand:swing",)),)}
    args.update(kwargs)
    with pytest.raises(StrategyError) as info:
        Strategy(**args)  # type: ignore[arg-type]
    assert str(info.value).startswith(message)
