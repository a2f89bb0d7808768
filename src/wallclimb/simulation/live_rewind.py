"""Rewind a live climb: exact checkpoints of the whole simulation, taken from the outside.

A checkpoint holds everything the next tick depends on:

- MuJoCo's integration state (``mj_getState`` with ``mjSTATE_INTEGRATION``: time, ``qpos``, ``qvel``,
  activations, the solver's warm start, mocap, and the user inputs ``ctrl``, ``qfrc_applied``,
  ``xfrc_applied`` and ``eq_active``, which the grips switch), which is all ``mj_step`` reads;
- the model fields the controller moves while it climbs (:data:`MUTABLE_MODEL_FIELDS`: the world grip
  sites, placed on each grip);
- the state of every Python object the simulation reaches (controller, state machines, strategy
  manager, timers, ramps, grips, meters, metrics; frozen dataclasses, which cannot change, are
  skipped), captured *in place*: each object's attributes, each
  container's items, each NumPy array's values and each ctypes structure's bytes (the C hot path's
  state and the buffers it points into). Restoring writes those values back into the same objects,
  so every pointer the C hot path holds into them, and every NumPy view of MuJoCo's arrays, stays
  valid.

Nothing here knows the controller's classes: the capture walks the object graph, so it follows the
controller through any redesign. ``tests/test_studio_rewind.py`` checks that a climb restored from a
checkpoint continues bit for bit as the uninterrupted climb.
"""

from __future__ import annotations

import ctypes
import enum
import types
from collections import deque
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

STATE_SPEC = mujoco.mjtState.mjSTATE_INTEGRATION
"""What ``mj_getState`` copies: the full physics state plus the user inputs (controls, applied forces,
equality switches)."""
MUTABLE_MODEL_FIELDS: tuple[str, ...] = ("site_pos",)
"""Model arrays the controller changes during a climb (a grip moves its world site onto the grip point)."""

_ATOMS = (int, float, complex, bool, str, bytes, type(None), range, slice)
_OPAQUE = (
    types.FunctionType,
    types.BuiltinFunctionType,
    types.MethodType,
    types.ModuleType,
    type,
    enum.Enum,
    mujoco.MjModel,
    mujoco.MjData,
)


@dataclass(frozen=True)
class Checkpoint:
    """The state of a simulation at one tick (see the module docstring)."""

    time_s: float
    ticks: int
    physics: np.ndarray
    model_fields: tuple[np.ndarray, ...]
    objects: tuple[tuple[Any, Any], ...]
    """``(object, its captured state)`` for every mutable object reached."""
    extra: Any = None
    """What the owner keeps beside (the live session's push, pushes made, edit log length)."""


def capture(sim: Any, extra: Any = None) -> Checkpoint:
    """A checkpoint of ``sim`` (a :class:`~wallclimb.simulation.simulator.ClimbSimulation`) now."""
    model, data = sim.model, sim.data
    physics = np.empty(mujoco.mj_stateSize(model, STATE_SPEC))
    mujoco.mj_getState(model, data, physics, STATE_SPEC)
    fields = tuple(np.array(getattr(model, name), copy=True) for name in MUTABLE_MODEL_FIELDS)
    skip = {id(model), id(data), id(getattr(sim, "scene", None))}
    objects: list[tuple[Any, Any]] = []
    seen: set[int] = set(skip)
    stack: list[Any] = [sim]
    while stack:
        obj = stack.pop()
        if id(obj) in seen:
            continue
        seen.add(id(obj))
        state, children = _state_of(obj)
        if state is not None:
            objects.append((obj, state))
        stack.extend(c for c in children if not isinstance(c, _ATOMS) and id(c) not in seen)
    return Checkpoint(float(data.time), int(sim.ticks), physics, fields, tuple(objects), extra)


def restore(sim: Any, checkpoint: Checkpoint) -> None:
    """Put ``sim`` back into the state of ``checkpoint`` (the same objects, their old values)."""
    for obj, state in checkpoint.objects:
        _put(obj, state)
    model, data = sim.model, sim.data
    for name, values in zip(MUTABLE_MODEL_FIELDS, checkpoint.model_fields, strict=True):
        getattr(model, name)[...] = values
    mujoco.mj_setState(model, data, checkpoint.physics, STATE_SPEC)
    # The derived quantities (body poses, contacts) for a viewer; the next mj_step recomputes them all
    # from the state, so this does not change the climb. The state is set again in case the forward
    # pass touched anything of it.
    mujoco.mj_forward(model, data)
    mujoco.mj_setState(model, data, checkpoint.physics, STATE_SPEC)


def _state_of(obj: Any) -> tuple[Any, list[Any]]:
    """``(captured state or None, objects it refers to)``."""
    if isinstance(obj, np.ndarray):
        if obj.dtype == object:
            return (obj.copy() if obj.flags.writeable else None), list(obj.ravel())
        return (obj.copy() if obj.flags.writeable else None), []
    if isinstance(obj, (ctypes.Structure, ctypes.Union, ctypes.Array)):
        return ctypes.string_at(ctypes.addressof(obj), ctypes.sizeof(obj)), []
    if isinstance(obj, (*_OPAQUE, ctypes._SimpleCData)) or _frozen(obj):
        return None, []
    if isinstance(obj, list):
        return ("list", list(obj)), list(obj)
    if isinstance(obj, deque):
        return ("deque", list(obj)), list(obj)
    if isinstance(obj, dict):
        return ("dict", dict(obj)), list(obj.values())
    if isinstance(obj, set):
        return ("set", set(obj)), list(obj)
    if isinstance(obj, (tuple, frozenset)):
        return None, list(obj)
    attrs: dict[str, Any] = {}
    if hasattr(obj, "__dict__"):
        attrs.update(vars(obj))
    for cls in type(obj).__mro__:
        for name in getattr(cls, "__slots__", ()):
            if name not in ("__dict__", "__weakref__") and hasattr(obj, name):
                attrs[name] = getattr(obj, name)
    if not attrs:
        return None, []
    return ("attrs", attrs), list(attrs.values())


def _frozen(obj: Any) -> bool:
    """A frozen dataclass (configuration, strategy, model indices): nothing in it changes during a climb."""
    params = getattr(type(obj), "__dataclass_params__", None)
    return params is not None and bool(params.frozen)


def _put(obj: Any, state: Any) -> None:
    if isinstance(obj, np.ndarray):
        obj[...] = state
        return
    if isinstance(state, bytes):
        ctypes.memmove(ctypes.addressof(obj), state, len(state))
        return
    kind, values = state
    if kind == "list":
        obj[:] = values
    elif kind == "deque":
        obj.clear()
        obj.extend(values)
    elif kind in ("dict", "set"):
        obj.clear()
        obj.update(values)
    else:
        if hasattr(obj, "__dict__"):
            own = vars(obj)
            own.clear()
            own.update({k: v for k, v in values.items() if not _is_slot(obj, k)})
        for name, value in values.items():
            if _is_slot(obj, name):
                object.__setattr__(obj, name, value)


def _is_slot(obj: Any, name: str) -> bool:
    return any(name in getattr(cls, "__slots__", ()) for cls in type(obj).__mro__)
