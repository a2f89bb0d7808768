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

The physics thread, its pacing against the wall clock and the snapshots it publishes live in
:class:`~wallclimb.simulation.live_physics.LivePhysics`, which this class extends with the commands.

The climb itself goes through :meth:`ClimbSimulation.advance`, the same code as ``wallclimb run``: a
reset replays exactly what ``wallclimb run --strategy <the saved strategy>`` computes.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from concurrent.futures import Future
from pathlib import Path

from wallclimb.climbing.strategy import Strategy
from wallclimb.errors import InvalidParameterError
from wallclimb.model.skeleton import EFFECTORS
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.live_edits import StrategyCatalogue, StrategyEditor
from wallclimb.simulation.live_physics import LivePhysics
from wallclimb.simulation.live_record import new_record_folder, write_record
from wallclimb.simulation.live_snapshot import LiveSnapshot
from wallclimb.simulation.push import PUSH_DURATION_S, Push, push_force

__all__ = ["MAX_SPEED", "SPEEDS", "LiveSession", "LiveSnapshot"]

SPEEDS: tuple[float, ...] = (1.0, 0.5, 0.25, 0.1)
"""Slow-motion factors offered by the front-ends (any value in (0, :data:`MAX_SPEED`] is accepted)."""
MAX_SPEED = 4.0


class LiveSession(LivePhysics):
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
        super().__init__(config, strategy_source)

    # ------------------------------------------------------------------ lifecycle
    @property
    def strategy(self) -> Strategy:
        """The strategy as currently edited (what :meth:`save_strategy` writes and :meth:`reset` climbs)."""
        return self.editor.strategy

    def __enter__(self) -> LiveSession:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------ commands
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

        The controller's tuning (``release_ramp_s``, the spring bounds, the hang settings) is not a
        timing: it is the session's ``SimulationConfig.controller``, one value for every limb.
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
