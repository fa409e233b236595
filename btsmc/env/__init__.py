"""A dm_control environment for a scenario: `btsmc.env.load(FILE, **overrides)`.

    import btsmc.env
    env = btsmc.env.load("scenarios/btsmc_rotors_step.yaml", duration=2.0)
    step = env.reset()
    while not step.last():
        step = env.step(policy(step.observation))     # (u1..u4) in SI units

The environment is a `dm_control.rl.control.Environment` (so a `dm_env.Environment`) with a
`QuadrotorPhysics` over the scenario's MJCF and a `QuadrotorTask` that applies the references,
the disturbances, the drag, the mixer and the rotor limits exactly as `btsmc run` does: the
physics, the mixer, the references and the disturbances are the ones `btsmc.loop.build` makes
for the run, and each physics step is the MuJoCo plant's own step. One agent step is one control
period; an episode is the scenario's duration, or less when the vehicle is lost. Observations,
actions and the reward: btsmc/env/task.py. The MuJoCo plant only: the analytic plant (Eq. 12-13)
is not a MuJoCo model, so a scenario with `plant: analytic` is refused (pass `plant="mujoco"`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from dm_control.rl import control

from btsmc.env.physics import QuadrotorPhysics
from btsmc.env.task import ACTIONS, LOST_REWARD, OBSERVATION_SHAPES, QuadrotorTask
from btsmc.scenario import Scenario, ScenarioError, load_scenario

__all__ = [
    "ACTIONS",
    "LOST_REWARD",
    "OBSERVATION_SHAPES",
    "QuadrotorPhysics",
    "QuadrotorTask",
    "from_scenario",
    "load",
]


def load(
    file: str | Path,
    *,
    action: str = "u",
    reward_weights: tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0),
    normalized_actions: bool = False,
    observe_truth: bool = False,
    **overrides: Any,
) -> control.Environment:
    """The environment of the scenario file `file`, with `overrides` applied first.

    `overrides` are dotted paths into the scenario (`duration=2.0`,
    `**{"references.phi.value": 0.1, "plant": "mujoco"}`), validated like the file
    (`Scenario.derive`); bad input raises `ScenarioError` naming the field. `action`: "u"
    ((u1..u4) in SI units) or "omega_sq" (w_i^2 [rad^2/s^2]). `reward_weights`: w_c of the
    reward -sum_c w_c e_c^2, in phi, theta, psi, z order. `normalized_actions`: actions in
    [-1, 1] mapped affinely onto the SI box (rotor limits only). `observe_truth`: add the true
    state to the observation (with sensors the observation is otherwise the estimate alone).
    """
    scenario = load_scenario(file)
    if overrides:
        scenario = scenario.derive(**overrides)
    return from_scenario(
        scenario,
        action=action,
        reward_weights=reward_weights,
        normalized_actions=normalized_actions,
        observe_truth=observe_truth,
    )


def from_scenario(
    scenario: Scenario,
    *,
    action: str = "u",
    reward_weights: tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0),
    normalized_actions: bool = False,
    observe_truth: bool = False,
) -> control.Environment:
    """The environment of a loaded scenario (see `load`)."""
    from btsmc.loop import RecordedCommand, build

    where = str(scenario.path) if scenario.path is not None else scenario.name
    if scenario.plant != "mujoco":
        raise ScenarioError(
            where,
            f"btsmc.env flies the MuJoCo plant only, not {scenario.plant!r} (override it: "
            "plant='mujoco')",
            field="plant",
        )
    if action not in ACTIONS:
        raise ValueError(f"action must be one of {ACTIONS}, not {action!r}")
    # the run's own parts, without a controller: the agent is the command source
    rig = build(scenario, command=RecordedCommand(np.empty((0, 4))))
    physics = QuadrotorPhysics.over(rig.plant, scenario.n_steps, rig.sensing, rig.wind)  # type: ignore[arg-type]
    task = QuadrotorTask(
        scenario,
        rig.mixer,
        rig.references,
        rig.disturbances,
        action=action,
        reward_weights=reward_weights,
        position=rig.position,
        normalized_actions=normalized_actions,
        observe_truth=observe_truth,
    )
    return control.Environment(physics, task, n_sub_steps=scenario.control_substeps)
