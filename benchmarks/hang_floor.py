"""The hands' physical floor: moments of the real grip force about the wrist and shoulder, per grip pattern.

Usage::

    .venv/bin/python benchmarks/hang_floor.py STRATEGY [--height 1.75 --mass 70] [--duration 30]

Runs one free-wall climb and, at every control tick and for every holding hand, reads from MuJoCo's
state alone: the hand's grip force :math:`F` (the ``connect`` equality rows of ``efc_force``,
:class:`wallclimb.control.grip_load.GripLoad`), the palm's grip point :math:`p`, the wrist's
and shoulder's joint anchors :math:`q` and axes :math:`a` (the wrist's hinge axis; the shoulder's
three actuator axes :math:`R g_k`, its body frame times the actuator's gear), and the actuators'
``actuator_force``. The moment a joint must hold for the hand to carry :math:`F` with the limb at
rest is the Jacobian-transpose torque

.. math:: \\tau = a \\cdot \\big((p - q) \\times F\\big)

which the joint cannot supply beyond its strength :math:`\\bar\\tau`. Per grip pattern (``R L r l``
for the holding right / left hand and foot, ``-`` for a free one) it prints, for each hand: the
share of the run in that pattern, the median :math:`|F|` in body weights, the median static moment
at the wrist and at the shoulder's flexion and abduction against their strengths, the share of the
pattern's ticks at which MuJoCo's actuator force is at the strength (99.9 %), the shoulder's
distance from its grip along the wall's normal and sideways, and the wrist angle.

Two figures follow. *One-hand floor*: while one hand alone holds, its grip carries about the body
weight :math:`m g`; the shoulder's static moment :math:`d\\,|F_z|` (:math:`d` the shoulder's distance
from the wall plane through the grip) stays within the flexion strength only for
:math:`d \\le \\bar\\tau / (m g)`, printed beside the measured :math:`d`. *Hang start*: the wrist's
angle at the first tick of every stretch on both hands alone (the pose the hang starts from).
"""

from __future__ import annotations

import argparse
import collections
from collections.abc import Sequence

import mujoco
import numpy as np

from wallclimb.climbing.loader import load_strategy
from wallclimb.control.grip_load import GripLoad
from wallclimb.model.anthropometry import BodyDimensions
from wallclimb.model.climber import GRAVITY_MPS2
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation


def static_moments(
    model: mujoco.MjModel, data: mujoco.MjData, point: np.ndarray, force: np.ndarray, actuators: Sequence[int]
) -> np.ndarray:
    """Moments :math:`\\tau_k = a_k \\cdot ((p - q_k) \\times F)` of ``force`` at ``point`` about joint actuators.

    :math:`q_k` is the actuator's joint anchor, :math:`a_k` its world axis: a hinge's ``xaxis``, a ball
    joint's body frame times the actuator's gear. This is the actuator's row of the Jacobian transpose
    (``tests/test_hang_floor.py`` checks it against ``mj_applyFT`` and ``actuator_moment``).
    """
    out = np.zeros(len(actuators))
    for k, a in enumerate(actuators):
        j = int(model.actuator_trnid[a, 0])
        if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_BALL:
            axis = data.xmat[model.jnt_bodyid[j]].reshape(3, 3) @ model.actuator_gear[a, :3]
        else:
            axis = data.xaxis[j] * model.actuator_gear[a, 0]
        out[k] = float(axis @ np.cross(point - data.xanchor[j], force))
    return out


COLUMNS = (
    "F",
    "wrist",
    "wrist_req",
    "sh_flex",
    "flex_req",
    "sh_abd",
    "at_wrist",
    "at_flex",
    "at_abd",
    "normal",
    "lateral",
    "wrist_deg",
)


