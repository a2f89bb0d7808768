"""Headless OpenGL for MuJoCo's renderer: EGL first, OSMesa as the fallback.

MuJoCo picks its OpenGL backend from ``MUJOCO_GL`` once, when ``mujoco`` is first imported, so
:func:`configure_default` runs from ``wallclimb/__init__.py`` (before anything imports ``mujoco``)
and makes EGL the default on Linux. When the backend in use cannot create a context, the video is
rendered in a child process with the next backend of :data:`BACKENDS` (see
:mod:`wallclimb.outputs.video`). ``scripts/install-render-deps.sh`` installs the system libraries.
"""

from __future__ import annotations

import os
import sys

BACKENDS: tuple[str, ...] = ("egl", "osmesa")
"""Headless backends tried, in order."""

NO_FALLBACK_ENV = "WALLCLIMB_NO_GL_FALLBACK"
"""Set in a child renderer so that it does not start children of its own."""

INSTALL_HINT = (
    "install an OpenGL library for headless rendering: EGL (Debian/Ubuntu: apt-get install libegl1 "
    "libgl1-mesa-dri) or OSMesa (apt-get install libosmesa6); scripts/install-render-deps.sh does this"
)


_imported_without_gl = False
"""Whether :func:`import_mujoco_without_gl` imported MuJoCo in this process."""


def configure_default() -> None:
    """Make ``MUJOCO_GL=egl`` the default on Linux when the user has not chosen a backend.

    Nothing changes once ``mujoco`` is imported: its choice is made, and ``MUJOCO_GL`` keeps telling
    :func:`current_backend` what that choice was.
    """
    if "mujoco" in sys.modules:
        return
    if sys.platform.startswith("linux") and not os.environ.get("MUJOCO_GL"):
        os.environ["MUJOCO_GL"] = "egl"


def import_mujoco_without_gl() -> None:
    """Import MuJoCo without its OpenGL backend, for a process that renders nothing.

    ``wallclimb run --no-video`` draws no frame, yet ``import mujoco`` loads PyOpenGL's EGL bindings
    (tens of milliseconds of a short run's start-up). MuJoCo is imported here with
    ``MUJOCO_GL=disable``, whatever backend was chosen (by the user or by :func:`configure_default`);
    the variable is then put back, so that child processes render with that backend. Should this
    process render after all, MuJoCo's renderer fails and :mod:`wallclimb.outputs.video` renders in
    a child process (:func:`current_backend` says ``disable``).
    """
    global _imported_without_gl
    if "mujoco" in sys.modules:
        return
    chosen = os.environ.get("MUJOCO_GL")
    os.environ["MUJOCO_GL"] = "disable"
    try:
        import mujoco  # noqa: F401 - the import is the point
    finally:
        if chosen is None:
            del os.environ["MUJOCO_GL"]
        else:
            os.environ["MUJOCO_GL"] = chosen
    _imported_without_gl = True


def current_backend() -> str:
    """The backend MuJoCo was (or will be) imported with in this process."""
    if _imported_without_gl:
        return "disable"
    return os.environ.get("MUJOCO_GL", "").strip().lower() or "glfw"


def fallback_backends() -> list[str]:
    """Backends worth trying in a child process after the current one failed."""
    if os.environ.get(NO_FALLBACK_ENV):
        return []
    return [b for b in BACKENDS if b != current_backend()]


def backend_env(backend: str) -> dict[str, str]:
    """Environment of a child process that renders with ``backend``."""
    env = dict(os.environ)
    env["MUJOCO_GL"] = backend
    env["PYOPENGL_PLATFORM"] = backend
    env[NO_FALLBACK_ENV] = "1"
    return env
