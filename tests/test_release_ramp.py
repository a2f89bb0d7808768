"""The controller's ``release_ramp_s`` (``ControllerConfig``): the load leaves a grip before the grip lets go.

Truth: MuJoCo's own constraint forces. The force each grip's ``connect`` equalities put on its
effector is ``efc_force`` of their rows (:class:`~wallclimb.control.grip_load.GripLoad`, checked
against Newton's law in ``tests/test_grip_forces.py``). crosswise lets its left hand and right foot
go 0.5 s after the start; with ``release_ramp_s = 0.15`` (the default) the real force on those two grips in the
last tick before the release must be well under what it is with ``release_ramp_s = 0``, and the
grip that stays (the right hand) must not take a jump of load at the release tick. With the
least-norm split (route mode's controller) the value must change nothing at all.
"""

from __future__ import annotations

import numpy as np
import pytest

from wallclimb.climbing.loader import builtin_text, load_strategy, parse_strategy
from wallclimb.control.config import PRESETS
from wallclimb.control.grip_load import GripLoad
from wallclimb.control.pd import TWO_GRIP_TRUNK_BOUNDS
from wallclimb.errors import InvalidParameterError, StrategyError
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.simulator import ClimbSimulation

SECONDS = 0.6
"""crosswise's first release (left hand and right foot) comes 0.5 s after the start."""


def _run(release_ramp_s: float, grip_distribution: str = "effort") -> tuple[np.ndarray, np.ndarray]:
    """Per control tick: who holds (4 bools) and the real grip force on each effector (body weights)."""
    sim = ClimbSimulation(
        SimulationConfig(
            strategy=load_strategy("crosswise"),
            duration_s=SECONDS,
            grip_distribution=grip_distribution,
            controller=PRESETS["default"].with_values(release_ramp_s=release_ramp_s),
        )
    )
    c, d = sim.controller, sim.data
    load = GripLoad(c.climber)
    weight_n = c.climber.total_mass_kg * 9.81
    holding, force = [], []
    for _ in range(round(SECONDS / sim.config.control_dt_s)):
        assert sim.step_tick()
        load.update(d)
        holding.append(c.holding.copy())
        force.append(np.linalg.norm(load.grip_n, axis=1) / weight_n)
    return np.array(holding), np.array(force)


def _release_tick(holding: np.ndarray) -> int:
    """First tick without the left hand's grip (right hand, left hand, right foot, left foot)."""
    gone = np.flatnonzero(~holding[:, 1])
    assert gone.size, "the left hand never let go"
    assert not holding[gone[0], 2], "crosswise releases the left hand and the right foot together"
    return int(gone[0])


def test_the_load_leaves_the_grips_before_they_let_go() -> None:
    h_ramp, f_ramp = _run(0.15)
    h_step, f_step = _run(0.0)
    k_ramp, k_step = _release_tick(h_ramp), _release_tick(h_step)
    before_ramp = f_ramp[k_ramp - 1, 1] + f_ramp[k_ramp - 1, 2]
    before_step = f_step[k_step - 1, 1] + f_step[k_step - 1, 2]
    assert before_ramp < 0.5 * before_step, (before_ramp, before_step)
    # The right hand stays: the load it takes at the release tick (a couple of ticks to settle).
    jump_ramp = abs(f_ramp[k_ramp + 2, 0] - f_ramp[k_ramp - 1, 0])
    jump_step = abs(f_step[k_step + 2, 0] - f_step[k_step - 1, 0])
    assert jump_ramp < 0.5 * jump_step, (jump_ramp, jump_step)
    # 0.2 s before the release, outside the ramp, both runs are still the same climb.
    assert f_ramp[k_ramp - 100, 1] == pytest.approx(f_step[k_step - 100, 1], rel=1e-6)


def test_the_least_norm_split_ignores_the_release_ramp() -> None:
    h_ramp, f_ramp = _run(0.15, "least-norm")
    h_step, f_step = _run(0.0, "least-norm")
    assert (h_ramp == h_step).all()
    np.testing.assert_array_equal(f_ramp, f_step)


def test_release_ramp_is_a_validated_timing() -> None:
    assert PRESETS["default"].release_ramp_s == pytest.approx(0.15)
    for bad in (-0.1, 2.5, float("nan")):
        with pytest.raises(InvalidParameterError, match=r"release_ramp_s"):
            PRESETS["default"].with_values(release_ramp_s=bad)
    with pytest.raises(StrategyError, match=r"defaults\.release_ramp .*ControllerConfig\.release_ramp_s"):
        parse_strategy(builtin_text("crosswise").replace("[defaults]", "[defaults]\nrelease_ramp = 0.15"))


def test_the_trunk_is_compliant_from_the_start_of_the_unloading() -> None:
    """While a diagonal pair is unloaded (the last 0.15 s before it lets go) only the other pair
    carries the load: the spine's springs keep the two-grip bound (MuJoCo's actuator force, as in
    ``tests/test_compliant_holding.py``). Without the ramp they exceed it before crosswise's second
    release (1.86 s; at the first, from the start pose, the spine's spring is near zero)."""
    from _spring_probe import springs

    seconds = 2.0

    def worst_before_second_release(release_ramp_s: float) -> float:
        controller = PRESETS["default"].with_values(release_ramp_s=release_ramp_s)
        sim = ClimbSimulation(
            SimulationConfig(strategy=load_strategy("crosswise"), duration_s=seconds, controller=controller)
        )
        acts = [sim.model.actuator(n).id for n in TWO_GRIP_TRUNK_BOUNDS]
        rows = [
            (h, np.where(clamped[acts], 0.0, np.abs(spring[acts]) - slack[acts]))
            for h, _, spring, slack, clamped in springs(sim, seconds)
        ]
        held = np.array([h.sum() for h, _ in rows])
        releases = np.flatnonzero((held[:-1] == 4) & (held[1:] == 2)) + 1
        assert len(releases) >= 2, releases
        k = int(releases[1])
        window = round(0.15 / sim.config.control_dt_s)
        return max(float(r.max()) for _, r in rows[k - window + 1 : k])

    bound = max(TWO_GRIP_TRUNK_BOUNDS.values())
    assert worst_before_second_release(0.15) <= bound
    assert worst_before_second_release(0.0) > bound + 0.05
