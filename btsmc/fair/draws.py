"""The shared evaluator of `btsmc bench` and `btsmc tune`: controllers over Monte Carlo draws.

`evaluate(plan, entrants)` flies every entrant (a controller type and its parameters) on every
scenario of the plan, over the same `plan.samples` draws of `plan.random`, and returns one
`DrawRow` per scenario x entrant x draw. It is a sweep built in memory (btsmc/sweep/: one sweep
spec per scenario and entrant, with the entrant in its `overrides`), run on the sweep's engines
(the compiled batch by default, the pool, Dask), so nothing here is a second runner.

- **Common random numbers.** Draw i of a scenario is the same vehicle, disturbance scale and
  seed for every entrant: the sweeps of one plan share their spec's `random` and `seed`, and a
  sweep's draw i comes from (seed, i) alone (btsmc/sweep/cases.py).
- **Seed streams.** The sweep seed and every scenario `seed` a case flies are taken from the
  plan's `purpose` as well as its numbers, so that the draws a controller is tuned on and the
  draws it is judged on never share a seed: a value s (the plan's `seed`, or a case's scenario
  seed, drawn by `random.seed` or written in the scenario) becomes `stream_seed(s, purpose)`,
  2 s (`tune`) or 2 s + 1 (`bench`), modulo 2^63: tune's seeds are even, bench's odd
  (docs/fair.md#seed-streams).
- The rows are in a fixed order (scenario, entrant, draw), whatever the engine and the number of
  threads, and hold no wall times: the same plan gives the same rows, bit for bit.
"""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from pydantic import ValidationError

from btsmc.errors import InputError
from btsmc.yaml_source import YamlDocument

Purpose = Literal["tune", "bench"]
PURPOSES: tuple[Purpose, ...] = ("tune", "bench")
SEED_MODULUS = 2**63
"""scenario and sweep seeds run from 0 to 2^63 - 1 (docs/scenarios.md)"""
STATUSES = ("ok", "lost", "failed", "error")
"""a draw's status: `ok`; `lost` (left the flight envelope) and `failed` (a numeric fault) are
the run's own (btsmc/loop.py); `error` is a bug in btsmc or in a user's controller (exit 1)"""


@dataclass(frozen=True)
class DrawPlan:
    """What to fly: scenarios, the changes made to each, the draws and the seed stream."""

    scenarios: tuple[Path, ...]
    """resolved scenario files"""
    overrides: Mapping[str, Any]
    """dotted scenario keys -> value, applied to every scenario (a sweep file's `overrides`)"""
    random: Mapping[str, Any]
    """a sweep file's `random:` mapping, as written"""
    samples: int
    """draws per scenario"""
    seed: int
    """the file's seed"""
    purpose: Purpose
    """selects a seed stream: tune's and bench's draws never share a seed"""
    source: str = ""
    """the file the plan comes from, named by bad-input messages (default: the first scenario)"""


@dataclass(frozen=True)
class Entrant:
    """One contender: a label, a registered controller type and its parameters."""

    name: str
    """the label in tables ("pid", or "btsmc-tuned")"""
    controller: str
    """a registered controller type (docs/controllers.md)"""
    params: Mapping[str, Any]
    """a scenario's controller.params, as written (may be {}: the defaults, and under `rotors`
    actuation the `rotors` tuning, docs/btsmc.md#parameters)"""


@dataclass(frozen=True)
class DrawRow:
    """One scenario x entrant x draw: its status and the run's metrics."""

    scenario: str
    """the scenario file's stem (`paper_step`)"""
    entrant: str
    draw: int
    status: str
    """ok | lost | failed | error (`STATUSES`)"""
    metrics: Mapping[str, Mapping[str, float]]
    """the run's metrics, as `btsmc run --json` (docs/metrics.md); {} for an `error` row"""
    values: Mapping[str, Any]
    """the draw's random values (CRN: equal across entrants), `seed` as flown"""
    seed: int = 0
    """the scenario seed the draw flew (`stream_seed` of its value)"""
    steps: int = 0
    """physics steps flown"""
    message: str = ""
    """why the draw did not end ok (the run's one line), else empty"""
    controller: str = ""
    """the entrant's controller type"""


