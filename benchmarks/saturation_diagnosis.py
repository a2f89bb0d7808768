"""Which joints saturate, in which limb state, and which term of the torque drives them there.

Usage::

    .venv/bin/python benchmarks/saturation_diagnosis.py STRATEGY [--height 1.75 --mass 70] [--top 8] [--touches 2]
        [--episodes 4]

Runs one free-wall climb (until it tops out or 60 s) and, at every control tick, splits each
joint's commanded torque into feed-forward (gravity compensation, grip support, touch-wall), PD
spring ``kp (u - L) - tau_ff`` and damping ``-kd qdot`` (where the damping is bounded, its clipped value
``-clip(kd qdot, +-d_max)``, the control's carried excess taken off the spring). A joint is *at its limit* when the sum
reaches 99.9 % of its strength (the actuator then clamps it). For each joint at a limit it prints
the share of the run's ticks, how often the feed-forward alone was over the limit, and the
commonest (limb: state, largest term, time since that limb's last state change) triples; trunk
joints count the time since any limb's change. Then every joint at a limit for less than
``--touches`` % of the run (the brief touches that make up issue 13's joint count): its episodes
(start, length, largest term, which effectors gripped, and how long after which state change).
Last, the grip topology that sets a physical floor under the hands' forces: the longest stretch the
body hung on its hands alone (no foot: together they carry at least its weight) and on one hand
alone (that hand carries at least one body weight, so its 0.5 s average cannot stay under 0.8 body
weights when the stretch lasts 0.5 s), and while both hands alone hold, the median distance from
the right shoulder to its grip across the wall (the lever of half the body weight about the
shoulder's flexion axis) and from the wrist to the grip.
"""

from __future__ import annotations

import argparse
import collections

import numpy as np

from wallclimb.climbing.loader import load_strategy
from wallclimb.model.anthropometry import BodyDimensions
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation


