"""Markdown: an optimised strategy against its built-in start over 60 s (``docs/results.md``'s second part).

Runs the built-in (with the search's start controller) and ``DIR/best.toml`` with ``DIR/controller.toml``
(where the search wrote one) for ``--duration`` seconds (the same code as
``wallclimb run --no-video``) on the default 10 m wall and on a 40 m wall (where nothing tops out),
and prints climb rate, height, falls, torque saturation and grip forces side by side::

    nice -n 10 .venv/bin/wallclimb optimize --strategy crosswise --budget 200 --duration 30 --out out/opt-crosswise
    .venv/bin/python benchmarks/optimized_vs_builtin.py --opt out/opt-crosswise >> docs/results.md
"""

from __future__ import annotations

import argparse
import json
import statistics
from pathlib import Path
from typing import Any

from wallclimb.climbing.loader import load_strategy
from wallclimb.model.mjcf import WallSpec
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation


def run(source: str, duration: float, wall_m: float, controller: str = "default") -> dict[str, Any]:
    config = SimulationConfig(
        strategy=load_strategy(source), duration_s=duration, wall=WallSpec(height_m=wall_m), controller=controller
    )
    return ClimbSimulation(config, strategy_source=source).run()


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--opt", type=Path, required=True, help="output folder of wallclimb optimize")
    p.add_argument("--duration", type=float, default=60.0)
    p.add_argument("--wall-time-s", type=float, default=None, help="the search's wall time, if summary.json lacks it")
    args = p.parse_args()
    opt = json.loads((args.opt / "summary.json").read_text(encoding="utf-8"))
    st = opt["settings"]
    wall_s = opt.get("wall_time_s", args.wall_time_s)
    base = st["strategy"]
    print(f"\n## Optimised `{base}` against the built-in ({args.duration:g} s)\n")
    print(
        f"`wallclimb optimize --strategy {base} --budget {st['budget']} --duration {st['duration_s']:g} "
        f"--seed {st['seed']}` ({st['parameters']} parameters: {', '.join(st['params'])}; {opt['evaluations']} "
        f"evaluations on {st['executed_on']}, {wall_s:.0f} s wall time): objective "
        f"{opt['start_objective']:+.4f} -> {opt['best_objective']:+.4f} (best at evaluation {opt['best_evaluation']}). "
        f"Then {args.duration:g} s of each, measured with "
        f"`.venv/bin/python benchmarks/optimized_vs_builtin.py --opt {args.opt}`:\n"
    )
    print("| strategy | wall (m) | climb rate (cm/s) | height gained (m) | simulated (s) | fell | topped out "
          "| mean joint saturation | most saturated joint (share of the run) | joints at limit "
          "| peak hand grip (body weights) |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    rates: dict[tuple[str, float], float] = {}
    start_controller = st.get("controller", "default")
    best_controller = (
        str(args.opt / "controller.toml") if (args.opt / "controller.toml").is_file() else start_controller
    )
    runs = ((f"{base} (built-in)", base, start_controller), ("best.toml", str(args.opt / "best.toml"), best_controller))
    for label, source, controller in runs:
        for wall in (10.0, 40.0):
            s = run(source, args.duration, wall, controller)
            rates[(label, wall)] = s["climb_rate_mps"]
            sat = s["torque_saturated_fraction"]
            worst = max(sat, key=sat.get)
            grips = " / ".join(f"{v:.2f}" for k, v in s["peak_grip_force_bw"].items() if k.endswith("hand"))
            print(
                f"| {label} | {wall:g} | {s['climb_rate_mps'] * 100:.1f} | {s['height_gain_m']:.2f} | "
                f"{s['duration_s']:.1f} | {'yes' if s['fell'] else 'no'} | {'yes' if s['topped_out'] else 'no'} | "
                f"{statistics.mean(sat.values()):.5f} | {worst} {sat[worst] * 100:.2f} % | {s['joints_at_limit']} | "
                f"{grips} |"
            )
    labels = list(dict.fromkeys(k[0] for k in rates))
    for wall in (10.0, 40.0):
        ratio = rates[(labels[1], wall)] / rates[(labels[0], wall)]
        print(
            f"\nOn the {wall:g} m wall best.toml climbs {ratio:.2f}x as fast as the built-in "
            f"({(ratio - 1) * 100:+.0f} %)."
        )


if __name__ == "__main__":
    main()
