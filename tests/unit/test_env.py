"""btsmc.env: the dm_control environment of a scenario (MuJoCo plant).

It passes dm_env's own conformance tests (`EnvironmentTestMixin`), runs whole episodes, ends
one when the vehicle is lost, and driven with a built-in controller's outputs it reproduces the
RMSE of the same scenario flown by `btsmc run`'s loop.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "disable")  # no display here: no renderer is needed

import dm_env
import numpy as np
import pytest
from absl.testing import absltest
from dm_env import test_utils

import btsmc.env
from btsmc.controllers import make_controller
from btsmc.loop import build, run
from btsmc.scenario import ScenarioError, load_scenario
from tests.helpers import ROOT

DISTURBED = """\
version: 1
name: env-disturbed
duration: 0.311
timestep: 0.001
control_period: 0.002
seed: 7
plant: mujoco
actuation: rotors
controller:
  type: {controller}
references:
  phi:   {{type: step, value: 0.1}}
  theta: {{type: sine, amplitude: 0.05, omega: 6.0}}
  psi:   {{type: step, value: 0.05, start: 0.05}}
  z:     {{type: ramp, slope: 0.2}}
disturbances:
  - {{channel: phi, type: step, start: 0.1, magnitude: 0.05}}
  - {{channel: z, type: noise, std: 0.3}}
  - {{channel: theta, type: sine, amplitude: 0.02, omega: 20.0, start: 0.02}}
"""


def _fly(env, scenario) -> tuple[list[np.ndarray], dm_env.TimeStep, int]:
    """Drive `env` with the scenario's controller; the errors observed before each action."""
    ctrl = make_controller(
        scenario.controller,
        scenario.controller_params.for_actuation(scenario.actuation),  # the tuning as flown
        env.physics.plant.vehicle,
        scenario.control_period_s,
    )
    ctrl.reset()  # the contract: reset before the first call, as the loop does
    step = env.reset()
    errors, n = [], 0
    while not step.last():
        errors.append(step.observation["error"])
        u = ctrl(env.task.time, env.task.state, env.task.reference)
        mix = env.task.mixer(u)
        if mix.any_saturated:  # anti-windup, as the loop does (docs/allocation.md)
            ctrl.realised(mix.realised_u)
        step = env.step(np.array(u))
        n += 1
    return errors, step, n


def _scenarios(tmp_path: Path):
    yield load_scenario(ROOT / "scenarios" / "pid_step.yaml").derive(duration=0.3)
    yield load_scenario(ROOT / "scenarios" / "btsmc_rotors_step.yaml").derive(duration=0.3)
    for controller in ("pid", "btsmc"):
        path = tmp_path / f"disturbed_{controller}.yaml"
        path.write_text(DISTURBED.format(controller=controller), encoding="utf-8")
        yield load_scenario(path)


def test_driven_by_a_builtin_controller_it_reproduces_the_runs_rmse(tmp_path: Path) -> None:
    for scenario in _scenarios(tmp_path):
        result = run(build(scenario))
        assert result.status == "ok"
        env = btsmc.env.from_scenario(scenario)
        errors, last, n = _fly(env, scenario)
        assert n == math.ceil(scenario.n_steps / scenario.control_substeps)
        assert env.physics.steps == scenario.n_steps == result.steps
        assert last.discount == 1.0
        ours = env.task.metrics.result()
        from_observations = np.sqrt(np.mean(np.square(errors), axis=0))
        for i, c in enumerate(("phi", "theta", "psi", "z")):
            assert abs(ours["rmse"][c] - result.metrics["rmse"][c]) <= 1e-9, (scenario.name, c)
            assert abs(from_observations[i] - result.metrics["rmse"][c]) <= 1e-9
        assert ours["control_effort"] == result.metrics["control_effort"]


def test_a_second_episode_repeats_the_first(tmp_path: Path) -> None:
    scenario = list(_scenarios(tmp_path))[2]  # noise and pushes: the draws restart
    env = btsmc.env.from_scenario(scenario)
    first, _, _ = _fly(env, scenario)
    second, _, _ = _fly(env, scenario)
    np.testing.assert_array_equal(np.array(first), np.array(second))


