"""Gymnasium environment ``wallclimb/Climb-v0`` (PyPI ``gymnasium``, extra ``wallclimb[gym]``).

``import wallclimb.gym`` registers it::

    import gymnasium as gym
    import wallclimb.gym  # noqa: F401

    env = gym.make("wallclimb/Climb-v0", strategy="crosswise", duration_s=30.0)

Spaces, reward and episode ends: :mod:`wallclimb.gym.env`.
"""

from __future__ import annotations

from wallclimb.simulation.executor import require

ENV_ID = "wallclimb/Climb-v0"

_gym = require("gymnasium", "gym")
if ENV_ID not in _gym.registry:
    _gym.register(id=ENV_ID, entry_point="wallclimb.gym.env:ClimbEnv")

__all__ = ["ENV_ID"]
