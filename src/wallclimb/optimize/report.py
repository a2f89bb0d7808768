"""The files of ``wallclimb optimize``: ``best.toml``, ``controller.toml``, ``history.csv``, ``summary.json``,
``convergence.png``.

``best.toml`` is the best candidate's strategy file; ``controller.toml`` its controller file
(``wallclimb run --strategy best.toml --controller controller.toml`` runs the best candidate again,
bit for bit): a strategy file carries no controller tuning, and a file ``--controller`` loads puts the
optimised controller on every surface, where ``summary.json`` would only record it.

``history.csv`` has one row per evaluation: ``evaluation``, ``generation``, ``objective``, the summary
figures the objective uses (``climb_rate_mps``, ``height_gain_m``, ``fell``, ``diverged``,
``mean_torque_saturated_fraction``, ``grip_excess_bw``, ``topped_out``, ``grip_breaks``),
``error``, then every parameter by its key path. Every file is rewritten atomically after each
generation, so an interrupted or killed search leaves consistent files of everything evaluated so far.

``search.json`` is what ``wallclimb optimize --resume DIR`` goes on from (JSON, never a pickle): the
settings, the start strategy's text, every complete generation's scaled candidates and every
evaluation in full (objective, summary, strategy TOML). Python's JSON floats round-trip exactly, so
the resumed search tells CMA-ES exactly the scores the interrupted one did.
"""

from __future__ import annotations

import csv
import io
import json
from dataclasses import asdict
from pathlib import Path
from typing import Any

from wallclimb.errors import OutputDirectoryError
from wallclimb.optimize.cmaes import Evaluation, OptimizationResult, OptimizeSettings, SearchState
from wallclimb.outputs.atomic import atomic_path, write_text_atomic
from wallclimb.outputs.objective import ObjectiveWeights, grip_breaks, grip_excess_bw, mean_saturation

BEST_FILE = "best.toml"
CONTROLLER_FILE = "controller.toml"
HISTORY_FILE = "history.csv"
SUMMARY_FILE = "summary.json"
CONVERGENCE_FILE = "convergence.png"
SEARCH_FILE = "search.json"
SEARCH_FORMAT = 1
OPTIMIZE_OUTPUTS = (BEST_FILE, CONTROLLER_FILE, HISTORY_FILE, SUMMARY_FILE, CONVERGENCE_FILE, SEARCH_FILE)
FIGURE_COLUMNS = (
    "climb_rate_mps",
    "height_gain_m",
    "fell",
    "diverged",
    "mean_torque_saturated_fraction",
    "grip_excess_bw",
    "topped_out",
    "grip_breaks",
)


