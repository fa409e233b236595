"""One controller's Optuna study: its storage, its seeded sampler, and the trial loop that
resumes after a kill (docs/tuning.md#equal-budget-and-resuming).

- Storage: any database URL Optuna's RDBStorage takes; by default an SQLite file
  logs/tune/<name>.db of the project. Each controller's study is `<name>/<controller>`.
- Equal budget: the loop runs until the study holds `budget` COMPLETE trials, one trial at a
  time (n_jobs = 1).
- Resume: a trial left RUNNING by a process that is gone (kill -9, a crash, a power cut) is
  marked FAIL when the study opens; it is not re-enqueued: its parameters come again from the
  sampler, which is reseeded per proposal (below), so nothing is duplicated or lost and the
  COMPLETE count reaches the budget exactly.
- Refused proposals (parameters the controller refuses) are PRUNED: they fly nothing and do
  not count in the budget.
- Determinism: the sampler of each proposal is built afresh with the seed
  SeedSequence([seed, SAMPLER_STREAM, k]), k the COMPLETE and PRUNED trials before it; what it
  proposes depends only on that seed and those trials (the TPE and random samplers; CMA-ES also
  adds Optuna's trial number), so the same file gives the same study, bit for bit.
"""

from __future__ import annotations

import os
import socket
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import optuna
from optuna.samplers import BaseSampler, CmaEsSampler, RandomSampler, TPESampler
from optuna.trial import FrozenTrial, TrialState

from btsmc.errors import InputError
from btsmc.fair.tune_objective import Scored
from btsmc.fair.tune_space import Space
from btsmc.vehicle import PROJECT_ROOT

SAMPLER_STREAM = 0x7475_6E65  # "tune"
"""the seed stream of the samplers (the draws have their own, btsmc/fair/draws.py)"""

OWNER = "btsmc.owner"
"""a trial's user attribute: host:pid:start-time of the process that runs it"""
FINGERPRINT = "btsmc.fingerprint"
"""a study's user attribute: the hash of the tune file and scenarios it belongs to"""
PARAMS = "controller_params"
"""a trial's user attribute: its parameters as a scenario's `controller.params` writes them"""

optuna.logging.set_verbosity(optuna.logging.WARNING)


def default_storage(name: str) -> str:
    """sqlite:///<project>/logs/tune/<name>.db"""
    return f"sqlite:///{PROJECT_ROOT / 'logs' / 'tune' / f'{name}.db'}"


def open_storage(url: str) -> optuna.storages.RDBStorage:
    """The RDB storage at `url` (the SQLite file's directory created); InputError when it
    cannot be opened."""
    if url.startswith("sqlite:///"):
        Path(url[len("sqlite:///") :]).parent.mkdir(parents=True, exist_ok=True)
    try:
        return optuna.storages.RDBStorage(url)
    except Exception as exc:  # a bad URL, a driver not installed, a server not there
        message = f"cannot open the study storage: {type(exc).__name__}: {exc}"
        raise InputError(url, message.splitlines()[0], field="--storage") from None


def sampler_seed(seed: int, k: int) -> int:
    """The seed of the sampler that proposes the k-th COMPLETE trial."""
    return int(np.random.SeedSequence([seed, SAMPLER_STREAM, k]).generate_state(1)[0])


def make_sampler(kind: str, seed: int, k: int) -> BaseSampler:
    """The `kind` sampler (tpe | cmaes | random) for the k-th trial, seeded (`sampler_seed`)."""
    s = sampler_seed(seed, k)
    if kind == "tpe":
        return TPESampler(seed=s)
    if kind == "cmaes":
        return CmaEsSampler(seed=s, warn_independent_sampling=False)
    if kind == "random":
        return RandomSampler(seed=s)
    raise ValueError(f"unknown sampler {kind!r}")


def _start_time(pid: int) -> str | None:
    """The process's start time in clock ticks since boot (Linux /proc), None when gone or a
    zombie; '' where /proc does not exist."""
    if not Path("/proc/self/stat").exists():
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return None
        except PermissionError:
            pass
        return ""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    fields = text[text.rindex(")") + 2 :].split()
    return None if fields[0] in ("Z", "X") else fields[19]


def this_process() -> str:
    """host:pid:start-time of this process (`OWNER`)."""
    pid = os.getpid()
    return f"{socket.gethostname()}:{pid}:{_start_time(pid)}"


def owner_alive(owner: Any) -> bool | None:
    """Whether the process an OWNER names still runs: None when it ran on another host (it
    cannot be told from here)."""
    if not isinstance(owner, str) or owner.count(":") < 2:
        return False  # killed before it could say who it was
    host, pid, start = owner.rsplit(":", 2)
    if host != socket.gethostname():
        return None
    now = _start_time(int(pid))
    return now is not None and now == start


def fail_abandoned(study: optuna.Study) -> tuple[list[int], list[int]]:
    """Mark FAIL every RUNNING trial whose process is gone; (their numbers, the numbers of
    RUNNING trials of processes on other hosts, left alone)."""
    failed, elsewhere = [], []
    for t in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
        alive = owner_alive(t.user_attrs.get(OWNER))
        if alive is None:
            elsewhere.append(t.number)
        elif not alive:
            study.tell(t.number, state=TrialState.FAIL, skip_if_finished=True)
            failed.append(t.number)
    return failed, elsewhere


MAX_REFUSED_PER_TRIAL = 10
"""a study may hold at most this many refused proposals per trial of its budget"""


