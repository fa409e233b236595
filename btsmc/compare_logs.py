"""The MCAP log of `btsmc compare`: both closed-loop runs in one file, topics prefixed by plant.

(Filled in against btsmc/recorders/mcap.py once it lands.)
"""

from __future__ import annotations

from pathlib import Path

from btsmc.recorders.base import Recorder
from btsmc.scenario import Scenario


class CompareLog:
    def __init__(self, scenario: Scenario, log_dir: Path | None) -> None:
        self.scenario = scenario
        self.directory = log_dir if log_dir is not None else scenario.log_dir
        self._paths: list[str] = []

    def recorders(self, plant: str) -> list[Recorder]:
        return []

    def paths(self) -> list[str]:
        return self._paths
