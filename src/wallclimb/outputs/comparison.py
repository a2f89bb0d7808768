"""``compare.md`` and ``compare.csv``: one row per strategy from each run's summary (or its failure)."""

from __future__ import annotations

import csv
import io
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from wallclimb.model.skeleton import EFFECTORS
from wallclimb.outputs.atomic import write_text_atomic
from wallclimb.outputs.palette import EFFECTOR_SHORT

COMPARE_MD = "compare.md"
COMPARE_CSV = "compare.csv"
COMPARE_PLOT_FILE = "compare.png"
"""The comparison plot (drawn by :func:`wallclimb.outputs.plots.plot_compare`)."""

CSV_COLUMNS: tuple[str, ...] = (
    "strategy",
    "status",
    "duration_s",
    "height_gain_m",
    "max_height_gain_m",
    "climb_rate_mps",
    "swings",
    *(f"swings_{e}" for e in EFFECTORS),
    "give_ups",
    *(f"give_ups_{e}" for e in EFFECTORS),
    "fell",
    "fall_time_s",
    "topped_out",
    "peak_torque_nm",
    "peak_torque_joint",
    "peak_torque_fraction",
    "joints_at_limit",
    "effort",
    "work_per_potential",
    *(f"peak_grip_force_bw_{e}" for e in EFFECTORS),
    *(f"peak_grip_force_0p5s_bw_{e}" for e in EFFECTORS),
    "real_time_factor",
    "wall_time_s",
    "error",
)
"""Columns of ``compare.csv`` (SI units; booleans as ``true``/``false``; empty where unknown)."""


@dataclass(frozen=True)
class StrategyResult:
    """The outcome of one strategy's run: its summary, or why it has none."""

    strategy: str
    summary: dict[str, Any] | None = None
    error: str | None = None

    @property
    def status(self) -> str:
        """``ok``, ``fell``, ``topped out``, ``diverged``, ``interrupted`` or ``failed``."""
        s = self.summary
        if s is None:
            return "interrupted" if self.error == "interrupted" else "failed"
        if s.get("diverged"):
            return "diverged"
        if s.get("fell"):
            return "fell"
        if s.get("topped_out"):
            return "topped out"
        if s.get("interrupted"):
            return "interrupted"
        return "ok"

    def row(self) -> dict[str, Any]:
        """The CSV row (keys :data:`CSV_COLUMNS`)."""
        r: dict[str, Any] = dict.fromkeys(CSV_COLUMNS, "")
        r["strategy"] = self.strategy
        r["status"] = self.status
        r["error"] = self.error or ""
        s = self.summary
        if s is None:
            return r
        peak = s.get("peak_torque_nm", {}) or {}
        joint = max(peak, key=lambda j: peak[j]) if peak else ""
        swings, give_ups = s.get("swings", {}), s.get("give_ups", {})
        r.update(
            duration_s=s["duration_s"],
            height_gain_m=s["height_gain_m"],
            max_height_gain_m=s["max_height_gain_m"],
            climb_rate_mps=s["climb_rate_mps"],
            swings=sum(swings.values()),
            give_ups=sum(give_ups.values()),
            fell=_bool(s["fell"]),
            fall_time_s="" if s.get("fall_time_s") is None else s["fall_time_s"],
            topped_out=_bool(s["topped_out"]),
            peak_torque_nm=peak[joint] if joint else "",
            peak_torque_joint=joint,
            peak_torque_fraction=s.get("peak_torque_fraction", ""),
            joints_at_limit=s.get("joints_at_limit", ""),
            effort=s.get("effort", ""),
            work_per_potential="" if s.get("work_per_potential") is None else s["work_per_potential"],
            real_time_factor=s["real_time_factor"],
            wall_time_s=s["wall_time_s"],
        )
        for key in ("peak_grip_force_bw", "peak_grip_force_0p5s_bw"):
            for e, v in (s.get(key) or {}).items():
                r[f"{key}_{e}"] = v
        for e in EFFECTORS:
            r[f"swings_{e}"] = swings.get(e, "")
            r[f"give_ups_{e}"] = give_ups.get(e, "")
        return r


def _bool(x: object) -> str:
    return "true" if x else "false"


def compare_csv(results: Sequence[StrategyResult]) -> str:
    """Text of ``compare.csv``."""
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(CSV_COLUMNS), lineterminator="\n")
    w.writeheader()
    for r in results:
        w.writerow({k: (repr(v) if isinstance(v, float) else v) for k, v in r.row().items()})
    return buf.getvalue()


def _per_limb(counts: Mapping[str, int]) -> str:
    return "/".join(str(counts.get(e, "?")) for e in EFFECTORS)


def compare_markdown(results: Sequence[StrategyResult], settings: Mapping[str, Any], files: Sequence[str]) -> str:
    """Text of ``compare.md``: the settings, the table, and where each run's files are."""
    limbs = "/".join(EFFECTOR_SHORT[e] for e in EFFECTORS)
    lines = [
        "# Strategy comparison",
        "",
        ", ".join(f"{k} {v}" for k, v in settings.items()),
        "",
        f"| strategy | status | height gained (m) | climb rate (cm/s) | swings {limbs} | give-ups {limbs} "
        "| fell | peak torque (N·m) | peak torque / limit | real-time factor |",
        "|---|---|---:|---:|---:|---:|---|---:|---:|---:|",
    ]
    for res in results:
        s = res.summary
        if s is None:
            why = (res.error or "").replace("|", "/").replace("\n", " ")
            status = res.status if why in ("", res.status) else f"{res.status}: {why}"
            lines.append(f"| {res.strategy} | {status} | | | | | | | | |")
            continue
        r = res.row()
        sw, gu = s.get("swings", {}), s.get("give_ups", {})
        fell = (
            f"yes, at {s['fall_time_s']:.1f} s"
            if s["fell"] and s.get("fall_time_s") is not None
            else ("yes" if s["fell"] else "no")
        )
        peak = f"{r['peak_torque_nm']:.0f} ({r['peak_torque_joint']})" if r["peak_torque_joint"] else ""
        frac = s.get("peak_torque_fraction")
        lines.append(
            f"| {res.strategy} | {res.status} | {s['height_gain_m']:+.2f} | {s['climb_rate_mps'] * 100:.1f} "
            f"| {r['swings']} ({_per_limb(sw)}) | {r['give_ups']} ({_per_limb(gu)}) | {fell} | {peak} "
            f"| {'' if frac is None else f'{frac * 100:.0f} %'} | {s['real_time_factor']:.1f} |"
        )
    lines += ["", "Files:", ""]
    lines += [f"- {f}" for f in files]
    return "\n".join(lines) + "\n"


def write_comparison(
    out: Path, results: Sequence[StrategyResult], settings: Mapping[str, Any], files: Sequence[str]
) -> tuple[Path, Path]:
    """Write ``compare.md`` and ``compare.csv`` atomically into ``out``."""
    md, csv_path = Path(out) / COMPARE_MD, Path(out) / COMPARE_CSV
    write_text_atomic(csv_path, compare_csv(results))
    write_text_atomic(md, compare_markdown(results, settings, files))
    return md, csv_path
