"""A live climbing session: the physics in its own thread, paced against the wall clock, editable.

:class:`LiveSession` is the one object behind every interactive front-end (the browser studio,
MuJoCo's desktop viewer) and behind their tests, which drive it without any front-end. Front-ends
only call its methods and read :attr:`LiveSession.snapshot`; they never touch MuJoCo data while the
physics runs (the desktop viewer, which must, takes :attr:`LiveSession.lock`).

Every method that changes the climb is a *command*: validated at once on the caller's thread (a bad
value raises :class:`~wallclimb.errors.WallclimbError` and changes nothing), then applied by the
physics thread between two control ticks, so a command never lands in the middle of a tick. Before
:meth:`LiveSession.start` (and after :meth:`LiveSession.close`) commands apply at once on the
caller's thread, which is how tests and benchmarks drive a session tick by tick with :meth:`tick`.

Pacing: the physics thread advances simulated time at ``speed`` x the wall clock. It runs ticks in
batches of at most :data:`_BATCH_WALL_S` of wall time, publishes a :class:`LiveSnapshot` after each
batch, and sleeps when it is ahead. If it falls more than :data:`_MAX_LAG_S` behind (a machine too
slow for the step), it drops the debt instead of racing, and the real-time factor shows it.

The climb itself goes through :meth:`ClimbSimulation.advance`, the same code as ``wallclimb run``: a
reset replays exactly what ``wallclimb run --strategy <the saved strategy>`` computes.
"""

from __future__ import annotations

import queue
import threading
import time
from collections.abc import Callable
from concurrent.futures import Future
from dataclasses import replace
from pathlib import Path
from typing import TypeVar

import mujoco
import numpy as np

from wallclimb.climbing.strategy import Strategy
from wallclimb.errors import InvalidParameterError
from wallclimb.model.skeleton import EFFECTORS
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.live_edits import StrategyCatalogue, StrategyEditor
from wallclimb.simulation.live_record import new_record_folder, write_record
from wallclimb.simulation.live_snapshot import HISTORY_S, ComHistory, LiveSnapshot, RateWindow
from wallclimb.simulation.push import PUSH_DURATION_S, Push, push_force
from wallclimb.simulation.recorder import TrajectoryRecorder
from wallclimb.simulation.route_controller import RouteController
from wallclimb.simulation.simulator import ClimbSimulation

T = TypeVar("T")

SPEEDS: tuple[float, ...] = (1.0, 0.5, 0.25, 0.1)
"""Slow-motion factors offered by the front-ends (any value in (0, :data:`MAX_SPEED`] is accepted)."""
MAX_SPEED = 4.0
_BATCH_WALL_S = 0.01
_MAX_LAG_S = 0.25
_IDLE_WAIT_S = 0.05
_RECORD_ROWS = 10**9  # the recorder is file-backed: this is only an upper bound, not memory


