"""How a sweep's cases run: engines by name, one protocol.

An engine is built with `factory(jobs=..., cluster=..., notice=...)` and has

    name: str                      # as registered
    workers: int                   # how many ran cases (known once `run` has returned)
    retried: dict[int, int]        # case id -> times its worker died running it (run again)
    dashboard: str | None          # an address a user can open to watch the run, or None
    def run(self, tasks, on_result, should_stop) -> None

`run` calls `on_result(row)` (a row as `btsmc.sweep.worker.case_row` builds it, the same for
every engine, so that every engine gives the same table) once for every case it finishes, in
completion order, as soon as it finishes (the sweep writes it to its results file at once), and
starts no further case once `should_stop()` is true. It must not lose a case: a case whose
worker dies runs again, and one that cannot be run ends as an `error` row (`error_row`).

`pool` (a local process pool) and `dask` (Dask distributed) are built in; `batch` (the
compiled batches, btsmc/sweep/batch_engine.py) is imported on first use, as it loads numba.
An engine elsewhere registers itself with `@register_engine("name")` in a module named in `PLUGINS`, which is
imported the first time the name is asked for, so that `btsmc sweep --engine NAME` finds it.
"""

from __future__ import annotations

import importlib
import importlib.util
import logging
import os
from collections.abc import Callable, Sequence
from typing import Any, Protocol

from btsmc.errors import InputError
from btsmc.registry import Registry, UnknownName
from btsmc.sweep.cases import CaseTask
from btsmc.sweep.pool import MAX_ATTEMPTS, run_pool
from btsmc.sweep.worker import error_row, run_case

OnResult = Callable[[dict[str, Any]], None]
ShouldStop = Callable[[], bool]
Notice = Callable[[str], None]


class Engine(Protocol):
    """What `run_sweep` needs of an engine (see the module docstring)."""

    name: str
    workers: int
    retried: dict[int, int]
    dashboard: str | None

    def run(self, tasks: Sequence[CaseTask], on_result: OnResult, should_stop: ShouldStop) -> None:
        """Run every task, reporting each finished case's row at once."""


EngineFactory = Callable[..., Engine]
ENGINES: Registry[EngineFactory] = Registry("engine")
PLUGINS = {"batch": "btsmc.sweep.batch_engine"}
"""engine name -> the module that registers it (imported on first use)"""


def register_engine(name: str) -> Callable[[EngineFactory], EngineFactory]:
    """Class decorator: make an engine available to `get_engine` and `--engine` by name."""

    return ENGINES.add(name)


def engine_names() -> tuple[str, ...]:
    """Every engine that can be asked for here: the registered ones, then installed plugins."""
    extra = (n for n, mod in PLUGINS.items() if n not in ENGINES and _installed(mod))
    return (*ENGINES, *extra)


def _installed(module: str) -> bool:
    try:
        return importlib.util.find_spec(module) is not None
    except ModuleNotFoundError:
        return False


def get_engine(name: str) -> EngineFactory:
    """The factory of the engine called `name`; KeyError naming the choices if there is none."""
    if name not in ENGINES and name in PLUGINS and _installed(PLUGINS[name]):
        importlib.import_module(PLUGINS[name])
    if name not in ENGINES:
        raise UnknownName("engine", name, engine_names())
    return ENGINES.get(name)


def _quiet(message: str) -> None:
    pass


@register_engine("pool")
class PoolEngine:
    """A local process pool of `jobs` workers (all cores by default); jobs=1, or a single
    case, runs in this process."""

    name = "pool"

    def __init__(
        self, *, jobs: int | None = None, cluster: str | None = None, notice: Notice = _quiet
    ) -> None:
        if cluster is not None:
            raise ValueError("the pool engine runs on this machine; --cluster needs --engine dask")
        self.jobs = jobs or os.cpu_count() or 1
        self.notice = notice
        self.workers = 0
        self.retried: dict[int, int] = {}
        self.dashboard: str | None = None

    def run(self, tasks: Sequence[CaseTask], on_result: OnResult, should_stop: ShouldStop) -> None:
        self.workers = min(self.jobs, max(1, len(tasks)))
        if self.jobs == 1 or len(tasks) <= 1:
            for t in tasks:
                if should_stop():
                    break
                on_result(run_case(t))
            return
        self.retried = run_pool(tasks, self.jobs, on_result, should_stop, self.notice)


