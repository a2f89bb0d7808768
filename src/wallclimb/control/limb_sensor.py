"""What a limb's state machine observes of the body: its pose metrics and whether it has arrived."""

from __future__ import annotations

from collections.abc import Callable

import mujoco


class LimbObserver:
    """:class:`~wallclimb.climbing.fsm.LimbSensor` over live MuJoCo data.

    The controller fills :attr:`cached` with this tick's pose metric (all eight computed in one call
    into the C kernel) and its hold policy fills :attr:`touching` with whether the reaching effector
    has arrived at a hold. ``metric_now(kind)`` evaluates the metric in the kernel when none is cached.
    """

    def __init__(self, data: mujoco.MjData, metric_now: Callable[[str], float]) -> None:
        self._data = data
        self._metric_now = metric_now
        self.cached: tuple[str, float] | None = None
        self.touching = False

    def pose_error(self, kind: str) -> float:
        cached = self.cached
        if cached is not None and cached[0] == kind:
            return cached[1]
        return self._metric_now(kind)

    def touching_wall(self) -> bool:
        return self.touching
