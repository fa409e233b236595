"""Each controller's defaults fly every bundled scenario on MuJoCo with rotor limits (shortened
to 2-3 s to keep the suite quick; the README's tables are the 20 s runs)."""

from __future__ import annotations

import pytest

from btsmc.paper import report, run_paper, shortened
from btsmc.scenario import load_scenario
from btsmc.simulation import simulate
from tests.helpers import ROOT


@pytest.mark.slow
def test_defaults_fly_the_paper_experiments_on_rotors():
    runs = run_paper(plant="mujoco", actuation="rotors", log=False, duration_s=2.0)
    assert len(runs) == 12
    for run in runs:
        m = run.result.metrics
        assert run.result.status == "ok", (run.experiment, run.controller, run.result.message)
        assert m["max_abs_error"]["z"] < 0.5, (run.experiment, run.controller)
    text = report(runs)
    assert "tunings: PID rotors, SMC rotors, BTSMC rotors" in text
    assert "sat. [%]" in text


@pytest.mark.parametrize("controller", ["pid", "smc", "btsmc"])
@pytest.mark.parametrize(
    "name",
    ["pid_step", "btsmc_rotors_step", "rotors_manoeuvre", "rotors_wind", "rotors_sensors_wind"],
)
def test_defaults_fly_the_other_bundled_scenarios_on_rotors(name, controller):
    scenario = load_scenario(ROOT / "scenarios" / f"{name}.yaml").with_overrides(
        "mujoco", "rotors", controller
    )
    result = simulate(shortened(scenario, 3.0, None))
    assert result.status == "ok", result.message
    assert result.metrics["max_abs_error"]["z"] < 0.1
