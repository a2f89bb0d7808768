"""The physics side of a live session: its thread, paced against the wall clock, and what it publishes.

:class:`LivePhysics` owns the :class:`~wallclimb.simulation.simulator.ClimbSimulation`, the physics
thread, the queue of commands the thread applies between two control ticks, the run's recorder and
the :class:`LiveSnapshot` the front-ends read. :class:`~wallclimb.simulation.live.LiveSession` adds
the commands themselves (validated on the caller's thread, then queued with :meth:`_submit`).

Pacing: the physics thread advances simulated time at ``speed`` x the wall clock. With an anchor
``(w0, t0)`` taken at the last command, pause or lag reset, the target time at wall time ``w`` is
``t* = t0 + (w - w0) speed``. The thread runs ticks in batches of at most :data:`_BATCH_WALL_S` of
wall time (``n = min(floor((t* - t) / dt) + 1, floor(4 _BATCH_WALL_S / dt) + 1)`` ticks),
publishes a :class:`LiveSnapshot` after each batch, and sleeps when it is ahead (``t > t*``). If it
falls more than :data:`_MAX_LAG_S` x ``speed`` behind (a machine too slow for the step), it drops
the debt instead of racing, and the real-time factor shows it.
"""

from __future__ import annotations

import queue
import threading
import time
from collections.abc import Callable
from concurrent.futures import Future
from dataclasses import replace
from typing import TypeVar

import mujoco
import numpy as np

from wallclimb.control.holds import RouteHolds
from wallclimb.model.climber import GRAVITY_MPS2
from wallclimb.routes.route import Route
from wallclimb.simulation import live_rewind
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.live_drag import Drag
from wallclimb.simulation.live_edits import StrategyEditor
from wallclimb.simulation.live_snapshot import HISTORY_S, ComHistory, LiveSnapshot, RateWindow
from wallclimb.simulation.push import Push
from wallclimb.simulation.recorder import TrajectoryRecorder
from wallclimb.simulation.simulator import ClimbSimulation

T = TypeVar("T")

_BATCH_WALL_S = 0.01
_MAX_LAG_S = 0.25
_IDLE_WAIT_S = 0.05
_RECORD_ROWS = 10**9  # the recorder is file-backed: this is only an upper bound, not memory
CHECKPOINT_S = 0.2
"""Simulated time between two rewind checkpoints (the ``Time`` slider's step)."""
MAX_CHECKPOINTS = 1500
"""Checkpoints kept (about 75 MB): a rewind reaches back over the last 300 s of simulated time."""
LOOP_HOLD_S = 2.0
"""Wall time the end of a climb stays on screen before ``loop`` starts the next one."""
ENDED = ("topped out", "fell", "diverged", "error")
"""Statuses of a climb that has ended (Push, Step and Resume wait for a Reset, or a rewind)."""


