"""Benchmark: bare MuJoCo stepping vs the full climbing simulation, on the same model and state.

(b) *full*: the climbing simulation itself, as ``wallclimb run`` climbs (the stepping loop with the
strategy, state machines, controller, physics and metrics; the samples and the top check at the recording
rate; no trajectory written), for ``seconds`` of simulated time after a warm-up, saving a snapshot of the state (qpos,
qvel, controls, active grips) every :data:`SNAPSHOT_S`;
(a) *bare*: from each snapshot, plain ``mj_step`` with the controls held and no controller, for
the same :data:`SNAPSHOT_S` of simulated time. Bare physics therefore steps through the same
states as the climb (left alone for longer, a climber without a controller slumps into the wall
and costs the solver more). Both run in this process;
``ratio = full_steps_per_s / bare_steps_per_s``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import mujoco

from wallclimb.climbing.loader import load_strategy
from wallclimb.simulation.config import DEFAULT_CONTROL_RATE_HZ, DEFAULT_TIMESTEP_S, SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation

SNAPSHOT_S = 0.1
"""Simulated time bare physics runs from each snapshot of the climb."""


@dataclass(frozen=True)
class BenchResult:
    """Speeds of one benchmark run."""

    timestep_s: float
    control_rate_hz: float
    seconds: float
    bare_steps_per_s: float
    full_steps_per_s: float

    @property
    def bare_rtf(self) -> float:
        """Simulated seconds per wall second, bare physics."""
        return self.bare_steps_per_s * self.timestep_s

    @property
    def full_rtf(self) -> float:
        """Simulated seconds per wall second, full simulation."""
        return self.full_steps_per_s * self.timestep_s

    @property
    def ratio(self) -> float:
        """full / bare speed."""
        return self.full_steps_per_s / self.bare_steps_per_s

    def as_dict(self) -> dict[str, float]:
        """The JSON object ``wallclimb bench --json`` prints."""
        return {
            "timestep_s": self.timestep_s,
            "control_rate_hz": self.control_rate_hz,
            "seconds": self.seconds,
            "bare_steps_per_s": self.bare_steps_per_s,
            "full_steps_per_s": self.full_steps_per_s,
            "bare_rtf": self.bare_rtf,
            "full_rtf": self.full_rtf,
            "ratio": self.ratio,
        }


def run_bench(
    timestep_s: float = DEFAULT_TIMESTEP_S,
    seconds: float = 5.0,
    warmup_s: float = 2.0,
    strategy: str = "crosswise",
    control_rate_hz: float = DEFAULT_CONTROL_RATE_HZ,
) -> BenchResult:
    """Measure both speeds over ``seconds`` of simulated time, after ``warmup_s`` of climbing."""
    config = SimulationConfig(
        strategy=load_strategy(strategy), duration_s=seconds, timestep_s=timestep_s, control_rate_hz=control_rate_hz
    )
    sim = ClimbSimulation(config)
    for _ in range(round(warmup_s / config.control_dt_s)):
        sim.step_tick()
    m, d = sim.model, sim.data
    chunk = config.substeps
    ticks_per_snapshot = max(1, round(SNAPSHOT_S / config.control_dt_s))
    n_snapshots = max(1, round(seconds / (ticks_per_snapshot * config.control_dt_s)))
    snapshots = []
    full_s = 0.0
    for _ in range(n_snapshots):
        snapshots.append((d.qpos.copy(), d.qvel.copy(), d.ctrl.copy(), d.eq_active.copy(), m.site_pos.copy(), d.time))
        t0 = time.perf_counter()
        target = sim.ticks + ticks_per_snapshot
        while sim.ticks < target and sim.advance(None, target - sim.ticks):
            pass
        full_s += time.perf_counter() - t0
    bare = mujoco.MjData(m)
    bare_s = 0.0
    for qpos, qvel, ctrl, eq_active, site_pos, t in snapshots:
        bare.qpos[:] = qpos
        bare.qvel[:] = qvel
        bare.ctrl[:] = ctrl
        bare.eq_active[:] = eq_active
        m.site_pos[:] = site_pos
        bare.time = t
        mujoco.mj_forward(m, bare)
        t0 = time.perf_counter()
        mujoco.mj_step(m, bare, nstep=chunk * ticks_per_snapshot)
        bare_s += time.perf_counter() - t0
    steps = n_snapshots * ticks_per_snapshot * chunk
    return BenchResult(
        timestep_s=timestep_s,
        control_rate_hz=config.effective_control_rate_hz,
        seconds=steps * timestep_s,
        bare_steps_per_s=steps / bare_s,
        full_steps_per_s=steps / full_s,
    )


def best_of(results: list[BenchResult]) -> BenchResult:
    """The fastest bare and the fastest full measurement of several runs (timing noise only slows)."""
    first = results[0]
    return BenchResult(
        timestep_s=first.timestep_s,
        control_rate_hz=first.control_rate_hz,
        seconds=first.seconds,
        bare_steps_per_s=max(r.bare_steps_per_s for r in results),
        full_steps_per_s=max(r.full_steps_per_s for r in results),
    )
