"""`btsmc tune` as a user runs it: kill -9 mid-study and the same command again gives exactly the
budget's COMPLETE trials per controller, none duplicated or lost; bad input is one line, exit 2;
--json is one object per trial and a summary. Real processes, a real SQLite storage, short runs
on the analytic plant."""

from __future__ import annotations

import signal
import subprocess
import time
from pathlib import Path

import optuna
import pytest
from optuna.trial import TrialState

from tests.helpers import SCENARIOS, json_lines, kill_if_running, popen_cli, run_cli

BUDGET = 4
TUNE = f"""\
version: 1
name: k9
controllers: [pid, smc]
scenarios: [{SCENARIOS / "paper_step.yaml"}, {SCENARIOS / "paper_sine.yaml"}]
overrides: {{plant: analytic, actuation: ideal, duration: 0.5, timestep: 0.001}}
random:
  vehicle.mass_scale: {{distribution: uniform, low: 0.9, high: 1.1}}
samples: 2
budget: {{trials: {BUDGET}}}
sampler: random
seed: 3
"""


def trials_of(url: str, controller: str) -> list[optuna.trial.FrozenTrial]:
    try:
        return optuna.load_study(study_name=f"k9/{controller}", storage=url).trials
    except KeyError:  # not created yet
        return []


def complete(trials: list[optuna.trial.FrozenTrial]) -> list[optuna.trial.FrozenTrial]:
    return [t for t in trials if t.state == TrialState.COMPLETE]


@pytest.mark.slow
def test_kill_9_mid_study_then_the_same_command_completes_exactly_the_budget(tmp_path: Path):
    tune = tmp_path / "k9.yaml"
    tune.write_text(TUNE)
    url = f"sqlite:///{tmp_path / 'k9.db'}"
    args = ["tune", str(tune), "--storage", url, "--out", str(tmp_path / "out"), "--json"]
    with open(tmp_path / "first.err", "w") as err:
        proc = popen_cli(args, stdout=subprocess.DEVNULL, stderr=err)
        try:
            deadline = time.monotonic() + 240
            while not complete(trials_of(url, "pid")) and time.monotonic() < deadline:
                assert proc.poll() is None, (tmp_path / "first.err").read_text()
                time.sleep(0.05)
            assert complete(trials_of(url, "pid")), "no trial completed in time"
            proc.send_signal(signal.SIGKILL)
            proc.wait(timeout=30)
        finally:
            kill_if_running(proc)
    assert proc.returncode == -signal.SIGKILL
    before = {c: trials_of(url, c) for c in ("pid", "smc")}
    assert sum(len(complete(t)) for t in before.values()) < 2 * BUDGET  # it was stopped short
    left_running = [
        t.number for t in before["pid"] + before["smc"] if t.state == TrialState.RUNNING
    ]

    again = run_cli(*args)
    assert again.returncode == 0, again.stderr
    if left_running:
        assert "marked FAIL" in again.stderr
    assert "trial/s" not in again.stderr  # no progress bar into a pipe
    for c in ("pid", "smc"):
        trials = trials_of(url, c)
        done = complete(trials)
        assert len(done) == BUDGET  # none lost, none extra
        assert len({tuple(sorted(t.params.items())) for t in done}) == BUDGET  # none duplicated
        assert all(t.state in (TrialState.COMPLETE, TrialState.FAIL) for t in trials)
        # the trials completed before the kill are kept as they were
        kept = {t.number: (t.params, t.value) for t in complete(before[c])}
        assert {t.number: (t.params, t.value) for t in done if t.number in kept} == kept
    summary = json_lines(again.stdout)[-1]
    assert summary["complete"] is True
    assert {c: v["trials"] for c, v in summary["controllers"].items()} == {"pid": 4, "smc": 4}
    assert summary["ran"] == 2 * BUDGET - sum(len(complete(t)) for t in before.values())
    assert (tmp_path / "out" / "pid.yaml").is_file() and (
        tmp_path / "out" / "k9_convergence.png"
    ).is_file()


def test_bad_tune_input_is_one_line_and_exit_2(tmp_path: Path):
    tune = tmp_path / "bad.yaml"
    tune.write_text(TUNE.replace("sampler: random", "sampler: anneal"))
    out = run_cli("tune", str(tune), "--storage", f"sqlite:///{tmp_path / 'x.db'}")
    assert out.returncode == 2
    assert out.stderr.strip().count("\n") == 0
    assert out.stderr.startswith(
        f"{tune}:10: sampler: 'anneal' is not one of: 'tpe', 'cmaes' or 'random'"
    )
    assert not (tmp_path / "x.db").exists()  # nothing ran, no study was made
    tune.write_text(TUNE + "space: {pid: {kp: {low: -5.0, high: 10.0}}}\n")
    out = run_cli("tune", str(tune), "--storage", f"sqlite:///{tmp_path / 'x.db'}")
    assert out.returncode == 2 and out.stderr.count("\n") == 1
    assert (
        f"{tune}:12: space.pid.kp.low: the bound -5.0 is refused by the parameter 'kp'"
        in out.stderr
    )
