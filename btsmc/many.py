"""The front door for many runs: `simulate_many` (re-exported as `btsmc.simulate_many`).

    import btsmc
    base = btsmc.load_scenario("scenarios/paper_step.yaml")
    batch = btsmc.simulate_many([base] * 8, threads=2)
    batch.results[0].metrics["rmse"]["phi"]          # [rad], as btsmc.simulate gives it
    sweep = btsmc.simulate_many("scenarios/sweeps/paper_step_mass.yaml")
    sweep.params[0], sweep.metrics("rmse", "z")       # case 0's varied values; every case's [m]

The cases run on the batch engine (btsmc/batch, docs/batch.md), whose numbers are those of
`btsmc.simulate`; a case it has no compiled version of (an outside controller) is flown on the
per-case loop in this process.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from btsmc.batch.api import BatchResult
    from btsmc.scenario import Scenario
    from btsmc.vehicle import Vehicle

__all__ = ["simulate_many"]


def simulate_many(
    scenarios_or_sweep_file: Sequence[Scenario] | str | Path,
    *,
    models: Any = None,
    controller_vehicle: Vehicle | Sequence[Vehicle] | None = None,
    threads: int | None = None,
    keep: Sequence[str] | None = None,
    should_stop: Callable[[], bool] | None = None,
) -> BatchResult:
    """Fly many cases in batches and return each one's RunResult (and kept samples).

    Args:
        scenarios_or_sweep_file: loaded scenarios, or the path of a sweep file (docs/scenarios.md
            "Sweep files"): then every case of it in case order, `params[i]` holding case i's
            varied values, with its vehicle variant and controller vehicle as `btsmc sweep`
            flies it.
        models: for scenarios only, as `btsmc.batch.run_batch` takes it: one compiled MjModel
            for all, one per scenario, or None (each scenario's model file).
        controller_vehicle: for scenarios only, as `btsmc.batch.run_batch` takes it: one Vehicle
            for all, one per scenario, or None (each plant's own).
        threads: numba/MuJoCo threads (default: all cores).
        keep: the sampled fields to return (t, x, ref, u); default all for scenarios, none
            (metrics only) for a sweep file.
        should_stop: asked between blocks; the cases not flown are left out of the result.
    """
    from btsmc.batch.api import run_batch, run_cases
    from btsmc.batch.blocks import KEEP_FIELDS

    if isinstance(scenarios_or_sweep_file, str | Path):
        if models is not None or controller_vehicle is not None:
            raise TypeError("models and controller_vehicle come from the sweep file itself")
        from btsmc.sweep import load_sweep
        from btsmc.sweep.batch_engine import task_case

        sweep = load_sweep(scenarios_or_sweep_file)
        cases = [task_case(t) for t in sweep.tasks]
        result = run_cases(
            cases, threads=threads, keep=() if keep is None else keep, should_stop=should_stop
        )
        result.params = [dict(t.values) for t in sweep.tasks[: len(result.results)]]
        return result
    return run_batch(
        list(scenarios_or_sweep_file),
        models=models,
        controller_vehicle=controller_vehicle,
        threads=threads,
        keep=KEEP_FIELDS if keep is None else keep,
        should_stop=should_stop,
    )
