"""Strategy files: TOML -> :class:`~wallclimb.climbing.strategy.Strategy`, with one-line errors.

Schema (every key besides ``name`` and at least one ``[[rule]]`` is optional)::

    name = "crosswise"
    description = "Diagonal pairs swing together."
    [defaults]            # give_up, move_after, move_limit, reach_tolerance, move_ramp, swing_ramp
    [limb.<effector>]     # per-effector overrides of [defaults]
    [[rule]]              # when = [events], delay = s, then = [actions]
    [pose.<group>.<swing|hold>]   # desired-pose overrides, degrees (group: hands, feet, <effector>)

Any problem raises :class:`~wallclimb.errors.StrategyError` whose message is one line:
``<file>: <key path> (line N): <what is wrong>; allowed: <what is allowed>``, or for a TOML syntax
error ``<file>: line N, column C: TOML syntax error: <what>``. A UTF-8 byte-order mark and CRLF line
ends are accepted. See ``docs/reliability.md`` for every error and its message.
"""

from __future__ import annotations

import json
import re
import stat
import tomllib
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Any

from wallclimb.climbing.strategy import (
    LimbTiming,
    Rule,
    Strategy,
    check_timing_values,
    key_repr,
    show,
    suggest,
)
from wallclimb.errors import StrategyError
from wallclimb.model.skeleton import EFFECTORS

TOP_LEVEL_KEYS: tuple[str, ...] = ("name", "description", "defaults", "limb", "rule", "pose")
RULE_KEYS: tuple[str, ...] = ("when", "delay", "then")
MAX_FILE_BYTES = 1_000_000


def builtin_names() -> list[str]:
    """Names of the strategies shipped with wallclimb."""
    folder = resources.files("wallclimb.climbing").joinpath("strategies")
    return sorted(p.name.removesuffix(".toml") for p in folder.iterdir() if p.name.endswith(".toml"))


def builtin_text(name: str) -> str:
    """Text of a shipped strategy file."""
    return resources.files("wallclimb.climbing").joinpath("strategies", f"{name}.toml").read_text(encoding="utf-8")


def load_strategy(name_or_path: str | Path) -> Strategy:
    """A built-in strategy by name, or a strategy file by path."""
    text = str(name_or_path)
    if text in builtin_names():
        return parse_strategy(builtin_text(text), source=f"<builtin {text}>")
    path = Path(name_or_path)
    looks_like_a_name = not text.endswith(".toml") and "/" not in text and "\\" not in text
    if not text.strip() or (looks_like_a_name and not path.exists()):
        raise StrategyError(
            f"unknown strategy {show(text)}{suggest(text, builtin_names())}; "
            f"allowed: {', '.join(builtin_names())}, or the path of a .toml strategy file"
        )
    return read_strategy_file(path)


def read_strategy_file(path: Path) -> Strategy:
    """Load and validate one strategy file."""
    return parse_strategy(read_strategy_text(path), source=str(path))


def read_strategy_text(path: Path) -> str:
    """The text of a strategy file, checked to be a readable, small, UTF-8 regular file.

    A UTF-8 byte-order mark is removed. Raises :class:`StrategyError` naming ``path``.
    """
    path = Path(path)
    try:
        st = path.stat()
    except FileNotFoundError:
        raise StrategyError(f"{path}: no such file; give a built-in strategy name or a .toml file") from None
    except OSError as exc:
        raise StrategyError(f"{path}: cannot read ({exc.strerror or exc})") from None
    if stat.S_ISDIR(st.st_mode):
        raise StrategyError(f"{path}: is a directory, expected a .toml strategy file")
    if not stat.S_ISREG(st.st_mode):
        raise StrategyError(f"{path}: is not a regular file, expected a .toml strategy file")
    try:
        with path.open("rb") as f:
            raw = f.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise StrategyError(f"{path}: cannot read ({exc.strerror or exc})") from None
    if len(raw) > MAX_FILE_BYTES:
        raise StrategyError(f"{path}: file is larger than {MAX_FILE_BYTES} bytes; strategy files are small TOML")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise StrategyError(
            f"{path}: line {line}: not UTF-8 text (invalid byte 0x{raw[exc.start]:02x} at offset {exc.start}); "
            "save the file as UTF-8"
        ) from None
    return text.removeprefix("\ufeff")


_TOML_POSITION = re.compile(r"\s*\(at line (\d+), column (\d+)\)$|\s*\(at end of document\)$")


def _syntax_error(source: str, text: str, exc: tomllib.TOMLDecodeError) -> StrategyError:
    """One line for a TOML syntax error: where, what, and a hint for a key defined twice."""
    msg = str(exc).splitlines()[0] if str(exc) else "invalid TOML"
    m = _TOML_POSITION.search(msg)
    where = ""
    hint = ""
    if m:
        msg = msg[: m.start()]
        if m.group(1):
            line_no = int(m.group(1))
            where = f" line {line_no}, column {m.group(2)}:"
            if msg.startswith(("Cannot overwrite a value", "Cannot declare", "Cannot mutate")):
                lines = text.splitlines()
                key = _line_key(lines[line_no - 1]) if line_no <= len(lines) else None
                name = f"'{'.'.join(key)}'" if key else "a key or table"
                hint = f"; {name} is defined twice: each key and [table] may appear only once ([[rule]] may repeat)"
        else:
            where = " end of file:"
    msg = msg[:1].lower() + msg[1:]
    return StrategyError(f"{source}:{where} TOML syntax error: {msg}{hint}")


