"""Sweeps that lose nothing: a killed pool worker, a killed sweep and `--resume`, a changed file.

Real processes throughout: the CLI in a subprocess, `kill -9` (SIGKILL) of one of its worker
processes or of the sweep itself, as the kernel's out-of-memory killer would. Cases are short
(0.2 s at 1e-3 s, PID) so that the sweep is still running when the kill comes.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import psutil
import pytest

from btsmc.sweep import read_results, read_table
from tests.helpers import ROOT, run_cli

CASES = 30
SWEEP = f"""\
version: 1
name: r
base: {ROOT / "scenarios" / "pid_step.yaml"}
overrides:
  duration: 0.2
  timestep: 0.001
random:
  seed: {{distribution: integers, low: 0, high: 1000}}
  vehicle.mass_scale: {{distribution: uniform, low: 0.9, high: 1.1}}
samples: {CASES}
"""


def write(tmp_path: Path, text: str = SWEEP) -> Path:
    path = tmp_path / "r.yaml"
    path.write_text(text)
    return path


def start(*args: str) -> subprocess.Popen:
    env = {k: v for k, v in os.environ.items() if k != "BTSMC_DEBUG"}
    return subprocess.Popen(
        [sys.executable, "-m", "btsmc", "sweep", "--engine", "pool", *args, "--json", "--no-plot"],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )


def pool_workers(proc: subprocess.Popen) -> list[psutil.Process]:
    """The sweep's worker processes (not its resource tracker)."""
    return [
        p
        for p in psutil.Process(proc.pid).children()
        if any("spawn_main" in part for part in p.cmdline())
    ]


@pytest.mark.slow
def test_a_killed_pool_worker_costs_nothing(tmp_path):
    sweep = write(tmp_path)
    proc = start(str(sweep), "--jobs", "2", "--out", str(tmp_path / "o"))
    first = json.loads(proc.stdout.readline())  # a case has finished: the workers are up
    assert "case" in first
    victim = pool_workers(proc)[0]
    victim.send_signal(signal.SIGKILL)
    rest, err = proc.stdout.read(), proc.stderr.read()
    assert proc.wait(timeout=300) == 0, err
    lines = [first, *(json.loads(x) for x in rest.splitlines())]
    summary = lines[-1]
    assert summary["cases"] == CASES and summary["failed"] == 0
    # the case the worker was running ran again, and the sweep says so
    assert len(summary["retried"]) == 1 and summary["retried"][0]["worker_deaths"] == 1
    retried = summary["retried"][0]["case"]
    assert f"case {retried}: its worker process died (killed by SIGKILL)" in err
    assert "re-ran after their worker died" in err
    assert "Traceback" not in err
    rows = read_table(tmp_path / "o" / "r.csv")
    assert [int(r["case"]) for r in rows] == list(range(CASES))
    assert all(r["status"] == "ok" for r in rows)
    assert sorted(read_results(tmp_path / "o" / "results.jsonl")) == list(range(CASES))


@pytest.mark.slow
def test_resume_after_a_killed_sweep_writes_the_clean_table(tmp_path):
    sweep = write(tmp_path)
    clean = run_cli("sweep", str(sweep), "--jobs", "2", "--no-plot", "--out", str(tmp_path / "c"))
    assert clean.returncode == 0, clean.stderr
    proc = start(str(sweep), "--jobs", "2", "--out", str(tmp_path / "k"))
    for _ in range(3):  # three cases finished (and are in results.jsonl before their line)
        assert "case" in json.loads(proc.stdout.readline())
    workers = pool_workers(proc)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=60)
    proc.stdout.close()
    proc.stderr.close()
    # the orphaned workers notice that their sweep is gone and leave
    _, alive = psutil.wait_procs(workers, timeout=60)
    assert not alive
    assert not (tmp_path / "k" / "r.csv").exists()
    finished = read_results(tmp_path / "k" / "results.jsonl")
    assert 3 <= len(finished) < CASES
    with (tmp_path / "k" / "results.jsonl").open("a") as f:
        f.write('{"case": 29, "status": "o')  # a line cut short by the kill
    resumed = run_cli(
        "sweep", str(sweep), "--jobs", "2", "--resume", "--json", "--no-plot", "--out",
        str(tmp_path / "k"),
    )  # fmt: skip
    assert resumed.returncode == 0, resumed.stderr
    summary = json.loads(resumed.stdout.splitlines()[-1])
    assert summary["resumed"] == len(finished)
    ran = [json.loads(x)["case"] for x in resumed.stdout.splitlines()[:-1]]
    assert sorted(ran) == sorted(set(range(CASES)) - set(finished))
    assert (tmp_path / "k" / "r.csv").read_bytes() == (tmp_path / "c" / "r.csv").read_bytes()


@pytest.mark.slow
def test_resume_of_a_changed_sweep_is_refused(tmp_path):
    sweep = write(tmp_path, SWEEP.replace(f"samples: {CASES}", "samples: 2"))
    first = run_cli("sweep", str(sweep), "--jobs", "1", "--no-plot", "--out", str(tmp_path / "o"))
    assert first.returncode == 0, first.stderr
    sweep.write_text(SWEEP.replace(f"samples: {CASES}", "samples: 2").replace("0.9", "0.8"))
    again = run_cli("sweep", str(sweep), "--resume", "--no-plot", "--out", str(tmp_path / "o"))
    assert again.returncode == 2, again.stdout + again.stderr
    lines = again.stderr.strip().splitlines()
    assert len(lines) == 1, lines
    assert lines[0].startswith(f"{sweep}: --resume:") and "has changed since" in lines[0]
    assert len(read_table(tmp_path / "o" / "r.csv")) == 2  # the earlier table is untouched


def die_on_case_1(task):  # type: ignore[no-untyped-def]
    """What a worker runs in the next test: case 1 kills its own process, as a crash would."""
    if task.case == 1:
        os.kill(os.getpid(), signal.SIGKILL)
    return {"case": task.case, "status": "ok", "steps": 0, "message": ""}


@pytest.mark.slow
def test_a_case_that_kills_its_worker_every_time_becomes_an_error_row(tmp_path):
    from btsmc.sweep import load_sweep
    from btsmc.sweep.pool import MAX_ATTEMPTS, run_pool

    tasks = load_sweep(write(tmp_path, SWEEP.replace(f"samples: {CASES}", "samples: 4"))).tasks
    rows, notices = [], []
    deaths = run_pool(tasks, 2, rows.append, lambda: False, notices.append, run=die_on_case_1)
    assert deaths == {1: MAX_ATTEMPTS}
    by_case = {r["case"]: r for r in rows}
    assert sorted(by_case) == [0, 1, 2, 3] and len(rows) == 4
    assert by_case[1]["status"] == "error"
    assert by_case[1]["message"] == f"worker process died {MAX_ATTEMPTS} times (killed by SIGKILL)"
    assert [by_case[c]["status"] for c in (0, 2, 3)] == ["ok"] * 3
    assert len(notices) == MAX_ATTEMPTS
