"""One execution layer for many runs (``compare``, ``sweep``, ``optimize``): local processes or Ray.

A :class:`RunSpec` names one simulation (strategy, body, wall, duration, output folder); an
:class:`Executor` runs a batch of them and yields ``(index, result)`` as each finishes, where a result
is ``{"summary": ..., "worker": ...}`` or ``{"error": "..."}`` (a failing run is a result, never an
exception). Two engines, one behaviour (the same worker function, :func:`run_spec`):

- :class:`ProcessExecutor`: a pool of local worker processes (``fork`` where available: workers start
  with everything imported), kept for the executor's life so that each worker's scene cache
  (:mod:`wallclimb.simulation.scene_cache`) serves every later run of the same body;
- :class:`~wallclimb.simulation.ray_executor.RayExecutor` (PyPI ``ray``): tasks on a Ray cluster
  (``address="auto"`` or ``"HOST:PORT"``) or on a local Ray instance started for the executor. Ray
  workers are long-lived processes too, so the cache works the same way.

Runs are deterministic, so both engines give bit-identical summaries for the same specs.
"""

from __future__ import annotations

import gc
import json
import multiprocessing
import os
import signal
import socket
import sys
from collections.abc import Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from wallclimb.errors import InvalidParameterError, WallclimbError
from wallclimb.signals import StopByKeyboardInterrupt
from wallclimb.simulation.config import DEFAULT_CONTROL_RATE_HZ, DEFAULT_TIMESTEP_S


@dataclass(frozen=True)
class RunSpec:
    """One simulation, as sent to a worker (plain values only: it crosses process and node borders)."""

    name: str
    """Label of the run (row name, sub-directory name)."""
    source: str
    """Built-in strategy name or strategy file path (ignored when ``strategy_toml`` is given)."""
    out: str | None = None
    """Directory for ``summary.json`` and ``trajectory.npz``; ``None``: return the summary only."""
    duration_s: float = 30.0
    timestep_s: float = DEFAULT_TIMESTEP_S
    height_m: float = 1.75
    mass_kg: float = 70.0
    wall_height_m: float = 10.0
    control_rate_hz: float = DEFAULT_CONTROL_RATE_HZ
    plot: bool = False
    """Also draw the run's own ``climb.png`` (needs ``out``)."""
    strategy_toml: str | None = None
    """The strategy itself as TOML text (an optimiser's candidate); wins over ``source``."""
    route: str | None = None
    """A route (built-in name, ``random:SEED`` or route file, as ``--route`` takes); ``None``: the free wall."""
    wall_angle_deg: float | None = None
    """Wall tilt (needs ``route``); ``None``: the route's angle, or 0."""
    controller: str = "default"
    """The controller's tuning: a preset or a controller file (``control/config.py``)."""
    controller_toml: str | None = None
    """The controller itself as a controller file's text (an optimiser's candidate); wins over ``controller``."""


def worker_identity() -> dict[str, Any]:
    """Where this run executes: host, process id and (under Ray) the node id."""
    node = ""
    ray = sys.modules.get("ray")  # never imported here: only a Ray worker has it loaded already
    if ray is not None and ray.is_initialized():
        node = ray.get_runtime_context().get_node_id()
    return {"host": socket.gethostname(), "pid": os.getpid(), "node": node}


def run_spec(spec: RunSpec) -> dict[str, Any]:
    """Worker: simulate ``spec``; ``{"summary": ..., "worker": ...}`` or ``{"error": ...}``."""
    from wallclimb.climbing.loader import load_strategy, parse_strategy
    from wallclimb.control.config import parse_controller
    from wallclimb.model.anthropometry import BodyDimensions
    from wallclimb.model.mjcf import WallSpec
    from wallclimb.outputs.atomic import write_text_atomic
    from wallclimb.routes import load_route
    from wallclimb.simulation.config import SimulationConfig
    from wallclimb.simulation.simulator import ClimbSimulation

    try:
        if spec.strategy_toml is not None:
            strategy = parse_strategy(spec.strategy_toml, source=f"<{spec.name}>")
        else:
            strategy = load_strategy(spec.source)
        config = SimulationConfig(
            strategy=strategy,
            duration_s=spec.duration_s,
            timestep_s=spec.timestep_s,
            body=BodyDimensions(spec.height_m, spec.mass_kg),
            wall=WallSpec(height_m=spec.wall_height_m),
            control_rate_hz=spec.control_rate_hz,
            route=load_route(spec.route) if spec.route is not None else None,
            wall_angle_deg=spec.wall_angle_deg,
            controller=(
                spec.controller
                if spec.controller_toml is None
                else parse_controller(spec.controller_toml, source=f"<{spec.name} controller>")
            ),
        )
        out = Path(spec.out) if spec.out is not None else None

        def write_summary(summary: dict[str, Any]) -> None:  # first, before trajectory.npz
            if out is not None:
                write_text_atomic(out / "summary.json", json.dumps(summary, indent=2, sort_keys=True) + "\n")

        summary = ClimbSimulation(config, strategy_source=spec.source).run(out_dir=out, on_summary=write_summary)
        if out is not None:
            traj_path = out / "trajectory.npz"
            if spec.plot and traj_path.is_file():
                from wallclimb.outputs.climb_png import PLOT_FILE, plot_climb  # only when asked
                from wallclimb.outputs.trajectory import load_trajectory

                plot_climb(load_trajectory(traj_path), out / PLOT_FILE)
        return {"summary": summary, "worker": worker_identity()}
    except WallclimbError as exc:
        return {"error": str(exc)}
    except Exception as exc:  # one run's crash is its result, not the batch's end
        return {"error": f"{type(exc).__name__}: {exc}"}


