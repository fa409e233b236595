"""Monte Carlo sweeps: a base scenario, grids and seeded random draws, run in parallel.

A sweep file (README "Sweep files") names a base scenario and the parameters to vary: scenario
fields by their dotted path (`controller.params.k`, `disturbances[0].magnitude`, `seed`, ...),
vehicle parameters (`vehicle.mass_scale`, ..., btsmc/variants.py) and `disturbance_scale`.
Cases are every point of the grid (a Cartesian product, keys in file order) times `samples`
random draws. Draw j comes from a generator seeded with (seed, j) alone, so every grid point sees
the same j-th draw (common random numbers: a grid over controllers flies each controller on the
same vehicles). Case ids run grid point by grid point, draws inside; the table is sorted by id,
and nothing in it depends on the machine (no wall times), so the same file gives the same table.

Engines: a local process pool (`pool`, all cores by default) or Dask distributed (`dask`: a
LocalCluster, or an existing scheduler at `cluster=ADDRESS`); the sweep file is the same for all.
"""

from __future__ import annotations

import copy
import csv
import itertools
import json
import math
import os
import re
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from btsmc import CHANNELS
from btsmc.controllers import resolve_controller
from btsmc.scenario import (
    Scenario,
    ScenarioError,
    _describe,
    _dotted,
    scenario_from_document,
)
from btsmc.variants import VEHICLE_PARAMETERS, VariantError, make_variant
from btsmc.vehicle import PROJECT_ROOT
from btsmc.yaml_source import SourceError, YamlDocument, read_yaml

STRICT = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False, frozen=True)
MAX_CASES = 1_000_000
ENGINES = ("pool", "dask")
VEHICLE_PREFIX = "vehicle."
DISTURBANCE_SCALE = "disturbance_scale"
RESERVED_PATHS = ("version", "name")
"""scenario fields a sweep may not vary (the case's name is set by the sweep)"""

# --- the sweep file ----------------------------------------------------------------------------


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


# --- parameter paths ---------------------------------------------------------------------------

_TOKEN = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)|\[(\d+)\]")


def parse_path(key: str) -> list[str | int]:
    """`disturbances[0].magnitude` -> ['disturbances', 0, 'magnitude']; ValueError if malformed."""
    parts: list[str | int] = []
    pos = 0
    while pos < len(key):
        if parts and key[pos] == ".":
            pos += 1
        m = _TOKEN.match(key, pos)
        if m is None or (m.group(1) is not None and parts and key[pos - 1] != "."):
            raise ValueError(
                f"{key!r} is not a parameter path (like controller.params.k or disturbances[0].magnitude)"
            )
        parts.append(m.group(1) if m.group(1) is not None else int(m.group(2)))
        pos = m.end()
    if not parts or not isinstance(parts[0], str):
        raise ValueError(f"{key!r} is not a parameter path")
    return parts


def set_path(data: dict[str, Any], key: str, value: Any) -> None:
    """Set the scenario field at dotted `key` in the raw scenario mapping `data`.

    Missing mappings on the way are created. A per-channel controller parameter written as a
    plain number in the base (`k: 100`) becomes a mapping when one channel is set (`k.phi`)."""
    parts = parse_path(key)
    node: Any = data
    for i, part in enumerate(parts[:-1]):
        nxt = parts[i + 1]
        if isinstance(part, int):
            if not isinstance(node, list) or part >= len(node):
                size = len(node) if isinstance(node, list) else 0
                raise ValueError(f"{key}: the base has {size} entries there, no [{part}]")
            child = node[part]
        else:
            if not isinstance(node, dict):
                raise ValueError(f"{key}: {part!r} is not inside a mapping")
            child = node.get(part)
            if child is None:
                child = [] if isinstance(nxt, int) else {}
                node[part] = child
        if isinstance(nxt, str) and nxt in CHANNELS and isinstance(child, int | float):
            child = {c: child for c in CHANNELS}
            node[part] = child
        node = child
    last = parts[-1]
    if isinstance(last, int):
        if not isinstance(node, list) or last >= len(node):
            raise ValueError(f"{key}: the base has no entry [{last}] there")
        node[last] = value
    else:
        if not isinstance(node, dict):
            raise ValueError(f"{key}: the field above {last!r} is not a mapping")
        node[last] = value


