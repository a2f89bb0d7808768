"""``compare.png`` (one line per run) with matplotlib; ``climb.png`` (re-exported) is drawn with Pillow.

Figures are drawn with matplotlib's object API on an Agg canvas: no pyplot, no global backend.
``climb.png``, which every ``wallclimb run`` writes, is drawn without matplotlib
(:mod:`wallclimb.outputs.climb_png`) so that a short run does not pay for importing it.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from wallclimb.outputs.atomic import atomic_path
from wallclimb.outputs.climb_png import CLIMB_SIZE_PX as CLIMB_SIZE_PX  # re-exported
from wallclimb.outputs.climb_png import PLOT_FILE as PLOT_FILE
from wallclimb.outputs.climb_png import _decimate
from wallclimb.outputs.climb_png import plot_climb as plot_climb
from wallclimb.outputs.comparison import COMPARE_PLOT_FILE as COMPARE_PLOT_FILE  # re-exported
from wallclimb.outputs.trajectory import Trajectory

DPI = 100
COMPARE_SIZE_PX = (1200, 700)
"""Width and height of ``compare.png``."""


def _save(fig: Figure, path: Path) -> None:
    FigureCanvasAgg(fig)
    with atomic_path(Path(path), suffix=".png") as tmp:
        # zlib level 1: a third of the default level's encoding time for a slightly larger file
        fig.savefig(tmp, format="png", dpi=DPI, pil_kwargs={"compress_level": 1})


def plot_compare(runs: Mapping[str, Trajectory], path: Path, failed: Mapping[str, str] | None = None) -> Path:
    """Write ``compare.png``: COM height against time, one line per strategy (falls marked x)."""
    w, h = COMPARE_SIZE_PX
    fig = Figure(figsize=(w / DPI, h / DPI), dpi=DPI, layout="constrained")
    ax = fig.subplots()
    colours = [f"C{i}" for i in range(10)]
    for i, (name, traj) in enumerate(runs.items()):
        t, z = _decimate(np.asarray(traj.time_s), traj.com_height_m)
        s = traj.summary
        label = f"{name} ({s.get('height_gain_m', z[-1] - z[0]):+.2f} m{', fell' if s.get('fell') else ''})"
        ax.plot(t, z, color=colours[i % 10], lw=1.6, label=label)
        if s.get("fell"):
            ax.plot(t[-1], z[-1], marker="x", ms=10, mew=2, color=colours[i % 10])
    for name, why in (failed or {}).items():
        ax.plot([], [], " ", label=f"{name}: failed ({why[:40]})")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("COM height (m)")
    ax.set_title("Whole-body COM height by strategy")
    ax.grid(alpha=0.3)
    if runs or failed:
        ax.legend(loc="upper left", fontsize=9)
    _save(fig, path)
    return Path(path)
