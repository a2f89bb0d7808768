"""``sweep.csv``, ``sweep.md``, ``sweep.json`` and the heatmap ``sweep.png`` of a grid of runs.

One row per (strategy, body) cell; the heatmap shows height gained (m) with strategies as rows and
bodies (height / mass) as columns, a fall marked "fell", a failed run "failed".
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from wallclimb.outputs.atomic import atomic_path, write_text_atomic

SWEEP_CSV = "sweep.csv"
SWEEP_MD = "sweep.md"
SWEEP_JSON = "sweep.json"
SWEEP_PLOT = "sweep.png"
SWEEP_OUTPUTS = (SWEEP_CSV, SWEEP_MD, SWEEP_JSON, SWEEP_PLOT)
CSV_COLUMNS = (
    "strategy",
    "height_m",
    "mass_kg",
    "status",
    "duration_s",
    "height_gain_m",
    "climb_rate_mps",
    "fell",
    "fall_time_s",
    "topped_out",
    "mean_torque_saturated_fraction",
    "grip_excess_bw",
    "objective",
    "node",
    "error",
)


@dataclass(frozen=True)
class SweepCell:
    """One run of the grid and its result."""

    strategy: str
    height_m: float
    mass_kg: float
    result: dict[str, Any]

    @property
    def body(self) -> str:
        """Column label, e.g. ``1.75 m / 70 kg``."""
        return f"{self.height_m:g} m / {self.mass_kg:g} kg"

    @property
    def summary(self) -> dict[str, Any] | None:
        """The run's summary, or ``None`` if it failed."""
        return self.result.get("summary")

    @property
    def status(self) -> str:
        """``ok``, ``fell``, ``topped out``, ``diverged``, ``interrupted`` or ``failed``."""
        s = self.summary
        if s is None:
            return "interrupted" if self.result.get("error") == "interrupted" else "failed"
        if s["diverged"]:
            return "diverged"
        if s["fell"]:
            return "fell"
        return "topped out" if s["topped_out"] else "ok"

    def row(self) -> dict[str, str]:
        """The CSV row (SI units; booleans ``true`` / ``false``; empty where unknown)."""
        from wallclimb.optimize.objective import grip_excess_bw, mean_saturation, objective

        s = self.summary
        row = {c: "" for c in CSV_COLUMNS}
        row.update(strategy=self.strategy, height_m=repr(self.height_m), mass_kg=repr(self.mass_kg), status=self.status)
        row["node"] = str(self.result.get("worker", {}).get("node") or self.result.get("worker", {}).get("host", ""))
        row["error"] = str(self.result.get("error") or "")
        if s is not None:
            row.update(
                duration_s=repr(s["duration_s"]),
                height_gain_m=repr(s["height_gain_m"]),
                climb_rate_mps=repr(s["climb_rate_mps"]),
                fell=str(s["fell"]).lower(),
                fall_time_s="" if s["fall_time_s"] is None else repr(s["fall_time_s"]),
                topped_out=str(s["topped_out"]).lower(),
                mean_torque_saturated_fraction=repr(mean_saturation(s)),
                grip_excess_bw=repr(grip_excess_bw(s)),
                objective=repr(objective(s)),
            )
        return row


def _bodies(cells: Sequence[SweepCell]) -> list[str]:
    return list(dict.fromkeys(c.body for c in cells))


def _strategies(cells: Sequence[SweepCell]) -> list[str]:
    return list(dict.fromkeys(c.strategy for c in cells))


def _cell_text(c: SweepCell) -> str:
    s = c.summary
    if s is None:
        return c.status
    text = f"{s['height_gain_m']:+.2f}"
    return text + (" fell" if s["fell"] else " (top)" if s["topped_out"] else "")


def sweep_markdown(cells: Sequence[SweepCell], settings: dict[str, Any]) -> str:
    """``sweep.md``: height gained (m), strategies by bodies, and the settings."""
    bodies = _bodies(cells)
    by = {(c.strategy, c.body): c for c in cells}
    lines = ["# wallclimb sweep", "", "Height gained (m) of the whole-body centre of mass.", ""]
    lines += ["| strategy | " + " | ".join(bodies) + " |", "|---" * (len(bodies) + 1) + "|"]
    for name in _strategies(cells):
        row = [_cell_text(by[(name, b)]) if (name, b) in by else "" for b in bodies]
        lines.append(f"| {name} | " + " | ".join(row) + " |")
    lines += ["", *(f"- {k}: {v}" for k, v in settings.items()), ""]
    return "\n".join(lines)


def plot_sweep(cells: Sequence[SweepCell], path: Path) -> Path:
    """``sweep.png``: a heatmap of height gained, strategy x body."""
    import numpy as np
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    bodies, names = _bodies(cells), _strategies(cells)
    grid = np.full((len(names), len(bodies)), np.nan)
    by = {(c.strategy, c.body): c for c in cells}
    for i, n in enumerate(names):
        for j, b in enumerate(bodies):
            c = by.get((n, b))
            if c is not None and c.summary is not None:
                grid[i, j] = c.summary["height_gain_m"]
    fig = Figure(figsize=(2.0 + 1.6 * len(bodies), 1.5 + 0.6 * len(names)), dpi=100, layout="constrained")
    ax = fig.subplots()
    finite = grid[np.isfinite(grid)]
    vmax = float(np.max(np.abs(finite))) if finite.size else 1.0
    im = ax.imshow(grid, cmap="RdYlGn", vmin=-vmax, vmax=vmax, aspect="auto")
    for i, n in enumerate(names):
        for j, b in enumerate(bodies):
            c = by.get((n, b))
            if c is not None:
                ax.text(j, i, _cell_text(c), ha="center", va="center", fontsize=9)
    ax.set_xticks(range(len(bodies)), bodies, rotation=20)
    ax.set_yticks(range(len(names)), names)
    ax.set_title("Height gained (m)")
    fig.colorbar(im, ax=ax, label="m")
    with atomic_path(Path(path), ".png") as tmp:
        FigureCanvasAgg(fig).print_png(str(tmp))
    return Path(path)


def write_sweep(out: Path, cells: Sequence[SweepCell], settings: dict[str, Any]) -> list[Path]:
    """Write the four sweep files; return their paths."""
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=CSV_COLUMNS, lineterminator="\n")
    w.writeheader()
    for c in cells:
        w.writerow(c.row())
    write_text_atomic(out / SWEEP_CSV, buf.getvalue())
    write_text_atomic(out / SWEEP_MD, sweep_markdown(cells, settings))
    runs = [{"strategy": c.strategy, "height_m": c.height_m, "mass_kg": c.mass_kg, **c.result} for c in cells]
    text = json.dumps({"settings": settings, "runs": runs}, indent=2, sort_keys=True, default=_json_default) + "\n"
    write_text_atomic(out / SWEEP_JSON, text)
    plot_sweep(cells, out / SWEEP_PLOT)
    return [out / n for n in SWEEP_OUTPUTS]


def _json_default(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return str(value)