def parse_strategy(text: str, source: str = "<string>") -> Strategy:
    """Parse and validate strategy TOML ``text``; ``source`` names it in error messages."""
    text = text.removeprefix("\ufeff")
    if not text.strip() or all(not line.strip() or line.lstrip().startswith("#") for line in text.splitlines()):
        raise StrategyError(f'{source}: file is empty; a strategy needs name = "..." and at least one [[rule]]')
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise _syntax_error(source, text, exc) from None
    except RecursionError:
        raise StrategyError(f"{source}: TOML syntax error: arrays or tables are nested too deeply") from None
    try:
        return strategy_from_table(doc)
    except StrategyError as exc:
        message = str(exc)
        m = _PATH.match(message)
        if not m or not message[m.end() :].startswith(":"):
            raise StrategyError(f"{source}: {message}") from None
        path, problem = m.group(0), message[m.end() + 1 :]
        line = locate_key(text, path)
        where = f"{path} (line {line})" if line else path
        raise StrategyError(f"{source}: {where}:{problem}") from None
    except RecursionError:
        raise StrategyError(f"{source}: document is nested too deeply for a strategy file") from None


def _table(value: Any, path: str, allowed: str = "") -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        extra = f"; allowed: {allowed}" if allowed else ""
        raise StrategyError(f"{path}: must be a table, got {type(value).__name__} {show(value)}{extra}")
    return value


def _misplaced(doc: Mapping[str, Any], key: str) -> str:
    """A hint when top-level ``key`` was written below a ``[table]`` header and so landed in that table."""
    for table, value in doc.items():
        last = value[-1] if isinstance(value, list) and value else None
        if isinstance(value, Mapping) and key in value:
            found = f"{key_repr(table)}.{key}"
        elif isinstance(last, Mapping) and key in last:
            found = f"{key_repr(table)}[{len(value) - 1}].{key}"
        else:
            continue
        return f" (found {found}: top-level keys must come before the first [table] header)"
    return ""


def strategy_from_table(doc: Mapping[str, Any]) -> Strategy:
    """Build a :class:`Strategy` from a parsed TOML table (raises :class:`StrategyError`)."""
    for key in doc:
        if key not in TOP_LEVEL_KEYS:
            raise StrategyError(
                f"{key_repr(key)}: unknown top-level key{suggest(key, TOP_LEVEL_KEYS)}; "
                f"allowed: {', '.join(TOP_LEVEL_KEYS)}"
            )
    if "name" not in doc:
        raise StrategyError(f'name: missing; every strategy needs name = "..."{_misplaced(doc, "name")}')
    name = doc["name"]
    if not isinstance(name, str) or not name.strip():
        raise StrategyError(f"name: must be a non-empty string, got {show(name)}")
    description = doc.get("description", "")
    if not isinstance(description, str):
        raise StrategyError(f"description: must be a string, got {type(description).__name__} {show(description)}")
    timing_keys = "give_up, move_after, move_limit, reach_tolerance, move_ramp, swing_ramp"
    defaults_table = dict(_table(doc.get("defaults", {}), "defaults", f"a [defaults] table of {timing_keys}"))
    check_timing_values("defaults", defaults_table)
    defaults = LimbTiming().merged(defaults_table)
    limbs: dict[str, dict[str, Any]] = {}
    for effector, overrides in _table(doc.get("limb", {}), "limb", "[limb.<effector>] tables").items():
        path = f"limb.{key_repr(effector)}"
        if effector not in EFFECTORS:
            raise StrategyError(
                f"{path}: unknown effector{suggest(effector, EFFECTORS)}; allowed: {', '.join(EFFECTORS)}"
            )
        limbs[effector] = dict(_table(overrides, path, f"a [{path}] table of {timing_keys}"))
    rules_raw = doc.get("rule")
    if rules_raw is None:
        raise StrategyError(f"rule: missing; a strategy needs at least one [[rule]]{_misplaced(doc, 'rule')}")
    if isinstance(rules_raw, Mapping):
        raise StrategyError("rule: must be an array of tables; write [[rule]] (two brackets), not [rule]")
    if not isinstance(rules_raw, list):
        raise StrategyError(
            f"rule: must be an array of tables written [[rule]], got {type(rules_raw).__name__} {show(rules_raw)}"
        )
    if not rules_raw:
        raise StrategyError("rule: is empty; a strategy needs at least one [[rule]]")
    rules = []
    for i, r in enumerate(rules_raw):
        r = _table(r, f"rule[{i}]", "a [[rule]] table with when, delay, then")
        for key in r:
            if key not in RULE_KEYS:
                raise StrategyError(
                    f"rule[{i}].{key_repr(key)}: unknown key{suggest(key, RULE_KEYS)}; allowed: {', '.join(RULE_KEYS)}"
                )
        for key in ("when", "then"):
            if key not in r:
                example = '["start"]' if key == "when" else '["left_hand:swing"]'
                raise StrategyError(f"rule[{i}].{key}: missing; every [[rule]] needs {key} = {example}")
        rules.append(Rule(when=r["when"], then=r["then"], delay=r.get("delay", 0.0)))
    pose = _table(doc.get("pose", {}), "pose", "[pose.<hands|feet|effector>.<swing|hold>] tables")
    return Strategy(name=name, description=description, defaults=defaults, limbs=limbs, rules=tuple(rules), poses=pose)


