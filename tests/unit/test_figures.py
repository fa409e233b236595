"""The figures are drawn from every sample or its min/max envelope, never one sample in k.

A controller whose inputs alternate between two values on every control step (chattering,
docs/scenarios.md#log) flies the real loop on the analytic plant at 1e-4 s, recorded as `btsmc
paper --figures` records its runs; the input figure's lines, read back from the matplotlib
artists, span both values everywhere in the run, though the default log keeps one step in 10.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np

from btsmc import figures
from btsmc.controllers.params import ControllerParams
from btsmc.logread import read_log
from btsmc.loop import build, run
from btsmc.paper import figure_run
from btsmc.recorders.envelope import EnvelopeRecorder
from btsmc.recorders.minmax import MAX_POINTS
from btsmc.scenario import load_scenario
from btsmc.state import Reference, State, Vec4
from tests.helpers import topic_counts, write_scenario

HIGH, LOW = 9.42, -9.42
"""u2 [N] on alternate control steps (what SMC's u2 does on the paper's sine after 5 s)"""


class Alternating:
    """Hover thrust, and u2 = HIGH and LOW on alternate calls (u3 = u4 = 0)."""

    diagnostic_names: tuple[str, ...] = ()

    def __init__(self, hover_n: float) -> None:
        self.diagnostics: list[float] = []
        self.hover_n = hover_n
        self.params = ControllerParams()
        self.calls = 0

    def reset(self) -> None:
        self.calls = 0

    def __call__(self, t: float, state: State, ref: Reference) -> Vec4:
        self.calls += 1
        return (self.hover_n, HIGH if self.calls % 2 else LOW, 0.0, 0.0)

    def realised(self, u: Vec4) -> None:
        return None


def alternating_run(tmp_path: Path, log: bool = False) -> tuple[EnvelopeRecorder, Any]:
    """6000 control steps of the alternating controller at 1e-4 s (the default log keeps 1 kHz,
    one step in 10), recorded as `btsmc paper --figures` records a run (`figure_run`)."""
    path = write_scenario(
        tmp_path, name="alternating", duration=0.6, timestep=0.0001, plant="analytic",
        actuation="ideal",
    )  # fmt: skip
    scenario = load_scenario(path).derive(**{"limits.attitude_error": None, "limits.rate": None})
    assert scenario.log_substeps == 10
    flown, recorders, mcap = figure_run(scenario, log, tmp_path / "logs")
    plant = build(flown).plant
    hover_n = plant.vehicle.mass_kg * plant.vehicle.gravity_m_s2
    rig = build(flown, plant=plant, controller=Alternating(hover_n))  # type: ignore[arg-type]
    result = run(rig, recorders)
    assert result.steps == scenario.n_steps == 6000
    envelope = recorders[-1]
    assert isinstance(envelope, EnvelopeRecorder)
    return envelope, mcap


def test_the_input_figure_shows_both_values_of_an_input_alternating_every_step(
    tmp_path: Path,
) -> None:
    recorder, _ = alternating_run(tmp_path)
    assert recorder.info is not None and recorder.info.n_samples == 6000  # every control step
    fig = figures.input_figure({"smc": recorder}, "alternating u2")
    u2_axis = fig.axes[figures.CHANNELS.index("phi")]
    (line,) = [ln for ln in u2_axis.get_lines() if ln.get_label() == "SMC"]
    t = np.asarray(line.get_xdata(), dtype=float)
    u2 = np.asarray(line.get_ydata(), dtype=float)
    plt.close(fig)
    assert len(u2) <= MAX_POINTS < 6000  # an envelope, not every sample
    assert set(np.unique(u2)) == {HIGH, LOW}  # both values, nothing in between
    for lo in np.arange(0.0, 0.6, 0.025):  # and in every 25 ms of the run
        window = u2[(t >= lo) & (t < lo + 0.025)]
        assert window.min() == LOW and window.max() == HIGH, lo
    zoom = recorder.zoom
    assert set(np.unique(zoom.u_cmd[:, 1])) == {HIGH, LOW}


def test_the_figures_run_keeps_the_file_s_log_rate_in_its_log(tmp_path: Path) -> None:
    """The run behind the figures records every control step; its MCAP log is still the one the
    file asks for: one control step in 10, with the file's own text."""
    _, mcap = alternating_run(tmp_path, log=True)
    log = mcap.log.finished_path
    assert log is not None and log.parent == tmp_path / "logs"
    assert topic_counts(log)["/quad/tracking"] == 600
    run = read_log(log)
    assert "log.rate" not in run.info.scenario_text and run.info.sample_period_s == 1e-3
