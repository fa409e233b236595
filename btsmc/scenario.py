"""Scenario files (SCENARIOS.md, version 1): load, validate completely, build the run's parts.

A scenario is validated as a whole when it loads (types, ranges, units, unknown keys, the
controller's own parameters, the model file) before any physics runs. Every problem becomes a
`ScenarioError` whose `str()` is the one line the CLI prints:

    scenarios/bad.yaml:12: references.phi.type: unknown reference type 'sin' (expected one of: ...)
"""

from __future__ import annotations

import math
import os
from enum import Enum
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from btsmc import CHANNELS
from btsmc.controllers import CONTROLLERS
from btsmc.controllers.params import ControllerParams
from btsmc.envelope import LimitsSpec  # wiring: the flight envelope
from btsmc.mixer import MixerSpec  # wiring: the allocation rule
from btsmc.plants.base import InitialState
from btsmc.signals import Constant, DisturbanceSet, Push, Ramp, ReferenceSet, Signal, Sine, Step
from btsmc.vehicle import DEFAULT_MODEL, PROJECT_ROOT
from btsmc.yaml_source import SourceError, YamlDocument, read_yaml

STRICT = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False, frozen=True)
Positive = Annotated[float, Field(gt=0.0)]
NonNegative = Annotated[float, Field(ge=0.0)]
Finite = float
MAX_STEPS = 1_000_000_000
TIME_TOLERANCE = 1e-9


class ScenarioError(ValueError):
    """Bad input: the file, the line (when known), the dotted field and what is wrong."""

    def __init__(self, file: str, message: str, line: int | None = None, field: str = "") -> None:
        self.file = file
        self.line = line
        self.field = field
        self.message = message
        where = f"{file}:{line}" if line is not None else file
        text = f"{where}: {field}: {message}" if field else f"{where}: {message}"
        super().__init__(one_line(text))


def one_line(text: str) -> str:
    """`text` with every unprintable character (a newline in a quoted key, say) escaped, so
    that the error stays one line on any terminal."""
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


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
    type: Literal["btsmc", "smc", "pid"]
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


class LogSpec(BaseModel):
    model_config = STRICT
    dir: str | None = None
    """log directory, relative to the scenario file"""
    rate: Positive | None = None
    """numeric channels' rate [Hz], at most the control rate"""
    compression: Literal["none", "lz4", "zstd"] = "none"
    """the MCAP chunks' compression: `none` (default; the fastest to write, issue 7), `lz4`
    (about 30 % smaller) or `zstd` (about 45 % smaller, the slowest)"""


class ScenarioSpec(BaseModel):
    """The whole file, as SCENARIOS.md defines it (plus `actuation`, SPEC.md Part A.2)."""

    model_config = STRICT
    version: Literal[1]
    name: str = Field(pattern=r"^[A-Za-z0-9_-]{1,100}$")
    description: str = ""
    duration: Positive
    timestep: Positive = 0.001
    control_period: Positive | None = None
    seed: int = Field(0, ge=0, le=2**63 - 1)
    plant: Literal["mujoco", "analytic"] = "mujoco"
    actuation: Literal["rotors", "ideal"] = "rotors"
    model: str | None = None
    controller: ControllerSpec
    initial_state: InitialStateSpec = Field(default_factory=InitialStateSpec)
    references: References
    disturbances: list[DisturbanceSpec] = Field(default_factory=list)
    log: LogSpec = Field(default_factory=LogSpec)
    # wiring: the flight envelope (btsmc/envelope.py) and the mixer's allocation rule
    limits: LimitsSpec = Field(default_factory=LimitsSpec)
    mixer: MixerSpec = Field(default_factory=MixerSpec)


# --- the loaded scenario -----------------------------------------------------------------------