def main() -> None:
    """Run one climb and print the per-pattern moments and the floors."""
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("strategy")
    p.add_argument("--height", type=float, default=1.75)
    p.add_argument("--mass", type=float, default=70.0)
    p.add_argument("--duration", type=float, default=30.0)
    a = p.parse_args()
    cfg = SimulationConfig(
        strategy=load_strategy(a.strategy), duration_s=a.duration, body=BodyDimensions(a.height, a.mass)
    )
    sim = ClimbSimulation(cfg)
    m, d, c = sim.model, sim.data, sim.controller
    climber = c.climber
    weight_n = climber.total_mass_kg * GRAVITY_MPS2
    load = GripLoad(climber)
    normal = c.support.normal
    lateral = c.support.lateral
    limit = m.actuator_forcerange[:, 1]

    def act(name: str) -> int:
        return int(m.actuator(name).id)

    arms = []
    for side in ("right", "left"):
        w, sf, sa = act(f"{side}_wrist_flex"), act(f"{side}_shoulder_flex"), act(f"{side}_shoulder_abd")
        arms.append((w, sf, sa, int(m.actuator_trnid[w, 0]), int(m.actuator_trnid[sf, 0])))
    rows: dict[tuple[str, int], list[list[float]]] = collections.defaultdict(list)
    pattern_ticks: collections.Counter[str] = collections.Counter()
    hang_starts: list[float] = []
    one_hand_levers: list[float] = []
    previous = ""
    n = 0
    n_ticks = round(a.duration / cfg.control_dt_s)
    while n < n_ticks and sim.advance():
        n += 1
        holding = c.holding
        pattern = "".join("RLrl"[k] if holding[k] else "-" for k in range(4))
        pattern_ticks[pattern] += 1
        if pattern == "RL--" and previous != "RL--":
            hang_starts.append(float(np.degrees(d.qpos[m.jnt_qposadr[arms[0][3]]])))
        previous = pattern
        load.update(d)
        forces = load.grip_n
        for i, (w, sf, sa, jw, js) in enumerate(arms):
            if not holding[i]:
                continue
            grip = d.site_xpos[climber.effectors[i].grip_world_sites[0]]
            f, f_req = forces[i], c.hot.grip_force[i]
            wrist, flex, abd = static_moments(m, d, grip, f, (w, sf, sa))
            wrist_req, flex_req = static_moments(m, d, grip, f_req, (w, sf))
            offset = d.xanchor[js] - grip
            at = [float(abs(d.actuator_force[k]) >= 0.999 * limit[k]) for k in (w, sf, sa)]
            rows[(pattern, i)].append(
                [
                    float(np.linalg.norm(f)) / weight_n,
                    abs(wrist),
                    abs(wrist_req),
                    abs(flex),
                    abs(flex_req),
                    abs(abd),
                    *at,
                    abs(float(offset @ normal)),
                    abs(float(offset @ lateral)),
                    float(np.degrees(d.qpos[m.jnt_qposadr[jw]])),
                ]
            )
            if pattern.count("-") == 3:
                one_hand_levers.append(abs(float(offset @ normal)))
    print(f"{a.strategy} {a.height} m / {a.mass} kg: {n} ticks, {d.time:.1f} s, body weight {weight_n:.0f} N")
    w, sf, sa = arms[0][:3]
    print(f"strengths: wrist {limit[w]:.1f}, shoulder flexion {limit[sf]:.1f}, abduction {limit[sa]:.1f} N m")
    for (pattern, i), values in sorted(rows.items(), key=lambda kv: -len(kv[1])):
        if len(values) < 20:
            continue
        v = dict(zip(COLUMNS, np.array(values).T, strict=True))
        med = {k: float(np.median(x)) for k, x in v.items()}
        print(
            f"{pattern} {'right' if i == 0 else 'left'} hand, {100 * pattern_ticks[pattern] / n:.1f} % of the run: "
            f"|F| {med['F']:.2f} bw; static moment (median) of the real force: wrist {med['wrist']:.1f}, shoulder "
            f"flexion {med['sh_flex']:.0f}, abduction {med['sh_abd']:.0f} N m; of the support's request: wrist "
            f"{med['wrist_req']:.1f}, flexion {med['flex_req']:.0f} N m; at the strength (actuator_force) wrist "
            f"{100 * v['at_wrist'].mean():.0f} %, flexion {100 * v['at_flex'].mean():.0f} %, abduction "
            f"{100 * v['at_abd'].mean():.0f} % of these ticks; shoulder from its grip {med['normal']:.3f} m along "
            f"the wall's normal, {med['lateral']:.3f} m sideways; wrist {med['wrist_deg']:.0f} deg"
        )
    if one_hand_levers:
        print(
            f"one-hand floor: shoulder {np.median(one_hand_levers):.3f} m from the wall plane (median), "
            f"at most {limit[sf] / weight_n:.3f} m for one body weight within the flexion strength"
        )
    if hang_starts:
        q = np.percentile(hang_starts, [0, 50, 100])
        print(
            f"hang start on both hands ({len(hang_starts)} hangs): right wrist at {q[0]:.0f} / {q[1]:.0f} / "
            f"{q[2]:.0f} deg (min / median / max)"
        )


if __name__ == "__main__":
    main()
