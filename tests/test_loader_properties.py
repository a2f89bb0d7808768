"""Property-based tests of the strategy loader: random and mutated documents never crash it or hang it.

For any text, :func:`parse_strategy` returns a :class:`Strategy` or raises :class:`StrategyError` with
a one-line message that names the source; nothing else escapes. Every accepted document runs.
"""

from __future__ import annotations

import math
import time
from typing import Any

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from wallclimb.climbing.loader import TOP_LEVEL_KEYS, builtin_names, builtin_text, parse_strategy
from wallclimb.climbing.poses import POSE_GROUPS, POSE_KINDS, chain_keys
from wallclimb.climbing.states import ACTIONS, EVENT_STATES
from wallclimb.climbing.strategy import TIMING_KEYS, Strategy
from wallclimb.errors import StrategyError
from wallclimb.model.skeleton import EFFECTORS
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation

SOURCE = "fuzz.toml"
PARSE_BUDGET_S = 5.0
"""No document of these sizes may take longer than this to accept or reject: parsing takes milliseconds, so
this only catches pathological (e.g. exponential) behaviour, with room for a loaded CI machine."""

FAST = settings(max_examples=100, deadline=None, database=None, suppress_health_check=[HealthCheck.too_slow])


def check(text: str) -> Strategy | None:
    """Parse ``text``; assert the only failure is a one-line StrategyError naming the source; bounded time."""
    start = time.perf_counter()
    try:
        strategy = parse_strategy(text, source=SOURCE)
    except StrategyError as exc:
        message = str(exc)
        assert message.startswith(f"{SOURCE}: "), message
        assert "\n" not in message and "\r" not in message, message
        assert len(message) < 1000, message
        strategy = None
    assert time.perf_counter() - start < PARSE_BUDGET_S
    if strategy is not None:
        assert isinstance(strategy, Strategy)
    return strategy


def run_briefly(strategy: Strategy) -> None:
    """An accepted strategy must build and run (a few control ticks) without an exception."""
    sim = ClimbSimulation(SimulationConfig(strategy=strategy, duration_s=0.03))
    summary = sim.run()
    assert summary["duration_s"] > 0
    assert summary["strategy"] == strategy.name


# ------------------------------------------------------------------------------------------ raw text
TOML_BITS = [
    "name", "rule", "[[rule]]", "[rule]", "[defaults]", "[limb.left_hand]", "[pose.hands.swing]", "when", "then",
    "delay", "=", " = ", '"', "'", '"""', "[", "]", "{", "}", ",", ".", "\n", "\r\n", "#", "nan", "inf", "-inf",
    "true", "1e400", "-1", "0", "1.5", "0x1F", "1979-05-27", '"start"', '"left_hand:swing"', "\\", "\t", "\ufeff",
]  # fmt: skip


@FAST
@given(st.lists(st.sampled_from(TOML_BITS) | st.text(max_size=5), max_size=40).map("".join))
def test_random_toml_like_text(text: str) -> None:
    check(text)


@FAST
@given(st.text(max_size=300))
def test_random_unicode_text(text: str) -> None:
    check(text)


# --------------------------------------------------------------------------- structured documents
def toml_string(s: str) -> str:
    out = []
    for c in s:
        if c in '"\\':
            out.append("\\" + c)
        elif (ord(c) < 0x20 and c != "\t") or ord(c) == 0x7F:
            out.append(f"\\u{ord(c):04X}")
        else:
            out.append(c)
    return '"' + "".join(out) + '"'


def toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return toml_string(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{toml_string(k)} = {toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(type(v))


def toml_document(doc: dict[str, Any]) -> str:
    return "".join(f"{toml_string(k)} = {toml_value(v)}\n" for k, v in doc.items())


EVENTS = ["start", *(f"{e}:{s}" for e in EFFECTORS for s in EVENT_STATES)]
ACTION_NAMES = [f"{e}:{a}" for e in EFFECTORS for a in ACTIONS]
KEYS = [*TOP_LEVEL_KEYS, *TIMING_KEYS, *EFFECTORS, *POSE_GROUPS, *POSE_KINDS, "when", "then", "delay", "nmae"]
KEYS += sorted({k for e in EFFECTORS for k in chain_keys(e)})

numbers = st.integers(-(10**30), 10**30) | st.floats(allow_nan=True, allow_infinity=True) | st.floats(0, 5)
scalars = numbers | st.booleans() | st.text(max_size=8) | st.sampled_from(EVENTS + ACTION_NAMES)
keys = st.sampled_from(KEYS) | st.text(max_size=6)
values = st.recursive(
    scalars, lambda inner: st.lists(inner, max_size=4) | st.dictionaries(keys, inner, max_size=4), max_leaves=10
)


@st.composite
def near_valid_documents(draw: st.DrawFn) -> dict[str, Any]:
    """Documents shaped like strategies, with a random mix of right and wrong names, types and values."""

    def maybe(good: st.SearchStrategy[Any]) -> Any:
        return draw(good if draw(st.integers(0, 9)) else values)

    rule = st.fixed_dictionaries(
        {
            "when": st.lists(st.sampled_from(EVENTS), min_size=1, max_size=3, unique=True),
            "then": st.lists(st.sampled_from(ACTION_NAMES), min_size=1, max_size=3, unique=True),
        },
        optional={"delay": st.floats(0, 3)},
    )
    timing = st.fixed_dictionaries({}, optional={k: st.floats(0.05, 3) for k in TIMING_KEYS})
    poses = st.dictionaries(
        st.sampled_from(list(POSE_GROUPS)),
        st.dictionaries(
            st.sampled_from(POSE_KINDS), st.dictionaries(st.sampled_from(chain_keys("left_hand")), st.floats(-90, 90))
        ),
        max_size=2,
    )
    doc: dict[str, Any] = {"name": maybe(st.text(min_size=1, max_size=10).filter(str.isprintable))}
    rules = [{"when": ["start"], "then": [draw(st.sampled_from(ACTION_NAMES))]}, *draw(st.lists(rule, max_size=4))]
    doc["rule"] = [maybe(st.just(r)) for r in rules]
    if draw(st.booleans()):
        doc["defaults"] = maybe(timing)
    if draw(st.booleans()):
        doc["limb"] = maybe(st.dictionaries(st.sampled_from(EFFECTORS), timing, max_size=2))
    if draw(st.booleans()):
        doc["pose"] = maybe(poses)
    if draw(st.integers(0, 4)) == 0:
        doc[draw(keys)] = draw(values)
    return doc


@FAST
@given(st.dictionaries(keys, values, max_size=6))
def test_random_documents(doc: dict[str, Any]) -> None:
    check(toml_document(doc))


@FAST
@given(near_valid_documents())
def test_near_valid_documents(doc: dict[str, Any]) -> None:
    check(toml_document(doc))


# -------------------------------------------------------------------------- mutated built-in files
REPLACEMENTS = [
    "nan", "inf", "-inf", "-1", "0", "1e308", "99999999999999999999999999", "true", '"x"', "[]", "{}", '["start"]',
    '"start"', "[1, 2]", '["left_hnd:swing"]', '["left_hand:holdng"]', "1979-05-27", '"""a"""', "[[1]]",
]  # fmt: skip


@st.composite
def mutated_builtin(draw: st.DrawFn) -> str:
    """A built-in strategy file with a few lines deleted, duplicated, swapped, or values/keys replaced."""
    lines = builtin_text(draw(st.sampled_from(builtin_names()))).splitlines()
    for _ in range(draw(st.integers(1, 4))):
        if not lines:
            break
        i = draw(st.integers(0, len(lines) - 1))
        op = draw(st.sampled_from(["delete", "duplicate", "swap", "value", "key", "insert", "truncate"]))
        if op == "delete":
            del lines[i]
        elif op == "duplicate":
            lines.insert(i, lines[i])
        elif op == "swap":
            j = draw(st.integers(0, len(lines) - 1))
            lines[i], lines[j] = lines[j], lines[i]
        elif op == "value" and "=" in lines[i]:
            key = lines[i].split("=", 1)[0]
            lines[i] = f"{key}= {draw(st.sampled_from(REPLACEMENTS) | st.builds(repr, st.floats(0, 5)))}"
        elif op == "key" and "=" in lines[i]:
            value = lines[i].split("=", 1)[1]
            lines[i] = f"{draw(st.sampled_from(KEYS))} ={value}"
        elif op == "insert":
            lines.insert(
                i, draw(st.sampled_from(["[[rule]]", "[defaults]", "[limb.left_foot]", "[pose.feet.hold]", ""]))
            )
        elif op == "truncate":
            lines[i] = lines[i][: draw(st.integers(0, len(lines[i])))]
    return "\n".join(lines) + "\n"


@FAST
@given(mutated_builtin())
def test_mutated_builtin_files(text: str) -> None:
    check(text)


@settings(max_examples=40, deadline=None, database=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated_builtin() | near_valid_documents().map(toml_document))
def test_every_accepted_document_runs(text: str) -> None:
    strategy = check(text)
    if strategy is not None:
        run_briefly(strategy)


def test_the_fuzzers_reach_both_outcomes() -> None:
    """Guard against vacuous properties: the generators produce accepted and rejected documents."""
    outcomes: set[bool] = set()

    @settings(max_examples=60, deadline=None, database=None)
    @given(mutated_builtin())
    def collect(text: str) -> None:
        outcomes.add(check(text) is not None)

    collect()
    assert outcomes == {True, False}
