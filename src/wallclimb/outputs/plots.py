"""``climb.png`` (COM height over a per-effector state timeline) and ``compare.png`` (one line per run).

Figures are drawn with matplotlib's object API on an Agg canvas: no pyplot, no global backend.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from wallclimb.climbing.states import EndEffectorState
from wallclimb.outputs.atomic import atomic_path
from wallclimb.outputs.comparison import COMPARE_PLOT_FILE as COMPARE_PLOT_FILE  # re-exported
from wallclimb.outputs.palette import EFFECTOR_SHORT, state_label, state_rgb
from wallclimb.outputs.timeline import grips, state_runs
from wallclimb.outputs.trajectory import Trajectory

PLOT_FILE = "climb.png"
DPI = 100
CLIMB_SIZE_PX = (1200, 750)
"""Width and height of ``climb.png``."""
COMPARE_SIZE_PX = (1200, 700)
"""Width and height of ``compare.png``."""
_MAX_LINE_POINTS = 20000


def _decimate(t: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """At most about ``_MAX_LINE_POINTS`` points, keeping each stride's extremes (no lost peaks)."""
    n = len(t)
    if n <= _MAX_LINE_POINTS:
        return np.asarray(t), np.asarray(y)
    stride = int(np.ceil(n / (_MAX_LINE_POINTS / 2)))
    m = (n // stride) * stride
    yb = np.asarray(y[:m]).reshape(-1, stride)
    tb = np.asarray(t[:m]).reshape(-1, stride)
    lo, hi = yb.argmin(axis=1), yb.argmax(axis=1)
    first, second = np.minimum(lo, hi), np.maximum(lo, hi)
    r = np.arange(len(yb))
    tt = np.stack([tb[r, first], tb[r, second]], axis=1).ravel()
    yy = np.stack([yb[r, first], yb[r, second]], axis=1).ravel()
    return np.append(tt, t[-1]), np.append(yy, y[-1])


def _save(fig: Figure, path: Path) -> None:
    FigureCanvasAgg(fig)
    with atomic_path(Path(path), suffix=".png") as tmp:
        # zlib level 1: a third of the default level's encoding time for a slightly larger file
        fig.savefig(tmp, format="png", dpi=DPI, pil_kwargs={"compress_level": 1})


def plot_climb(traj: Trajectory, path: Path) -> Path:
    """Write ``climb.png``: COM height against time above one state strip per effector, grips marked."""
    summary = traj.summary
    w, h = CLIMB_SIZE_PX
    # Fixed margins rather than layout="constrained": the same look for this fixed size and fixed
    # labels, without the layout solver (a third of the plot's cost, which a short run feels).
    fig = Figure(figsize=(w / DPI, h / DPI), dpi=DPI)
    fig.subplots_adjust(left=0.048, right=0.99, top=0.967, bottom=0.105, hspace=0.05)
    ax, gantt = fig.subplots(2, 1, sharex=True, height_ratios=[3, 2])
    t, z = _decimate(np.asarray(traj.time_s), traj.com_height_m)
    ax.plot(t, z, color="#1f3b73", lw=1.6, label="whole-body COM")
    start = summary.get("start_com_height_m", float(traj.com_height_m[0]))
    ax.axhline(start, color="0.6", lw=0.8, ls="--", label="start")
    if summary.get("fell") and summary.get("fall_time_s") is not None:
        ax.axvline(summary["fall_time_s"], color="#c0392b", lw=1.2, label="fall detected")
    ax.set_ylabel("COM height (m)")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", fontsize=9)
    gain = summary.get("height_gain_m", float(traj.com_height_m[-1] - traj.com_height_m[0]))
    rate = summary.get("climb_rate_mps", gain / traj.duration_s if traj.duration_s > 0 else 0.0)
    ax.set_title(f"{traj.strategy}: height gained {gain:+.2f} m in {traj.duration_s:.1f} s ({rate * 100:.1f} cm/s)")

    k = len(traj.effector_names)
    for e in range(k):
        y = k - 1 - e
        by_state: dict[int, list[tuple[float, float]]] = {}
        for run in state_runs(traj, e):
            by_state.setdefault(run.state, []).append((run.start_s, max(run.end_s - run.start_s, 1e-6)))
        for code, spans in by_state.items():
            gantt.broken_barh(spans, (y - 0.4, 0.8), facecolors=state_rgb(code), edgecolor="none")
    taken = [g for g in grips(traj) if g.time_s > traj.start_s]  # the start grips are not "taken"
    if taken:
        gt = np.array([g.time_s for g in taken])
        gy = np.array([k - 1 - g.effector for g in taken])
        gantt.scatter(gt, gy + 0.42, marker="v", s=28, color="black", zorder=3, label="grip taken")
    gantt.set_yticks(range(k))
    gantt.set_yticklabels([EFFECTOR_SHORT.get(n, n) for n in reversed(traj.effector_names)])
    gantt.set_ylim(-0.6, k - 0.1)
    gantt.set_xlabel("time (s)")
    gantt.set_xlim(traj.start_s, max(traj.end_s, traj.start_s + 1e-3))
    handles = [Patch(color=state_rgb(s), label=state_label(s)) for s in EndEffectorState]
    if taken:
        handles.append(gantt.collections[-1])
    fig.legend(handles=handles, loc="lower center", bbox_to_anchor=(0.5, 0.005), ncol=len(handles), fontsize=9)
    _save(fig, path)
    return Path(path)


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
