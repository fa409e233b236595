"""Open-loop replay: a plant stepped through a recorded command sequence.

The closed-loop run of a scenario on one plant records the w_i^2 [rad^2/s^2] it applied at every
control step (under `ideal` actuation these are (u1..u4) through Eq. 10, one to one, negative
values included); a plant is then stepped with exactly that sequence by the same loop
(`btsmc.loop.run` with a `RecordedCommand`): held over each control period (ZOH), with the
scenario's disturbances, from the same initial state and hover rotor speeds.

Disturbances replay exactly, noise included: the loop draws the scenario's DisturbanceSet once
per physics step from the same seed.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from btsmc.loop import RecordedCommand, build, run
from btsmc.plants import Plant
from btsmc.recorders.base import RunInfo, RunSummary, Sample
from btsmc.recorders.memory import MemoryRecorder
from btsmc.scenario import Scenario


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
    """The scenario with its log rate set to the control rate, so that every control step is
    recorded (the replay needs each applied command)."""
    return scenario.derive(**{"log.rate": 1.0 / scenario.control_period_s})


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

    A runaway (non-finite or past btsmc.health's bounds) ends the replay early with status
    'failed', `should_stop()` (checked every CHUNK_STEPS steps) with 'interrupted'; what was
    replayed up to then is kept."""
    rig = build(
        every_control_step(scenario),
        plant=plant,
        command=RecordedCommand(np.asarray(omega_sq, dtype=float)),
    )
    rec = ReplayRecorder()
    result = run(rig, [rec], should_stop=should_stop)
    return Replay(rec.t, rec.outputs(), result.status, result.message)
