"""Desired poses of the limb chains (paper Fig. 6) as editable data (``poses.toml``).

Each effector has a *swinging pose* and a *holding pose*: for hands a straight arm up to swing and a
bent arm to hold (which pulls), for feet a bent leg to swing and a straight leg to hold (which
pushes). Angles are DOF angles of the limb chain (:mod:`wallclimb.model.skeleton`).
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from importlib import resources
from typing import Any

from wallclimb.climbing.strategy import as_number, key_repr, show, suggest
from wallclimb.errors import StrategyError
from wallclimb.model.skeleton import EFFECTORS, limb_chain

POSE_KINDS: tuple[str, str] = ("swing", "hold")
MAX_POSE_ANGLE_DEG = 360.0
"""Largest absolute desired DOF angle accepted in a pose table (one full turn)."""
POSE_GROUPS: dict[str, tuple[str, ...]] = {
    "hands": ("right_hand", "left_hand"),
    "feet": ("right_foot", "left_foot"),
    **{e: (e,) for e in EFFECTORS},
}
"""Table names allowed in pose files and which effectors each applies to."""


def chain_keys(effector: str) -> tuple[str, ...]:
    """Side-free DOF names of an effector's limb chain, e.g. ``shoulder_flex``."""
    side = effector.split("_")[0]
    return tuple(n.removeprefix(f"{side}_") for n in limb_chain(effector))


@dataclass(frozen=True)
class LimbPoses:
    """The two desired poses of one limb chain, ``{full DOF name: radians}``."""

    swing: Mapping[str, float]
    hold: Mapping[str, float]

    def pose(self, kind: str) -> Mapping[str, float]:
        """``swing`` or ``hold``."""
        return self.swing if kind == "swing" else self.hold


def _default_table() -> dict[str, Any]:
    text = resources.files("wallclimb.climbing").joinpath("poses.toml").read_text(encoding="utf-8")
    return tomllib.loads(text)


def _angle(path: str, effector: str, key: object, value: object) -> float:
    """A validated desired angle (degrees) of DOF ``key`` of ``effector``'s chain."""
    allowed = chain_keys(effector)
    if key not in allowed:
        raise StrategyError(f"{path}: unknown DOF for {effector}{suggest(key, allowed)}; allowed: {', '.join(allowed)}")
    angle = as_number(value)
    if angle is None or not math.isfinite(angle) or abs(angle) > MAX_POSE_ANGLE_DEG:
        raise StrategyError(
            f"{path}: must be an angle in degrees, got {show(value)}; "
            f"allowed: a number from {-MAX_POSE_ANGLE_DEG:g} to {MAX_POSE_ANGLE_DEG:g}"
        )
    return angle


def merge_pose_tables(
    base: Mapping[str, Mapping[str, Mapping[str, float]]],
    override: Mapping[str, Mapping[str, Mapping[str, float]]],
    where: str = "pose",
) -> dict[str, LimbPoses]:
    """Resolve pose tables (group -> kind -> {dof: degrees}) into :class:`LimbPoses` per effector.

    Tables apply in order: ``base`` then ``override``, groups (``hands``/``feet``) before single
    effectors. Raises :class:`StrategyError` on an unknown group, kind or DOF, or an angle that is not
    a finite number of degrees within +-:data:`MAX_POSE_ANGLE_DEG`.
    """
    degrees: dict[str, dict[str, dict[str, float]]] = {e: {k: {} for k in POSE_KINDS} for e in EFFECTORS}
    for table in (base, override):
        if not isinstance(table, Mapping):
            raise StrategyError(f"{where}: must be a table, got {type(table).__name__}")
        for group in sorted(table, key=lambda g: g in EFFECTORS):
            gpath = f"{where}.{key_repr(group)}"
            if group not in POSE_GROUPS:
                raise StrategyError(
                    f"{gpath}: unknown pose table{suggest(group, list(POSE_GROUPS))}; allowed: {', '.join(POSE_GROUPS)}"
                )
            kinds = table[group]
            if not isinstance(kinds, Mapping):
                raise StrategyError(
                    f"{gpath}: must be a table, got {type(kinds).__name__} {show(kinds)}; "
                    f"allowed: [{gpath}.swing] and/or [{gpath}.hold] tables of DOF angles"
                )
            for kind, values in kinds.items():
                kpath = f"{gpath}.{key_repr(kind)}"
                if kind not in POSE_KINDS:
                    raise StrategyError(f"{kpath}: unknown pose{suggest(kind, POSE_KINDS)}; allowed: swing, hold")
                if not isinstance(values, Mapping):
                    raise StrategyError(
                        f"{kpath}: must be a table of DOF angles in degrees, got {type(values).__name__} {show(values)}"
                    )
                for effector in POSE_GROUPS[group]:
                    for key, value in values.items():
                        degrees[effector][kind][key] = _angle(f"{kpath}.{key_repr(key)}", effector, key, value)
    out: dict[str, LimbPoses] = {}
    for effector in EFFECTORS:
        side = effector.split("_")[0]
        per_kind = {
            kind: {f"{side}_{k}": math.radians(degrees[effector][kind].get(k, 0.0)) for k in chain_keys(effector)}
            for kind in POSE_KINDS
        }
        out[effector] = LimbPoses(swing=per_kind["swing"], hold=per_kind["hold"])
    return out


def default_pose_table() -> dict[str, Any]:
    """The shipped ``poses.toml`` as a table."""
    return _default_table()


def resolve_poses(override: Mapping[str, Any] | None = None) -> dict[str, LimbPoses]:
    """Default poses with a strategy's ``[pose]`` overrides applied."""
    return merge_pose_tables(_default_table(), override or {})
