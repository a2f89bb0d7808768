"""The controller's configuration: one frozen, documented set of tuning values, with named presets.

A strategy file says what the paper's strategy files say: its rules, each limb's timers, the desired
poses, and how a limb moves between poses (``move_ramp``, ``swing_ramp``: the motion's style). How the
controller turns that into torques is tuned here, once for every strategy:

- ``paper``: the paper's laws as the paper describes them. PD (Eq. 1) on every DOF with no spring or
  damping bounds, gravity compensation (Sec. V-C), the touch-wall force of Eq. 3 as is (Sec. V-D),
  frozen grips, and steps to each new target (Moving and Swinging without ramps). The trunk, a
  floating root the paper's limb-by-limb compensation does not carry, is held by the weighted
  least-norm grip support (:mod:`wallclimb.control.support`), the closest law to the paper's.
- ``default``: the effort-shaped controller (docs/effort.md): the effort-optimal grip split within
  the human caps, compliant Holding, the hips' bounded-effort PD, the strategies' ramps, the
  touch-wall force bounded to a share of each joint's strength, the release ramp and the hang
  settings below.

``SimulationConfig(controller=...)`` and ``--controller NAME`` choose one (:func:`controller_config`).
"""

from __future__ import annotations

import difflib
import json
import math
import os
import tomllib
from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import Any

from wallclimb.errors import InvalidParameterError

DISTRIBUTIONS = ("effort", "least-norm")
"""The grip-load distributions (:attr:`ControllerConfig.grip_distribution`)."""


@dataclass(frozen=True)
class ControllerConfig:
    """How the climbing controller computes its torques (the module docstring)."""

    name: str = "default"
    """The preset this configuration is (or was derived from)."""
    grip_distribution: str | None = None
    """How the holding grips share the body's load: ``"effort"`` (least joint torque relative to
    strength, within the grips' limits), ``"least-norm"`` (the weighted least-norm split); ``None``: the
    hold policy's own, effort on the free wall and least-norm on a route (docs/routes.md)."""
    effort_shaping: bool | None = None
    """Compliant Holding, the touch-wall bound, the release ramp and the hang settings below; ``None``:
    on with the effort split, off with the least-norm split (a route's constants were tuned on the
    paper's springs and step; a route bounds only its bent-arm pull, ``control/route_posture.py``)."""
    ramps: bool = True
    """Whether Moving and Swinging follow the strategy's ``move_ramp`` and ``swing_ramp`` (Swinging's
    only with effort shaping); ``False``: the paper's step to each new target."""
    hip_spring_bounds: bool = True
    """The hips' bounded-effort PD (``control/pd.py`` ``SPRING_BOUNDS``); ``False``: plain PD (Eq. 1)."""
    touch_strength_share: float = 0.8
    """With effort shaping: the touch-wall force needs at most this share of a chain joint's strength."""
    release_ramp_s: float = 0.15
    """s >= 0, with effort shaping: over this long before a release the strategy has announced (a rule's
    ``swing`` due after its delay) the grip support moves its load off that grip onto the grips that
    stay, if a foot is among them (0: the load moves at the release)."""
    moving_arm_spring: float = 0.5
    """Fraction in (0, 1], with effort shaping: while a hand is in Moving and another effector grips (but
    not both hands alone), its arm's springs are bounded at this fraction of strength (1: compliant
    Holding's own 0.6): the arm pulling the body up against the limbs that hold their captured pose
    loads its grip less. Not for an arm on a long stroke (``control/effort_shaping.py``
    ``HANG_PULL_LIMIT_RAD``)."""
    hang_arm_spring: float = 0.05
    """Fraction in (0, 1], with effort shaping: the same while the body hangs on both hands alone."""
    hang_trunk_spring: float = 0.34
    """Fraction in (0, 1], with effort shaping: while the body hangs on both hands with both feet in
    Swinging, the spine's and neck's flexion springs are bounded at this fraction of strength (1: the
    two-grip trunk's 0.4 for the spine, none for the neck); not while a hand is on a long stroke."""
    hang_m: float = 0.0
    """m in [0, 0.3], with effort shaping: while both hands and no foot grip, the grip support keeps the
    centre of mass this much nearer the wall than at the start (shorter lever of the hands' load
    about the shoulders)."""
    hang_effort_weight: float = 1e4
    """In [0, 1e6], with the effort split and effort shaping: while both hands and no foot grip, a foot
    swings free and no hand is on a long stroke
    (:meth:`~wallclimb.control.effort_shaping.EffortShaping.update_hang_weight`), the effort solve's
    weight of the joints' relative feed-forward torques against the posture rows (0: the support's own
    two-grip weight, 1): on two point grips the posture rows would ask the shoulders and wrists for
    more than their strength."""

    def __post_init__(self) -> None:
        if self.grip_distribution is not None and self.grip_distribution not in DISTRIBUTIONS:
            raise InvalidParameterError(
                f"controller grip_distribution={self.grip_distribution!r}; allowed: "
                f"{', '.join(DISTRIBUTIONS)} (or None)"
            )
        for name, lo, hi, lo_open in RANGES:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise InvalidParameterError(f"controller {name}={value!r} must be a finite number")
            if value > hi or value < lo or (lo_open and value == lo):
                bracket = "(" if lo_open else "["
                raise InvalidParameterError(f"controller {name}={value!r} must lie in {bracket}{lo:g}, {hi:g}]")

    def shaping_on(self, distribution: str) -> bool:
        """Whether effort shaping is on with the grip split ``distribution``."""
        return distribution == "effort" if self.effort_shaping is None else bool(self.effort_shaping)

    def with_values(self, **values: Any) -> ControllerConfig:
        """A copy with ``values`` (field names) changed (checked)."""
        return replace(self, **values)


