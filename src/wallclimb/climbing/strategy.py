"""Climbing strategies (paper Sec. IV-D, Fig. 7): per-limb timings and event -> action rules.

A strategy is data. It can be loaded from a TOML file (:mod:`wallclimb.climbing.loader`) or built
in code::

    from wallclimb.climbing.strategy import Rule, Strategy, LimbTiming

    crosswise = Strategy(
        name="crosswise",
        defaults=LimbTiming(give_up=1.5, move_after=0.2),
        rules=(
            Rule(when=("start",), then=("left_hand:swing", "right_foot:swing")),
            Rule(when=("left_hand:holding", "right_foot:holding"), delay=0.5,
                 then=("right_hand:swing", "left_foot:swing")),
        ),
    )

Every value is validated when the object is built; errors are :class:`~wallclimb.errors.StrategyError`
naming the key path (e.g. ``rule[2].then[0]``) and what is allowed.
"""

from __future__ import annotations

import difflib
import json
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field, fields, replace
from typing import Any

from wallclimb.climbing.states import ACTIONS, EVENT_STATES
from wallclimb.errors import StrategyError
from wallclimb.model.skeleton import EFFECTORS

MAX_TIMING_S = 86400.0
"""Upper bound of every timing value (one day): larger values are almost certainly a typo."""
MAX_REACH_TOLERANCE_RAD = math.pi
"""The pose metric is an angle in [0, pi], so a larger tolerance would mean "always reached"."""
MOVED_TO_CONTROLLER: dict[str, str] = {
    "release_ramp": "release_ramp_s",
    "moving_arm_spring": "moving_arm_spring",
    "hang_arm_spring": "hang_arm_spring",
    "hang_trunk_spring": "hang_trunk_spring",
    "hang_m": "hang_m",
    "hang_effort_weight": "hang_effort_weight",
}
"""Keys that strategy files no longer carry: controller tuning, now the field of the same meaning in
``wallclimb.control.config.ControllerConfig`` (one value for every strategy, ``--controller``)."""
_BARE_KEY = re.compile(r"[A-Za-z0-9_\-]+")


def suggest(word: object, choices: tuple[str, ...] | list[str]) -> str:
    """``" (did you mean 'x'?)"`` for the closest of ``choices``, or ``""``."""
    if not isinstance(word, str) or len(word) > 200:
        return ""
    close = difflib.get_close_matches(word, list(choices), n=1, cutoff=0.5)
    return f" (did you mean '{close[0]}'?)" if close else ""


def show(value: object, limit: int = 60) -> str:
    """A short one-line ``repr`` of a user-supplied value for an error message."""
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def key_repr(key: object) -> str:
    """A key as it would be written in TOML: bare if possible, else a quoted (escaped) string."""
    text = str(key)
    return text if _BARE_KEY.fullmatch(text) else json.dumps(text)


def as_number(value: Any) -> float | None:
    """``value`` as a float if it is an int or float (not a bool); ``None`` otherwise.

    An integer too large for a float becomes ``inf`` (it is then rejected as not finite).
    """
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    try:
        return float(value)
    except OverflowError:
        return math.inf if value > 0 else -math.inf


def _duration(path: str, value: Any, *, positive: bool) -> float:
    v = as_number(value)
    bound = "> 0" if positive else ">= 0"
    allowed = f"allowed: a number of seconds {bound} and <= {MAX_TIMING_S:g}"
    if v is None:
        raise StrategyError(f"{path}: must be a number of seconds, got {type(value).__name__} {show(value)}; {allowed}")
    if not math.isfinite(v) and not isinstance(value, int):
        raise StrategyError(f"{path}: must be finite, got {show(value)}; {allowed}")
    if not math.isfinite(v) or (positive and v <= 0) or (not positive and v < 0) or v > MAX_TIMING_S:
        raise StrategyError(f"{path}: {show(value)} is out of range; {allowed}")
    return v


@dataclass(frozen=True)
class LimbTiming:
    """Timings of one effector's state machine (the keys of ``[defaults]`` and ``[limb.X]``)."""

    give_up: float = 1.5
    """s > 0: Swinging longer than this -> Gave-Up."""
    move_after: float | None = None
    """s >= 0: Fixed -> Moving this long after entering Holding; ``None``: only when a rule says."""
    move_limit: float = 1.5
    """s > 0: Moving -> Fixed at the latest after this."""
    reach_tolerance: float = 0.2
    """rad > 0: pose metric under which a pose counts as reached."""
    move_ramp: float = 0.0
    """s >= 0: Moving approaches the holding pose along a minimum-jerk ramp of this length (0: a step,
    as in the paper). How fast a limb moves to its next pose is the strategy's motion, like its timers;
    the ``paper`` controller configuration steps whatever the strategy says."""
    swing_ramp: float = 0.0
    """s >= 0: Swinging approaches the swinging pose along a minimum-jerk ramp of this length (0: a step,
    as in the paper; with effort shaping only)."""

    def __post_init__(self) -> None:
        self.validate("defaults")

    def validate(self, where: str) -> None:
        """Raise :class:`StrategyError` (key paths under ``where``) if a value is out of range."""
        check_timing_values(where, {f.name: getattr(self, f.name) for f in fields(self)})

    def merged(self, overrides: Mapping[str, Any]) -> LimbTiming:
        """A copy with ``overrides`` (already-checked key names) applied."""
        return replace(self, **dict(overrides))


