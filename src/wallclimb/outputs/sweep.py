"""``sweep.csv``, ``sweep.md``, ``sweep.json`` and the heatmap ``sweep.png`` of a grid of runs.

One CSV row per (strategy, body, route, wall angle) cell. The table and the heatmap show height
gained (m) with one row per strategy x route x wall angle (just the strategy on the free wall) and
one column per body (height / mass); a fall is marked "fell", reaching the top "(top)", a failed run
"failed". In the heatmap, rows of one route and angle are grouped and separated by a line.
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
    "route",
    "wall_angle_deg",
    "status",
    "duration_s",
    "height_gain_m",
    "climb_rate_mps",
    "fell",
    "fall_time_s",
    "topped_out",
    "grip_breaks",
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
    route: str | None = None
    """The route as given (``--routes`` item); ``None``: the free wall."""
    wall_angle_deg: float | None = None
    """The wall angle asked for; ``None``: the route's own (the run's summary has the angle used)."""

    @property
    def wall_angle_label(self) -> str:
        """The angle asked for, or else the one the run used, e.g. ``15``; empty when unknown."""
        if self.wall_angle_deg is not None:
            return f"{self.wall_angle_deg:g}"
        s = self.summary
        return f"{s['wall_angle_deg']:g}" if s is not None and "wall_angle_deg" in s else ""

    @property
    def place(self) -> tuple[str, str]:
        """(route label, angle label) of the table row; ``("", "")`` on the free wall."""
        if self.route is None:
            return "", ""
        label = Path(self.route).stem if self.route.endswith(".toml") else self.route
        return label, self.wall_angle_label

    @property
    def row_label(self) -> str:
        """Table / heatmap row, e.g. ``crosswise`` or ``crosswise · ladder · 15°``."""
        route, angle = self.place
        return " · ".join([self.strategy, *([route, f"{angle}°"] if route else [])])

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
        from wallclimb.outputs.objective import grip_excess_bw, mean_saturation, objective

        s = self.summary
        row = {c: "" for c in CSV_COLUMNS}
        row.update(strategy=self.strategy, height_m=repr(self.height_m), mass_kg=repr(self.mass_kg), status=self.status)
        row.update(route=self.route or "", wall_angle_deg=self.wall_angle_label)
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
                grip_breaks=str(sum(s["grip_breaks"].values())) if "grip_breaks" in s else "",
                mean_torque_saturated_fraction=repr(mean_saturation(s)),
                grip_excess_bw=repr(grip_excess_bw(s)),
                objective=repr(objective(s)),
            )
        return row


def _bodies(cells: Sequence[SweepCell]) -> list[str]:
    return list(dict.fromkeys(c.body for c in cells))


def _rows(cells: Sequence[SweepCell]) -> list[SweepCell]:
    """One cell per table row (strategy x route x angle), grouped by route and angle."""
    first: dict[str, SweepCell] = {}
    for c in cells:
        first.setdefault(c.row_label, c)
    places = list(dict.fromkeys(c.place for c in cells))
    return sorted(first.values(), key=lambda c: places.index(c.place))


def _cell_text(c: SweepCell) -> str:
    s = c.summary
    if s is None:
        return c.status
    text = f"{s['height_gain_m']:+.2f}"
    return text + (" fell" if s["fell"] else " (top)" if s["topped_out"] else "")


def sweep_markdown(cells: Sequence[SweepCell], settings: dict[str, Any]) -> str:
    """``sweep.md``: height gained (m), strategies by bodies, and the settings."""
    bodies = _bodies(cells)
    by = {(c.row_label, c.body): c for c in cells}
    routed = any(c.route is not None for c in cells)
    head = ["strategy", *(["route", "wall angle (deg)"] if routed else [])]
    lines = ["# wallclimb sweep", "", "Height gained (m) of the whole-body centre of mass.", ""]
    lines += ["| " + " | ".join([*head, *bodies]) + " |", "|---" * (len(head) + len(bodies)) + "|"]
    for r in _rows(cells):
        row = [_cell_text(by[(r.row_label, b)]) if (r.row_label, b) in by else "" for b in bodies]
        first = [r.strategy, *(r.place if routed else ())]
        lines.append("| " + " | ".join([*first, *row]) + " |")
    lines += ["", *(f"- {k}: {v}" for k, v in settings.items()), ""]
    return "\n".join(lines)


def plot_sweep(cells: Sequence[SweepCell], path: Path) -> Path:
    """``sweep.png``: a heatmap of height gained, (strategy x route x angle) x body."""
    import numpy as np
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    rows = _rows(cells)
    bodies, names = _bodies(cells), [r.row_label for r in rows]
    grid = np.full((len(names), len(bodies)), np.nan)
    by = {(c.row_label, c.body): c for c in cells}
    for i, n in enumerate(names):
        for j, b in enumerate(bodies):
            c = by.get((n, b))
            if c is not None and c.summary is not None:
                grid[i, j] = c.summary["height_gain_m"]
    wide = max((len(n) for n in names), default=0) > 14
    fig = Figure(figsize=(2.0 + 1.6 * len(bodies) + 1.2 * wide, 1.5 + 0.6 * len(names)), dpi=100, layout="constrained")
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
    for i in range(1, len(rows)):
        if rows[i].place != rows[i - 1].place:  # a new route / angle: a line between the groups
            ax.axhline(i - 0.5, color="black", linewidth=1.5)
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
    runs = [
        {
            "strategy": c.strategy,
            "height_m": c.height_m,
            "mass_kg": c.mass_kg,
            "route": c.route,
            "wall_angle_deg": c.wall_angle_deg,
            **c.result,
        }
        for c in cells
    ]
    text = json.dumps({"settings": settings, "runs": runs}, indent=2, sort_keys=True, default=_json_default) + "\n"
    write_text_atomic(out / SWEEP_JSON, text)
    plot_sweep(cells, out / SWEEP_PLOT)
    return [out / n for n in SWEEP_OUTPUTS]


def _json_default(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return str(value)
