"""End-effector states (paper Sec. IV, Fig. 4 and Fig. 5)."""

from __future__ import annotations

from enum import IntEnum


class EndEffectorState(IntEnum):
    """State of one end effector. Holding has two sub-states, Fixed and Moving (Fig. 5).

    The integer values are stable: trajectory files store them.
    """

    FIXED = 0
    """Holding, limb chain keeps the pose it had on entering Fixed."""
    MOVING = 1
    """Holding, limb chain tracks the holding pose."""
    SWINGING = 2
    """Grip released, limb chain tracks the swinging pose."""
    REACHED = 3
    """Swinging pose reached; the effector is driven to the nearest wall point."""
    GAVE_UP = 4
    """Give-up time passed; the effector is driven to the nearest wall point."""

    @property
    def is_holding(self) -> bool:
        """Fixed or Moving: the grip is active."""
        return self in (EndEffectorState.FIXED, EndEffectorState.MOVING)

    @property
    def is_reaching(self) -> bool:
        """Reached or Gave-Up: the touch-wall control drives the effector."""
        return self in (EndEffectorState.REACHED, EndEffectorState.GAVE_UP)

    @property
    def event_name(self) -> str:
        """Name of the event fired on entering this state (``fixed``, ``moving``, ...)."""
        return self.name.lower()


EVENT_STATES: tuple[str, ...] = ("holding", "moving", "fixed", "swinging", "reached", "gave_up")
"""State names usable in ``<effector>:<state>`` events. ``holding`` fires on entering Holding (it
is entered in its Fixed sub-state, so ``fixed`` fires with it)."""

ACTIONS: tuple[str, ...] = ("swing", "move")
"""``swing``: Holding -> Swinging. ``move``: Fixed -> Moving."""
