"""Per-process cache of the compiled scene, start keyframe and PD gains of a body (and route).

A sweep or an optimisation runs many short simulations of the same body in one worker process. The
scene (two MJCF passes, the start-pose solve, two compilations) and the size-scaled gains depend only
on :class:`~wallclimb.model.builder.SceneSpec` (body, wall, step, and on a route its holds and start
grips), so they are built once per worker and every run gets its own *copy* of the compiled model
(runs mutate the model: grips move their world sites). A copy holds the same numbers as a fresh
compilation, so a cached run is bit-identical to an uncached one (``tests/test_scene_cache.py``).
The least recently used of more than :data:`CACHE_SIZE` scenes is dropped.
"""

from __future__ import annotations

import copy
from collections import OrderedDict
from collections.abc import Hashable
from dataclasses import dataclass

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


_cache: OrderedDict[Hashable, PreparedScene] = OrderedDict()
_stats = [0, 0]  # hits, misses


def _key(spec: SceneSpec) -> Hashable:
    """``spec`` as a dictionary key (its start grips, a mapping, as sorted items)."""
    grips = None if spec.start_grips is None else tuple(sorted(spec.start_grips.items()))
    return (spec.body, spec.wall, spec.layout, spec.timestep_s, spec.holds_xml, grips)


def prepared_scene(spec: SceneSpec) -> PreparedScene:
    """The scene of ``spec`` with size-scaled gains, built on the first call in this process.

    Raises what :func:`~wallclimb.model.builder.build_scene` raises (``RuntimeError`` when the start
    pose cannot reach its grips); nothing is cached then.
    """
    key = _key(spec)
    hit = _cache.get(key)
    if hit is not None:
        _cache.move_to_end(key)
        _stats[0] += 1
        return hit
    _stats[1] += 1
    scene = build_scene(spec)
    gains = reference_scaled_gains(scene.model, *size_scaled_reference_gains(spec.body))
    apply_gains(scene.model, gains)
    _cache[key] = prepared = PreparedScene(scene, gains)
    if len(_cache) > CACHE_SIZE:
        _cache.popitem(last=False)
    return prepared


def cache_info() -> tuple[int, int]:
    """(hits, misses) of this process's cache."""
    return _stats[0], _stats[1]


def clear_cache() -> None:
    """Forget every cached scene (tests)."""
    _cache.clear()
    _stats[0] = _stats[1] = 0
