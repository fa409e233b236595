"""`btsmc paper`'s library: the further metrics and the paper's improvement arithmetic."""

from __future__ import annotations

import math

import pytest

from btsmc import CHANNELS
from btsmc.loop import RunResult
from btsmc.metrics import RunMetrics
from btsmc.paper import (
    PAPER_IMPROVEMENT,
    PAPER_TABLE_2,
    PAPER_TABLE_3,
    PaperRun,
    improvement,
    improvement_lines,
    load_experiments,
    rmse_table,
)
from btsmc.scenario import load_scenario
from tests.helpers import SCENARIOS


def test_further_metrics_on_a_known_response():
    """A first-order step response, tau = 0.1 s: no overshoot, 2 % settling at tau ln 50; a
    constant plus alternating input: known effort and total variation."""
    scenario = load_scenario(SCENARIOS / "paper_step.yaml")
    finals = (0.18, 0.10, 0.15, 0.02)
    m = RunMetrics(scenario)
    h, tau, n = 1e-3, 0.1, 2000
    for k in range(n):
        t = k * h
        x = tuple(f * (1.0 - math.exp(-t / tau)) for f in finals)
        u = (13.7, 1.0 if k % 2 else -1.0, 2.0, 0.0)  # u1 (z), u2 (phi), u3 (theta), u4 (psi)
        m.add(t, x, finals, u, saturated=k < 500)  # type: ignore[arg-type]
    r = m.result()
    for c in CHANNELS:
        assert r["overshoot"][c] == 0.0
        assert r["settling_time"][c] == pytest.approx(tau * math.log(50.0), abs=2e-3)
    assert r["control_effort"]["z"] == pytest.approx(13.7**2 * n * h, rel=1e-9)
    assert r["control_effort"]["phi"] == pytest.approx(n * h, rel=1e-9)
    assert r["control_effort"]["theta"] == pytest.approx(4.0 * n * h, rel=1e-9)
    assert r["chattering"]["phi"] == pytest.approx(2.0 * (n - 1) / (n * h), rel=1e-9)
    assert r["chattering"]["theta"] == 0.0
    assert r["saturation_share"] == {"any_rotor": 0.25}
    # an overshooting response, and one that never settles
    m = RunMetrics(scenario)
    for k in range(n):
        t = k * h
        x = (0.18 * (1.0 + 0.5 * math.sin(0.75 * math.pi * t)), 0.1, 0.15, 0.0)
        m.add(t, x, finals, (0.0, 0.0, 0.0, 0.0), saturated=False)  # type: ignore[arg-type]
    r = m.result()
    assert r["overshoot"]["phi"] == pytest.approx(50.0, rel=1e-3)
    assert r["settling_time"]["phi"] is None and r["settling_time"]["z"] is None
    assert r["settling_time"]["theta"] == 0.0
    # a run without step references has no step metrics
    sine = RunMetrics(load_scenario(SCENARIOS / "paper_sine.yaml"))
    sine.add(0.0, (0.0,) * 4, (0.0,) * 4, (0.0,) * 4, False)  # type: ignore[arg-type]
    assert sine.result()["overshoot"] == {} and sine.result()["settling_time"] == {}


def fake_runs(table: dict[str, dict[str, float]], experiment: str) -> list[PaperRun]:
    scenario = load_experiments()[experiment]
    return [
        PaperRun(
            experiment,
            c,
            scenario,
            RunResult(experiment, "analytic", "ideal", c, "ok", 1, 0.0, {"rmse": table[c]}),
        )
        for c in table
    ]


@pytest.mark.parametrize(
    ("experiment", "table"), [("paper-step", PAPER_TABLE_2), ("paper-sine", PAPER_TABLE_3)]
)
def test_improvement_reproduces_the_papers_averages(experiment, table):
    """The paper's 'average' is the mean of the per-channel percentages (docs/btsmc.md#paper-tables)."""
    runs = fake_runs(table, experiment)
    for baseline in ("pid", "smc"):
        got = improvement(runs, experiment, baseline)
        assert got == pytest.approx(PAPER_IMPROVEMENT[(experiment, baseline)], abs=0.006)
    text = rmse_table(runs, experiment)
    assert text.count("x1.00]") == 12  # each cell: ours [paper, ratio 1]


def test_improvement_lines_give_a_ratio_per_channel_and_say_worse():
    """BTSMC's RMSE over each baseline's, per channel: a ratio below 1 with how much lower, one
    above as "×N worse"; the paper's average beside the paper's own."""
    table = {c: dict(v) for c, v in PAPER_TABLE_2.items()}
    table["btsmc"]["z"] = 100.0 * table["smc"]["z"]  # one channel far worse
    lines = improvement_lines(fake_runs(table, "paper-step"), "paper-step")
    smc = next(line for line in lines if line.startswith("BTSMC vs SMC"))
    phi = PAPER_TABLE_2["btsmc"]["phi"] / PAPER_TABLE_2["smc"]["phi"]
    assert f"phi ×{phi:.3g} ({100 * (1 - phi):.1f} % lower)" in smc
    assert "z ×100 worse" in smc
    assert "(paper +6.57 %)" in smc
    text = rmse_table(fake_runs(table, "paper-step"), "paper-step")
    assert [line.split()[:2] for line in text.splitlines()[2:6]] == [
        ["phi", "[rad]"], ["theta", "[rad]"], ["psi", "[rad]"], ["z", "[m]"]
    ]  # fmt: skip
