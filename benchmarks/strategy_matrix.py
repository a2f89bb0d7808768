"""Issue 3's acceptance runs: every strategy x three body sizes, 60 s each, as a markdown table.

Usage::

    .venv/bin/python benchmarks/strategy_matrix.py [--duration 60] [--jobs 2] [--save-json runs.json]
        [--baseline before.json] > docs/results.md

``--save-json`` keeps every run's ``summary.json`` content; ``--baseline`` reads such a file (from an
earlier version of the code) and prints its effort, work and grip figures beside the new ones.

Each run is ``wallclimb run --strategy S --duration 60 --no-video`` (the Python API, same code) on
the default wall (10 m: a run stops early when a hand grips near the top).
"""

from __future__ import annotations

import argparse
import json
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

from wallclimb.climbing.loader import load_strategy
from wallclimb.model.anthropometry import BodyDimensions
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation

ROOT = Path(__file__).resolve().parents[1]
STRATEGIES = (
    "crosswise",
    "frog",
    "three-to-one",
    "async-frog",
    "leg-waiting-frog",
    "all-at-once",
    str(ROOT / "examples" / "strategies" / "one-limb-at-a-time.toml"),
)
SIZES = ((1.75, 70.0), (1.55, 50.0), (1.95, 100.0))


def run_one(job: tuple[str, float, float, float]) -> dict[str, Any]:
    """One 60 s run; returns its summary."""
    strategy, height_m, mass_kg, duration_s = job
    config = SimulationConfig(
        strategy=load_strategy(strategy), duration_s=duration_s, body=BodyDimensions(height_m, mass_kg)
    )
    return ClimbSimulation(config).run()


def passes(s: dict[str, Any]) -> bool:
    """Issue 3's criteria for a paper strategy."""
    return bool(
        s["height_gain_m"] >= 3.0
        and not s["fell"]
        and s["max_reach_time_s"] <= 2.0
        and s["max_wall_penetration_m"] <= 0.02
        and s["max_torso_yaw_deg"] < 45
        and s["max_torso_roll_deg"] < 45
        and all(s["peak_torque_nm"][j] <= s["torque_limit_nm"][j] for j in s["peak_torque_nm"])
    )


def _most_saturated(s: dict[str, Any]) -> str:
    joint, fraction = max(s["torque_saturated_fraction"].items(), key=lambda kv: kv[1])
    return f"{joint} {100 * fraction:.1f} %"


def _grip(s: dict[str, Any], key: str, part: str) -> float:
    return max(v for k, v in s[key].items() if k.endswith(part))


def _human(s: dict[str, Any]) -> str:
    """Issue 13's goals: time at a limit, joints at a limit, grip forces (free wall)."""
    ok = (
        max(s["torque_saturated_fraction"].values()) <= 0.02
        and s["joints_at_limit"] <= 4
        and _grip(s, "peak_grip_force_bw", "hand") <= 1.2
        and _grip(s, "peak_grip_force_bw", "foot") <= 1.5
        and _grip(s, "peak_grip_force_0p5s_bw", "hand") <= 0.8
    )
    return "yes" if ok else "no"


def _wpp(s: dict[str, Any]) -> str:
    w = s.get("work_per_potential")
    return "-" if w is None else f"{w:.2f}"


def _effort_row(s: dict[str, Any]) -> list[str]:
    return [
        f"{s['effort']:.3f}",
        _wpp(s),
        str(s["joints_at_limit"]),
        _most_saturated(s),
        f"{_grip(s, 'peak_grip_force_bw', 'hand'):.2f}",
        f"{_grip(s, 'peak_grip_force_bw', 'foot'):.2f}",
        f"{_grip(s, 'peak_grip_force_0p5s_bw', 'hand'):.2f}",
    ]