def history_csv(result: OptimizationResult) -> str:
    """The text of ``history.csv``."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["evaluation", "generation", "objective", *FIGURE_COLUMNS, "error", *result.space.names])
    for e in result.evaluations:
        s = e.summary
        figures: list[Any] = ["" for _ in FIGURE_COLUMNS]
        if s is not None:
            figures = [
                repr(s["climb_rate_mps"]),
                repr(s["height_gain_m"]),
                str(s["fell"]).lower(),
                str(s["diverged"]).lower(),
                repr(mean_saturation(s)),
                repr(grip_excess_bw(s)),
                str(s["topped_out"]).lower(),
                str(grip_breaks(s)),
            ]
        w.writerow([e.index, e.generation, repr(e.objective), *figures, e.error or "", *map(repr, e.values)])
    return buf.getvalue()


def summary_dict(
    result: OptimizationResult, settings: OptimizeSettings, engine: str, wall_time_s: float = 0.0
) -> dict[str, Any]:
    """The content of ``summary.json``."""
    best = result.best
    return {
        "wall_time_s": wall_time_s,
        "start_objective": result.start.objective,
        "reference_saturation": result.reference_saturation,
        "best_objective": best.objective,
        "evaluations": len(result.evaluations),
        "best_evaluation": best.index,
        "best_summary": best.summary,
        "start_summary": result.start.summary,
        "interrupted": result.interrupted,
        "objective_weights": settings.weights.as_dict(),
        "settings": {
            "strategy": settings.source,
            "budget": settings.budget,
            "duration_s": settings.duration_s,
            "params": list(settings.groups),
            "parameters": len(result.space),
            "seed": settings.seed,
            "sigma0": settings.sigma0,
            "height_m": settings.height_m,
            "mass_kg": settings.mass_kg,
            "timestep_s": settings.timestep_s,
            "wall_height_m": settings.wall_height_m,
            "control_rate_hz": settings.control_rate_hz,
            "route": settings.route,
            "wall_angle_deg": settings.wall_angle_deg,
            "controller": settings.controller,
            "executed_on": engine,
        },
    }


def write_results(
    out: Path, result: OptimizationResult, settings: OptimizeSettings, engine: str, wall_time_s: float = 0.0
) -> None:
    """``best.toml``, ``controller.toml``, ``history.csv`` and ``summary.json`` of everything evaluated so far."""
    if not result.evaluations:
        return
    write_text_atomic(out / BEST_FILE, result.best.strategy_toml)
    write_text_atomic(out / CONTROLLER_FILE, result.best.controller_toml)
    write_text_atomic(out / HISTORY_FILE, history_csv(result))
    text = json.dumps(summary_dict(result, settings, engine, wall_time_s), indent=2, sort_keys=True) + "\n"
    write_text_atomic(out / SUMMARY_FILE, text)


def write_search(out: Path, result: OptimizationResult, settings: OptimizeSettings, strategy_text: str) -> None:
    """``search.json``: everything ``--resume`` needs (written atomically, after ``history.csv``)."""
    state = {
        "format": SEARCH_FORMAT,
        "settings": asdict(settings),
        "strategy_text": strategy_text,
        "reference_saturation": result.reference_saturation,
        "asked": {str(g): xs for g, xs in sorted(result.asked.items())},
        "evaluations": [asdict(e) for e in result.evaluations],
    }
    write_text_atomic(out / SEARCH_FILE, json.dumps(state, sort_keys=True) + "\n")


def read_search(out: Path) -> tuple[OptimizeSettings, str, SearchState]:
    """Settings, start strategy text and state of the search saved in ``out`` (``--resume``).

    Raises:
        OutputDirectoryError: no saved search, or a damaged one.
    """
    path = Path(out) / SEARCH_FILE
    if not path.is_file():
        raise OutputDirectoryError(f"--resume {out}: no saved search there ({SEARCH_FILE}); start one with --out")
    try:
        raw = json.loads(path.read_text(encoding="utf-8"))
        if raw.get("format") != SEARCH_FORMAT:
            raise ValueError(f"unsupported format {raw.get('format')!r}")
        s = dict(raw["settings"])
        s["groups"] = tuple(s["groups"])
        s["weights"] = ObjectiveWeights(**s["weights"])
        settings = OptimizeSettings(**s)
        state = SearchState(
            asked={int(g): [[float(v) for v in x] for x in xs] for g, xs in raw["asked"].items()},
            evaluations=[Evaluation(**e) for e in raw["evaluations"]],
            reference_saturation=raw["reference_saturation"],
        )
        text = str(raw["strategy_text"])
    except (OSError, ValueError, TypeError, KeyError, AttributeError) as exc:
        raise OutputDirectoryError(f"--resume {out}: {SEARCH_FILE} is damaged ({exc}); start a new search") from None
    return settings, text, state


def plot_convergence(result: OptimizationResult, path: Path) -> Path:
    """``convergence.png``: every evaluation's objective and the best so far."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    idx = [e.index for e in result.evaluations]
    obj = [e.objective for e in result.evaluations]
    best, run = [], -float("inf")
    for v in obj:
        run = max(run, v)
        best.append(run)
    fig = Figure(figsize=(10, 6), dpi=100, layout="constrained")
    ax = fig.subplots()
    ax.plot(idx, obj, ".", color="C0", alpha=0.6, label="evaluation")
    ax.plot(idx, best, "-", color="C3", lw=2, label="best so far")
    ax.axhline(result.start.objective, color="0.5", ls="--", lw=1, label="start strategy")
    ax.set_xlabel("evaluation")
    ax.set_ylabel("objective (m/s)")
    ax.set_title(f"CMA-ES on {len(result.space)} parameters")
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right")
    with atomic_path(Path(path), ".png") as tmp:
        FigureCanvasAgg(fig).print_png(str(tmp))
    return Path(path)
