"""Fuzzers (hypothesis) over route files, trajectory files and command-line values.

Nothing simulates: each mutant is only loaded and checked, so hundreds of them take seconds.

* **Routes** (>= 200 mutants of the built-in files and of generated documents): ``parse_route``
  returns a route or raises a one-line :class:`RouteError`; nothing else escapes. An accepted route
  is no nonsense: finite coordinates on the wall's face, printable names and ids, known kinds; put
  on a wall (``SimulationConfig``) its holds are below the top or it is refused.
* **Trajectories** (>= 200 mutants of a real run's file): bytes flipped, cut or appended anywhere in
  the archive, or arrays replaced with nonsense and rewritten by ``numpy.savez``. ``load_trajectory``
  raises a one-line :class:`TrajectoryFileError`, or what it accepts is the original data (after a
  byte flip) or data that meets every invariant of a run checked here independently: finite values,
  increasing time within a day, unit quaternions at MuJoCo's ``jnt_qposadr``, state codes of
  ``EndEffectorState``, the skeleton's names.
* **Command-line values** for ``--duration``, ``--timestep``, ``--control-rate-hz``: refused with
  one line and status 2, or a config whose physics step count is bounded.

Each example runs under a 10 s alarm: a hang fails the test instead of stopping the suite.
"""

from __future__ import annotations

import contextlib
import io
import math
import re
import signal
import zipfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from _outputs_helpers import ok
from wallclimb.climbing.loader import load_strategy
from wallclimb.climbing.states import EndEffectorState
from wallclimb.errors import RouteError, TrajectoryFileError, WallclimbError
from wallclimb.model.skeleton import EFFECTORS, HINGES
from wallclimb.routes.loader import builtin_route_names, builtin_route_text, parse_route
from wallclimb.routes.route import HOLD_KINDS, Route

MUTANTS = settings(max_examples=220, deadline=None, database=None, suppress_health_check=list(HealthCheck))
ALARM_S = 10


@contextlib.contextmanager
def no_hang() -> Iterator[None]:
    def fail(signum: int, frame: Any) -> None:
        raise AssertionError(f"no answer within {ALARM_S} s: a hang")

    old = signal.signal(signal.SIGALRM, fail)
    signal.alarm(ALARM_S)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def one_line(message: str) -> None:
    assert message and "\n" not in message and "\r" not in message, message
    assert all(c.isprintable() for c in message), repr(message)
    assert len(message) < 2000


# ------------------------------------------------------------------------------------------- routes
_ODD_VALUES = ["1e300", "-1e300", "nan", "inf", "-inf", "1" + "0" * 400, "-0.0", "true", '"x"', "[1, 2]",
               "{a = 1}", '"\\u001b[31m"', '"\\u0000"', '"two\\nlines"', '""', '" "', "0", "-3.5", "3.5", "2.9999",
               "101"]  # fmt: skip
_ODD_TEXT = ["²", "٣", "７", "\x1b", "\x00", "\u202e", "[", "]", "[[hold]]", "[wall]", "[kinds.jug]", "=", '"', "\n",
             "#", "{", "}", ",", "height_m = 1", "z = 60", "kind = \"crimp\"", "id = \"dup\""]  # fmt: skip
_NUMBER = re.compile(r"(?<![\w.])-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?")