def scale_disturbances(data: dict[str, Any], factor: float) -> None:
    """Multiply every disturbance's magnitude, amplitude and std by `factor`."""
    for d in data.get("disturbances") or []:
        if isinstance(d, dict):
            for k in ("magnitude", "amplitude", "std"):
                if isinstance(d.get(k), int | float) and not isinstance(d.get(k), bool):
                    d[k] = d[k] * factor


# --- cases -------------------------------------------------------------------------------------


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
        return sum(_steps(t.scenario_data) for t in self.tasks)


def _steps(data: Mapping[str, Any]) -> int:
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


class CaseKeyError(ValueError):
    """A sweep key that cannot be applied to the base scenario."""

    def __init__(self, key: str, message: str) -> None:
        super().__init__(message)
        self.key = key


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
            try:
                set_path(data, key, value)
            except ValueError as exc:
                raise CaseKeyError(key, str(exc)) from None
    if scale != 1.0:
        scale_disturbances(data, scale)
    # a controller keeps only the parameters it has (as `btsmc run --controller` does)
    ctl = data.get("controller")
    fields = _param_fields(ctl.get("type")) if isinstance(ctl, dict) else None
    if fields is not None and isinstance(ctl.get("params"), dict):
        ctl["params"] = {k: v for k, v in ctl["params"].items() if k in fields}
    return data, vehicle


def _check_key(key: str, spec: SweepSpec, base_type: str) -> str | None:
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
        types = _controller_types(spec, base_type)
        if not any(parts[2] in (_param_fields(t) or ()) for t in types):
            return f"no controller of this sweep ({', '.join(types)}) has a parameter {parts[2]!r}"
    return None


def _param_fields(controller_type: Any) -> Any:
    """The parameter names of the controller a `controller.type` names (a built-in, an entry
    point or `package.module:ClassName`), or None when it does not resolve (the scenario loader
    then reports it)."""
    if not isinstance(controller_type, str):
        return None
    try:
        return resolve_controller(controller_type).Params.model_fields
    except (KeyError, ImportError, TypeError):
        return None


def _controller_types(spec: SweepSpec, base_type: str) -> list[str]:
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


def load_sweep(path: Path | str) -> Sweep:
    """Read and validate a sweep file and every one of its cases; ScenarioError on bad input."""
    path = Path(path)
    file = str(path)
    try:
        doc = read_yaml(path)
    except SourceError as exc:
        raise ScenarioError(file, exc.message, exc.line, _dotted(list(exc.path))) from None
    if not isinstance(doc.data, dict):
        raise ScenarioError(file, "a sweep file must be a mapping of keys", 1)
    try:
        spec = SweepSpec.model_validate(doc.data)
    except ValidationError as exc:
        err = exc.errors(include_url=False)[0]
        where, message = _describe(err, doc.data)
        if err["type"] == "union_tag_invalid":
            message = (
                f"unknown distribution {err.get('ctx', {}).get('tag')!r} "
                f"(expected one of: {', '.join(DISTRIBUTIONS)})"
            )
            where = [*where[:-1], "distribution"]
        elif err["type"] == "union_tag_not_found":
            where, message = [*where[:-1], "distribution"], "missing required key 'distribution'"
        raise ScenarioError(file, message, doc.line_of(tuple(where)), _dotted(where)) from None
    base_path = (path.parent / spec.base).resolve()
    if not base_path.is_file():
        raise ScenarioError(
            file, f"base scenario {spec.base!r} does not exist", doc.line_of(("base",)), "base"
        )
    from btsmc.scenario import load_scenario

    base = load_scenario(base_path)
    base_data = read_yaml(base_path).data
    n_cases = math.prod(len(v) for v in spec.grid.values()) * (spec.samples if spec.random else 1)
    if n_cases > MAX_CASES:
        raise ScenarioError(
            file,
            f"{n_cases} cases is over the limit of {MAX_CASES}",
            doc.line_of(("grid",)),
            "grid",
        )
    keys: list[str] = []
    for section in ("overrides", "grid", "random"):
        for key in getattr(spec, section):
            problem = _check_key(key, spec, base.controller)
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
        text = yaml.safe_dump(data, sort_keys=False)
        try:
            scenario = scenario_from_document(YamlDocument(data), label, base_path, text)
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
    shown = ", ".join(f"{k}={_cell(v)}" for k, v in values.items())
    where = f"{section}.{culprit}" if culprit else "base"
    line = doc.line_of((section, culprit) if culprit else ("base",))
    detail = f"{field_}: {message}" if field_ and not culprit else message
    return ScenarioError(
        file, f"case {case}{f' ({shown})' if shown else ''}: {detail}", line, where
    )


