"""Route files: TOML -> :class:`~wallclimb.routes.route.Route`, with one-line errors.

Schema (``name`` and at least one ``[[hold]]`` are required)::

    name = "beginner"
    description = "Big holds about 40 cm apart."
    start = ["h1", "h2", "f1", "f2"]   # optional: right hand, left hand, right foot, left foot
    [wall]                  # optional; command-line options override
    height_m = 6.0          # 2-100 m
    angle_deg = 0.0         # -30..30: 0 vertical, > 0 overhanging, < 0 slab
    [kinds.crimp]           # optional overrides of a kind's defaults
    hand_pull_bw = 0.4      # 0-5 body weights
    radius_m = 0.05         # 0.01-0.3 m
    friction = 0.8          # 0-3
    [[hold]]
    id = "h1"               # optional (default: the hold's index); unique
    y = 0.20                # across the face (m), within the wall's width
    z = 1.10                # up the face from its bottom edge (m), within the wall's height
    kind = "jug"            # jug | crimp | foot

Every problem raises :class:`~wallclimb.errors.RouteError` with one line:
``<file>: <key path> (line N): <what is wrong>; allowed: <what is allowed>``.
"""

from __future__ import annotations

import tomllib
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Any

from wallclimb.climbing.loader import locate_key
from wallclimb.climbing.strategy import as_number, key_repr, show, suggest
from wallclimb.errors import RouteError
from wallclimb.routes.route import DEFAULT_KINDS, HOLD_KINDS, WALL_ANGLE_RANGE_DEG, Hold, HoldKind, Route

TOP_LEVEL_KEYS: tuple[str, ...] = ("name", "description", "start", "wall", "kinds", "hold")
HOLD_KEYS: tuple[str, ...] = ("id", "y", "z", "kind")
WALL_KEYS: tuple[str, ...] = ("height_m", "angle_deg")
KIND_KEYS: tuple[str, ...] = ("hand_pull_bw", "radius_m", "friction")
MAX_FILE_BYTES = 1_000_000
ROUTE_WALL_WIDTH_M = 6.0
"""Holds must lie within half of this either side of the start line (the default wall's width)."""
RANDOM_PREFIX = "random:"
RANDOM_HARD_PREFIX = "random-hard:"


def builtin_route_names() -> list[str]:
    """Names of the routes shipped with wallclimb (``random:SEED`` generates more)."""
    folder = resources.files("wallclimb.routes").joinpath("builtin")
    return sorted(p.name.removesuffix(".toml") for p in folder.iterdir() if p.name.endswith(".toml"))


def builtin_route_text(name: str) -> str:
    """Text of a shipped route file."""
    return resources.files("wallclimb.routes").joinpath("builtin", f"{name}.toml").read_text(encoding="utf-8")


def load_route(name_or_path: str | Path) -> Route:
    """A built-in route by name, ``random:SEED``, or a route file by path (raises :class:`RouteError`)."""
    text = str(name_or_path)
    if text in builtin_route_names():
        return parse_route(builtin_route_text(text), source=f"<builtin {text}>")
    for prefix in (RANDOM_PREFIX, RANDOM_HARD_PREFIX):
        if text.startswith(prefix):
            from wallclimb.routes.generate import random_hard_route, random_route

            seed = text[len(prefix) :]
            if not seed.isdigit() or len(seed) > 18:
                raise RouteError(f"route {show(text)}: the seed must be a whole number >= 0, e.g. {prefix}7")
            return (random_route if prefix == RANDOM_PREFIX else random_hard_route)(int(seed))
    path = Path(name_or_path)
    if not text.strip() or (not text.endswith(".toml") and "/" not in text and not path.exists()):
        raise RouteError(
            f"unknown route {show(text)}{suggest(text, builtin_route_names())}; allowed: "
            f"{', '.join(builtin_route_names())}, random:SEED, or the path of a .toml route file"
        )
    return parse_route(_read(path), source=str(path))


def _read(path: Path) -> str:
    try:
        if path.is_dir():
            raise RouteError(f"{path}: is a directory, expected a .toml route file")
        with path.open("rb") as f:
            raw = f.read(MAX_FILE_BYTES + 1)
    except FileNotFoundError:
        raise RouteError(f"{path}: no such file; give a built-in route name, random:SEED or a .toml file") from None
    except OSError as exc:
        raise RouteError(f"{path}: cannot read ({exc.strerror or exc})") from None
    if len(raw) > MAX_FILE_BYTES:
        raise RouteError(f"{path}: file is larger than {MAX_FILE_BYTES} bytes; route files are small TOML")
    try:
        return raw.decode("utf-8").removeprefix("\ufeff")
    except UnicodeDecodeError as exc:
        raise RouteError(f"{path}: not UTF-8 text (invalid byte at offset {exc.start}); save it as UTF-8") from None


def parse_route(text: str, source: str = "<string>") -> Route:
    """Parse and validate route TOML ``text``; ``source`` names it in error messages."""
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        first = str(exc).splitlines()[0] if str(exc) else "invalid TOML"
        raise RouteError(f"{source}: TOML syntax error: {first}") from None
    try:
        return route_from_table(doc)
    except RouteError as exc:
        message = str(exc)
        path, sep, problem = message.partition(":")
        if not sep or " " in path:
            raise RouteError(f"{source}: {message}") from None
        line = locate_key(text, path)
        where = f"{path} (line {line})" if line else path
        raise RouteError(f"{source}: {where}:{problem}") from None


