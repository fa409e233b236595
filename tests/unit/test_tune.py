"""`btsmc tune` in process (btsmc/fair/tune*.py): the tune file and its space checked by each
controller's own Params, the objective, the same seeds giving the same study bit for bit, the
best parameters as a fragment a scenario takes as it is. Real Optuna on real SQLite files, real
scenario files, short runs on the analytic plant."""

from __future__ import annotations

import math
import textwrap
from pathlib import Path

import optuna
import pytest
import yaml
from optuna.distributions import FloatDistribution, IntDistribution
from optuna.trial import TrialState

from btsmc.controllers.btsmc import BTSMCParams
from btsmc.controllers.pid import PIDParams
from btsmc.errors import InputError
from btsmc.fair.tune import load_tuning, run_tuning, write_outputs
from btsmc.fair.tune_objective import aggregate, draw_score
from btsmc.fair.tune_space import Space, build_space, default_space
from btsmc.fair.tune_spec import Objective
from btsmc.fair.tune_study import complete_trials, fail_abandoned, owner_alive, this_process
from btsmc.scenario import load_scenario
from tests.helpers import SCENARIOS

TUNE = """\
version: 1
name: {name}
controllers: {controllers}
scenarios: [{scenario}]
overrides: {{plant: analytic, actuation: ideal, duration: 0.2, timestep: 0.001}}
random:
  vehicle.mass_scale: {{distribution: uniform, low: 0.9, high: 1.1}}
  seed: {{distribution: integers, low: 0, high: 1000}}
samples: 2
budget: {{trials: {trials}}}
sampler: {sampler}
seed: 5
"""


def write_tune(tmp: Path, extra: str = "", **kw: object) -> Path:
    values = dict(
        name="t",
        controllers="[pid, smc]",
        scenario=SCENARIOS / "paper_step.yaml",
        trials=3,
        sampler="tpe",
    )
    values.update(kw)
    path = tmp / f"{values['name']}.yaml"
    path.write_text(TUNE.format(**values) + textwrap.dedent(extra))
    return path


def studies(url: str, name: str, controllers: tuple[str, ...]) -> dict[str, list]:
    out = {}
    for c in controllers:
        study = optuna.load_study(study_name=f"{name}/{c}", storage=url)
        out[c] = [(t.state, t.params, t.value, t.user_attrs["lost"]) for t in study.trials]
    return out


# --- the space -----------------------------------------------------------------------------------


def test_the_default_space_is_each_fields_own_range_around_its_default():
    pid = default_space("pid", PIDParams, ["ideal"])
    assert [d.name for d in pid.dimensions] == ["kp", "ki", "kd"]
    kp = pid.dimensions[0].distribution
    assert kp == FloatDistribution(19.2, 1920.0, log=True)  # 192 / 10 .. 192 * 10
    space = {
        d.name: d.distribution for d in default_space("btsmc", BTSMCParams, ["ideal"]).dimensions
    }
    assert space["beta"].high == 0.5  # the field's own bound (0 < beta <= 1/2), not 5.0
    assert 0.0 < space["barrier_guard"].high < 1.0  # 0 < guard < 1
    assert isinstance(space["rbf_nodes"], IntDistribution)
    assert "eta" not in space and "switching" not in space  # no numeric default: not tuned
    # both actuations' defaults: BTSMC's `rotors` tuning has k = 10, the paper's 100
    both = {
        d.name: d.distribution
        for d in default_space("btsmc", BTSMCParams, ["ideal", "rotors"]).dimensions
    }
    assert both["k"].low == pytest.approx(1.0) and both["k"].high == pytest.approx(1000.0)


@pytest.mark.parametrize(
    ("extra", "field", "words"),
    [
        (
            "space: {pid: {kp: {low: -1.0, high: 10.0}}}",
            "space.pid.kp.low",
            "greater than or equal to 0",
        ),
        (
            "space: {btsmc: {beta: {low: 0.1, high: 0.8}}}",
            "space.btsmc.beta.high",
            "less than or equal to 0.5",
        ),
        ("space: {smc: {c: {low: 0.0, high: 10.0}}}", "space.smc.c.low", "greater than 0"),
        ("space: {pid: {kq: {low: 1.0, high: 10.0}}}", "space.pid.kq", "unknown parameter 'kq'"),
        ("space: {pid: {kp.w: {low: 1.0, high: 10.0}}}", "space.pid.kp.w", "unknown channel 'w'"),
        ("space: {pid: {kp: {low: 5.0, high: 1.0}}}", "space.pid.kp", "must be greater than low"),
        (
            "space: {btsmc: {switching: {low: 1.0, high: 2.0}}}",
            "space.btsmc.switching",
            "tune it with choices",
        ),
        (
            "space: {btsmc: {switching: {choices: [sign, bang]}}}",
            "space.btsmc.switching.choices[1]",
            "refused",
        ),
        ("space: {pid: {kp: 100.0}}", "space.pid", "no tunable parameter"),
        ("space: {lqr: {k: 1.0}}", "space.lqr", "not one of this file's controllers"),
    ],
)
def test_a_space_the_controller_refuses_is_one_line_of_bad_input(tmp_path, extra, field, words):
    path = write_tune(tmp_path, extra + "\n", controllers="[pid, smc, btsmc]")
    with pytest.raises(InputError) as caught:
        load_tuning(path)
    text = str(caught.value)
    assert "\n" not in text and text.startswith(f"{path}:")
    assert f": {field}: " in text and words in text, text


