"""The strategies' acceptance runs: every strategy x three body sizes, 60 s each, as a markdown page.

Usage::

    .venv/bin/python benchmarks/strategy_matrix.py [--duration 60] [--jobs 2] [--save-json runs.json]
        [--baseline other.json --baseline-label LABEL] [--controller default] > docs/results.md

``--save-json`` keeps every run's ``summary.json`` content; ``--baseline`` reads such a file (from
another version of the code or another controller) and prints its climb rate, effort, work and grip
figures beside the new ones, under ``--baseline-label``. ``--controller`` runs every climb with that
controller configuration (a preset or a controller file; ``control/config.py``).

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


def run_one(job: tuple[str, float, float, float, str]) -> dict[str, Any]:
    """One 60 s run; returns its summary."""
    strategy, height_m, mass_kg, duration_s, controller = job
    config = SimulationConfig(
        strategy=load_strategy(strategy),
        duration_s=duration_s,
        body=BodyDimensions(height_m, mass_kg),
        controller=controller,
    )
    return ClimbSimulation(config).run()


def passes(s: dict[str, Any]) -> bool:
    """The climbing criteria of a paper strategy: at least 3 m, no fall, every reach within 2 s, at most
    2 cm into the wall, the torso's yaw and roll under 45 degrees, no torque over its strength."""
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
    """The effort goals (docs/effort.md): time at a limit, joints at a limit, grip forces (free wall)."""
    ok = (
        max(s["torque_saturated_fraction"].values()) <= 0.02
        and s["joints_at_limit"] <= 4
        and _grip(s, "peak_grip_force_bw", "hand") <= 1.2
        and _grip(s, "peak_grip_force_bw", "foot") <= 1.5
        and _grip(s, "peak_grip_force_0p5s_bw", "hand") <= 0.8
    )
    return "yes" if ok else "no"


def _rate(s: dict[str, Any], base: dict[str, Any] | None) -> str:
    text = f"{100 * s['climb_rate_mps']:.2f}"
    return text if base is None else f"{text} ({100 * base['climb_rate_mps']:.2f})"


FLOORS = {
    "three-to-one": "it hangs on its right hand alone by its definition (the other three limbs swing "
    "together): one body weight on the paper's point grip, 0.27-0.34 m in front of the shoulder, asks "
    "about twice the shoulder's flexion strength by statics (within strength only for a shoulder at "
    "most 0.13-0.16 m from the wall), so the right shoulder is at its limit for a sixth of the run and "
    "the hand carries up to two body weights",
    "leg-waiting-frog": "its legs wait 0.8 s in Holding and let go before they have pushed the body up: "
    "on both hands alone the arms pull it up a long stroke (a hand that enters Moving more than a right angle "
    "from its holding pose, which no hang setting holds back), and the load lies across the hand, whose point "
    "grip's 0.16 m lever from the wrist's axis asks 2.6-2.8x the wrist's strength: the wrists are at "
    "their limit for a sixth of the run",
}
"""Why the two strategies exempt from the effort goals cannot meet them (docs/effort.md, benchmarks/hang_floor.py)."""