def cpu_count() -> int:
    """CPU cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


StopSignals = StopByKeyboardInterrupt
"""SIGINT / SIGTERM in the parent: remember the signal and unwind with ``KeyboardInterrupt``."""


class Executor:
    """Runs batches of :class:`RunSpec`; use as a context manager (``close`` frees the workers)."""

    engine = "none"
    workers = 1

    def imap_unordered(self, specs: Sequence[RunSpec]) -> Iterator[tuple[int, dict[str, Any]]]:
        """Run ``specs``; yield ``(index into specs, result)`` in order of completion."""
        raise NotImplementedError

    def map(self, specs: Sequence[RunSpec]) -> list[dict[str, Any]]:
        """Run ``specs``; the results in the order of ``specs``."""
        out: list[dict[str, Any]] = [{} for _ in specs]
        for i, res in self.imap_unordered(specs):
            out[i] = res
        return out

    def terminate(self) -> None:
        """Stop running work now (after an interrupt)."""

    def close(self) -> None:
        """Release the workers."""

    def describe(self) -> str:
        """E.g. ``2 processes`` or ``Ray at auto (4 CPUs)``."""
        return self.engine

    def __enter__(self) -> Executor:
        return self

    def __exit__(self, *exc: object) -> None:
        if exc[0] is not None:
            self.terminate()
        self.close()


def _worker_init() -> None:
    """Workers leave SIGINT / SIGTERM to the parent, which stops them."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


class ProcessExecutor(Executor):
    """Local worker processes (``fork`` where available, ``spawn`` elsewhere)."""

    engine = "processes"

    def __init__(self, workers: int) -> None:
        if not 1 <= workers <= 256:
            raise InvalidParameterError(f"workers={workers} is out of range; allowed: 1..256")
        from wallclimb.simulation import simulator  # noqa: F401 - imported once, inherited by forked workers

        self.workers = workers
        # fork: workers start with everything imported. Not after Ray ran in this process: its threads
        # and gRPC state do not survive a fork, so then (and where there is no fork) spawn.
        forkable = "fork" in multiprocessing.get_all_start_methods() and "ray" not in sys.modules
        method = "fork" if forkable else "spawn"
        self._forks = method == "fork"
        self._pool = ProcessPoolExecutor(
            max_workers=workers, mp_context=multiprocessing.get_context(method), initializer=_worker_init
        )

    def imap_unordered(self, specs: Sequence[RunSpec]) -> Iterator[tuple[int, dict[str, Any]]]:
        from concurrent.futures.process import BrokenProcessPool

        # The first submit forks every worker. The objects of this process are frozen over the fork
        # (gc.freeze), so that the workers' garbage collections never walk them: walking writes to each
        # object's header, which copies the shared page into the worker (copy-on-write).
        freeze = self._forks and bool(specs) and gc.get_freeze_count() == 0
        self._forks = self._forks and not specs
        pending: dict[Future[dict[str, Any]], int] = {}
        if freeze:
            gc.freeze()
        try:
            pending = {self._pool.submit(run_spec, s): i for i, s in enumerate(specs)}
        finally:
            if freeze:
                gc.unfreeze()  # this process collects as before
        while pending:
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done:
                i = pending.pop(fut)
                try:
                    res = fut.result()
                except BrokenProcessPool:
                    res = {"error": "worker process died (crashed or killed)"}
                yield i, res

    def terminate(self) -> None:
        procs = list((getattr(self._pool, "_processes", None) or {}).values())
        self._pool.shutdown(wait=False, cancel_futures=True)
        for p in procs:
            if p.is_alive():
                p.terminate()
        for p in procs:
            p.join(timeout=5)

    def close(self) -> None:
        self._pool.shutdown(wait=True)

    def describe(self) -> str:
        return f"{self.workers} process{'es' * (self.workers > 1)}"


def require(module: str, extra: str) -> Any:
    """Import an optional dependency or raise one clear line naming the extra that installs it."""
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError:
        raise WallclimbError(f"{module} is not installed; install it with: pip install 'wallclimb[{extra}]'") from None


def check_engine(address: str | None = None, ray: bool = False) -> None:
    """Bad ``--address`` / ``--ray`` input as one line before any work: Ray missing, no head there."""
    if address is not None and not address.strip():
        raise InvalidParameterError("--address: give 'auto' or HOST:PORT of a Ray cluster's head")
    if address is not None or ray:
        require("ray", "ray")
    if address is not None:
        from wallclimb.simulation.ray_executor import probe_address

        probe_address(address)


def make_executor(workers: int | None = None, address: str | None = None, ray: bool = False, jobs: int = 0) -> Executor:
    """The executor a command's options ask for.

    Args:
        workers: Local processes (or a local Ray instance's CPUs); default one per core.
        address: A Ray cluster (``auto`` or ``HOST:PORT``): run there.
        ray: Start a local Ray instance instead of a process pool.
        jobs: Number of runs in the first batch; a process pool gets no more workers than that.
    """
    from wallclimb.simulation.ray_executor import RayExecutor  # imports ray only when constructed

    if address is not None:
        if not address.strip():
            raise InvalidParameterError("--address: give 'auto' or HOST:PORT of a Ray cluster's head")
        return RayExecutor(address=address)
    n = workers or cpu_count()
    if ray:
        return RayExecutor(num_cpus=n)
    return ProcessExecutor(min(n, jobs) if jobs > 0 else n)
