"""What a limb's state machine observes of the body: its pose metrics and whether it has arrived."""

from __future__ import annotations

import mujoco

from wallclimb.control.pose_metric import PoseMetric


class LimbObserver:
    """:class:`~wallclimb.climbing.fsm.LimbSensor` over live MuJoCo data.

    The controller fills :attr:`cached` with this tick's pose metric (all eight computed in one call
    into the C kernel) and its hold policy fills :attr:`touching` with whether the reaching effector
    has arrived at a hold.
    """

    def __init__(self, data: mujoco.MjData, metrics: dict[str, PoseMetric]) -> None:
        self._data = data
        self._metrics = metrics
        self.cached: tuple[str, float] | None = None
        self.touching = False

    def pose_error(self, kind: str) -> float:
        cached = self.cached
        if cached is not None and cached[0] == kind:
            return cached[1]
        return self._metrics[kind](self._data.xquat)

    def touching_wall(self) -> bool:
        return self.touching