def _print_floors(out: Any, jobs: list[tuple[str, float, float, float, str]], results: list[dict[str, Any]]) -> None:
    print("\n## The floors of three-to-one and leg-waiting-frog\n", file=out)
    print(
        "Both keep the paper's point hand grip and the paper's definitions of the strategies, and the effort "
        "goals are out of their reach on this model; with no setting of their own they climb at the rates "
        "above and meet these floors (measured on MuJoCo's state with `benchmarks/hang_floor.py STRATEGY`):\n",
        file=out,
    )
    for name, why in FLOORS.items():
        rows = [(h, s) for (_, h, _, _, _), s in zip(jobs, results, strict=True) if s["strategy"] == name]
        figures = "; ".join(
            f"{h:g} m: {100 * s['climb_rate_mps']:.1f} cm/s, {s['joints_at_limit']} joints at a limit, "
            f"{_most_saturated(s)}, hand {_grip(s, 'peak_grip_force_bw', 'hand'):.2f} / "
            f"0.5 s {_grip(s, 'peak_grip_force_0p5s_bw', 'hand'):.2f} bw"
            for h, s in rows
        )
        print(f"* **{name}**: {why}. Measured: {figures}.", file=out)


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
    out: Any,
    jobs: list[tuple[str, float, float, float, str]],
    results: list[dict[str, Any]],
    baseline: list[dict[str, Any]],
    label: str,
) -> None:
    print("\n## Effort and grip forces\n", file=out)
    print(
        "*Effort*: time-averaged RMS over the 26 joints of torque / strength limit (every control tick). "
        "*Work / potential*: positive mechanical work of all joints over m g (height gained). *Joints at "
        "limit*: how many of the 26 joints reached their strength limit at some moment. *Grip* columns: the "
        "largest grip force of either hand / foot over the run's control ticks, and the hands' largest 0.5 s "
        "moving average, in body weights (`peak_grip_force_bw`, `peak_grip_force_0p5s_bw`; "
        "`simulation/grip_forces.py`). *Effort goals*: docs/effort.md's goals (at most 2 % of the run at a "
        "limit, at most 4 joints ever at a limit, hand <= 1.2, foot <= 1.5, hand 0.5 s <= 0.8 body weights); "
        "three-to-one and leg-waiting-frog are exempt (their floors below).",
        file=out,
    )
    if baseline:
        print(f"Each cell: **this code** ({label}, from `--baseline`).\n", file=out)
    else:
        print("", file=out)
    print(
        "| climber | strategy | effort | work / potential | joints at limit | most time at a limit "
        "| grip hand (bw) | grip foot (bw) | grip hand 0.5 s (bw) | effort goals |",
        file=out,
    )
    print("|---|---|---|---|---|---|---|---|---|---|", file=out)
    for i, ((_, h, m, _, _), s) in enumerate(zip(jobs, results, strict=True)):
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
    parser.add_argument("--baseline", type=Path, help="a --save-json file of other code, shown beside")
    parser.add_argument("--baseline-label", default="baseline", help="what --baseline is, in the page's words")
    parser.add_argument("--controller", default="default", help="a controller preset or file (default: default)")
    args = parser.parse_args(argv)
    jobs = [(s, h, m, args.duration, args.controller) for h, m in SIZES for s in STRATEGIES]
    baseline: list[dict[str, Any]] = json.loads(args.baseline.read_text()) if args.baseline else []
    if baseline and len(baseline) != len(jobs):
        parser.error(f"--baseline {args.baseline} has {len(baseline)} runs, expected {len(jobs)}")
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        results = list(pool.map(run_one, jobs))
    if args.save_json:
        args.save_json.write_text(json.dumps(results, indent=1))
    out = sys.stdout
    print(f"# Climbing results ({args.duration:g} s runs)\n", file=out)
    options = (
        ("save-json", args.save_json),
        ("baseline", args.baseline),
        ("baseline-label", f"'{args.baseline_label}'" if args.baseline else None),
        ("controller", args.controller if args.controller != "default" else None),
    )
    extra = "".join(f" --{k} {v}" for k, v in options if v)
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
        "| climber | strategy | height gained (m) | simulated (s) | climb rate (cm/s) | fell | topped out "
        "| swings | give-ups | max reach (s) | max penetration (cm) | max torso yaw / roll (deg) "
        "| peak torque / limit | most time at a limit | climbs |",
        file=out,
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|", file=out)
    for i, ((_, h, m, _, _), s) in enumerate(zip(jobs, results, strict=True)):
        expected_fall = s["strategy"] == "all-at-once"
        verdict = (
            ("falls, as it should" if s["fell"] else "DOES NOT FALL")
            if expected_fall
            else ("yes" if passes(s) else "NO")
        )
        print(
            f"| {h:g} m / {m:g} kg | {s['strategy']} | {s['height_gain_m']:.2f} | {s['duration_s']:.1f} | "
            f"{_rate(s, baseline[i] if baseline else None)} | {'yes' if s['fell'] else 'no'} | "
            f"{'yes' if s['topped_out'] else 'no'} | {sum(s['swings'].values())} | "
            f"{sum(s['give_ups'].values())} | {s['max_reach_time_s']:.2f} | {100 * s['max_wall_penetration_m']:.1f} | "
            f"{s['max_torso_yaw_deg']:.0f} / {s['max_torso_roll_deg']:.0f} | {s['peak_torque_fraction']:.2f} "
            f"| {_most_saturated(s)} | {verdict} |",
            file=out,
        )
    print(
        "\n*Climb rate*: height gained over simulated time (a run that tops out stops early)"
        + (f"; in brackets {args.baseline_label} (`--baseline`)" if baseline else "")
        + ". *Climbs*: at least 3 m, no fall, every reach within 2 s, at most 2 cm into the wall, torso yaw "
        "and roll under 45 degrees, no torque over its strength.",
        file=out,
    )
    _print_effort(out, jobs, results, baseline, args.baseline_label)
    _print_floors(out, jobs, results)
    print(
        "\nRoutes of holds, grip strength and inclined walls: [route-results.md](route-results.md), "
        "measured with `benchmarks/route_matrix.py`.",
        file=out,
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
