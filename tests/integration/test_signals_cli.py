"""SIGINT and SIGTERM during a multi-run command, with the real CLI in a subprocess: the
completed run stays complete, the current run's log is closed and valid, no further run
starts, and the exit status is 130 (SIGINT) or 143 (SIGTERM)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import pytest

from btsmc.cli.signals import StopRequest, exit_code_for, handled
from tests.helpers import assert_closed_log, json_lines

SCENARIO = """\
version: 1
name: {name}
duration: {duration}
timestep: 0.001
plant: mujoco
controller: {{type: pid}}
references:
  phi: {{type: step, value: 0.1}}
  theta: {{type: constant, value: 0.0}}
  psi: {{type: constant, value: 0.0}}
  z: {{type: constant, value: 0.0}}
"""


def wait_for(condition: Callable[[], bool], proc: subprocess.Popen, what: str) -> None:
    deadline = time.monotonic() + 120
    while not condition():
        assert proc.poll() is None, f"the command ended before {what}"
        assert time.monotonic() < deadline, f"timed out waiting for {what}"
        time.sleep(0.05)


def start(args: list[str], cwd: Path) -> tuple[subprocess.Popen, Path, Path]:
    out, err = cwd / "stdout.txt", cwd / "stderr.txt"
    env = {k: v for k, v in os.environ.items() if k != "BTSMC_DEBUG"}
    proc = subprocess.Popen(
        [sys.executable, "-m", "btsmc", *args],
        cwd=cwd,
        env=env,
        stdout=out.open("w"),
        stderr=err.open("w"),
    )
    return proc, out, err


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_during_btsmc_run_keeps_every_log_valid(signum: int, tmp_path: Path) -> None:
    files = []
    for name, duration in (("first-short", 0.2), ("second-long", 120.0), ("third-never", 0.2)):
        path = tmp_path / f"{name}.yaml"
        path.write_text(SCENARIO.format(name=name, duration=duration))
        files.append(str(path))
    logs = tmp_path / "logs"
    proc, out, err = start(["run", *files, "--json", "--log-dir", str(logs)], tmp_path)
    try:
        wait_for(lambda: out.read_text().count("\n") >= 1, proc, "the first run's JSON line")
        wait_for(
            lambda: logs.is_dir() and any(p.name.startswith("second-long") for p in logs.iterdir()),
            proc,
            "the second run's log",
        )
        time.sleep(0.5)  # well inside the second run (120 s of simulated flight)
        proc.send_signal(signum)
        code = proc.wait(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    stderr = err.read_text()
    assert code == exit_code_for(signum) == {signal.SIGINT: 130, signal.SIGTERM: 143}[signum]
    assert "Traceback" not in stderr
    name = signal.Signals(signum).name
    lines = stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"btsmc: stopped by {name} (exit {code}): ")
    first, second = json_lines(out.read_text())  # the third run never started
    assert (first["scenario"], first["status"], first["steps"]) == ("first-short", "ok", 200)
    assert (second["scenario"], second["status"]) == ("second-long", "interrupted")
    assert second["message"] == f"stopped by {name}"
    assert 0 < second["steps"] < 120_000
    assert second["log"] in lines[0]
    # the completed run's log is complete
    done = assert_closed_log(first["log"])
    assert done.run_summary is not None
    assert (done.run_summary.status, done.run_summary.steps) == ("ok", 200)
    assert len(done.data.t) == 200
    # the interrupted run's log is closed, valid, and says how it ended
    cut = assert_closed_log(second["log"])
    assert cut.run_summary is not None
    assert cut.run_summary.status == "interrupted"
    assert cut.run_summary.exit_code == code
    assert cut.run_summary.steps == second["steps"]
    assert len(cut.data.t) == second["steps"]  # one sample per control step run
    assert sorted(p.name.split("_")[0] for p in logs.iterdir()) == ["first-short", "second-long"]


def test_a_signal_during_btsmc_paper_keeps_every_log_valid(tmp_path: Path) -> None:
    """`btsmc paper` runs twelve scenarios; SIGTERM after the first has reported."""
    logs = tmp_path / "logs"
    args = ["paper", "--duration", "3", "--timestep", "0.001", "--json", "--log-dir", str(logs)]
    proc, out, err = start(args, tmp_path)
    try:
        wait_for(lambda: out.read_text().count("\n") >= 1, proc, "the first run's JSON line")
        time.sleep(0.3)
        proc.send_signal(signal.SIGTERM)
        code = proc.wait(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    stderr = err.read_text()
    assert code == 143, stderr
    assert "Traceback" not in stderr
    assert len(stderr.splitlines()) == 1 and "SIGTERM" in stderr
    runs = json_lines(out.read_text())
    assert 1 <= len(runs) < 12
    *complete, last = runs
    for run in complete:
        assert run["status"] == "ok"
    for run in runs:  # every reported run's log is closed, and says what the JSON line says
        logged = assert_closed_log(run["log"])
        assert logged.run_summary is not None
        assert (logged.run_summary.status, logged.run_summary.steps) == (
            run["status"],
            run["steps"],
        )
    assert last["status"] in ("ok", "interrupted")  # cut mid-run, or between two runs
    # every run that started was reported, its log closed: no log the JSON lines do not name
    reported = {Path(r["log"]).name for r in runs}
    unreported = [p for p in logs.iterdir() if p.name not in reported]
    assert unreported == []
    assert len(runs) + len(unreported) < 12  # nothing started after the signal


# --- the mechanism, in-process ---------------------------------------------------------------


def test_handled_sets_the_request_and_restores_the_handlers() -> None:
    before = signal.getsignal(signal.SIGTERM)
    with handled() as stop:
        assert not stop.requested() and stop.exit_code == 0
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(0.01)  # let the handler run
        assert stop() and stop.requested()
        assert (stop.exit_code, stop.signal_name, stop.reason) == (
            143,
            "SIGTERM",
            "stopped by SIGTERM",
        )
    assert signal.getsignal(signal.SIGTERM) is before


def test_a_second_sigint_does_not_wait() -> None:
    with pytest.raises(KeyboardInterrupt), handled() as stop:
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.01)
        assert stop.exit_code == 130
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.01)


def test_the_loop_stops_at_the_request_and_closes_its_recorders() -> None:
    """simulate() checks should_stop every CHUNK_STEPS steps; the summary carries the code."""
    from btsmc.recorders.memory import MemoryRecorder
    from btsmc.scenario import scenario_from_document
    from btsmc.sim import CHUNK_STEPS, simulate
    from btsmc.yaml_source import parse_yaml

    text = SCENARIO.format(name="stopped", duration=10.0).replace("mujoco", "analytic")
    scenario = scenario_from_document(parse_yaml(text), "<test>", None, text)
    stop = StopRequest()
    calls = []

    def progress(done: int) -> None:
        calls.append(done)
        if done >= 2 * CHUNK_STEPS:
            stop.signum = signal.SIGTERM

    memory = MemoryRecorder()
    result = simulate(scenario, [memory], progress=progress, should_stop=stop)
    assert (result.status, result.exit_code, result.steps) == ("interrupted", 143, 2 * CHUNK_STEPS)
    assert result.message == "stopped by SIGTERM"
    assert memory.summary is not None and memory.summary.exit_code == 143
    assert memory.n == 2 * CHUNK_STEPS
