"""The front door for one run: `load_scenario` and `simulate` (re-exported as `btsmc.<name>`).

    import btsmc
    result = btsmc.simulate(btsmc.load_scenario("scenarios/pid_step.yaml"))
    result.metrics["rmse"]["z"]                  # [m]
    btsmc.simulate(scenario, log="logs")         # and an MCAP log under logs/

`simulate` builds the scenario's rig and steps it (btsmc/loop.py has the loop and its order);
the CLI's `run`, `paper`, `compare` and the sweep's per-case worker all go through it.
Many runs at once: btsmc/many.py's `simulate_many`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from btsmc.loop import RunResult, build, run

if TYPE_CHECKING:
    from btsmc.controllers.base import Controller
    from btsmc.plants.base import Plant
    from btsmc.recorders.base import Recorder
    from btsmc.scenario import Scenario
    from btsmc.vehicle import Vehicle

__all__ = ["RunResult", "load_scenario", "simulate"]


def load_scenario(path: str | Path) -> Scenario:
    """Read, validate and resolve the scenario file at `path` (docs/scenarios.md); a bad file
    raises `btsmc.scenario.ScenarioError`, whose text is one line naming the file and field."""
    from btsmc.scenario import load_scenario as load

    return load(Path(path))


def simulate(
    scenario: Scenario,
    *,
    recorders: Sequence[Recorder] = (),
    log: str | Path | bool | None = None,
    progress: Callable[[int], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
    live: bool = False,
    live_port: int | None = None,
    model: Any = None,
    controller_vehicle: Vehicle | None = None,
    plant: Plant | None = None,
    controller: Controller | None = None,
    engine: str = "auto",
) -> RunResult:
    """Run `scenario` to its end (or to a numeric fault, a lost vehicle, a raising controller,
    or until `should_stop()`), and return its RunResult.

    Args:
        recorders: told of the run before its first step, of each logged sample, and closed
            whatever ends the run.
        log: an MCAP log of the run (docs/replay.md, docs/scenarios.md#log): a directory to write it in, True for the
            scenario's `log.dir`, None or False for none. The file is
            `<scenario>_<controller>_<plant>[_ideal]_<UTC time>[-k].mcap`
            (btsmc/recorders/mcap/writer.py); `result.log` is its path.
        progress: `progress(n)` is told of every CHUNK_STEPS physics steps done.
        should_stop: asked every CHUNK_STEPS steps; true ends the run as `interrupted`.
        live: also serve the run to Foxglove over the SDK's WebSocket server on 127.0.0.1
            (`live_port`, default 8765), paced to real time; with no `log` it serves without
            writing a file.
        model: a compiled MjModel to fly instead of the scenario's model file (a vehicle
            variant, btsmc/variants.py).
        controller_vehicle: the vehicle the controller's nominal model is built from (default:
            the plant's own).
        plant: a plant object a caller built, flown instead of the scenario's.
        controller: a controller object a caller built, flown instead of the scenario's.
        engine: `auto` (the compiled engine when it flies everything the scenario uses and no
            plant or controller object is given, else the loop), `loop` (btsmc/loop.py) or
            `compiled` (btsmc/single/, docs/engines.md); `result.extra["engine"]` says which
            flew.
    """
    from btsmc.single import choose_engine

    flown = choose_engine(
        scenario, engine, custom=plant is not None or controller is not None, live=live
    )
    every: list[Recorder] = list(recorders)
    mcap_log = None
    if (log is not None and log is not False) or live:
        from btsmc.recorders.mcap import LIVE_PORT, McapLog, McapRecorder, log_file_name

        path = None
        if log is not None and log is not False:
            directory = scenario.log_dir if log is True else Path(log)
            path = directory / log_file_name(scenario)
        mcap_log = McapLog(
            path,
            compression=scenario.log_compression,
            live=live,
            live_port=live_port or LIVE_PORT,
        )
        every.insert(0, McapRecorder(mcap_log))
    try:
        rig = build(
            scenario,
            plant=plant,
            controller=controller,
            model=model,
            controller_vehicle=controller_vehicle,
        )
        if flown == "compiled":
            from btsmc.single.fly import fly

            def rerun() -> RunResult:
                again = build(scenario, model=model, controller_vehicle=controller_vehicle)
                return run(again, (), should_stop=should_stop)

            result = fly(
                rig,
                every,
                controller_vehicle=controller_vehicle,
                rerun=rerun,
                progress=progress,
                should_stop=should_stop,
            )
        else:
            result = run(rig, every, progress=progress, should_stop=should_stop)
            result.extra["engine"] = "loop"
    finally:
        if mcap_log is not None:
            mcap_log.close()
    if mcap_log is not None and mcap_log.finished_path is not None:
        result.log = str(mcap_log.finished_path)
    return result
