"""The BTSMC controller (Eq. 18-27): zeta against the surface, the adaptation law, the barrier
guard, the step on both plants, and its parameters' validation.

Discrete-time conditions at the test steps (docs/btsmc.md#linear-core): the beta = 1/2 runs use the exact
sign (no core, so the core >= b * timestep condition does not arise); the beta = 0.3 run uses the
default linear core 1e-3, which needs no such condition.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from btsmc import CHANNELS
from btsmc.controllers import make_controller
from btsmc.controllers.btsmc import DIAGNOSTICS_PER_CHANNEL, BTSMCParams
from btsmc.controllers.btsmc_law import barrier_gain
from btsmc.recorders.memory import MemoryRecorder
from btsmc.scenario import ScenarioError, load_scenario
from btsmc.simulation import simulate
from btsmc.state import Reference, State
from tests.helpers import SCENARIOS


def write(tmp: Path, params: str, refs: str | None = None, **kw: object) -> Path:
    """A BTSMC scenario file with `params` (YAML lines under controller.params)."""
    values = {"duration": 1.0, "timestep": 0.0005, "plant": "analytic", "actuation": "ideal"}
    values.update(kw)
    refs = refs or (
        "  phi:   {type: step, value: 0.18}\n"
        "  theta: {type: step, value: 0.10}\n"
        "  psi:   {type: step, value: 0.15}\n"
        "  z:     {type: step, value: 0.02}\n"
    )
    lines = [line.strip() for line in params.strip().splitlines()]
    body = "\n".join(f"    {line}" for line in lines) if params else "    {}"
    text = (
        "version: 1\nname: btsmc-test\n"
        f"duration: {values['duration']}\ntimestep: {values['timestep']}\n"
        f"plant: {values['plant']}\nactuation: {values['actuation']}\n"
        f"controller:\n  type: btsmc\n  params:\n{body}\n"
        f"references:\n{refs}"
        "log: {rate: null}\n"  # every control step to the recorders (the default keeps 1 kHz)
    )
    path = tmp / "btsmc_test.yaml"
    path.write_text(text)
    return path


def diag(rec: MemoryRecorder, channel: str, name: str) -> np.ndarray:
    return rec.diagnostics[:, rec.diagnostic_names.index(f"{channel}.{name}")]


@pytest.mark.parametrize("beta", [0.3, 0.5])
def test_zeta_is_the_time_derivative_of_the_terminal_term(tmp_path, beta):
    """Eq. 20: s' = a e' + zeta + e'', i.e. zeta = d/dt (s - a e - e') along the trajectory."""
    scenario = load_scenario(write(tmp_path, f"beta: {beta}", duration=0.6, timestep=0.0002))
    rec = MemoryRecorder()
    assert simulate(scenario, recorders=[rec]).status == "ok"
    h = rec.t[1] - rec.t[0]
    a = 50.0
    checked = 0
    for k, c in enumerate(CHANNELS):
        e = rec.x[:, k] - rec.ref[:, k]
        de = rec.x_rate[:, k] - rec.ref_rate[:, k]
        term = diag(rec, c, "surface") - a * e - de  # b exp(-lambda t) sig^(1-2 beta)(e)
        zeta = diag(rec, c, "zeta")
        fd = (term[2:] - term[:-2]) / (2.0 * h)
        mid = zeta[1:-1]
        # away from sign changes of e (beta = 1/2 jumps there) and the core's kink at |e| = 1e-3
        ok = (
            (np.sign(e[:-2]) == np.sign(e[2:]))
            & (np.abs(e[1:-1]) > 2e-3)
            & (np.abs(np.abs(e[:-2]) - 1e-3) > 1e-4)
        )
        assert ok.sum() > 100, f"{c}: too few samples to compare"
        scale = np.max(np.abs(mid[ok]))
        assert scale > 1.0  # zeta is not trivially zero on this trajectory
        np.testing.assert_allclose(fd[ok], mid[ok], rtol=0.0, atol=2e-3 * scale)
        checked += int(ok.sum())
    assert checked > 400


def test_adaptation_shrinks_a_known_f_mismatch(tmp_path):
    """Eq. 27 (corrected sign) learns f_z = f9 z' - g = -9.81 m/s^2 at hover: with a boundary
    layer in u_eq and u_sw switched off (varrho tiny), only W_hat can remove the mismatch."""
    params = """
        b: 0
        kappa: 0
        rho: 1.0e-6
        switching: sat
        boundary_layer: 1.0
        gamma: {z: 50}
    """
    zero = (
        "  phi:   {type: constant, value: 0}\n"
        "  theta: {type: constant, value: 0}\n"
        "  psi:   {type: constant, value: 0}\n"
        "  z:     {type: constant, value: 0}\n"
    )
    scenario = load_scenario(write(tmp_path, params, zero, duration=3.0, timestep=0.001))
    rec = MemoryRecorder()
    assert simulate(scenario, recorders=[rec]).status == "ok"
    f_true = -9.81 - 4.774286e-4 * rec.x_rate[:, 3]  # f_z of Eq. 14 with f9 of Table 1
    mismatch = np.abs(diag(rec, "z", "f_hat") - f_true)
    assert mismatch[0] == pytest.approx(9.81, rel=1e-3)  # W_hat(0) = 0
    assert mismatch[-1] < 0.05 * mismatch[0]
    assert mismatch[len(mismatch) // 2] < mismatch[len(mismatch) // 6]  # shrinking as it goes
    assert diag(rec, "z", "weights_norm")[-1] > 1.0
    # what carries gravity in the end is f_hat, not the switching term: the z error is tiny
    assert abs(rec.x[-1, 3]) < 1e-3


def test_barrier_gain_stays_finite_outside_its_domain(vehicle):
    mu, eta, guard = 2.5, 2.0 / math.sqrt(2.5), 1e-3
    cap = mu * eta / math.sqrt(guard * mu)
    assert barrier_gain(0.0, mu, eta, guard) == pytest.approx(2.0)  # eta = varrho / sqrt(mu)
    for s in (mu * (1 - guard), mu, -mu, 1.5 * mu, 1e6, -1e12, math.inf):
        value = barrier_gain(s, mu, eta, guard)
        assert math.isfinite(value) and value == pytest.approx(cap)
    # inside the controller: after t_a, a state far outside |s| < mu
    ctrl = make_controller("btsmc", BTSMCParams(), vehicle, 0.001)
    ctrl.reset()
    ref = Reference((0.0,) * 4, (0.0,) * 4, (0.0,) * 4)
    ctrl(2.0, state(), ref)  # e = 0, 2 b exp(-8) < mu/2: t_a is set on every channel
    n = len(DIAGNOSTICS_PER_CHANNEL)
    assert [ctrl.diagnostics[i * n + 4] for i in range(4)] == [2.0] * 4
    u = ctrl(2.001, state(phi=10.0), ref)  # s_phi = 50 * 10 + 85 exp(-8) = 500 >> mu
    assert all(math.isfinite(x) for x in u)
    names = ctrl.diagnostic_names
    values = dict(zip(names, ctrl.diagnostics, strict=True))
    assert values["phi.switching_gain"] == pytest.approx(cap)
    assert values["phi.barrier_margin"] < -497
    assert values["phi.barrier_exits"] == 1.0
    assert values["theta.barrier_exits"] == 0.0


def state(phi: float = 0.0) -> State:
    return State(
        t=0.0,
        phi=phi,
        theta=0.0,
        psi=0.0,
        phi_rate=0.0,
        theta_rate=0.0,
        psi_rate=0.0,
        z=0.0,
        z_rate=0.0,
        position=(0.0, 0.0, 0.0),
        velocity=(0.0, 0.0, 0.0),
        quat_xyzw=(0.0, 0.0, 0.0, 1.0),
        body_rates=(0.0, 0.0, 0.0),
        rotor_speeds=(34.0, 34.0, 34.0, 34.0),
    )


@pytest.mark.parametrize("plant", ["analytic", "mujoco"])
def test_btsmc_holds_the_step_on_both_plants(plant):
    """paper-step with the Section 4 parameters, ideal actuation, 2.5 s at 5e-4 s."""
    scenario = load_scenario(SCENARIOS / "paper_step.yaml").with_overrides(plant=plant)
    spec = scenario.spec.model_copy(update={"duration": 2.5, "timestep": 0.0005})
    scenario = type(scenario)(spec, scenario.path, scenario.text, scenario.controller_params)
    rec = MemoryRecorder()
    result = simulate(scenario, recorders=[rec])
    assert result.status == "ok" and result.steps == 5000
    final = result.metrics["final_abs_error"]
    assert max(final[c] for c in ("phi", "theta", "psi")) < 2e-3  # rad, from 0.1-0.18 rad
    assert final["z"] < 2e-3  # m
    tail = rec.t > 2.0
    for k, c in enumerate(CHANNELS):
        assert np.max(np.abs(rec.error[tail, k])) < 5e-3, c  # held, not just passing through
        ta = diag(rec, c, "t_a")[-1]
        assert 1.2 < ta < 2.0, c  # the t_a rule: 2 b exp(-lambda t) <= mu/2 from t = 1.228 s
        assert diag(rec, c, "barrier_exits")[-1] == 0, c  # |s| < mu after t_a
    # the paper's ideal actuation realises the command exactly
    np.testing.assert_allclose(rec.u_real, rec.u_cmd, rtol=1e-9, atol=1e-9)


def test_every_parameter_is_settable_per_channel_and_validated(tmp_path):
    params = """
        lambda: {phi: 3, z: 5}
        a: 40
        k: {psi: 80}
        eta: {theta: 1.5}
        switching: tanh
        boundary_layer: 0.2
        yaw_convention: paper
    """
    p = load_scenario(write(tmp_path, params)).controller_params
    assert isinstance(p, BTSMCParams)
    assert p.lam.as_tuple() == (3.0, 4.0, 4.0, 5.0)
    assert p.a.as_tuple() == (40.0,) * 4
    assert p.k.as_tuple() == (100.0, 100.0, 80.0, 100.0)
    assert p.eta_value("theta") == 1.5 and p.eta_value("phi") == pytest.approx(2 / 2.5**0.5)
    assert p.resolved()["lambda"]["z"] == 5.0
    bad = {
        "beta: 0.7": "controller.params.beta",
        "lambda: {z: 60}": "2*beta*a - lambda must be > 0",
        "mu: 0": "controller.params.mu",
        "switching: sgn": "controller.params.switching",
        "gamma: {phi: -1}": "controller.params.gamma",
        "lamda: 3": "unknown key 'lamda'",
    }
    for line, expected in bad.items():
        with pytest.raises(ScenarioError) as err:
            load_scenario(write(tmp_path, line))
        assert expected in str(err.value), line
        assert str(err.value).startswith(str(tmp_path / "btsmc_test.yaml"))


def test_bundled_scenarios_validate_with_every_controller():
    files = sorted(SCENARIOS.glob("*.yaml"))
    names = {load_scenario(f).name for f in files}
    assert {"paper-step", "paper-step-disturbed", "paper-sine", "paper-sine-disturbed"} <= names
    for f in SCENARIOS.glob("paper_*.yaml"):
        s = load_scenario(f)
        assert (s.duration_s, s.timestep_s, s.n_steps) == (20.0, 1e-4, 200_000)
        assert (s.plant, s.actuation) == ("analytic", "ideal")
        for controller in ("pid", "smc", "btsmc"):
            assert s.with_overrides(controller=controller).controller == controller
        pushes = {d.channel: (d.start, d.magnitude) for d in s.spec.disturbances}
        if "disturbed" in s.name:
            assert pushes == {
                "phi": (10.0, 0.1055),
                "theta": (12.0, 0.1095),
                "psi": (14.0, 0.183),
                "z": (10.0, 2.8),
            }
        else:
            assert pushes == {}
