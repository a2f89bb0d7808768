"""``wallclimb/Climb-v0`` passes Gymnasium's own env checker, is deterministic, and climbs by its actions.

Truths: ``gymnasium.utils.env_checker.check_env`` (the library's checker), MuJoCo's state after
identical action sequences, and the physics: swinging the limbs moves the body, doing nothing does not.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium.utils.env_checker import check_env

import wallclimb.gym
from wallclimb.gym.env import ClimbEnv


def test_registered_and_checked_by_gymnasium() -> None:
    env = gym.make(wallclimb.gym.ENV_ID, duration_s=1.0)
    check_env(env.unwrapped, skip_render_check=True)
    assert isinstance(env.unwrapped, ClimbEnv)
    assert env.action_space.shape == (24,)


def _rollout(env: ClimbEnv, actions: np.ndarray) -> tuple[np.ndarray, float]:
    obs, _ = env.reset(seed=7)
    total = 0.0
    for a in actions:
        obs, r, term, trunc, _ = env.step(a)
        total += r
        if term or trunc:
            break
    return obs, total


def test_reset_with_a_seed_is_deterministic() -> None:
    env = ClimbEnv(duration_s=1.0)
    actions = np.random.default_rng(0).uniform(-1, 1, (40, 24)).astype(np.float32)
    a, ra = _rollout(env, actions)
    b, rb = _rollout(env, actions)
    assert a.tobytes() == b.tobytes() and ra == rb


def test_holding_still_stays_put_and_letting_go_of_everything_falls() -> None:
    env = ClimbEnv(duration_s=3.0)
    env.reset(seed=0)
    still = np.zeros(24, dtype=np.float32)
    for _ in range(25):
        _, _, term, trunc, info = env.step(still)
    assert not term and abs(info["height_gain_m"]) < 0.05  # all four grips hold the body
    env.reset(seed=0)
    drop = still.copy()
    drop[:4] = 1.0  # swing all four limbs at once (the all-at-once strategy): it falls
    total, term, trunc = 0.0, False, False
    while not (term or trunc):
        _, r, term, trunc, info = env.step(drop)
        total += r
    assert term and info["fell"] and total < -1.0


def test_the_example_heuristic_policy_climbs() -> None:
    import re
    import subprocess
    import sys
    from pathlib import Path

    script = Path(__file__).parent.parent / "examples" / "gym_heuristic.py"
    done = subprocess.run([sys.executable, str(script), "--duration", "4"], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    gained = float(re.search(r"height gained ([-+0-9.]+) m", done.stdout).group(1))  # type: ignore[union-attr]
    assert gained > 0.3 and "FELL" not in done.stdout
