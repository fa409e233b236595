"""A log at the scenario's own rate, for a run that records every control step for other reasons.

`btsmc compare` (its open-loop replay needs every applied command) and `btsmc paper --figures`
(its figures are drawn from every control step) fly a run with `log.rate` lifted to the control
rate, so that every recorder of the run gets every control step; their MCAP log must still be
the log the scenario file asks for. `LoggedAs(inner, every, scenario_text)` passes every
`every`-th sample on to `inner` and tells it the scenario text of the file as it is (log.rate
kept), so the log reads back as a run of that file (`btsmc report`).
"""

from __future__ import annotations

import dataclasses

from btsmc.recorders.base import Recorder, RunInfo
from btsmc.recorders.decimated import DecimatedRecorder


class LoggedAs(DecimatedRecorder):
    """Every `every`-th sample to `inner`, told `scenario_text` as the run's scenario."""

    def __init__(self, inner: Recorder, every: int, scenario_text: str) -> None:
        super().__init__(inner, every)
        self.scenario_text = scenario_text

    def start(self, info: RunInfo) -> None:
        super().start(dataclasses.replace(info, scenario_text=self.scenario_text))