class LivePhysics:
    """The climb, its physics thread and its snapshots (see the module docstring)."""

    def __init__(self, config: SimulationConfig, strategy_source: str = "") -> None:
        """The climb of ``config``, started (paused in the start pose) but not yet running."""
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
        self._drag: Drag | None = None
        self.publish_forces = False
        """Whether snapshots carry the grip and contact force vectors (a front-end that draws them sets it)."""
        self.loop = False
        """Whether a climb that topped out or fell starts again by itself after :data:`LOOP_HOLD_S`."""
        self._rate = RateWindow()
        self._busy_s = 0.0
        self._history = ComHistory()
        self._frame = 0
        self.error: str | None = None
        """The message of an unexpected error that stopped the physics thread, if any."""
        self.sim = ClimbSimulation(config, strategy_source=self.strategy_source)
        self._next_route: Route | None = config.route
        """The route the next reset climbs (:meth:`LiveSession.set_route`); ``None``: the free wall."""
        self._weight_n = self.sim.climber.total_mass_kg * GRAVITY_MPS2
        self._new_run()

    # ------------------------------------------------------------------ lifecycle
    @property
    def model(self) -> mujoco.MjModel:
        """The compiled scene: the same object until a reset onto another route, which compiles its holds.

        Only the holds' geoms differ between the models of two routes: the bodies, their ids and the
        wall are the same, so a front-end that poses bodies from the snapshot keeps working.
        """
        return self.sim.model

    @property
    def route(self) -> Route | None:
        """The session's route (:class:`~wallclimb.routes.route.Route`), or ``None`` on the free wall."""
        return self._config.route

    @property
    def wall_height_m(self) -> float:
        """Height of the session's wall (m); it stays through resets and route changes."""
        return float(self._config.effective_wall.height_m)

    @property
    def start_hold_ids(self) -> tuple[str, str, str, str] | None:
        """Id of each effector's start hold in the climb under way (effector order), ``None`` on the free wall."""
        holds = self.sim.route_holds
        if holds is None:
            return None
        route = holds.setup.route
        a, b, c, d = (route.holds[i].id for i in holds.setup.start)
        return a, b, c, d

    @property
    def data(self) -> mujoco.MjData:
        """The live MuJoCo data (read it under :attr:`lock`): the same object until a reset onto another route."""
        return self.sim.data

    @property
    def running(self) -> bool:
        """Whether the physics thread is alive."""
        return self._thread is not None and self._thread.is_alive()

    def start(self) -> None:
        """Start the physics thread (paced at ``speed`` x real time)."""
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

    # ------------------------------------------------------------------ commands
    def _submit(self, fn: Callable[[], T]) -> Future[T]:
        """Run ``fn`` between two ticks on the physics thread (at once while it does not run)."""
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

    # ------------------------------------------------------------------ reading
    @property
    def snapshot(self) -> LiveSnapshot:
        """The latest state published by the physics thread."""
        return self._snapshot

    def history(self, seconds: float = HISTORY_S) -> tuple[np.ndarray, np.ndarray]:
        """``(time_s, com_height_m)`` over the last ``seconds`` of simulated time."""
        return self._history.window(seconds)

    def history_table(self, seconds: float = HISTORY_S) -> np.ndarray:
        """Rows ``(time_s, com_height_m, grip force of each effector in body weights..., real-time factor)``."""
        return self._history.table(seconds)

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
        self._finished_wall = 0.0
        self._push = None
        self._drag = None
        self._pushes = 0
        self.edits: list[dict[str, object]] = []
        """The live edits since the last reset: ``{"time_s", "edit", "value"}`` in the order applied."""
        self.editor.edited_since_reset = False
        self._run_started = time.perf_counter()
        self._history.restart(self.sim.metrics.com_z, len(self.sim.climber.effectors))
        self._rate.clear()
        self._checkpoint_every = max(1, round(CHECKPOINT_S / self._config.control_dt_s))
        self._checkpoints: list[live_rewind.Checkpoint] = []
        self._branch_pending = False
        self._checkpoint()
        self._publish()

    # ------------------------------------------------------------------ rewind
    def _checkpoint(self) -> None:
        extra = (self._push, self._pushes, len(self.edits), self.editor.strategy)
        self._checkpoints.append(live_rewind.capture(self.sim, extra))
        if len(self._checkpoints) > MAX_CHECKPOINTS:
            del self._checkpoints[0]

    @property
    def rewind_range_s(self) -> tuple[float, float]:
        """Earliest and latest simulated time a rewind can go back to (the checkpoints since the last reset)."""
        cps = self._checkpoints
        return (cps[0].time_s, cps[-1].time_s) if cps else (0.0, 0.0)

    def _rewind_now(self, time_s: float) -> float:
        """Restore the checkpoint at or just before ``time_s``; the climb continues as a new branch."""
        cps = self._checkpoints
        k = max(0, min(len(cps) - 1, int(np.searchsorted([c.time_s for c in cps], time_s + 1e-9, side="right")) - 1))
        cp = cps[k]
        live_rewind.restore(self.sim, cp)
        push, pushes, n_edits, strategy = cp.extra
        self._push, self._pushes, self._drag = push, pushes, None
        del self.edits[n_edits:]
        self._finished = None
        self._branch_pending = True
        self._branch_index = k
        with self._edit_lock:
            current = self.editor.strategy
        if current != strategy:  # the branch climbs with the strategy as edited now
            self._apply_strategy(current)
            self.edits.append({"time_s": cp.time_s, "edit": "strategy", "value": current.name})
        self._history.truncate(cp.time_s)
        self._rate.clear()
        self._publish()
        return cp.time_s

    def _apply_strategy(self, strategy: object) -> None:
        """Give the running controller every value of ``strategy`` (as the live edits would, one by one)."""
        raise NotImplementedError  # LiveSession knows the edits

    def _start_branch(self) -> None:
        """The first tick after a rewind: forget the future of the old branch (checkpoints, recorded rows)."""
        self._branch_pending = False
        del self._checkpoints[self._branch_index + 1 :]
        t = float(self.data.time)
        old = self._recorder
        self._recorder = TrajectoryRecorder(self.sim._record_fields(), _RECORD_ROWS)
        times = old.column("time_s")
        keep = int(np.searchsorted(times, t + 1e-12, side="right"))
        if keep:
            columns = {name: old.column(name)[:keep] for name in self.sim._record_fields()}
            for i in range(keep):
                self._recorder.append(**{name: col[i] for name, col in columns.items()})
        old.close()

    def _reset_now(self) -> None:
        old = self.sim
        with self._edit_lock:
            strategy = self.editor.strategy
            route = self._next_route
        if route != self._config.route:  # another route: its own scene (holds) and start pose
            config = replace(self._config, route=route)
            sim = ClimbSimulation(replace(config, strategy=strategy), strategy_source=self.strategy_source)
            with self._edit_lock:
                self._config = config
        else:
            cfg = replace(self._config, strategy=strategy)
            sim = ClimbSimulation(cfg, strategy_source=self.strategy_source, scene=old.scene, data=old.data)
        self._recorder.close()
        self.sim = sim
        self._new_run()

    def _advance(self, n: int) -> int:
        """Up to ``n`` ticks of the climb; stops (and remembers why) when it ends."""
        if self._finished is not None:
            return 0
        if self._branch_pending:
            self._start_branch()
        sim = self.sim
        d = self.data
        rec = self._recorder
        every = self._config.ticks_per_record
        push = self._push
        checkpoint_every = self._checkpoint_every
        made = 0
        for _ in range(n):
            if push is not None:
                d.xfrc_applied[push.body, :3] = push.force_n  # re-set each tick: a viewer may clear it
            drag = self._drag
            if drag is not None:
                drag.apply(self.model, d)
            ok = sim.advance(rec)
            made += 1
            if push is not None and d.time >= push.until_s - 1e-9:
                d.xfrc_applied[push.body, :3] = 0.0
                self._push = push = None
            if drag is not None and self._drag is None:  # released during this tick's batch
                d.xfrc_applied[drag.body] = 0.0
            if sim.ticks % every == 0:
                self._history.add(float(d.time), sim.metrics.com_z, self._grip_forces(), self._rate_now())
            if not ok:
                if push is not None:
                    d.xfrc_applied[push.body, :3] = 0.0
                    self._push = None
                if self._drag is not None:
                    d.xfrc_applied[self._drag.body] = 0.0
                    self._drag = None
                self._finished = "diverged" if sim.diverged else "fell" if sim.metrics.fell else "topped out"
                self._finished_wall = time.perf_counter()
                break
            if sim.ticks % checkpoint_every == 0:
                self._checkpoint()
        return made

    def _grip_forces(self) -> tuple[float, ...]:
        """Each effector's grip force this tick, in body weights (0 while it does not hold)."""
        forces = grip_force_vectors(self.sim)
        return tuple(float(v) for v in np.linalg.norm(forces, axis=1) / self._weight_n)

    def _rate_now(self) -> float:
        s = self._rate.samples
        if len(s) < 2:
            return float("nan")
        dw = s[-1][0] - s[0][0]
        return (s[-1][1] - s[0][1]) / dw if dw > 0 else float("nan")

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
        points: np.ndarray | None = None
        forces: np.ndarray | None = None
        grip_forces: np.ndarray | None = None
        if self.publish_forces:
            points, forces = contact_forces(sim)
            grip_forces = grip_force_vectors(sim)
        drag = self._drag
        drag_line = (
            None
            if drag is None
            else (
                tuple(float(v) for v in drag.grab_point(d)),
                tuple(float(v) for v in drag.target_m),
                tuple(float(v) for v in drag.force_n),
            )
        )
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
            grip_forces_n=grip_forces,
            contact_points_m=points,
            contact_forces_n=forces,
            drag=drag_line,  # type: ignore[arg-type]
            weight_n=self._weight_n,
            rewind_range_s=self.rewind_range_s,
            loop=self.loop,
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
                if (
                    self.loop
                    and self._finished in ("topped out", "fell")
                    and time.perf_counter() - self._finished_wall >= LOOP_HOLD_S
                ):
                    with self.lock:
                        self._reset_now()
                        self._paused = False
                        self._publish()
                    anchor_wall, anchor_sim = time.perf_counter(), float(self.data.time)
                    continue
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
    holds = getattr(controller, "holds", None)
    if not isinstance(holds, RouteHolds):
        return ()
    return tuple(
        None if j < 0 else tuple(float(v) for v in holds.hold_points[j])  # type: ignore[misc]
        for j in holds.target.tolist()
    )