# --- running one case (in a worker) ------------------------------------------------------------


@lru_cache(maxsize=8)
def _nominal_vehicle(model_path: str) -> Any:
    return make_variant(model_path, {}).vehicle


def run_case(task: CaseTask) -> dict[str, Any]:
    """Run one case; the table row: case, parameters, resolved vehicle, status, metrics.

    A case that raises (a bug, not a numeric fault: those end as status 'failed') becomes a row
    with status 'error' and the exception as its message, so one bad case never loses the rest.
    """
    try:
        return _run_case(task)
    except Exception as exc:  # reported in the row and by the CLI (exit 1)
        message = f"{type(exc).__name__}: {exc}".splitlines()[0]
        return {
            "case": task.case,
            **task.values,
            "status": "error",
            "steps": 0,
            "message": message,
            "_json": {
                "case": task.case,
                "params": task.values,
                "status": "error",
                "message": message,
            },
            "_wall_s": 0.0,
        }


def _run_case(task: CaseTask) -> dict[str, Any]:
    from btsmc.sim import simulate

    text = yaml.safe_dump(task.scenario_data, sort_keys=False)
    scenario = scenario_from_document(
        YamlDocument(task.scenario_data), task.label, Path(task.base_path), text
    )
    variant = make_variant(scenario.model_path, task.vehicle)
    nominal = (
        _nominal_vehicle(str(scenario.model_path)) if task.controller_model == "nominal" else None
    )
    recorders = []
    log = None
    if task.mcap_dir is not None:
        from btsmc.recorders.mcap import McapRecorder, log_file_name

        log_path = Path(task.mcap_dir) / log_file_name(scenario)
        log_path.parent.mkdir(parents=True, exist_ok=True)
        recorders.append(McapRecorder(log_path, compression=scenario.log_compression))
        log = str(log_path)
    result = simulate(scenario, recorders, model=variant.model, controller_vehicle=nominal)
    result.log = str(recorders[0].path) if recorders else log  # the name taken (maybe '-1')
    v = variant.vehicle
    row: dict[str, Any] = {"case": task.case}
    row.update(task.values)
    row.update(
        {
            "scenario": scenario.name,
            "plant": scenario.plant,
            "actuation": scenario.actuation,
            "controller": scenario.controller,
            "seed": scenario.seed,
            "mass_kg": v.mass_kg,
            "inertia_x_kgm2": v.inertia_kgm2[0],
            "inertia_y_kgm2": v.inertia_kgm2[1],
            "inertia_z_kgm2": v.inertia_kgm2[2],
            "translational_drag_z": v.translational_drag[2],
            "rotational_drag_z": v.rotational_drag[2],
            "status": result.status,
            "steps": result.steps,
            "message": result.message,
        }
    )
    for metric, values in result.metrics.items():
        for key, value in values.items():
            row[f"{metric}.{key}"] = value
    row["_json"] = {**result.as_json(), "case": task.case, "params": task.values}
    row["_wall_s"] = result.wall_s
    return row


# --- running the sweep -------------------------------------------------------------------------


