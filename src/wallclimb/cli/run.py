"""``wallclimb run``: simulate one strategy and write its outputs."""

from __future__ import annotations

import argparse
import json
import signal
import sys
from pathlib import Path
from types import FrameType
from typing import TYPE_CHECKING, Any

from wallclimb.cli.export import add_export_option
from wallclimb.cli.options import (
    add_climb_wall_height_option,
    add_force_option,
    add_grip_distribution_option,
    add_grip_limits_option,
    add_route_options,
    add_sim_options,
    climb_wall_height_m,
    control_rate_type,
)
from wallclimb.cli.video_options import add_video_options, video_options_from
from wallclimb.climbing.loader import load_strategy
from wallclimb.model.anthropometry import BodyDimensions
from wallclimb.model.mjcf import WallSpec
from wallclimb.outputs.atomic import write_text_atomic
from wallclimb.outputs.run_dir import prepare_output_dir
from wallclimb.routes import load_route
from wallclimb.signals import SignalHandlers
from wallclimb.simulation.config import DEFAULT_CONTROL_RATE_HZ, SimulationConfig

if TYPE_CHECKING:  # mujoco and the simulator load in handle(), so that `wallclimb --help` stays quick
    from wallclimb.simulation.simulator import ClimbSimulation

DEFAULT_STRATEGY = "crosswise"


def add_parser(sub: Any) -> None:
    """Register ``run``."""
    p = sub.add_parser("run", help="simulate one climbing strategy", description="Simulate one climbing strategy.")
    p.add_argument(
        "--strategy",
        default=DEFAULT_STRATEGY,
        metavar="NAME|FILE",
        help=f"built-in strategy name or a .toml file (default {DEFAULT_STRATEGY})",
    )
    add_sim_options(p)
    add_route_options(p)
    add_grip_limits_option(p)
    add_grip_distribution_option(p)
    p.add_argument("--out", type=Path, required=True, metavar="DIR", help="output directory")
    p.add_argument("--no-video", action="store_true", help="skip climb.mp4")
    add_video_options(p, speed=True)
    add_export_option(p)
    add_climb_wall_height_option(p)
    p.add_argument(
        "--control-rate-hz",
        type=control_rate_type,
        default=DEFAULT_CONTROL_RATE_HZ,
        metavar="HZ",
        help="rate of state machines, strategy and feed-forward torques (default %(default)g Hz, at most "
        "one tick per physics step; PD runs every step)",
    )
    add_force_option(p)
    p.set_defaults(handler=handle)


def build_config(args: argparse.Namespace) -> tuple[SimulationConfig, str]:
    """Config and strategy source text from parsed arguments (raises WallclimbError on bad input)."""
    strategy = load_strategy(args.strategy)
    route = load_route(args.route) if getattr(args, "route", None) is not None else None
    height = climb_wall_height_m(args, route)
    config = SimulationConfig(
        strategy=strategy,
        duration_s=args.duration,
        timestep_s=args.timestep,
        body=BodyDimensions(args.height_m, args.mass_kg),
        wall=WallSpec(height_m=height),
        control_rate_hz=args.control_rate_hz,
        route=route,
        wall_angle_deg=getattr(args, "wall_angle_deg", None),
        grip_limits=bool(getattr(args, "grip_limits", False)),
        grip_distribution=getattr(args, "grip_distribution", None),
        controller=getattr(args, "controller", "default"),
    )
    return config, str(args.strategy)


class Interrupted(KeyboardInterrupt):
    """Raised by :class:`SignalStop` when a signal must abort what is running now."""

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


class SignalStop(SignalHandlers):
    """Context manager: SIGINT / SIGTERM stop the run cleanly; remembers which signal came.

    While a simulation is attached (:attr:`sim`), the first signal asks it to stop after the current
    control tick, so that the outputs up to that moment are written; a second signal raises
    :class:`Interrupted`. A signal before a simulation is attached is remembered and stops it as soon
    as it is attached. Once :meth:`detach` is called (the simulation is over, its outputs written, and
    only derived files such as the plot and video remain), the first signal is remembered, so that a
    cooperative writer can stop (``cancel=lambda: stop.signum is not None``), and if that has not
    ended the command within ``grace_s`` seconds, :class:`Interrupted` is raised (via ``SIGALRM``).
    """

    def __init__(self, sim: ClimbSimulation | None = None, grace_s: float = 1.0) -> None:
        super().__init__()
        self.sim = sim
        self.grace_s = grace_s
        self._detached = False

    def _handle(self, signum: int, frame: FrameType | None) -> None:
        if self.signum is not None:  # a second signal: stop now
            raise Interrupted(signum)
        self.signum = signum
        if self.sim is not None:
            self.sim.request_stop("interrupted")
        elif self._detached:
            signal.setitimer(signal.ITIMER_REAL, self.grace_s)

    def _deadline(self, signum: int, frame: FrameType | None) -> None:
        raise Interrupted(self.signum or signal.SIGINT)

    def attach(self, sim: ClimbSimulation) -> None:
        """Route signals to ``sim`` (stopping it at once if a signal already came)."""
        self.sim = sim
        if self.signum is not None:
            sim.request_stop("interrupted")

    def detach(self) -> None:
        """The simulation is over: a signal from now on gives the derived files ``grace_s`` to stop."""
        self.sim = None
        self._detached = True

    def _handlers(self) -> dict[int, Any]:
        return {**super()._handlers(), signal.SIGALRM: self._deadline}

    def __exit__(self, *exc: object) -> None:
        signal.setitimer(signal.ITIMER_REAL, 0)
        super().__exit__(*exc)