def stream_seed(value: int, purpose: Purpose) -> int:
    """`value` moved into the seed stream of `purpose`: 2 value (tune) or 2 value + 1 (bench),
    modulo 2^63 (an even modulus keeps the parity), so the two streams never meet."""
    return (2 * int(value) + PURPOSES.index(purpose)) % SEED_MODULUS


def scenario_label(path: Path) -> str:
    """How rows and tables name a scenario file: its stem."""
    return Path(path).stem


@dataclass
class PlannedDraws:
    """A plan's sweep, built and validated, with each case's place in the plan."""

    sweep: Any
    """a btsmc.sweep.Sweep holding every case of the plan"""
    places: list[tuple[str, Entrant, int]] = field(default_factory=list)
    """case id -> (scenario label, entrant, draw)"""

    @property
    def total(self) -> int:
        return len(self.places)


def _spec_mapping(plan: DrawPlan, scenario: Path, entrant: Entrant, index: int) -> dict[str, Any]:
    overrides = {
        **dict(plan.overrides),
        "controller.type": entrant.controller,
        "controller.params": dict(entrant.params),
    }
    return {
        "version": 1,
        "name": f"{plan.purpose}-{index:03d}",
        "base": str(scenario),
        "overrides": overrides,
        "random": dict(plan.random),
        "samples": plan.samples,
        "seed": stream_seed(plan.seed, plan.purpose),
    }


def check_entrants(entrants: Sequence[Entrant], source: str) -> None:
    """Entrants with unique names, a controller that resolves and only parameters it has;
    InputError (one line) otherwise. The values are checked when the cases load."""
    from btsmc.sweep.spec import controller_param_fields

    if not entrants:
        raise InputError(source, "no controller to evaluate", field="controllers")
    seen: set[str] = set()
    for e in entrants:
        where = f"controllers.{e.name}"
        if e.name in seen:
            raise InputError(source, f"the name {e.name!r} is used twice", field=where)
        seen.add(e.name)
        fields = controller_param_fields(e.controller)
        if fields is None:
            raise InputError(source, f"unknown controller type {e.controller!r}", field=where)
        unknown = sorted(set(e.params) - set(fields))
        if unknown:
            raise InputError(
                source,
                f"{e.controller} has no parameter {unknown[0]!r} "
                f"(expected one of: {', '.join(sorted(fields))})",
                field=f"{where}.params.{unknown[0]}",
            )
        _check_params(e, source, where)


def _check_params(entrant: Entrant, source: str, where: str) -> None:
    """The entrant's parameters through its controller's own validation (docs/controllers.md)."""
    from btsmc.controllers import resolve_controller
    from btsmc.scenario import describe_error

    params = dict(entrant.params)
    try:
        resolve_controller(entrant.controller).Params.model_validate(params)
    except ValidationError as exc:
        path, message = describe_error(exc.errors(include_url=False)[0], params)
        field_ = ".".join(str(p) for p in [where, "params", *path])
        raise InputError(source, message, field=field_) from None