class Scenario:
    """A validated scenario, ready to run. `with_overrides` applies the CLI's options."""

    def __init__(self, spec: ScenarioSpec, path: Path | None, text: str, params: ControllerParams):
        self.spec = spec
        self.path = path
        self.text = text
        self.controller_params = params

    # names a reader looks for
    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def plant(self) -> str:
        return self.spec.plant

    @property
    def actuation(self) -> str:
        return self.spec.actuation

    @property
    def controller(self) -> str:
        return self.spec.controller.type

    @property
    def duration_s(self) -> float:
        return self.spec.duration

    @property
    def timestep_s(self) -> float:
        return self.spec.timestep

    @property
    def control_period_s(self) -> float:
        return self.spec.control_period or self.spec.timestep

    @property
    def control_substeps(self) -> int:
        """Physics steps per control step (a whole number, checked at load)."""
        return round(self.control_period_s / self.timestep_s)

    @property
    def n_steps(self) -> int:
        """Physics steps in the run: round(duration / timestep)."""
        return round(self.duration_s / self.timestep_s)

    @property
    def seed(self) -> int:
        return self.spec.seed

    @property
    def model_path(self) -> Path:
        if self.spec.model is None:
            return DEFAULT_MODEL
        base = self.path.parent if self.path is not None else Path.cwd()
        return (base / self.spec.model).resolve()

    @property
    def log_dir(self) -> Path:
        """Where logs go when the CLI names no --log-dir: `log.dir` or the project's logs/."""
        if self.spec.log.dir is None:
            return PROJECT_ROOT / "logs"
        base = self.path.parent if self.path is not None else Path.cwd()
        return (base / self.spec.log.dir).resolve()

    @property
    def log_substeps(self) -> int:
        """Control steps per logged sample (log.rate; default every control step)."""
        if self.spec.log.rate is None:
            return 1
        return max(1, round(1.0 / (self.spec.log.rate * self.control_period_s)))

    @property
    def log_compression(self) -> str | None:
        """The MCAP chunk compression for McapLog: None, 'lz4' or 'zstd' (log.compression)."""
        kind = self.spec.log.compression
        return None if kind == "none" else kind

    # wiring: the flight envelope's bounds and the mixer's allocation rule
    @property
    def limits(self) -> LimitsSpec:
        return self.spec.limits

    @property
    def allocation(self) -> str:
        return self.spec.mixer.allocation

    def initial_state(self) -> InitialState:
        return self.spec.initial_state.value()

    def references(self) -> ReferenceSet:
        refs = self.spec.references
        return ReferenceSet({c: getattr(refs, c).signal() for c in CHANNELS})

    def disturbances(self) -> DisturbanceSet:
        pushes = []
        for d in self.spec.disturbances:
            end = d.end if d.end is not None else math.inf
            kw: dict[str, float] = {}
            if isinstance(d, StepDist | PulseDist):
                kw["magnitude"] = d.magnitude
            elif isinstance(d, SineDist):
                kw.update(amplitude=d.amplitude, omega=d.omega, phase=d.phase)
            else:
                kw["std"] = d.std
            pushes.append(Push(channel=d.channel, kind=d.type, start=d.start, end=end, **kw))
        return DisturbanceSet(pushes, self.seed)

    def with_overrides(
        self,
        plant: str | None = None,
        actuation: str | None = None,
        controller: str | None = None,
    ) -> Scenario:
        """The same scenario with the CLI's --plant, --actuation, --controller applied.

        A different controller keeps only the parameters the new controller has."""
        update: dict[str, Any] = {}
        if plant is not None:
            update["plant"] = plant
        if actuation is not None:
            update["actuation"] = actuation
        params = self.controller_params
        if controller is not None and controller != self.controller:
            cls = CONTROLLERS[controller].Params
            names = {f.alias or n for n, f in cls.model_fields.items()}  # `lambda` for `lam`
            kept = {k: v for k, v in self.spec.controller.params.items() if k in names}
            update["controller"] = ControllerSpec(type=controller, params=kept)  # type: ignore[arg-type]
            params = validate_params(cls, kept, str(self.path) if self.path else self.name)
        spec = self.spec.model_copy(update=update)
        return Scenario(spec, self.path, self.text, params)


# --- loading -----------------------------------------------------------------------------------


