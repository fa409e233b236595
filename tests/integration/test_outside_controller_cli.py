"""Outside controllers through the real CLI: one whose state is set only in `reset()` flies
`run` and `sweep` (batch, which hands it to the pool, and pool; dask in the slow test), and one
that raises mid-run ends that run `failed` with exit 3 and one line. Also `run`'s `--json`
with a non-finite metric (null) and a multi-file `run` that goes on after a bad or lost file.

The controllers are tests/data/outside/outside_controllers.py, on PYTHONPATH."""

from __future__ import annotations

import csv
import json
import textwrap
from pathlib import Path

import pytest

from btsmc.logread import read_log
from tests.helpers import ROOT, assert_closed_log, plugin_scenario_file, run_cli, write_scenario

OUTSIDE = ROOT / "tests" / "data" / "outside"
RESET_ONLY = "outside_controllers:ResetOnlyPD"
RAISES_IN_CALL = "outside_controllers:RaisesInCall"
RAISES_IN_RESET = "outside_controllers:RaisesInReset"


def _sweep_file(tmp_path: Path, base: Path) -> Path:
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text(
        textwrap.dedent(
            f"""\
            version: 1
            name: outside-sweep
            base: {base}
            grid:
              controller.type: [{RESET_ONLY}, pid]
              vehicle.mass_scale: [0.95, 1.05]
            """
        ),
        encoding="utf-8",
    )
    return sweep


def _rows(out: Path) -> list[dict[str, str]]:
    with (out / "outside-sweep.csv").open() as f:
        return list(csv.DictReader(f))


def test_a_reset_only_controller_flies_run(tmp_path: Path) -> None:
    path = plugin_scenario_file(tmp_path, RESET_ONLY, duration=0.3)
    done = run_cli("run", str(path), "--json", "--no-log", timeout=300, pythonpath=[OUTSIDE])
    assert done.returncode == 0, done.stderr
    run = json.loads(done.stdout)
    assert run["status"] == "ok" and run["controller"] == RESET_ONLY and run["steps"] == 300


@pytest.mark.parametrize("engine", ["batch", "pool"])
def test_a_reset_only_controller_flies_sweep(tmp_path: Path, engine: str) -> None:
    base = plugin_scenario_file(tmp_path, "pid", duration=0.2)
    out = tmp_path / "out"
    done = run_cli(
        "sweep", str(_sweep_file(tmp_path, base)), "--engine", engine, "--jobs", "2",
        "--out", str(out), "--no-plot", timeout=600, pythonpath=[OUTSIDE],
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    rows = _rows(out)
    assert [r["controller"] for r in rows] == [RESET_ONLY, RESET_ONLY, "pid", "pid"]
    assert {r["status"] for r in rows} == {"ok"}
    if engine == "batch":  # the outside law has no compiled version: the pool flies it
        assert "2 cases run on the pool engine" in done.stderr + done.stdout


@pytest.mark.slow
def test_a_reset_only_controller_flies_a_dask_sweep(tmp_path: Path) -> None:
    pytest.importorskip("dask.distributed")
    base = plugin_scenario_file(tmp_path, "pid", duration=0.2)
    out = tmp_path / "out"
    done = run_cli(
        "sweep", str(_sweep_file(tmp_path, base)), "--engine", "dask", "--jobs", "1",
        "--out", str(out), "--no-plot", timeout=600, pythonpath=[OUTSIDE],
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert {r["status"] for r in _rows(out)} == {"ok"}


@pytest.mark.parametrize(
    ("kind", "method", "exception"),
    [(RAISES_IN_CALL, "__call__", "RuntimeError: boom at 50 ms"),
     (RAISES_IN_RESET, "reset", "ValueError: cannot reset twice")],
)  # fmt: skip
def test_a_raising_controller_fails_its_run_with_exit_3(
    tmp_path: Path, kind: str, method: str, exception: str
) -> None:
    bad = plugin_scenario_file(tmp_path, kind, duration=0.3)
    good = plugin_scenario_file(tmp_path, RESET_ONLY, duration=0.1)
    logs = tmp_path / "logs"
    done = run_cli(
        "run", str(bad), str(good), "--json", "--log-dir", str(logs),
        timeout=300, pythonpath=[OUTSIDE],
    )  # fmt: skip
    assert done.returncode == 3, done.stderr
    failed, ok = (json.loads(line) for line in done.stdout.splitlines())
    assert failed["status"] == "failed" and ok["status"] == "ok"  # the next file still ran
    cls = kind.replace(":", ".")
    (line,) = done.stderr.splitlines()  # one line, no traceback
    assert line.startswith(f"{bad}: run failed: controller {cls} raised in {method}")
    assert line.endswith(exception)
    if method == "__call__":
        assert failed["steps"] == 50
        assert_closed_log(failed["log"])  # the log closed up to that step
    else:  # before the first step: a closed log with no samples, its summary `failed`
        assert failed["steps"] == 0
        summary = read_log(failed["log"]).run_summary
        assert summary is not None and (summary.status, summary.steps) == ("failed", 0)


def test_json_writes_a_non_finite_metric_as_null_and_goes_on(tmp_path: Path) -> None:
    lost = write_scenario(tmp_path, name="lost", duration=0.2, plant="analytic")
    text = lost.read_text(encoding="utf-8")
    # a start 1e200 m off: lost at once, its z RMSE (the square overflows) infinite
    lost.write_text(text + "initial_state: {z: 1.0e200}\n", encoding="utf-8")
    bad = tmp_path / "bad.yaml"
    bad.write_text(text.replace("duration: 0.2", "duration: -1"), encoding="utf-8")
    good = write_scenario(tmp_path, name="good", duration=0.2, plant="analytic")
    done = run_cli("run", str(lost), str(bad), str(good), "--json", "--no-log", timeout=300)
    assert done.returncode == 2, done.stderr  # the worst: bad input (2) over a lost run (3)
    first, second = (json.loads(line) for line in done.stdout.splitlines())
    assert first["status"] == "lost" and first["metrics"]["rmse"]["z"] is None
    assert "NaN" not in done.stdout and "Infinity" not in done.stdout
    assert second["scenario"] == "good" and second["status"] == "ok"
    lines = done.stderr.splitlines()
    assert len(lines) == 2 and lines[0].startswith(f"{lost}: vehicle lost: ")
    assert lines[1].startswith(f"{bad}:") and "duration" in lines[1]
