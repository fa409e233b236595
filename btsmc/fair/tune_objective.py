"""The number a trial scores (docs/tuning.md#the-objective): the weighted metric of each draw,
aggregated over every scenario and draw.

Per draw d (one scenario, one Monte Carlo draw), with the objective's metric m (e.g. RMSE) and
weights w_c [1 / the metric's unit on channel c]:

    score_d = sum_c w_c m_c(d)         (m_c := lost_penalty when d is lost or failed, or m_c is
                                        not a finite number)

and the objective over the D draws is their mean, their maximum, or their CVaR: the mean of the
ceil(alpha D) largest scores (the worst runs, as safe-control-gym reports them).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from btsmc.fair.tune_spec import Objective


@dataclass(frozen=True)
class Scored:
    """A trial's objective value and what went into it."""

    value: float
    """what Optuna minimises"""
    scores: tuple[float, ...]
    """score_d of every draw, in the evaluator's order"""
    lost: int
    """draws lost or failed (each scored with lost_penalty on every channel)"""


def draw_score(
    status: str, metrics: Mapping[str, Mapping[str, Any]], objective: Objective
) -> float:
    """score_d of one draw (module docstring)."""
    per_channel = metrics.get(objective.metric) or {} if status == "ok" else {}
    total = 0.0
    for channel, weight in objective.weights.items():
        value = per_channel.get(channel)
        ok = isinstance(value, int | float) and math.isfinite(value)
        total += weight * (float(value) if ok else objective.lost_penalty)  # type: ignore[arg-type]
    return total


def aggregate(scores: Sequence[float], objective: Objective) -> float:
    """The objective over the draws' scores: mean, max, or CVaR at `cvar_alpha`."""
    if not scores:
        raise ValueError("no draws to score")
    if objective.aggregate == "max":
        return max(scores)
    if objective.aggregate == "cvar":
        worst = sorted(scores, reverse=True)[
            : max(1, math.ceil(objective.cvar_alpha * len(scores)))
        ]
        return math.fsum(worst) / len(worst)
    return math.fsum(scores) / len(scores)


def score_rows(rows: Iterable[Any], objective: Objective) -> Scored:
    """The objective of the evaluator's rows (btsmc/fair/draws.py `DrawRow`s)."""
    scores, lost = [], 0
    for row in rows:
        lost += row.status != "ok"
        scores.append(draw_score(row.status, row.metrics, objective))
    return Scored(aggregate(scores, objective), tuple(scores), lost)