class MujocoWarnings:
    """Context manager: collect MuJoCo's warnings instead of printing them and writing ``MUJOCO_LOG.TXT``.

    MuJoCo's default warning handler prints to the terminal and appends to ``MUJOCO_LOG.TXT`` in the
    current directory, a file wallclimb did not ask for; the CLI reports the warnings itself, one line
    each, after the run.
    """

    def __init__(self, keep: int = 20) -> None:
        self.messages: list[str] = []
        self.count = 0
        self._keep = keep
        self._old: Any = None

    def _handle(self, message: str) -> None:
        self.count += 1
        if len(self.messages) < self._keep:
            self.messages.append(" ".join(str(message).split()))

    def __enter__(self) -> MujocoWarnings:
        import mujoco

        self._old = mujoco.get_mju_user_warning()
        mujoco.set_mju_user_warning(self._handle)
        return self

    def __exit__(self, *exc: object) -> None:
        import mujoco

        mujoco.set_mju_user_warning(self._old)

    def distinct(self) -> list[str]:
        """The collected messages without repeats, in order."""
        return list(dict.fromkeys(self.messages))


def __getattr__(name: str) -> Any:
    """``ClimbSimulation`` is loaded on first use (it imports MuJoCo), so that building the parser is quick."""
    if name == "ClimbSimulation":
        return _simulation_class()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _simulation_class() -> type[ClimbSimulation]:
    substitute = globals().get("ClimbSimulation")  # set by tests that substitute the simulation
    if substitute is not None:
        return substitute
    from wallclimb.simulation.simulator import ClimbSimulation

    return ClimbSimulation


def write_summary(out: Path, summary: dict[str, Any]) -> None:
    """``summary.json`` (atomically): the first file of a run, written before ``trajectory.npz``."""
    write_text_atomic(out / "summary.json", json.dumps(summary, indent=2, sort_keys=True) + "\n")


def handle(args: argparse.Namespace) -> int:
    """Run the simulation and write ``summary.json``, ``trajectory.npz``, ``climb.png``, ``climb.mp4``.

    ``summary.json`` then ``trajectory.npz`` are written first (also after a signal or a divergence),
    then the derived files; every file is written atomically. A write error (a full disk) is one
    line and exit status 2; the files written before it are complete, the one that failed is absent.
    """
    from wallclimb.cli.main import EXIT_DIVERGED, resume_gc
    from wallclimb.outputs.export import RUN_EXPORT_FILES, write_run_exports
    from wallclimb.outputs.progress import make_progress
    from wallclimb.outputs.report import print_report, write_run_artifacts
    from wallclimb.outputs.run_dir import RUN_OUTPUTS

    simulation_class = _simulation_class()
    with SignalStop() as stop, MujocoWarnings() as warnings:
        config, source = build_config(args)
        sim = simulation_class(config, strategy_source=source)  # refuses a route it cannot climb, before --out
        out = prepare_output_dir(args.out, force=args.force, outputs=(*RUN_OUTPUTS, *RUN_EXPORT_FILES))
        progress = make_progress(sys.stderr, config.duration_s)
        resume_gc()  # the set-up is done: what it made is frozen, the climb collects as usual
        stop.attach(sim)
        summary = sim.run(out_dir=out, progress=progress.update, on_summary=lambda s: write_summary(out, s))
        progress.close()
        stop.detach()
        files = write_run_artifacts(
            sim,
            summary,
            out,
            video=not args.no_video and stop.signum is None,
            video_options=video_options_from(args),
            cancel=lambda: stop.signum is not None,  # a signal while rendering: drop the video, keep the rest
        )
        files += write_run_exports(out, args.export if stop.signum is None else ())
    files.insert(0, out / "summary.json")
    print_report(summary, files, sys.stdout)
    for message in warnings.distinct()[:5]:
        print(f"wallclimb: warning: MuJoCo: {message}", file=sys.stderr)
    if stop.exit_code is not None:
        name = signal.Signals(stop.signum).name if stop.signum else "signal"
        print(
            f"wallclimb: interrupted by {name} at t={summary['duration_s']:.3f} s; outputs up to then are in {out}",
            file=sys.stderr,
        )
        return stop.exit_code
    if summary["diverged"]:
        print(
            f"wallclimb: error: the simulation diverged at t={summary['duration_s']:.3f} s; "
            f"outputs up to then are in {out}",
            file=sys.stderr,
        )
        return EXIT_DIVERGED
    return 0
