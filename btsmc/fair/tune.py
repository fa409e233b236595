"""`btsmc tune TUNE.yaml`: tune each listed controller with the same budget on Optuna, then
write its best parameters and a convergence figure (docs/tuning.md).

`load_tuning(path)` reads and checks everything (the file, the controllers, their spaces, the
training scenarios with the overrides and draws) before any trial runs; `run_tuning` runs the
studies, one trial at a time, round robin over the controllers (trial k of every controller
before trial k + 1 of any), so an interrupted run leaves every controller with the same number
of trials, give or take one; `write_outputs` writes `<controller>.yaml` (a scenario's
`controller.params`, as it is) and `<name>_convergence.png`.

Every trial of every controller flies the same draws (common random numbers): the plan's
`purpose` is `tune`, whose seed stream never meets a bench's (btsmc/fair/draws.py).
"""

from __future__ import annotations

import hashlib
import json
import re
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import optuna
import yaml
from optuna.trial import TrialState
from pydantic import ValidationError

from btsmc.errors import InputError
from btsmc.fair.draws import DrawPlan, Entrant, evaluate, plan_draws
from btsmc.fair.tune_objective import Scored, score_rows
from btsmc.fair.tune_space import Space, SpaceError, build_space
from btsmc.fair.tune_spec import TuneFile, read_tune_file
from btsmc.fair.tune_study import (
    MAX_REFUSED_PER_TRIAL,
    PARAMS,
    Refused,
    TooManyRefused,
    TrialRecord,
    TrialStopped,
    complete_trials,
    default_storage,
    fail_abandoned,
    open_storage,
    open_study,
    run_trials,
)


@dataclass(frozen=True)
class Tuning:
    """A tune file, checked: its plan of draws, each controller's Params class and space."""

    file: TuneFile
    plan: DrawPlan
    params: Mapping[str, Any]
    """controller -> its Params class"""
    spaces: Mapping[str, Space]
    actuations: tuple[str, ...]
    """the training scenarios' actuations (after the overrides)"""

    @property
    def name(self) -> str:
        return self.file.spec.name

    @property
    def budget(self) -> int:
        return self.file.spec.budget.trials

    @property
    def draws(self) -> int:
        """Draws per trial: every scenario times `samples`."""
        return len(self.plan.scenarios) * (self.plan.samples if self.plan.random else 1)

    def study_name(self, controller: str) -> str:
        return f"{self.name}/{controller}"

    def fingerprint(self, controller: str) -> str:
        """A hash of everything that decides `controller`'s trials but the budget: the file's
        keys (its own space only, not the other controllers'), and the scenario files' text. A
        study resumed from another file would mix two tunings; adding a controller to the file
        keeps the others' studies."""
        spec = self.file.spec.model_dump(
            mode="json", exclude={"budget", "description", "controllers", "space"}
        )
        own = self.file.spec.space.get(controller)
        texts = [p.read_text() for p in self.plan.scenarios]
        blob = json.dumps([controller, spec, own, texts], sort_keys=True, default=str).encode()
        return hashlib.sha256(blob).hexdigest()


def load_tuning(path: Path | str) -> Tuning:
    """Read and check a tune file and everything it names; InputError (one line) on bad input."""
    from btsmc.controllers import resolve_controller
    from btsmc.scenario import load_scenario

    tf = read_tune_file(path)
    spec = tf.spec
    classes = {}
    for i, name in enumerate(spec.controllers):
        try:
            classes[name] = resolve_controller(name).Params
        except (KeyError, ImportError, TypeError) as exc:
            raise tf.error(("controllers", i), str(exc).strip("'\"")) from None
    actuations = tuple(
        str(spec.overrides.get("actuation", load_scenario(p).actuation)) for p in tf.scenarios
    )
    spaces = {}
    for i, name in enumerate(spec.controllers):
        entries = spec.space.get(name)
        try:
            spaces[name] = build_space(name, classes[name], entries, actuations)
        except SpaceError as exc:
            raise tf.error(("space", name, *exc.where), exc.message) from None
        except ValueError as exc:
            raise tf.error(
                ("space", name) if entries is not None else ("controllers", i), str(exc)
            ) from None
    raw_random = tf.doc.data.get("random") or {}
    plan = DrawPlan(
        scenarios=tf.scenarios,
        overrides=dict(spec.overrides),
        random=raw_random,
        samples=spec.samples,
        seed=spec.seed,
        purpose="tune",
        source=str(tf.path),
    )
    for name in spec.controllers:  # the overrides, draws and fixed values, before any trial
        plan_draws(plan, [Entrant(name, name, dict(spaces[name].fixed))])
    return Tuning(tf, plan, classes, spaces, actuations)


def _refusal(tuning: Tuning, controller: str, params: Mapping[str, Any]) -> str | None:
    """Why the controller's Params refuse `params` under a training actuation, or None."""
    cls = tuning.params[controller]
    try:
        for actuation in sorted(set(tuning.actuations)):
            cls.model_validate(dict(params)).for_actuation(actuation)
    except ValidationError as exc:
        return exc.errors(include_url=False)[0]["msg"]
    return None


