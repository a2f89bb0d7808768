"""``wallclimb view``: the live climbing session in MuJoCo's desktop viewer."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from wallclimb.cli.live import add_live_options, save_on_exit, session_from
from wallclimb.signals import StopEvent


def add_parser(sub: Any) -> None:
    """Register ``view``."""
    from wallclimb.studio.keys import KEYS

    keys = "; ".join(f"{k}: {v}" for k, v in KEYS)
    p = sub.add_parser(
        "view",
        help="watch the climb live in MuJoCo's desktop viewer (needs a display)",
        description=f"Open the live climbing session in MuJoCo's own viewer. Keys: {keys}.",
    )
    add_live_options(p)
    p.set_defaults(handler=handle)


def handle(args: argparse.Namespace) -> int:
    """Show the climb until the window closes (exit 0) or a signal comes (exit 130 / 143)."""
    from wallclimb.studio.desktop import DesktopView, require_display

    require_display()
    with StopEvent() as stop:
        session = session_from(args)
        try:
            DesktopView(session).run(stop=stop.event.is_set)
            if stop.signum is not None:
                print(save_on_exit(session), file=sys.stderr)
        finally:
            session.close()
    return stop.exit_code or 0
