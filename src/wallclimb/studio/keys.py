"""Keys of ``wallclimb view`` (GLFW key codes), kept free of heavy imports for ``--help``."""

from __future__ import annotations

PUSH_N = 300.0
"""Force of a push from the keyboard, N (the studio's default)."""
# GLFW key codes.
_SPACE, _BACKSPACE, _RIGHT, _MINUS, _EQUAL, _N = 32, 259, 262, 45, 61, 78
_PUSH_KEYS = {54: "back", 55: "left", 56: "right", 57: "down"}  # the keys 6, 7, 8, 9
KEYS: tuple[tuple[str, str], ...] = (
    ("Space", "pause / resume"),
    ("Right arrow", "one control tick (while paused)"),
    ("Backspace", "reset the climb"),
    ("- / =", "slower / faster (x1, x0.5, x0.25, x0.1)"),
    ("N", "next strategy"),
    ("6 7 8 9", f"push back / left / right / down ({PUSH_N:g} N, 0.2 s)"),
    ("double-click + Ctrl drag", "MuJoCo's own perturbation of a body"),
)
"""The viewer's keys, shown in ``wallclimb view --help`` and on screen."""
