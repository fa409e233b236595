"""Run a loaded scenario with the recorders a command asks for: the library side of `btsmc run`.

Everything the CLI does is callable from here with the same names (the thin CLI of
docs/architecture.md#the-seams).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

from btsmc.recorders.base import Recorder
from btsmc.scenario import Scenario
from btsmc.sim import RunResult, simulate


def run_scenario(
    scenario: Scenario,
    log_dir: Path | None = None,
    log: bool = True,
    extra_recorders: Sequence[Recorder] = (),
    progress: Callable[[int], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
    *,
    live: bool = False,
    live_port: int | None = None,
) -> RunResult:
    """Run `scenario`, logging it to MCAP under `log_dir` (default: the scenario's log dir).

    The log is `<log_dir>/<scenario>_<controller>_<plant>[_ideal]_<UTC time>[-k].mcap`
    (btsmc/recorders/mcap.py). `live` also serves the run to Foxglove over the SDK's WebSocket
    server on 127.0.0.1 (`live_port`, default 8765), paced to real time; with `log=False` it
    serves without writing a file.
    """
    recorders: list[Recorder] = list(extra_recorders)
    mcap_log = None
    if log or live:
        from btsmc.recorders.mcap import LIVE_PORT, McapLog, McapRecorder, log_file_name

        directory = log_dir if log_dir is not None else scenario.log_dir
        mcap_log = McapLog(
            directory / log_file_name(scenario) if log else None,
            compression=scenario.log_compression,
            live=live,
            live_port=live_port or LIVE_PORT,
        )
        recorders.insert(0, McapRecorder(mcap_log))
    try:
        result = simulate(scenario, recorders, progress=progress, should_stop=should_stop)
    finally:
        if mcap_log is not None:
            mcap_log.close()
    if mcap_log is not None and mcap_log.finished_path is not None:
        result.log = str(mcap_log.finished_path)
    return result
