"""The sweep engine `batch`: sweep tasks in, the pool engine's table rows out.

`run_tasks(tasks, on_result, should_stop)` builds each task's case as the pool's worker does
(the scenario from the task's mapping, its vehicle variant, the nominal or the case's own
vehicle for the controller), groups the cases into batches, flies them, and hands each finished
case's row to `on_result`: the same dict `btsmc.sweep.run_case` returns, with every metric equal
to the pool's (docs/batch.md). A task the batch cannot take (`unsupported`) is flown on the
per-case loop in this process; a task that raises while its case is built becomes an `error`
row, as on the pool. Once `should_stop()` is true no further batch starts and the unfinished
cases are not reported (as no further case starts on the pool). `BatchEngine` runs it in this
process, or sends each batch to a Dask cluster as one task (`run_batch_tasks`).

The sweep side depends on btsmc/batch one way: this adapter sits here, and btsmc/batch knows
nothing of sweeps.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from btsmc.batch.api import run_cases, unbatched_reason
from btsmc.batch.pack import Case, group_key
from btsmc.loop import RunResult
from btsmc.sweep.cases import CaseTask
from btsmc.sweep.engines import (
    DaskEngine,
    OnResult,
    ShouldStop,
    dask_failure,
    get_engine,
    register_engine,
    suspicious,
)
from btsmc.sweep.worker import case_parts, case_scenario_of, run_case
from btsmc.sweep.worker import case_row as sweep_case_row
from btsmc.sweep.worker import error_row as sweep_error_row

SWEEP_BLOCK_SIZE = 128
"""the most cases a sweep's batch holds: a block's rows are reported (and written to the
results file) when it ends, so smaller blocks lose less to a kill and move the progress bar;
at 64 cases and more a block runs at full speed (docs/batch.md)"""


def task_case(task: CaseTask) -> Case:
    """The case a sweep task flies, built as the pool's worker builds it
    (btsmc.sweep.worker.case_parts)."""
    scenario, variant, nominal = case_parts(task)
    vehicle = variant.vehicle
    return Case(scenario, vehicle, nominal if nominal is not None else vehicle, variant.model)


def unsupported(task: CaseTask) -> str | None:
    """Why the batch engine does not take `task` (the pool should), or None: an MCAP log per
    case, or what btsmc.batch.api.supported says of its scenario mapping."""
    if task.mcap_dir is not None:
        return "an MCAP log per case (--mcap) is written by the per-case loop"
    ctl = task.scenario_data.get("controller")
    return unbatched_reason(
        str(task.scenario_data.get("plant", "mujoco")),
        ctl.get("type") if isinstance(ctl, dict) else None,
    )


def error_row(task: CaseTask, exc: Exception) -> dict[str, Any]:
    """The `error` row of a task that raised (btsmc.sweep.run_case's)."""
    return sweep_error_row(task, f"{type(exc).__name__}: {exc}".splitlines()[0])


def case_row(task: CaseTask, case: Case, result: RunResult) -> dict[str, Any]:
    """The table row of a finished case (btsmc.sweep.worker.case_row, the pool's)."""
    return sweep_case_row(task, case.scenario, case.vehicle, result)


def run_tasks(
    tasks: Sequence[CaseTask],
    on_result: Callable[[dict[str, Any]], None],
    should_stop: Callable[[], bool] | None = None,
    *,
    threads: int | None = None,
    block_size: int = SWEEP_BLOCK_SIZE,
) -> None:
    """Fly `tasks` in batches; `on_result(row)` is told of each finished case's row (in
    completion order: a batch's rows when the batch ends)."""
    cases: list[Case] = []
    owners: list[CaseTask] = []
    for task in tasks:
        if should_stop is not None and should_stop():
            return
        if unsupported(task) is not None:
            on_result(run_case(task))  # the per-case loop, here
            continue
        try:
            case = task_case(task)
            why = unbatched_reason(case.scenario.plant, case.scenario.controller)
        except Exception as exc:  # the pool's error row (btsmc.sweep.run_case)
            on_result(error_row(task, exc))
            continue
        if why is not None:
            on_result(run_case(task))  # the per-case loop, here
            continue
        cases.append(case)
        owners.append(task)

    def on_block(indices: list[int], results: list[RunResult]) -> None:
        for i, res in zip(indices, results, strict=True):
            if res.status != "interrupted":
                on_result(case_row(owners[i], cases[i], res))

    if cases:
        run_cases(
            cases,
            threads=threads,
            keep=(),
            block_size=block_size,
            should_stop=should_stop,
            on_block=on_block,
        )


def run_batch_tasks(tasks: Sequence[CaseTask], threads: int | None = None) -> list[dict[str, Any]]:
    """Fly `tasks` as batches and return their rows: what a Dask worker runs for one batch
    (`--cluster`). `threads` default: the worker's own thread count, else all cores."""
    if threads is None:
        try:
            from distributed import get_worker

            threads = int(getattr(get_worker(), "nthreads", 0)) or None
        except (ImportError, ValueError):  # not on a Dask worker
            threads = None
    rows: list[dict[str, Any]] = []
    run_tasks(tasks, rows.append, None, threads=threads)
    return rows


def batches_of(tasks: Sequence[CaseTask], size: int) -> list[list[CaseTask]]:
    """`tasks` in batches of at most `size` that step together (the same group key), in
    first-seen order; a task whose scenario does not build is a batch of its own (its error
    row comes from the worker, as on the pool)."""
    groups: dict[Any, list[CaseTask]] = {}
    for t in tasks:
        try:
            key: Any = group_key(case_scenario_of(t)) if unsupported(t) is None else ("per case",)
        except Exception:
            key = ("error", t.case)
        groups.setdefault(key, []).append(t)
    return [g[k : k + size] for g in groups.values() for k in range(0, len(g), size)]


@register_engine("batch")
class BatchEngine:
    """The sweep engine `batch` (btsmc/sweep/engines.py's protocol), the default of `btsmc
    sweep`. On this machine, the cases the batch takes run in batches on `jobs` threads in this
    process; the others (`unsupported`: --mcap logs, a controller without a compiled law) go to
    the pool engine with `jobs` workers. With `cluster` (a Dask scheduler's address) every
    batch is one Dask task (`run_batch_tasks`) and the others go to the dask engine: a batch
    whose worker dies is run again by the scheduler (its `allowed-failures`), and one that
    cannot be run ends as `error` rows."""

    name = "batch"

    def __init__(
        self,
        *,
        jobs: int | None = None,
        cluster: str | None = None,
        notice: Callable[[str], None] | None = None,
    ) -> None:
        import os

        self.jobs = jobs or os.cpu_count() or 1
        self.cluster = cluster
        self.notice = notice or (lambda message: None)
        self.workers = 0
        self.retried: dict[int, int] = {}
        self.dashboard: str | None = None

    def run(
        self,
        tasks: Sequence[CaseTask],
        on_result: OnResult,
        should_stop: ShouldStop,
    ) -> None:
        batched = [t for t in tasks if unsupported(t) is None]
        rest = [t for t in tasks if unsupported(t) is not None]
        self.workers = self.jobs
        if rest:
            other = "pool" if self.cluster is None else "dask"
            self.notice(f"{len(rest)} cases run on the {other} engine: {unsupported(rest[0])}")
            engine = get_engine(other)(jobs=self.jobs, cluster=self.cluster, notice=self.notice)
            engine.run(rest, on_result, should_stop)
            self.retried.update(engine.retried)
            self.workers = engine.workers
        if not batched or should_stop():
            return
        if self.cluster is None:
            run_tasks(batched, on_result, should_stop, threads=self.jobs)
        else:
            self._run_on_dask(batched, on_result, should_stop)

    def _run_on_dask(
        self,
        tasks: Sequence[CaseTask],
        on_result: OnResult,
        should_stop: ShouldStop,
    ) -> None:
        """One Dask task per batch on the scheduler at `cluster` (btsmc/sweep/engines.py's
        DaskEngine connects, and counts the worker deaths the scheduler saw)."""
        from dask.distributed import as_completed

        client, local = DaskEngine(jobs=self.jobs, cluster=self.cluster).start()
        try:
            workers = client.scheduler_info()["workers"]
            self.workers = len(workers)
            # enough batches to keep every worker busy, none larger than a sweep's block
            size = max(1, min(SWEEP_BLOCK_SIZE, -(-len(tasks) // max(1, len(workers)))))
            batches = batches_of(tasks, size)
            futures = client.map(run_batch_tasks, batches, pure=False)
            batch_of = {f.key: b for f, b in zip(futures, batches, strict=True)}
            for fut in as_completed(futures):
                try:
                    rows = fut.result()
                except Exception as exc:  # KilledWorker: its workers died running it
                    why = dask_failure(exc)
                    rows = [sweep_error_row(t, why) for t in batch_of[fut.key]]
                for row in rows:
                    on_result(row)
                if should_stop():
                    client.cancel(futures)
                    break
            for key, n in suspicious(client, {k: b[0] for k, b in batch_of.items()}).items():
                first = next(b for b in batch_of.values() if b[0].case == key)
                for t in first:
                    self.retried[t.case] = n
                cases = f"cases {first[0].case}..{first[-1].case}"
                self.notice(
                    f"{cases}: their batch was on a dask worker that died ({n}x); ran again"
                )
        finally:
            client.close()
            if local is not None:
                local.close()
