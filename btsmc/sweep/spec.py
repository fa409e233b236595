"""The sweep file: its format, the distributions of its random draws, and its validation.

A sweep file (README "Sweep files") names a base scenario and the parameters to vary: scenario
fields by their dotted path (`controller.params.k`, `disturbances[0].magnitude`, `seed`, ...),
vehicle parameters (`vehicle.mass_scale`, ..., btsmc/variants.py) and `disturbance_scale`.
"""

from __future__ import annotations

import copy
import math
from pathlib import Path
from typing import Annotated, Any, Literal, TypeVar

import numpy as np
from pydantic import BaseModel, Field, ValidationError, model_validator

from btsmc.errors import STRICT
from btsmc.scenario import ScenarioError, describe_error, dotted, parse_path
from btsmc.variants import VEHICLE_PARAMETERS
from btsmc.yaml_source import SourceError, YamlDocument, read_yaml

MAX_CASES = 1_000_000
VEHICLE_PREFIX = "vehicle."
DISTURBANCE_SCALE = "disturbance_scale"
RESERVED_PATHS = ("version", "name")
"""scenario fields a sweep may not vary (the case's name is set by the sweep)"""
SECTIONS = ("overrides", "grid", "random")


class Uniform(BaseModel):
    """low <= x < high."""

    model_config = STRICT
    distribution: Literal["uniform"]
    low: float
    high: float

    @model_validator(mode="after")
    def _order(self) -> Uniform:
        if not self.high > self.low:
            raise ValueError(f"high ({self.high}) must be greater than low ({self.low})")
        return self

    def draw(self, rng: np.random.Generator) -> float:
        return float(rng.uniform(self.low, self.high))


class LogUniform(Uniform):
    """log x uniform between log low and log high (low > 0)."""

    distribution: Literal["loguniform"]  # type: ignore[assignment]

    @model_validator(mode="after")
    def _positive(self) -> LogUniform:
        if self.low <= 0.0:
            raise ValueError(f"low must be > 0 for a log-uniform draw, not {self.low}")
        return self

    def draw(self, rng: np.random.Generator) -> float:
        return float(math.exp(rng.uniform(math.log(self.low), math.log(self.high))))


class Normal(BaseModel):
    """mean + std * N(0, 1)."""

    model_config = STRICT
    distribution: Literal["normal"]
    mean: float
    std: Annotated[float, Field(ge=0.0)]

    def draw(self, rng: np.random.Generator) -> float:
        return float(rng.normal(self.mean, self.std))


class Integers(BaseModel):
    """A whole number, low <= n < high."""

    model_config = STRICT
    distribution: Literal["integers"]
    low: int
    high: int

    @model_validator(mode="after")
    def _order(self) -> Integers:
        if not self.high > self.low:
            raise ValueError(f"high ({self.high}) must be greater than low ({self.low})")
        return self

    def draw(self, rng: np.random.Generator) -> int:
        return int(rng.integers(self.low, self.high))


class Choice(BaseModel):
    """One of `values`, each equally likely."""

    model_config = STRICT
    distribution: Literal["choice"]
    values: Annotated[list[Any], Field(min_length=1)]

    def draw(self, rng: np.random.Generator) -> Any:
        return copy.deepcopy(self.values[int(rng.integers(len(self.values)))])


Distribution = Annotated[
    Uniform | LogUniform | Normal | Integers | Choice, Field(discriminator="distribution")
]
DISTRIBUTIONS = ("choice", "integers", "loguniform", "normal", "uniform")


class SweepSpec(BaseModel):
    """The sweep file (README "Sweep files")."""

    model_config = STRICT
    version: Literal[1]
    name: str = Field(pattern=r"^[A-Za-z0-9_-]{1,80}$")
    description: str = ""
    base: str
    """the base scenario file, relative to the sweep file"""
    overrides: dict[str, Any] = Field(default_factory=dict)
    """parameter -> value, applied to every case before the grid and the draws"""
    grid: dict[str, Annotated[list[Any], Field(min_length=1)]] = Field(default_factory=dict)
    random: dict[str, Distribution] = Field(default_factory=dict)
    samples: Annotated[int, Field(ge=1, le=MAX_CASES)] = 1
    """random draws per grid point"""
    seed: Annotated[int, Field(ge=0, le=2**63 - 1)] = 0
    """seed of the sweep's draws (each case's own `seed` is a scenario field)"""
    controller_model: Literal["nominal", "plant"] = "nominal"
    """what the controllers' nominal model is built from: the base vehicle, or each case's own"""

    @property
    def n_cases(self) -> int:
        """Grid points times draws."""
        return math.prod(len(v) for v in self.grid.values()) * (self.samples if self.random else 1)


