"""Scenario.derive: the one way to change a scenario, validated again, its text written anew."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from btsmc.logread import read_log
from btsmc.paper import SCENARIO_DIR, shortened
from btsmc.scenario import ScenarioError, load_scenario
from btsmc.simulation import simulate

STEP = SCENARIO_DIR / "paper_step.yaml"
DISTURBED = SCENARIO_DIR / "paper_step_disturbed.yaml"


def test_derive_changes_revalidates_and_rewrites_the_text() -> None:
    base = load_scenario(STEP)
    derived = base.derive(duration=0.5, **{"controller.params.k": 10.0, "log.rate": None})
    assert derived.duration_s == 0.5
    assert derived.controller_params.resolved()["k"]["phi"] == 10.0
    text = yaml.safe_load(derived.text)
    assert text["duration"] == 0.5
    assert text["controller"]["params"]["k"] == 10.0
    assert derived.text.startswith(f"# derived from {STEP}")
    twice = derived.derive(duration=0.25)
    assert twice.text.splitlines()[:2] == [
        derived.text.splitlines()[0],
        f"# derived from {STEP}: duration=0.25",
    ]
    # the base is untouched, and no change gives the same object
    assert base.duration_s == 20.0 and "k" not in base.data["controller"].get("params", {})
    assert base.derive() is base
    assert base.derive(duration=base.duration_s) is base


def test_derive_refuses_an_invalid_change_with_one_line() -> None:
    base = load_scenario(STEP)
    with pytest.raises(ScenarioError) as err:
        base.derive(**{"controller.params.mu": -1.0})
    assert "controller.params.mu" in str(err.value) and "\n" not in str(err.value)


def test_with_overrides_keeps_the_parameters_the_new_controller_has() -> None:
    base = load_scenario(SCENARIO_DIR / "btsmc_rotors_step.yaml")
    smc = base.with_overrides(plant="analytic", controller="smc")
    assert smc.controller == "smc" and smc.plant == "analytic"
    kept = yaml.safe_load(smc.text)["controller"].get("params", {})
    assert set(kept) <= set(base.spec.controller.params)
    assert "beta" not in kept  # BTSMC's surface exponent is no SMC parameter


def test_a_shortened_run_logs_the_scenario_it_ran(tmp_path: Path) -> None:
    """`btsmc paper --duration/--timestep` logs the scenario text of the shortened run."""
    short = shortened(load_scenario(DISTURBED), 12.0005, 1e-3)
    result = simulate(short, log=tmp_path)
    logged = yaml.safe_load(read_log(result.log).run["scenario_text"])
    assert logged["duration"] == 12.0005 and logged["timestep"] == 1e-3
    # the disturbances that start after the new end are gone from the text (they never act)
    starts = [d["start"] for d in load_scenario(DISTURBED).data["disturbances"]]
    assert [d["start"] for d in logged["disturbances"]] == [s for s in starts if s < 12.0005]
    assert len(logged["disturbances"]) < len(starts)
    assert result.steps == 12000
