"""Effort-optimal grip-load distribution (``control/grip_distribution.py``, the effort solve of
``control/support.py``): its forces minimise the documented objective within the grips' limits.

Truth: the objective and the constraints evaluated here from MuJoCo alone (``mj_jac`` at each grip
point, ``mj_jacSubtreeCom`` for gravity, the actuator moment matrix, cross products for the wrench),
its gradient by central finite differences, and the Karush-Kuhn-Tucker conditions of the problem:
at the optimum the gradient is balanced by non-negative multipliers of the active constraints.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from _climber_helpers import fresh_model, keyframe_data, moment_matrix
from oracles.support import SupportOracle
from wallclimb.control.grip_distribution import EffectorLimit
from wallclimb.control.support import GripSupport, SupportGains
from wallclimb.model.climber import ClimberModel

NORMAL = np.array([-1.0, 0.0, 0.0])  # out of the free wall, towards the climber
UP = np.array([0.0, 0.0, 1.0])
LATERAL = np.array([0.0, 1.0, 0.0])
UNCAPPED = SupportGains(hand_cap_bw=math.inf, foot_cap_bw=math.inf)


def _state(seed: int) -> tuple[mujoco.MjModel, mujoco.MjData, ClimberModel]:
    model = fresh_model()
    data = keyframe_data(model)
    rng = np.random.default_rng(seed)
    mujoco.mj_integratePos(model, data.qpos, rng.normal(scale=0.05, size=model.nv), 1.0)
    data.qvel[:] = rng.normal(scale=0.3, size=model.nv)
    mujoco.mj_forward(model, data)
    return model, data, ClimberModel(model)


class _Problem:
    """The documented objective and constraints, computed from MuJoCo for one state and layout."""

    def __init__(
        self, model: mujoco.MjModel, data: mujoco.MjData, climber: ClimberModel, support: GripSupport, holding
    ):
        self.m, self.d, self.c, self.s = model, data, climber, support
        layout = support.layout(holding)
        self.layout = layout
        self.points = np.array(layout.points)
        self.owner = np.array(layout.point_effector)
        self.bodies = [body for _, body, first, count in layout.groups for _ in range(count)]
        self.moment = moment_matrix(model, data)
        jac = np.zeros((3, model.nv))
        mujoco.mj_jacSubtreeCom(model, data, jac, climber.root_body)
        self.tau_g = self.moment @ (float(model.body_mass.sum()) * -model.opt.gravity[2] * jac[2])
        self.jacs = []
        for p, body in zip(self.points, self.bodies, strict=True):
            jp = np.zeros((3, model.nv))
            mujoco.mj_jac(model, data, jp, None, p, body)
            self.jacs.append(jp)
        self.b = np.array(SupportOracle(support).desired_wrench(data))
        self.com = data.subtree_com[climber.root_body].copy()
        self.limit = model.actuator_forcerange[:, 1]
        self.weight = float(model.body_mass.sum()) * -model.opt.gravity[2]

    def torques(self, f: np.ndarray) -> np.ndarray:
        qfrc = -sum(j.T @ fk for j, fk in zip(self.jacs, f.reshape(-1, 3), strict=True))
        return self.tau_g + self.moment @ qfrc

    def objective(self, f: np.ndarray) -> float:
        f = f.reshape(-1, 3)
        wrench = np.concatenate(
            [f.sum(axis=0), sum(np.cross(p - self.com, fk) for p, fk in zip(self.points, f, strict=True))]
        )
        effort = float(np.sum((self.torques(f) / self.limit) ** 2))
        g = self.s.gains
        pri = np.array([g.posture_priority] * 2 + [g.support_priority] + [g.moment_priority] * 3)
        scale = np.array([self.weight] * 3 + [self.weight * 1.0] * 3)
        return (
            effort
            + float(np.sum((pri * (wrench - self.b) / scale) ** 2))
            + g.force_regularisation * float(np.sum((f / self.weight) ** 2))
        )

    def gradient(self, f: np.ndarray, h: float = 1.0) -> np.ndarray:
        out = np.zeros(f.size)
        for i in range(f.size):
            e = np.zeros(f.size)
            e[i] = h
            out[i] = (self.objective(f + e) - self.objective(f - e)) / (2 * h)
        return out

    def totals(self, f: np.ndarray) -> dict[int, np.ndarray]:
        f = f.reshape(-1, 3)
        return {int(e): f[self.owner == e].sum(axis=0) for e in np.unique(self.owner)}

    def constraints(self, f: np.ndarray, limits: list[EffectorLimit]) -> list[tuple[float, np.ndarray]]:
        """``(g, dg/df)`` of every constraint ``g <= 0``, written from the ledge and cap rules."""
        out = []
        for e, total in self.totals(f).items():
            mask = np.repeat(self.owner == e, 3).astype(float)

            def on_points(direction: np.ndarray, mask: np.ndarray = mask) -> np.ndarray:
                return mask * np.tile(direction, len(self.owner))

            lim = limits[e]
            mu = lim.ledge_friction
            if mu is not None:
                fn, fu, fy = total @ NORMAL, total @ UP, total @ LATERAL
                out.append((-fn, on_points(-NORMAL)))
                out.append((-fu - mu * fn, on_points(-UP - mu * NORMAL)))
                out.append((fy - mu * (fn + fu), on_points(LATERAL - mu * (NORMAL + UP))))
                out.append((-fy - mu * (fn + fu), on_points(-LATERAL - mu * (NORMAL + UP))))
            if math.isfinite(lim.cap_n):
                mag = float(np.linalg.norm(total))
                out.append((mag - lim.cap_n, on_points(total / mag)))
        return out


def _solution(problem: _Problem) -> np.ndarray:
    return np.array(SupportOracle(problem.s).effort_forces(problem.d, problem.layout)).ravel()


HOLDING = [(True, True, True, True), (False, True, True, True), (True, True, False, True), (False, False, True, True)]


@pytest.mark.parametrize("holding", HOLDING)
@pytest.mark.parametrize("seed", [0, 1])
def test_unconstrained_solution_is_the_objectives_minimum(holding: tuple[bool, ...], seed: int) -> None:
    model, data, climber = _state(seed)
    support = GripSupport(climber, UNCAPPED)
    p = _Problem(model, data, climber, support, holding)
    f = _solution(p)
    grad0 = np.linalg.norm(p.gradient(np.zeros_like(f)))
    assert np.linalg.norm(p.gradient(f)) < 1e-6 * grad0
    # and it is a minimum: any step away costs more
    rng = np.random.default_rng(seed)
    for _ in range(5):
        assert p.objective(f + rng.normal(scale=5.0, size=f.size)) > p.objective(f)


@pytest.mark.parametrize("holding", HOLDING)
@pytest.mark.parametrize("seed", [0, 2])
def test_limited_solution_meets_the_kkt_conditions(holding: tuple[bool, ...], seed: int) -> None:
    """Feet on ledges (push only, friction 0.5), hands capped at 0.25 body weights, feet at 0.6."""
    model, data, climber = _state(seed)
    support = GripSupport(climber, SupportGains(hand_cap_bw=0.25, foot_cap_bw=0.6))
    holds = [None, None, EffectorLimit(ledge_friction=0.5), EffectorLimit(ledge_friction=0.5)]
    support.set_limits(holds, NORMAL, UP)
    p = _Problem(model, data, climber, support, holding)
    f = _solution(p)
    weight = p.weight
    cons = p.constraints(f, support.limits)
    values = np.array([g for g, _ in cons])
    assert values.max() < 3e-3 * weight  # feasible (the caps by cutting planes: within 0.3 % of the weight)
    active = [dg for g, dg in cons if g > -1e-3 * weight]
    assert active, "the limits chosen must bind, or this test proves nothing"
    grad = p.gradient(f)
    a = np.array(active).T
    lam, *_ = np.linalg.lstsq(a, -grad, rcond=None)
    scale = np.linalg.norm(p.gradient(np.zeros_like(f)))
    assert lam.min() > -1e-2 * np.abs(lam).max()  # multipliers of <= constraints are non-negative
    assert np.linalg.norm(grad + a @ lam) < 1e-3 * scale  # stationarity of the Lagrangian
    # the limits cost something: the limited optimum is worse than the unconstrained one
    free = GripSupport(climber, UNCAPPED)
    assert p.objective(f) > p.objective(_solution(_Problem(model, data, climber, free, holding)))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_effort_solution_needs_less_effort_than_least_norm(seed: int) -> None:
    """At the same state, the effort solve's joint torques are smaller relative to strength than those of
    the paper-style least-norm distribution (weighted toward the feet), for the same wrench (within 1 %)."""
    model, data, climber = _state(seed)
    holding = (True, True, True, True)
    effort = GripSupport(climber, UNCAPPED)
    least = GripSupport(climber, SupportGains(distribution="least-norm"))
    p = _Problem(model, data, climber, effort, holding)
    f_eff = _solution(p)
    f_ln = np.array(least.layout(holding).forces(p.com.tolist(), p.b.tolist())).ravel()
    ratio_eff = np.sum((p.torques(f_eff) / p.limit) ** 2)
    ratio_ln = np.sum((p.torques(f_ln) / p.limit) ** 2)
    assert ratio_eff < 0.9 * ratio_ln
    np.testing.assert_allclose(f_eff.reshape(-1, 3).sum(axis=0), p.b[:3], atol=0.01 * p.weight)


def test_bad_support_gains_are_refused() -> None:
    from wallclimb.errors import InvalidParameterError

    for kwargs in ({"distribution": "magic"}, {"hand_cap_bw": 0.0}, {"hold_margin": 1.5}):
        with pytest.raises(InvalidParameterError):
            SupportGains(**kwargs)