def _describe(err: dict[str, Any], data: Any) -> tuple[list[str | int], str]:
    """A pydantic error as (field path without union tags, message)."""
    path: list[str | int] = []
    node = data
    for part in err["loc"]:
        if isinstance(node, dict) and part not in node and node.get("type") == part:
            continue  # the tag pydantic inserts for a discriminated union
        if node is not None and not isinstance(node, dict | list):
            break  # the file gave a plain value that the model expanded (`k: 5` to channels)
        path.append("from" if part == "from_" else part)
        node = (
            node.get(part)
            if isinstance(node, dict)
            else (
                node[part]
                if isinstance(node, list) and isinstance(part, int) and part < len(node)
                else None
            )
        )
    kind = err["type"]
    ctx = err.get("ctx") or {}
    value = err.get("input")
    if kind == "union_tag_invalid":
        expected = REFERENCE_TYPES if "references" in path else DISTURBANCE_TYPES
        what = "reference" if "references" in path else "disturbance"
        return [*path, "type"], (
            f"unknown {what} type {ctx.get('tag')!r} (expected one of: {', '.join(expected)})"
        )
    if kind == "union_tag_not_found":
        return [*path, "type"], "missing required key 'type'"
    if kind == "missing":
        return path, f"missing required key {path[-1]!r}" if path else "missing required key"
    if kind == "extra_forbidden":
        return path, f"unknown key {path[-1]!r} (not part of the format; a typo?)"
    if kind == "literal_error":
        return path, f"{value!r} is not one of: {ctx.get('expected')}"
    if kind == "finite_number":
        return path, f"must be a finite number, not {value!r}"
    if kind == "float_type" and isinstance(value, int) and not isinstance(value, bool):
        return path, f"the whole number {_short(value)} is too large for a float"
    if kind == "is_instance_of" and ctx.get("class"):
        return path, f"{_short(value)} is not a valid {ctx['class']}"
    if kind in ("float_type", "int_type", "string_type", "bool_type"):
        want = {
            "float_type": "a number",
            "int_type": "a whole number",
            "string_type": "a string",
            "bool_type": "true or false",
        }[kind]
        return path, f"must be {want}, not {_type_name(value)} {_short(value)}"
    if kind == "model_type" and str(ctx.get("class_name", "")).startswith("Channels"):
        return path, (
            "must be a number (all channels) or a mapping of channels (phi, theta, psi, z), "
            f"not {_type_name(value)} {_short(value)}"
        )
    if kind in ("model_type", "model_attributes_type", "dict_type"):
        return path, f"must be a mapping, not {_type_name(value)} {_short(value)}"
    if kind == "list_type":
        return path, f"must be a list, not {_type_name(value)} {_short(value)}"
    if kind in ("greater_than", "greater_than_equal", "less_than", "less_than_equal"):
        op = {
            "greater_than": "> ",
            "greater_than_equal": ">= ",
            "less_than": "< ",
            "less_than_equal": "<= ",
        }[kind]
        bound = next(iter(ctx.values()))
        return path, f"must be {op}{bound}, not {value!r}"
    if kind == "string_pattern_mismatch":
        return path, (
            f"{value!r} must be 1 to 100 letters, digits, '-' or '_' (it names the log files)"
        )
    if kind == "enum":
        return path, f"{value!r} is not one of: {ctx.get('expected')}"
    msg = err["msg"]
    if kind == "value_error":
        msg = msg.removeprefix("Value error, ")
    return path, msg


def _type_name(value: Any) -> str:
    return {
        bool: "a boolean",
        str: "the string",
        int: "the number",
        float: "the number",
        list: "a list",
        dict: "a mapping",
        type(None): "null",
    }.get(type(value), type(value).__name__)


def _short(value: Any) -> str:
    if isinstance(value, list | dict):
        return ""
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _dotted(path: list[str | int]) -> str:
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def _raise_validation(
    file: str, doc: YamlDocument, exc: ValidationError, prefix: tuple = ()
) -> None:
    err = exc.errors(include_url=False)[0]
    path, message = _describe(err, _walk(doc.data, prefix))
    full = [*prefix, *path]
    raise ScenarioError(file, message, doc.line_of(tuple(full)), _dotted(full)) from None


def _walk(data: Any, path: tuple) -> Any:
    for part in path:
        data = data[part]
    return data


def load_scenario(path: Path | str) -> Scenario:
    """Read, validate and resolve the scenario at `path`; raise ScenarioError on bad input."""
    path = Path(path)
    file = str(path)
    try:
        doc = read_yaml(path)
    except SourceError as exc:
        field = _dotted(list(exc.path)) if exc.path else ""
        raise ScenarioError(file, exc.message, exc.line, field) from None
    return scenario_from_document(doc, file, path, path.read_text(encoding="utf-8"))


def scenario_from_document(doc: YamlDocument, file: str, path: Path | None, text: str) -> Scenario:
    """Validate parsed YAML as a scenario (the part of `load_scenario` after parsing)."""
    data = doc.data
    if not isinstance(data, dict):
        raise ScenarioError(
            file, f"a scenario must be a mapping of keys, not {_type_name(data)}", 1
        )
    try:
        spec = ScenarioSpec.model_validate(data)
    except ValidationError as exc:
        _raise_validation(file, doc, exc)
    # the controller's own parameters
    kind = spec.controller.type
    params_cls = CONTROLLERS[kind].Params if kind in CONTROLLERS else None
    if params_cls is None:
        raise ScenarioError(
            file,
            f"controller {kind!r} is not available",
            doc.line_of(("controller", "type")),
            "controller.type",
        )
    params = validate_params(params_cls, spec.controller.params, file, doc)
    _check_timing(file, doc, spec)
    scenario = Scenario(spec, path, text, params)
    _check_model(file, doc, scenario)
    return scenario


