"""The PID baseline flies the paper's step on both plants and both actuation modes."""

from __future__ import annotations

import pytest

from btsmc.scenario import load_scenario
from btsmc.simulation import simulate
from tests.helpers import write_scenario


@pytest.mark.parametrize("plant", ["mujoco", "analytic"])
@pytest.mark.parametrize("actuation", ["rotors", "ideal"])
def test_pid_step_converges(tmp_path, plant, actuation):
    scenario = load_scenario(
        write_scenario(tmp_path, plant=plant, actuation=actuation, duration=3.0, timestep=0.001)
    )
    result = simulate(scenario)
    assert result.status == "ok" and result.steps == 3000
    final = result.metrics["final_abs_error"]
    assert max(final[c] for c in ("phi", "theta", "psi")) < 1e-3  # rad, from 0.18 rad steps
    assert final["z"] < 1e-4  # m, from a 0.02 m step
    rmse = result.metrics["rmse"]
    # a critically damped triple pole at -8 rad/s: RMSE about 0.07 of the step over 3 s
    assert 0.01 < rmse["phi"] < 0.04
    assert result.metrics["max_abs_error"]["phi"] == pytest.approx(0.18)
