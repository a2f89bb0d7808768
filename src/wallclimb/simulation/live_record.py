"""What ``Record`` writes: a new folder with the run since the last reset, as ``wallclimb run`` would.

``trajectory.npz`` (the same format and metadata as a batch run, so ``wallclimb replay`` renders it),
``summary.json`` (the run's figures plus ``studio``: pushes and drags made, whether the strategy was
edited live), ``strategy.toml`` (the strategy the run started with) and ``edits.json`` (each live edit
since the reset: its simulated time, what changed, the value). ``climb.png`` is drawn afterwards, off the
physics thread, by the session's ``plot``.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

from wallclimb.climbing.writer import dump_strategy
from wallclimb.errors import InvalidParameterError
from wallclimb.outputs.atomic import write_text_atomic
from wallclimb.outputs.lock import output_lock
from wallclimb.simulation.recorder import TrajectoryRecorder
from wallclimb.simulation.simulator import ClimbSimulation

TRAJECTORY_FILE = "trajectory.npz"


def new_record_folder(out_dir: Path, strategy_name: str) -> Path:
    """A new, empty ``<out_dir>/<date>-<time>-<strategy>[-k]/`` (created with its parents)."""
    stamp = time.strftime("%Y%m%d-%H%M%S")
    safe = "".join(c if c.isalnum() or c in "-_" else "-" for c in strategy_name)[:40] or "climb"
    for k in range(1000):
        folder = out_dir / (f"{stamp}-{safe}" if k == 0 else f"{stamp}-{safe}-{k}")
        try:
            folder.mkdir(parents=True, exist_ok=False)
            return folder
        except FileExistsError:
            continue
        except OSError as exc:
            raise InvalidParameterError(f"{out_dir}: cannot create a record folder ({exc.strerror})") from None
    raise InvalidParameterError(f"{out_dir}: cannot create a new record folder")


def write_record(
    folder: Path,
    sim: ClimbSimulation,
    recorder: TrajectoryRecorder,
    studio: dict[str, Any],
    edits: list[dict[str, Any]] | None = None,
) -> Path:
    """Write the run recorded so far into ``folder``; return it. Every file is written atomically.

    ``edits`` (the live edits since the reset: simulated time, what, value) go into ``edits.json``.
    """
    summary = sim.summary()
    summary["studio"] = studio
    with output_lock(folder):  # one writer per folder, as for every --out
        write_text_atomic(folder / "summary.json", json.dumps(summary, indent=2, sort_keys=True) + "\n")
        recorder.save(folder / TRAJECTORY_FILE, sim.metadata(summary), sim._constants())
        write_text_atomic(folder / "strategy.toml", dump_strategy(sim.config.strategy))
        write_text_atomic(folder / "edits.json", json.dumps(edits or [], indent=2) + "\n")
    return folder
