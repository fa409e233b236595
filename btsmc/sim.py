"""`simulate`: build a scenario's rig and run it, in one call (btsmc/loop.py has the loop)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from btsmc.controllers.base import Controller
from btsmc.loop import CHUNK_STEPS, RunResult, RunStopped, build, run, run_info
from btsmc.plants.base import Plant
from btsmc.recorders.base import Recorder
from btsmc.scenario import Scenario
from btsmc.vehicle import Vehicle

__all__ = ["CHUNK_STEPS", "RunResult", "RunStopped", "run_info", "simulate"]


def simulate(
    scenario: Scenario,
    recorders: Sequence[Recorder] = (),
    progress: Callable[[int], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
    *,
    model: Any = None,
    controller_vehicle: Vehicle | None = None,
    plant: Plant | None = None,
    controller: Controller | None = None,
) -> RunResult:
    """Run `scenario` to its end (or to a numeric fault, or until `should_stop()`).

    `progress(n)` is told of every CHUNK_STEPS physics steps done. Recorders are started before
    the first step and always closed, whatever ends the run. `plant`, `controller`: objects a
    caller built, flown instead of the scenario's; `model`, `controller_vehicle`: see
    `btsmc.loop.build`.
    """
    rig = build(
        scenario,
        plant=plant,
        controller=controller,
        model=model,
        controller_vehicle=controller_vehicle,
    )
    return run(rig, recorders, progress=progress, should_stop=should_stop)