def grip_force_vectors(sim: ClimbSimulation) -> np.ndarray:
    """The force of each effector's grip constraints on the effector (neff, 3), world frame, N.

    Read from MuJoCo's constraint forces (``efc_force`` of the active ``connect`` rows of each grip,
    three rows per point in the world frame); zero while an effector does not hold.
    """
    d = sim.data
    effectors = sim.climber.effectors
    out = np.zeros((len(effectors), 3))
    if d.nefc == 0:
        return out
    eq_effector = _grip_eq_effector(sim)
    rows = np.flatnonzero(d.efc_type[: d.nefc] == mujoco.mjtConstraint.mjCNSTR_EQUALITY)
    owner = eq_effector[d.efc_id[rows]]
    rows = rows[owner >= 0]
    if len(rows) % 3:  # not whole connect blocks (cannot happen for connect grips): nothing to show
        return out
    # Each active connect contributes three consecutive rows: its force's x, y, z in the world frame,
    # the constraint force on the effector (its weight is held: +z).
    np.add.at(out, owner[owner >= 0][::3], d.efc_force[rows].reshape(-1, 3))
    return out


def _grip_eq_effector(sim: ClimbSimulation) -> np.ndarray:
    """Effector index of each equality of the model (-1: not a grip), cached on the simulation's model."""
    m = sim.model
    cached = _EQ_EFFECTOR.get(id(m))
    if cached is None or len(cached) != m.neq:
        cached = np.full(m.neq, -1, dtype=np.int64)
        for k, e in enumerate(sim.climber.effectors):
            cached[list(e.grip_eqs)] = k
        _EQ_EFFECTOR[id(m)] = cached
    return cached


_EQ_EFFECTOR: dict[int, np.ndarray] = {}


def contact_forces(sim: ClimbSimulation, limit: int = 24) -> tuple[np.ndarray, np.ndarray]:
    """``(points, forces)`` of the climber's contacts (world, m and N; the force on the climber), at most ``limit``."""
    m, d = sim.model, sim.data
    n = d.ncon
    if n == 0:
        return np.zeros((0, 3)), np.zeros((0, 3))
    contacts = d.contact
    active = np.flatnonzero(contacts.efc_address[:n] >= 0)[:limit]
    frames = contacts.frame[:n].reshape(-1, 3, 3)
    geom2_on_climber = m.geom_bodyid[contacts.geom[:n, 1]] != 0
    points = np.array(contacts.pos[active])
    forces = np.zeros((len(active), 3))
    frame_force = np.zeros(6)
    for k, i in enumerate(active.tolist()):
        mujoco.mj_contactForce(m, d, i, frame_force)
        world = frames[i].T @ frame_force[:3]  # the force of geom 1 on geom 2, along the frame's rows
        forces[k] = world if geom2_on_climber[i] else -world
    return points, forces
