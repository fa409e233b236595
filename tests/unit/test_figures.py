"""The figures are drawn from every sample or its min/max envelope, never one sample in k.

A controller whose inputs alternate between two values on every control step (SMC's chattering,
docs/scenarios.md#log) flies the real loop on the analytic plant; `btsmc paper`'s figure
recorder keeps the run, and the input figure's lines, read back from the matplotlib artists, span
both values everywhere in the run.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from btsmc import figures
from btsmc.controllers.params import ControllerParams
from btsmc.loop import build, run
from btsmc.recorders.envelope import EnvelopeRecorder
from btsmc.scenario import load_scenario
from btsmc.state import Reference, State, Vec4
from tests.helpers import write_scenario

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


def alternating_run(tmp_path: Path, recorder: EnvelopeRecorder) -> EnvelopeRecorder:
    path = write_scenario(
        tmp_path, name="alternating", duration=2.0, plant="analytic", actuation="ideal"
    )
    scenario = load_scenario(path).derive(**{"limits.attitude_error": None, "limits.rate": None})
    plant = build(scenario).plant
    hover_n = plant.vehicle.mass_kg * plant.vehicle.gravity_m_s2
    rig = build(scenario, plant=plant, controller=Alternating(hover_n))  # type: ignore[arg-type]
    result = run(rig, [recorder])
    assert result.steps == scenario.n_steps
    return recorder


def test_the_input_figure_shows_both_values_of_an_input_alternating_every_step(
    tmp_path: Path,
) -> None:
    recorder = alternating_run(tmp_path, EnvelopeRecorder(max_points=400, zoom_s=0.5))
    assert recorder.info is not None and recorder.info.n_samples == 2000  # > the 400 points
    fig = figures.input_figure({"smc": recorder}, "alternating u2")
    u2_axis = fig.axes[figures.CHANNELS.index("phi")]
    (line,) = [ln for ln in u2_axis.get_lines() if ln.get_label() == "SMC"]
    t = np.asarray(line.get_xdata(), dtype=float)
    u2 = np.asarray(line.get_ydata(), dtype=float)
    plt.close(fig)
    assert len(u2) <= 400
    assert set(np.unique(u2)) == {HIGH, LOW}  # both values, nothing in between
    for lo in np.arange(0.0, 2.0, 0.25):  # and in every quarter second of the run
        window = u2[(t >= lo) & (t < lo + 0.25)]
        assert window.min() == LOW and window.max() == HIGH, lo
    zoom = recorder.zoom
    assert zoom.t[-1] <= 0.5 and set(np.unique(zoom.u_cmd[:, 1])) == {HIGH, LOW}
