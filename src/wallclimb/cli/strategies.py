"""``wallclimb strategies``: list the built-in strategies."""

from __future__ import annotations

import argparse
from typing import Any

from wallclimb.climbing.loader import builtin_names, load_strategy


def add_parser(sub: Any) -> None:
    """Register ``strategies``."""
    p = sub.add_parser("strategies", help="list built-in strategies", description="List the built-in strategies.")
    p.add_argument("--show", metavar="NAME", help="print one strategy's TOML")
    p.set_defaults(handler=handle)


def names_set() -> set[str]:
    """The built-in strategy names as a set."""
    return set(builtin_names())


def handle(args: argparse.Namespace) -> int:
    """One line per strategy, or one file's text."""
    from pathlib import Path

    from wallclimb.climbing.loader import builtin_text, read_strategy_text

    if args.show:
        load_strategy(args.show)  # validates the name or file (suggests the nearest name)
        text = builtin_text(args.show) if args.show in names_set() else read_strategy_text(Path(args.show))
        print(text, end="" if text.endswith("\n") else "\n")
        return 0
    names = builtin_names()
    width = max(map(len, names))
    for name in names:
        print(f"{name:<{width}}  {load_strategy(name).description}")
    return 0
