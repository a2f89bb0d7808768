"""Climbs on routes nobody tuned for: generated routes from a fixed seed range, every supported wall angle,
both paper strategies that climb routes, three bodies.

Usage::

    .venv/bin/python benchmarks/route_generalisation.py [--jobs 2] [--duration 180] [--seeds 1000-1005]
        [--hard-seeds 1000-1002] [--angles -30,-15,0,15,25,30] > docs/route-generalisation.md

The seed range **1000-1005** (``random:SEED``) and **1000-1002** (``random-hard:SEED``) is fixed: no
tuning of the controller looks at these routes (the route matrix, ``benchmarks/route_matrix.py``, uses
seeds 1-3). Each climb is ``wallclimb run --route R --wall-angle-deg A --strategy S --height-m H
--mass-kg M --duration 180 --no-video`` (the same code through the Python API).

For every climb it reports: topped out, fell, time to top, each effector's peak grip force (body
weights; the 99th percentile where ``summary.json`` reports it), the 20 ms grip force's peak over the
effector's bound (``grip_force_peak_20ms_over_bound``: within the bound when at most
:data:`~wallclimb.control.grip_windows.HAND_BOUND_FACTOR` for a hand, whose bound is its hold's pull, and at
most 1 for a foot, whose bound is 2 body weights), each effector's grip breaks, and the farthest
grip-to-hold distance: at every recorded sample (100 Hz) where an effector holds a hold and its grip has closed
onto it (:mod:`wallclimb.control.grip_closing`: from 0.15 s after the grip formed), the signed distance
between the effector's collision geom and the hold's geom, from MuJoCo's ``mj_geomDistance`` on the
scene rebuilt from ``trajectory.npz`` (an independent check of where the grip stayed).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
from route_matrix import route_config

from wallclimb.control.grip_closing import GRIP_CLOSE_S
from wallclimb.control.grip_windows import FOOT_BOUND_BW, HAND_BOUND_FACTOR
from wallclimb.model.climber import ClimberModel
from wallclimb.outputs.trajectory import load_trajectory, rebuild_model
from wallclimb.simulation.simulator import ClimbSimulation

STRATEGIES = ("crosswise", "frog")
BODIES = ((1.55, 50.0), (1.75, 70.0), (1.95, 100.0))
ANGLES_DEG = (-30.0, -15.0, 0.0, 15.0, 25.0, 30.0)
SEEDS = range(1000, 1006)
HARD_SEEDS = range(1000, 1003)
DISTANCE_MAX_M = 1.0
"""``mj_geomDistance`` looks this far; a grip farther than this from its hold reports this value."""


def grip_distances_m(traj_path: Path) -> dict[str, float]:
    """Per effector, the largest signed distance from its collision geom to the hold it holds, over the samples
    once its grip has closed (from :data:`~wallclimb.control.grip_closing.GRIP_CLOSE_S` after it formed)."""
    traj = load_trajectory(traj_path)
    model = rebuild_model(traj)
    data = mujoco.MjData(model)
    climber = ClimberModel(model)
    held = traj.held_hold
    out = {e.name: float("nan") for e in climber.effectors}
    if held is None:
        return out
    hold_geoms = {}
    for k in range(len(climber.effectors)):
        for j in np.unique(held[:, k]):
            if j >= 0:
                hold_geoms[int(j)] = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"hold_{int(j)}")
    worst = dict.fromkeys(out, -np.inf)
    formed_s = np.full(held.shape[1], -np.inf)  # when each effector's current grip formed (the start's: never)
    time_s = traj.time_s
    for row in range(len(held)):
        if row:
            formed_s[held[row] != held[row - 1]] = time_s[row]
        if not (held[row] >= 0).any():
            continue
        data.qpos[:] = traj.qpos[row]
        mujoco.mj_kinematics(model, data)
        for k, e in enumerate(climber.effectors):
            j = int(held[row, k])
            if j >= 0 and time_s[row] - formed_s[k] > GRIP_CLOSE_S + 1e-9:
                d = mujoco.mj_geomDistance(model, data, e.geom, hold_geoms[j], DISTANCE_MAX_M, None)
                worst[e.name] = max(worst[e.name], float(d))
    return {n: (v if np.isfinite(v) else float("nan")) for n, v in worst.items()}


def run_one(job: tuple[str, float, str, float, float, float]) -> dict[str, Any]:
    """One climb; its summary plus the farthest grip-to-hold distances."""
    config = route_config(job)
    with tempfile.TemporaryDirectory() as tmp:
        try:
            summary = ClimbSimulation(config).run(out_dir=Path(tmp))
        except Exception as exc:  # a refused start is a result of this benchmark, not a crash of it
            return {"error": f"{type(exc).__name__}: {exc}"}
        summary["grip_distance_m"] = grip_distances_m(Path(tmp) / "trajectory.npz")
    return summary


def parse_range(text: str) -> range:
    """``A-B`` (inclusive) or ``A``."""
    a, _, b = text.partition("-")
    return range(int(a), int(b or a) + 1)


def _fmt(values: list[float]) -> str:
    v = [x for x in values if np.isfinite(x)]
    return f"{max(v):.2f}" if v else "-"


def main(argv: list[str] | None = None) -> int:
    """Run the climbs and print the markdown report."""
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--duration", type=float, default=180.0)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--seeds", default="1000-1005", help="random:SEED range (inclusive)")
    parser.add_argument("--hard-seeds", default="1000-1002", help="random-hard:SEED range (inclusive)")
    parser.add_argument("--angles", default=",".join(f"{a:g}" for a in ANGLES_DEG))
    args = parser.parse_args(argv)
    angles = [float(a) for a in args.angles.split(",")]
    routes = [f"random:{s}" for s in parse_range(args.seeds)] + [
        f"random-hard:{s}" for s in parse_range(args.hard_seeds)
    ]
    jobs = [(r, a, s, h, m, args.duration) for r in routes for a in angles for s in STRATEGIES for h, m in BODIES]
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        results = list(pool.map(run_one, jobs, chunksize=1))

    print("# Route generalisation (generated routes no tuning used)\n")
    print(
        f"Measured with `.venv/bin/python benchmarks/route_generalisation.py --duration {args.duration:g} "
        f"--seeds {args.seeds} --hard-seeds {args.hard_seeds} --angles={args.angles} > "
        "docs/route-generalisation.md`. Seeds are fixed in advance and never tuned on. Grip distance: the "
        "farthest signed distance (cm) between a holding effector's collision geom and its hold's geom over "
        f"the 100 Hz samples once the grip has closed onto its hold ({GRIP_CLOSE_S:g} s after it formed; "
        "`mj_geomDistance`).\n"
    )
    print("## By generator and wall angle\n")
    print("| generator | wall (deg) | climbs | topped out | fell | refused | median time to top (s) |")
    print("|---|---|---|---|---|---|---|")
    total = {"random": [0, 0, 0], "random-hard": [0, 0, 0]}
    for gen in ("random", "random-hard"):
        for a in angles:
            rows = [s for (r, ang, *_), s in zip(jobs, results, strict=True) if r.split(":")[0] == gen and ang == a]
            if not rows:
                continue
            tops = [s for s in rows if "error" not in s and s["topped_out"] and not s["fell"]]
            fell = sum(1 for s in rows if "error" not in s and s["fell"])
            refused = sum(1 for s in rows if "error" in s)
            med = f"{float(np.median([s['duration_s'] for s in tops])):.1f}" if tops else "-"
            print(f"| {gen} | {a:+g} | {len(rows)} | {len(tops)} | {fell} | {refused} | {med} |")
            total[gen][0] += len(rows)
            total[gen][1] += len(tops)
            total[gen][2] += fell
    print()
    for gen, (n, tops, fell) in total.items():
        if n:
            print(f"- **{gen}**: {tops} of {n} climbs top out with no fall ({100.0 * tops / n:.1f} %), {fell} fall.")
    print("\n## Every climb\n")
    print(
        "| route | wall (deg) | strategy | climber | result | simulated (s) | peak grip (bw, RH LH RF LF) | "
        "p99 grip (bw) | 20 ms peak / bound | grip breaks | farthest grip from hold (cm, RH LH RF LF) |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for (route, a, strategy, h, m, _), s in zip(jobs, results, strict=True):
        who = f"{h:g} m / {m:g} kg"
        if "error" in s:
            print(f"| {route} | {a:+g} | {strategy} | {who} | refused: {s['error']} | - | - | - | - | - | - |")
            continue
        result = "fell" if s["fell"] else ("top" if s["topped_out"] else "out of time")
        peaks = " ".join(f"{v:.2f}" for v in s["peak_grip_force_bw"].values())
        p99 = s.get("grip_force_p99_bw")
        p99s = " ".join(f"{v:.2f}" for v in p99.values()) if isinstance(p99, dict) else "-"
        dist = " ".join("-" if not np.isfinite(v) else f"{100 * v:.1f}" for v in s["grip_distance_m"].values())
        over = " ".join(f"{v:.2f}" for v in s["grip_force_peak_20ms_over_bound"].values())
        breaks = " ".join(str(v) for v in s["grip_breaks"].values())
        print(
            f"| {route} | {a:+g} | {strategy} | {who} | {result} | {s['duration_s']:.1f} | {peaks} | {p99s} | "
            f"{over} | {breaks} | {dist} |"
        )
    worst = [v for s in results if "error" not in s for v in s["grip_distance_m"].values() if np.isfinite(v)]
    peak_hand = [
        v for s in results if "error" not in s for k, v in s["peak_grip_force_bw"].items() if k.endswith("hand")
    ]
    peak_foot = [
        v for s in results if "error" not in s for k, v in s["peak_grip_force_bw"].items() if k.endswith("foot")
    ]
    print(
        f"\nFarthest grip from its hold over all climbs: {100 * max(worst):.1f} cm. Peak grip force: hands "
        f"{_fmt(peak_hand)} bw, feet {_fmt(peak_foot)} bw."
        if worst
        else "\nNo grips recorded."
    )
    climbed = [s for s in results if "error" not in s]
    within = sum(map(within_bounds, climbed))
    print(
        f"\nThe 20 ms grip force stays within its bound for every effector (hands at most {HAND_BOUND_FACTOR:g} "
        f"times their hold's pull, feet at most {FOOT_BOUND_BW:g} body weights) in {within} of {len(climbed)} climbs."
    )
    return 0


def within_bounds(summary: dict[str, Any]) -> bool:
    """Whether every effector's 20 ms grip-force peak stays within its bound: a hand's at most
    :data:`HAND_BOUND_FACTOR` times its hold's pull, a foot's at most its bound (``grip_force_peak_20ms_over_bound``
    is the peak over the bound: the hold's pull for a hand, :data:`FOOT_BOUND_BW` body weights for a foot)."""
    return all(
        v <= (HAND_BOUND_FACTOR if name.endswith("hand") else 1.0) + 1e-9
        for name, v in summary["grip_force_peak_20ms_over_bound"].items()
    )


if __name__ == "__main__":
    sys.exit(main())
