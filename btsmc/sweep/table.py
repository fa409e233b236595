"""A sweep's outcome: its rows, the table's columns, the CSV, the RMSE box plots and the RMSE
against each swept parameter.

The table is sorted by case id and holds nothing that depends on the machine (no wall times), so
the same file gives the same table, on any engine and after any number of resumes.
"""

from __future__ import annotations

import csv
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from btsmc import CHANNELS
from btsmc.filenames import safe_name
from btsmc.sweep.cases import Sweep, show_value
from btsmc.units import CHANNEL_UNITS
from btsmc.vehicle import PROJECT_ROOT

RESOLVED_COLUMNS = (
    "scenario",
    "plant",
    "actuation",
    "controller",
    "seed",
    "mass_kg",
    "inertia_x_kgm2",
    "inertia_y_kgm2",
    "inertia_z_kgm2",
    "translational_drag_z",
    "rotational_drag_z",
    "status",
    "steps",
    "message",
)


@dataclass
class SweepResult:
    """The outcome of a sweep: rows in case order and where the outputs went."""

    name: str
    rows: list[dict[str, Any]]
    columns: list[str]
    wall_s: float
    engine: str
    workers: int
    table: Path | None = None
    plot: Path | None = None
    parameter_plots: list[Path] = field(default_factory=list)
    """RMSE against each swept parameter (`plot_rmse_against`)"""
    resumed: frozenset[int] = frozenset()
    """case ids whose rows come from an earlier, interrupted run of the sweep (`--resume`)"""
    retried: dict[int, int] = field(default_factory=dict)
    """case id -> how many times its worker process died running it (it was run again)"""
    dashboard: str | None = None
    """the Dask dashboard's address, when the sweep started a local cluster that has one"""

    @property
    def steps(self) -> int:
        return sum(int(r["steps"]) for r in self.rows)

    @property
    def failed(self) -> int:
        """Cases that did not end ok (lost ones included)."""
        return sum(1 for r in self.rows if r["status"] != "ok")

    @property
    def lost(self) -> int:
        """Cases whose vehicle left the flight envelope (status `lost`, btsmc/envelope.py)."""
        return sum(1 for r in self.rows if r["status"] == "lost")

    def summary(self) -> dict[str, Any]:
        """The --json summary. Rates count only the cases this run ran (not the resumed ones)."""
        wall = max(self.wall_s, 1e-9)
        ran = [r for r in self.rows if r["case"] not in self.resumed]
        ran_steps = sum(int(r["steps"]) for r in ran)
        return {
            "sweep": self.name,
            "cases": len(self.rows),
            "failed": self.failed,
            "lost": self.lost,
            "engine": self.engine,
            "workers": self.workers,
            "steps": self.steps,
            "wall_s": round(self.wall_s, 3),
            "cases_per_min": round(60.0 * len(ran) / wall, 3),
            "steps_per_s": round(ran_steps / wall, 1),
            "table": str(self.table) if self.table else None,
            "plot": str(self.plot) if self.plot else None,
            "parameter_plots": [str(p) for p in self.parameter_plots],
            "resumed": len(self.resumed),
            "retried": [{"case": c, "worker_deaths": n} for c, n in sorted(self.retried.items())],
        }


def table_columns(sweep: Sweep, rows: Sequence[dict[str, Any]]) -> list[str]:
    """case, the varied parameters, the resolved case, status, then every metric (`rmse.phi`,
    ...) that any row has, in the order the metrics give them (rows in case order)."""
    fixed = ["case", *sweep.keys, *(c for c in RESOLVED_COLUMNS if c not in sweep.keys)]
    metrics: dict[str, None] = {}
    for row in rows:
        for key in row:
            if key not in metrics and key not in fixed and not key.startswith("_"):
                metrics[key] = None
    return [*fixed, *metrics]


