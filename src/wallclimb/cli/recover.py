"""``wallclimb recover DIR``: ``trajectory.npz`` and ``summary.json`` of a run that was killed in ``DIR``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any


def add_parser(sub: Any) -> None:
    """Register ``recover``."""
    p = sub.add_parser(
        "recover",
        help="rebuild the outputs of a run that was killed (kill -9, power cut)",
        description='Rebuild trajectory.npz and summary.json (marked "recovered": true) of a wallclimb run that '
        "was killed in DIR, from the recording it left there (.wallclimb-rec-*), up to its last complete block of "
        "1024 samples (10 s at the default 100 Hz). The recording is removed afterwards.",
    )
    p.add_argument("dir", type=Path, metavar="DIR", help="the --out directory of the killed run")
    p.add_argument("--plot", action="store_true", help="also draw climb.png from the recovered trajectory")
    p.set_defaults(handler=handle)


def handle(args: argparse.Namespace) -> int:
    """Recover, report what was kept."""
    from wallclimb.errors import OutputDirectoryError
    from wallclimb.outputs.lock import lock_output_dir
    from wallclimb.outputs.run_dir import is_ours
    from wallclimb.simulation.recovery import recover

    out: Path = args.dir
    if not out.is_dir():
        raise OutputDirectoryError(f"{out}: no such directory")
    if not is_ours(out):
        raise OutputDirectoryError(f"{out}: not a wallclimb output directory (no marker); nothing to recover")
    lock_output_dir(out)  # a run still writing there: refused, it is not killed
    done = recover(out)
    files = list(done.files)
    if args.plot:
        from wallclimb.outputs.report import plot_run

        files.append(plot_run(out / "trajectory.npz"))
    s = done.summary
    print(
        f"{s.get('strategy', '?')}: recovered {done.rows} samples, {s['duration_s']:.2f} s simulated "
        f"(height gained {s['height_gain_m']:.2f} m) from {done.folder.name}",
        file=sys.stdout,
    )
    for f in files:
        print(f"  wrote {f}", file=sys.stdout)
    return 0
