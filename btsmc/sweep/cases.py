"""A sweep's cases: every grid point times `samples` seeded draws, each a validated scenario.

Cases are every point of the grid (a Cartesian product, keys in file order) times `samples`
random draws. Draw j comes from a generator seeded with (seed, j) alone, so every grid point sees
the same j-th draw (common random numbers: a grid over controllers flies each controller on the
same vehicles). Case ids run grid point by grid point, draws inside.
"""

from __future__ import annotations

import copy
import itertools
import json
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from btsmc.errors import BtsmcError
from btsmc.scenario import Scenario, ScenarioError, scenario_from_document, set_path
from btsmc.sweep.spec import (
    DISTURBANCE_SCALE,
    VEHICLE_PREFIX,
    SweepSpec,
    controller_param_fields,
    read_spec,
    varied_keys,
)
from btsmc.variants import VariantError, make_variant
from btsmc.yaml_source import YamlDocument, read_yaml


@dataclass(frozen=True)
class CaseTask:
    """Everything a worker needs to run one case (small and picklable)."""

    case: int
    label: str
    """where the case comes from, for messages"""
    scenario_data: dict[str, Any]
    base_path: str
    vehicle: dict[str, float]
    values: dict[str, Any]
    """the varied parameters' values of this case, by sweep key"""
    controller_model: str = "nominal"
    mcap_dir: str | None = None


@dataclass
class Sweep:
    """A loaded, validated sweep: its spec, its file and every case, in case order."""

    spec: SweepSpec
    path: Path
    base_path: Path
    base: Scenario
    keys: tuple[str, ...]
    """the varied parameters (grid, then random), the table's parameter columns"""
    tasks: list[CaseTask] = field(default_factory=list)

    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def total_steps(self) -> int:
        """Physics steps over all cases, if every case runs to its end."""
        return sum(case_steps(t.scenario_data) for t in self.tasks)


def case_steps(data: Mapping[str, Any]) -> int:
    """Physics steps of a case's scenario mapping, if it runs to its end."""
    return round(float(data["duration"]) / float(data.get("timestep", 0.001)))


def case_values(spec: SweepSpec) -> Iterator[dict[str, Any]]:
    """The varied parameters' values of every case, in case order (see the module docstring)."""
    grid_keys = list(spec.grid)
    points = itertools.product(*(spec.grid[k] for k in grid_keys)) if grid_keys else [()]
    draws = []
    for j in range(spec.samples if spec.random else 1):
        rng = np.random.default_rng([spec.seed, j])
        draws.append({k: dist.draw(rng) for k, dist in spec.random.items()})
    for point in points:
        for drawn in draws:
            yield {**dict(zip(grid_keys, copy.deepcopy(point), strict=True)), **drawn}


class CaseKeyError(BtsmcError, ValueError):
    """A sweep key that cannot be applied to the base scenario."""

    def __init__(self, key: str, message: str) -> None:
        super().__init__(message)
        self.key = key


def scale_disturbances(data: dict[str, Any], factor: float) -> None:
    """Multiply every disturbance's magnitude, amplitude and std by `factor`."""
    for d in data.get("disturbances") or []:
        if isinstance(d, dict):
            for k in ("magnitude", "amplitude", "std"):
                if isinstance(d.get(k), int | float) and not isinstance(d.get(k), bool):
                    d[k] = d[k] * factor


def build_case(
    base_data: Mapping[str, Any], spec: SweepSpec, values: Mapping[str, Any]
) -> tuple[dict[str, Any], dict[str, float]]:
    """The case's raw scenario mapping and its vehicle changes, from the base and `values`."""
    data = copy.deepcopy(dict(base_data))
    vehicle: dict[str, float] = {}
    scale = 1.0
    for key, value in itertools.chain(spec.overrides.items(), values.items()):
        if key.startswith(VEHICLE_PREFIX):
            vehicle[key[len(VEHICLE_PREFIX) :]] = value
        elif key == DISTURBANCE_SCALE:
            scale = scale * value
        else:
            try:  # a copy: a later key's path into it (`wind.mean[0]`) must not reach other cases
                set_path(data, key, copy.deepcopy(value))
            except ValueError as exc:
                raise CaseKeyError(key, str(exc)) from None
    if scale != 1.0:
        scale_disturbances(data, scale)
    # a controller keeps only the parameters it has (as `btsmc run --controller` does)
    ctl = data.get("controller")
    fields = controller_param_fields(ctl.get("type")) if isinstance(ctl, dict) else None
    if fields is not None and isinstance(ctl.get("params"), dict):
        ctl["params"] = {k: v for k, v in ctl["params"].items() if k in fields}
    return data, vehicle