@st.composite
def route_mutants(draw: st.DrawFn) -> str:
    text = draw(st.sampled_from([builtin_route_text(n) for n in builtin_route_names()]))
    for _ in range(draw(st.integers(1, 4))):
        op = draw(st.sampled_from(["number", "insert", "delete", "line", "nest"]))
        if op == "number":
            spans = [m.span() for m in _NUMBER.finditer(text)]
            if spans:
                a, b = draw(st.sampled_from(spans))
                text = text[:a] + draw(st.sampled_from(_ODD_VALUES)) + text[b:]
        elif op == "insert":
            at = draw(st.integers(0, len(text)))
            text = text[:at] + draw(st.sampled_from(_ODD_TEXT)) + text[at:]
        elif op == "delete":
            at = draw(st.integers(0, max(0, len(text) - 1)))
            text = text[:at] + text[at + draw(st.integers(1, 30)) :]
        elif op == "line":
            lines = text.splitlines()
            i = draw(st.integers(0, len(lines) - 1))
            lines.insert(draw(st.integers(0, len(lines))), lines[i])  # a key or table defined twice, a moved line
            text = "\n".join(lines) + "\n"
        else:
            depth = draw(st.sampled_from([50, 2000, 50_000]))
            text += "x = " + "[" * depth + "]" * depth + "\n"
    return text


def _check_accepted_route(route: Route) -> None:
    top = route.wall_height_m if route.wall_height_m is not None else 100.0
    assert route.name.strip() and route.name.isprintable()
    for h in route.holds:
        assert math.isfinite(h.y_m) and math.isfinite(h.z_m)
        assert -3.0 <= h.y_m <= 3.0 and 0.0 <= h.z_m <= top
        assert h.id.strip() and h.id.isprintable() and h.kind in HOLD_KINDS
    from wallclimb.simulation.config import SimulationConfig

    try:
        config = SimulationConfig(strategy=load_strategy("crosswise"), route=route)
    except RouteError as exc:
        one_line(str(exc))
        assert "above the top" in str(exc)
        return
    assert all(h.z_m <= config.effective_wall.height_m for h in route.holds)


@MUTANTS
@given(route_mutants())
def test_route_mutants(text: str) -> None:
    with no_hang():
        try:
            route = parse_route(text, source="fuzz.toml")
        except RouteError as exc:
            one_line(str(exc))
            assert str(exc).startswith("fuzz.toml: ")
            return
        _check_accepted_route(route)


@settings(max_examples=60, deadline=None, database=None)
@given(st.text(max_size=300))
def test_route_random_text(text: str) -> None:
    with no_hang():
        try:
            route = parse_route(text, source="fuzz.toml")
        except RouteError as exc:
            one_line(str(exc))
            return
        _check_accepted_route(route)


# ------------------------------------------------------------------------------------- trajectories
class Original(tuple[bytes, dict[str, np.ndarray]]):
    """A real run's ``trajectory.npz``: its bytes and its arrays (a short repr in hypothesis reports)."""

    def __repr__(self) -> str:
        return f"<trajectory.npz of a 0.3 s run, {len(self[0])} bytes>"


@pytest.fixture(scope="module")
def original(tmp_path_factory: pytest.TempPathFactory) -> Original:
    out = tmp_path_factory.mktemp("fuzz") / "run"
    ok("run", "--duration", "0.3", "--no-video", "--out", out)
    data = (out / "trajectory.npz").read_bytes()
    with np.load(io.BytesIO(data)) as z:
        arrays = {k: z[k] for k in z.files}
    return Original((data, arrays))


def _quaternion_columns() -> list[int]:
    import mujoco

    from wallclimb.model.builder import SceneSpec, build_scene

    m = build_scene(SceneSpec()).model
    free, ball = int(mujoco.mjtJoint.mjJNT_FREE), int(mujoco.mjtJoint.mjJNT_BALL)
    return [int(m.jnt_qposadr[j]) + (3 if int(m.jnt_type[j]) == free else 0) for j in range(m.njnt)
            if int(m.jnt_type[j]) in (free, ball)]  # fmt: skip


QUATERNIONS = _quaternion_columns()


