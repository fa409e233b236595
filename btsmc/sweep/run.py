"""Running a sweep: the cases not yet finished, on an engine, each row recorded as it comes."""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from btsmc.sweep.cases import CaseTask, Sweep
from btsmc.sweep.engines import get_engine
from btsmc.sweep.results import Results
from btsmc.sweep.table import SweepResult, table_columns


def _never() -> bool:
    return False


def _quiet(message: str) -> None:
    pass


def run_sweep(
    sweep: Sweep,
    jobs: int | None = None,
    engine: str = "pool",
    cluster: str | None = None,
    mcap_dir: Path | None = None,
    on_row: Callable[[dict[str, Any]], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
    *,
    results: Results | None = None,
    done: Mapping[int, dict[str, Any]] | None = None,
    notice: Callable[[str], None] = _quiet,
) -> SweepResult:
    """Run every case of `sweep` not in `done` and return all rows sorted by case id.

    jobs: worker processes (pool, or LocalCluster workers); default all cores. jobs=1 with the
    pool runs in this process. engine 'dask' with `cluster` None starts a LocalCluster; with an
    address it connects to that scheduler (its workers need btsmc installed); `cluster` with the
    default engine means 'dask'. `on_row` is told of each finished case, in completion order
    (progress, JSON lines), after `results` (btsmc/sweep/results.py) has recorded it. `done`:
    rows of an earlier run of the same sweep (`--resume`), kept as they are. Once
    `should_stop()` is true (a signal, btsmc/cli/signals.py) no further case starts; the rows
    hold the finished ones. `notice` gets the engine's messages for the user (a dashboard's
    address, a case run again after its worker died)."""
    done = dict(done or {})
    tasks = [t for t in sweep.tasks if t.case not in done]
    if mcap_dir is not None:
        where = str(Path(mcap_dir).resolve())
        tasks = [CaseTask(**{**t.__dict__, "mcap_dir": where}) for t in tasks]
    if cluster is not None and engine == "pool":
        engine = "dask"
    runner = get_engine(engine)(jobs=jobs, cluster=cluster, notice=notice)
    rows = list(done.values())

    def on_result(row: dict[str, Any]) -> None:
        if results is not None:
            results.append(row)
        rows.append(row)
        if on_row is not None:
            on_row(row)

    wall0 = time.perf_counter()
    if tasks:  # (none left: a resume of a sweep that had finished)
        runner.run(tasks, on_result, should_stop or _never)
    wall = time.perf_counter() - wall0
    rows.sort(key=lambda r: r["case"])
    return SweepResult(
        sweep.name,
        rows,
        table_columns(sweep, rows),
        wall,
        runner.name,
        runner.workers,
        resumed=frozenset(done),
        retried=dict(runner.retried),
        dashboard=runner.dashboard,
    )
