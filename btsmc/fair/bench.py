"""`btsmc bench`'s library side: fly a loaded bench (btsmc/fair/bench_file.py) over its draws,
summarise them (btsmc/fair/summary.py) and write its files (btsmc/fair/tables.py, figures.py).

Outputs, in the output directory (default logs/bench/NAME/ of the project):
NAME_draws.csv (one row per scenario x entrant x draw), NAME_summary.csv (one row per scenario x
entrant x metric x channel), the Markdown tables (NAME with the suffix `.md`) and
NAME_METRIC.png (box plots per channel). Nothing written depends on the machine (no wall times): the same bench file gives
the same files, bit for bit.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from btsmc.fair.bench_file import Bench
from btsmc.fair.draws import DrawRow, evaluate
from btsmc.fair.summary import summarise
from btsmc.vehicle import PROJECT_ROOT


@dataclass
class BenchResult:
    """A bench's draws, its summary and where its files went."""

    bench: Bench
    rows: list[DrawRow]
    summary: list[dict[str, Any]]
    wall_s: float
    files: dict[str, Path] = field(default_factory=dict)
    """what was written: draws, summary, markdown, and one plot per metric (`plot.METRIC`)"""

    def count(self, status: str) -> int:
        return sum(1 for r in self.rows if r.status == status)

    def final(self, engine: str) -> dict[str, Any]:
        """The --json closing object (docs/fair.md#outputs)."""
        return {
            "bench": self.bench.name,
            "draws": len(self.rows),
            "finished": self.count("ok"),
            "lost": self.count("lost"),
            "failed": self.count("failed"),
            "errors": self.count("error"),
            "scenarios": len(self.bench.plan.scenarios),
            "entrants": [e.name for e in self.bench.entrants],
            "samples": self.bench.spec.samples,
            "baseline": self.bench.baseline,
            "engine": engine,
            "wall_s": round(self.wall_s, 3),
            **{k: str(v) for k, v in self.files.items()},
        }


def default_out_dir(bench: Bench) -> Path:
    """logs/bench/<name>/ of the project (as `btsmc sweep`'s logs/sweeps/<name>/)."""
    return PROJECT_ROOT / "logs" / "bench" / bench.name


def run_bench(
    bench: Bench,
    *,
    engine: str = "batch",
    cluster: str | None = None,
    jobs: int | None = None,
    progress: Callable[[int, int], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
    notice: Callable[[str], None] | None = None,
) -> BenchResult:
    """Fly every draw of `bench` (btsmc/fair/draws.py's `evaluate`) and summarise them."""
    t0 = time.perf_counter()
    rows = evaluate(
        bench.plan,
        bench.entrants,
        engine=engine,
        cluster=cluster,
        progress=progress,
        jobs=jobs,
        should_stop=should_stop,
        notice=notice,
        planned=bench.planned,
    )
    wall = time.perf_counter() - t0
    spec = bench.spec
    summary = summarise(
        rows, spec.metrics, bench.baseline, spec.confidence, spec.seed, spec.resamples
    )
    return BenchResult(bench, rows, summary, wall)


def write_outputs(result: BenchResult, out: Path, plots: bool = True) -> dict[str, Path]:
    """Write the bench's files into `out` (see the module docstring); their paths by kind."""
    from btsmc.fair.tables import markdown, write_draws_csv, write_summary_csv

    name, spec = result.bench.name, result.bench.spec
    out.mkdir(parents=True, exist_ok=True)
    files = {
        "draws_csv": write_draws_csv(result.rows, out / f"{name}_draws.csv"),
        "summary_csv": write_summary_csv(result.summary, out / f"{name}_summary.csv"),
    }
    md = out / f"{name}.md"
    md.write_text(
        markdown(name, result.summary, spec.metrics, spec.confidence, result.bench.baseline),
        encoding="utf-8",
    )
    files["markdown"] = md
    if plots:
        from btsmc.fair.figures import box_plots

        for metric in spec.metrics:
            plot = box_plots(result.rows, metric, name, out / f"{name}_{metric}.png")
            if plot is not None:
                files[f"plot.{metric}"] = plot
    result.files = files
    return files
