"""Effort goals of crosswise, frog, async-frog (and optionally others) on three bodies for one controller config."""
import sys, json
from concurrent.futures import ProcessPoolExecutor
from wallclimb.climbing.loader import load_strategy
from wallclimb.model.anthropometry import BodyDimensions
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation
from wallclimb.control.config import PRESETS
SIZES = ((1.75, 70.0), (1.55, 50.0), (1.95, 100.0))
def run(job):
    s, h, m, over, dur = job
    cfg = PRESETS["default"].with_values(**over)
    r = ClimbSimulation(SimulationConfig(strategy=load_strategy(s), duration_s=dur, body=BodyDimensions(h, m), controller=cfg)).run()
    return r
def g(s, key, kind):
    return max(v for k, v in s[key].items() if k.endswith(kind))
if __name__ == "__main__":
    over = {}
    strategies = ["crosswise", "frog", "async-frog"]
    sizes = SIZES
    for a in sys.argv[1:]:
        if a.startswith("sizes="):
            sizes = [SIZES[int(i)] for i in a.split("=")[1].split(",")]
            continue
        if a.startswith("strategies="):
            strategies = a.split("=")[1].split(",")
            continue
        k, v = a.split("=")
        over[k] = float(v)
    jobs = [(s, h, m, over, 60.0) for s in strategies for h, m in sizes]
    with ProcessPoolExecutor(2) as p:
        res = list(p.map(run, jobs))
    bad = 0
    for (s, h, m, _, _), r in zip(jobs, res):
        sat = max(r["torque_saturated_fraction"].values())
        hand, foot, h05 = g(r, "peak_grip_force_bw", "hand"), g(r, "peak_grip_force_bw", "foot"), g(r, "peak_grip_force_0p5s_bw", "hand")
        ok = sat <= 0.02 and r["joints_at_limit"] <= 4 and hand <= 1.2 and foot <= 1.5 and h05 <= 0.8
        bad += not ok
        print(f"{s:12s} {h:.2f} rate={r['climb_rate_mps']:.4f} gain={r['height_gain_m']:.2f} fell={r['fell']} joints={r['joints_at_limit']} sat={100*sat:.2f}% hand={hand:.2f} foot={foot:.2f} h05={h05:.2f} {'ok' if ok else 'FAIL'}")
    print("overrides", over, "failing", bad)
