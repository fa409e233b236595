"""A policy and BTSMC side by side in the dm_control environment of a scenario.

    python examples/policy_vs_btsmc.py [SCENARIO] [--duration S]

The policy sees only the observation (a dict of arrays) and returns (u1..u4); here it is a
linear feedback on the tracking error, standing in for a learned one. BTSMC is the built-in
controller, driven through the same environment with the btsmc State and Reference the task
exposes. Both episodes are scored the same way: the return (the sum of the rewards, a negative
tracking cost) and the per-channel RMSE `btsmc run` reports.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

import btsmc.env
from btsmc.controllers import make_controller
from btsmc.dynamics import ModelCoefficients

CHANNELS = ("phi", "theta", "psi", "z")
DEFAULT = Path(__file__).resolve().parent.parent / "scenarios" / "btsmc_rotors_step.yaml"


def linear_policy(model: ModelCoefficients, omega_rad_s: float = 6.0):
    """obs -> (u1..u4): each channel's error driven like e'' + 2 w e' + w^2 e = 0."""
    kp, kd = omega_rad_s**2, 2.0 * omega_rad_s
    gains = np.array([model.b1, model.b2, model.b3, 1.0 / model.mass])

    def policy(obs: dict[str, np.ndarray]) -> np.ndarray:
        phi, theta = obs["channels"][:2]
        g = gains.copy()
        g[3] = max(math.cos(phi) * math.cos(theta), 0.1) / model.mass
        v = (obs["reference_accel"] - kp * obs["error"] - kd * obs["error_rate"]) / g
        v[3] += model.gravity / g[3]
        return np.array([v[3], v[0], v[1], v[2]])  # (u1, u2, u3, u4)

    return policy


def episode(env, act) -> tuple[float, dict[str, float], int]:
    """Fly one episode with `act(step) -> action`; its return, its RMSE and its length."""
    step = env.reset()
    total, n = 0.0, 0
    while not step.last():
        step = env.step(act(step))
        total += step.reward
        n += 1
    return total, env.task.metrics.result()["rmse"], n


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", nargs="?", type=Path, default=DEFAULT)
    parser.add_argument("--duration", type=float, default=5.0, help="episode length [s]")
    args = parser.parse_args()
    env = btsmc.env.load(args.scenario, duration=args.duration, plant="mujoco")
    scenario = env.task.scenario
    vehicle = env.physics.plant.vehicle
    model = ModelCoefficients.from_vehicle(vehicle)

    policy = linear_policy(model)
    results = {"policy": episode(env, lambda step: policy(step.observation))}

    # BTSMC with the scenario's own parameters when it names BTSMC, else with its defaults
    if scenario.controller != "btsmc":
        scenario = scenario.derive(**{"controller.type": "btsmc", "controller.params": None})
    params = scenario.controller_params.for_actuation(scenario.actuation)  # the tuning as flown
    ctrl = make_controller("btsmc", params, vehicle, scenario.control_period_s)
    ctrl.reset()
    task = env.task

    def btsmc_action(step):  # type: ignore[no-untyped-def]
        u = ctrl(task.time, task.state, task.reference)
        mix = task.mixer(u)
        if mix.any_saturated:  # anti-windup, as `btsmc run` does (docs/allocation.md)
            ctrl.realised(mix.realised_u)
        return np.array(u)

    results["btsmc"] = episode(env, btsmc_action)

    print(f"{scenario.name}: {scenario.plant}/{scenario.actuation}, {args.duration:g} s episodes")
    print(f"{'':<8}{'return':>12}{'steps':>8}" + "".join(f"{'rmse ' + c:>13}" for c in CHANNELS))
    for name, (ret, rmse, n) in results.items():
        print(f"{name:<8}{ret:>12.4g}{n:>8}" + "".join(f"{rmse[c]:>13.5f}" for c in CHANNELS))


if __name__ == "__main__":
    main()