def _check_invariants(traj: Any) -> None:
    """What every accepted trajectory must be: the independent description of a run's file."""
    t = np.asarray(traj.time_s)
    assert np.isfinite(t).all() and t[0] >= 0 and t[-1] <= 86400 and (np.diff(t) > 0).all()
    for name in ("qpos", "qvel", "com_m", "effector_pos_m", "joint_torque_nm"):
        a = np.asarray(getattr(traj, name))
        assert a.dtype == np.float64 and np.isfinite(a).all() and np.abs(a).max() < 1e7, name
    q = np.asarray(traj.qpos)
    for c in QUATERNIONS:
        np.testing.assert_allclose(np.linalg.norm(q[:, c : c + 4], axis=1), 1.0, atol=1e-5)
    s = np.asarray(traj.state)
    assert s.dtype == np.int8 and s.min() >= 0 and s.max() < len(EndEffectorState)
    assert np.asarray(traj.holding).dtype == np.bool_
    assert np.isfinite(np.asarray(traj.grip_point_m)[np.asarray(traj.holding)]).all()
    assert traj.effector_names == tuple(EFFECTORS)
    assert traj.joint_names == tuple(h.name for h in HINGES)
    assert traj.state_names == tuple(s.name.lower() for s in EndEffectorState)


def _load(data: bytes, tmp: Path) -> Any:
    from wallclimb.outputs.trajectory import load_trajectory

    path = tmp / "mutant.npz"
    path.write_bytes(data)
    with no_hang():
        try:
            return load_trajectory(path)
        except TrajectoryFileError as exc:
            one_line(str(exc))
            assert str(exc).startswith(str(path))
            return None


@MUTANTS
@given(st.data())
def test_trajectory_byte_mutants(
    original: Original, tmp_path_factory: pytest.TempPathFactory, data: st.DataObject
) -> None:
    raw, arrays = original
    if data.draw(st.booleans()):  # a re-saved, compressed copy: the same damage inside deflate streams
        buf = io.BytesIO()
        np.savez_compressed(buf, **arrays)  # type: ignore[arg-type]
        raw = buf.getvalue()
    b = bytearray(raw)
    op = data.draw(st.sampled_from(["flip", "flip", "cut", "append", "zero"]))
    if op == "flip":
        for _ in range(data.draw(st.integers(1, 8))):
            i = data.draw(st.integers(0, len(b) - 1))
            b[i] ^= data.draw(st.integers(1, 255))
    elif op == "cut":
        b = b[: data.draw(st.integers(0, len(b) - 1))]
    elif op == "append":
        b += data.draw(st.binary(min_size=1, max_size=64))
    else:
        i = data.draw(st.integers(0, len(b) - 1))
        b[i : i + data.draw(st.integers(1, 512))] = bytes(min(512, len(b) - i))[: len(b[i : i + 512])]
    traj = _load(bytes(b), tmp_path_factory.mktemp("m"))
    if traj is not None:  # a flip where nothing is read (a timestamp, a comment): the data is the original
        for name in ("time_s", "qpos", "qvel", "state", "holding", "joint_torque_nm"):
            np.testing.assert_array_equal(np.asarray(getattr(traj, name)), arrays[name])
        _check_invariants(traj)


_FIELDS = ["time_s", "qpos", "qvel", "com_m", "state", "holding", "grip_point_m", "effector_pos_m",
           "joint_torque_nm", "effector_names", "joint_names", "state_names", "torque_limit_nm",
           "metadata"]  # fmt: skip


