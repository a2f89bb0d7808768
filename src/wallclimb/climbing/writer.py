"""Strategy -> TOML text: the inverse of :mod:`wallclimb.climbing.loader`.

:func:`dump_strategy` writes every field of a :class:`~wallclimb.climbing.strategy.Strategy` so that
``parse_strategy(dump_strategy(s)) == s`` for every valid strategy (``tests/test_writer.py`` checks
it for every built-in and for randomly edited values). Floats are written with Python's shortest
round-trip ``repr``, so a value read back is the same double; integers stay integers.

One thing TOML cannot say: a ``[limb.X]`` override ``move_after = None`` (TOML has no null). Such
a strategy raises :class:`~wallclimb.errors.StrategyError`; leave the key out instead.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import fields
from typing import Any

from wallclimb.climbing.strategy import LimbTiming, Strategy, key_repr
from wallclimb.errors import StrategyError


def toml_string(text: str) -> str:
    """A TOML basic string: JSON's escapes (valid TOML) plus DEL, which TOML also requires escaped."""
    return json.dumps(text, ensure_ascii=False).replace("\x7f", "\\u007f")


def toml_value(value: Any, where: str) -> str:
    """A number, string or list of strings as TOML."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise StrategyError(f"{where}: {value!r} cannot be written; allowed: finite numbers")
        return repr(value)
    if isinstance(value, str):
        return toml_string(value)
    if isinstance(value, (tuple, list)):
        return "[" + ", ".join(toml_value(v, f"{where}[{i}]") for i, v in enumerate(value)) + "]"
    raise StrategyError(f"{where}: a {type(value).__name__} cannot be written to a strategy file")


def _table_lines(values: Mapping[str, Any], where: str) -> list[str]:
    lines = []
    for key, value in values.items():
        if value is None:
            raise StrategyError(
                f"{where}.{key_repr(key)}: None cannot be written to TOML; leave the key out to use the default"
            )
        lines.append(f"{key_repr(key)} = {toml_value(value, f'{where}.{key_repr(key)}')}")
    return lines


def dump_strategy(strategy: Strategy) -> str:
    """The TOML text of ``strategy`` (a valid strategy file; loading it gives an equal Strategy)."""
    out = [f"name = {toml_string(strategy.name)}"]
    if strategy.description:
        out.append(f"description = {toml_string(strategy.description)}")
    defaults = {f.name: getattr(strategy.defaults, f.name) for f in fields(LimbTiming)}
    if defaults["move_after"] is None:
        del defaults["move_after"]  # absent means None
    out += ["", "[defaults]", *_table_lines(defaults, "defaults")]
    for effector, overrides in strategy.limbs.items():
        path = f"limb.{key_repr(effector)}"
        out += ["", f"[{path}]", *_table_lines(overrides, path)]
    for i, rule in enumerate(strategy.rules):
        out += [
            "",
            "[[rule]]",
            f"when = {toml_value(list(rule.when), f'rule[{i}].when')}",
            f"delay = {toml_value(rule.delay, f'rule[{i}].delay')}",
            f"then = {toml_value(list(rule.then), f'rule[{i}].then')}",
        ]
    for group, kinds in strategy.poses.items():
        gpath = f"pose.{key_repr(group)}"
        if not kinds:
            out += ["", f"[{gpath}]"]
        for kind, values in kinds.items():
            kpath = f"{gpath}.{key_repr(kind)}"
            out += ["", f"[{kpath}]", *_table_lines(values, kpath)]
    return "\n".join(out) + "\n"
