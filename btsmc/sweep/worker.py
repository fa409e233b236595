"""Running one case, wherever it runs (this process, a pool worker, a Dask worker): its table row.

A row is a flat mapping: `case`, the varied parameters, the resolved case, `status`, `steps`,
`message`, then every metric as `metric.channel`. Keys starting with `_` are not columns:
`_json` is the case's `--json` object and `_wall_s` its wall time.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING, Any

from btsmc.sweep.cases import CaseTask, case_scenario
from btsmc.variants import VehicleVariant, cached_variant, make_variant

if TYPE_CHECKING:
    from btsmc.loop import RunResult
    from btsmc.scenario import Scenario
    from btsmc.vehicle import Vehicle


@lru_cache(maxsize=8)
def _nominal_vehicle(model_path: str) -> Any:
    return make_variant(model_path, {}).vehicle


def case_scenario_of(task: CaseTask) -> Scenario:
    """The task's scenario, validated (btsmc.sweep.cases.case_scenario)."""
    return case_scenario(task.scenario_data, task.label, Path(task.base_path))


def case_parts(task: CaseTask) -> tuple[Scenario, VehicleVariant, Vehicle | None]:
    """What a case flies, on every engine: its scenario, its vehicle variant (the compiled
    model and the vehicle read back from it), and the nominal vehicle its controller is built
    from (None: the variant's own, `controller_model: actual`)."""
    scenario = case_scenario_of(task)
    variant = cached_variant(scenario.model_path, task.vehicle)
    nominal = (
        _nominal_vehicle(str(scenario.model_path)) if task.controller_model == "nominal" else None
    )
    return scenario, variant, nominal


def error_row(task: CaseTask, message: str) -> dict[str, Any]:
    """The row of a case that did not run to a result: status 'error' and why."""
    return {
        "case": task.case,
        **task.values,
        "status": "error",
        "steps": 0,
        "message": message,
        "_json": {
            "case": task.case,
            "params": task.values,
            "status": "error",
            "message": message,
        },
        "_wall_s": 0.0,
    }


def run_case(task: CaseTask) -> dict[str, Any]:
    """Run one case; the table row: case, parameters, resolved vehicle, status, metrics.

    A case that raises (a bug, not a numeric fault: those end as status 'failed') becomes a row
    with status 'error' and the exception as its message, so one bad case never loses the rest.
    """
    try:
        return _run_case(task)
    except Exception as exc:  # reported in the row and by the CLI (exit 1)
        return error_row(task, f"{type(exc).__name__}: {exc}".splitlines()[0])


def _run_case(task: CaseTask) -> dict[str, Any]:
    from btsmc.simulation import simulate

    scenario, variant, nominal = case_parts(task)
    recorders = []
    log = None
    if task.mcap_dir is not None:
        from btsmc.recorders.mcap import McapRecorder, log_file_name

        log_path = Path(task.mcap_dir) / log_file_name(scenario)
        log_path.parent.mkdir(parents=True, exist_ok=True)
        recorders.append(McapRecorder(log_path, compression=scenario.log_compression))
        log = str(log_path)
    result = simulate(
        scenario, recorders=recorders, model=variant.model, controller_vehicle=nominal
    )
    result.log = str(recorders[0].path) if recorders else log  # the name taken (maybe '-1')
    return case_row(task, scenario, variant.vehicle, result)


def case_row(task: CaseTask, scenario: Scenario, v: Vehicle, result: RunResult) -> dict[str, Any]:
    """The table row of a case that ran: what any engine reports to `on_result` for it."""
    row: dict[str, Any] = {"case": task.case}
    row.update(task.values)
    row.update(
        {
            "scenario": scenario.name,
            "plant": scenario.plant,
            "actuation": scenario.actuation,
            "controller": scenario.controller,
            "seed": scenario.seed,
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
    # the engine that flew a case is not part of its row: every sweep engine gives the same table
    flown = {k: v for k, v in result.as_json().items() if k != "engine"}
    row["_json"] = {**flown, "case": task.case, "params": task.values}
    row["_wall_s"] = result.wall_s
    return row
