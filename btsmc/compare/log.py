"""The MCAP log of `btsmc compare`: both closed-loop runs in one file, topics prefixed by plant.

One `McapLog` (btsmc.recorders.mcap) holds the MuJoCo run under `/mujoco/...` and the
analytic run under `/analytic/...` (frames 'mujoco/base_link', 'analytic/base_link'), each with
its own `btsmc.run` and `btsmc.summary` metadata. The file is named
`<scenario>_<controller>_compare[_ideal]_<UTC yyyymmddThhmmss>.mcap`, the controller's name
written as `btsmc run` writes it (btsmc/filenames.py: no ':').

The comparison records every control step (the open-loop replay needs each applied command);
the log keeps the scenario's own `log.rate` by passing on every k-th sample only, and its
`btsmc.run` scenario text is that of the plant's run as logged: the scenario with `plant` set,
its `log.rate` kept.
"""

from __future__ import annotations

from datetime import UTC, datetime
from pathlib import Path

from btsmc.filenames import safe_name
from btsmc.recorders.base import Recorder
from btsmc.recorders.thinned import LoggedAs
from btsmc.scenario import Scenario


def compare_log_name(scenario: Scenario, when: datetime | None = None) -> str:
    stamp = (when or datetime.now(UTC)).strftime("%Y%m%dT%H%M%S")
    actuation = "_ideal" if scenario.actuation == "ideal" else ""
    controller = safe_name(scenario.controller)  # `pkg.mod:Class` as `pkg.mod-Class`
    return f"{scenario.name}_{controller}_compare{actuation}_{stamp}.mcap"


class CompareLog:
    """The one MCAP file of a comparison; `recorders(plant)` gives that plant's run its writer.

    Call `close()` when both runs are done (the file is renamed from .partial then)."""

    def __init__(self, scenario: Scenario, log_dir: Path | None) -> None:
        from btsmc.recorders.mcap import McapLog

        directory = log_dir if log_dir is not None else scenario.log_dir
        self.log = McapLog(
            directory / compare_log_name(scenario), compression=scenario.log_compression
        )
        self.scenario = scenario
        self.every = scenario.log_substeps

    def recorders(self, plant: str) -> list[Recorder]:
        text = self.scenario.with_overrides(plant=plant).text
        return [LoggedAs(self.log.recorder(f"/{plant}"), self.every, text)]

    def close(self) -> None:
        self.log.close()

    def paths(self) -> list[str]:
        return [str(self.log.path)] if self.log.closed and self.log.path.exists() else []
