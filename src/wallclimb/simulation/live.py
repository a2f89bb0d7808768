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
from dataclasses import replace
from pathlib import Path

from wallclimb.climbing.poses import POSE_KINDS, resolve_poses
from wallclimb.climbing.strategy import Strategy
from wallclimb.errors import InvalidParameterError, WallclimbError
from wallclimb.model.skeleton import EFFECTORS
from wallclimb.outputs.atomic import write_text_atomic
from wallclimb.routes.loader import parse_route
from wallclimb.routes.route import Route
from wallclimb.routes.writer import route_toml
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.live_drag import Drag, check_drag
from wallclimb.simulation.live_edits import StrategyCatalogue, StrategyEditor, plain_file_path
from wallclimb.simulation.live_physics import ENDED, LivePhysics
from wallclimb.simulation.live_record import new_record_folder, write_record
from wallclimb.simulation.live_snapshot import LiveSnapshot
from wallclimb.simulation.push import PUSH_DURATION_S, Push, push_force
from wallclimb.simulation.simulator import ClimbSimulation

__all__ = ["MAX_SPEED", "SPEEDS", "STEP_SIZES_S", "ClimbEndedError", "LiveSession", "LiveSnapshot"]

SPEEDS: tuple[float, ...] = (1.0, 0.5, 0.25, 0.1)
"""Slow-motion factors offered by the front-ends (any value in (0, :data:`MAX_SPEED`] is accepted)."""
MAX_SPEED = 4.0
STEP_SIZES_S: tuple[float, ...] = (0.0, 0.01, 0.1)
"""``Step`` sizes offered by the front-ends: one control tick (0), 10 ms and 100 ms of simulated time."""
MAX_STEP_TICKS = 100_000
ROUTE_SUFFIX = ".toml"


class ClimbEndedError(WallclimbError):
    """A command that needs a climb under way (Push, Step, Resume, a drag) after it topped out or fell."""