@register_engine("dask")
class DaskEngine:
    """Dask distributed: a LocalCluster of `jobs` worker processes on this machine, bound to
    127.0.0.1 (scheduler, workers and dashboard), or an existing scheduler at `cluster`.

    A worker that dies is restarted by its nanny and the scheduler runs its cases again; a case
    whose worker dies `MAX_ATTEMPTS` times (`distributed.scheduler.allowed-failures` set to
    MAX_ATTEMPTS - 1 for the local cluster; a scheduler you start has its own setting) fails
    with `KilledWorker` and becomes an `error` row."""

    name = "dask"

    def __init__(
        self, *, jobs: int | None = None, cluster: str | None = None, notice: Notice = _quiet
    ) -> None:
        self.jobs = jobs or os.cpu_count() or 1
        self.cluster = cluster
        self.notice = notice
        self.workers = 0
        self.retried: dict[int, int] = {}
        self.dashboard: str | None = None

    def start(self) -> tuple[Any, Any]:
        """Connect: the client, and the local cluster it runs on (None for an existing
        scheduler); the caller closes both (the batch engine's Dask path uses it too)."""
        import dask
        from dask.distributed import Client, LocalCluster

        if self.cluster is not None:
            try:
                return Client(self.cluster), None
            except (OSError, TypeError, ValueError) as exc:  # unreachable, refused, TLS unset
                message = f"cannot connect to the Dask scheduler: {type(exc).__name__}: {exc}"
                raise InputError(self.cluster, message.splitlines()[0], field="--cluster") from None
        # the workers' statistical profiler samples the running case every 10 ms (GIL-bound):
        # off, it costs the cases about 5 % (a scheduler you start yourself: set
        # DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED=False for its workers)
        settings = {
            "distributed.worker.profile.enabled": False,
            "distributed.scheduler.allowed-failures": MAX_ATTEMPTS - 1,
            "distributed.worker.preload": ["btsmc.sweep.dask_worker"],  # Ctrl-C: the parent's
        }
        with dask.config.set(settings):
            local = LocalCluster(
                n_workers=self.jobs,
                threads_per_worker=1,
                processes=True,
                host="127.0.0.1",
                dashboard_address="127.0.0.1:0",
                worker_dashboard_address=None,
                silence_logs=logging.CRITICAL,
            )
        if _has_dashboard(local):
            self.dashboard = local.dashboard_link
            self.notice(f"dask dashboard: {self.dashboard}")
        return Client(local), local

    def run(self, tasks: Sequence[CaseTask], on_result: OnResult, should_stop: ShouldStop) -> None:
        from dask.distributed import as_completed

        client, local = self.start()
        try:
            self.workers = len(client.scheduler_info()["workers"])
            futures = client.map(run_case, list(tasks), pure=False)
            task_of = {f.key: t for f, t in zip(futures, tasks, strict=True)}
            for fut in as_completed(futures):
                try:
                    row = fut.result()
                except Exception as exc:  # KilledWorker: its workers died running it
                    row = error_row(task_of[fut.key], dask_failure(exc))
                on_result(row)
                if should_stop():
                    client.cancel(futures)
                    break
            self.retried = suspicious(client, task_of)
            for case, n in sorted(self.retried.items()):
                self.notice(f"case {case}: was on a dask worker that died ({n}x); it ran again")
        finally:
            client.close()
            if local is not None:
                local.close()


def _has_dashboard(local: Any) -> bool:
    try:
        return bool(local.scheduler.services.get("dashboard"))
    except AttributeError:
        return False


def dask_failure(exc: BaseException) -> str:
    """The error row's message for a Dask task that raised (KilledWorker: its workers died)."""
    name = type(exc).__name__
    if name == "KilledWorker":
        return f"worker process died {MAX_ATTEMPTS} times (KilledWorker)"
    return f"{name}: {exc}".splitlines()[0]


def suspicious(client: Any, task_of: dict[Any, CaseTask]) -> dict[int, int]:
    """case id -> how many workers died running it, as the scheduler counted them."""

    def count(dask_scheduler: Any, keys: list[Any]) -> dict[Any, int]:
        out = {}
        for k in keys:
            ts = dask_scheduler.tasks.get(k)
            if ts is not None and ts.suspicious:
                out[k] = ts.suspicious
        return out

    try:
        counts = client.run_on_scheduler(count, keys=list(task_of))
    except Exception:  # a scheduler that will not run it: nothing known
        return {}
    return {task_of[k].case: int(n) for k, n in counts.items()}
