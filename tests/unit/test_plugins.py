"""User controllers: named by `package.module:ClassName` or by an entry point, flown by run,
validate, compare, sweep (pool workers) and paper; bad ones refused on one line with exit 2.

The example package (examples/my_controller) is put on the path for the module form; the entry
point form uses a real importlib.metadata distribution: a `*.dist-info` directory with an
`entry_points.txt`, written to a temporary directory on PYTHONPATH.
"""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from btsmc.cli.main import main
from btsmc.controllers import discovery, resolve_controller
from btsmc.loop import build, run
from btsmc.scenario import ScenarioError, load_scenario
from tests.helpers import ROOT

EXAMPLE = ROOT / "examples" / "my_controller"
PD_PATH = "my_controller:PDController"

SCENARIO = """\
version: 1
name: plugin-step
duration: {duration}
timestep: 0.001
plant: mujoco
actuation: rotors
controller:
  type: {type}
{params}references:
  phi:   {{type: step, value: 0.18}}
  theta: {{type: step, value: 0.10}}
  psi:   {{type: step, value: 0.15}}
  z:     {{type: step, value: 0.02}}
"""


def scenario_file(tmp: Path, type_: str, params: str = "", duration: float = 0.5) -> Path:
    block = "  params:\n" + textwrap.indent(params, "    ") if params else ""
    path = tmp / f"s{len(list(tmp.glob('s*.yaml')))}.yaml"
    path.write_text(SCENARIO.format(type=type_, params=block, duration=duration), encoding="utf-8")
    return path


def install_entry_point(site: Path, name: str = "pd", value: str = PD_PATH) -> Path:
    """A distribution declaring `name = value` in group btsmc.controllers, under `site`."""
    dist = site / "btsmc_example_plugins-0.1.dist-info"
    dist.mkdir(parents=True, exist_ok=True)
    (dist / "METADATA").write_text(
        "Metadata-Version: 2.1\nName: btsmc-example-plugins\nVersion: 0.1\n", encoding="utf-8"
    )
    (dist / "entry_points.txt").write_text(
        f"[{discovery.ENTRY_POINT_GROUP}]\n{name} = {value}\n", encoding="utf-8"
    )
    return site