class LiveSession(LivePhysics):
    """One interactive climb (see the module docstring)."""

    def __init__(
        self,
        config: SimulationConfig,
        strategy_source: str = "",
        strategies_dir: Path | None = None,
        out_dir: Path | None = None,
        plot: Callable[[Path], object] | None = None,
        routes_dir: Path | None = None,
    ) -> None:
        """A session of ``config``, started (paused in the start pose) but not yet running.

        Args:
            config: The climb; its strategy is the one edited live, its duration is not used.
            strategy_source: What the strategy came from, for the recorded metadata.
            strategies_dir: Folder of the strategy catalogue and of saved strategies (``./strategies``).
            out_dir: Where :meth:`record` makes its folders (``./studio-runs``).
            plot: Draws ``climb.png`` from a recorded ``trajectory.npz`` (the front-ends pass
                ``wallclimb.outputs.report.plot_run``); ``None``: records have no plot.
            routes_dir: Where :meth:`save_route` writes route files (``./routes``).
        """
        self.catalogue = StrategyCatalogue(Path("strategies") if strategies_dir is None else Path(strategies_dir))
        self.out_dir = Path("studio-runs") if out_dir is None else Path(out_dir)
        self.routes_dir = Path("routes") if routes_dir is None else Path(routes_dir)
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
        """Start the clock again (refused once the climb has ended: Reset, or rewind, first)."""
        self._refuse_if_ended("resume")
        return self._submit(lambda: self._set_paused(False))

    @property
    def ended(self) -> str | None:
        """Why the climb has ended (``topped out``, ``fell``, ``diverged``, ``error``), or ``None`` while it goes on."""
        return self._finished if self._finished in ENDED else None

    def _refuse_if_ended(self, what: str) -> None:
        if self.ended is not None:
            raise ClimbEndedError(f"{what}: the climb has ended ({self.ended}); press Reset to climb again")

    def set_loop(self, loop: bool) -> Future[None]:
        """Whether a climb that tops out or falls starts again by itself (after a moment to see the end)."""

        def apply() -> None:
            self.loop = bool(loop)
            self._publish()

        return self._submit(apply)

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

    def step(self, ticks: int = 1) -> Future[None]:
        """``ticks`` control ticks, while paused (ignored while the clock runs; refused once the climb has ended)."""
        if isinstance(ticks, bool) or not isinstance(ticks, int) or not 1 <= ticks <= MAX_STEP_TICKS:
            raise InvalidParameterError(f"step of {ticks!r} ticks: allowed: a whole number from 1 to {MAX_STEP_TICKS}")
        self._refuse_if_ended("step")

        def apply() -> None:
            if self._paused:
                self._refuse_if_ended("step")
                self._advance(ticks)
                self._publish()

        return self._submit(apply)

    def ticks_for(self, seconds: float) -> int:
        """Control ticks in ``seconds`` of simulated time (at least one)."""
        return max(1, round(seconds / self._config.control_dt_s))

    @property
    def control_dt_s(self) -> float:
        return self._config.control_dt_s

    def rewind(self, time_s: float) -> Future[float]:
        """Pause and put the climb back at the checkpoint at or just before ``time_s``; return its time.

        The state is exact (MuJoCo's integration state, the controller's and the meters' own state);
        Resume or Step continue from there as a new branch, with the strategy as edited now, and the
        old branch's later rows, checkpoints and edits are dropped.
        """
        if isinstance(time_s, bool) or not isinstance(time_s, (int, float)) or not time_s == time_s:
            raise InvalidParameterError(f"rewind time {time_s!r}: must be a number of seconds")

        def apply() -> float:
            self._paused = True
            return self._rewind_now(float(time_s))

        return self._submit(apply)

    def _apply_strategy(self, strategy: object) -> None:
        assert isinstance(strategy, Strategy)
        c = self.sim.controller
        for index, effector in enumerate(EFFECTORS):
            c.set_timing(index, strategy.timing(effector))
        for index, rule in enumerate(strategy.rules):
            c.manager.set_delay(index, float(rule.delay))
        poses = resolve_poses(strategy.poses)
        for effector in EFFECTORS:
            for kind in POSE_KINDS:
                c.set_pose(effector, kind, poses[effector].pose(kind))

    def _log_edit(self, edit: str, value: object) -> None:
        self.edits.append({"time_s": float(self.data.time), "edit": edit, "value": value})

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

    def select_controller(self, name: str) -> Future[None]:
        """Climb with another controller configuration (a preset or a controller file), from the start pose."""
        from wallclimb.control.config import controller_config

        controller = controller_config(name)
        with self._edit_lock:
            self._config = replace(self._config, controller=controller)
        return self._submit(self._reset_now)

    @property
    def controller_name(self) -> str:
        """Name of the controller configuration the climb runs with."""
        from wallclimb.control.config import controller_config

        return controller_config(self._config.controller).name

    def push(self, direction: str, force_n: float) -> Future[None]:
        """Push the torso with ``force_n`` N towards ``direction`` for :data:`PUSH_DURATION_S`.

        The one external force wallclimb ever applies: a user's deliberate perturbation
        (``data.xfrc_applied`` on the torso), never part of the controller.
        """
        force = push_force(direction, force_n)
        self._refuse_if_ended("push")

        def apply() -> None:
            self._refuse_if_ended("push")
            body = self.sim.climber.torso_body
            self._push = Push(body, force, float(self.data.time) + PUSH_DURATION_S)
            self._pushes += 1
            self._publish()

        return self._submit(apply)

    def drag_start(self, body: int, world_point_m: object) -> Future[None]:
        """Grab ``body`` at ``world_point_m`` with the mouse (see :mod:`~wallclimb.simulation.live_drag`)."""
        check_drag(self.model, body, world_point_m)
        self._refuse_if_ended("drag")

        def apply() -> None:
            self._refuse_if_ended("drag")
            self._drag = Drag.grab(self.model, self.data, body, world_point_m)
            self._pushes += 1
            self._publish()

        return self._submit(apply)

    def drag_to(self, world_point_m: object) -> Future[None]:
        """The pointer of the drag under way moved to ``world_point_m`` (ignored without a drag)."""

        def apply() -> None:
            if self._drag is not None:
                self._drag.move_to(world_point_m)

        return self._submit(apply)

    def drag_end(self) -> Future[None]:
        """Release the drag: its force ends now."""

        def apply() -> None:
            drag, self._drag = self._drag, None
            if drag is not None:
                self.data.xfrc_applied[drag.body] = 0.0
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

        def apply() -> None:
            self.sim.controller.set_timing(index, timing)
            self._log_edit(f"limb.{effector}.{key}", value)

        return self._submit(apply)

    def set_rule_delay(self, rule_index: int, delay_s: float) -> Future[None]:
        """Edit rule ``rule_index``'s delay (0-based); it applies at that rule's next firing."""
        with self._edit_lock:
            delay = self.editor.delay_edit(rule_index, delay_s)

        def apply() -> None:
            self.sim.controller.manager.set_delay(rule_index, delay)
            self._log_edit(f"rule[{rule_index}].delay", delay)

        return self._submit(apply)

    def set_pose_angle(self, group: str, kind: str, dof: str, degrees: float) -> Future[None]:
        """Edit one DOF of a desired pose (``hands``/``feet``, ``swing``/``hold``), in degrees.

        It takes effect at each limb's next entry into the state that tracks the pose.
        """
        with self._edit_lock:
            poses = self.editor.pose_edit(group, kind, dof, degrees)

        def apply() -> None:
            for effector, angles in poses.items():
                self.sim.controller.set_pose(effector, kind, angles)
            self._log_edit(f"pose.{group}.{kind}.{dof}", float(degrees))

        return self._submit(apply)

    # ------------------------------------------------------------------ routes
    def check_route(self, route: Route | None) -> None:
        """Refuse a route this session's climber cannot climb, with the checks of ``wallclimb run --route``.

        The route (``None``: the free wall) is read back from its route file text by the route file
        loader, then placed on the session's wall and the climb built as a run builds it: the start
        pose solved onto the start holds, the top hold out of reach of the start
        (:class:`~wallclimb.errors.RouteError` or :class:`~wallclimb.errors.InvalidParameterError`,
        one line).
        """
        if route is not None and not isinstance(route, Route):
            raise InvalidParameterError(f"route: must be a wallclimb.Route or None, got {type(route).__name__}")
        if route is not None:
            parse_route(route_toml(route), source=f"route {route.name!r}")
        with self._edit_lock:
            config = replace(self._config, route=route, strategy=self.editor.strategy)
        ClimbSimulation(config)

    def set_route(self, route: Route | None) -> None:
        """Climb ``route`` (``None``: the free wall) from the next :meth:`reset` on; checked at once
        (:meth:`check_route`)."""
        self.check_route(route)
        with self._edit_lock:
            self._next_route = route

    @property
    def next_route(self) -> Route | None:
        """The route the next reset climbs (the route under way until :meth:`set_route`)."""
        return self._next_route

    def save_route(self, file_name: str, route: Route | None = None) -> Path:
        """Write ``route`` (default: :attr:`next_route`) as a route file into :attr:`routes_dir`; return the file.

        The name is a plain file name (as for :meth:`save_strategy`); the route takes the file's stem
        as its name. The file's text is checked as ``wallclimb run --route FILE`` checks it (the route
        file loader, then :meth:`check_route`) before it is written, atomically: a refused route
        writes nothing.
        """
        path = plain_file_path(self.routes_dir, file_name, ROUTE_SUFFIX)
        route = self._next_route if route is None else route
        if route is None:
            raise InvalidParameterError("save route: the climb has no route (the free wall); add holds first")
        text = route_toml(replace(route, name=path.stem))
        self.check_route(parse_route(text, source=str(path)))
        if path.is_dir():
            raise InvalidParameterError(f"{path} is a folder; choose another file name")
        write_text_atomic(path, text)
        return path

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

        The folder gets ``trajectory.npz``, ``summary.json``, ``strategy.toml`` (the strategy the
        run started with) and ``edits.json`` (the live edits since the reset, :attr:`edits`), written
        by the physics thread between two ticks, and ``climb.png``, drawn on another thread from the
        file by the ``plot`` given to the session; the future is done once all exist. After a rewind
        it is the branch: the climb up to the rewind's moment, then what followed it.
        ``wallclimb replay DIR/trajectory.npz`` renders it.
        """
        done: Future[Path] = Future()

        def write() -> Path:
            if self._branch_pending:
                self._start_branch()
            sim = self.sim
            sim.wall_time_s = time.perf_counter() - self._run_started
            studio = {"pushes": self._pushes, "edited_live": self.editor.edited_since_reset or bool(self.edits)}
            folder = new_record_folder(self.out_dir, self.strategy.name)
            return write_record(folder, sim, self._recorder, studio, edits=list(self.edits))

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
