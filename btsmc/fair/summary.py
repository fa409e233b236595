"""A bench's summary: per scenario x entrant x metric x channel, from its draws' rows.

Each summary row holds (docs/fair.md#the-numbers):

- `draws` (every draw flown), `finished` (status ok), `lost` (left the flight envelope),
  `failed` (a numeric fault) and `lost_rate` = (lost + failed) / draws with its Wilson interval
  (`lost_rate_low`, `lost_rate_high`): a draw that did not finish counts against its controller
  here and only here;
- `mean` with its bootstrap BCa interval (`mean_low`, `mean_high`) and `cvar` (the mean of the
  worst 10 % of the values) over the finished draws alone;
- against the baseline entrant, over the draws both finished: `diff_mean` (the mean of the
  paired differences, this entrant minus the baseline) with its interval (`diff_low`,
  `diff_high`), `pairs`, and `wilcoxon_p`, the Wilcoxon signed-rank test's two-sided p-value;
  empty for the baseline itself.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from btsmc import CHANNELS
from btsmc.fair.draws import DrawRow
from btsmc.fair.stats import cvar, mean_interval, paired_difference, wilson_interval
from btsmc.units import CHANNEL_UNITS, ERROR_METRICS, input_unit

SUMMARY_COLUMNS = (
    "scenario",
    "entrant",
    "controller",
    "metric",
    "channel",
    "unit",
    "draws",
    "finished",
    "lost",
    "failed",
    "lost_rate",
    "lost_rate_low",
    "lost_rate_high",
    "mean",
    "mean_low",
    "mean_high",
    "cvar",
    "baseline",
    "pairs",
    "diff_mean",
    "diff_low",
    "diff_high",
    "wilcoxon_p",
)


PAIRED_COLUMNS = ("pairs", "diff_mean", "diff_low", "diff_high", "wilcoxon_p")
"""the columns against the baseline (None on the baseline's own rows)"""


def metric_unit(metric: str, channel: str) -> str:
    """The unit of `metric` on `channel` (docs/metrics.md; u4 as a torque, the default
    `yaw_convention`)."""
    if metric in ERROR_METRICS:
        return CHANNEL_UNITS[channel]
    inp = input_unit(channel)
    inp = f"({inp})" if " " in inp else inp
    if metric == "control_effort":
        return f"{inp}² s"
    if metric == "chattering":
        return f"{inp}/s"
    return {"overshoot": "%", "settling_time": "s"}.get(metric, "")


def metric_value(row: DrawRow, metric: str, channel: str) -> float:
    """One metric of a draw, NaN when it has none (a settling time never reached)."""
    value = (row.metrics.get(metric) or {}).get(channel)
    return float(value) if isinstance(value, int | float) else math.nan


def finished_values(rows: Sequence[DrawRow], metric: str, channel: str) -> dict[int, float]:
    """draw -> the metric's value, over the finished draws with a finite value."""
    out = {}
    for r in rows:
        if r.status == "ok":
            v = metric_value(r, metric, channel)
            if math.isfinite(v):
                out[r.draw] = v
    return out


def summarise(
    rows: Sequence[DrawRow],
    metrics: Sequence[str],
    baseline: str,
    confidence: float,
    seed: int,
    resamples: int,
) -> list[dict[str, Any]]:
    """The summary rows (see the module docstring), in the order scenario, entrant, metric,
    channel (scenarios and entrants in the order of `rows`). Every bootstrap interval draws
    its resamples from numpy.random.default_rng(seed), made afresh (btsmc/fair/stats.py)."""
    groups: dict[tuple[str, str], list[DrawRow]] = {}
    for r in rows:
        groups.setdefault((r.scenario, r.entrant), []).append(r)
    out: list[dict[str, Any]] = []
    for (scenario, entrant), mine in groups.items():
        base_rows = groups.get((scenario, baseline), [])
        lost = sum(1 for r in mine if r.status == "lost")
        failed = sum(1 for r in mine if r.status == "failed")
        rate = wilson_interval(lost + failed, len(mine), confidence)
        for metric in metrics:
            for channel in CHANNELS:
                values = finished_values(mine, metric, channel)
                mean = mean_interval(list(values.values()), confidence, seed, resamples)
                row: dict[str, Any] = {
                    "scenario": scenario,
                    "entrant": entrant,
                    "controller": mine[0].controller,
                    "metric": metric,
                    "channel": channel,
                    "unit": metric_unit(metric, channel),
                    "draws": len(mine),
                    "finished": sum(1 for r in mine if r.status == "ok"),
                    "lost": lost,
                    "failed": failed,
                    "lost_rate": rate.value,
                    "lost_rate_low": rate.low,
                    "lost_rate_high": rate.high,
                    "mean": mean.value,
                    "mean_low": mean.low,
                    "mean_high": mean.high,
                    "cvar": cvar(list(values.values())),
                    "baseline": baseline,
                    **dict.fromkeys(PAIRED_COLUMNS),
                }
                if entrant != baseline:
                    pairs = _pairs(values, finished_values(base_rows, metric, channel))
                    diff = paired_difference(*pairs, confidence, seed, resamples)
                    row.update(
                        pairs=diff.pairs,
                        diff_mean=diff.mean.value,
                        diff_low=diff.mean.low,
                        diff_high=diff.mean.high,
                        wilcoxon_p=diff.p_value,
                    )
                out.append(row)
    return out


def _pairs(
    values: Mapping[int, float], base: Mapping[int, float]
) -> tuple[list[float], list[float]]:
    """The values of the draws both finished, in draw order: (entrant's, baseline's)."""
    both = sorted(set(values) & set(base))
    return [values[d] for d in both], [base[d] for d in both]
