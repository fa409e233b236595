"""The sweep's batch engine: sweep tasks in, the pool engine's table rows out.

`run_tasks(tasks, on_result, should_stop)` builds each task's case as the pool's worker does
(the scenario from the task's mapping, its vehicle variant, the nominal or the case's own
vehicle for the controller), groups the cases into batches, flies them, and hands each finished
case's row to `on_result`: the same dict `btsmc.sweep.run_case` returns, with every metric equal
to the pool's (docs/batch.md). A task the batch cannot take (`unsupported`) is flown on the
per-case loop in this process; a task that raises while its case is built becomes an `error`
row, as on the pool. Once `should_stop()` is true no further batch starts and the unfinished
cases are not reported (as no further case starts on the pool).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING, Any

import yaml

from btsmc.batch.api import run_cases, supported
from btsmc.batch.features import unknown_features
from btsmc.batch.pack import Case
from btsmc.batch.variants import variant as cached_variant
from btsmc.scenario import Scenario, scenario_from_document
from btsmc.sim import RunResult
from btsmc.variants import make_variant
from btsmc.yaml_source import YamlDocument

if TYPE_CHECKING:
    from btsmc.sweep import CaseTask

SWEEP_BLOCK_SIZE = 128
"""the most cases a sweep's batch holds: a block's rows are reported (and written to the
results file) when it ends, so smaller blocks lose less to a kill and move the progress bar;
at 64 cases and more a block runs at full speed (docs/batch.md)"""


@lru_cache(maxsize=8)
def _nominal_vehicle(model_path: str) -> Any:
    return make_variant(model_path, {}).vehicle


def _scenario(task: CaseTask) -> Scenario:
    try:  # the sweep package's own builder, where there is one
        from btsmc.sweep.cases import case_scenario  # type: ignore[import-not-found]
    except ImportError:
        pass
    else:
        return case_scenario(task.scenario_data, task.label, Path(task.base_path))
    text = yaml.safe_dump(task.scenario_data, sort_keys=False)
    return scenario_from_document(
        YamlDocument(task.scenario_data), task.label, Path(task.base_path), text
    )


def task_case(task: CaseTask) -> Case:
    """The case a sweep task flies, built as the pool's worker builds it."""
    scenario = _scenario(task)
    variant = cached_variant(scenario.model_path, task.vehicle)
    nominal = (
        _nominal_vehicle(str(scenario.model_path)) if task.controller_model == "nominal" else None
    )
    vehicle = variant.vehicle
    return Case(scenario, vehicle, nominal if nominal is not None else vehicle, variant.model)


def unsupported(task: CaseTask) -> str | None:
    """Why the batch engine does not take `task` (the pool should), or None."""
    if task.mcap_dir is not None:
        return "an MCAP log per case (--mcap) is written by the per-case loop"
    unknown = unknown_features()
    if unknown:
        return f"the batch does not implement {', '.join(unknown)} yet"
    ctl = task.scenario_data.get("controller")
    name = ctl.get("type") if isinstance(ctl, dict) else None
    plant = task.scenario_data.get("plant", "mujoco")
    if plant not in ("analytic", "mujoco"):
        return f"plant {plant!r} has no batched version"
    if name not in ("pid", "smc", "btsmc"):
        return f"controller {name!r} has no compiled law"
    return None


def error_row(task: CaseTask, exc: Exception) -> dict[str, Any]:
    """The `error` row of a task that raised (btsmc.sweep.run_case's)."""
    message = f"{type(exc).__name__}: {exc}".splitlines()[0]
    return {
        "case": task.case,
        **task.values,
        "status": "error",
        "steps": 0,
        "message": message,
        "_json": {"case": task.case, "params": task.values, "status": "error", "message": message},
        "_wall_s": 0.0,
    }


def case_row(task: CaseTask, case: Case, result: RunResult) -> dict[str, Any]:
    """The table row of a finished case (btsmc.sweep._run_case's)."""
    sc, v = case.scenario, case.vehicle
    row: dict[str, Any] = {"case": task.case}
    row.update(task.values)
    row.update(
        {
            "scenario": sc.name,
            "plant": sc.plant,
            "actuation": sc.actuation,
            "controller": sc.controller,
            "seed": sc.seed,
            "mass_kg": v.mass_kg,
            "inertia_x_kgm2": v.inertia_kgm2[0],
            "inertia_y_kgm2": v.inertia_kgm2[1],
            "inertia_z_kgm2": v.inertia_kgm2[2],
            "translational_drag_z": v.translational_drag[2],
            "rotational_drag_z": v.rotational_drag[2],
            "status": result.status,
            "steps": result.steps,
            "message": result.message,
        }
    )
    for metric, values in result.metrics.items():
        for key, value in values.items():
            row[f"{metric}.{key}"] = value
    row["_json"] = {**result.as_json(), "case": task.case, "params": task.values}
    row["_wall_s"] = result.wall_s
    return row


def _per_case(task: CaseTask) -> dict[str, Any]:
    """A task flown on the per-case loop in this process (what the pool's worker does)."""
    from btsmc.sweep import run_case

    return run_case(task)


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
            on_result(_per_case(task))
            continue
        try:
            case = task_case(task)
            why = supported(case.scenario)
        except Exception as exc:  # the pool's error row (btsmc.sweep.run_case)
            on_result(error_row(task, exc))
            continue
        if why is not None:
            on_result(_per_case(task))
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


class BatchEngine:
    """The sweep engine `batch` (btsmc/sweep/engines.py's protocol): the cases the batch takes
    run in batches on `jobs` threads in this process; the others (`unsupported`: --mcap logs)
    go to the pool engine with `jobs` workers. `cluster` is not supported yet."""

    name = "batch"

    def __init__(
        self,
        *,
        jobs: int | None = None,
        cluster: str | None = None,
        notice: Callable[[str], None] | None = None,
    ) -> None:
        if cluster is not None:
            raise ValueError("the batch engine runs on this machine; --cluster needs --engine dask")
        import os

        self.jobs = jobs or os.cpu_count() or 1
        self.notice = notice or (lambda message: None)
        self.workers = 0
        self.retried: dict[int, int] = {}
        self.dashboard: str | None = None

    def run(
        self,
        tasks: Sequence[CaseTask],
        on_result: Callable[[dict[str, Any]], None],
        should_stop: Callable[[], bool],
    ) -> None:
        batched = [t for t in tasks if unsupported(t) is None]
        rest = [t for t in tasks if unsupported(t) is not None]
        self.workers = self.jobs
        if rest:
            from btsmc.sweep.engines import get_engine  # type: ignore[import-not-found]

            self.notice(f"{len(rest)} cases run on the pool: {unsupported(rest[0])}")
            pool = get_engine("pool")(jobs=self.jobs, notice=self.notice)
            pool.run(rest, on_result, should_stop)
            self.retried = dict(pool.retried)
        if batched and not should_stop():
            run_tasks(batched, on_result, should_stop, threads=self.jobs)


def register() -> bool:
    """Register `BatchEngine` as the sweep engine `batch`, where the sweep package has an
    engine registry; whether it did."""
    try:
        from btsmc.sweep.engines import ENGINES, register_engine  # type: ignore[import-not-found]
    except ImportError:
        return False
    if "batch" not in ENGINES:
        register_engine("batch")(BatchEngine)
    return True