def _print_effort(
    out: Any, jobs: list[tuple[str, float, float, float]], results: list[dict[str, Any]], baseline: list[dict[str, Any]]
) -> None:
    print("\n## Effort and grip forces\n", file=out)
    print(
        "*Effort*: time-averaged RMS over the 26 joints of torque / strength limit (every control tick). "
        "*Work / potential*: positive mechanical work of all joints over m g (height gained). *Joints at "
        "limit*: how many of the 26 joints reached their strength limit at some moment. *Grip* columns: the "
        "largest grip force of either hand / foot over the run's control ticks, and the hands' largest 0.5 s "
        "moving average, in body weights (`peak_grip_force_bw`, `peak_grip_force_0p5s_bw`; "
        "`simulation/grip_forces.py`). *Human*: issue 13's goals (at most 2 % of the run at a limit, at "
        "most 4 joints ever at a limit, hand <= 1.2, foot <= 1.5, hand 0.5 s <= 0.8 body weights).",
        file=out,
    )
    if baseline:
        print("Each cell: **after** (before this change's control, from `--baseline`).\n", file=out)
    else:
        print("", file=out)
    print(
        "| climber | strategy | effort | work / potential | joints at limit | most time at a limit "
        "| grip hand (bw) | grip foot (bw) | grip hand 0.5 s (bw) | human |",
        file=out,
    )
    print("|---|---|---|---|---|---|---|---|---|---|", file=out)
    for i, ((_, h, m, _), s) in enumerate(zip(jobs, results, strict=True)):
        cells = _effort_row(s)
        if baseline:
            cells = [f"**{a}** ({b})" for a, b in zip(cells, _effort_row(baseline[i]), strict=True)]
        print(f"| {h:g} m / {m:g} kg | {s['strategy']} | " + " | ".join(cells) + f" | {_human(s)} |", file=out)


def main(argv: list[str] | None = None) -> int:
    """Run the matrix and print the table."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--duration", type=float, default=60.0)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--save-json", type=Path, help="write every run's summary to this JSON file")
    parser.add_argument("--baseline", type=Path, help="a --save-json file of earlier code, shown beside")
    args = parser.parse_args(argv)
    jobs = [(s, h, m, args.duration) for h, m in SIZES for s in STRATEGIES]
    baseline: list[dict[str, Any]] = json.loads(args.baseline.read_text()) if args.baseline else []
    if baseline and len(baseline) != len(jobs):
        parser.error(f"--baseline {args.baseline} has {len(baseline)} runs, expected {len(jobs)}")
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        results = list(pool.map(run_one, jobs))
    if args.save_json:
        args.save_json.write_text(json.dumps(results, indent=1))
    out = sys.stdout
    print(f"# Climbing results ({args.duration:g} s runs)\n", file=out)
    extra = "".join(f" --{k} {v}" for k, v in (("save-json", args.save_json), ("baseline", args.baseline)) if v)
    print(
        "Measured with `.venv/bin/python benchmarks/strategy_matrix.py --duration "
        f"{args.duration:g}{extra} > docs/results.md` (same code as `wallclimb run --duration {args.duration:g} "
        "--no-video`; default 2 ms step, 10 m wall: a run that tops out stops early).\n",
        file=out,
    )
    print(
        "*Peak torque / limit* is the largest ratio over the 26 joints of the peak torque to the "
        "strength table (`model/skeleton.py`); torques are clamped there, so 1.00 means some joint "
        "used its full strength at some moment. *Most time at a limit* is the joint that spent the "
        "largest share of the run (sampled every 10 ms) at its strength limit.\n",
        file=out,
    )
    print(
        "| climber | strategy | height gained (m) | simulated (s) | fell | topped out | swings | give-ups "
        "| max reach (s) | max penetration (cm) | max torso yaw / roll (deg) | peak torque / limit "
        "| most time at a limit | passes issue 3 |",
        file=out,
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|", file=out)
    for (_, h, m, _), s in zip(jobs, results, strict=True):
        expected_fall = s["strategy"] == "all-at-once"
        verdict = (
            ("falls, as it should" if s["fell"] else "DOES NOT FALL")
            if expected_fall
            else ("yes" if passes(s) else "NO")
        )
        print(
            f"| {h:g} m / {m:g} kg | {s['strategy']} | {s['height_gain_m']:.2f} | {s['duration_s']:.1f} | "
            f"{'yes' if s['fell'] else 'no'} | {'yes' if s['topped_out'] else 'no'} | {sum(s['swings'].values())} | "
            f"{sum(s['give_ups'].values())} | {s['max_reach_time_s']:.2f} | {100 * s['max_wall_penetration_m']:.1f} | "
            f"{s['max_torso_yaw_deg']:.0f} / {s['max_torso_roll_deg']:.0f} | {s['peak_torque_fraction']:.2f} "
            f"| {_most_saturated(s)} | {verdict} |",
            file=out,
        )
    _print_effort(out, jobs, results, baseline)
    print(
        "\nRoutes of holds, grip strength and inclined walls (issue 10): [route-results.md](route-results.md), "
        "measured with `benchmarks/route_matrix.py`.",
        file=out,
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
