"""SIGINT and SIGTERM during a multi-run command, with the real CLI in a subprocess: the
completed run stays complete, the current run's log is closed and valid, no further run
starts, and the exit status is 130 (SIGINT) or 143 (SIGTERM)."""

from __future__ import annotations

import signal
import subprocess
import time
from collections.abc import Callable
from pathlib import Path

import pytest

from btsmc.cli.signals import exit_code_for
from tests.helpers import PID_PHI_STEP, assert_closed_log, json_lines, popen_cli


def wait_for(condition: Callable[[], bool], proc: subprocess.Popen, what: str) -> None:
    deadline = time.monotonic() + 120
    while not condition():
        assert proc.poll() is None, f"the command ended before {what}"
        assert time.monotonic() < deadline, f"timed out waiting for {what}"
        time.sleep(0.05)


def start(args: list[str], cwd: Path) -> tuple[subprocess.Popen, Path, Path]:
    out, err = cwd / "stdout.txt", cwd / "stderr.txt"
    proc = popen_cli(args, cwd=cwd, stdout=out.open("w"), stderr=err.open("w"))
    return proc, out, err


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_during_btsmc_run_keeps_every_log_valid(signum: int, tmp_path: Path) -> None:
    files = []
    for name, duration in (("first-short", 0.2), ("second-long", 120.0), ("third-never", 0.2)):
        path = tmp_path / f"{name}.yaml"
        path.write_text(PID_PHI_STEP.format(name=name, duration=duration))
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