def test_an_unknown_sampler_and_a_controller_with_nothing_to_tune_are_bad_input(
    tmp_path, monkeypatch
):
    path = write_tune(tmp_path, sampler="anneal")
    with pytest.raises(
        InputError,
        match=r":11: sampler: 'anneal' is not one of: 'tpe', 'cmaes' or 'random'",
    ):
        load_tuning(path)
    (tmp_path / "untunable.py").write_text(
        textwrap.dedent(
            """\
            from typing import Literal
            from btsmc.controllers.params import ControllerParams
            from btsmc.controllers.pid import PIDController

            class ModeParams(ControllerParams):
                mode: Literal["a", "b"] = "a"

            class ModeOnly(PIDController):
                name = "mode-only"
                Params = ModeParams
            """
        )
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    path = write_tune(tmp_path, controllers="[pid, 'untunable:ModeOnly']")
    with pytest.raises(
        InputError, match=r":3: controllers\[1\]: untunable:ModeOnly has no tunable parameter"
    ):
        load_tuning(path)


def test_a_channel_entry_refines_the_whole_field():
    space = build_space(
        "btsmc",
        BTSMCParams,
        {"k": {"low": 1.0, "high": 10.0}, "k.z": {"low": 1.0, "high": 10.0}, "switching": "tanh"},
        ["ideal"],
    )
    assert isinstance(space, Space) and [d.name for d in space.dimensions] == ["k", "k.z"]
    params = space.params({"k": 2.0, "k.z": 3.0})
    assert params == {"switching": "tanh", "k": {"phi": 2.0, "theta": 2.0, "psi": 2.0, "z": 3.0}}
    assert BTSMCParams.model_validate(params).k.as_tuple() == (2.0, 2.0, 2.0, 3.0)


# --- the objective --------------------------------------------------------------------------------


def test_the_objective_weights_channels_and_scores_a_lost_draw_with_the_penalty():
    o = Objective(weights={"phi": 2.0, "z": 1.0}, lost_penalty=10.0)
    metrics = {"rmse": {"phi": 0.5, "theta": 9.0, "psi": 9.0, "z": 0.25}}
    assert draw_score("ok", metrics, o) == 2.0 * 0.5 + 0.25  # theta, psi not weighted
    assert draw_score("lost", metrics, o) == 3.0 * 10.0  # in place of each weighted RMSE
    assert draw_score("ok", {"rmse": {"phi": math.nan, "z": 0.25}}, o) == 20.0 + 0.25
    scores = [1.0, 2.0, 3.0, 10.0]
    assert aggregate(scores, o) == 4.0
    assert aggregate(scores, Objective(aggregate="max")) == 10.0
    assert aggregate(scores, Objective(aggregate="cvar", cvar_alpha=0.5)) == 6.5  # worst 2 of 4
    assert aggregate(scores, Objective(aggregate="cvar", cvar_alpha=0.1)) == 10.0  # ceil(0.4)


# --- the study ------------------------------------------------------------------------------------


@pytest.mark.slow
def test_the_same_seeds_give_the_same_study_bit_for_bit_and_a_fragment_a_scenario_takes(tmp_path):
    path = write_tune(tmp_path)
    tuning = load_tuning(path)
    found = []
    for run in ("a", "b"):
        url = f"sqlite:///{tmp_path / run}.db"
        result = run_tuning(tuning, storage=url, engine="batch", jobs=1)
        assert result.ran == 6 and result.complete
        found.append(studies(url, "t", ("pid", "smc")))
        write_outputs(tuning, result, tmp_path / run)
    assert found[0] == found[1]
    for c in ("pid", "smc"):
        trials = found[0][c]
        assert [t[0] for t in trials] == [TrialState.COMPLETE] * 3
        assert len({tuple(sorted(t[1].items())) for t in trials}) == 3  # three different proposals
        assert all(math.isfinite(t[2]) and t[2] > 0.0 for t in trials)
    assert (tmp_path / "a" / "t_convergence.png").stat().st_size > 1000
    # the best PID parameters, pasted under a scenario's controller.params as they are
    text = (tmp_path / "a" / "pid.yaml").read_text()
    other = (tmp_path / "b" / "pid.yaml").read_text()
    assert text.replace("/a.db", "/b.db") == other  # but for the storage it names
    fragment = yaml.safe_load(text)
    best = min(found[0]["pid"], key=lambda t: t[2])
    assert fragment == best[1]  # the tuning set's names are the Params fields'
    scenario_text = (
        (SCENARIOS / "paper_step.yaml")
        .read_text()
        .replace("  type: btsmc\n", "  type: pid\n  params:\n" + textwrap.indent(text, "    "))
    )
    (tmp_path / "tuned_step.yaml").write_text(scenario_text)
    scenario = load_scenario(tmp_path / "tuned_step.yaml")
    assert scenario.controller == "pid"
    assert scenario.controller_params.kp.as_tuple() == (fragment["kp"],) * 4
    assert scenario.controller_params.kd.phi == fragment["kd"]


def test_proposals_the_controller_refuses_fly_nothing_and_do_not_count(tmp_path):
    # 2 beta a - lambda > 0 (Eq. 19) with a = 50, beta = 1/2: lambda < 50 flies, lambda >= 50 is refused
    path = write_tune(
        tmp_path,
        "space: {btsmc: {lambda: {low: 1.0, high: 250.0}}}\n",
        controllers="[btsmc]",
        trials=2,
    )
    url = f"sqlite:///{tmp_path / 'r.db'}"
    result = run_tuning(load_tuning(path), storage=url)
    (c,) = result.controllers
    study = optuna.load_study(study_name="t/btsmc", storage=url)
    done = [t for t in study.trials if t.state == TrialState.COMPLETE]
    pruned = [t for t in study.trials if t.state == TrialState.PRUNED]
    assert c.trials == len(done) == 2 and c.refused == len(pruned) >= 1
    assert all(t.params["lambda"] < 50.0 and "draws" in t.user_attrs for t in done)
    for t in pruned:
        assert t.params["lambda"] >= 50.0 and "draws" not in t.user_attrs  # nothing flew
        assert "2*beta*a - lambda must be > 0" in t.user_attrs["refused"]
    # a space refused everywhere ends as bad input once it has used up its proposals
    path = write_tune(
        tmp_path,
        "space: {btsmc: {lambda: {low: 60.0, high: 80.0}}}\n",
        controllers="[btsmc]",
        trials=2,
        name="u",
    )
    with pytest.raises(InputError, match=r"space\.btsmc: btsmc refused 21 of the proposals"):
        run_tuning(load_tuning(path), storage=url)


def test_a_dead_process_running_trial_is_marked_fail_and_a_changed_file_is_refused(tmp_path):
    path = write_tune(
        tmp_path, "space: {pid: {kp: {low: 100.0, high: 300.0}}}\n", controllers="[pid]", trials=2
    )
    url = f"sqlite:///{tmp_path / 'r.db'}"
    tuning = load_tuning(path)
    study = optuna.create_study(storage=url, study_name="t/pid")
    me = study.ask()
    me.set_user_attr("btsmc.owner", this_process())
    gone = study.ask()
    gone.set_user_attr("btsmc.owner", this_process().rsplit(":", 1)[0] + ":0")  # another start
    mute = study.ask()  # killed before it could say whose it is
    assert owner_alive(this_process()) is True
    assert fail_abandoned(study) == ([gone.number, mute.number], [])
    assert study.trials[me.number].state == TrialState.RUNNING
    study.tell(me, state=TrialState.FAIL)
    result = run_tuning(tuning, storage=url)
    assert result.controllers[0].trials == 2 and len(complete_trials(study)) == 2
    changed = write_tune(
        tmp_path, "space: {pid: {kp: {low: 101.0, high: 300.0}}}\n", controllers="[pid]", trials=2
    )
    with pytest.raises(InputError, match="a different tune file"):
        run_tuning(load_tuning(changed), storage=url)
    # a controller added to the file: the others' studies are kept, only the new one runs
    added = write_tune(
        tmp_path,
        "space: {pid: {kp: {low: 100.0, high: 300.0}}, smc: {c: {low: 10.0, high: 100.0}}}\n",
        controllers="[pid, smc]",
        trials=2,
    )
    again = run_tuning(load_tuning(added), storage=url)
    assert again.ran == 2 and [c.trials for c in again.controllers] == [2, 2]


@pytest.mark.slow
def test_cmaes_and_random_give_the_same_study_twice(tmp_path):
    for sampler in ("cmaes", "random"):
        path = write_tune(tmp_path, controllers="[pid]", sampler=sampler, name=sampler)
        tuning = load_tuning(path)
        found = []
        for run in ("a", "b"):
            url = f"sqlite:///{tmp_path / sampler}-{run}.db"
            run_tuning(tuning, storage=url, engine="batch", jobs=1)
            found.append(studies(url, sampler, ("pid",)))
        assert found[0] == found[1] and len(found[0]["pid"]) == 3
