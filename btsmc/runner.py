"""Run a loaded scenario with the recorders a command asks for: the library side of `btsmc run`.

Everything the CLI does is callable from here with the same names (ARCHITECTURE.md, thin CLI).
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
) -> RunResult:
    """Run `scenario`, logging it to MCAP under `log_dir` (default: the scenario's log dir)."""
    recorders: list[Recorder] = list(extra_recorders)
    mcap = None
    if log:
        from btsmc.recorders.mcap import McapRecorder, log_file_name

        directory = log_dir if log_dir is not None else scenario.log_dir
        mcap = McapRecorder(directory / log_file_name(scenario))
        recorders.insert(0, mcap)
    result = simulate(scenario, recorders, progress=progress, should_stop=should_stop)
    if mcap is not None and mcap.log.closed:
        result.log = str(mcap.path)
    return result
