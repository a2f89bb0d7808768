"""Per-process cache of the compiled scene, start keyframe and PD gains of a body.

A sweep or an optimisation runs many short simulations of the same body in one worker process. The
scene (two MJCF passes, the start-pose solve, two compilations) and the size-scaled gains depend only
on :class:`~wallclimb.model.builder.SceneSpec`, so they are built once per worker and every run gets
its own *copy* of the compiled model (runs mutate the model: grips move their world sites). A copy
holds the same numbers as a fresh compilation, so a cached run is bit-identical to an uncached one
(``tests/test_scene_cache.py``).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from functools import lru_cache

import mujoco

from wallclimb.control.pd import apply_gains, reference_scaled_gains, size_scaled_reference_gains
from wallclimb.model.builder import BuiltScene, SceneSpec, build_scene

CACHE_SIZE = 16
"""Bodies kept per process (a sweep's grid of bodies fits; each entry is well under 1 MiB)."""


@dataclass(frozen=True)
class PreparedScene:
    """A built scene with its PD gains already written into the model."""

    scene: BuiltScene
    gains: dict[str, tuple[float, float]]
    """``{dof: (kp, kd)}`` written into ``scene.model``."""

    def model_copy(self) -> mujoco.MjModel:
        """A private copy of the compiled model (with gains and keyframe) for one run."""
        return copy.copy(self.scene.model)


@lru_cache(maxsize=CACHE_SIZE)
def prepared_scene(spec: SceneSpec) -> PreparedScene:
    """The scene of ``spec`` with size-scaled gains, built on the first call in this process."""
    scene = build_scene(spec)
    gains = reference_scaled_gains(scene.model, *size_scaled_reference_gains(spec.body))
    apply_gains(scene.model, gains)
    return PreparedScene(scene, gains)


def cache_info() -> tuple[int, int]:
    """(hits, misses) of this process's cache."""
    info = prepared_scene.cache_info()
    return info.hits, info.misses


def clear_cache() -> None:
    """Forget every cached scene (tests)."""
    prepared_scene.cache_clear()
