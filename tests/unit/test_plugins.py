"""User controllers: named by `package.module:ClassName` or by an entry point, flown by run,
validate, compare, sweep (pool workers) and paper; bad ones refused on one line with exit 2.

The example package (examples/my_controller) is put on the path for the module form; the entry
point form uses a real importlib.metadata distribution: a `*.dist-info` directory with an
`entry_points.txt`, written to a temporary directory on PYTHONPATH.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from btsmc.cli.main import main
from btsmc.controllers import discovery, resolve_controller
from btsmc.loop import build, run
from btsmc.scenario import ScenarioError, load_scenario
from tests.helpers import EXAMPLE, PD_PATH, install_entry_point, plugin_scenario_file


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
    scenario = load_scenario(plugin_scenario_file(tmp_path, PD_PATH, "kp: 49.0\nkd: {z: 10.0}\n"))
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


def test_a_sweep_varies_a_user_controllers_parameter(on_path, tmp_path: Path) -> None:
    from btsmc.sweep import load_sweep

    base = plugin_scenario_file(tmp_path, PD_PATH, duration=0.3)
    sweep = tmp_path / "gains.yaml"
    sweep.write_text(
        f"version: 1\nname: gains\nbase: {base}\ngrid:\n  controller.params.kp: [36.0, 81.0]\n",
        encoding="utf-8",
    )
    tasks = load_sweep(sweep).tasks
    assert [t.scenario_data["controller"]["params"]["kp"] for t in tasks] == [36.0, 81.0]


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
        path = plugin_scenario_file(tmp_path, type_, params)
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


def test_the_example_keeps_the_contract_the_built_ins_keep(on_path, vehicle) -> None:
    """The checks of tests/unit/test_controller_contract.py, on the outside class."""
    import math

    from btsmc.controllers import make_controller
    from tests.helpers import CONTRACT_DT as DT
    from tests.helpers import CONTRACT_REF as REF
    from tests.helpers import contract_state as _state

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
