"""``wallclimb/Climb-v0``: the climber as a Gymnasium environment, the policy in place of a strategy.

**Step.** One step is ``ticks_per_step`` control ticks (default 10: 20 ms at the default 2 ms step and
500 Hz controller). The limb state machines, grips, PD and feed-forward control run as in every
wallclimb run; the strategy's rules do not (the policy decides), its timings and poses do.
The ticks of a step run in the stepping loop (:meth:`~wallclimb.simulation.simulator.ClimbSimulation.advance`:
C, Python only at events), the same ticks bit for bit as stepping each from Python.

**Action** (``Box(-1, 1, (24,), float32)``):

- ``a[0:4]``, one per effector (right hand, left hand, right foot, left foot): above 0.5 asks the limb
  to *swing* now, below -0.5 to *move* (pull / push on its hold) now; ignored unless it is holding;
- ``a[4:24]``: offsets of the desired poses, times :data:`POSE_OFFSET_DEG`, in the order
  hands.swing, hands.hold, feet.swing, feet.hold, each over the chain's five DOFs
  (:func:`wallclimb.climbing.poses.chain_keys`). They move the PD target from the limb's next entry
  into Swinging / Moving on; "reached" is still judged against the strategy's pose.

**Observation** (``Box(-inf, inf, (n,), float32)``): ``qpos`` (root position, root quaternion, joint
angles), ``qvel``, the centre of mass (3), then per effector the one-hot state (5), whether it holds,
the time in its state (s) and its position relative to the COM (3), and the elapsed fraction of the
episode (1). With a route (``route=``, as ``--route`` takes: a built-in name, ``random:SEED`` or a
route file; ``wall_angle_deg=`` tilts the wall), then per effector its ``nearest_holds`` (default 3)
nearest usable holds, 5 numbers each: the offset from the effector to the hold in the wall's frame
(across, up and out of the face; m), the hold's hand pull strength (body weights) and a "present" flag,
zeros where the route has fewer holds (:mod:`wallclimb.gym.holds`). In route mode a swing goes to the
hold the route planner picks, and grips have a strength (they break when overloaded).

**Reward** per step, so that an episode's return is ``duration_s`` times the optimiser's objective
(:mod:`wallclimb.outputs.objective`) up to sampling:

.. math::

    r = \\Delta z_{com} - w_s\\, s\\, \\Delta t - w_g\\, e\\, \\Delta t - w_f T [\\text{fell now}]
        - w_b T\\, \\Delta B + w_t T [\\text{topped out now, no fall}]

with :math:`s` the fraction of joints at their strength limit, :math:`e` the hands' grip force above
one body weight (in body weights), :math:`\\Delta B` the grips that broke during the step (route
mode), :math:`T` = ``duration_s``.

**Ends.** ``terminated`` on a fall, a divergence or reaching the top; ``truncated`` at ``duration_s``.
``reset(seed=...)`` is deterministic (the simulation itself has no randomness).
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium
import mujoco
import numpy as np
from gymnasium import spaces

from wallclimb.climbing.loader import load_strategy
from wallclimb.climbing.poses import POSE_KINDS, chain_keys, resolve_poses
from wallclimb.climbing.states import EndEffectorState
from wallclimb.climbing.strategy import MAX_TIMING_S, Rule, Strategy
from wallclimb.gym.holds import DEFAULT_NEAREST_HOLDS, NearestHolds
from wallclimb.model.anthropometry import BodyDimensions
from wallclimb.model.skeleton import EFFECTORS
from wallclimb.outputs.objective import ObjectiveWeights
from wallclimb.routes import load_route
from wallclimb.routes.geometry import WallFrame
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation

POSE_OFFSET_DEG = 15.0
"""An action of 1 moves a desired DOF angle by this much."""
POSE_GROUPS = (("hands", ("right_hand", "left_hand")), ("feet", ("right_foot", "left_foot")))
N_STATES = len(EndEffectorState)
_EQUALITY = int(mujoco.mjtConstraint.mjCNSTR_EQUALITY)


def policy_strategy(base: Strategy) -> Strategy:
    """``base``'s timings and poses with no rule that ever fires (the policy decides instead)."""
    never = Rule(when=("start",), then=("left_hand:move",), delay=MAX_TIMING_S)
    return Strategy(
        name=f"{base.name}-policy",
        rules=(never,),
        defaults=base.defaults,
        limbs=base.limbs,
        poses=base.poses,
        description="the Gymnasium policy chooses swings and moves",
    )


