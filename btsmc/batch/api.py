"""Run many scenarios in batches (the front door is `btsmc.simulate_many`, btsmc/many.py).

    from btsmc.batch import run_batch
    from btsmc.scenario import load_scenario
    base = load_scenario("scenarios/paper_step.yaml")
    result = run_batch([base] * 8, threads=2)
    result.results[0].metrics["rmse"]["phi"]      # as btsmc.simulate's RunResult
    result.samples[0]["x"]                         # (samples, 4): phi, theta, psi [rad], z [m]

Cases are grouped by plant, controller, time step, duration, control and log periods (and the
BTSMC network size); each group steps together in blocks of at most `block_size` cases. A case
that fails its health check (status 'failed') or leaves the flight envelope (status 'lost') is
flown again on the per-case loop, which gives the exact status, message and metrics of
`simulate`; an interrupted batch leaves its unfinished cases 'interrupted'.
"""

from __future__ import annotations

import copy
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from btsmc.batch.blocks import KEEP_FIELDS, BlockRun, run_analytic, run_mujoco
from btsmc.batch.features import unknown_features
from btsmc.batch.laws import M_COUNT
from btsmc.batch.pack import CONTROLLER_CODES, Case, group_key, metrics_of, pack
from btsmc.loop import RunResult
from btsmc.scenario import Scenario
from btsmc.vehicle import Vehicle

BLOCK_SIZE = 1024
"""the most cases stepped together (memory: about 1 MB per 1,000 analytic cases, plus 32 MB
per noise disturbance for the block's draws; see docs/batch.md)"""

BATCHED_PLANTS = ("analytic", "mujoco")
"""the plants (btsmc.registry.PLANTS names) the batch has a compiled version of"""


@dataclass
class BatchResult:
    """Per case, in the order given: `results` (btsmc.loop.RunResult, as `simulate` returns
    them; wall_s is the case's share of its block's time) and `samples` ({name: array} of the
    kept fields at the scenario's log rate: t (n,) [s], x (n, 4) = phi, theta, psi [rad], z [m],
    ref (n, 4) likewise, u (n, 4) = u1..u4). `params`: the sweep's varied values per case
    (empty dicts for run_batch). `rerun`: indices of the cases that failed in the batch and were
    flown again per case."""

    results: list[RunResult]
    samples: list[dict[str, np.ndarray]]
    wall_s: float
    params: list[dict[str, Any]] = field(default_factory=list)
    rerun: list[int] = field(default_factory=list)
    per_case: list[int] = field(default_factory=list)
    """indices of the cases the batch does not take (`supported`), flown per case"""

    @property
    def steps(self) -> int:
        """Physics steps flown, over every case."""
        return sum(r.steps for r in self.results)

    @property
    def steps_per_s(self) -> float:
        """Physics steps per second of wall time, over every case."""
        return self.steps / max(self.wall_s, 1e-9)

    def metrics(self, name: str, channel: str) -> np.ndarray:
        """One metric of every case as an array, e.g. metrics('rmse', 'phi') (NaN if absent)."""
        out = [r.metrics.get(name, {}).get(channel) for r in self.results]
        return np.array([np.nan if v is None else v for v in out], dtype=float)


def supported(scenario: Scenario) -> str | None:
    """Why the batch cannot fly `scenario`, or None when it can."""
    return unbatched_reason(scenario.plant, scenario.controller)


def unbatched_reason(plant: str, controller: str | None) -> str | None:
    """Why the batch cannot fly `plant` with `controller` (names, as a scenario gives them), or
    None when it can."""
    unknown = unknown_features()
    if unknown:
        return f"the batch does not implement {', '.join(unknown)} yet"
    if plant not in BATCHED_PLANTS:
        return f"plant {plant!r} has no batched version"
    if controller not in CONTROLLER_CODES:
        return f"controller {controller!r} has no compiled law"
    return None


def _per_case(value: Any, n: int) -> list[Any]:
    if value is None or isinstance(value, Vehicle) or not isinstance(value, Sequence):
        return [value] * n
    if len(value) != n:
        raise ValueError(f"{len(value)} values given for {n} scenarios")
    return list(value)


def make_cases(
    scenarios: Sequence[Scenario], models: Any = None, controller_vehicle: Any = None
) -> list[Case]:
    """The batch's cases: each scenario with its compiled model (default: its model file) and
    the vehicle its controller's nominal model is built from (default: the plant's own)."""
    from btsmc.vehicle import load_model, vehicle_from_model

    n = len(scenarios)
    models_of, cvs = _per_case(models, n), _per_case(controller_vehicle, n)
    loaded: dict[str, Any] = {}
    out = []
    for sc, model, cv in zip(scenarios, models_of, cvs, strict=True):
        path = str(sc.model_path)
        if model is None:
            if path not in loaded:
                loaded[path] = load_model(path)
            model = loaded[path]
        vehicle = vehicle_from_model(model, Path(path))
        out.append(Case(sc, vehicle, cv if cv is not None else vehicle, model))
    return out


def _simulate(case: Case) -> RunResult:
    """The case on the per-case loop (on a copy of its model: the MuJoCo plant edits the model
    it flies, and cases may share one)."""
    from btsmc.loop import build, run

    model = copy.copy(case.model) if case.model is not None else None
    rig = build(case.scenario, model=model, controller_vehicle=case.controller_vehicle)
    return run(rig)