def test_omega_sq_actions_are_the_mixers_output() -> None:
    scenario = load_scenario(ROOT / "scenarios" / "pid_step.yaml").derive(duration=0.2)
    by_u = btsmc.env.from_scenario(scenario)
    by_w = btsmc.env.from_scenario(scenario, action="omega_sq")
    spec = by_w.action_spec()
    assert spec.minimum.tolist() == [0.0] * 4 and spec.maximum[0] == by_w.task.mixer.omega_sq_max
    ctrl = make_controller(
        scenario.controller, scenario.controller_params, by_u.physics.plant.vehicle, 0.001
    )
    ctrl.reset()
    a, b = by_u.reset(), by_w.reset()
    while not a.last():
        u = ctrl(by_u.task.time, by_u.task.state, by_u.task.reference)
        a = by_u.step(np.array(u))
        b = by_w.step(np.array(by_w.task.mixer(u).omega_sq))
        np.testing.assert_array_equal(a.observation["channels"], b.observation["channels"])
    assert b.last()


def test_a_lost_vehicle_ends_the_episode_with_discount_0() -> None:
    env = btsmc.env.load(ROOT / "scenarios" / "pid_step.yaml", duration=2.0, actuation="ideal")
    env.reset()
    step = env.step(np.array([1e9, 0.0, 0.0, 0.0]))  # ideal actuation: 1e9 N of thrust
    n = 1
    while not step.last():
        step = env.step(np.array([1e9, 0.0, 0.0, 0.0]))
        n += 1
    assert step.discount == 0.0
    assert env.physics.lost is not None and "z" in env.physics.lost
    assert n < 2000
    assert env.step(np.zeros(4)).first()  # the next step starts a new episode


def test_the_reward_is_the_negative_weighted_squared_error() -> None:
    env = btsmc.env.load(ROOT / "scenarios" / "pid_step.yaml", reward_weights=(1, 2, 3, 4))
    env.reset()
    step = env.step(np.zeros(4))
    e = step.observation["error"]
    assert step.reward == pytest.approx(
        -(e[0] ** 2 + 2 * e[1] ** 2 + 3 * e[2] ** 2 + 4 * e[3] ** 2)
    )
    assert step.reward < 0.0


def test_bad_input_is_a_scenario_error_naming_the_field() -> None:
    with pytest.raises(ScenarioError, match=r"plant: btsmc\.env flies the MuJoCo plant only"):
        btsmc.env.load(ROOT / "scenarios" / "paper_step.yaml")
    with pytest.raises(ScenarioError, match="duration"):
        btsmc.env.load(ROOT / "scenarios" / "pid_step.yaml", duration=-1.0)
    with pytest.raises(ValueError, match="action"):
        btsmc.env.load(ROOT / "scenarios" / "pid_step.yaml", action="rpm")


class ConformanceTest(test_utils.EnvironmentTestMixin, absltest.TestCase):
    """dm_env's own contract checks, over episodes that end (a time limit, then a lost vehicle)."""

    def make_object_under_test(self):
        return btsmc.env.load(
            ROOT / "scenarios" / "pid_step.yaml", duration=0.011, control_period=0.002
        )

    def make_action_sequence(self):
        hover = self.environment.physics.plant.vehicle
        for _ in range(20):  # 6 steps an episode: three episodes and a bit
            yield np.array([hover.mass_kg * hover.gravity_m_s2, 0.0, 0.0, 0.0])

    def test_an_episode_is_the_duration_at_the_control_period(self) -> None:
        env = self.environment
        self.assertEqual(env.control_timestep(), 0.002)
        step, n = env.reset(), 0
        while not step.last():
            step = env.step(self.make_action())
            n += 1
        self.assertEqual(n, 6)  # 110 physics steps of 0.1 ms in periods of 20
        self.assertEqual(env.physics.steps, 110)
        self.assertEqual(env.task.scenario.n_steps, 110)


class IdealConformanceTest(test_utils.EnvironmentTestMixin, absltest.TestCase):
    """The same under `ideal` actuation (an unbounded action) with w_i^2 actions."""

    def make_object_under_test(self):
        return btsmc.env.load(
            ROOT / "scenarios" / "pid_step.yaml",
            action="omega_sq",
            duration=0.005,
            actuation="ideal",
        )


def test_wind_reaches_the_drag_as_in_btsmc_run() -> None:
    """A +x mean wind drags the hovering vehicle towards +x through -K_fd (p' - w)
    (docs/wind.md): the environment steps the same WindField the loop does."""
    still = load_scenario(ROOT / "scenarios" / "pid_step.yaml").derive(duration=0.2)
    windy = still.derive(wind={"mean": [5.0, 0.0, 0.0]})
    drift = []
    for scenario in (still, windy):
        env = btsmc.env.from_scenario(scenario)
        _fly(env, scenario)
        drift.append(env.physics.plant.state.velocity[0])
    assert drift[1] - drift[0] > 1e-5  # m/s: about K_fd w t / m, 1e-3 m/s after 0.2 s