class Refused(Exception):
    """Parameters the controller (or a scenario) refuses: the proposal is PRUNED, flies
    nothing and does not count in the budget."""


class TooManyRefused(Exception):
    """The controller refused more proposals than `run_trials` may make (its space lies
    mostly outside the controller's conditions)."""

    def __init__(self, controller: str, refused: int, last: str) -> None:
        super().__init__(
            f"{controller} refused {refused} of the proposals (the last: {last}): keep the "
            "space inside the controller's conditions"
        )


class TrialStopped(Exception):
    """A trial stopped before all its draws flew (a signal): it is marked FAIL, not scored."""


class StudyMismatch(InputError):
    """The storage holds a study of this name made from another file."""


def open_study(
    storage: optuna.storages.RDBStorage, name: str, fingerprint: str, where: str
) -> optuna.Study:
    """The study `name` in `storage`, created if new; StudyMismatch when it was made from a
    different tune file or scenarios (`fingerprint`, everything but the budget)."""
    study = optuna.create_study(
        storage=storage, study_name=name, direction="minimize", load_if_exists=True
    )
    found = study.user_attrs.get(FINGERPRINT)
    if found is None:
        study.set_user_attr(FINGERPRINT, fingerprint)
    elif found != fingerprint:
        raise StudyMismatch(
            where,
            f"the storage already holds a study {name!r} made from a different tune file or "
            "scenarios: use another --storage, or delete that study",
            field="--storage",
        )
    return study


def complete_trials(study: optuna.Study, budget: int | None = None) -> list[FrozenTrial]:
    """The COMPLETE trials in trial order; the first `budget` of them when given."""
    done = sorted(
        study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)), key=lambda t: t.number
    )
    return done if budget is None else done[:budget]


@dataclass(frozen=True)
class TrialRecord:
    """What the loop reports of each trial it finishes: a COMPLETE one, or a proposal the
    controller refused (PRUNED, `refused` says why; value None)."""

    controller: str
    k: int
    """its place among the study's COMPLETE trials, from 0 (a refused proposal: the place
    of the trial it was proposed for)"""
    number: int
    """Optuna's trial number"""
    value: float | None
    best: float | None
    """the best value among COMPLETE trials 0..k"""
    params: Mapping[str, Any]
    """as a scenario's `controller.params` writes them"""
    lost: int
    draws: int
    refused: str | None = None


def finished_trials(study: optuna.Study) -> int:
    """COMPLETE and PRUNED (refused) trials: what seeds the next trial's sampler."""
    return len(study.get_trials(deepcopy=False, states=(TrialState.COMPLETE, TrialState.PRUNED)))


def run_trials(
    study: optuna.Study,
    space: Space,
    sampler: str,
    seed: int,
    budget: int,
    score: Callable[[dict[str, Any]], Scored],
    on_trial: Callable[[TrialRecord], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
    max_refused: int | None = None,
) -> int:
    """Run trials one at a time until `study` holds `budget` COMPLETE trials (or
    `should_stop()`); return how many this call completed. `score(params)` scores a trial's
    `controller.params` mapping (btsmc/fair/tune_objective.py), or raises Refused: the trial
    is then PRUNED and does not count, and the next proposal is tried, until the study holds
    more than `max_refused` refused ones (default MAX_REFUSED_PER_TRIAL times `budget`; then
    TooManyRefused). A trial that raises
    anything else is marked FAIL and the exception goes on (a second Ctrl-C, a bug).

    The sampler of each proposal is seeded by the number of COMPLETE and PRUNED trials before
    it (`sampler_seed`), which a FAIL trial (killed, stopped) does not change."""
    ran = 0
    done = complete_trials(study)
    best = min((t.value for t in done if t.value is not None), default=None)
    k = len(done)
    while k < budget:
        if should_stop is not None and should_stop():
            break
        study.sampler = make_sampler(sampler, seed, finished_trials(study))
        trial = study.ask({d.name: d.distribution for d in space.dimensions})
        try:
            trial.set_user_attr(OWNER, this_process())
            params = space.params(trial.params)
            trial.set_user_attr(PARAMS, params)
            scored = score(params)
            trial.set_user_attr("lost", scored.lost)
            trial.set_user_attr("draws", len(scored.scores))
            study.tell(trial, scored.value)
        except Refused as why:
            trial.set_user_attr("refused", str(why))
            study.tell(trial, state=TrialState.PRUNED)
            if on_trial is not None:
                on_trial(
                    TrialRecord(
                        space.controller, k, trial.number, None, best, params, 0, 0, str(why)
                    )
                )
            refused = len(study.get_trials(deepcopy=False, states=(TrialState.PRUNED,)))
            limit = MAX_REFUSED_PER_TRIAL * budget if max_refused is None else max_refused
            if refused > limit:
                raise TooManyRefused(space.controller, refused, str(why)) from None
            continue
        except TrialStopped:
            study.tell(trial, state=TrialState.FAIL, skip_if_finished=True)
            break
        except BaseException:
            study.tell(trial, state=TrialState.FAIL, skip_if_finished=True)
            raise
        best = scored.value if best is None else min(best, scored.value)
        ran += 1
        if on_trial is not None:
            on_trial(
                TrialRecord(
                    space.controller,
                    k,
                    trial.number,
                    scored.value,
                    best,
                    params,
                    scored.lost,
                    len(scored.scores),
                )
            )
        k += 1
    return ran
