"""Strategy -> strategy-file text, the inverse of :mod:`wallclimb.climbing.loader`.

``parse_strategy(dump_strategy(s)) == s`` for every valid :class:`Strategy`: floats are written with
Python's shortest round-trip ``repr``, which TOML reads back to the same double, so a strategy saved
from the studio or the optimiser replays bit for bit.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import fields
from typing import Any

from wallclimb.climbing.strategy import LimbTiming, Strategy, key_repr
from wallclimb.errors import StrategyError


def _value(value: Any, where: str) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise StrategyError(f"{where}: {value!r} cannot be written; allowed: a finite number")
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_value(v, f"{where}[{i}]") for i, v in enumerate(value)) + "]"
    raise StrategyError(f"{where}: a {type(value).__name__} cannot be written to a strategy file")


def _table(lines: list[str], header: str, values: Mapping[str, Any]) -> None:
    items = [(k, v) for k, v in values.items() if v is not None]  # None (move_after): the key is absent
    lines += ["", f"[{header}]"]
    lines += [f"{key_repr(k)} = {_value(v, f'{header}.{key_repr(k)}')}" for k, v in items]


def dump_strategy(strategy: Strategy) -> str:
    """The text of a strategy file that loads back to ``strategy`` exactly.

    Raises:
        StrategyError: if a value cannot be written as TOML (it would not have validated either).
    """
    s = strategy
    lines = [f"name = {_value(s.name, 'name')}"]
    if s.description:
        lines.append(f"description = {_value(s.description, 'description')}")
    _table(lines, "defaults", {f.name: getattr(s.defaults, f.name) for f in fields(LimbTiming)})
    for effector, overrides in s.limbs.items():
        _table(lines, f"limb.{key_repr(effector)}", overrides)
    for i, rule in enumerate(s.rules):
        where = f"rule[{i}]"
        lines += [
            "",
            "[[rule]]",
            f"when = {_value(list(rule.when), f'{where}.when')}",
            f"delay = {_value(rule.delay, f'{where}.delay')}",
            f"then = {_value(list(rule.then), f'{where}.then')}",
        ]
    for group, kinds in s.poses.items():
        for kind, angles in kinds.items():
            _table(lines, f"pose.{key_repr(group)}.{key_repr(kind)}", angles)
    return "\n".join(lines) + "\n"
