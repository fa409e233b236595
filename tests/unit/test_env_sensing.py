"""btsmc.env with sensors: the observation is the estimate (the truth only when asked), a
built-in controller driven by it flies the run `btsmc run` flies, and normalised actions in
[-1, 1] make Gymnasium's `check_env` (through Shimmy's dm_control wrapper) silent about the box."""

from __future__ import annotations

import os
import warnings
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "disable")

import numpy as np
import pytest

import btsmc.env
from btsmc.loop import build, run
from btsmc.scenario import load_scenario
from tests.helpers import ROOT
from tests.unit.test_env import _fly

SENSED = ROOT / "scenarios" / "rotors_sensors.yaml"


def _sensed(duration: float = 0.3, controller: str = "pid"):
    return load_scenario(SENSED).with_overrides(controller=controller).derive(duration=duration)


@pytest.mark.parametrize("controller", ["pid", "btsmc"])
def test_driven_by_the_estimate_it_reproduces_the_sensed_run(controller: str) -> None:
    scenario = _sensed(controller=controller)
    result = run(build(scenario))
    env = btsmc.env.from_scenario(scenario)
    _fly(env, scenario)  # the controller gets env.task.state: the estimate
    ours = env.task.metrics.result()
    for c in ("phi", "theta", "psi", "z"):
        assert ours["rmse"][c] == result.metrics["rmse"][c], c
    assert ours["control_effort"] == result.metrics["control_effort"]


def test_the_observation_is_the_estimate_and_the_truth_only_when_asked() -> None:
    scenario = _sensed()
    plain = btsmc.env.from_scenario(scenario)
    assert "true_channels" not in plain.observation_spec()
    env = btsmc.env.from_scenario(scenario, observe_truth=True)
    step = env.reset()
    for _ in range(50):
        step = env.step(np.array([scenario_weight(env), 0.0, 0.0, 0.0]))
    obs = step.observation
    truth = env.task.truth
    assert np.array_equal(obs["true_channels"], [truth.phi, truth.theta, truth.psi, truth.z])
    seen = obs["channels"]
    assert not np.array_equal(seen, obs["true_channels"])  # the estimate is not the truth
    assert np.max(np.abs(seen - obs["true_channels"])) < 0.05  # but close to it


def scenario_weight(env) -> float:
    v = env.physics.plant.vehicle
    return v.mass_kg * v.gravity_m_s2


def test_normalised_actions_map_onto_the_si_box() -> None:
    scenario = _sensed()
    si = btsmc.env.from_scenario(scenario).action_spec()
    env = btsmc.env.from_scenario(scenario, normalized_actions=True)
    spec = env.action_spec()
    assert np.array_equal(spec.minimum, -np.ones(4)) and np.array_equal(spec.maximum, np.ones(4))
    assert env.task._si(env.physics, [-1.0] * 4) == pytest.approx(si.minimum.tolist())
    assert env.task._si(env.physics, [1.0] * 4) == pytest.approx(si.maximum.tolist())
    with pytest.raises(ValueError, match="rotor limits"):
        btsmc.env.from_scenario(scenario.derive(actuation="ideal"), normalized_actions=True)


def test_gymnasium_check_env_through_shimmy_does_not_warn_about_the_box(tmp_path: Path) -> None:
    gymnasium = pytest.importorskip("gymnasium")
    shimmy = pytest.importorskip("shimmy")
    from gymnasium.utils.env_checker import check_env

    env = btsmc.env.from_scenario(_sensed(duration=0.05), normalized_actions=True)
    wrapped = shimmy.DmControlCompatibilityV0(env)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(wrapped, skip_render_check=True)
    box = [w for w in caught if "symmetric" in str(w.message) or "normali" in str(w.message)]
    assert box == [], [str(w.message) for w in box]
    assert isinstance(wrapped.action_space, gymnasium.spaces.Box)
    assert float(wrapped.action_space.low.min()) == -1.0