def _run_block(
    cases: list[Case],
    threads: int,
    keep: bool,
    should_stop: Callable[[], bool] | None,
) -> BlockRun:
    packed = pack(cases)
    if cases[0].scenario.plant == "mujoco":
        return run_mujoco(packed, threads, keep, should_stop)
    return run_analytic(packed, keep, should_stop)


def blocks(cases: Sequence[Case], block_size: int = BLOCK_SIZE) -> list[list[int]]:
    """Indices of `cases` grouped into blocks that step together, in first-seen order."""
    groups: dict[tuple[Any, ...], list[int]] = {}
    for i, c in enumerate(cases):
        groups.setdefault(group_key(c.scenario), []).append(i)
    out = []
    for idx in groups.values():
        out.extend(idx[k : k + block_size] for k in range(0, len(idx), block_size))
    return out


def run_cases(
    cases: Sequence[Case],
    *,
    threads: int | None = None,
    keep: Sequence[str] = (),
    block_size: int = BLOCK_SIZE,
    should_stop: Callable[[], bool] | None = None,
    on_block: Callable[[list[int], list[RunResult]], None] | None = None,
) -> BatchResult:
    """Fly `cases` in blocks; `on_block(indices, results)` is told of each finished block."""
    import numba

    unknown = set(keep) - set(KEEP_FIELDS)
    if unknown:
        raise ValueError(f"keep: unknown fields {sorted(unknown)} (expected {KEEP_FIELDS})")
    threads = threads or numba.config.NUMBA_NUM_THREADS
    results: list[RunResult | None] = [None] * len(cases)
    samples: list[dict[str, np.ndarray]] = [{} for _ in cases]
    rerun: list[int] = []
    wall0 = time.perf_counter()
    per_case = [i for i, c in enumerate(cases) if supported(c.scenario) is not None]
    for i in per_case:  # what the batch does not take: the per-case loop, in order
        if should_stop is not None and should_stop():
            break
        results[i] = _simulate(cases[i])
        if on_block is not None:
            on_block([i], [results[i]])  # type: ignore[list-item]
    alone = set(per_case)
    batched = [i for i in range(len(cases)) if i not in alone]
    previous = numba.get_num_threads()
    numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
    try:
        for part in blocks([cases[i] for i in batched], block_size):
            idx = [batched[k] for k in part]
            t0 = time.perf_counter()
            block = [cases[i] for i in idx]
            run = _run_block(block, threads, bool(keep), should_stop)
            share = (time.perf_counter() - t0) / len(idx)
            done = []
            for j, i in enumerate(idx):
                c = cases[i]
                sc = c.scenario
                if run.status[j] != 0:
                    rerun.append(i)
                    res = _simulate(c)
                else:
                    finished = int(run.steps[j]) == sc.n_steps
                    res = RunResult.of(
                        sc,
                        status="ok" if finished else "interrupted",
                        steps=int(run.steps[j]),
                        wall_s=share,
                        metrics=metrics_of(
                            sc,
                            run.acc[j],
                            None if run.pos_acc is None else run.pos_acc[j],
                            run.sensing,
                            j,
                        ),
                        message="" if finished else "stopped by a signal",
                        exit_code=0 if finished else 130,
                    )
                results[i] = res
                count = int(run.acc[j, M_COUNT])
                n_kept = -(-count // sc.log_substeps) if keep else 0
                samples[i] = {k: np.array(run.kept[k][j][:n_kept]) for k in keep}
                done.append(res)
            if on_block is not None:
                on_block(idx, done)
            if run.stopped:
                break
    finally:
        numba.set_num_threads(previous)
    wall = time.perf_counter() - wall0
    kept = [i for i, r in enumerate(results) if r is not None]  # all, unless stopped early
    return BatchResult(
        [results[i] for i in kept],  # type: ignore[misc]
        [samples[i] for i in kept],
        wall,
        rerun=rerun,
        per_case=per_case,
    )


def run_batch(
    scenarios: Sequence[Scenario],
    *,
    models: Any = None,
    controller_vehicle: Vehicle | Sequence[Vehicle] | None = None,
    threads: int | None = None,
    keep: Sequence[str] = KEEP_FIELDS,
    block_size: int = BLOCK_SIZE,
    should_stop: Callable[[], bool] | None = None,
) -> BatchResult:
    """Fly `scenarios` in batches and return each case's RunResult and kept samples.

    models: one compiled MjModel for every scenario, or one per scenario (a vehicle variant,
    btsmc/variants.py), or None for each scenario's model file. controller_vehicle: the vehicle
    the controllers' nominal model is built from, one or one per scenario (default: each plant's
    own). threads: numba/MuJoCo threads (default: all cores). keep: the sampled fields to return
    (t, x, ref, u; () for metrics only, which saves memory: 104 bytes per sample per case).
    The metrics equal `btsmc.simulate`'s for the same scenario, model and controller
    vehicle (docs/batch.md says within what).
    """
    cases = make_cases(scenarios, models, controller_vehicle)
    return run_cases(
        cases, threads=threads, keep=keep, block_size=block_size, should_stop=should_stop
    )
