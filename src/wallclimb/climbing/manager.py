"""The strategy manager (paper Sec. IV-D), a small subsumption-style coordinator.

It listens to every state machine's events and fires a rule's actions ``delay`` seconds after the
latest of its ``when`` events, once all of them have happened since the rule last fired.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from wallclimb.climbing.strategy import Strategy, parse_action


@dataclass
class _RuleState:
    when: tuple[str, ...]
    then: tuple[tuple[str, str], ...]
    delay_s: float
    seen_s: dict[str, float]


class StrategyManager:
    """Turns events into actions according to a :class:`Strategy`."""

    def __init__(self, strategy: Strategy) -> None:
        self.strategy = strategy
        self._rules = [
            _RuleState(
                when=tuple(r.when),
                then=tuple(parse_action(a, "then") for a in r.then),
                delay_s=float(r.delay),
                seen_s={},
            )
            for r in strategy.rules
        ]
        self._watchers: dict[str, list[_RuleState]] = {}
        for rule in self._rules:
            for ev in rule.when:
                self._watchers.setdefault(ev, []).append(rule)
        self._armed: list[_RuleState] = []
        self.fired: list[tuple[float, int]] = []
        """(time, rule index) of every firing, for inspection and tests."""
        self.revision = 0
        """Counts the edits of the rules' delays (:meth:`set_delay`), which move an armed rule's firing."""

    def set_delay(self, rule_index: int, delay_s: float) -> None:
        """Change rule ``rule_index``'s delay (a live edit): it applies at that rule's next firing.

        A rule already armed fires ``delay_s`` after its latest event, so the new value is the one its
        coming firing uses.
        """
        self._rules[rule_index].delay_s = float(delay_s)
        self.revision += 1

    def notify(self, event: str, t_s: float) -> None:
        """Record that ``event`` (``start`` or ``<effector>:<state>``) happened at ``t_s``."""
        for rule in self._watchers.get(event, ()):
            rule.seen_s[event] = t_s
            if len(rule.seen_s) == len(rule.when) and rule not in self._armed:
                self._armed.append(rule)

    @property
    def has_armed(self) -> bool:
        """Whether some rule has seen all its events and waits for its delay."""
        return bool(self._armed)

    def next_due_s(self) -> float:
        """When the earliest armed rule fires (``inf``: none is armed)."""
        return min((max(rule.seen_s.values()) + rule.delay_s for rule in self._armed), default=math.inf)

    def announced(self) -> list[tuple[str, str, float]]:
        """Actions ``(effector, action, due time s)`` of every armed rule, not yet fired.

        An armed rule fires at :math:`\\max_e t_e + \\text{delay}` (its latest event plus its
        delay), so this is what the strategy will ask next and when; the controller uses it to move
        the load off a grip that is about to let go.
        """
        return [
            (effector, action, max(rule.seen_s.values()) + rule.delay_s)
            for rule in self._armed
            for effector, action in rule.then
        ]

    def due_actions(self, t_s: float) -> list[tuple[str, str]]:
        """Actions ``(effector, action)`` of every armed rule whose delay has passed at ``t_s``."""
        if not self._armed:
            return []
        out: list[tuple[str, str]] = []
        for rule in list(self._armed):
            if t_s + 1e-12 >= max(rule.seen_s.values()) + rule.delay_s:
                out.extend(rule.then)
                rule.seen_s.clear()
                self._armed.remove(rule)
                self.fired.append((t_s, self._rules.index(rule)))
        return out
