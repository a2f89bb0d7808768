"""``wallclimb studio``: the live climbing studio in the browser (viser)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from wallclimb.cli.live import add_live_options, save_on_exit, session_from
from wallclimb.signals import StopEvent


def _port_type(text: str) -> int:
    try:
        port = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number, got {text!r}") from None
    if not 1 <= port <= 65535:
        raise argparse.ArgumentTypeError(f"{text} is out of range; allowed: 1 to 65535")
    return port


def add_parser(sub: Any) -> None:
    """Register ``studio``."""
    p = sub.add_parser(
        "studio",
        help="edit a strategy and watch the climb live in the browser",
        description=(
            "Serve a live climbing session in the browser: the figure climbs in real time on the server; "
            "the panel edits timings, rule delays and desired poses live (numbers apply on Enter or on "
            "leaving the field), pushes the climber (or drag a body with the mouse), steps by a tick, 10 ms "
            "or 100 ms, rewinds with the Time slider to any moment since the last reset and climbs on from "
            "there as a new branch, saves the strategy and records the run, and sets a route: with Edit "
            "holds on, a click on the wall adds a hold (or selects one), a drag moves it, Save route writes "
            "the route file into --routes-dir, Reset climbs it. Keys: Space pause/resume, R reset, 1/2/3 step. "
            "Ctrl-C records the run since the last reset, then stops (exit 130)."
        ),
    )
    add_live_options(p)
    p.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1: this machine only)")
    p.add_argument("--port", type=_port_type, default=8080, help="port (default 8080; a busy port is an error)")
    p.add_argument(
        "--routes-dir",
        type=Path,
        default=Path("routes"),
        metavar="DIR",
        help="folder where Save route writes the routes set in the browser (default ./routes, created when "
        "needed); climb a saved one again with --route DIR/NAME.toml",
    )
    p.set_defaults(handler=handle)


def handle(args: argparse.Namespace) -> int:
    """Serve until Ctrl-C / SIGTERM."""
    from wallclimb.errors import InvalidParameterError
    from wallclimb.studio.web import Studio, check_port_free

    if args.routes_dir.exists() and not args.routes_dir.is_dir():
        raise InvalidParameterError(f"--routes-dir {args.routes_dir}: not a folder; give a folder for the route files")
    check_port_free(args.host, args.port)
    with StopEvent() as stop:
        session = session_from(args)
        session.routes_dir = args.routes_dir
        try:
            studio = Studio(session, host=args.host, port=args.port)
            studio.start()
            print(f"wallclimb studio: {studio.url}  ({session.strategy.name}; Ctrl-C to stop)", flush=True)
            while not stop.event.wait(0.5):
                pass
            studio.stop()
            print(save_on_exit(session), file=sys.stderr)
        finally:
            session.close()
    return stop.exit_code or 0  # the loop above ends only on a signal
