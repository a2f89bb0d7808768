"""A heuristic policy on ``wallclimb/Climb-v0``: swing the diagonal pairs in turn (crosswise by hand).

Whenever all four limbs hold and have held for ``--wait`` seconds, swing the next diagonal pair
(left hand + right foot, then right hand + left foot). Run::

    .venv/bin/python examples/gym_heuristic.py --duration 20
    .venv/bin/python examples/gym_heuristic.py --duration 20 --route ladder   # on a route of holds

With a route, the observation also holds each limb's nearest holds (``wallclimb.gym.holds``); this
policy does not look at them: the route planner picks where each swing goes.
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

import wallclimb.gym
from wallclimb.gym.env import N_STATES

PAIRS = ((1, 2), (0, 3))
"""Effector indices (right hand 0, left hand 1, right foot 2, left foot 3) of the two diagonals."""


def limb_view(obs: np.ndarray, n_q_v: int) -> tuple[np.ndarray, np.ndarray]:
    """Holding flags and time in state of the four limbs, from the observation vector."""
    per = N_STATES + 2 + 3
    limbs = obs[n_q_v + 3 : n_q_v + 3 + 4 * per].reshape(4, per)
    return limbs[:, N_STATES] > 0.5, limbs[:, N_STATES + 1]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=20.0)
    p.add_argument("--wait", type=float, default=0.15, help="seconds all four limbs hold before the next swing")
    p.add_argument("--route", default=None, help="a route: built-in name, random:SEED or .toml file")
    args = p.parse_args()
    env = gym.make(wallclimb.gym.ENV_ID, duration_s=args.duration, route=args.route)
    obs, _ = env.reset(seed=0)
    sim = env.unwrapped.sim
    n_q_v = sim.model.nq + sim.model.nv
    turn, total, done, info = 0, 0.0, False, {}
    while not done:
        holding, in_state = limb_view(obs, n_q_v)
        action = np.zeros(env.action_space.shape, dtype=np.float32)
        if holding.all() and in_state.min() >= args.wait:
            for i in PAIRS[turn % 2]:
                action[i] = 1.0
            turn += 1
        obs, reward, terminated, truncated, info = env.step(action)
        total += reward
        done = terminated or truncated
    print(
        f"{info['time_s']:.1f} s: height gained {info['height_gain_m']:+.2f} m, return {total:+.3f}, "
        f"{turn} pair swings{', FELL' if info['fell'] else ''}{', topped out' if info['topped_out'] else ''}"
    )


if __name__ == "__main__":
    main()
