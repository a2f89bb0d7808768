"""wallclimb: physics-based vertical wall climbing (state machines, strategy manager, PD + JT control) on MuJoCo."""

from __future__ import annotations

from wallclimb.outputs.gl import configure_default as _configure_gl

_configure_gl()  # MUJOCO_GL=egl by default on Linux: must happen before anything imports mujoco

__version__ = "0.1.0"

__all__ = ["__version__"]
