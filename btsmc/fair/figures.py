"""A bench's box plots: per metric, one panel per scenario and channel, one box per entrant over
the draws that finished (matplotlib, Agg, PNG; btsmc/figures.py's `save`)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from btsmc import CHANNELS
from btsmc.fair.draws import DrawRow
from btsmc.fair.summary import finished_values, metric_unit
from btsmc.fair.tables import METRIC_HEADS


def box_plots(rows: Sequence[DrawRow], metric: str, title: str, path: Path) -> Path | None:
    """The box plots of `metric` (see the module docstring); None when no draw finished."""
    if not any(r.status == "ok" for r in rows):
        return None
    from btsmc.figures import plt, save

    scenarios = list(dict.fromkeys(r.scenario for r in rows))
    entrants = list(dict.fromkeys(r.entrant for r in rows))
    fig, axes = plt.subplots(
        len(scenarios),
        len(CHANNELS),
        figsize=(3.2 * len(CHANNELS), 2.6 * len(scenarios) + 0.6),
        squeeze=False,
        constrained_layout=True,
    )
    for i, scenario in enumerate(scenarios):
        for j, channel in enumerate(CHANNELS):
            ax = axes[i][j]
            data = [
                list(
                    finished_values(
                        [r for r in rows if r.scenario == scenario and r.entrant == e],
                        metric,
                        channel,
                    ).values()
                )
                for e in entrants
            ]
            ax.boxplot([d if d else [float("nan")] for d in data])
            labels = [f"{e}\n(n={len(d)})" for e, d in zip(entrants, data, strict=True)]
            ax.set_xticks(range(1, len(entrants) + 1), labels, fontsize=7)
            ax.set_title(f"{scenario}: {channel} [{metric_unit(metric, channel)}]", fontsize=8)
            ax.grid(True, axis="y", alpha=0.3)
    fig.suptitle(f"{title}: {METRIC_HEADS.get(metric, metric)}, the draws that finished")
    return save(fig, path)
