"""One colour per end-effector state, shared by the video, the plots and the legends."""

from __future__ import annotations

from wallclimb.climbing.states import EndEffectorState

STATE_RGB: dict[int, tuple[float, float, float]] = {
    EndEffectorState.FIXED: (0.18, 0.72, 0.25),
    EndEffectorState.MOVING: (0.20, 0.45, 0.95),
    EndEffectorState.SWINGING: (1.00, 0.55, 0.10),
    EndEffectorState.REACHED: (0.95, 0.85, 0.10),
    EndEffectorState.GAVE_UP: (0.85, 0.12, 0.12),
}
"""RGB in 0..1 per :class:`EndEffectorState` value: Fixed green, Moving blue, Swinging orange,
Reached yellow, Gave-Up red."""

UNKNOWN_RGB = (0.5, 0.5, 0.5)

EFFECTOR_SHORT = {"right_hand": "RH", "left_hand": "LH", "right_foot": "RF", "left_foot": "LF"}


def state_rgb(code: int) -> tuple[float, float, float]:
    """Colour of a state code (grey for codes this version does not know)."""
    return STATE_RGB.get(int(code), UNKNOWN_RGB)


def state_label(code: int) -> str:
    """Display name of a state code (``Gave-Up``, ``Fixed``, ...)."""
    try:
        return EndEffectorState(int(code)).name.replace("_", "-").title()
    except ValueError:
        return f"state {int(code)}"


def rgb255(rgb: tuple[float, float, float]) -> tuple[int, int, int]:
    """0..1 floats to 0..255 ints."""
    r, g, b = (max(0, min(255, round(255 * c))) for c in rgb)
    return r, g, b