TIMING_KEYS: tuple[str, ...] = tuple(f.name for f in fields(LimbTiming))


def moved_key_message(path: str, key: str) -> str:
    """The one line for a strategy file that still carries controller tuning (``key``, at ``path``)."""
    return (
        f"{path}: controller tuning, no longer a strategy key: it is ControllerConfig.{MOVED_TO_CONTROLLER[key]} "
        "(wallclimb.control.config), one value for every strategy, chosen with --controller "
        "(docs/effort.md); remove it from the strategy file"
    )


def check_timing_values(where: str, values: Mapping[str, Any]) -> None:
    """Validate a ``{timing key: value}`` table (``[defaults]`` or ``[limb.X]``)."""
    for key, value in values.items():
        path = f"{where}.{key_repr(key)}"
        if key in MOVED_TO_CONTROLLER:
            raise StrategyError(moved_key_message(path, key))
        if key not in TIMING_KEYS:
            raise StrategyError(f"{path}: unknown key{suggest(key, TIMING_KEYS)}; allowed: {', '.join(TIMING_KEYS)}")
        if key == "move_after":
            if value is not None:
                _duration(path, value, positive=False)
        elif key in ("move_ramp", "swing_ramp"):
            _duration(path, value, positive=False)
        elif key == "reach_tolerance":
            v = as_number(value)
            if v is None or not math.isfinite(v) or not 0 < v <= MAX_REACH_TOLERANCE_RAD:
                raise StrategyError(
                    f"{path}: must be an angle in radians, got {show(value)}; "
                    f"allowed: 0 < reach_tolerance <= {MAX_REACH_TOLERANCE_RAD:.5f} (pi)"
                )
        else:
            _duration(path, value, positive=True)


def parse_event(text: str, where: str) -> tuple[str, str]:
    """``"start"`` -> ``("", "start")``; ``"left_hand:holding"`` -> ``("left_hand", "holding")``."""
    if not isinstance(text, str):
        raise StrategyError(
            f"{where}: events are strings like 'left_hand:holding', got {type(text).__name__} {show(text)}"
        )
    if text == "start":
        return ("", "start")
    effector, sep, state = text.partition(":")
    if not sep:
        raise StrategyError(
            f"{where}: {show(text)} is not an event{suggest(text, ['start'])}; allowed: 'start' or "
            f"'<effector>:<state>' with state one of {', '.join(EVENT_STATES)}"
        )
    if effector not in EFFECTORS:
        raise StrategyError(
            f"{where}: unknown effector {show(effector)}{suggest(effector, EFFECTORS)}; allowed: {', '.join(EFFECTORS)}"
        )
    if state not in EVENT_STATES:
        raise StrategyError(
            f"{where}: unknown state {show(state)}{suggest(state, EVENT_STATES)}; allowed: {', '.join(EVENT_STATES)}"
        )
    return (effector, state)


def parse_action(text: str, where: str) -> tuple[str, str]:
    """``"left_hand:swing"`` -> ``("left_hand", "swing")``."""
    if not isinstance(text, str):
        raise StrategyError(
            f"{where}: actions are strings like 'left_hand:swing', got {type(text).__name__} {show(text)}"
        )
    effector, sep, action = text.partition(":")
    if not sep:
        raise StrategyError(
            f"{where}: {show(text)} is not an action{suggest(text, [f'left_hand:{text}'])}; "
            f"allowed: '<effector>:<action>' with action one of {', '.join(ACTIONS)}"
        )
    if effector not in EFFECTORS:
        raise StrategyError(
            f"{where}: unknown effector {show(effector)}{suggest(effector, EFFECTORS)}; allowed: {', '.join(EFFECTORS)}"
        )
    if action not in ACTIONS:
        raise StrategyError(
            f"{where}: unknown action {show(action)}{suggest(action, ACTIONS)}; allowed: {', '.join(ACTIONS)}"
        )
    return (effector, action)


