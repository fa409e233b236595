"""`btsmc report` through the CLI: its metrics equal what `btsmc run` printed; bad input exits 2."""

from __future__ import annotations

import json
from pathlib import Path

from btsmc.logread import read_log
from tests.helpers import run_cli, write_scenario


def test_report_from_log_equals_the_run_cli(tmp_path: Path) -> None:
    """The real CLI: `run`, then `report` on its log: the same table, the same digits, and
    (through --json) every metric equal to the run's own summary, bit for bit."""
    scenario = write_scenario(tmp_path, name="rep", duration=1.5, timestep=0.001)
    run = run_cli("run", str(scenario), "--log-dir", str(tmp_path / "logs"))
    assert run.returncode == 0, run.stderr
    printed = run.stdout.splitlines()
    log = next(line for line in printed if line.startswith("log: ")).removeprefix("log: ")
    rep = run_cli("report", log, "--json", "--out", str(tmp_path / "fig"))
    assert rep.returncode == 0, rep.stderr
    (line,) = rep.stdout.splitlines()
    got = json.loads(line)
    assert got["metrics"] == read_log(log).summary_metrics  # exact, through JSON
    assert got["matches_run"] is True and got["samples"] == 1500
    assert got["metrics"]["settling_time"]  # the step metrics came through the rebuilt scenario
    assert len(got["figures"]) >= 3
    assert all(Path(f).is_file() and Path(f).stat().st_size > 10_000 for f in got["figures"])
    text = run_cli("report", log, "--no-figures")
    assert text.returncode == 0, text.stderr
    assert text.stdout.splitlines()[1:6] == printed[1:6]  # the run's table, line for line
    assert "equal to the run's own metrics: yes" in text.stdout


def test_report_refuses_bad_input(tmp_path: Path) -> None:
    partial = tmp_path / "x.mcap.partial"
    partial.write_bytes(b"\x89MCAP0\r\n")
    done = run_cli("report", str(partial))
    assert done.returncode == 2
    assert done.stderr.strip() == (
        f"{partial}: LOG: an unfinished log; rebuild it first with `btsmc recover {partial}`"
    )
    text = tmp_path / "notes.mcap"
    text.write_text("hello")
    bad = run_cli("report", str(text))
    assert bad.returncode == 2 and "not an MCAP file" in bad.stderr
