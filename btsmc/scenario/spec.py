"""The scenario file format (version 1) as pydantic models: every key, type, range and unit.

docs/scenarios.md is the reader's reference for the same format. Validation is strict (unknown keys
are errors, no type coercion, no NaN or infinity): `btsmc.errors.STRICT`.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, Field

from btsmc.envelope import LimitsSpec
from btsmc.errors import STRICT
from btsmc.mixer import MixerSpec
from btsmc.plants.base import InitialState
from btsmc.plants.integrators import IntegratorName
from btsmc.sensing.spec import EstimatorSpec, SensorsSpec
from btsmc.signals import Constant, Ramp, Signal, Sine, Step
from btsmc.wind.spec import WindSpec

Positive = Annotated[float, Field(gt=0.0)]
NonNegative = Annotated[float, Field(ge=0.0)]
Finite = float

# --- references --------------------------------------------------------------------------------


class StepRef(BaseModel):
    """`from` before `start` [s], `value` from then on (rad or m)."""

    model_config = STRICT
    type: Literal["step"]
    value: Finite
    start: NonNegative = 0.0
    from_: Finite = Field(0.0, alias="from")

    def signal(self) -> Signal:
        return Step(self.value, self.start, self.from_)


class SineRef(BaseModel):
    """amplitude * sin(omega t + phase) + offset; omega [rad/s], phase [rad]."""

    model_config = STRICT
    type: Literal["sine"]
    amplitude: Finite
    omega: Finite
    phase: Finite = 0.0
    offset: Finite = 0.0

    def signal(self) -> Signal:
        return Sine(self.amplitude, self.omega, self.phase, self.offset)


class RampRef(BaseModel):
    """offset + slope (t - start) after start [slope in rad/s or m/s]."""

    model_config = STRICT
    type: Literal["ramp"]
    slope: Finite
    start: NonNegative = 0.0
    offset: Finite = 0.0

    def signal(self) -> Signal:
        return Ramp(self.slope, self.start, self.offset)


class ConstantRef(BaseModel):
    model_config = STRICT
    type: Literal["constant"]
    value: Finite

    def signal(self) -> Signal:
        return Constant(self.value)


ReferenceSpec = Annotated[StepRef | SineRef | RampRef | ConstantRef, Field(discriminator="type")]
REFERENCE_TYPES = ("constant", "ramp", "sine", "step")


class References(BaseModel):
    model_config = STRICT
    phi: ReferenceSpec
    theta: ReferenceSpec
    psi: ReferenceSpec
    z: ReferenceSpec


# --- disturbances ------------------------------------------------------------------------------

Channel = Literal["phi", "theta", "psi", "z"]


class _Dist(BaseModel):
    model_config = STRICT
    channel: Channel
    start: NonNegative = 0.0
    end: Positive | None = None
    """end of the disturbance [s]; none: to the end of the run (end > start, checked at load)"""


class StepDist(_Dist):
    """`magnitude` from `start` on: N m (attitude channels, body torque) or N (z, world force)."""

    type: Literal["step"]
    magnitude: Finite


class PulseDist(_Dist):
    type: Literal["pulse"]
    magnitude: Finite
    end: Positive


class SineDist(_Dist):
    """amplitude sin(omega (t - start) + phase) from `start` on."""

    type: Literal["sine"]
    amplitude: Finite
    omega: Finite
    phase: Finite = 0.0


class NoiseDist(_Dist):
    """white noise of standard deviation `std` per physics step, from the scenario's seed."""

    type: Literal["noise"]
    std: NonNegative


DisturbanceSpec = Annotated[
    StepDist | PulseDist | SineDist | NoiseDist, Field(discriminator="type")
]
DISTURBANCE_TYPES = ("noise", "pulse", "sine", "step")


# --- the rest ----------------------------------------------------------------------------------


class ControllerSpec(BaseModel):
    model_config = STRICT
    type: str
    """a registered controller name (btsmc.registry.CONTROLLERS), checked at load"""
    params: dict[str, Any] = Field(default_factory=dict)


class InitialStateSpec(BaseModel):
    """Angles [rad], Euler rates [rad/s], z [m], z_rate [m/s]; anything left out is 0."""

    model_config = STRICT
    phi: Finite = 0.0
    theta: Finite = 0.0
    psi: Finite = 0.0
    phi_rate: Finite = 0.0
    theta_rate: Finite = 0.0
    psi_rate: Finite = 0.0
    z: Finite = 0.0
    z_rate: Finite = 0.0

    def value(self) -> InitialState:
        return InitialState(**self.model_dump())


DEFAULT_LOG_RATE_HZ = 1000.0
"""the numeric topics' rate when `log.rate` is left out [Hz] (the control rate when slower)"""


class LogSpec(BaseModel):
    model_config = STRICT
    dir: str | None = None
    """log directory, relative to the scenario file"""
    rate: Positive | None = DEFAULT_LOG_RATE_HZ
    """numeric topics' rate [Hz], at most the control rate; left out: 1000 Hz (or the control
    rate when that is slower), one control step in k kept; null: every control step"""
    compression: Literal["none", "lz4", "zstd"] = "zstd"
    """the MCAP chunks' compression: `zstd` (default; the smallest), `lz4` or `none` (the
    fastest to write, the largest)"""


class ScenarioSpec(BaseModel):
    """The whole file (docs/scenarios.md); `actuation` is ours: the paper flew ideal actuators."""

    model_config = STRICT
    version: Literal[1]
    name: str = Field(pattern=r"^[A-Za-z0-9_-]{1,100}$")
    description: str = ""
    duration: Positive
    timestep: Positive = 0.001
    control_period: Positive | None = None
    seed: int = Field(0, ge=0, le=2**63 - 1)
    plant: str = "mujoco"
    """a registered plant name (btsmc.registry.PLANTS), checked at load"""
    actuation: Literal["rotors", "ideal"] = "rotors"
    model: str | None = None
    controller: ControllerSpec
    initial_state: InitialStateSpec = Field(default_factory=InitialStateSpec)
    references: References
    disturbances: list[DisturbanceSpec] = Field(default_factory=list)
    log: LogSpec = Field(default_factory=LogSpec)
    limits: LimitsSpec = Field(default_factory=LimitsSpec)
    """the flight envelope (btsmc/envelope.py, docs/allocation.md)"""
    mixer: MixerSpec = Field(default_factory=MixerSpec)
    """the mixer's allocation rule under rotor limits (docs/allocation.md)"""
    sensors: SensorsSpec | None = None
    """what the vehicle senses (docs/sensing.md); absent: the controller reads the true state"""
    estimator: EstimatorSpec | None = None
    """the filter from the sensors to the controller (docs/sensing.md#estimators); absent:
    `complementary` with sensors, `truth` without"""
    wind: WindSpec | None = None
    """mean wind, Dryden turbulence and gusts on the drag (docs/wind.md); none: still air"""
    integrator: IntegratorName | None = None
    """the plant's time-stepping scheme (docs/model.md#integrators): rk4, euler,
    semi_implicit_euler (both plants but euler: analytic only), implicitfast, implicit (MuJoCo
    only); none: rk4 on the analytic plant, the MJCF's own on MuJoCo"""