@dataclass(frozen=True)
class Rule:
    """When every event in ``when`` has happened (since this rule last fired), wait ``delay``, do ``then``."""

    when: tuple[str, ...]
    """Events: ``start`` or ``<effector>:<state>``."""
    then: tuple[str, ...]
    """Actions: ``<effector>:swing`` or ``<effector>:move``."""
    delay: float = 0.0
    """s >= 0, counted from the latest of the ``when`` events."""

    def __post_init__(self) -> None:
        for key in ("when", "then"):  # lists (as parsed from TOML) become tuples; validate() checks the rest
            if isinstance(getattr(self, key), list):
                object.__setattr__(self, key, tuple(getattr(self, key)))

    def validate(self, where: str) -> None:
        """Raise :class:`StrategyError` naming ``where`` (e.g. ``rule[1]``) on a malformed rule."""
        for key, items, parse, example in (
            ("when", self.when, parse_event, "'left_hand:holding'"),
            ("then", self.then, parse_action, "'left_hand:swing'"),
        ):
            if isinstance(items, str) or not isinstance(items, (tuple, list)):
                got = f"{type(items).__name__} {show(items)}"
                raise StrategyError(f"{where}.{key}: must be a list of strings like [{example}], got {got}")
            if len(items) == 0:
                raise StrategyError(f"{where}.{key}: must not be empty; list at least one entry like [{example}]")
            for i, item in enumerate(items):
                parse(item, f"{where}.{key}[{i}]")
            for i, item in enumerate(items):
                if item in items[:i]:
                    raise StrategyError(f"{where}.{key}[{i}]: {show(item)} is listed twice; list each entry once")
        _duration(f"{where}.delay", self.delay, positive=False)


@dataclass(frozen=True)
class Strategy:
    """A named climbing strategy."""

    name: str
    """Required; shown in summaries and listings."""
    rules: tuple[Rule, ...]
    """Event -> action rules, at least one."""
    description: str = ""
    """One line for ``wallclimb strategies``."""
    defaults: LimbTiming = field(default_factory=LimbTiming)
    """Timings of every effector."""
    limbs: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    """Per-effector overrides of ``defaults`` (``{effector: {key: value}}``)."""
    poses: Mapping[str, Any] = field(default_factory=dict)
    """Overrides of the desired poses (``[pose]`` table, degrees)."""

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.strip():
            raise StrategyError(f"name: must be a non-empty string, got {show(self.name)}")
        if not self.name.isprintable():
            raise StrategyError(f"name: must be one line of printable text, got {show(self.name)}")
        if not isinstance(self.description, str):
            raise StrategyError(f"description: must be a string, got {type(self.description).__name__}")
        if isinstance(self.rules, (str, bytes)) or not isinstance(self.rules, (tuple, list)):
            raise StrategyError("rule: must be a sequence of Rule objects")
        object.__setattr__(self, "rules", tuple(self.rules))
        if not self.rules:
            raise StrategyError("rule: a strategy needs at least one [[rule]]")
        if not isinstance(self.defaults, LimbTiming):
            raise StrategyError("defaults: must be a LimbTiming")
        if not isinstance(self.limbs, Mapping):
            raise StrategyError("limb: must be a table of [limb.<effector>] tables")
        if not isinstance(self.poses, Mapping):
            raise StrategyError("pose: must be a table of [pose.<group>.<swing|hold>] tables")
        seen: dict[tuple[frozenset[str], float, frozenset[str]], int] = {}
        for i, rule in enumerate(self.rules):
            if not isinstance(rule, Rule):
                raise StrategyError(f"rule[{i}]: must be a Rule, got {type(rule).__name__}")
            rule.validate(f"rule[{i}]")
            key = (frozenset(rule.when), float(rule.delay), frozenset(rule.then))
            if key in seen:
                raise StrategyError(
                    f"rule[{i}]: duplicates rule[{seen[key]}] (same when, delay and then); remove one of them"
                )
            seen[key] = i
        if not any("start" in r.when for r in self.rules):
            raise StrategyError("rule: no rule has 'start' in its 'when', so nothing would ever move")
        self.defaults.validate("defaults")
        for effector, overrides in self.limbs.items():
            path = f"limb.{key_repr(effector)}"
            if effector not in EFFECTORS:
                raise StrategyError(
                    f"{path}: unknown effector{suggest(effector, EFFECTORS)}; allowed: {', '.join(EFFECTORS)}"
                )
            if not isinstance(overrides, Mapping):
                raise StrategyError(
                    f"{path}: must be a table of timing keys, got {type(overrides).__name__} {show(overrides)}; "
                    f"allowed keys: {', '.join(TIMING_KEYS)}"
                )
            check_timing_values(path, overrides)
        from wallclimb.climbing.poses import resolve_poses

        resolve_poses(self.poses)

    def timing(self, effector: str) -> LimbTiming:
        """Timings of ``effector``: ``defaults`` with its ``[limb.X]`` overrides."""
        return self.defaults.merged(self.limbs.get(effector, {}))
