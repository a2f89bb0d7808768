"""``wallclimb`` command line: ``run``, ``compare``, ``replay``, ``export``, ``model``, ``strategies``, ``routes``,
``bench``, ``studio``, ``view``, ``recover``.

Exit status: 0 success, 2 bad input (one line on stderr, no traceback), 3 the simulation diverged,
130 / 143 interrupted by SIGINT / SIGTERM (outputs up to that moment are written).
"""

from __future__ import annotations

import argparse
import contextlib
import gc
import os
import re
import signal
import sys
from collections.abc import Sequence
from typing import Any

from wallclimb.errors import WallclimbError

EXIT_OK = 0
EXIT_USAGE = 2
EXIT_DIVERGED = 3
EXIT_SIGINT = 130
EXIT_SIGTERM = 143


_NUMBER = r"(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|inf|nan"
# A negative number, or a comma-separated list starting with one ("--wall-angles -20,0,15").
_NEGATIVE_NUMBER = re.compile(rf"^-(?:{_NUMBER})(?:,\s*-?(?:{_NUMBER}))*,?$", re.IGNORECASE)


def one_line(message: object) -> str:
    """``message`` as a single line (newlines and other control characters escaped)."""
    text = str(message)
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


class _Parser(argparse.ArgumentParser):
    """argparse that reports errors as one line and exit status 2."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        # So that "--timestep -1e-3" reports "out of range" instead of "expected one argument".
        self._negative_number_matcher = _NEGATIVE_NUMBER

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(EXIT_USAGE, f"wallclimb: error: {one_line(message)}\n")


COMMANDS = ("run", "compare", "replay", "export", "model", "strategies", "routes", "bench", "optimize", "sweep",
            "studio", "view", "recover")  # fmt: skip
"""The subcommands; each is the module ``wallclimb.cli.<name>`` with an ``add_parser(sub)``."""


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The argument parser with every subcommand.

    With ``only`` (the command about to run), just that subcommand's module is imported and its
    options built; the others are bare stand-ins (named, so that a typo still lists them all), which
    spares a short ``wallclimb run`` importing and building the eleven other parsers.
    """
    import importlib

    parser = _Parser(prog="wallclimb", description="Physics-based vertical wall climbing on MuJoCo.")
    from wallclimb import __version__

    parser.add_argument("--version", action="version", version=f"wallclimb {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for name in COMMANDS:
        if only is None or name == only:
            importlib.import_module(f"wallclimb.cli.{name}").add_parser(sub)
        else:
            sub.add_parser(name, add_help=False)
    return parser


BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "GOTO_NUM_THREADS", "OMP_NUM_THREADS")
"""Environment variables OpenBLAS reads, once, when NumPy loads it."""


def _prepare_process(argv: Sequence[str]) -> None:
    """Before NumPy is imported by the command itself: one BLAS thread; for ``run``, no garbage collection yet.

    NumPy's OpenBLAS starts a thread per core when it loads (about 50 ms of this 2-core machine's
    start-up) for matrices that, in wallclimb, have at most a few dozen rows, where BLAS threads only
    cost: the command runs BLAS on one thread unless the user chose a number (the choice is inherited
    by the command's child processes, whose BLAS is just as small). For ``wallclimb run`` the
    cyclic garbage collector is paused while the modules load and the scene is built (thousands of
    long-lived objects, no garbage); :func:`resume_gc` freezes what is there and starts it again
    before the climb.
    """
    global _gc_paused
    if not any(os.environ.get(name) for name in BLAS_THREAD_VARIABLES):
        os.environ["OPENBLAS_NUM_THREADS"] = "1"
    if argv[:1] == ["run"] and gc.isenabled():
        gc.disable()
        _gc_paused = True


_gc_paused = False
"""Whether :func:`_prepare_process` paused the garbage collector of this process."""


def resume_gc() -> None:
    """Start the garbage collector again if the command paused it, with what exists so far frozen.

    Called once the set-up is done (before a simulation's loop): the objects made while loading stay
    out of every later collection (``gc.freeze``), so that collections during a climb are short.
    """
    global _gc_paused
    if _gc_paused:
        gc.freeze()
        gc.enable()
        _gc_paused = False


def _prepare_run(argv: Sequence[str], whole_process: bool) -> None:
    """Before anything heavy is imported: ``wallclimb run --no-video`` loads MuJoCo without OpenGL.

    Only in a process that is the command itself (``argv`` from the command line), which renders
    nothing (:func:`wallclimb.outputs.gl.import_mujoco_without_gl`).
    """
    if whole_process and argv[:1] == ["run"] and "--no-video" in argv:
        from wallclimb.outputs.gl import import_mujoco_without_gl

        import_mujoco_without_gl()


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit status."""
    words = list(sys.argv[1:] if argv is None else argv)
    if argv is None:
        _prepare_process(words)
    _prepare_run(words, whole_process=argv is None)
    try:
        code = _main(words)
    finally:
        resume_gc()  # a command that did not resume it (an error, or no simulation loop)
    if argv is None and words[:1] == ["run"]:
        # `wallclimb run` is done and every file is written and closed: skip the interpreter's
        # teardown of NumPy and MuJoCo (several hundredths of a second of a short run).
        for stream in (sys.stdout, sys.stderr):
            with contextlib.suppress(BrokenPipeError, OSError, ValueError):  # a closed pipe: nothing more to say
                stream.flush()
        os._exit(code)
    return code


def _main(argv: Sequence[str]) -> int:
    parser = build_parser(argv[0] if argv and argv[0] in COMMANDS else None)
    args = parser.parse_args(argv)
    from wallclimb.outputs.lock import release_output_locks

    try:
        return int(args.handler(args))
    except WallclimbError as exc:
        print(f"wallclimb: error: {one_line(exc)}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt as exc:
        signum = getattr(exc, "signum", signal.SIGINT)
        print(f"wallclimb: interrupted by {signal.Signals(signum).name}", file=sys.stderr)
        return 128 + int(signum)
    except BrokenPipeError:
        return EXIT_OK
    finally:
        release_output_locks()  # the output directories this command held (in-process callers run again)


if __name__ == "__main__":
    sys.exit(main())
