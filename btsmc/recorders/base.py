"""The recorder interface (docs/architecture.md): start(info), record(sample), close(summary).

The loop hands every recorder the same `Sample` at each logged control step, and reuses that one
object for the whole run, overwriting its fields at the next logged step (making a new one cost
half a microsecond a step, against a logging budget of about 12 us a sample). Its `diagnostics` list is the controller's own, overwritten
on the next step too. A recorder that keeps anything past `record` must copy it (the values of
the other fields are immutable tuples, so keeping those is safe).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol

from btsmc.mixer import MixerOutput
from btsmc.state import Disturbance, Reference, State, Vec4


@dataclass(frozen=True)
class RunInfo:
    """What a recorder knows about the run before it starts."""

    scenario: str
    plant: str
    actuation: str
    controller: str
    seed: int
    duration_s: float
    timestep_s: float
    control_period_s: float
    sample_period_s: float
    """time between recorded samples [s]"""
    n_samples: int
    """how many samples the run records if it completes"""
    diagnostic_names: tuple[str, ...]
    scenario_text: str = ""
    scenario_path: str | None = None
    controller_params: dict[str, Any] = field(default_factory=dict)
    vehicle: dict[str, Any] = field(default_factory=dict)
    position_path: tuple[tuple[float, float, float], ...] = ()
    """the position path's points [m] over the run (references.position), sampled for the 3-D
    view; empty: the run flies no path"""
    sensing: bool = False
    """whether the controller sees sensors through an estimator (docs/sensing.md)"""
    wind: bool = False
    """whether the run has wind (docs/wind.md): the log then has /quad/wind"""
    engine: str = "loop"
    """what flies the run: `loop` (btsmc/loop.py) or `compiled` (btsmc/single/)"""


@dataclass(slots=True)
class Sample:
    """One control step: what the loop saw and did at time t [s]."""

    t: float
    state: State
    ref: Reference
    u_cmd: Vec4
    """(u1..u4) the controller asked for"""
    mix: MixerOutput
    """rotor speeds and the (u1..u4) they realise"""
    disturbance: Disturbance
    diagnostics: list[float]
    position_ref: tuple[float, float, float] | None = None
    """the position path's point [m] (references.position), or None: no path"""
    estimate: State | None = None
    """the state the controller saw, with sensors (docs/sensing.md); None: the truth"""
    imu: tuple[float, ...] | None = None
    """the IMU reading behind it: gyro (p, q, r) [rad/s], accelerometer [m/s^2]"""


@dataclass(frozen=True)
class RunSummary:
    """How the run ended."""

    status: str
    """'ok', 'failed' or 'interrupted'"""
    steps: int
    wall_s: float
    metrics: dict[str, dict[str, float]]
    message: str = ""
    exit_code: int = 0


class Recorder(Protocol):
    """A sink for a run's samples: `start`, then `record` at each logged step, then `close`."""

    def start(self, info: RunInfo) -> None:
        """The run begins: what it is (scenario, timing, diagnostic names)."""

    def record(self, sample: Sample) -> None:
        """One logged control step; copy what you keep (the loop reuses `sample`)."""

    def close(self, summary: RunSummary) -> None:
        """The run ended (any status): its metrics and how it ended."""
