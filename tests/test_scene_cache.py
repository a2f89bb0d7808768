"""The per-process scene cache: built once per body, every run bit-identical to a freshly built one."""

from __future__ import annotations

import numpy as np

from wallclimb.climbing.loader import load_strategy
from wallclimb.model.anthropometry import BodyDimensions
from wallclimb.model.builder import SceneSpec, build_scene
from wallclimb.simulation.config import SimulationConfig
from wallclimb.simulation.scene_cache import cache_info, clear_cache, prepared_scene
from wallclimb.simulation.simulator import ClimbSimulation


def _run(body: BodyDimensions) -> tuple[ClimbSimulation, dict[str, np.ndarray]]:
    sim = ClimbSimulation(SimulationConfig(strategy=load_strategy("crosswise"), duration_s=1.5, body=body))
    sim.run(out_dir=None)
    return sim, {"qpos": sim.data.qpos.copy(), "qvel": sim.data.qvel.copy()}


def test_a_body_is_built_once_and_reused_bit_identically() -> None:
    clear_cache()
    body = BodyDimensions(1.75, 70.0)
    sim1, first = _run(body)
    assert cache_info() == (0, 1)
    sim2, second = _run(body)
    assert cache_info() == (1, 1)
    for k in first:
        assert first[k].tobytes() == second[k].tobytes(), k
    _run(BodyDimensions(1.6, 55.0))
    assert cache_info() == (1, 2)
    # Runs move their grips (model.site_pos), but only on their own copy: the cached model still
    # equals a fresh compilation of the same scene.
    assert not np.array_equal(sim1.model.site_pos, sim1.scene.model.site_pos)
    fresh = build_scene(SceneSpec(body=body, timestep_s=2e-3)).model
    cached = prepared_scene(SceneSpec(body=body, timestep_s=2e-3)).scene.model
    np.testing.assert_array_equal(cached.site_pos, fresh.site_pos)
    np.testing.assert_array_equal(cached.key_qpos, fresh.key_qpos)
    assert sim1.model is not sim2.model


def test_a_route_scene_is_cached_per_route_and_angle_and_runs_bit_identically() -> None:
    from wallclimb.routes import load_route

    def run(route: str, angle: float) -> tuple[bytes, dict[str, object]]:
        config = SimulationConfig(
            strategy=load_strategy("crosswise"), duration_s=0.8, route=load_route(route), wall_angle_deg=angle
        )
        sim = ClimbSimulation(config)
        s = sim.run(out_dir=None)
        return sim.data.qpos.tobytes(), {k: v for k, v in s.items() if k not in ("wall_time_s", "real_time_factor")}

    # A route run looks its scene up twice (the start's floor check, then the run): the misses are the builds.
    clear_cache()
    first = run("ladder", 10.0)  # built here: the truth of an uncached run
    assert cache_info() == (1, 1)
    assert run("ladder", 10.0) == first
    assert cache_info() == (3, 1)
    run("ladder", -10.0)  # another angle: another scene
    run("beginner", 10.0)
    assert cache_info()[1] == 3
