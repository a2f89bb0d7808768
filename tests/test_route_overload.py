"""A grip's over-load time counts from that grip's own first over-loaded tick (issue 10: a grip breaks
after more than 0.1 s over its limit), judged on MuJoCo's constraint forces: a hand that re-grips after
a break does not inherit its broken grip's time."""

from __future__ import annotations

from wallclimb.climbing.loader import parse_strategy
from wallclimb.control.grip_strength import HAND_BREAK_S
from wallclimb.routes import parse_route
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation

STILL = parse_strategy('name = "still"\n[[rule]]\nwhen = ["start"]\ndelay = 1000\nthen = ["right_hand:swing"]\n')


def test_every_grip_of_a_hand_on_too_weak_holds_lasts_the_break_time() -> None:
    # Every hand hold takes 0.02 body weights: each grip a hand forms is over-loaded from its first tick.
    holds = "".join(
        f'[[hold]]\nid = "r{r}c{c}"\ny = {y}\nz = {0.25 + 0.25 * r}\nkind = "jug"\n'
        for r in range(12)
        for c, y in enumerate((-0.3, -0.15, 0.15, 0.3))
    )
    route = parse_route(f'name = "weak"\n[wall]\nheight_m = 4.0\n[kinds.jug]\nhand_pull_bw = 0.02\n{holds}')
    sim = ClimbSimulation(SimulationConfig(strategy=STILL, duration_s=2.0, route=route, stop_on_fall=False))
    dt = sim.config.control_dt_s
    sim.run()
    events = sim.controller.events
    lives = []  # (hand, seconds from a grip forming to its break)
    for hand in ("right_hand", "left_hand"):
        formed = 0.0  # the start grips form at t = 0
        for t, e, ev in events:
            if e != hand:
                continue
            if ev == "holding":
                formed = t
            elif ev == "grip_broke":
                lives.append((hand, t - formed))
    assert len(lives) >= 3  # the hands broke, re-gripped and broke again
    # MuJoCo's load is over the limit from a grip's first tick, so each grip lasts the break time
    # (to the tick), re-grips included.
    for hand, life in lives:
        assert life >= HAND_BREAK_S - 1e-9, (hand, life)
    assert sim.grip_limited is not None
    assert max(sim.grip_limited.max_overload_s[:2]) <= HAND_BREAK_S + dt + 1e-9
