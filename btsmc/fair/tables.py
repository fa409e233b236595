"""A bench's files: the per-draw CSV, the summary CSV and the Markdown tables.

Numbers are written as Python writes them (`repr`: a float read back is the same float), so
that every cell of the summary can be recomputed from the per-draw CSV (docs/fair.md); a
missing or non-finite number is an empty cell.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from btsmc import CHANNELS
from btsmc.fair.draws import DrawRow
from btsmc.fair.summary import SUMMARY_COLUMNS
from btsmc.sweep.cases import show_value

DRAW_COLUMNS = ("scenario", "entrant", "controller", "draw", "seed", "status", "steps", "message")
METRIC_HEADS = {
    "rmse": "RMSE",
    "max_abs_error": "max abs error",
    "final_abs_error": "final abs error",
    "overshoot": "overshoot",
    "settling_time": "settling time",
    "control_effort": "control effort",
    "chattering": "chattering",
}


def cell(value: Any) -> str:
    """A CSV cell: numbers by repr, non-finite and None empty, the rest as the sweep shows it."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return ""
    return show_value(value)


def draw_columns(rows: Sequence[DrawRow]) -> list[str]:
    """The per-draw CSV's columns: the draw, its random values, then every metric.channel."""
    keys: dict[str, None] = {}
    metrics: dict[str, None] = {}
    for r in rows:
        keys.update(dict.fromkeys(k for k in r.values if k != "seed"))
        for metric, values in r.metrics.items():
            metrics.update(dict.fromkeys(f"{metric}.{c}" for c in values))
    return [*DRAW_COLUMNS, *keys, *metrics]


def write_draws_csv(rows: Sequence[DrawRow], path: Path) -> Path:
    """One row per scenario x entrant x draw (`draw_columns`)."""
    columns = draw_columns(rows)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="", encoding="utf-8") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(columns)
        for r in rows:
            flat: dict[str, Any] = {
                "scenario": r.scenario,
                "entrant": r.entrant,
                "controller": r.controller,
                "draw": r.draw,
                "seed": r.seed,
                "status": r.status,
                "steps": r.steps,
                "message": r.message,
                **r.values,
            }
            for metric, values in r.metrics.items():
                for c, v in values.items():
                    flat[f"{metric}.{c}"] = v
            w.writerow([cell(flat.get(c)) for c in columns])
    return path


def write_summary_csv(summary: Sequence[Mapping[str, Any]], path: Path) -> Path:
    """One row per scenario x entrant x metric x channel (btsmc/fair/summary.py)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="", encoding="utf-8") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(SUMMARY_COLUMNS)
        for row in summary:
            w.writerow([cell(row.get(c)) for c in SUMMARY_COLUMNS])
    return path


def number(value: Any) -> str:
    """A table's number: 4 significant digits, '-' for none."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    return f"{value:.4g}"


def with_interval(value: Any, low: Any, high: Any) -> str:
    """'0.0123 [0.0119, 0.0128]'; the value alone when there is no interval."""
    if number(low) == "-" or number(high) == "-":
        return number(value)
    return f"{number(value)} [{number(low)}, {number(high)}]"


def percent(value: float, low: float, high: float) -> str:
    return f"{100 * value:.1f} % [{100 * low:.1f}, {100 * high:.1f}]"


def markdown(
    name: str,
    summary: Sequence[Mapping[str, Any]],
    metrics: Sequence[str],
    confidence: float,
    baseline: str,
) -> str:
    """The bench's Markdown tables: per scenario, the draws that finished and were lost per
    entrant, then per channel and entrant each metric's mean with its interval, the RMSE's
    CVaR and its paired difference against `baseline`."""
    level = f"{100 * confidence:g} %"
    first = metrics[0]
    lines = [f"# {name}", ""]
    scenarios = list(dict.fromkeys(r["scenario"] for r in summary))
    for scenario in scenarios:
        mine = [r for r in summary if r["scenario"] == scenario]
        entrants = list(dict.fromkeys(r["entrant"] for r in mine))
        lines += [
            f"## {scenario}",
            "",
            f"| controller | draws | finished | lost | failed | lost rate [{level} Wilson] |",
            "|---|---:|---:|---:|---:|---:|",
        ]
        for e in entrants:
            r = next(x for x in mine if x["entrant"] == e)
            lines.append(
                f"| {e} | {r['draws']} | {r['finished']} | {r['lost']} | {r['failed']} | "
                f"{percent(r['lost_rate'], r['lost_rate_low'], r['lost_rate_high'])} |"
            )
        heads = [
            f"{METRIC_HEADS.get(first, first)} mean [{level} CI]",
            f"{METRIC_HEADS.get(first, first)} CVaR 10 %",
            f"Δ {METRIC_HEADS.get(first, first)} vs {baseline} [{level} CI]",
            "Wilcoxon p",
            *(f"{METRIC_HEADS.get(m, m)} mean" for m in metrics[1:]),
        ]
        lines += [
            "",
            f"| channel | controller | {' | '.join(heads)} |",
            "|---|---|" + "---:|" * len(heads),
        ]
        for c in CHANNELS:
            for e in entrants:
                cells = {r["metric"]: r for r in mine if r["entrant"] == e and r["channel"] == c}
                r = cells[first]
                diff = (
                    "-"
                    if r["diff_mean"] is None
                    else with_interval(r["diff_mean"], r["diff_low"], r["diff_high"])
                )
                p = "-" if r["wilcoxon_p"] is None else number(r["wilcoxon_p"])
                row = [
                    f"{c} [{r['unit']}]",
                    e,
                    with_interval(r["mean"], r["mean_low"], r["mean_high"]),
                    number(r["cvar"]),
                    diff,
                    p,
                    *(number(cells[m]["mean"]) for m in metrics[1:]),
                ]
                lines.append(f"| {' | '.join(row)} |")
        lines += [
            "",
            f"Means over the draws that finished ({level} bootstrap BCa intervals); a lost or "
            "failed draw counts only in the lost rate. CVaR 10 %: the mean of the worst tenth "
            f"of the finished draws. Δ: the mean of the paired differences (controller minus "
            f"{baseline}) over the draws both finished; negative is better. Units: "
            + ", ".join(f"{m} in {_unit_words(m)}" for m in metrics)
            + " (docs/metrics.md).",
            "",
        ]
    return "\n".join(lines)


def _unit_words(metric: str) -> str:
    return {
        "rmse": "the channel's unit",
        "max_abs_error": "the channel's unit",
        "final_abs_error": "the channel's unit",
        "control_effort": "input² s",
        "chattering": "input/s",
        "overshoot": "% of the step",
        "settling_time": "s",
    }.get(metric, "its unit")
