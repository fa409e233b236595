"""Open-loop replay: a plant stepped through a recorded command sequence.

The closed-loop run of a scenario on one plant records the w_i^2 [rad^2/s^2] it applied at every
control step (under `ideal` actuation these are (u1..u4) through Eq. 10, one to one, negative
values included); a plant is then stepped with exactly that sequence, held over each control
period as the simulation loop holds it (ZOH), with the scenario's disturbances, from the same
initial state and hover rotor speeds as the loop starts a run.

Disturbances replay exactly, noise included: the replay draws the scenario's DisturbanceSet once
per physics step from the same seed, as the loop does.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from btsmc.health import HealthError, check_state
from btsmc.plants import PLANTS, AnalyticPlant, MujocoPlant, Plant
from btsmc.recorders.base import RunInfo, RunSummary, Sample
from btsmc.recorders.memory import MemoryRecorder
from btsmc.scenario import LogSpec, Scenario
from btsmc.sim import CHUNK_STEPS
from btsmc.vehicle import load_model, vehicle_from_model


class ReplayRecorder(MemoryRecorder):
    """A MemoryRecorder that also keeps the applied w_i^2 [rad^2/s^2] of every sample (n, 4)."""

    def start(self, info: RunInfo) -> None:
        super().start(info)
        self.omega_sq = np.zeros((info.n_samples, 4))

    def record(self, sample: Sample) -> None:
        i = self.n
        super().record(sample)
        if self.n > i:
            self.omega_sq[i] = sample.mix.omega_sq

    def close(self, summary: RunSummary) -> None:
        super().close(summary)
        self.omega_sq = self.omega_sq[: self.n]

    def outputs(self) -> np.ndarray:
        """(n, 6) in DIVERGENCE_CHANNELS order (phi, theta, psi, z, x, y)."""
        return np.column_stack([self.x, self.position[:, :2]])


def every_control_step(scenario: Scenario) -> Scenario:
    """The scenario with its log rate lifted, so that every control step is recorded (the
    replay needs each applied command)."""
    spec = scenario.spec.model_copy(update={"log": LogSpec(dir=scenario.spec.log.dir)})
    return Scenario(spec, scenario.path, scenario.text, scenario.controller_params)


def build_plant(name: str, scenario: Scenario, **options: Any) -> Plant:
    """The plant `name` for the scenario's model, time step and actuation, with keyword options
    of AnalyticPlant (gyro_sign, friction, euler_as_body_rates) or MujocoPlant (spin_rotors)."""
    model = load_model(scenario.model_path)
    if name == "mujoco":
        return MujocoPlant(
            model, scenario.timestep_s, ideal=scenario.actuation == "ideal", **options
        )
    if name == "analytic":
        vehicle = vehicle_from_model(model, scenario.model_path)
        return AnalyticPlant(vehicle, scenario.timestep_s, **options)
    raise ValueError(f"unknown plant {name!r} (expected one of: {', '.join(PLANTS)})")


@dataclass
class Replay:
    """A plant's response to a recorded command sequence: outputs (n, 6) at the control times t
    (the state before each command acts, as the recorders see it), and how the replay ended."""

    t: np.ndarray
    outputs: np.ndarray
    status: str = "ok"
    message: str = ""


def replay(
    scenario: Scenario,
    plant: Plant,
    omega_sq: np.ndarray,
    should_stop: Callable[[], bool] | None = None,
) -> Replay:
    """Step `plant` through the recorded w_i^2 (one row per control step) open loop.

    A runaway (non-finite or past health.py's bounds) ends the replay early with status
    'failed', `should_stop()` (checked every CHUNK_STEPS steps) with 'interrupted'; what was
    replayed up to then is kept."""
    disturbances = scenario.disturbances()
    hover = plant.vehicle.hover_speed_rad_s
    state = plant.reset(scenario.initial_state(), (hover, hover, hover, hover))
    dt = scenario.timestep_s
    sub = scenario.control_substeps
    commands = [tuple(row) for row in np.asarray(omega_sq, dtype=float).tolist()]
    n_steps = min(scenario.n_steps, len(commands) * sub)
    out = np.zeros((len(commands), 6))
    t_out = np.zeros(len(commands))
    status, message, k = "ok", "", 0
    w = commands[0] if commands else (0.0, 0.0, 0.0, 0.0)
    try:
        for n in range(n_steps):
            t = n * dt
            if n % sub == 0:
                k = n // sub
                t_out[k] = t
                px, py, _ = state.position
                out[k] = (state.phi, state.theta, state.psi, state.z, px, py)
                w = commands[k]
                k += 1
            state = plant.step(w, disturbances(t))  # type: ignore[arg-type]
            check_state(state)
            if should_stop is not None and n % CHUNK_STEPS == 0 and should_stop():
                status, message = "interrupted", "stopped by a signal"
                break
    except HealthError as exc:
        status, message = "failed", str(exc)
    return Replay(t_out[:k], out[:k], status, message)