def plan_draws(plan: DrawPlan, entrants: Sequence[Entrant]) -> PlannedDraws:
    """Every case of the plan as one sweep, validated; InputError (exit 2) on bad input.

    Cases are numbered scenario by scenario, entrant by entrant, draws inside; each case's
    scenario seed is moved into the plan's seed stream (`stream_seed`)."""
    from btsmc.scenario import dotted
    from btsmc.sweep.cases import CaseTask, Sweep, sweep_of
    from btsmc.sweep.spec import SweepSpec, model_error

    source = plan.source or (str(plan.scenarios[0]) if plan.scenarios else "")
    if plan.purpose not in PURPOSES:
        raise InputError(source, f"unknown purpose {plan.purpose!r}", field="purpose")
    if not plan.scenarios:
        raise InputError(source, "no scenario to fly", field="scenarios")
    check_entrants(entrants, source)
    labels = [scenario_label(p) for p in plan.scenarios]
    if len(set(labels)) != len(labels):
        raise InputError(source, "two scenario files with the same name", field="scenarios")
    tasks: list[CaseTask] = []
    places: list[tuple[str, Entrant, int]] = []
    first = None
    for s_index, path in enumerate(plan.scenarios):
        path = Path(path).resolve()
        if not path.is_file():
            raise InputError(source, f"scenario {str(path)!r} does not exist", field="scenarios")
        for e_index, entrant in enumerate(entrants):
            mapping = _spec_mapping(plan, path, entrant, s_index * len(entrants) + e_index)
            try:
                spec = SweepSpec.model_validate(mapping)
            except ValidationError as exc:
                where, message = model_error(exc, mapping)
                raise InputError(source, message, field=dotted(where)) from None
            try:
                sub = sweep_of(spec, YamlDocument(mapping), Path(source))
            except InputError as exc:
                raise _entrant_error(exc, source, entrant) from None
            first = first or sub
            for draw, task in enumerate(sub.tasks):
                seed = stream_seed(int(task.scenario_data.get("seed", 0)), plan.purpose)
                data = {**task.scenario_data, "seed": seed}
                data["name"] = safe_case_name(f"{labels[s_index]}-{entrant.name}-{draw:05d}")
                values = {**task.values, "seed": seed} if "seed" in task.values else task.values
                case = len(tasks)
                tasks.append(
                    dataclasses.replace(
                        task,
                        case=case,
                        label=f"{source}: {labels[s_index]}, {entrant.name}, draw {draw}",
                        scenario_data=data,
                        values=values,
                    )
                )
                places.append((labels[s_index], entrant, draw))
    assert first is not None
    sweep = Sweep(first.spec, Path(source), first.base_path, first.base, first.keys, tasks)
    return PlannedDraws(sweep, places)


def safe_case_name(text: str) -> str:
    """`text` as a scenario name: letters, digits, `-` and `_`, at most 100 characters."""
    return re.sub(r"[^A-Za-z0-9_-]", "_", text)[-100:]


def _entrant_error(exc: InputError, source: str, entrant: Entrant) -> InputError:
    """A case's problem, placed on the entrant when its controller or parameters caused it
    (they travel in the built sweep's `overrides.controller...`)."""
    where = exc.field
    if where.startswith("overrides.controller"):
        where = f"controllers.{entrant.name}"
    message = exc.message.removeprefix(f"{source}:").strip()
    return InputError(source, message, exc.line, where)


def evaluate(
    plan: DrawPlan,
    entrants: Sequence[Entrant],
    *,
    engine: str = "batch",
    cluster: str | None = None,
    progress: Callable[[int, int], None] | None = None,
    jobs: int | None = None,
    should_stop: Callable[[], bool] | None = None,
    notice: Callable[[str], None] | None = None,
    planned: PlannedDraws | None = None,
) -> list[DrawRow]:
    """Fly every entrant on every scenario of `plan` over its draws; one row per scenario x
    entrant x draw, in that order (see the module docstring).

    engine: a sweep engine (`batch`, `pool`, `dask`; docs/sweeps.md); cluster: a Dask
    scheduler's address; jobs: threads or workers (default all cores). `progress(done, total)`
    is told as draws finish. Once `should_stop()` is true no further draw starts and the rows
    hold the finished ones. `planned`: the plan's `plan_draws`, when the caller has it already.
    InputError on bad input, before anything flies."""
    from btsmc.sweep.run import run_sweep

    planned = planned or plan_draws(plan, entrants)
    total = planned.total
    done = [0]

    def on_row(row: dict[str, Any]) -> None:
        done[0] += 1
        if progress is not None:
            progress(done[0], total)

    kwargs: dict[str, Any] = {"notice": notice} if notice is not None else {}
    result = run_sweep(planned.sweep, jobs, engine, cluster, None, on_row, should_stop, **kwargs)
    return [draw_row(planned, row) for row in result.rows]


def draw_row(planned: PlannedDraws, row: Mapping[str, Any]) -> DrawRow:
    """The DrawRow of a sweep row (btsmc/sweep/worker.py's `case_row` or `error_row`)."""
    scenario, entrant, draw = planned.places[row["case"]]
    task = planned.sweep.tasks[row["case"]]
    payload = row.get("_json") or {}
    return DrawRow(
        scenario=scenario,
        entrant=entrant.name,
        draw=draw,
        status=str(row["status"]),
        metrics=payload.get("metrics") or {},
        values=dict(task.values),
        seed=int(task.scenario_data["seed"]),
        steps=int(row.get("steps") or 0),
        message=str(row.get("message") or ""),
        controller=entrant.controller,
    )
