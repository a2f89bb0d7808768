"""The score of a climb, in ``summary.json`` terms (larger is better, in m/s): the optimiser's objective,
and the ranking of ``wallclimb sweep``'s tables.

.. math::

    J = r - w_f\\,[\\mathrm{fell} \\lor \\mathrm{diverged}] - w_d\\,[\\mathrm{diverged}]
        - w_s\\,\\bar s - w_x \\max(0, \\bar s - \\bar s_0)
        - w_g \\sum_{h \\in \\mathrm{hands}} \\max(0, F_h / (m g) - 1)
        - w_b\\, B + w_t\\,[\\mathrm{topped\\_out} \\land \\lnot\\mathrm{fell}]

with :math:`r` = ``climb_rate_mps`` (height gained / simulated time), :math:`\\bar s` the mean over
joints of ``torque_saturated_fraction`` (the fraction of the run each joint spends at its strength
limit), :math:`\\bar s_0` the same of the start strategy (the search's evaluation 0; ``None``: no such
term) and :math:`F_h / (m g)` = ``peak_grip_force_bw`` of a hand (its largest grip force in body
weights). The last two terms matter most on routes: :math:`B` is the total of ``grip_breaks``
(a hold overloaded until it let go, summed over the four effectors; grips have a strength in route
mode and with ``--grip-limits``, else the key is absent and :math:`B = 0`), and ``topped_out`` (a
hand on the route's top hold, or gripping near the free wall's top) without a fall earns
:math:`w_t`: a run that tops out stops early, and its climb rate alone would not tell it from one
that went as fast but stopped short. A run that fails outright (no summary) scores
:data:`FAILED_OBJECTIVE`: every candidate is scored, none is lost.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

FAILED_OBJECTIVE = -10.0
"""Score of a run that produced no summary (an exception in the worker)."""


@dataclass(frozen=True)
class ObjectiveWeights:
    """Penalty weights (m/s per unit of each penalised quantity)."""

    fall_mps: float = 0.5
    """A fall (or a divergence): more than any climb rate this body reaches (about 0.1 to 0.2 m/s)."""
    diverged_mps: float = 0.5
    """Extra for a divergence (a numerical failure is worse than a fall)."""
    saturation_mps: float = 4.0
    """Per unit of mean joint saturation (0.1 of the run at the limit costs 0.4 m/s, more than the climb
    rate a faster strategy wins: a faster climb must not be bought with effort at the strength limit)."""
    saturation_excess_mps: float = 100.0
    """Per unit of mean joint saturation above the start strategy's: the goal "no more joint saturation
    than the built-in" as a near-hard limit (0.001 above it, about 1.3 s at the limit of one joint in a
    30 s run, costs 0.1 m/s, half the built-in's climb rate). Without it a search from a strategy that
    hardly saturates (with compliant Holding) found a 1.8x faster strategy with five times the
    built-in's saturation."""
    grip_mps_per_bw: float = 0.02
    """Per body weight of hand grip force above one body weight, per hand."""
    grip_break_mps: float = 0.02
    """Per grip break (``grip_breaks``): a lost hold costs a re-reach, and often the climb."""
    topped_out_mps: float = 0.1
    """Reaching the top (``topped_out``) without a fall: more than the best climb rate measured on a route
    (docs/route-results.md), so the search prefers finishing the route to climbing fast and stopping short."""

    def as_dict(self) -> dict[str, float]:
        """The weights, for ``summary.json``."""
        return asdict(self)


def mean_saturation(summary: dict[str, Any]) -> float:
    """Mean over joints of ``torque_saturated_fraction``."""
    values = list(summary["torque_saturated_fraction"].values())
    return sum(values) / max(len(values), 1)


def grip_excess_bw(summary: dict[str, Any]) -> float:
    """Sum over hands of the peak grip force above one body weight, in body weights."""
    grips = summary.get("peak_grip_force_bw", {})
    return sum(max(0.0, f - 1.0) for name, f in grips.items() if name.endswith("hand"))


def grip_breaks(summary: dict[str, Any]) -> int:
    """Total of ``grip_breaks`` over the effectors (0 without grip strength)."""
    return int(sum(summary.get("grip_breaks", {}).values()))


def objective(
    summary: dict[str, Any] | None,
    weights: ObjectiveWeights | None = None,
    reference_saturation: float | None = None,
) -> float:
    """:math:`J` of a run's summary (:data:`FAILED_OBJECTIVE` for ``None``).

    ``reference_saturation`` is :math:`\\bar s_0`, the start strategy's :func:`mean_saturation`.
    """
    if summary is None:
        return FAILED_OBJECTIVE
    w = weights or ObjectiveWeights()
    diverged = bool(summary["diverged"])
    fell = bool(summary["fell"]) or diverged
    excess = 0.0 if reference_saturation is None else max(0.0, mean_saturation(summary) - reference_saturation)
    return float(
        summary["climb_rate_mps"]
        - w.fall_mps * fell
        - w.diverged_mps * diverged
        - w.saturation_mps * mean_saturation(summary)
        - w.saturation_excess_mps * excess
        - w.grip_mps_per_bw * grip_excess_bw(summary)
        - w.grip_break_mps * grip_breaks(summary)
        + w.topped_out_mps * (bool(summary["topped_out"]) and not fell)
    )