class LiveSession:
    """One interactive climb (see the module docstring)."""

    def __init__(
        self,
        config: SimulationConfig,
        strategy_source: str = "",
        strategies_dir: Path | None = None,
        out_dir: Path | None = None,
        plot: Callable[[Path], object] | None = None,
    ) -> None:
        """A session of ``config``, started (paused in the start pose) but not yet running.

        Args:
            config: The climb; its strategy is the one edited live, its duration is not used.
            strategy_source: What the strategy came from, for the recorded metadata.
            strategies_dir: Folder of the strategy catalogue and of saved strategies (``./strategies``).
            out_dir: Where :meth:`record` makes its folders (``./studio-runs``).
            plot: Draws ``climb.png`` from a recorded ``trajectory.npz`` (the front-ends pass
                ``wallclimb.outputs.report.plot_run``); ``None``: records have no plot.
        """
        self.catalogue = StrategyCatalogue(Path("strategies") if strategies_dir is None else Path(strategies_dir))
        self.out_dir = Path("studio-runs") if out_dir is None else Path(out_dir)
        self._plot = plot
        self.editor = StrategyEditor(config.strategy)
        self._edit_lock = threading.Lock()  # edits are validated on the callers' threads, one at a time
        self._config = config
        self.wall_angle_deg = config.effective_wall_angle_deg
        """Tilt of the session's wall (deg, > 0 overhanging); it stays through resets and strategy changes."""
        self.strategy_source = strategy_source or config.strategy.name
        self.lock = threading.RLock()
        """Held by the physics thread while it computes; a viewer that reads MuJoCo data takes it."""
        self._commands: queue.SimpleQueue[Callable[[], None]] = queue.SimpleQueue()
        self._wake = threading.Event()
        self._thread: threading.Thread | None = None
        self._closing = False
        self._paused = False
        self._speed = 1.0
        self._push: Push | None = None
        self._rate = RateWindow()
        self._busy_s = 0.0
        self._history = ComHistory()
        self._frame = 0
        self.error: str | None = None
        """The message of an unexpected error that stopped the physics thread, if any."""
        self.sim = ClimbSimulation(config, strategy_source=self.strategy_source)
        self._new_run()

    # ------------------------------------------------------------------ lifecycle
    @property
    def model(self) -> mujoco.MjModel:
        """The compiled scene (the same object for the whole session)."""
        return self.sim.model

    @property
    def data(self) -> mujoco.MjData:
        """The live MuJoCo data (the same object for the whole session; read it under :attr:`lock`)."""
        return self.sim.data

    @property
    def strategy(self) -> Strategy:
        """The strategy as currently edited (what :meth:`save_strategy` writes and :meth:`reset` climbs)."""
        return self.editor.strategy

    @property
    def running(self) -> bool:
        """Whether the physics thread is alive."""
        return self._thread is not None and self._thread.is_alive()

    def start(self) -> None:
        """Start the physics thread (paced at :attr:`speed` x real time)."""
        if self._thread is not None:
            return
        self._thread = threading.Thread(target=self._loop, name="wallclimb-physics", daemon=True)
        self._thread.start()

    def close(self) -> None:
        """Stop the physics thread and delete the recorder's temporary files."""
        self._closing = True
        self._wake.set()
        if self._thread is not None:
            self._thread.join(timeout=5.0)
        self._thread = None
        self._drain()
        self._recorder.close()

    def __enter__(self) -> LiveSession:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------ commands
    def _submit(self, fn: Callable[[], T]) -> Future[T]:
        future: Future[T] = Future()

        def run() -> None:
            try:
                future.set_result(fn())
            except BaseException as exc:  # delivered to the caller through the future
                future.set_exception(exc)

        if self.running and not self._closing and threading.current_thread() is not self._thread:
            self._commands.put(run)
            self._wake.set()
        else:
            with self.lock:
                run()
        return future

    def _drain(self) -> None:
        while True:
            try:
                command = self._commands.get_nowait()
            except queue.Empty:
                return
            command()

    def pause(self) -> Future[None]:
        """Stop the clock (the physics waits; edits, pushes and steps still apply)."""
        return self._submit(lambda: self._set_paused(True))

    def resume(self) -> Future[None]:
        """Start the clock again."""
        return self._submit(lambda: self._set_paused(False))

    def _set_paused(self, paused: bool) -> None:
        self._paused = paused
        self._rate.clear()
        self._publish()

    @property
    def paused(self) -> bool:
        return self._paused

    @property
    def speed(self) -> float:
        return self._speed

    def set_speed(self, factor: float) -> Future[None]:
        """Slow motion: simulated time runs at ``factor`` x the wall clock (0 < factor <= 4)."""
        if isinstance(factor, bool) or not isinstance(factor, (int, float)) or not 0 < factor <= MAX_SPEED:
            raise InvalidParameterError(f"speed={factor!r} must be a number > 0 and <= {MAX_SPEED:g}")

        def apply() -> None:
            self._speed = float(factor)
            self._rate.clear()
            self._publish()

        return self._submit(apply)

    def step(self) -> Future[None]:
        """One control tick, while paused (ignored while the clock runs or once the climb has ended)."""

        def apply() -> None:
            if self._paused:
                self._advance(1)
                self._publish()

        return self._submit(apply)

    def reset(self) -> Future[None]:
        """Start the climb again from the start pose with the strategy as edited now."""
        return self._submit(self._reset_now)

    def select_strategy(self, name: str) -> Future[None]:
        """Climb with another strategy (a built-in or a file of the catalogue), from the start pose."""
        strategy = self.catalogue.load(name)
        with self._edit_lock:
            self.editor = StrategyEditor(strategy)
            self.strategy_source = name
        return self._submit(self._reset_now)

    def push(self, direction: str, force_n: float) -> Future[None]:
        """Push the torso with ``force_n`` N towards ``direction`` for :data:`PUSH_DURATION_S`.

        The one external force wallclimb ever applies: a user's deliberate perturbation
        (``data.xfrc_applied`` on the torso), never part of the controller.
        """
        force = push_force(direction, force_n)

        def apply() -> None:
            body = self.sim.climber.torso_body
            self._push = Push(body, force, float(self.data.time) + PUSH_DURATION_S)
            self._pushes += 1
            self._publish()

        return self._submit(apply)

    # ------------------------------------------------------------------ live edits
    def set_timing(self, effector: str, key: str, value: float | None) -> Future[None]:
        """Edit one timing of one effector; it takes effect at that limb's next state change.

        A hand's ``hang_m`` and ``hang_effort_weight`` (the body's support while only the hands
        grip) take effect at once.
        """
        with self._edit_lock:
            timing = self.editor.timing_edit(effector, key, value)
        index = EFFECTORS.index(effector)
        return self._submit(lambda: self.sim.controller.set_timing(index, timing))

    def set_rule_delay(self, rule_index: int, delay_s: float) -> Future[None]:
        """Edit rule ``rule_index``'s delay (0-based); it applies at that rule's next firing."""
        with self._edit_lock:
            delay = self.editor.delay_edit(rule_index, delay_s)
        return self._submit(lambda: self.sim.controller.manager.set_delay(rule_index, delay))

    def set_pose_angle(self, group: str, kind: str, dof: str, degrees: float) -> Future[None]:
        """Edit one DOF of a desired pose (``hands``/``feet``, ``swing``/``hold``), in degrees.

        It takes effect at each limb's next entry into the state that tracks the pose.
        """
        with self._edit_lock:
            poses = self.editor.pose_edit(group, kind, dof, degrees)

        def apply() -> None:
            for effector, angles in poses.items():
                self.sim.controller.set_pose(effector, kind, angles)

        return self._submit(apply)

    # ------------------------------------------------------------------ files
    def save_strategy(self, file_name: str) -> Path:
        """Write the strategy as edited now into the catalogue's folder; return the file.

        The name is sanitised (see :meth:`StrategyCatalogue.path_for`); the strategy takes the file's
        stem as its name, and ``wallclimb run --strategy FILE`` climbs exactly as this session does
        after a reset.
        """
        path = self.catalogue.path_for(file_name)
        with self._edit_lock:
            strategy = self.editor.renamed(path.stem)
            self.catalogue.save(path, strategy)
            self.editor.strategy = strategy
            self.strategy_source = str(path)
        return path

    def record(self) -> Future[Path]:
        """Write the run since the last reset into a new folder under :attr:`out_dir`.

        The folder gets ``trajectory.npz``, ``summary.json`` and ``strategy.toml`` (the strategy the
        run started with), written by the physics thread between two ticks, and ``climb.png``, drawn
        on another thread from the file by the ``plot`` given to the session; the future is done
        once all exist. ``wallclimb replay DIR/trajectory.npz`` renders it.
        """
        done: Future[Path] = Future()

        def write() -> Path:
            sim = self.sim
            sim.wall_time_s = time.perf_counter() - self._run_started
            studio = {"pushes": self._pushes, "edited_live": self.editor.edited_since_reset}
            return write_record(new_record_folder(self.out_dir, self.strategy.name), sim, self._recorder, studio)

        def plot(written: Future[Path]) -> None:
            try:
                folder = written.result()
                if self._plot is not None:
                    self._plot(folder / "trajectory.npz")
                done.set_result(folder)
            except BaseException as exc:
                done.set_exception(exc)

        written = self._submit(write)
        threading.Thread(target=plot, args=(written,), name="wallclimb-record-plot", daemon=True).start()
        return done

    # ------------------------------------------------------------------ reading
    @property
    def snapshot(self) -> LiveSnapshot:
        """The latest state published by the physics thread."""
        return self._snapshot

    def history(self, seconds: float = HISTORY_S) -> tuple[np.ndarray, np.ndarray]:
        """``(time_s, com_height_m)`` over the last ``seconds`` of simulated time."""
        return self._history.window(seconds)

    # ------------------------------------------------------------------ physics
    def tick(self, n: int = 1) -> int:
        """Advance ``n`` control ticks on the caller's thread (only while the thread is not running).

        Returns the ticks actually made (fewer when the climb ended: a fall, the top, a divergence).
        """
        if self.running:
            raise RuntimeError("tick() drives a session whose physics thread is not running")
        with self.lock:
            self._drain()
            made = self._advance(n)
            self._publish()
        return made

    def _new_run(self) -> None:
        self._recorder = TrajectoryRecorder(self.sim._record_fields(), _RECORD_ROWS)
        self.sim._record(self._recorder)
        self._finished: str | None = None
        self._push = None
        self._pushes = 0
        self.editor.edited_since_reset = False
        self._run_started = time.perf_counter()
        self._history.restart(self.sim.metrics.com_z)
        self._rate.clear()
        self._publish()

    def _reset_now(self) -> None:
        old = self.sim
        self._recorder.close()
        with self._edit_lock:
            strategy = self.editor.strategy
        cfg = replace(self._config, strategy=strategy)
        self.sim = ClimbSimulation(cfg, strategy_source=self.strategy_source, scene=old.scene, data=old.data)
        self._new_run()

    def _advance(self, n: int) -> int:
        """Up to ``n`` ticks of the climb; stops (and remembers why) when it ends."""
        if self._finished is not None:
            return 0
        sim = self.sim
        d = self.data
        rec = self._recorder
        every = self._config.ticks_per_record
        push = self._push
        made = 0
        for _ in range(n):
            if push is not None:
                d.xfrc_applied[push.body, :3] = push.force_n  # re-set each tick: a viewer may clear it
            ok = sim.advance(rec)
            made += 1
            if push is not None and d.time >= push.until_s - 1e-9:
                d.xfrc_applied[push.body, :3] = 0.0
                self._push = push = None
            if sim.ticks % every == 0:
                self._history.add(float(d.time), sim.metrics.com_z)
            if not ok:
                if push is not None:
                    d.xfrc_applied[push.body, :3] = 0.0
                    self._push = None
                self._finished = "diverged" if sim.diverged else "fell" if sim.metrics.fell else "topped out"
                break
        return made

    def _status(self) -> str:
        if self._finished is not None:
            return self._finished
        return "paused" if self._paused else "climbing"

    def _publish(self) -> None:
        sim = self.sim
        d = sim.data
        c = sim.controller
        now = time.perf_counter()
        rtf, busy = self._rate.add(now, float(d.time), self._busy_s)
        grips = tuple(
            tuple(float(v) for v in c.grips.grip_point(e)) if c.holding[i] else None
            for i, e in enumerate(sim.climber.effectors)
        )
        t = sim.time_s
        self._frame += 1
        self._snapshot = LiveSnapshot(
            time_s=t,
            xpos=d.xpos.copy(),
            xquat=d.xquat.copy(),
            states=tuple(int(s) for s in c.state_codes),
            grip_points=grips,  # type: ignore[arg-type]
            com_m=tuple(float(v) for v in d.subtree_com[sim.climber.root_body]),  # type: ignore[arg-type]
            height_gain_m=sim.metrics.height_gain_m,
            climb_rate_mps=sim.metrics.height_gain_m / t if t > 0 else 0.0,
            real_time_factor=rtf,
            busy_fraction=busy,
            speed=self._speed,
            paused=self._paused,
            status=self._status(),
            strategy=self.editor.strategy.name,
            pushing=self._push is not None,
            target_points=_target_points(c),
            frame=self._frame,
        )

    def _loop(self) -> None:
        dt = self._config.control_dt_s
        anchor_wall = time.perf_counter()
        anchor_sim = float(self.data.time)
        anchor_speed = self._speed
        try:
            while not self._closing:
                if not self._commands.empty():
                    with self.lock:
                        self._drain()
                    anchor_wall, anchor_sim, anchor_speed = time.perf_counter(), float(self.data.time), self._speed
                if self._paused or self._finished is not None:
                    self._wake.wait(_IDLE_WAIT_S)
                    self._wake.clear()
                    anchor_wall, anchor_sim = time.perf_counter(), float(self.data.time)
                    continue
                now = time.perf_counter()
                target = anchor_sim + (now - anchor_wall) * anchor_speed
                ahead_s = float(self.data.time) - target
                if ahead_s > 0:
                    self._wake.wait(min(ahead_s / anchor_speed, _BATCH_WALL_S))
                    self._wake.clear()
                    continue
                if -ahead_s > _MAX_LAG_S * anchor_speed:  # too slow to keep up: drop the debt
                    anchor_wall, anchor_sim = now, float(self.data.time)
                    target = anchor_sim + dt
                n = max(1, min(int((target - float(self.data.time)) / dt) + 1, int(_BATCH_WALL_S * 4 / dt) + 1))
                start = time.perf_counter()
                with self.lock:
                    self._advance(n)
                self._busy_s += time.perf_counter() - start
                self._publish()
        except Exception as exc:  # the session must never die silently: show it, stop the clock
            self.error = f"{type(exc).__name__}: {exc}"
            self._finished = "error"
            self._publish()


def _target_points(controller: object) -> tuple[tuple[float, float, float] | None, ...]:
    """Route mode: the world point of each effector's target hold (``None`` where it has none)."""
    if not isinstance(controller, RouteController):
        return ()
    return tuple(
        None if j < 0 else tuple(float(v) for v in controller.hold_points[j])  # type: ignore[misc]
        for j in controller.target.tolist()
    )