def cli(*args: str, pythonpath: list[Path], cwd: Path = ROOT) -> subprocess.CompletedProcess:
    """`python -m btsmc ARGS` in a subprocess with PYTHONPATH set, as a user would run it."""
    env = {k: v for k, v in os.environ.items() if k != "BTSMC_DEBUG"}
    env["PYTHONPATH"] = os.pathsep.join(str(p) for p in [*pythonpath, ROOT])
    return subprocess.run(
        [sys.executable, "-m", "btsmc", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=600,
        env=env,
    )


@pytest.fixture
def on_path(monkeypatch: pytest.MonkeyPatch):
    """The example package importable in this process; resolutions forgotten afterwards."""
    monkeypatch.syspath_prepend(str(EXAMPLE))
    discovery.clear_cache()
    yield
    discovery.clear_cache()


# --- the contract ------------------------------------------------------------------------------


def test_the_contract_names_are_exported() -> None:
    from btsmc import Controller, ControllerParams, Reference, State
    from btsmc.controllers.base import Controller as Base

    assert Controller is Base
    assert ControllerParams.__name__ == "ControllerParams"
    assert State._fields[:3] == ("t", "phi", "theta")
    assert Reference._fields == ("value", "rate", "accel")


def test_a_module_path_flies_in_process(on_path, tmp_path: Path) -> None:
    scenario = load_scenario(scenario_file(tmp_path, PD_PATH, "kp: 49.0\nkd: {z: 10.0}\n"))
    cls = resolve_controller(PD_PATH)
    assert cls.__name__ == "PDController"
    assert scenario.controller_params.kp.phi == 49.0 and scenario.controller_params.kd.z == 10.0
    assert scenario.controller_params.kd.phi == 16.0  # the others keep their defaults
    rig = build(scenario)
    assert type(rig.controller) is cls
    assert rig.controller.model.mass > 0 and rig.controller.model.b1 > 0
    result = run(rig)
    assert result.status == "ok" and result.controller == PD_PATH
    assert all(0.0 < result.metrics["rmse"][c] < 0.2 for c in ("phi", "theta", "psi", "z"))
    assert result.metrics["final_abs_error"]["phi"] < 0.5 * 0.18  # it tracks: past half the step


def test_run_and_validate_by_module_path_log_its_diagnostics(tmp_path: Path) -> None:
    path = scenario_file(tmp_path, PD_PATH)
    done = cli("validate", str(path), pythonpath=[EXAMPLE])
    assert done.returncode == 0, done.stderr
    assert PD_PATH in done.stdout
    done = cli(
        "run", str(path), "--json", "--log-dir", str(tmp_path / "logs"), pythonpath=[EXAMPLE]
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
    path = scenario_file(tmp_path, "example-pd")
    done = cli("run", str(path), "--json", "--no-log", pythonpath=[site, EXAMPLE])
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["controller"] == "example-pd"
    # without the distribution the name is unknown, and the message lists the choices
    done = cli("validate", str(path), pythonpath=[EXAMPLE])
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == [
        f"{path}:8: controller.type: 'example-pd' is not one of: 'btsmc', 'smc', 'pid'"
    ]


def test_entry_points_resolve_in_process(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    site = install_entry_point(tmp_path / "site", name="example-pd")
    monkeypatch.syspath_prepend(str(EXAMPLE))
    monkeypatch.syspath_prepend(str(site))
    discovery.clear_cache()
    try:
        assert "example-pd" in discovery.entry_point_names()
        assert resolve_controller("example-pd") is resolve_controller(PD_PATH)
    finally:
        discovery.clear_cache()


def test_a_sweep_flies_both_forms_on_pool_workers(tmp_path: Path) -> None:
    site = install_entry_point(tmp_path / "site")
    base = scenario_file(tmp_path, PD_PATH, "kp: 49.0\n", duration=0.3)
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
    done = cli(
        "sweep",
        str(sweep),
        "--jobs",
        "2",
        "--out",
        str(tmp_path / "out"),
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


def test_a_sweep_varies_a_user_controllers_parameter(on_path, tmp_path: Path) -> None:
    from btsmc.sweep import load_sweep

    base = scenario_file(tmp_path, PD_PATH, duration=0.3)
    sweep = tmp_path / "gains.yaml"
    sweep.write_text(
        f"version: 1\nname: gains\nbase: {base}\ngrid:\n  controller.params.kp: [36.0, 81.0]\n",
        encoding="utf-8",
    )
    tasks = load_sweep(sweep).tasks
    assert [t.scenario_data["controller"]["params"]["kp"] for t in tasks] == [36.0, 81.0]


def test_compare_and_paper_take_a_user_controller(tmp_path: Path) -> None:
    path = scenario_file(tmp_path, "pid", duration=0.3)
    done = cli("compare", str(path), "--controller", PD_PATH, "--json", pythonpath=[EXAMPLE])
    assert done.returncode == 0, done.stderr
    assert PD_PATH in done.stdout
    done = cli(
        "paper", "--duration", "0.1", "--timestep", "0.001", "--no-log", "--controller-extra",
        PD_PATH, pythonpath=[EXAMPLE],
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    table = done.stdout.split("RMSE, paper-step")[1].split("\n\n")[0]
    assert "BTSMC" in table and PD_PATH in table.splitlines()[1]
    assert f"{PD_PATH} rotors" in done.stdout


# --- bad input: exit 2, one line ---------------------------------------------------------------

BAD_MODULE = """\
from btsmc import Controller, ControllerParams


class Plain:
    pass


class Params(ControllerParams):
    gain: float = 1.0


class NoCall(Controller):
    Params = Params

    def reset(self):
        pass


class WrongArity(NoCall):
    def __init__(self, params):
        pass

    def __call__(self, t, state, ref):
        return (0.0, 0.0, 0.0, 0.0)


class ReturnsThree(NoCall):
    def __call__(self, t, state, ref):
        return (0.0, 0.0, 0.0)


class Explodes(NoCall):
    def __init__(self, params, model, control_period_s):
        raise ValueError("no gains for this vehicle")

    def __call__(self, t, state, ref):
        return (0.0, 0.0, 0.0, 0.0)


class NoParams(Controller):
    def reset(self):
        pass

    def __call__(self, t, state, ref):
        return (0.0, 0.0, 0.0, 0.0)
"""


@pytest.mark.parametrize(
    ("type_", "params", "field", "message"),
    [
        (PD_PATH, "kp: fast\n", "controller.params.kp", "must be a number"),
        (PD_PATH, "gain: 2.0\n", "controller.params.gain", "unknown key 'gain'"),
        (PD_PATH, "kd: {roll: 1.0}\n", "controller.params.kd.roll", "unknown key"),
        ("no_such_module:Ctrl", "", "controller.type", "cannot import 'no_such_module'"),
        ("broken_mod:Ctrl", "", "controller.type", "RuntimeError: boom at import"),
        ("my_controller:Nothing", "", "controller.type", "has no 'Nothing'"),
        ("bad_ctrls:Plain", "", "controller.type", "not a subclass of btsmc.Controller"),
        ("bad_ctrls:NoParams", "", "controller.type", "Params must be a subclass"),
        ("bad_ctrls:NoCall", "", "controller.type", "does not implement __call__"),
        ("bad_ctrls:WrongArity", "", "controller.type", "(params, model, control_period_s)"),
        ("bad_ctrls:ReturnsThree", "", "controller.type", "must return (u1, u2, u3, u4)"),
        ("bad_ctrls:Explodes", "", "controller.type", "ValueError: no gains for this vehicle"),
        ("my_controller", "", "controller.type", "'my_controller' is not one of"),
    ],
)
def test_a_bad_user_controller_is_one_line_exit_2(
    on_path, tmp_path: Path, capsys: pytest.CaptureFixture[str], type_, params, field, message
) -> None:
    (tmp_path / "bad_ctrls.py").write_text(BAD_MODULE, encoding="utf-8")
    (tmp_path / "broken_mod.py").write_text('raise RuntimeError("boom at import")\n')
    sys.path.insert(0, str(tmp_path))
    try:
        path = scenario_file(tmp_path, type_, params)
        with pytest.raises(ScenarioError) as err:
            load_scenario(path)
        assert err.value.field == field and message in str(err.value)
        assert main(["validate", str(path)]) == 2
        lines = capsys.readouterr().err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith(f"{path}:") and field in lines[0]
        assert main(["run", str(path), "--no-log"]) == 2
    finally:
        sys.path.remove(str(tmp_path))
        for name in ("bad_ctrls", "broken_mod"):
            sys.modules.pop(name, None)


def test_a_bad_controller_override_is_exit_2(tmp_path: Path) -> None:
    path = scenario_file(tmp_path, "pid")
    done = cli("run", str(path), "--controller", "no_such_module:X", "--no-log", pythonpath=[])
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
    base = scenario_file(tmp_path, PD_PATH, duration=0.3)
    sweep = tmp_path / "dask.yaml"
    sweep.write_text(
        f"version: 1\nname: plugin-dask\nbase: {base}\n"
        f"grid:\n  controller.type: ['{PD_PATH}', pd]\n",
        encoding="utf-8",
    )
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=1, processes=True, dashboard_address=":0"
    ) as cluster:
        done = cli(
            "sweep", str(sweep), "--cluster", cluster.scheduler_address,
            "--out", str(tmp_path / "out"), pythonpath=[site, EXAMPLE],
        )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert "on dask" in done.stdout
    with (tmp_path / "out" / "plugin-dask.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert [(r["controller"], r["status"]) for r in rows] == [(PD_PATH, "ok"), ("pd", "ok")]
    assert rows[0]["rmse.phi"] == rows[1]["rmse.phi"]


def test_the_example_keeps_the_contract_the_built_ins_keep(on_path, vehicle) -> None:
    """The checks of tests/test_controller_contract.py, on the outside class."""
    import math

    from btsmc.controllers import make_controller
    from tests.test_controller_contract import DT, REF, _state

    params = resolve_controller(PD_PATH).Params()
    controller = make_controller(PD_PATH, params, vehicle, DT)
    assert controller.params is params and controller.dt == DT
    assert controller.model.mass == pytest.approx(vehicle.mass_kg)
    assert len(controller.diagnostics) == len(controller.diagnostic_names) == 4

    def fly() -> list[tuple[float, ...]]:
        controller.reset()
        out = []
        for k in range(50):
            u = controller(k * DT, _state(k * DT, 0.01 * k), REF)
            assert len(u) == 4 and all(math.isfinite(v) for v in u)
            out.append(tuple(u))
        return out

    first = fly()
    assert first[0] != first[-1]
    assert fly() == first