def _table(value: Any, path: str, keys: tuple[str, ...]) -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        raise RouteError(
            f"{path}: must be a table, got {type(value).__name__} {show(value)}; allowed keys: {', '.join(keys)}"
        )
    for key in value:
        if key not in keys:
            raise RouteError(f"{path}.{key_repr(key)}: unknown key{suggest(key, keys)}; allowed: {', '.join(keys)}")
    return value


def _number(value: Any, path: str, low: float, high: float, unit: str = "") -> float:
    x = as_number(value)
    unit = f" {unit}" if unit else ""
    if x is None:
        raise RouteError(
            f"{path}: must be a number, got {type(value).__name__} {show(value)}; allowed: {low:g} to {high:g}{unit}"
        )
    if not low <= x <= high:
        raise RouteError(f"{path}: {show(value)} is out of range; allowed: {low:g} to {high:g}{unit}")
    return x


def route_from_table(doc: Mapping[str, Any]) -> Route:
    """Build a :class:`Route` from a parsed TOML table (raises :class:`RouteError`)."""
    for key in doc:
        if key not in TOP_LEVEL_KEYS:
            raise RouteError(
                f"{key_repr(key)}: unknown top-level key{suggest(key, TOP_LEVEL_KEYS)}; "
                f"allowed: {', '.join(TOP_LEVEL_KEYS)}"
            )
    name = doc.get("name")
    if not isinstance(name, str) or not name.strip():
        raise RouteError(
            f'name: {"missing" if name is None else "must be a non-empty string"}; every route needs name = "..."'
        )
    description = doc.get("description", "")
    if not isinstance(description, str):
        raise RouteError(f"description: must be a string, got {type(description).__name__} {show(description)}")
    wall = _table(doc.get("wall", {}), "wall", WALL_KEYS)
    height = _number(wall["height_m"], "wall.height_m", 2.0, 100.0, "m") if "height_m" in wall else None
    angle = (
        _number(wall["angle_deg"], "wall.angle_deg", *WALL_ANGLE_RANGE_DEG, "degrees") if "angle_deg" in wall else None
    )
    kinds = dict(DEFAULT_KINDS)
    for kind, table in _table(doc.get("kinds", {}), "kinds", HOLD_KINDS).items():
        path = f"kinds.{kind}"
        t = _table(table, path, KIND_KEYS)
        base = DEFAULT_KINDS[kind]
        kinds[kind] = HoldKind(
            hand_pull_bw=_number(
                t.get("hand_pull_bw", base.hand_pull_bw), f"{path}.hand_pull_bw", 0.0, 5.0, "body weights"
            ),
            radius_m=_number(t.get("radius_m", base.radius_m), f"{path}.radius_m", 0.01, 0.3, "m"),
            friction=_number(t.get("friction", base.friction), f"{path}.friction", 0.0, 3.0),
        )
    raw = doc.get("hold")
    if raw is None:
        raise RouteError("hold: missing; a route needs at least one [[hold]] with y and z")
    if not isinstance(raw, list) or not raw:
        raise RouteError("hold: must be an array of tables written [[hold]] (two brackets), with at least one hold")
    top = height if height is not None else 100.0
    half = 0.5 * ROUTE_WALL_WIDTH_M
    holds: list[Hold] = []
    seen: dict[str, int] = {}
    for i, h in enumerate(raw):
        path = f"hold[{i}]"
        t = _table(h, path, HOLD_KEYS)
        for key in ("y", "z"):
            if key not in t:
                raise RouteError(f"{path}.{key}: missing; every [[hold]] needs y and z (m)")
        hold_id = t.get("id", str(i))
        if not isinstance(hold_id, str) or not hold_id.strip():
            raise RouteError(f"{path}.id: must be a non-empty string, got {show(hold_id)}")
        if hold_id in seen:
            raise RouteError(
                f"{path}.id: {show(hold_id)} is already the id of hold[{seen[hold_id]}]; ids must be unique"
            )
        seen[hold_id] = i
        kind = t.get("kind", "jug")
        if kind not in HOLD_KINDS:
            raise RouteError(
                f"{path}.kind: unknown kind {show(kind)}{suggest(kind, HOLD_KINDS)}; allowed: {', '.join(HOLD_KINDS)}"
            )
        y = _number(t["y"], f"{path}.y", -half, half, "m (across the wall face)")
        z = _number(t["z"], f"{path}.z", 0.0, top, "m (up the wall face, within its height)")
        holds.append(Hold(id=hold_id, y_m=y, z_m=z, kind=kind))
    start = doc.get("start")
    if start is not None:
        if not isinstance(start, list) or len(start) != 4 or not all(isinstance(s, str) for s in start):
            raise RouteError(
                f"start: must be four hold ids [right_hand, left_hand, right_foot, left_foot], got {show(start)}"
            )
        for effector, s in zip(("right_hand", "left_hand", "right_foot", "left_foot"), start, strict=True):
            if s not in seen:
                raise RouteError(
                    f"start: {effector}'s hold {show(s)} is not the id of any hold{suggest(s, list(seen))}"
                )
    if not any(h.kind != "foot" for h in holds):
        raise RouteError("hold: no hold a hand can use; add at least one jug or crimp")
    try:
        return Route(
            name=name,
            description=description,
            holds=tuple(holds),
            kinds=kinds,
            wall_height_m=height,
            angle_deg=angle,
            start=None if start is None else (start[0], start[1], start[2], start[3]),
        )
    except RouteError as exc:
        raise RouteError(str(exc)) from None
