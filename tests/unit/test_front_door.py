"""The front door: `btsmc.load_scenario`, `btsmc.simulate`, `btsmc.simulate_many`, exported from
`btsmc` itself; `import btsmc` stays light; the CLI's statuses and JSON helpers."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest

import btsmc
from btsmc.cli import common
from btsmc.controllers.pid import PIDController
from btsmc.logread import read_log
from btsmc.loop import RunResult, build, run
from tests.helpers import ROOT, write_scenario


def _short(tmp_path, **kw):  # type: ignore[no-untyped-def]
    return btsmc.load_scenario(write_scenario(tmp_path, duration=0.2, **kw))


def test_the_front_door_is_exported_from_btsmc() -> None:
    from btsmc.batch.api import BatchResult
    from btsmc.many import simulate_many
    from btsmc.simulation import load_scenario, simulate

    assert btsmc.simulate is simulate and btsmc.load_scenario is load_scenario
    assert btsmc.simulate_many is simulate_many
    assert btsmc.RunResult is RunResult and btsmc.BatchResult is BatchResult
    assert {"simulate", "simulate_many", "load_scenario", "RunResult"} <= set(btsmc.__all__)


def test_the_one_liner_of_the_readme() -> None:
    """`python -c "import btsmc; r = btsmc.simulate(btsmc.load_scenario(...)); print(...)"`."""
    code = (
        "import btsmc; r = btsmc.simulate(btsmc.load_scenario('scenarios/pid_step.yaml')); "
        "print(r.status, sorted(r.metrics))"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("ok [") and "'rmse'" in done.stdout


def test_import_btsmc_is_light() -> None:
    code = (
        "import sys, btsmc; heavy = [m for m in ('mujoco', 'numba', 'numpy', 'pydantic', "
        "'btsmc.loop') if m in sys.modules]; print(heavy)"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert done.stdout.strip() == "[]", done.stdout + done.stderr


def test_simulate_is_the_loop(tmp_path) -> None:  # type: ignore[no-untyped-def]
    scenario = _short(tmp_path, plant="analytic")
    a, b = btsmc.simulate(scenario), run(build(scenario))
    assert a.status == b.status == "ok" and a.steps == b.steps == 200
    assert a.metrics == b.metrics and a.log is None


def test_simulate_logs_where_it_is_told(tmp_path) -> None:  # type: ignore[no-untyped-def]
    result = btsmc.simulate(_short(tmp_path), log=tmp_path / "logs")
    assert result.log is not None and result.log.startswith(str(tmp_path / "logs"))
    assert read_log(result.log).run_summary.status == "ok"  # type: ignore[union-attr]


def test_one_controller_object_flies_two_runs_alike(tmp_path) -> None:  # type: ignore[no-untyped-def]
    """The loop resets the controller before every run: the second run is the first again."""
    scenario = _short(tmp_path, plant="analytic")
    first = run(build(scenario))
    controller = build(scenario).controller
    assert isinstance(controller, PIDController)
    runs = [btsmc.simulate(scenario, controller=controller) for _ in range(2)]
    assert runs[0].metrics == runs[1].metrics == first.metrics


def test_simulate_many_takes_scenarios_and_sweep_files(tmp_path) -> None:  # type: ignore[no-untyped-def]
    scenario = _short(tmp_path, plant="analytic")
    batch = btsmc.simulate_many([scenario, scenario], threads=1)
    alone = btsmc.simulate(scenario)
    assert [r.status for r in batch.results] == ["ok", "ok"]
    assert batch.results[0].metrics == alone.metrics
    assert set(batch.samples[0]) == {"t", "x", "ref", "u"}
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text(
        f"version: 1\nname: front\nbase: {write_scenario(tmp_path, duration=0.1)}\n"
        "overrides: {plant: analytic}\ngrid:\n  vehicle.mass_scale: [0.9, 1.1]\n",
        encoding="utf-8",
    )
    many = btsmc.simulate_many(sweep, threads=1)
    assert many.params == [{"vehicle.mass_scale": 0.9}, {"vehicle.mass_scale": 1.1}]
    assert many.samples == [{}, {}]  # metrics only by default for a sweep file
    assert many.results[0].metrics != many.results[1].metrics
    with pytest.raises(TypeError):
        btsmc.simulate_many(sweep, models=[None])


@pytest.mark.parametrize(
    ("statuses", "worst"),
    [((0, 0), 0), ((0, 3), 3), ((3, 2), 2), ((2, 3), 2), ((1, 2), 1), ((3, 1, 0), 1)],
)
def test_the_worst_status_of_a_multi_file_run(statuses: tuple[int, ...], worst: int) -> None:
    got = common.EXIT_OK
    for s in statuses:
        got = common.worst(got, s)
    assert got == worst


def test_non_finite_numbers_go_out_as_null(capsys: pytest.CaptureFixture[str]) -> None:
    common.emit_json({"a": math.inf, "b": [1.0, -math.inf, {"c": math.nan}], "d": (2.5, "x")})
    line = capsys.readouterr().out
    assert json.loads(line) == {"a": None, "b": [1.0, None, {"c": None}], "d": [2.5, "x"]}