def mutate(arrays: dict[str, np.ndarray], data: st.DataObject) -> dict[str, np.ndarray]:
    """One array of ``arrays`` replaced by nonsense (drawn from ``data``)."""
    draw = data.draw
    out = dict(arrays)
    name = draw(st.sampled_from(_FIELDS))
    if name not in arrays:
        return out
    a = arrays[name]
    op = draw(st.sampled_from(["value", "scale", "dtype", "shape", "drop", "zero-d", "names", "ints"]))
    if op == "value" and a.size and a.dtype.kind in "fiub":
        a = a.copy()
        flat = a.reshape(-1)
        i = draw(st.integers(0, flat.size - 1))
        v = draw(st.sampled_from([np.nan, np.inf, -np.inf, 1e300, -1e300, 99, -7, 2.0, 0.0, 1e7]))
        if a.dtype.kind in "iub" and not np.isfinite(v):
            v = 99
        with np.errstate(all="ignore"):
            flat[i] = np.asarray(v).astype(a.dtype)
    elif op == "scale" and a.dtype.kind == "f":
        a = a * draw(st.sampled_from([1e10, -1.0, 0.0, 1.5, 1e-12]))
    elif op == "dtype" and a.dtype.kind in "fiub":
        a = a.astype(draw(st.sampled_from([np.float32, np.int64, np.int8, np.float64, np.bool_])))
    elif op == "shape" and a.ndim >= 1 and a.size:
        a = a.reshape(-1) if a.ndim > 1 else a.reshape(1, -1)
    elif op == "drop":
        del out[name]
        return out
    elif op == "zero-d" and a.size:
        a = np.asarray(a.reshape(-1)[0])
    elif op == "names" and a.dtype.kind == "U" and a.ndim == 1:
        a = a.copy()
        a[draw(st.integers(0, a.size - 1))] = draw(st.sampled_from(["tail", "\x1b[31m", "", "right_hand"]))
    elif op == "ints":
        a = np.asarray(draw(st.lists(st.integers(-200, 200), min_size=0, max_size=5)), dtype=np.int64)
    out[name] = a
    return out


@MUTANTS
@given(st.data())
def test_trajectory_array_mutants(
    original: Original, tmp_path_factory: pytest.TempPathFactory, data: st.DataObject
) -> None:
    _, arrays = original
    mutated = mutate(arrays, data)
    if data.draw(st.booleans()):
        mutated = mutate(mutated, data)
    buf = io.BytesIO()
    if data.draw(st.booleans()):
        np.savez(buf, **mutated)  # type: ignore[arg-type]
    else:
        np.savez_compressed(buf, **mutated)  # type: ignore[arg-type]
    traj = _load(buf.getvalue(), tmp_path_factory.mktemp("m"))
    if traj is not None:
        _check_invariants(traj)


def test_the_mutants_start_from_a_file_that_loads(original: Original, tmp_path: Path) -> None:
    traj = _load(original[0], tmp_path)
    assert traj is not None
    _check_invariants(traj)
    with zipfile.ZipFile(io.BytesIO(original[0])) as zf:
        assert zf.testzip() is None


# ----------------------------------------------------------------------------------- command line
_CLI_NUMBERS = st.one_of(
    st.sampled_from(["5e-324", "1e-300", "1e-12", "1e-6", "1e-5", "0", "-0", "-1e-3", "nan", "inf", "1e308", "²",
                     "٣", "７", "0x10", "1_000", " 1", "", "1e-3", "0.002", "86400", "86401", "3000"]),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
)  # fmt: skip


@settings(max_examples=200, deadline=None, database=None)
@given(duration=_CLI_NUMBERS, timestep=_CLI_NUMBERS, rate=_CLI_NUMBERS)
def test_command_line_numbers(duration: str, timestep: str, rate: str) -> None:
    from wallclimb.cli.main import build_parser
    from wallclimb.cli.run import build_config
    from wallclimb.simulation.config import MAX_PHYSICS_STEPS

    parser = build_parser("run")
    err = io.StringIO()
    argv = ["run", "--out", "x", f"--duration={duration}", f"--timestep={timestep}", f"--control-rate-hz={rate}"]
    with no_hang(), contextlib.redirect_stderr(err):
        try:
            args = parser.parse_args(argv)
        except SystemExit as exc:
            assert exc.code == 2
            one_line(err.getvalue().strip())
            return
        try:
            config, _ = build_config(args)
        except WallclimbError as exc:
            one_line(str(exc))
            return
    assert config.duration_s / config.timestep_s <= MAX_PHYSICS_STEPS
    assert config.substeps >= 1 and math.isfinite(config.control_dt_s)
