"""The SMC baseline (docs/btsmc.md#smc): its nominal drift is the plant's, it holds the step, and a
boundary layer trades chattering for a small error."""

from __future__ import annotations

import pytest

from btsmc.controllers import make_controller
from btsmc.controllers.smc import SMCParams
from btsmc.plants.analytic import AnalyticPlant
from btsmc.scenario import Scenario, load_scenario
from btsmc.simulation import simulate
from btsmc.state import NO_DISTURBANCE, State
from tests.helpers import SCENARIOS


def short(scenario: Scenario, duration: float, timestep: float) -> Scenario:
    spec = scenario.spec.model_copy(update={"duration": duration, "timestep": timestep})
    return Scenario(spec, scenario.path, scenario.text, scenario.controller_params)


def test_nominal_drift_is_the_analytic_models_drift(vehicle):
    """f_i of Eq. 14 from the controller equals Eq. 12's accelerations with no input."""
    ctrl = make_controller("smc", SMCParams(), vehicle, 1e-3)
    ctrl.reset()
    rates = (0.7, -1.3, 2.1)
    s = State(
        t=0.0,
        phi=0.0,
        theta=0.0,
        psi=0.0,
        phi_rate=rates[0],
        theta_rate=rates[1],
        psi_rate=rates[2],
        z=0.0,
        z_rate=-0.8,
        position=(0.0, 0.0, 0.0),
        velocity=(0.0, 0.0, -0.8),
        quat_xyzw=(0.0, 0.0, 0.0, 1.0),
        body_rates=(0.0, 0.0, 0.0),
        rotor_speeds=(0.0, 0.0, 0.0, 0.0),
    )
    f = ctrl.nominal_drift(s)
    plant = AnalyticPlant(vehicle, 1e-3)
    x = (0.0, 0.0, 0.0, 0.0, 0.0, -0.8, 0.0, 0.0, 0.0, *rates)
    d = plant.derivative(x, 0.0, (0.0, 0.0, 0.0), 0.0, NO_DISTURBANCE)  # type: ignore[arg-type]
    assert f == pytest.approx((d[9], d[10], d[11], d[5]), rel=1e-12, abs=1e-12)
    assert f[3] == pytest.approx(-vehicle.gravity_m_s2 + 4.774286e-4 * 0.8, rel=1e-6)


@pytest.mark.parametrize("plant", ["analytic", "mujoco"])
def test_smc_holds_the_step(plant):
    scenario = load_scenario(SCENARIOS / "paper_step.yaml").with_overrides(
        plant=plant, controller="smc"
    )
    result = simulate(short(scenario, 1.5, 0.0005))
    assert result.status == "ok"
    final = result.metrics["final_abs_error"]
    assert max(final[c] for c in ("phi", "theta", "psi")) < 1e-3
    assert final["z"] < 1e-3
    # s = c e + e' reaches 0 in |s(0)|/k = 50 * 0.18 / 100 = 0.09 s, then e decays as exp(-50 t)
    settle = result.metrics["settling_time"]
    assert all(0.05 < settle[c] < 0.3 for c in ("phi", "theta", "psi")), settle
    assert max(result.metrics["overshoot"].values()) < 5.0


def test_boundary_layer_cuts_chattering():
    scenario = load_scenario(SCENARIOS / "paper_step.yaml")
    runs = {}
    for switching in ("sign", "sat"):
        s = scenario.with_overrides(controller="smc")
        params = SMCParams.model_validate({"switching": switching, "boundary_layer": 0.5})
        s = Scenario(s.spec, s.path, s.text, params)
        runs[switching] = simulate(short(s, 1.0, 0.0005)).metrics
    for c in ("phi", "theta", "psi", "z"):
        assert runs["sat"]["chattering"][c] < 0.01 * runs["sign"]["chattering"][c], c
        assert runs["sat"]["final_abs_error"][c] < 2e-3, c