def write_table(result: SweepResult, path: Path) -> Path:
    """The table as CSV: one row per case, sorted by case id; floats at full precision."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="", encoding="utf-8") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(result.columns)
        for row in result.rows:
            w.writerow([show_value(row.get(c)) for c in result.columns])
    result.table = path
    return path


def read_table(path: Path) -> list[dict[str, str]]:
    """The CSV table back as rows of strings."""
    with path.open(encoding="utf-8", newline="") as f:
        return list(csv.DictReader(f))


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _grouping(ok: Sequence[dict[str, Any]]) -> tuple[list[str], Any]:
    """The groups of the plots (a controller, with the plant and actuation when those vary) and
    the function giving a row's group."""
    varied = [k for k in ("plant", "actuation") if len({r[k] for r in ok}) > 1]

    def group(r: dict[str, Any]) -> str:
        return "/".join([r["controller"], *(r[k] for k in varied)])

    return sorted({group(r) for r in ok}), group


def _write(fig: Any, path: Path) -> Path:
    plt = _pyplot()
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_rmse(result: SweepResult, path: Path) -> Path | None:
    """Box plots of RMSE per channel, one box per controller (per plant/actuation when varied)."""
    ok = [r for r in result.rows if r["status"] == "ok"]
    if not ok:
        return None
    plt = _pyplot()
    groups, group = _grouping(ok)
    fig, axes = plt.subplots(1, 4, figsize=(4 + 2.2 * len(groups) * 1.2, 3.6), squeeze=False)
    for ax, c in zip(axes[0], CHANNELS, strict=True):
        data = [[r[f"rmse.{c}"] for r in ok if group(r) == g] for g in groups]
        ax.boxplot(data)
        ax.set_xticks(range(1, len(groups) + 1), groups, rotation=30 if len(groups) > 3 else 0)
        ax.set_title(f"RMSE {c} [{CHANNEL_UNITS[c]}]")
        ax.grid(True, axis="y", alpha=0.3)
    fig.suptitle(f"{result.name}: {len(ok)} cases")
    result.plot = _write(fig, path)
    return path


def _number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def parameter_plot_path(directory: Path, name: str, key: str) -> Path:
    """<directory>/<sweep>_rmse_vs_<parameter>.png, the parameter's characters other than
    letters, digits, '.', '-' and '_' written as '-'."""
    return directory / f"{name}_rmse_vs_{safe_name(key)}.png"


def swept_numbers(result: SweepResult, keys: Sequence[str]) -> list[str]:
    """The swept parameters worth an RMSE-against figure: numeric in every ok row, more than
    one value, and not the seed."""
    ok = [r for r in result.rows if r["status"] == "ok"]
    return [
        k
        for k in keys
        if k != "seed" and ok and all(_number(r.get(k)) for r in ok) and len({r[k] for r in ok}) > 1
    ]


def rmse_against_figure(result: SweepResult, key: str) -> Any:
    """Each channel's RMSE against the value of the swept parameter `key`, one panel per
    channel, one colour per controller (per plant/actuation when varied), ok cases only."""
    plt = _pyplot()
    ok = [r for r in result.rows if r["status"] == "ok"]
    groups, group = _grouping(ok)
    fig, axes = plt.subplots(1, 4, figsize=(15, 3.8), squeeze=False)
    for ax, c in zip(axes[0], CHANNELS, strict=True):
        for k, g in enumerate(groups):
            points = sorted((r[key], r[f"rmse.{c}"]) for r in ok if group(r) == g)
            x, y = zip(*points, strict=True)
            ax.plot(x, y, ".", color=f"C{k}", ms=4, label=g)
        ax.set_title(f"RMSE {c} [{CHANNEL_UNITS[c]}]")
        ax.set_xlabel(key)
        ax.grid(True, alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    fig.suptitle(f"{result.name}: RMSE against {key}, {len(ok)} cases")
    return fig


def plot_rmse_against(result: SweepResult, keys: Sequence[str], directory: Path) -> list[Path]:
    """`rmse_against_figure` for each of `swept_numbers`, as `parameter_plot_path`; returns
    the paths written."""
    paths = [
        _write(rmse_against_figure(result, key), parameter_plot_path(directory, result.name, key))
        for key in swept_numbers(result, keys)
    ]
    result.parameter_plots = paths
    return paths


def default_out_dir(sweep: Sweep) -> Path:
    """logs/sweeps/<name>/ of the project."""
    return PROJECT_ROOT / "logs" / "sweeps" / sweep.name