@dataclass
class SweepResult:
    """The outcome of a sweep: rows in case order and where the outputs went."""

    name: str
    rows: list[dict[str, Any]]
    columns: list[str]
    wall_s: float
    engine: str
    workers: int
    table: Path | None = None
    plot: Path | None = None

    @property
    def steps(self) -> int:
        return sum(int(r["steps"]) for r in self.rows)

    @property
    def failed(self) -> int:
        return sum(1 for r in self.rows if r["status"] != "ok")

    def summary(self) -> dict[str, Any]:
        wall = max(self.wall_s, 1e-9)
        return {
            "sweep": self.name,
            "cases": len(self.rows),
            "failed": self.failed,
            "engine": self.engine,
            "workers": self.workers,
            "steps": self.steps,
            "wall_s": round(self.wall_s, 3),
            "cases_per_min": round(60.0 * len(self.rows) / wall, 3),
            "steps_per_s": round(self.steps / wall, 1),
            "table": str(self.table) if self.table else None,
            "plot": str(self.plot) if self.plot else None,
        }


def run_sweep(
    sweep: Sweep,
    jobs: int | None = None,
    engine: str = "pool",
    cluster: str | None = None,
    mcap_dir: Path | None = None,
    on_row: Callable[[dict[str, Any]], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
) -> SweepResult:
    """Run every case of `sweep` and return the rows sorted by case id.

    jobs: worker processes (pool, or LocalCluster workers); default all cores. jobs=1 with the
    pool runs in this process. engine 'dask' with `cluster` None starts a LocalCluster; with an
    address it connects to that scheduler (its workers need btsmc installed). `on_row` is told of
    each finished case, in completion order (progress, JSON lines). Once `should_stop()` is true
    (a signal, btsmc/cli/signals.py) no further case starts; the rows hold the finished ones."""
    tasks = sweep.tasks
    if mcap_dir is not None:
        tasks = [
            CaseTask(**{**t.__dict__, "mcap_dir": str(Path(mcap_dir).resolve())}) for t in tasks
        ]
    jobs = jobs or os.cpu_count() or 1
    wall0 = time.perf_counter()
    if engine == "dask" or cluster is not None:
        rows, workers = _run_dask(tasks, jobs, cluster, on_row, should_stop)
        engine = "dask"
    elif engine == "pool":
        rows = _run_pool(tasks, jobs, on_row, should_stop)
        workers = min(jobs, max(1, len(tasks)))
    else:
        raise ValueError(f"unknown engine {engine!r} (expected one of: {', '.join(ENGINES)})")
    wall = time.perf_counter() - wall0
    rows.sort(key=lambda r: r["case"])
    return SweepResult(sweep.name, rows, table_columns(sweep, rows), wall, engine, workers)


def _run_pool(
    tasks: Sequence[CaseTask],
    jobs: int,
    on_row: Callable[[dict[str, Any]], None] | None,
    should_stop: Callable[[], bool] | None = None,
) -> list[dict[str, Any]]:
    rows = []
    if jobs == 1 or len(tasks) <= 1:
        for t in tasks:
            if should_stop is not None and should_stop():
                break
            rows.append(run_case(t))
            if on_row:
                on_row(rows[-1])
        return rows
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor, as_completed

    method = "forkserver" if "forkserver" in mp.get_all_start_methods() else "spawn"
    with ProcessPoolExecutor(
        max_workers=min(jobs, len(tasks)),
        mp_context=mp.get_context(method),
        initializer=_ignore_sigint,
    ) as pool:
        futures = [pool.submit(run_case, t) for t in tasks]
        try:
            for fut in as_completed(futures):
                rows.append(fut.result())
                if on_row:
                    on_row(rows[-1])
                if should_stop is not None and should_stop():
                    break  # the cases running now finish; the rest are cancelled
        finally:
            for f in futures:
                f.cancel()
    return rows


def _ignore_sigint() -> None:
    """Pool workers leave SIGINT (a Ctrl-C reaches the whole process group) to the parent."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _run_dask(
    tasks: Sequence[CaseTask],
    jobs: int,
    cluster: str | None,
    on_row: Callable[[dict[str, Any]], None] | None,
    should_stop: Callable[[], bool] | None = None,
) -> tuple[list[dict[str, Any]], int]:
    """The rows, and how many workers the cluster had."""
    from dask.distributed import Client, LocalCluster, as_completed

    local = None
    if cluster is None:
        import dask

        # the workers' statistical profiler samples the running case every 10 ms (GIL-bound):
        # off, it costs the cases about 5 % (a scheduler you start yourself: set
        # DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED=False for its workers)
        with dask.config.set({"distributed.worker.profile.enabled": False}):
            local = LocalCluster(
                n_workers=jobs, threads_per_worker=1, processes=True, dashboard_address=":0"
            )
        client = Client(local)
    else:
        client = Client(cluster)
    try:
        workers = len(client.scheduler_info()["workers"])
        futures = client.map(run_case, list(tasks), pure=False)
        rows = []
        for fut in as_completed(futures):
            rows.append(fut.result())
            if on_row:
                on_row(rows[-1])
            if should_stop is not None and should_stop():
                client.cancel(futures)
                break
        return rows, workers
    finally:
        client.close()
        if local is not None:
            local.close()


# --- outputs -----------------------------------------------------------------------------------

RESOLVED_COLUMNS = (
    "scenario",
    "plant",
    "actuation",
    "controller",
    "seed",
    "mass_kg",
    "inertia_x_kgm2",
    "inertia_y_kgm2",
    "inertia_z_kgm2",
    "translational_drag_z",
    "rotational_drag_z",
    "status",
    "steps",
    "message",
)


def table_columns(sweep: Sweep, rows: Sequence[dict[str, Any]]) -> list[str]:
    """case, the varied parameters, the resolved case, status, then every metric (`rmse.phi`,
    ...) that any row has, in the order the metrics give them (rows in case order)."""
    fixed = ["case", *sweep.keys, *(c for c in RESOLVED_COLUMNS if c not in sweep.keys)]
    metrics: dict[str, None] = {}
    for row in rows:
        for key in row:
            if key not in metrics and key not in fixed and not key.startswith("_"):
                metrics[key] = None
    return [*fixed, *metrics]


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, int | str):
        return str(value)
    return json.dumps(value, sort_keys=True, separators=(",", ":"))


def write_table(result: SweepResult, path: Path) -> Path:
    """The table as CSV: one row per case, sorted by case id; floats at full precision."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="", encoding="utf-8") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(result.columns)
        for row in result.rows:
            w.writerow([_cell(row.get(c)) for c in result.columns])
    result.table = path
    return path


def read_table(path: Path) -> list[dict[str, str]]:
    """The CSV table back as rows of strings."""
    with path.open(encoding="utf-8", newline="") as f:
        return list(csv.DictReader(f))


def plot_rmse(result: SweepResult, path: Path) -> Path | None:
    """Box plots of RMSE per channel, one box per controller (per plant/actuation when varied)."""
    ok = [r for r in result.rows if r["status"] == "ok"]
    if not ok:
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    varied = [k for k in ("plant", "actuation") if len({r[k] for r in ok}) > 1]

    def group(r: dict[str, Any]) -> str:
        return "/".join([r["controller"], *(r[k] for k in varied)])

    groups = sorted({group(r) for r in ok})
    units = {"phi": "rad", "theta": "rad", "psi": "rad", "z": "m"}
    fig, axes = plt.subplots(1, 4, figsize=(4 + 2.2 * len(groups) * 1.2, 3.6), squeeze=False)
    for ax, c in zip(axes[0], CHANNELS, strict=True):
        data = [[r[f"rmse.{c}"] for r in ok if group(r) == g] for g in groups]
        ax.boxplot(data)
        ax.set_xticks(range(1, len(groups) + 1), groups, rotation=30 if len(groups) > 3 else 0)
        ax.set_title(f"RMSE {c} [{units[c]}]")
        ax.grid(True, axis="y", alpha=0.3)
    fig.suptitle(f"{result.name}: {len(ok)} cases")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    result.plot = path
    return path


def default_out_dir(sweep: Sweep) -> Path:
    """logs/sweeps/<name>/ of the project."""
    return PROJECT_ROOT / "logs" / "sweeps" / sweep.name


def scenario_with(path: Path | str, changes: Mapping[str, Any]) -> Scenario:
    """The scenario file at `path` with scenario fields changed by dotted path (validated)."""
    path = Path(path).resolve()
    data = read_yaml(path).data
    for key, value in changes.items():
        set_path(data, key, value)
    text = yaml.safe_dump(data, sort_keys=False)
    return scenario_from_document(YamlDocument(data), str(path), path, text)
