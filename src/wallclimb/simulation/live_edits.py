"""Live edits of a strategy, validated as a strategy file would be, and the catalogue of strategies.

:class:`StrategyEditor` holds the strategy as a user edits it in a live session: each edit builds a
new :class:`~wallclimb.climbing.strategy.Strategy` (so every rule of the file format applies, and a
refused value changes nothing) and returns what the running controller needs to take the edit.
:class:`StrategyCatalogue` lists the built-in strategies and the files of a folder, loads them, and
turns a file name typed by a user into a path that cannot leave that folder.
"""

from __future__ import annotations

import copy
import math
import re
from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path
from typing import Any

from wallclimb.climbing.loader import builtin_names, load_strategy
from wallclimb.climbing.poses import POSE_GROUPS, POSE_KINDS, chain_keys, resolve_poses
from wallclimb.climbing.strategy import (
    MAX_TIMING_S,
    MOVED_TO_CONTROLLER,
    TIMING_KEYS,
    LimbTiming,
    Strategy,
    moved_key_message,
)
from wallclimb.climbing.writer import dump_strategy
from wallclimb.errors import InvalidParameterError, StrategyError
from wallclimb.model.skeleton import EFFECTORS, HINGES
from wallclimb.outputs.atomic import write_text_atomic

_RANGE_DEG = {h.name: h.range_deg for h in HINGES}
_FILE_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.\-]{0,99}")
STRATEGY_SUFFIX = ".toml"


def plain_file_path(folder: Path, file_name: str, suffix: str) -> Path:
    """The path in ``folder`` for a user's file name, which must be a plain name, not a path.

    ``my-frog`` and ``my-frog.toml`` give ``<folder>/my-frog.toml`` (for ``suffix`` ``.toml``); empty
    names, names with a path separator, ``..``, a leading dot or other characters than letters,
    digits, ``-``, ``_`` and ``.`` are refused with :class:`InvalidParameterError`.
    """
    name = file_name.strip() if isinstance(file_name, str) else ""
    allowed = "allowed: letters, digits, '-', '_' and '.', at most 100, starting with a letter or digit"
    if not name:
        raise InvalidParameterError(f"file name is empty; {allowed}")
    if "/" in name or "\\" in name or ".." in name or not _FILE_NAME.fullmatch(name):
        raise InvalidParameterError(f"file name {name!r} is not a plain file name; {allowed}")
    if not name.endswith(suffix):
        name += suffix
    path = Path(folder) / name
    if path.resolve().parent != Path(folder).resolve():
        raise InvalidParameterError(f"file name {name!r} leaves {folder}; {allowed}")
    return path


def dof_range_deg(group: str, dof: str) -> tuple[float, float]:
    """Range (degrees) of a side-free DOF name of a pose group, e.g. ``("hands", "elbow_flex")``."""
    effector = POSE_GROUPS[group][0]
    side = effector.split("_")[0]
    return _RANGE_DEG[f"{side}_{dof}"]