def read_spec(path: Path) -> tuple[SweepSpec, YamlDocument]:
    """Read and validate the sweep file itself (not yet its cases); ScenarioError on bad input."""
    return read_model(path, SweepSpec, "a sweep file")


FileModel = TypeVar("FileModel", bound=BaseModel)


def read_model(path: Path, model: type[FileModel], kind: str) -> tuple[FileModel, YamlDocument]:
    """Read a YAML file and validate it as `model` (a file format with a `random:` section of
    `Distribution`s: a sweep file, a bench file); ScenarioError, one line with the file, the
    line and the field, on bad input. `kind` names the format in messages ("a sweep file")."""
    file = str(path)
    try:
        doc = read_yaml(path)
    except SourceError as exc:
        raise ScenarioError(file, exc.message, exc.line, dotted(list(exc.path))) from None
    if not isinstance(doc.data, dict):
        raise ScenarioError(file, f"{kind} must be a mapping of keys", 1)
    try:
        spec = model.model_validate(doc.data)
    except ValidationError as exc:
        where, message = model_error(exc, doc.data)
        raise ScenarioError(file, message, doc.line_of(tuple(where)), dotted(where)) from None
    return spec, doc


def model_error(exc: ValidationError, data: Any) -> tuple[list[str | int], str]:
    """The first problem of a file format's validation as (field path, message); a
    distribution's tag (`random:`) is named as such."""
    err = exc.errors(include_url=False)[0]
    where, message = describe_error(err, data)
    if err["type"] == "union_tag_invalid":
        message = (
            f"unknown distribution {err.get('ctx', {}).get('tag')!r} "
            f"(expected one of: {', '.join(DISTRIBUTIONS)})"
        )
        where = [*where[:-1], "distribution"]
    elif err["type"] == "union_tag_not_found":
        where, message = [*where[:-1], "distribution"], "missing required key 'distribution'"
    return where, message


def varied_keys(spec: SweepSpec, doc: YamlDocument, file: str, base_controller: str) -> list[str]:
    """The varied parameters (grid, then random), after checking every key of the file."""
    if spec.n_cases > MAX_CASES:
        raise ScenarioError(
            file,
            f"{spec.n_cases} cases is over the limit of {MAX_CASES}",
            doc.line_of(("grid",)),
            "grid",
        )
    keys: list[str] = []
    for section in SECTIONS:
        for key in getattr(spec, section):
            problem = check_key(key, spec, base_controller)
            if problem:
                raise ScenarioError(file, problem, doc.line_of((section, key)), f"{section}.{key}")
            if section != "overrides":
                if key in keys:
                    raise ScenarioError(
                        file,
                        "varied in both grid and random",
                        doc.line_of((section, key)),
                        f"{section}.{key}",
                    )
                keys.append(key)
    return keys


# --- parameter names ---------------------------------------------------------------------------


def check_key(key: str, spec: SweepSpec, base_type: str) -> str | None:
    """What is wrong with a sweep parameter name, or None."""
    if key.startswith(VEHICLE_PREFIX):
        name = key[len(VEHICLE_PREFIX) :]
        if name not in VEHICLE_PARAMETERS:
            return f"unknown vehicle parameter {name!r} (expected one of: {', '.join(VEHICLE_PARAMETERS)})"
        return None
    if key == DISTURBANCE_SCALE:
        return None
    try:
        parts = parse_path(key)
    except ValueError as exc:
        return str(exc)
    if parts[0] in RESERVED_PATHS:
        return f"{parts[0]!r} cannot be varied (the sweep names its cases)"
    if parts[:2] == ["controller", "params"] and len(parts) >= 3:
        types = controller_types(spec, base_type)
        if not any(parts[2] in (controller_param_fields(t) or ()) for t in types):
            return f"no controller of this sweep ({', '.join(types)}) has a parameter {parts[2]!r}"
    return None


def controller_types(spec: SweepSpec, base_type: str) -> list[str]:
    """Every controller type a case of the sweep may have."""
    types = []
    for source in (
        spec.overrides.get("controller.type"),
        *(spec.grid.get("controller.type") or []),
    ):
        if isinstance(source, str):
            types.append(source)
    if "controller.type" in spec.random and isinstance(spec.random["controller.type"], Choice):
        types.extend(v for v in spec.random["controller.type"].values if isinstance(v, str))
    return types or [base_type]


def controller_param_fields(controller_type: Any) -> Any:
    """The parameter fields of the controller a `controller.type` names (a built-in, an entry
    point or `package.module:ClassName`, docs/controllers.md), or None when it does not
    resolve (the scenario loader then reports it)."""
    if not isinstance(controller_type, str):
        return None
    from btsmc.controllers import resolve_controller

    try:
        return resolve_controller(controller_type).Params.file_keys()
    except (KeyError, ImportError, TypeError):
        return None
