"""The bench file (`btsmc bench BENCH.yaml`, docs/fair.md#the-bench-file): its format, its
validation, and the draws plan and entrants it describes.

Every problem is one line naming the file, the line, the field and what is wrong (InputError,
exit 2), found before anything flies: the file's own keys here, the scenarios, the overrides,
the draws and each controller's parameters by the draws evaluator's plan (btsmc/fair/draws.py).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, Field, StringConstraints

from btsmc.errors import STRICT, InputError
from btsmc.fair.draws import DrawPlan, Entrant, PlannedDraws, plan_draws
from btsmc.metrics import METRIC_NAMES
from btsmc.sweep.spec import MAX_CASES, Distribution, read_model
from btsmc.yaml_source import SourceError, YamlDocument, read_yaml

SUMMARY_METRICS = ("rmse", "max_abs_error", "chattering", "control_effort")
"""the metrics a bench summarises by default (docs/metrics.md): tracking error (RMSE, max
|e|), chattering (the total variation of the channel's own input per second) and control
effort (the integral of its square)"""
METRIC_CHOICES = tuple(m for m in METRIC_NAMES if m != "saturation_share")
"""the per-channel metrics of a run (docs/metrics.md)"""
EntrantName = Annotated[str, StringConstraints(pattern=r"^[A-Za-z0-9_-]{1,40}$")]


class ControllerEntry(BaseModel):
    """One entrant of a bench file: its controller type and parameters."""

    model_config = STRICT
    type: str | None = None
    """a registered controller type (docs/controllers.md); default: the entry's name"""
    params: str | dict[str, Any] | None = None
    """a scenario's controller.params: inline, or a YAML file holding that mapping (relative
    to the bench file; `btsmc tune` writes them); none: the controller's defaults (under
    `rotors` actuation its `rotors` tuning)"""


class BenchSpec(BaseModel):
    """The bench file (docs/fair.md#the-bench-file)."""

    model_config = STRICT
    version: Literal[1]
    name: str = Field(pattern=r"^[A-Za-z0-9_-]{1,80}$")
    description: str = ""
    controllers: Annotated[dict[EntrantName, ControllerEntry | None], Field(min_length=1)]
    scenarios: Annotated[list[str], Field(min_length=1)]
    """scenario files, relative to the bench file"""
    overrides: dict[str, Any] = Field(default_factory=dict)
    """dotted scenario keys -> value, applied to every scenario (as in a sweep file)"""
    random: dict[str, Distribution] = Field(default_factory=dict)
    """the draws, as in a sweep file"""
    samples: Annotated[int, Field(ge=1, le=MAX_CASES)] = 1
    """held-out draws per scenario"""
    seed: Annotated[int, Field(ge=0, le=2**62 - 1)] = 0
    """the seed of the draws (moved into the bench's seed stream, docs/fair.md#seed-streams)
    and of the bootstrap's resamples"""
    baseline: str | None = None
    """the entrant the paired differences are taken against; default: the first"""
    confidence: Annotated[float, Field(gt=0.0, lt=1.0)] = 0.95
    """the confidence level of every interval"""
    resamples: Annotated[int, Field(ge=100, le=1_000_000)] = 9999
    """bootstrap resamples per interval"""
    metrics: Annotated[list[Literal[METRIC_CHOICES]], Field(min_length=1)] = Field(  # type: ignore[valid-type]
        default_factory=lambda: list(SUMMARY_METRICS)
    )
    """the metrics summarised (docs/metrics.md)"""

    @property
    def baseline_name(self) -> str:
        return self.baseline or next(iter(self.controllers))


@dataclass
class Bench:
    """A loaded, validated bench: its file, its spec, its entrants and its planned draws."""

    path: Path
    spec: BenchSpec
    entrants: tuple[Entrant, ...]
    plan: DrawPlan
    planned: PlannedDraws

    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def baseline(self) -> str:
        return self.spec.baseline_name


def entrant_params(path: Path, name: str, entry: ControllerEntry, doc: YamlDocument) -> dict:
    """An entry's parameters: inline, or read from its YAML file (relative to the bench file)."""
    where = ("controllers", name, "params")
    if entry.params is None:
        return {}
    if isinstance(entry.params, dict):
        return dict(entry.params)
    file = (path.parent / entry.params).resolve()
    field_ = f"controllers.{name}.params"
    if not file.is_file():
        raise InputError(
            str(path),
            f"parameter file {entry.params!r} does not exist (`btsmc tune` writes it)",
            doc.line_of(where),
            field_,
        )
    try:
        data = read_yaml(file).data
    except SourceError as exc:
        raise InputError(str(file), exc.message, exc.line) from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise InputError(
            str(path),
            f"{entry.params}: must hold a mapping of controller parameters",
            doc.line_of(where),
            field_,
        )
    return data


def load_bench(path: Path | str) -> Bench:
    """Read and validate a bench file and every draw it plans; InputError on bad input."""
    path = Path(path)
    spec, doc = read_model(path, BenchSpec, "a bench file")
    if spec.baseline is not None and spec.baseline not in spec.controllers:
        raise InputError(
            str(path),
            f"{spec.baseline!r} is not one of the controllers ({', '.join(spec.controllers)})",
            doc.line_of(("baseline",)),
            "baseline",
        )
    entrants = tuple(
        Entrant(
            name,
            (entry.type if entry and entry.type else name),
            entrant_params(path, name, entry, doc) if entry else {},
        )
        for name, entry in spec.controllers.items()
    )
    plan = DrawPlan(
        scenarios=tuple((path.parent / s).resolve() for s in spec.scenarios),
        overrides=dict(spec.overrides),
        random={k: v.model_dump() for k, v in spec.random.items()},
        samples=spec.samples,
        seed=spec.seed,
        purpose="bench",
        source=str(path),
    )
    for i, (s, resolved) in enumerate(zip(spec.scenarios, plan.scenarios, strict=True)):
        if not resolved.is_file():
            raise InputError(
                str(path),
                f"scenario file {s!r} does not exist",
                doc.line_of(("scenarios", i)),
                f"scenarios[{i}]",
            )
    try:
        planned = plan_draws(plan, entrants)
    except InputError as exc:  # placed on the bench file's line when it has none
        if exc.line is not None or exc.file != str(path):
            raise
        parts = tuple(exc.field.split(".")) if exc.field else ()
        raise InputError(exc.file, exc.message, doc.line_of(parts), exc.field) from None
    return Bench(path, spec, entrants, plan, planned)
