"""User controllers through the CLI: named by `package.module:ClassName` or by an entry point, flown
by run, validate, compare, sweep (pool workers, Dask workers) and paper; a bad override refused
with exit 2.

The entry point form uses a real importlib.metadata distribution: a `*.dist-info` directory with
an `entry_points.txt`, written to a temporary directory on PYTHONPATH.
"""

from __future__ import annotations

import csv
import json
import textwrap
from pathlib import Path

import pytest

from tests.helpers import EXAMPLE, PD_PATH, install_entry_point, plugin_scenario_file, run_cli


def test_run_and_validate_by_module_path_log_its_diagnostics(tmp_path: Path) -> None:
    path = plugin_scenario_file(tmp_path, PD_PATH)
    done = run_cli("validate", str(path), timeout=600, pythonpath=[EXAMPLE])
    assert done.returncode == 0, done.stderr
    assert PD_PATH in done.stdout
    done = run_cli(
        "run",
        str(path),
        "--json",
        "--log-dir",
        str(tmp_path / "logs"),
        timeout=600,
        pythonpath=[EXAMPLE],
    )
    assert done.returncode == 0, done.stderr
    out = json.loads(done.stdout)
    assert out["controller"] == PD_PATH and out["status"] == "ok"
    log = Path(out["log"])
    assert log.is_file() and ":" not in log.name
    from btsmc.logread import read_log

    logged = read_log(log)
    assert logged.info.controller == PD_PATH
    assert logged.info.diagnostic_names == ("phi.error", "theta.error", "psi.error", "z.error")
    assert "diagnostics" in logged.topics
    assert len(logged.topics["diagnostics"]) == out["steps"]


def test_an_entry_point_of_an_installed_distribution_flies(tmp_path: Path) -> None:
    site = install_entry_point(tmp_path / "site", name="example-pd")
    path = plugin_scenario_file(tmp_path, "example-pd")
    done = run_cli("run", str(path), "--json", "--no-log", timeout=600, pythonpath=[site, EXAMPLE])
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["controller"] == "example-pd"
    # without the distribution the name is unknown, and the message lists the choices
    done = run_cli("validate", str(path), timeout=600, pythonpath=[EXAMPLE])
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == [
        f"{path}:8: controller.type: 'example-pd' is not one of: 'btsmc', 'smc', 'pid'"
    ]


def test_a_sweep_flies_both_forms_on_pool_workers(tmp_path: Path) -> None:
    site = install_entry_point(tmp_path / "site")
    base = plugin_scenario_file(tmp_path, PD_PATH, "kp: 49.0\n", duration=0.3)
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text(
        textwrap.dedent(
            f"""\
            version: 1
            name: plugin-sweep
            base: {base}
            grid:
              controller.type: [{PD_PATH}, pd, pid]
              vehicle.mass_scale: [0.95, 1.05]
            """
        ),
        encoding="utf-8",
    )
    done = run_cli(
        "sweep",
        str(sweep),
        "--engine",
        "pool",  # the workers resolve the user types themselves (batch is the default)
        "--jobs",
        "2",
        "--out",
        str(tmp_path / "out"),
        timeout=600,
        pythonpath=[site, EXAMPLE],
    )
    assert done.returncode == 0, done.stderr
    assert "on pool with 2 workers" in done.stdout
    with (tmp_path / "out" / "plugin-sweep.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert [r["controller"] for r in rows] == [PD_PATH, PD_PATH, "pd", "pd", "pid", "pid"]
    assert {r["status"] for r in rows} == {"ok"}
    # the two names are one class with the same parameters: the same numbers
    assert rows[0]["rmse.phi"] == rows[2]["rmse.phi"] and rows[1]["rmse.z"] == rows[3]["rmse.z"]
    assert rows[0]["rmse.phi"] != rows[4]["rmse.phi"]


def test_compare_and_paper_take_a_user_controller(tmp_path: Path) -> None:
    path = plugin_scenario_file(tmp_path, "pid", duration=0.3)
    done = run_cli(
        "compare", str(path), "--controller", PD_PATH, "--json", timeout=600, pythonpath=[EXAMPLE]
    )
    assert done.returncode == 0, done.stderr
    assert PD_PATH in done.stdout
    log = Path(json.loads(done.stdout.splitlines()[-1])["log"])  # named as `run` names it
    assert (
        log.exists() and ":" not in log.name and "_my_controller-PDController_compare_" in log.name
    )
    done = run_cli(
        "paper", "--duration", "0.1", "--timestep", "0.001", "--no-log", "--controller-extra",
        PD_PATH, timeout=600, pythonpath=[EXAMPLE],
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    table = done.stdout.split("RMSE, paper-step")[1].split("\n\n")[0]
    assert "BTSMC" in table and PD_PATH in table.splitlines()[1]
    assert f"{PD_PATH} rotors" in done.stdout


# --- bad input: exit 2, one line ---------------------------------------------------------------


def test_a_bad_controller_override_is_exit_2(tmp_path: Path) -> None:
    path = plugin_scenario_file(tmp_path, "pid")
    done = run_cli(
        "run", str(path), "--controller", "no_such_module:X", "--no-log", timeout=600, pythonpath=[]
    )
    assert done.returncode == 2
    assert "cannot import 'no_such_module'" in done.stderr.strip().splitlines()[-1]


def test_dask_workers_resolve_the_type_themselves(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    distributed = pytest.importorskip("dask.distributed")
    site = install_entry_point(tmp_path / "site")
    # the workers are processes of their own, started with this process's sys.path: the
    # example is importable there as on a cluster where the package is installed; the command
    # that submits the cases only sends them (the workers load each case and resolve its type)
    monkeypatch.syspath_prepend(str(EXAMPLE))
    monkeypatch.syspath_prepend(str(site))
    base = plugin_scenario_file(tmp_path, PD_PATH, duration=0.3)
    sweep = tmp_path / "dask.yaml"
    sweep.write_text(
        f"version: 1\nname: plugin-dask\nbase: {base}\n"
        f"grid:\n  controller.type: ['{PD_PATH}', pd]\n",
        encoding="utf-8",
    )
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=1, processes=True, dashboard_address=":0"
    ) as cluster:
        done = run_cli(
            "sweep", str(sweep), "--engine", "dask", "--cluster", cluster.scheduler_address,
            "--out", str(tmp_path / "out"), timeout=600, pythonpath=[site, EXAMPLE],
        )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert "on dask" in done.stdout
    with (tmp_path / "out" / "plugin-dask.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert [(r["controller"], r["status"]) for r in rows] == [(PD_PATH, "ok"), ("pd", "ok")]
    assert rows[0]["rmse.phi"] == rows[1]["rmse.phi"]