def trial_scorer(
    tuning: Tuning,
    controller: str,
    *,
    engine: str = "batch",
    cluster: str | None = None,
    jobs: int | None = None,
    should_stop: Callable[[], bool] | None = None,
) -> Callable[[dict[str, Any]], Scored]:
    """score(params) of `controller`'s trials: the tuning's draws flown with `params`, scored
    by the objective (btsmc/fair/tune_objective.py); Refused, without flying, for parameters
    the controller or a scenario refuses."""
    objective = tuning.file.spec.objective

    def score(params: dict[str, Any]) -> Scored:
        why = _refusal(tuning, controller, params)
        entrants = [Entrant(controller, controller, params)]
        if why is None:
            try:
                planned = plan_draws(tuning.plan, entrants)
            except InputError as exc:  # a scenario refuses them (the defaults passed)
                why = exc.message
        if why is not None:
            raise Refused(why)
        rows = evaluate(
            tuning.plan,
            entrants,
            engine=engine,
            cluster=cluster,
            jobs=jobs,
            should_stop=should_stop,
            planned=planned,
        )
        errors = [r for r in rows if r.status == "error"]
        if errors:
            raise RuntimeError(f"{errors[0].scenario} draw {errors[0].draw}: {errors[0].message}")
        if len(rows) != planned.total:
            raise TrialStopped  # a signal mid-trial: the trial is marked FAIL
        return score_rows(rows, objective)

    return score


@dataclass(frozen=True)
class ControllerResult:
    """One controller's study, over its first `budget` COMPLETE trials."""

    controller: str
    study: str
    trials: int
    """COMPLETE trials counted (at most the budget)"""
    best_value: float | None
    best_trial: int | None
    """the best trial's place among the COMPLETE ones, from 0"""
    best_number: int | None
    """its Optuna trial number"""
    params: Mapping[str, Any]
    lost: int
    """draws the best trial lost (of `draws`)"""
    refused: int
    """proposals the controller refused (PRUNED, not counted in the budget)"""
    curve: tuple[float, ...]
    """the best value after each COMPLETE trial"""
    values: tuple[float, ...] = ()
    """each COMPLETE trial's value"""
    fragment: Path | None = None


@dataclass
class TuneResult:
    name: str
    storage: str
    budget: int
    draws: int
    controllers: list[ControllerResult] = field(default_factory=list)
    failed_stale: dict[str, list[int]] = field(default_factory=dict)
    """controller -> trial numbers found RUNNING from a dead process, marked FAIL"""
    ran: int = 0
    """trials this run completed"""
    wall_s: float = 0.0
    figure: Path | None = None

    @property
    def complete(self) -> bool:
        return all(c.trials >= self.budget for c in self.controllers)


def shown_url(url: str) -> str:
    """A storage URL without its password."""
    try:
        from sqlalchemy.engine import make_url

        return make_url(url).render_as_string(hide_password=True)
    except Exception:  # not an SQLAlchemy URL: nothing to hide
        return url


