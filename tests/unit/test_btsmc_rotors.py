"""The bundled rotor tuning of BTSMC flies the paper's step on MuJoCo with real rotor limits,
where Section 4's tuning cannot: named on rotors, it saturates and the vehicle is lost."""

from __future__ import annotations

from btsmc.paper import shortened
from btsmc.scenario import load_scenario
from btsmc.simulation import simulate
from tests.helpers import ROOT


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


def test_the_papers_tuning_saturates_real_rotors_and_is_lost(tmp_path):
    """The same step with Section 4's tuning named (`tuning: paper`): the rotors saturate
    almost all the time, and the run ends `lost`."""
    text = (ROOT / "scenarios" / "paper_step.yaml").read_text()
    path = tmp_path / "paper_tuning.yaml"
    path.write_text(text.replace("  type: btsmc\n", "  type: btsmc\n  params: {tuning: paper}\n"))
    scenario = load_scenario(path).with_overrides(plant="mujoco", actuation="rotors")
    result = simulate(shortened(scenario, 4.0, 5e-4))
    assert result.metrics["saturation_share"]["any_rotor"] > 0.9
    assert result.status == "lost" and "exceeds limits." in result.message