def case_scenario(data: dict[str, Any], label: str, base_path: Path) -> Scenario:
    """The validated scenario of a case's mapping; its text is that mapping (the run that
    happens), so the case's log metadata describes the case, not the base file."""
    text = yaml.safe_dump(data, sort_keys=False)
    return scenario_from_document(YamlDocument(data), label, base_path, text)


def load_sweep(path: Path | str) -> Sweep:
    """Read and validate a sweep file and every one of its cases; ScenarioError on bad input."""
    path = Path(path)
    spec, doc = read_spec(path)
    return sweep_of(spec, doc, path)


def sweep_of(spec: SweepSpec, doc: YamlDocument, path: Path) -> Sweep:
    """The sweep of a validated `spec` and every one of its cases; ScenarioError on bad input.

    `doc` is the file's document (for the lines of messages) and `path` the file its messages
    name and its `base` is relative to; a spec built in memory (btsmc/fair/draws.py) passes a
    document of its own mapping and an absolute `base`."""
    from btsmc.scenario import load_scenario

    file = str(path)
    base_path = (path.parent / spec.base).resolve()
    if not base_path.is_file():
        raise ScenarioError(
            file, f"base scenario {spec.base!r} does not exist", doc.line_of(("base",)), "base"
        )
    base = load_scenario(base_path)
    base_data = read_yaml(base_path).data
    keys = varied_keys(spec, doc, file, base.controller)
    sweep = Sweep(spec, path, base_path, base, tuple(keys))
    variants_seen: set[tuple] = set()
    for case, values in enumerate(case_values(spec)):
        label = f"{file} case {case}"
        try:
            data, vehicle = build_case(base_data, spec, values)
        except CaseKeyError as exc:
            section = next(
                s for s in ("grid", "random", "overrides") if exc.key in getattr(spec, s)
            )
            raise ScenarioError(
                file, f"case {case}: {exc}", doc.line_of((section, exc.key)), f"{section}.{exc.key}"
            ) from None
        data["name"] = f"{spec.name}-{case:05d}"
        try:
            scenario = case_scenario(data, label, base_path)
        except ScenarioError as exc:
            raise _case_error(file, doc, spec, case, values, exc.field, exc.message) from None
        vkey = (str(scenario.model_path), tuple(sorted(vehicle.items())))
        if vehicle and vkey not in variants_seen:
            variants_seen.add(vkey)
            try:
                make_variant(scenario.model_path, vehicle)
            except VariantError as exc:
                raise _case_error(file, doc, spec, case, values, "vehicle", str(exc)) from None
        sweep.tasks.append(
            CaseTask(
                case=case,
                label=label,
                scenario_data=data,
                base_path=str(base_path),
                vehicle=vehicle,
                values=values,
                controller_model=spec.controller_model,
            )
        )
    return sweep


def show_value(value: Any) -> str:
    """A parameter's value as the table writes it."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, int | str):
        return str(value)
    return json.dumps(value, sort_keys=True, separators=(",", ":"))


def _case_error(
    file: str,
    doc: YamlDocument,
    spec: SweepSpec,
    case: int,
    values: Mapping[str, Any],
    field_: str,
    message: str,
) -> ScenarioError:
    """A case's scenario problem, placed on the sweep key that caused it when there is one."""
    culprit, section = None, "base"
    for sec in ("grid", "random", "overrides"):
        for key in getattr(spec, sec):
            head = "vehicle" if key.startswith(VEHICLE_PREFIX) else key
            if field_ == head or field_.startswith(head + ".") or field_.startswith(head + "["):
                culprit, section = key, sec
    shown = ", ".join(f"{k}={show_value(v)}" for k, v in values.items())
    where = f"{section}.{culprit}" if culprit else "base"
    line = doc.line_of((section, culprit) if culprit else ("base",))
    detail = f"{field_}: {message}" if field_ and not culprit else message
    return ScenarioError(
        file, f"case {case}{f' ({shown})' if shown else ''}: {detail}", line, where
    )


def scenario_with(path: Path | str, changes: Mapping[str, Any]) -> Scenario:
    """The scenario file at `path` with scenario fields changed by dotted path (validated).

    Built with `Scenario.derive`, so its text (a log's metadata) describes the changed run."""
    from btsmc.scenario import load_scenario

    return load_scenario(Path(path).resolve()).derive(**changes)