def validate_params(
    params_cls: type[ControllerParams],
    raw: dict[str, Any],
    file: str,
    doc: YamlDocument | None = None,
) -> ControllerParams:
    """The controller's parameters from the file's `controller.params`, or a ScenarioError.

    A field typed by an Enum takes the enum's value as written in YAML (strict validation alone
    would accept only an Enum instance, which a file cannot hold)."""
    doc = doc if doc is not None else YamlDocument({"controller": {"params": raw}})
    data = dict(raw)
    for name, info in params_cls.model_fields.items():
        name = info.alias or name
        kind, value = info.annotation, data.get(name)
        if isinstance(kind, type) and issubclass(kind, Enum) and isinstance(value, str):
            choices = [str(m.value) for m in kind]
            if value not in choices:
                field = ("controller", "params", name)
                raise ScenarioError(
                    file,
                    f"{value!r} is not one of: {', '.join(repr(c) for c in choices)}",
                    doc.line_of(field),
                    _dotted(list(field)),
                )
            data[name] = kind(value)
    try:
        return params_cls.model_validate(data)
    except ValidationError as exc:
        _raise_validation(file, doc, exc, ("controller", "params"))
    raise AssertionError("unreachable")


def log_dir_problem(path: Path) -> str | None:
    """Why logs cannot be written under `path` (an existing file in the way, a parent that is
    not a directory, no write permission), or None. Nothing is created."""
    if path.exists():
        if not path.is_dir():
            return f"{str(path)!r} exists and is not a directory"
        return None if os.access(path, os.W_OK | os.X_OK) else f"{str(path)!r} is not writable"
    for parent in path.parents:
        if parent.exists():
            if not parent.is_dir():
                return f"{str(parent)!r}, on the way to {str(path)!r}, is not a directory"
            if not os.access(parent, os.W_OK | os.X_OK):
                return f"{str(path)!r} cannot be created: {str(parent)!r} is not writable"
            return None
    return None


def _check_timing(file: str, doc: YamlDocument, spec: ScenarioSpec) -> None:
    def fail(field: tuple, message: str) -> None:
        raise ScenarioError(file, message, doc.line_of(field), _dotted(list(field)))

    if spec.timestep > spec.duration:
        fail(
            ("timestep",),
            f"the time step ({spec.timestep} s) is longer than the run ({spec.duration} s)",
        )
    if spec.duration / spec.timestep > MAX_STEPS:
        fail(
            ("timestep",),
            f"{spec.duration / spec.timestep:.3g} steps is over the limit of {MAX_STEPS}",
        )
    period = spec.control_period
    if period is not None:
        ratio = period / spec.timestep
        if ratio < 1 - TIME_TOLERANCE or abs(ratio - round(ratio)) > 1e-6 * max(1.0, ratio):
            fail(
                ("control_period",),
                (
                    f"must be a whole multiple of the time step {spec.timestep} s, not {period} s"
                    f" ({ratio:.6g} steps)"
                ),
            )
    if spec.log.dir is not None:
        problem = log_dir_problem(Path(file).parent / spec.log.dir)
        if problem:
            fail(("log", "dir"), problem)
    control_rate = 1.0 / (period or spec.timestep)
    if spec.log.rate is not None and spec.log.rate > control_rate * (1 + TIME_TOLERANCE):
        fail(
            ("log", "rate"),
            f"{spec.log.rate} Hz is faster than the control rate {control_rate:g} Hz",
        )
    for i, d in enumerate(spec.disturbances):
        if d.start >= spec.duration:
            fail(
                ("disturbances", i, "start"),
                f"starts at {d.start} s, after the run ends ({spec.duration} s)",
            )
        if d.end is not None and d.end <= d.start:
            fail(("disturbances", i, "end"), f"end ({d.end}) must come after start ({d.start})")


def _check_model(file: str, doc: YamlDocument, scenario: Scenario) -> None:
    if scenario.spec.model is None:
        return
    path = scenario.model_path
    line = doc.line_of(("model",))
    if path.is_dir():
        raise ScenarioError(file, f"model {str(path)!r} is a directory, not a file", line, "model")
    if not path.is_file():
        raise ScenarioError(file, f"model file {str(path)!r} does not exist", line, "model")
    from btsmc.vehicle import load_model, vehicle_from_model

    try:
        model = load_model(path)
        vehicle_from_model(model, path)
    except (ValueError, KeyError) as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise ScenarioError(file, f"MuJoCo rejects {path.name}: {first}", line, "model") from None