class StrategyEditor:
    """The strategy of a live session, edited one value at a time."""

    def __init__(self, strategy: Strategy) -> None:
        self.strategy = strategy
        self.edited_since_reset = False
        """Whether a live edit happened since the climb last started (its trajectory mixes two strategies)."""

    def _take(self, strategy: Strategy) -> None:
        self.strategy = strategy
        self.edited_since_reset = True

    def timing_edit(self, effector: str, key: str, value: float | None) -> LimbTiming:
        """Set ``[limb.<effector>].<key>``; return the effector's new timings.

        Raises:
            StrategyError: unknown effector or key, or a value out of the key's range.
        """
        if effector not in EFFECTORS:
            raise StrategyError(f"limb.{effector}: unknown effector; allowed: {', '.join(EFFECTORS)}")
        if key in MOVED_TO_CONTROLLER:
            raise StrategyError(moved_key_message(f"limb.{effector}.{key}", key))
        if key not in TIMING_KEYS:
            raise StrategyError(f"limb.{effector}.{key}: unknown key; allowed: {', '.join(TIMING_KEYS)}")
        if value is None and key != "move_after":
            raise StrategyError(f"limb.{effector}.{key}: a value is required (only move_after may be none)")
        limbs = {e: dict(v) for e, v in self.strategy.limbs.items()}
        own = limbs.setdefault(effector, {})
        if value is None and self.strategy.defaults.move_after is not None:
            value = MAX_TIMING_S  # TOML has no "none": a day, i.e. never by itself within any run
        if value is None:
            own.pop(key, None)
        else:
            own[key] = value
        edited = replace(self.strategy, limbs=limbs)
        self._take(edited)
        return edited.timing(effector)

    def delay_edit(self, rule_index: int, delay_s: float) -> float:
        """Set ``rule[rule_index].delay`` (0-based); return the delay.

        Raises:
            StrategyError: no such rule, a delay out of range, or a rule that would duplicate another.
        """
        rules = list(self.strategy.rules)
        if not 0 <= rule_index < len(rules):
            raise StrategyError(f"rule[{rule_index}]: no such rule; allowed: 0 to {len(rules) - 1}")
        rules[rule_index] = replace(rules[rule_index], delay=delay_s)
        edited = replace(self.strategy, rules=tuple(rules))
        self._take(edited)
        return float(edited.rules[rule_index].delay)

    def pose_edit(self, group: str, kind: str, dof: str, degrees: float) -> dict[str, Mapping[str, float]]:
        """Set ``[pose.<group>.<kind>].<dof>`` to ``degrees``, within the joint's range of motion.

        An override of the same DOF for a single effector of the group is dropped, so that the edit
        shows on every limb of the group. Returns ``{effector: {dof name: rad}}`` for the group's limbs.

        Raises:
            StrategyError: unknown group, kind or DOF.
            InvalidParameterError: an angle outside the joint's range of motion.
        """
        if group not in POSE_GROUPS:
            raise StrategyError(f"pose.{group}: unknown pose group; allowed: {', '.join(POSE_GROUPS)}")
        if kind not in POSE_KINDS:
            raise StrategyError(f"pose.{group}.{kind}: unknown pose; allowed: {', '.join(POSE_KINDS)}")
        effectors = POSE_GROUPS[group]
        if dof not in chain_keys(effectors[0]):
            raise StrategyError(
                f"pose.{group}.{kind}.{dof}: unknown DOF; allowed: {', '.join(chain_keys(effectors[0]))}"
            )
        lo, hi = dof_range_deg(group, dof)
        if (
            isinstance(degrees, bool)
            or not isinstance(degrees, (int, float))
            or not math.isfinite(degrees)
            or not lo <= degrees <= hi
        ):
            raise InvalidParameterError(
                f"pose.{group}.{kind}.{dof}={degrees!r}: outside the joint's range; allowed: {lo:g} to {hi:g} degrees"
            )
        poses: dict[str, Any] = copy.deepcopy(dict(self.strategy.poses))
        poses.setdefault(group, {}).setdefault(kind, {})[dof] = float(degrees)
        for effector in effectors:
            if effector != group:
                poses.get(effector, {}).get(kind, {}).pop(dof, None)
        edited = replace(self.strategy, poses=poses)
        self._take(edited)
        resolved = resolve_poses(edited.poses)
        return {e: resolved[e].pose(kind) for e in effectors}

    def pose_degrees(self, group: str, kind: str) -> dict[str, float]:
        """The group's current desired pose ``{side-free dof: degrees}`` (of its first effector)."""
        effector = POSE_GROUPS[group][0]
        side = effector.split("_")[0]
        pose = resolve_poses(self.strategy.poses)[effector].pose(kind)
        return {k: math.degrees(pose[f"{side}_{k}"]) for k in chain_keys(effector)}

    def renamed(self, name: str) -> Strategy:
        """The edited strategy under another name."""
        return replace(self.strategy, name=name)


class StrategyCatalogue:
    """Built-in strategies and the ``.toml`` files of one folder."""

    def __init__(self, folder: Path) -> None:
        self.folder = Path(folder)

    def names(self) -> list[str]:
        """Built-in names, then the folder's files (``name.toml``), sorted."""
        files = sorted(p.name for p in self.folder.glob(f"*{STRATEGY_SUFFIX}") if p.is_file())
        return builtin_names() + files

    def load(self, name: str) -> Strategy:
        """A built-in by name or a file of the folder by file name (raises :class:`StrategyError`)."""
        if name in builtin_names():
            return load_strategy(name)
        if name.endswith(STRATEGY_SUFFIX) and "/" not in name and "\\" not in name:
            return load_strategy(self.folder / name)
        raise StrategyError(f"strategy {name!r} is not known; allowed: {', '.join(self.names())}")

    def path_for(self, file_name: str) -> Path:
        """The path in the folder for a user's file name (:func:`plain_file_path`).

        Raises:
            InvalidParameterError: the name is not allowed.
        """
        return plain_file_path(self.folder, file_name, STRATEGY_SUFFIX)

    def save(self, path: Path, strategy: Strategy) -> None:
        """Write ``strategy`` to ``path`` atomically (the folder is created if needed)."""
        self.folder.mkdir(parents=True, exist_ok=True)
        if path.is_dir():
            raise InvalidParameterError(f"{path} is a folder; choose another file name")
        write_text_atomic(path, dump_strategy(strategy))
