"""``wallclimb/Climb-v0`` passes Gymnasium's own env checker, is deterministic, and climbs by its actions.

Truths: ``gymnasium.utils.env_checker.check_env`` (the library's checker), MuJoCo's state after
identical action sequences, the same episode stepped tick by tick from Python, and the physics: swinging
the limbs moves the body, doing nothing does not.
"""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import wallclimb.gym
from wallclimb.climbing.states import EndEffectorState
from wallclimb.gym.env import ClimbEnv
from wallclimb.gym.holds import FEATURES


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


SMALL_ROUTE = """
name = "four-and-a-top"
start = ["rh", "lh", "rf", "lf"]
[[hold]]
id = "rh"
y = -0.3
z = 2.0
[[hold]]
id = "lh"
y = 0.3
z = 2.0
kind = "crimp"
[[hold]]
id = "rf"
y = -0.15
z = 0.25
kind = "foot"
[[hold]]
id = "lf"
y = 0.15
z = 0.25
kind = "foot"
[[hold]]
id = "top"
y = 0.0
z = 3.8
"""


def test_with_a_route_checked_by_gymnasium_and_deterministic() -> None:
    env = gym.make(wallclimb.gym.ENV_ID, duration_s=0.6, route="random:4", wall_angle_deg=10.0)
    check_env(env.unwrapped, skip_render_check=True)
    plain = ClimbEnv(duration_s=0.6)
    assert env.observation_space.shape == (plain.observation_space.shape[0] + 4 * 3 * len(FEATURES),)
    actions = np.random.default_rng(1).uniform(-1, 1, (30, 24)).astype(np.float32)
    a, ra = _rollout(env.unwrapped, actions)
    b, rb = _rollout(env.unwrapped, actions)
    assert a.tobytes() == b.tobytes() and ra == rb


def test_the_nearest_holds_are_the_routes_own_in_the_wall_frame(tmp_path: Path) -> None:
    """Recomputed from the route file's coordinates and MuJoCo's effector sites, by brute force."""
    route = tmp_path / "r.toml"
    route.write_text(SMALL_ROUTE, encoding="utf-8")
    angle = -12.0
    env = ClimbEnv(duration_s=0.5, route=str(route), wall_angle_deg=angle, nearest_holds=4)
    obs, _ = env.reset(seed=0)
    holds = obs[-4 * 4 * len(FEATURES) :].reshape(4, 4, len(FEATURES))
    a = np.radians(angle)
    across, up, out = np.array([0, 1.0, 0]), np.array([-np.sin(a), 0, np.cos(a)]), np.array([-np.cos(a), 0, -np.sin(a)])
    spec = [(-0.3, 2.0, 1.0, True), (0.3, 2.0, 0.5, True), (-0.15, 0.25, 0.0, False), (0.15, 0.25, 0.0, False)]
    spec.append((0.0, 3.8, 1.0, True))  # the top hold, out of reach of the start
    sim = env.sim
    for i, e in enumerate(sim.climber.effectors):
        p = sim.data.site_xpos[e.site]
        want = []
        for y, z, pull, hand_ok in spec:
            if e.name.endswith("hand") and not hand_ok:
                continue  # a hand cannot use a foot hold
            d = y * across + z * up - p  # world offset to the hold, on the face
            want.append((float(np.hypot(d @ across, d @ up)), [d @ across, d @ up, d @ out, pull, 1.0]))
        want.sort(key=lambda w: w[0])
        rows = np.array([w[1] for w in want[:4]] + [[0.0] * 5] * (4 - len(want[:4])))
        np.testing.assert_allclose(holds[i], rows, atol=1e-5)
        assert abs(holds[i, 0, 0]) < 0.02 and abs(holds[i, 0, 1]) < 0.02  # it starts on its start hold
    assert holds[0, 3, 4] == 0.0 and holds[2, 3, 4] == 1.0  # hands: three usable holds, padded; feet: five


class _TickByTick(ClimbEnv):
    """The environment stepping each control tick from Python (``step_tick``): the truth for the stepping loop."""

    def _advance(self) -> bool:
        sim = self.sim
        ok = True
        for _ in range(self.ticks_per_step):
            ok = sim.step_tick()
            if not ok or sim.metrics.fell or sim.data.time >= self.duration_s - 1e-9:
                break
        return ok


def _heuristic_actions(obs: np.ndarray, nqv: int, turn: int, offsets: np.ndarray) -> tuple[np.ndarray, int]:
    """examples/gym_heuristic.py's diagonal pairs, with the pose offsets given."""
    per = len(EndEffectorState) + 5
    limbs = obs[nqv + 3 : nqv + 3 + 4 * per].reshape(4, per)
    action = np.concatenate([np.zeros(4), offsets]).astype(np.float32)
    if (limbs[:, len(EndEffectorState)] > 0.5).all() and limbs[:, len(EndEffectorState) + 1].min() >= 0.15:
        action[list(((1, 2), (0, 3))[turn % 2])] = 1.0
        turn += 1
    return action, turn


def _episode(env: ClimbEnv, drop_at: int | None) -> tuple[list[bytes], int, dict[str, object]]:
    """Every step's observation, reward, ends and info as bytes; the ticks the controller ran in Python; the
    last info."""
    obs, _ = env.reset(seed=3)
    python_ticks = 0
    tick = env.sim.controller.tick

    def counted() -> None:
        nonlocal python_ticks
        python_ticks += 1
        tick()

    env.sim.controller.tick = counted  # type: ignore[method-assign]
    nqv = env.sim.model.nq + env.sim.model.nv
    offsets = np.random.default_rng(5).uniform(-0.4, 0.4, 20)
    out, turn, step = [], 0, 0
    while True:
        action, turn = _heuristic_actions(obs, nqv, turn, offsets if step > 40 else np.zeros(20))
        if drop_at is not None and step >= drop_at:
            action[:4] = 1.0  # let go of everything: a fall
        obs, r, term, trunc, info = env.step(action)
        out.append(obs.tobytes() + np.float64(r).tobytes() + repr((term, trunc, sorted(info.items()))).encode())
        step += 1
        if term or trunc:
            return out, python_ticks, info


def test_steps_through_the_stepping_loop_with_the_observations_of_tick_by_tick_stepping() -> None:
    # Truth: the same episodes stepped one control tick at a time from Python (ClimbSimulation.step_tick).
    # 2.013 s is no whole number of steps nor of ticks; the second episode lets go at step 60 and falls.
    ends = []
    for drop_at in (None, 60):
        fast, python_ticks, info = _episode(ClimbEnv(duration_s=2.013), drop_at)
        slow, every_tick, _ = _episode(_TickByTick(duration_s=2.013), drop_at)
        assert len(fast) == len(slow) and fast == slow
        assert python_ticks < every_tick / 3  # most ticks ran in C
        ends.append((info["fell"], info["time_s"]))
    assert ends[0] == (False, pytest.approx(2.014)) and ends[1][0]  # to the end (1007 ticks); a fall
