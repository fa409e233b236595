"""The tune file (`btsmc tune TUNE.yaml`, docs/tuning.md): its format and its validation.

A tune file names the controllers to tune, the training scenarios and their Monte Carlo draws
(as a sweep file writes them, docs/sweeps.md), an optional search space per controller, the
objective, the budget and the sampler. Every problem is one ScenarioError line,
`file:line: field: what is wrong` (exit 2).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, Field, model_validator

from btsmc import CHANNELS
from btsmc.errors import STRICT
from btsmc.metrics import METRIC_NAMES
from btsmc.scenario import ScenarioError, dotted
from btsmc.sweep.spec import MAX_CASES, Distribution, read_model
from btsmc.yaml_source import YamlDocument

PER_CHANNEL_METRICS = tuple(m for m in METRIC_NAMES if m != "saturation_share")
"""the metrics an objective can weigh per channel (docs/metrics.md)"""


class Objective(BaseModel):
    """What Optuna minimises (docs/tuning.md#the-objective)."""

    model_config = STRICT
    metric: Literal[PER_CHANNEL_METRICS] = "rmse"  # type: ignore[valid-type]
    """a per-channel metric of `btsmc run --json` (docs/metrics.md)"""
    weights: dict[Literal["phi", "theta", "psi", "z"], Annotated[float, Field(ge=0.0)]] = Field(
        default_factory=lambda: dict.fromkeys(CHANNELS, 1.0)
    )
    """channel -> weight [1 / the metric's unit on that channel]; channels not listed count 0"""
    aggregate: Literal["mean", "cvar", "max"] = "mean"
    """over every scenario and draw: the mean, the CVaR (mean of the worst `cvar_alpha`), the max"""
    cvar_alpha: Annotated[float, Field(gt=0.0, le=1.0)] = 0.1
    """the share of the worst draws the CVaR averages"""
    lost_penalty: Annotated[float, Field(gt=0.0)] = 10.0
    """a lost or failed draw's metric on every weighted channel, in the metric's own units"""

    @model_validator(mode="after")
    def _some_weight(self) -> Objective:
        if not any(w > 0.0 for w in self.weights.values()):
            raise ValueError("at least one channel needs a weight > 0")
        return self


class Budget(BaseModel):
    model_config = STRICT
    trials: Annotated[int, Field(ge=1, le=100_000)]
    """COMPLETE trials per controller, the same for each"""


class TuneSpec(BaseModel):
    """The tune file (docs/tuning.md#the-tune-file)."""

    model_config = STRICT
    version: Literal[1]
    name: str = Field(pattern=r"^[A-Za-z0-9_-]{1,80}$")
    description: str = ""
    controllers: Annotated[list[str], Field(min_length=1)]
    """controller types: built-ins or your own (docs/controllers.md); each gets the same budget"""
    scenarios: Annotated[list[str], Field(min_length=1)]
    """the training scenarios, relative to the tune file"""
    overrides: dict[str, Any] = Field(default_factory=dict)
    """dotted scenario keys (and `vehicle.*`) -> value, applied to every scenario"""
    random: dict[str, Distribution] = Field(default_factory=dict)
    """the Monte Carlo draws, as a sweep file's `random:`"""
    samples: Annotated[int, Field(ge=1, le=MAX_CASES)] = 1
    """draws per trial and scenario (the same draws for every trial and controller)"""
    space: dict[str, dict[str, Any]] = Field(default_factory=dict)
    """controller -> parameter -> {low, high, log} | {choices} | a fixed value (tune_space.py)"""
    objective: Objective = Field(default_factory=Objective)
    budget: Budget
    sampler: Literal["tpe", "cmaes", "random"] = "tpe"
    seed: Annotated[int, Field(ge=0, le=2**63 - 1)] = 0
    """seeds the samplers and, through the tune seed stream, the draws"""

    @model_validator(mode="after")
    def _consistent(self) -> TuneSpec:
        if len(set(self.controllers)) != len(self.controllers):
            raise ValueError("a controller is listed twice")
        return self


@dataclass(frozen=True)
class TuneFile:
    """A read, validated tune file: the spec, its path, its document (for lines), the scenario
    files resolved against its directory."""

    spec: TuneSpec
    path: Path
    doc: YamlDocument
    scenarios: tuple[Path, ...]

    def error(self, where: tuple[str | int, ...], message: str) -> ScenarioError:
        """The one-line bad input at the key `where` of this file."""
        return ScenarioError(str(self.path), message, self.doc.line_of(where), dotted(list(where)))


def read_tune_file(path: Path | str) -> TuneFile:
    """Read and validate a tune file (not yet its space, tune_space.py); ScenarioError on bad
    input, naming the file, the line and the field."""
    path = Path(path)
    spec, doc = read_model(path, TuneSpec, "a tune file")
    tune = TuneFile(spec, path, doc, ())
    scenarios = []
    for i, name in enumerate(spec.scenarios):
        resolved = (path.parent / name).resolve()
        if not resolved.is_file():
            raise tune.error(("scenarios", i), f"scenario file {name!r} does not exist")
        scenarios.append(resolved)
    for name in spec.space:
        if name not in spec.controllers:
            raise tune.error(("space", name), f"{name!r} is not one of this file's controllers")
    return TuneFile(spec, path, doc, tuple(scenarios))