class ClimbEnv(gymnasium.Env[np.ndarray, np.ndarray]):
    """The climbing simulation, stepped by a policy (see the module docstring)."""

    metadata = {"render_modes": []}  # noqa: RUF012 - gymnasium's convention

    def __init__(
        self,
        strategy: str = "crosswise",
        duration_s: float = 30.0,
        height_m: float = 1.75,
        mass_kg: float = 70.0,
        ticks_per_step: int = 10,
        weights: ObjectiveWeights | None = None,
        route: str | None = None,
        wall_angle_deg: float | None = None,
        nearest_holds: int = DEFAULT_NEAREST_HOLDS,
    ) -> None:
        self.base = load_strategy(strategy)
        self.route = load_route(route) if route is not None else None
        self.wall_angle_deg = wall_angle_deg
        self.strategy = policy_strategy(self.base)
        self.duration_s = float(duration_s)
        self.body = BodyDimensions(height_m, mass_kg)
        self.ticks_per_step = int(ticks_per_step)
        self.weights = weights or ObjectiveWeights()
        poses = resolve_poses(self.base.poses)
        self._nominal: list[tuple[str, tuple[str, ...], str, dict[str, float]]] = []
        for group, effectors in POSE_GROUPS:
            for kind in POSE_KINDS:
                side = effectors[0].split("_")[0]
                pose = poses[effectors[0]].pose(kind)
                self._nominal.append(
                    (group, effectors, kind, {k: pose[f"{side}_{k}"] for k in chain_keys(effectors[0])})
                )
        self._n_pose = sum(len(p[3]) for p in self._nominal)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(len(EFFECTORS) + self._n_pose,), dtype=np.float32)
        self.holds: NearestHolds | None = None
        """The route part of the observation, ``None`` on the free wall."""
        self.sim = self._new_sim()
        if self.route is not None:
            self.holds = NearestHolds(self.route, WallFrame(self.sim.config.effective_wall_angle_deg), nearest_holds)
        n_obs = len(self._observe())
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(n_obs,), dtype=np.float32)

    def _new_sim(self) -> ClimbSimulation:
        config = SimulationConfig(
            strategy=self.strategy,
            duration_s=self.duration_s,
            body=self.body,
            route=self.route,
            wall_angle_deg=self.wall_angle_deg,
        )
        sim = ClimbSimulation(config)
        self._offsets = np.zeros(self._n_pose)
        self._last_z = sim.metrics.com_z
        self._was_fallen = False
        self._was_topped = False
        self._breaks = 0
        return sim

    def _grip_breaks(self) -> int:
        g = self.sim.grip_strength
        return 0 if g is None else int(sum(g.grip_breaks))

    # ---------------------------------------------------------------- observation
    def _observe(self) -> np.ndarray:
        sim = self.sim
        d = sim.data
        c = sim.controller
        com = d.subtree_com[sim.climber.root_body]
        t = float(d.time)
        limbs: list[np.ndarray] = []
        for i, (fsm, e) in enumerate(zip(c.fsms, sim.climber.effectors, strict=True)):
            onehot = np.zeros(N_STATES)
            onehot[int(fsm.state)] = 1.0
            limbs += [onehot, np.array([float(c.holding[i]), t - fsm.entered_s]), d.site_xpos[e.site] - com]
        parts: list[np.ndarray] = [d.qpos, d.qvel, com, *limbs, np.array([t / self.duration_s])]
        if self.holds is not None:
            parts.append(self.holds.observe(d.site_xpos[[e.site for e in sim.climber.effectors]]))
        return np.concatenate(parts).astype(np.float32)

    # ---------------------------------------------------------------- gymnasium API
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """A fresh climb from the start pose (deterministic)."""
        super().reset(seed=seed)
        self.sim = self._new_sim()
        return self._observe(), {"time_s": 0.0}

    def _apply(self, action: np.ndarray) -> None:
        sim = self.sim
        c = sim.controller
        a = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)
        offsets = a[len(EFFECTORS) :]
        if np.any(np.abs(offsets - self._offsets) > 1e-6):
            self._offsets = offsets.copy()
            k = 0
            for _group, effectors, kind, nominal in self._nominal:
                for e in effectors:
                    side = e.split("_")[0]
                    pose = {}
                    for j, (dof, rad) in enumerate(nominal.items()):
                        pose[f"{side}_{dof}"] = rad + math.radians(POSE_OFFSET_DEG * offsets[k + j])
                    c.set_pose_target(EFFECTORS.index(e), kind, pose)
                k += len(nominal)
        for i, fsm in enumerate(c.fsms):
            if fsm.state.is_holding and a[i] > 0.5:
                fsm.request("swing")
            elif fsm.state.is_holding and a[i] < -0.5:
                fsm.request("move")
        sim.controller_edited()  # the stepping loop takes the requests into its wake conditions

    def _advance(self) -> bool:
        """``ticks_per_step`` ticks, fewer after a fall, a divergence or the episode's end; ``False`` on divergence.

        The ticks run in the stepping loop (Python only at events), in pieces that end where stepping
        tick by tick would stop: after the tick that reaches ``duration_s`` (within 1e-9 s), falls or
        diverges. The top is judged by :meth:`step` after the step, as tick by tick.
        """
        sim = self.sim
        end_s = self.duration_s - 1e-9
        dt = sim.config.control_dt_s
        left = self.ticks_per_step
        while left > 0:
            # Every tick of a piece but its last ends at least 1e-9 s before end_s (float time drifts far less).
            piece = min(left, 1 + max(0, math.floor((end_s - float(sim.data.time) - 1e-9) / dt)))
            if sim.metrics.fell:
                piece = 1  # stepping on after a fall: one tick a step, as tick by tick
            before = sim.ticks
            sim.advance(None, piece, stop_at_top=False)
            left -= sim.ticks - before
            if sim.diverged:
                return False
            if sim.metrics.fell or sim.data.time >= end_s or sim.ticks - before < piece:
                break
        return True

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Apply ``action``, advance ``ticks_per_step`` control ticks."""
        sim = self.sim
        self._apply(action)
        t0 = float(sim.data.time)
        ok = self._advance()
        m = sim.metrics
        m.sample(sim.data)
        dt = float(sim.data.time) - t0
        w = self.weights
        sat = float(np.mean(np.abs(sim.data.actuator_force) >= 0.999 * sim.model.actuator_forcerange[:, 1]))
        excess = sum(max(0.0, f - 1.0) for f in self._grip_bw_now())
        fell_now = m.fell and not self._was_fallen
        self._was_fallen = m.fell
        reward = (m.com_z - self._last_z) - w.saturation_mps * sat * dt - w.grip_mps_per_bw * excess * dt
        reward -= w.fall_mps * self.duration_s * fell_now
        breaks = self._grip_breaks()
        topped = sim.at_top()
        reward -= w.grip_break_mps * self.duration_s * (breaks - self._breaks)
        reward += w.topped_out_mps * self.duration_s * (topped and not self._was_topped and not m.fell)
        self._breaks, self._was_topped = breaks, topped
        self._last_z = m.com_z
        terminated = bool(m.fell or not ok or topped)
        truncated = bool(not terminated and sim.data.time >= self.duration_s - 1e-9)
        info = {
            "time_s": float(sim.data.time),
            "height_gain_m": m.height_gain_m,
            "fell": m.fell,
            "topped_out": topped,
            "grip_breaks": breaks,
        }
        return self._observe(), float(reward), terminated, truncated, info

    def _grip_bw_now(self) -> list[float]:
        """Each hand's grip force now, in body weights (zero when not holding)."""
        sim = self.sim
        d = sim.data
        out = []
        for eq in (e.grip_eq for e in sim.climber.effectors if e.name.endswith("hand")):
            rows = (d.efc_type == _EQUALITY) & (d.efc_id == eq)
            out.append(float(np.linalg.norm(d.efc_force[rows])) / sim.metrics.body_weight_n if rows.any() else 0.0)
        return out
