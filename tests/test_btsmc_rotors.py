"""The bundled rotor tuning of BTSMC flies the paper's step on MuJoCo with real rotor limits,
where Section 4's tuning cannot (erratum 27)."""

from __future__ import annotations

from btsmc.paper import shortened
from btsmc.scenario import load_scenario
from btsmc.sim import simulate
from tests.conftest import ROOT


def test_smoothed_btsmc_flies_on_real_rotors():
    scenario = shortened(load_scenario(ROOT / "scenarios" / "btsmc_rotors_step.yaml"), 4.0, 5e-4)
    assert (scenario.plant, scenario.actuation, scenario.controller) == (
        "mujoco",
        "rotors",
        "btsmc",
    )
    result = simulate(scenario)
    assert result.status == "ok", result.message
    final = result.metrics["final_abs_error"]
    assert max(final[c] for c in ("phi", "theta", "psi")) < 0.01  # rad, from 0.10-0.18 rad steps
    assert final["z"] < 0.005  # m, from a 0.02 m step
    assert result.metrics["saturation_share"]["any_rotor"] < 0.05


def test_the_papers_tuning_saturates_real_rotors():
    """The same step with Section 4's tuning: the rotors clamp almost all the time."""
    scenario = load_scenario(ROOT / "scenarios" / "paper_step.yaml").with_overrides(
        plant="mujoco", actuation="rotors"
    )
    result = simulate(shortened(scenario, 0.5, 5e-4))
    assert result.metrics["saturation_share"]["any_rotor"] > 0.9
