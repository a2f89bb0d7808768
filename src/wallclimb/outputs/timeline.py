"""Events read off a trajectory: runs of constant effector state, and the grips taken."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from wallclimb.outputs.trajectory import Trajectory


@dataclass(frozen=True)
class StateRun:
    """One effector stays in ``state`` from ``start_s`` to ``end_s``."""

    effector: int
    state: int
    start_s: float
    end_s: float


@dataclass(frozen=True)
class Grip:
    """One grip taken: effector ``effector`` holds ``point_m`` from ``time_s`` on."""

    effector: int
    time_s: float
    point_m: tuple[float, float, float]


def state_runs(traj: Trajectory, effector: int) -> list[StateRun]:
    """Consecutive samples of equal state merged into runs (a run ends where the next begins)."""
    s = np.asarray(traj.state[:, effector])
    t = np.asarray(traj.time_s)
    change = np.flatnonzero(s[1:] != s[:-1]) + 1
    starts = np.concatenate(([0], change))
    ends = np.concatenate((change, [len(s) - 1]))
    return [StateRun(effector, int(s[a]), float(t[a]), float(t[b])) for a, b in zip(starts, ends, strict=True)]


def grips(traj: Trajectory) -> list[Grip]:
    """Every grip in time order, including those held at the first sample."""
    h = np.asarray(traj.holding, dtype=bool)
    taken = np.zeros_like(h)
    taken[0] = h[0]
    taken[1:] = h[1:] & ~h[:-1]
    rows, effs = np.nonzero(taken)
    out = []
    for r, e in zip(rows, effs, strict=True):
        p = np.asarray(traj.grip_point_m[r, e], dtype=float)
        if not np.isfinite(p).all():  # holding but no point recorded: use the effector's position
            p = np.asarray(traj.effector_pos_m[r, e], dtype=float)
        out.append(Grip(int(e), float(traj.time_s[r]), (float(p[0]), float(p[1]), float(p[2]))))
    out.sort(key=lambda g: (g.time_s, g.effector))
    return out