RANGES: tuple[tuple[str, float, float, bool], ...] = (
    ("touch_strength_share", 0.0, 1.0, True),
    ("release_ramp_s", 0.0, 2.0, False),
    ("moving_arm_spring", 0.0, 1.0, True),
    ("hang_arm_spring", 0.0, 1.0, True),
    ("hang_trunk_spring", 0.0, 1.0, True),
    ("hang_m", 0.0, 0.3, False),
    ("hang_effort_weight", 0.0, 1e6, False),
)
"""The numeric fields: (name, low, high, whether the low end is excluded). The optimiser searches them."""

NUMERIC_FIELDS: tuple[str, ...] = tuple(r[0] for r in RANGES)
_FIELD_KINDS: dict[str, str] = {
    "grip_distribution": "distribution",
    "effort_shaping": "bool",
    "ramps": "bool",
    "hip_spring_bounds": "bool",
} | {name: "number" for name in NUMERIC_FIELDS}

PRESETS: dict[str, ControllerConfig] = {
    "default": ControllerConfig(),
    "paper": ControllerConfig(
        name="paper",
        grip_distribution="least-norm",
        effort_shaping=False,
        ramps=False,
        hip_spring_bounds=False,
    ),
}
"""The named configurations (the module docstring)."""


def controller_config(name: str | ControllerConfig) -> ControllerConfig:
    """The preset ``name``, or the controller file at path ``name`` (:func:`load_controller`); a
    :class:`ControllerConfig` is returned as is."""
    if isinstance(name, ControllerConfig):
        return name
    if isinstance(name, str) and name in PRESETS:
        return PRESETS[name]
    if isinstance(name, str) and (name.endswith(".toml") or os.sep in name or Path(name).is_file()):
        return load_controller(name)
    raise InvalidParameterError(
        f"controller {name!r}: unknown; allowed: {', '.join(PRESETS)} or a controller file (.toml)"
    )


MAX_FILE_BYTES = 100_000
"""A controller file is a few lines; a larger one is almost certainly the wrong file."""


def load_controller(path: str | Path) -> ControllerConfig:
    """The controller file at ``path`` (:func:`parse_controller`); one-line errors naming the file."""
    p = Path(path)
    try:
        if p.stat().st_size > MAX_FILE_BYTES:
            raise InvalidParameterError(f"controller file {p}: larger than {MAX_FILE_BYTES} bytes")
        text = p.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise InvalidParameterError(
            f"controller {str(path)!r}: no such preset or file; allowed: {', '.join(PRESETS)} or a controller file"
        ) from None
    except (OSError, UnicodeDecodeError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else type(exc).__name__
        raise InvalidParameterError(f"controller file {p}: cannot be read ({reason})") from None
    return parse_controller(text, source=str(p))


def parse_controller(text: str, source: str = "<string>") -> ControllerConfig:
    """A controller file: ``preset = NAME`` (the preset it changes, default ``"default"``) and any of
    :class:`ControllerConfig`'s fields but ``name``, e.g. ``release_ramp_s = 0.12``.

    Raises :class:`~wallclimb.errors.InvalidParameterError` with one line naming ``source``, the key and
    what is allowed (an unknown key, a wrong type, a value out of range)."""
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InvalidParameterError(f"controller file {source}: not valid TOML ({exc})") from None
    preset = doc.pop("preset", "default")
    if not isinstance(preset, str) or preset not in PRESETS:
        raise InvalidParameterError(
            f"controller file {source}: preset = {preset!r}; allowed: {', '.join(repr(k) for k in PRESETS)}"
        )
    allowed = [n for n in field_names() if n != "name"]
    values: dict[str, Any] = {}
    for key, value in doc.items():
        if key not in allowed:
            close = difflib.get_close_matches(str(key), allowed, n=1, cutoff=0.5)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise InvalidParameterError(
                f"controller file {source}: unknown key {key!r}{hint}; allowed: preset, {', '.join(allowed)}"
            )
        kind = _FIELD_KINDS[key]
        if kind == "bool" and not isinstance(value, bool):
            raise InvalidParameterError(f"controller file {source}: {key} = {value!r} must be true or false")
        if kind == "number" and (isinstance(value, bool) or not isinstance(value, (int, float))):
            raise InvalidParameterError(f"controller file {source}: {key} = {value!r} must be a number")
        if kind == "distribution" and value not in DISTRIBUTIONS:
            raise InvalidParameterError(
                f"controller file {source}: {key} = {value!r}; allowed: {', '.join(repr(d) for d in DISTRIBUTIONS)}"
            )
        values[key] = float(value) if kind == "number" else value
    try:
        return replace(PRESETS[preset], **values)
    except InvalidParameterError as exc:
        raise InvalidParameterError(f"controller file {source}: {str(exc).removeprefix('controller ')}") from None


def dump_controller(config: ControllerConfig) -> str:
    """``config`` as a controller file (:func:`parse_controller` reads it back to an equal configuration,
    ``name`` aside): its preset and every field that differs from the preset."""
    preset = config.name if config.name in PRESETS else "default"
    base = PRESETS[preset]
    lines = [f"preset = {json.dumps(preset)}"]
    for f in fields(ControllerConfig):
        if f.name == "name":
            continue
        value = getattr(config, f.name)
        if value == getattr(base, f.name) or value is None:
            continue
        if isinstance(value, bool):
            lines.append(f"{f.name} = {'true' if value else 'false'}")
        elif isinstance(value, str):
            lines.append(f"{f.name} = {json.dumps(value)}")
        else:
            lines.append(f"{f.name} = {float(value)!r}")
    return "\n".join(lines) + "\n"


def field_names() -> tuple[str, ...]:
    """Every field of :class:`ControllerConfig`."""
    return tuple(f.name for f in fields(ControllerConfig))
