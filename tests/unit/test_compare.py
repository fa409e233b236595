"""`btsmc compare`'s library: the divergence numbers, the amplitude sweep, the replay's noise and the
study (effects, figures, log) called in process.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from btsmc.compare import (
    DIVERGENCE_CHANNELS,
    NoSineReference,
    Sweep,
    SweepRow,
    divergence,
    rmse_relative_difference,
    with_attitude_amplitude,
)
from btsmc.scenario import SineRef, load_scenario
from tests.helpers import sine_file, write_scenario


def test_divergence_numbers():
    t = np.arange(5) * 0.1
    a = np.zeros((5, 6))
    b = np.zeros((5, 6))
    b[:, 0] = [0.0, 0.005, 0.02, -0.03, 0.0]  # phi: crosses 0.01 at t = 0.2
    b[:, 3] = 0.004  # z: never crosses
    div = divergence(t, a, b, threshold=0.01)
    assert set(div) == set(DIVERGENCE_CHANNELS)
    assert div["phi"]["max_abs"] == pytest.approx(0.03)
    assert div["phi"]["rms"] == pytest.approx(math.sqrt((0.005**2 + 0.02**2 + 0.03**2) / 5))
    assert div["phi"]["t_exceed"] == pytest.approx(0.2)
    assert div["z"]["t_exceed"] is None and div["z"]["rms"] == pytest.approx(0.004)
    # a replay that stopped early is compared over the samples it has
    short = divergence(t, a[:2], b, threshold=0.01)
    assert short["phi"]["max_abs"] == pytest.approx(0.005)


def test_relative_rmse_difference():
    a = {"rmse": {"phi": 0.1, "theta": 0.2, "psi": 0.0, "z": 0.0}}
    m = {"rmse": {"phi": 0.11, "theta": 0.1, "psi": 0.0, "z": 1.0}}
    rel = rmse_relative_difference(a, m)
    assert rel["phi"] == pytest.approx(0.1) and rel["theta"] == pytest.approx(0.5)
    assert rel["psi"] == 0.0 and rel["z"] == math.inf


def test_amplitude_is_set_on_attitude_sines_only(tmp_path):
    s = load_scenario(sine_file(tmp_path))
    t = with_attitude_amplitude(s, 0.05)
    refs = t.spec.references
    for c in ("phi", "theta", "psi"):
        r = getattr(refs, c)
        assert isinstance(r, SineRef) and r.amplitude == 0.05
    assert refs.theta.phase == pytest.approx(math.pi / 2) and refs.psi.omega == 1.0
    assert refs.z == s.spec.references.z
    assert t.name == "cmp-sine-a0p05"
    assert t.references()(0.0).value[1] == pytest.approx(0.05)  # theta = 0.05 cos(0)
    text = yaml.safe_load(t.text)  # the text describes the changed scenario
    assert text["name"] == "cmp-sine-a0p05" and text["references"]["psi"]["amplitude"] == 0.05
    assert text["references"]["z"] == {"type": "ramp", "slope": 0.2}
    step = load_scenario(write_scenario(tmp_path))
    with pytest.raises(NoSineReference):
        with_attitude_amplitude(step, 0.1)


def test_first_divergent_amplitude_is_the_smallest_past_the_limit():
    class Fake:
        def __init__(self, rel):
            self._rel = rel

        def rmse_relative_difference(self):
            return self._rel

    rows = [
        SweepRow(0.5, Fake({"phi": 0.2, "theta": 0.0, "psi": 0.0, "z": 0.0})),  # type: ignore[arg-type]
        SweepRow(0.1, Fake({"phi": 0.01, "theta": 0.0, "psi": 0.0, "z": 0.0})),  # type: ignore[arg-type]
        SweepRow(0.3, Fake({"phi": 0.09, "theta": 0.0, "psi": 0.12, "z": 0.0})),  # type: ignore[arg-type]
    ]
    sweep = Sweep(scenario=None, rows=rows, limit=0.1)  # type: ignore[arg-type]
    assert sweep.first_divergent_amplitude() == 0.3
    assert sweep.first_divergent_amplitude(("phi",)) == 0.5
    assert sweep.first_divergent_amplitude(("theta",)) is None


def test_noisy_disturbances_replay_draw_for_draw(tmp_path):
    from btsmc.compare import compare, replay
    from btsmc.plants import make_plant

    path = sine_file(tmp_path, duration=0.3)
    path.write_text(
        path.read_text()
        + "  - {channel: theta, type: noise, std: 0.02}\n  - {channel: z, type: noise, std: 0.5}\n"
    )
    comp = compare(load_scenario(path))
    s = comp.scenario
    for name in ("analytic", "mujoco"):
        rec = comp.recordings[name]
        assert np.abs(rec.disturbance[:, 1]).max() > 0.0  # the noise is there
        r = replay(s, make_plant(s, name=name), rec.omega_sq)
        np.testing.assert_array_equal(r.outputs, rec.outputs())


def test_study_is_the_whole_command_effects_figures_and_log(tmp_path):
    from btsmc.compare import EFFECTS, study

    scenario = load_scenario(sine_file(tmp_path, duration=0.15))
    figs, logs = tmp_path / "figs", tmp_path / "logs"
    counts: list[int] = []
    comp = study(scenario, log_dir=logs, effects=True, figures=figs, progress=counts.append)
    assert comp.status == "ok" and comp.stopped == ""
    assert counts[-1] == 2 * scenario.n_steps  # one count over both closed-loop runs
    assert list(comp.extra["effects"]) == [e.key for e in EFFECTS]
    assert set(comp.extra["rotor_limits"]) == {"analytic", "mujoco"}
    assert comp.extra["rotor_spin_closed_loop"]["status"] == "ok"
    assert len(comp.extra["figures"]) == 3 + len(EFFECTS)
    assert all(Path(f).is_file() for f in comp.extra["figures"])
    assert comp.logs == [str(p) for p in logs.glob("*.mcap")] and comp.log == comp.logs[0]


def test_a_study_stopped_in_the_comparison_says_so_and_keeps_its_log(tmp_path):
    from btsmc.compare import study

    scenario = load_scenario(sine_file(tmp_path, duration=0.15))
    comp = study(scenario, log_dir=tmp_path, effects=True, should_stop=lambda: True)
    assert comp.status == "interrupted" and comp.stopped == "comparison"
    assert "effects" not in comp.extra and comp.open_loop == {}
    assert len(comp.logs) == 1 and Path(comp.logs[0]).is_file()


def test_compare_figures_show_both_plants_and_where_a_replay_was_lost(tmp_path):
    """The closed-loop figure draws MuJoCo wide underneath and the analytic plant thin and
    dashed on top (both visible where they agree); an open-loop replay lost past the flight
    envelope (here a tight limits.z_error that the closed loops keep) is marked where it ended."""
    import matplotlib.pyplot as plt

    from btsmc.compare import compare
    from btsmc.compare.figures import closed_loop_plot, open_loop_plot

    path = sine_file(tmp_path, duration=2.0)
    path.write_text(path.read_text() + "limits: {z_error: 0.1}\n")
    comp = compare(load_scenario(path))
    assert {r.status for r in comp.closed_loop.values()} == {"ok"}
    lost = {t: o for t, o in comp.open_loop.items() if o.status == "lost"}
    assert lost, {t: o.status for t, o in comp.open_loop.items()}
    fig = open_loop_plot(comp)
    for target, o in lost.items():
        end = float(o.t[-1])
        assert end < 2.0
        for ax in fig.axes:  # every channel's panel marks it
            marks = [ln for ln in ax.get_lines() if ln.get_label().startswith(f"{target} lost at")]
            assert len(marks) == 1 and marks[0].get_xdata()[0] == end
            verticals = [ln for ln in ax.get_lines() if list(ln.get_xdata()) == [end, end]]
            assert verticals
    assert "replay lost" in fig.texts[0].get_text()
    plt.close(fig)
    fig = closed_loop_plot(comp)
    for ax in fig.axes:
        lines = {ln.get_label(): ln for ln in ax.get_lines()}
        mujoco, analytic = lines["mujoco"], lines["analytic"]
        assert mujoco.get_linewidth() > analytic.get_linewidth()
        assert analytic.get_zorder() > mujoco.get_zorder() and analytic.get_linestyle() == "--"
    plt.close(fig)