def main() -> None:
    """Run one climb and print the breakdown."""
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("strategy")
    p.add_argument("--height", type=float, default=1.75)
    p.add_argument("--mass", type=float, default=70.0)
    p.add_argument("--duration", type=float, default=60.0)
    p.add_argument("--top", type=int, default=8)
    p.add_argument("--episodes", type=int, default=4, help="episodes listed per joint")
    p.add_argument(
        "--touches",
        type=float,
        default=2.0,
        help="list the episodes of joints at a limit under this share (%%) of the run",
    )
    a = p.parse_args()
    cfg = SimulationConfig(
        strategy=load_strategy(a.strategy), duration_s=a.duration, body=BodyDimensions(a.height, a.mass)
    )
    sim = ClimbSimulation(cfg)
    m, d, c = sim.model, sim.data, sim.controller
    names = [m.actuator(i).name for i in range(m.nu)]
    lim = m.actuator_forcerange[:, 1]
    kp = m.actuator_gainprm[:, 0]
    kd = -m.actuator_biasprm[:, 2]
    owner = np.full(m.nu, -1)
    for i, e in enumerate(c.climber.effectors):
        owner[e.chain] = i
    last_change = np.zeros(4)
    last_any = 0.0
    prev = list(c.states)
    stats: dict[str, collections.Counter] = collections.defaultdict(collections.Counter)
    n = 0
    n_ticks = round(a.duration / cfg.control_dt_s)
    run_hands = run_one = best_hands = best_one = 0
    shoulder, wrist = m.joint("right_shoulder").id, m.joint("right_wrist").id
    site = c.climber.effectors[0].site
    levers: list[tuple[float, float]] = []
    last_event = ("start", 0.0)
    open_episode: dict[int, tuple[float, str]] = {}
    episodes: dict[str, list[tuple[float, float, str]]] = collections.defaultdict(list)
    while n < n_ticks and sim.advance():
        t = d.time
        n += 1
        st = c.states
        for i in range(4):
            if st[i] != prev[i]:
                last_change[i] = t
                last_any = t
                last_event = (f"{c.climber.effectors[i].name}:{st[i].name}", t)
        prev = list(st)
        hands, feet = int(c.holding[:2].sum()), int(c.holding[2:].sum())
        run_hands = run_hands + 1 if hands and not feet else 0
        run_one = run_one + 1 if hands == 1 and not feet else 0
        best_hands, best_one = max(best_hands, run_hands), max(best_one, run_one)
        if hands == 2 and not feet:
            grip = d.site_xpos[site]
            levers.append((abs(grip[0] - d.xanchor[shoulder][0]), float(np.linalg.norm(grip - d.xanchor[wrist]))))
        ff = c.feedforward
        raw = kd * d.actuator_velocity
        bounded = np.clip(raw, -c.pd.damping_max, c.pd.damping_max)  # bounded damping (PdTargets.damping_max)
        spring = kp * (d.ctrl - d.actuator_length) - ff - (raw - bounded)
        damp = -bounded
        tot = ff + spring + damp
        at = np.abs(tot) >= 0.999 * lim
        for j in list(open_episode):
            if not at[j]:
                t0, why = open_episode.pop(j)
                episodes[names[j]].append((t0, t - t0, why))
        for j in np.nonzero(at)[0]:
            sgn = np.sign(tot[j])
            terms = {"ff": ff[j] * sgn, "spring": spring[j] * sgn, "damp": damp[j] * sgn}
            dom = max(terms, key=lambda k: terms[k])
            o = owner[j]
            if o >= 0:
                since = t - last_change[o]
                ctx = f"{c.climber.effectors[o].name}:{st[o].name}"
            else:
                since = t - last_any
                ctx = "trunk"
            tr = "<0.3 s" if since < 0.3 else ("0.3-1 s" if since < 1.0 else "steady")
            stats[names[j]][f"{ctx}, {dom}, {tr}"] += 1
            if j not in open_episode:
                grips = "".join("RLrl"[k] if c.holding[k] else "-" for k in range(4))
                why = f"{dom}, grips {grips}, {1000 * (t - last_event[1]):.0f} ms after {last_event[0]}"
                open_episode[j] = (t, why)
            stats[names[j]]["_n"] += 1
            stats[names[j]]["_ff"] += int(abs(ff[j]) >= 0.999 * lim[j])
    print(f"{a.strategy} {a.height} m / {a.mass} kg: {n} ticks, {d.time:.1f} s")
    for j, cnt in sorted(stats.items(), key=lambda kv: -kv[1]["_n"])[: a.top]:
        tot = cnt["_n"]
        share, ff_share = 100 * tot / n, 100 * cnt["_ff"] / tot
        print(f"{j}: {share:.1f} % of ticks at the limit (feed-forward alone over it: {ff_share:.0f} %)")
        rows = sorted(((k, v) for k, v in cnt.items() if not k.startswith("_")), key=lambda kv: -kv[1])
        for k, v in rows[:4]:
            print(f"    {k}: {100 * v / tot:.0f} %")
    for j, (t0, why) in open_episode.items():
        episodes[names[j]].append((t0, d.time - t0, why))
    brief = [(j, e) for j, e in episodes.items() if 100 * stats[j]["_n"] / n < a.touches]
    print(f"joints at a limit: {len(episodes)}; under {a.touches:g} % of the run: {len(brief)}")
    for j, eps in sorted(brief, key=lambda kv: -stats[kv[0]]["_n"]):
        longest = max(e[1] for e in eps)
        print(f"  {j}: {len(eps)} episodes, {100 * stats[j]['_n'] / n:.2f} % of ticks, longest {longest:.3f} s")
        for t0, dur, why in eps[: a.episodes]:
            print(f"      t = {t0:.2f} s, {1000 * dur:.0f} ms: {why}")
    dt = cfg.control_dt_s
    print(f"longest on hands alone: {best_hands * dt:.2f} s; on one hand alone: {best_one * dt:.2f} s")
    if levers:
        sx, wx = np.median(np.array(levers), axis=0)
        print(f"on both hands alone: shoulder to grip across the wall {sx:.3f} m, wrist to grip {wx:.3f} m (median)")


if __name__ == "__main__":
    main()