def run_tuning(
    tuning: Tuning,
    *,
    storage: str | None = None,
    engine: str = "batch",
    cluster: str | None = None,
    jobs: int | None = None,
    on_trial: Callable[[TrialRecord], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
    notice: Callable[[str], None] | None = None,
) -> TuneResult:
    """Run every controller's study to `budget` COMPLETE trials (docs/tuning.md), round robin,
    resuming what the storage holds; the per-controller results."""
    url = storage or default_storage(tuning.name)
    rdb = open_storage(url)
    result = TuneResult(tuning.name, shown_url(url), tuning.budget, tuning.draws)
    studies = {}
    for c in tuning.file.spec.controllers:
        study = open_study(rdb, tuning.study_name(c), tuning.fingerprint(c), str(tuning.file.path))
        failed, elsewhere = fail_abandoned(study)
        if failed:
            result.failed_stale[c] = failed
            if notice is not None:
                notice(
                    f"{study.study_name}: trials {failed} were left running by a process "
                    "that is gone: marked FAIL, run again"
                )
        if elsewhere and notice is not None:
            notice(f"{study.study_name}: trials {elsewhere} are running on another host")
        studies[c] = study
    wall0 = time.perf_counter()
    spec = tuning.file.spec
    scorers = {
        c: trial_scorer(
            tuning, c, engine=engine, cluster=cluster, jobs=jobs, should_stop=should_stop
        )
        for c in spec.controllers
    }
    for target in range(1, tuning.budget + 1):
        for c in spec.controllers:
            if should_stop is not None and should_stop():
                break
            try:
                result.ran += run_trials(
                    studies[c],
                    tuning.spaces[c],
                    spec.sampler,
                    spec.seed,
                    target,
                    scorers[c],
                    on_trial,
                    should_stop,
                    max_refused=MAX_REFUSED_PER_TRIAL * tuning.budget,
                )
            except TooManyRefused as exc:
                raise tuning.file.error(("space", c), str(exc)) from None
    result.wall_s = time.perf_counter() - wall0
    result.controllers = [controller_result(studies[c], c, tuning.budget) for c in spec.controllers]
    return result


def controller_result(study: optuna.Study, controller: str, budget: int) -> ControllerResult:
    """The study's best trial among its first `budget` COMPLETE ones, and its curve."""
    trials = complete_trials(study, budget)
    refused = len(study.get_trials(deepcopy=False, states=(TrialState.PRUNED,)))
    curve, best = [], None
    for k, t in enumerate(trials):
        if best is None or t.value < trials[best].value:  # type: ignore[operator]
            best = k
        curve.append(float(trials[best].value))  # type: ignore[arg-type]
    if best is None:
        return ControllerResult(
            controller, study.study_name, 0, None, None, None, {}, 0, refused, ()
        )
    b = trials[best]
    return ControllerResult(
        controller,
        study.study_name,
        len(trials),
        float(b.value),  # type: ignore[arg-type]
        best,
        b.number,
        dict(b.user_attrs.get(PARAMS) or {}),
        int(b.user_attrs.get("lost", 0)),
        refused,
        tuple(curve),
        tuple(float(t.value) for t in trials),  # type: ignore[arg-type]
    )


def default_out_dir(tune_path: Path) -> Path:
    """<the tune file's directory>/tuned/ (benchmarks/fair/tuned/ for the bundled file)."""
    return Path(tune_path).resolve().parent / "tuned"


def fragment_name(controller: str) -> str:
    """`<controller>.yaml`, a user type's `pkg.mod:Class` with `:` and `/` as `_`."""
    return re.sub(r"[^A-Za-z0-9_.-]", "_", controller) + ".yaml"


def write_fragment(tuning: Tuning, result: TuneResult, c: ControllerResult, out: Path) -> Path:
    """`<controller>.yaml`: the best parameters, a mapping a scenario's `controller.params`
    takes as it is, under comments that say where it comes from."""
    spec = tuning.file.spec
    o = spec.objective
    weights = " ".join(f"{k}={v:g}" for k, v in o.weights.items())
    lines = [
        f"# btsmc tune {spec.name}: the best {c.controller} parameters of {c.trials} COMPLETE "
        f"trials (budget {tuning.budget}), trial {c.best_trial} (Optuna number {c.best_number})",
        f"# objective {c.best_value!r}: {o.aggregate} over {result.draws} draws of "
        f"{o.metric} weighted {weights}; {c.lost} of {result.draws} draws lost or failed",
        f"# study {c.study} in {result.storage}; sampler {spec.sampler}, seed {spec.seed}",
        f"# {c.refused} proposals the controller refused were not flown and not counted",
        "# a scenario's controller.params takes this mapping as it is (docs/tuning.md)",
    ]
    path = out / fragment_name(c.controller)
    out.mkdir(parents=True, exist_ok=True)
    body = yaml.safe_dump(dict(c.params), sort_keys=False, default_flow_style=False)
    path.write_text("\n".join(lines) + "\n" + (body if c.params else "{}\n"))
    return path


def convergence_figure(result: TuneResult, objective_label: str, path: Path) -> Path:
    """The best objective against the COMPLETE trial, one line per controller, with each
    trial's own value as a faint dot (PNG)."""
    from matplotlib.ticker import MaxNLocator

    from btsmc.figures import plt, save

    fig, ax = plt.subplots(figsize=(7.0, 4.2))
    values = [v for c in result.controllers for v in (*c.curve, *c.values)]
    for c in result.controllers:
        if not c.curve:
            continue
        x = range(1, len(c.curve) + 1)
        (line,) = ax.plot(x, c.curve, drawstyle="steps-post", marker=".", label=c.controller)
        ax.plot(x, c.values, linestyle="none", marker="o", alpha=0.25, color=line.get_color())
    if values and min(values) > 0.0:
        ax.set_yscale("log")
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel("COMPLETE trial")
    ax.set_ylabel(f"best objective ({objective_label})")
    ax.set_title(f"{result.name}: best objective against trial (dots: each trial)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    return save(fig, path)


def write_outputs(tuning: Tuning, result: TuneResult, out: Path) -> TuneResult:
    """Every controller's fragment and the convergence figure under `out`."""
    o = tuning.file.spec.objective
    result.controllers = [
        c if not c.trials else _with_fragment(c, write_fragment(tuning, result, c, out))
        for c in result.controllers
    ]
    result.figure = convergence_figure(
        result, f"{o.aggregate} of weighted {o.metric}", out / f"{tuning.name}_convergence.png"
    )
    return result


def _with_fragment(c: ControllerResult, path: Path) -> ControllerResult:
    from dataclasses import replace

    return replace(c, fragment=path)
