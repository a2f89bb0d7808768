"""A climbing simulation: scene, controller, physics loop, metrics and recording.

A run climbs in the stepping loop (:mod:`wallclimb.simulation.stepping`): physics and plain control
ticks in C, the state machines and the strategy in Python at events; a tick run from Python
(:meth:`ClimbSimulation.step_tick`: ``substeps`` physics steps, at most :data:`MAX_STEPS_PER_CALL` per
``mj_step`` call so that a signal handler runs within milliseconds, then one control tick) gives the same
climb bit for bit. PD runs inside every physics step. It stops at ``duration_s``, on a fall (if asked), when a
hand grips near the top of the wall, on divergence (non-finite state or a MuJoCo instability
warning), or when :meth:`ClimbSimulation.request_stop` is called (signals).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from wallclimb.control.controller import ClimbController
from wallclimb.control.grip_strength import GripStrength
from wallclimb.control.holds import RouteHolds, WallHolds
from wallclimb.control.pd import apply_gains, reference_scaled_gains, size_scaled_reference_gains
from wallclimb.errors import OutputWriteError
from wallclimb.model.builder import BuiltScene, SceneSpec
from wallclimb.model.climber import ClimberModel
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.effort import EffortMeter
from wallclimb.simulation.grip_forces import GripForceMeter
from wallclimb.simulation.metrics import ClimbMetrics
from wallclimb.simulation.recorder import TrajectoryRecorder
from wallclimb.simulation.run_summary import run_metadata, run_summary
from wallclimb.simulation.scene_cache import prepared_scene
from wallclimb.simulation.stepping import DIVERGED, FELL, INSTABILITY_WARNINGS, RECORD, WAKE, SteppingLoop
from wallclimb.simulation.trajectory_layout import record_fields, trajectory_constants

MAX_STEPS_PER_CALL = 256
"""Most physics steps one ``mj_step`` call takes. Python runs signal handlers only between calls, so
this bounds how long SIGINT / SIGTERM wait: the climber's step costs about 15-50 us, 256 of them at
most about 13 ms (well inside 50 ms). Stepping in pieces gives the same state bit for bit."""


PROGRESS_RECORDS = 10
"""With a progress display, :meth:`ClimbSimulation.run` looks at the clock every this many recording periods."""


@dataclass
class Progress:
    """What a progress display shows, passed to the progress callback."""

    time_s: float
    duration_s: float
    real_time_factor: float
    com_height_m: float
    height_gain_m: float
    states: list[str] = field(default_factory=list)


class ClimbSimulation:
    """One run of :class:`SimulationConfig`."""

    def __init__(
        self,
        config: SimulationConfig,
        strategy_source: str = "",
        scene: BuiltScene | None = None,
        data: mujoco.MjData | None = None,
    ) -> None:
        """Build the scene (or reuse ``scene``, built for the same body, wall and step) and start.

        ``data`` (of ``scene.model``) is reset to the start keyframe and reused, so that a viewer
        showing it keeps showing the new run; the run is the same as with fresh data.
        """
        self.config = config
        self.strategy_source = strategy_source
        if config.route is None:
            spec = SceneSpec(body=config.body, wall=config.wall, timestep_s=config.timestep_s)
        else:
            from wallclimb.simulation.route_setup import (
                refuse_start_in_floor,
                refuse_top_in_reach,
                route_scene,
                start_refusal,
            )

            spec, setup = route_scene(config)
        if scene is not None and scene.spec != spec:
            raise ValueError("the scene given was built for another body, wall, route or time step")
        if data is not None:  # a live session's reset: the same model and data again
            if scene is None:
                raise ValueError("reusing data needs the scene it was built from")
            self.scene: BuiltScene = scene
            self.model = data.model
            self.gains = reference_scaled_gains(self.model, *size_scaled_reference_gains(config.body))
            apply_gains(self.model, self.gains)
            self.data = data
        else:
            # Scene, keyframe and gains: built once per process, body (and route), copied for this run.
            try:
                prepared = prepared_scene(spec)
            except RuntimeError as exc:
                if config.route is None:
                    raise
                raise start_refusal(setup, exc) from None
            if config.route is not None:
                refuse_top_in_reach(setup, prepared.scene.model, prepared.scene.start_qpos)
                refuse_start_in_floor(setup, prepared.scene.model, prepared.scene.start_qpos)
            self.scene = prepared.scene
            self.model = prepared.model_copy()
            self.gains = prepared.gains
            self.data = mujoco.MjData(self.model)
        self._warning_number = self.data.warning.number  # live view of MuJoCo's warning counters
        self._qacc = self.data.qacc  # live view
        mujoco.mj_resetDataKeyframe(self.model, self.data, self.model.key("start").id)
        self.climber = ClimberModel(self.model)
        self.route_holds: RouteHolds | None = None if config.route is None else RouteHolds(setup, config.control_dt_s)
        """The route's hold policy (``config.route``), else ``None`` (the free wall)."""
        policy = RouteHolds if self.route_holds is not None else WallHolds
        gains = None if config.grip_distribution is None else policy.split_gains(config.grip_distribution)
        self.controller = ClimbController(
            self.climber,
            self.data,
            config.strategy,
            holds=self.route_holds,
            grip_strength=config.route is not None or config.grip_limits,
            support_gains=gains,
            config=config.controller_config,
        )
        self.grip_strength: GripStrength | None = self.controller.strength
        """The controller's grip strength (a route, or ``grip_limits``), else ``None``."""
        self.controller.start()
        self.metrics = ClimbMetrics(self.climber, self.data, config.fall_drop_m)
        self.effort = EffortMeter(self.climber, self.data, config.control_dt_s)
        self.grip_meter = GripForceMeter(self.climber, self.data, config.control_dt_s)
        self._stop_reason: str | None = None
        self.diverged = False
        self.diverged_at_s: float | None = None
        """Time of the last finite state when the run diverged (MuJoCo then resets ``data``)."""
        self.topped_out = False
        self.ticks = 0
        self.wall_time_s = 0.0
        self._top_z = config.effective_wall.height_m - config.top_margin_m
        self._rec_every = config.ticks_per_record
        self._loop = SteppingLoop(self)

    # ------------------------------------------------------------------ control
    def request_stop(self, reason: str = "interrupted") -> None:
        """Ask the loop to stop after the current tick (safe from a signal handler)."""
        self._stop_reason = reason

    @property
    def time_s(self) -> float:
        """Simulated time reached (after a divergence: the time of the last finite state)."""
        return self.diverged_at_s if self.diverged_at_s is not None else float(self.data.time)

    @property
    def interrupted(self) -> bool:
        """Whether the run was stopped by :meth:`request_stop`."""
        return self._stop_reason == "interrupted"

    def step_tick(self) -> bool:
        """Physics for one control period, then one control tick, both from Python; ``False`` when the run must end."""
        previous_tick_s = float(self.data.time)
        if not self._physics():
            return False
        self._resume_judge(previous_tick_s)
        self._control()
        return True

    def _resume_judge(self, previous_tick_s: float) -> None:
        """Grip strength times over-loads from the tick before (the stepping loop's plain ticks judge in C)."""
        if self.controller.strength is not None:
            self.controller.strength.resume(previous_tick_s)

    def _physics(self) -> bool:
        """The physics steps of one control period; ``False`` on divergence or a stop inside a long period."""
        d = self.data
        remaining = self.config.substeps
        while remaining > MAX_STEPS_PER_CALL and self._stop_reason is None:
            mujoco.mj_step(self.model, d, nstep=MAX_STEPS_PER_CALL)
            remaining -= MAX_STEPS_PER_CALL
        # A signal inside a control period longer than one call: stop part-way (a short period completes).
        cut_short = remaining > MAX_STEPS_PER_CALL
        if not cut_short:
            mujoco.mj_step(self.model, d, nstep=remaining)
        # Cheap first: any warning at all, or a non-finite acceleration (NaN propagates into the sum).
        if (self._warning_number.any() and self._warning_number[INSTABILITY_WARNINGS].any()) or not math.isfinite(
            self._qacc.sum()
        ):
            self._diverge()
            return False
        return not cut_short

    def _diverge(self) -> None:
        self.diverged = True
        self.diverged_at_s = self.ticks * self.config.control_dt_s

    def _control(self) -> None:
        """The control tick after its physics: meters, controller, metrics, in Python's order."""
        self.grip_meter.update()  # before the tick: the grips the step's constraint solve had
        self.controller.tick()
        self.metrics.update(self.data)
        self.effort.update()
        self.ticks += 1
        self._loop.stale = True

    def controller_edited(self) -> None:
        """Python changed the controller between two ticks (a limb's request, a PD target): the stepping loop
        takes its wake conditions again before the next tick (:meth:`advance`)."""
        self._loop.stale = True

    def _recording_tick(
        self, recorder: TrajectoryRecorder | None, sampled: bool = False, stop_at_top: bool = True
    ) -> bool:
        """The slower samples (unless ``sampled``), a trajectory row and the top check; ``False`` once topped out."""
        if not sampled:
            self.metrics.sample(self.data)
        if recorder is not None:
            self._record(recorder)
        if stop_at_top and self._check_top():
            self.topped_out = True
            return False
        return True

    def advance(self, recorder: TrajectoryRecorder | None = None, max_ticks: int = 1, stop_at_top: bool = True) -> bool:
        """Up to ``max_ticks`` ticks of the run loop; ``False`` when the run must end.

        Physics and control, the fall check, and every recording period the slower samples, a trajectory
        row into ``recorder`` and the top-of-wall check (with ``stop_at_top=False`` none: a caller that
        judges the top itself, the Gymnasium environment). One tick runs from Python (:meth:`step_tick`); more
        run in the stepping loop (:mod:`wallclimb.simulation.stepping`), Python only at events, and give the
        same climb bit for bit. :meth:`run` and the live session (:mod:`wallclimb.simulation.live`) both
        climb through this method, so a live climb replays exactly in a batch run.
        """
        if self._stop_reason is not None:
            return False
        if max_ticks == 1:
            if not self.step_tick():
                return False
            if self.config.stop_on_fall and self.metrics.fell:
                return False
            return bool(self.ticks % self._rec_every) or self._recording_tick(recorder, stop_at_top=stop_at_top)
        loop = self._loop
        target = self.ticks + max_ticks
        while self.ticks < target:
            if self._stop_reason is not None:
                return False
            if loop.stale:
                loop.arm(recorder is not None or (stop_at_top and self._check_top()))
            code, self.ticks = loop.run(self.ticks, target - self.ticks)
            if code == DIVERGED:
                self._diverge()
                return False
            if code == FELL:
                return False
            if code == RECORD and not self._recording_tick(recorder, sampled=True, stop_at_top=stop_at_top):
                return False
            if code == WAKE:
                self._resume_judge(loop.tick_start_s)
                self._control()
                loop.physics_done()
                if self.config.stop_on_fall and self.metrics.fell:
                    return False
                if self.ticks % self._rec_every == 0 and not self._recording_tick(recorder, stop_at_top=stop_at_top):
                    return False
        return True

    def at_top(self) -> bool:
        """Whether a hand grips within ``top_margin_m`` of the wall's top (the run tops out)."""
        return self._check_top()

    def _check_top(self) -> bool:
        if self.route_holds is not None:
            return self.route_holds.topped_out()
        c = self.controller
        for i, e in enumerate(self.climber.effectors):
            if e.name.endswith("hand") and c.holding[i] and c.grips.grip_point(e)[2] >= self._top_z:
                return True
        return False

    # --------------------------------------------------------------------- run
    def run(
        self,
        out_dir: Path | None = None,
        progress: Callable[[Progress], None] | None = None,
        progress_every_s: float = 0.25,
        write_outputs: bool = True,
        on_summary: Callable[[dict[str, Any]], None] | None = None,
    ) -> dict[str, Any]:
        """Run to the end; write ``trajectory.npz`` into ``out_dir`` (if given); return the summary.

        ``on_summary(summary)`` is called once the run is over and before ``trajectory.npz`` is
        written (the CLI writes ``summary.json`` there, so that a run whose trajectory cannot be
        stored still reports its result). A write error of the recorder during the run
        (:class:`~wallclimb.errors.OutputWriteError`, e.g. a full disk) ends the run there: the
        summary up to then is passed to ``on_summary``, then the error is raised.
        """
        cfg = self.config
        n_ticks = round(cfg.duration_s / cfg.control_dt_s)
        rec_every = cfg.ticks_per_record
        if out_dir is not None:
            Path(out_dir).mkdir(parents=True, exist_ok=True)
        recorder = (
            TrajectoryRecorder(self._record_fields(), n_ticks // rec_every + 2, workdir=out_dir) if out_dir else None
        )
        if recorder is not None and write_outputs:  # what `wallclimb recover` needs after a kill
            try:
                recorder.write_header(self.metadata(self.summary()), self._constants())
            except BaseException:
                recorder.close()
                raise
        d = self.data
        start = time.perf_counter()
        next_progress = start + progress_every_s
        try:
            if recorder:
                # The first row's torque: what the first step applies (the controller's first controls),
                # not the keyframe's stale actuator forces of the start's mj_forward (no physics used them).
                mujoco.mj_fwdActuation(self.model, d)
                self._record(recorder)
            advance = self.advance
            write_failed: OutputWriteError | None = None
            try:
                # With a progress display, climb in pieces of PROGRESS_RECORDS recording periods so that
                # it is shown on time; the pieces end on recording ticks, so the climb is the same.
                piece = n_ticks if progress is None else PROGRESS_RECORDS * rec_every
                while self.ticks < n_ticks:
                    if not advance(recorder, min(piece, n_ticks - self.ticks)):
                        break
                    if progress is not None and self.ticks % rec_every == 0 and time.perf_counter() >= next_progress:
                        next_progress += progress_every_s
                        progress(self._progress(start))
                last = recorder.last("time_s") if recorder else None
                if recorder and last is not None and last < d.time - 1e-12 and not self.diverged:
                    self._record(recorder)
            except OutputWriteError as exc:
                write_failed = exc
                if recorder:
                    recorder.close()  # its files filled the disk: free them so that summary.json fits
            self.wall_time_s = time.perf_counter() - start
            summary = self.summary()
            if on_summary is not None:
                on_summary(summary)
            if write_failed is not None:
                raise write_failed
            if out_dir is not None and recorder is not None and write_outputs:
                recorder.save(Path(out_dir) / "trajectory.npz", self.metadata(summary), self._constants())
            self.recorded = {k: recorder.column(k).copy() for k in ("time_s", "com_m", "state")} if recorder else {}
            return summary
        finally:
            if recorder:
                recorder.close()
            if progress is not None:
                progress(self._progress(start))

    def _progress(self, start: float) -> Progress:
        elapsed = max(time.perf_counter() - start, 1e-9)
        return Progress(
            time_s=self.time_s,
            duration_s=self.config.duration_s,
            real_time_factor=float(self.data.time) / elapsed,
            com_height_m=self.metrics.com_z,
            height_gain_m=self.metrics.height_gain_m,
            states=[s.name.lower() for s in self.controller.states],
        )

    # ---------------------------------------------------------------- recording
    def _record_fields(self) -> dict[str, tuple[tuple[int, ...], Any]]:
        return record_fields(self.model, self.route_holds is not None)

    def _record(self, rec: TrajectoryRecorder) -> None:
        d = self.data
        c = self.controller
        grips = np.array(
            [
                c.grips.grip_point(e) if c.holding[i] else np.full(3, np.nan)
                for i, e in enumerate(self.climber.effectors)
            ]
        )
        route = self.route_holds
        extra = {} if route is None else {"held_hold": route.held, "target_hold": route.target}
        rec.append(
            **extra,
            time_s=d.time,
            qpos=d.qpos,
            qvel=d.qvel,
            com_m=d.subtree_com[self.climber.root_body],
            state=c.state_codes,
            holding=c.holding,
            grip_point_m=grips,
            effector_pos_m=d.site_xpos[[e.site for e in self.climber.effectors]],
            joint_torque_nm=d.actuator_force,
        )

    def _constants(self) -> dict[str, np.ndarray]:
        return trajectory_constants(self.model, self.scene, self.route_holds)

    def metadata(self, summary: dict[str, Any]) -> dict[str, Any]:
        """Everything needed to rebuild the scene and interpret the file (:func:`run_metadata`)."""
        return run_metadata(self, summary)

    # ------------------------------------------------------------------ summary
    def summary(self) -> dict[str, Any]:
        """The run's numbers (the content of ``summary.json``; :func:`run_summary`)."""
        return run_summary(self)