# ---------------------------------------------------------------------------- locating a key path
_KEY = r"""[A-Za-z0-9_\-]+|"(?:[^"\\]|\\.)*"|'[^']*'"""
_PATH = re.compile(r"""(?:[A-Za-z0-9_\-]+|"(?:[^"\\]|\\.)*")(?:\.(?:[A-Za-z0-9_\-]+|"(?:[^"\\]|\\.)*")|\[\d+\])*""")
_PATH_TOKEN = re.compile(r"""\[(\d+)\]|([A-Za-z0-9_\-]+)|("(?:[^"\\]|\\.)*")""")
_DOTTED = rf"(?:{_KEY})(?:\s*\.\s*(?:{_KEY}))*"
_ARRAY_HEADER = re.compile(rf"\s*\[\[\s*({_DOTTED})\s*\]\]")
_TABLE_HEADER = re.compile(rf"\s*\[\s*({_DOTTED})\s*\]")
_ASSIGNMENT = re.compile(rf"\s*({_DOTTED})\s*=")


def _unquote(key: str) -> str:
    if key.startswith('"'):
        try:
            return str(json.loads(key))
        except ValueError:
            return key[1:-1]
    if key.startswith("'"):
        return key[1:-1]
    return key


def _split_dotted(dotted: str) -> tuple[str, ...]:
    return tuple(_unquote(k) for k in re.findall(_KEY, dotted))


def _line_key(line: str) -> tuple[str, ...] | None:
    """The dotted key a line assigns or the table it opens, or ``None``."""
    for pattern in (_ARRAY_HEADER, _TABLE_HEADER, _ASSIGNMENT):
        m = pattern.match(line)
        if m:
            return _split_dotted(m.group(1))
    return None


def _path_parts(path: str) -> tuple[str | int, ...]:
    parts: list[str | int] = []
    for index, bare, quoted in _PATH_TOKEN.findall(path):
        parts.append(int(index) if index else bare or _unquote(quoted))
    return tuple(parts)


def locate_key(text: str, path: str) -> int | None:
    """Best-effort 1-based line of a key path such as ``rule[2].then[0]`` or ``limb.left_foot.give_up``.

    A light scan of the TOML text: it tracks ``[table]`` and ``[[array]]`` headers (counting array
    elements), skips multi-line strings, and returns the first line whose key or header shares the
    longest prefix with ``path``; ``None`` if no line shares any.
    """
    target = _path_parts(path)
    if not target:
        return None
    arrays: dict[tuple[str | int, ...], int] = {}
    context: tuple[str | int, ...] = ()
    best_line, best_score = None, 0
    in_multiline: str | None = None

    def resolve(keys: tuple[str, ...]) -> tuple[str | int, ...]:
        out: list[str | int] = []
        for k in keys:
            out.append(k)
            if tuple(out) in arrays:
                out.append(arrays[tuple(out)] - 1)
        return tuple(out)

    for number, line in enumerate(text.splitlines(), start=1):
        if in_multiline is not None:
            if line.count(in_multiline) % 2 == 1:
                in_multiline = None
            continue
        candidate: tuple[str | int, ...] | None = None
        m = _ARRAY_HEADER.match(line)
        if m:
            dotted = _split_dotted(m.group(1))
            keys = (*resolve(dotted[:-1]), *dotted[-1:])
            arrays[keys] = arrays.get(keys, 0) + 1
            context = (*keys, arrays[keys] - 1)
            candidate = context
        elif (m := _TABLE_HEADER.match(line)) is not None:
            context = resolve(_split_dotted(m.group(1)))
            candidate = context
        elif (m := _ASSIGNMENT.match(line)) is not None:
            candidate = (*context, *_split_dotted(m.group(1)))
        for quotes in ('"""', "'''"):
            if line.count(quotes) % 2 == 1:
                in_multiline = quotes
                break
        if candidate is None:
            continue
        score = 0
        for a, b in zip(candidate, target, strict=False):
            if a != b:
                break
            score += 1
        if score > best_score:
            best_line, best_score = number, score
    return best_line
