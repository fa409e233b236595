"""The scenario's `integrator:` (btsmc/plants/integrators.py, docs/model.md#integrators): each
scheme on the analytic plant flown bit for bit alike by the per-case loop, the batch and the
compiled single run; the names mapped onto MuJoCo's opt.integrator (the batch and the loop
alike there too); a file without the field flies as before; what a plant lacks is bad input;
and what first-order Euler costs in accuracy against RK4."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest
import yaml

from btsmc.batch import run_batch
from btsmc.errors import InputError
from btsmc.plants import make_plant
from btsmc.plants.eq12 import eq12_rates, euler, rk4, semi_implicit_euler
from btsmc.recorders.memory import MemoryRecorder
from btsmc.scenario import load_scenario
from btsmc.scenario.load import ScenarioError
from btsmc.simulation import simulate
from btsmc.sweep import load_sweep, run_case, scenario_with
from btsmc.sweep.batch_engine import run_tasks, unsupported
from tests.unit.test_batch import BASE, DISTURBANCES, _assert_same, _comparable

ANALYTIC = ("rk4", "euler", "semi_implicit_euler")


def _case(plant: str, integrator: str | None, controller: str = "pid", **extra):  # type: ignore[no-untyped-def]
    changes = {
        "duration": 0.3,
        "timestep": 0.001,
        "plant": plant,
        "controller.type": controller,
        "disturbances": DISTURBANCES,
        **extra,
    }
    if integrator is not None:
        changes["integrator"] = integrator
    return scenario_with(BASE, changes)


@pytest.mark.parametrize("integrator", ANALYTIC)
def test_the_batch_and_the_compiled_run_equal_the_loop_for_each_scheme(integrator: str) -> None:
    scenarios = [
        _case("analytic", integrator, c, actuation=a, seed=k)
        for k, (c, a) in enumerate([("pid", "rotors"), ("btsmc", "ideal"), ("smc", "rotors")])
    ]
    batch = run_batch(scenarios, threads=1)
    assert batch.per_case == [] and batch.rerun == []  # flown compiled, not on the loop
    for scenario, got in zip(scenarios, batch.results, strict=True):
        loop = simulate(scenario, engine="loop")
        compiled = simulate(scenario, engine="compiled")
        assert compiled.extra["engine"] == "compiled"
        for other in (got, compiled):
            assert (other.status, other.steps) == (loop.status, loop.steps)
            assert other.metrics == loop.metrics  # bit for bit


def test_the_schemes_differ_and_rk4_given_is_the_default() -> None:
    runs = {name: simulate(_case("analytic", name), engine="loop") for name in ANALYTIC}
    absent = simulate(_case("analytic", None), engine="loop")
    assert absent.metrics == runs["rk4"].metrics
    rmse = {name: r.metrics["rmse"]["phi"] for name, r in runs.items()}
    assert len(set(rmse.values())) == 3, rmse


def test_one_step_of_each_scheme() -> None:
    """x' = v, v' = a for z: after one step of h from rest under a constant acceleration a,
    explicit Euler leaves z where it was, semi-implicit Euler moves it by a h^2, RK4 by the
    exact a h^2 / 2 (to the drag the climb builds up)."""
    scenario = _case("analytic", None)
    plant = make_plant(scenario)
    body = plant._body  # type: ignore[attr-defined]
    u1 = 2.0 * body[0] * body[11]  # twice the weight: a = g up (no drag at rest)
    x = (0.0,) * 12
    a, h = body[11], 0.01
    args = (h, (u1, (0.0, 0.0, 0.0), 0.0, (0.0, 0.0, 0.0), 0.0, (0.0, 0.0, 0.0), body, True))
    assert euler(eq12_rates, x, *args)[2] == 0.0
    assert semi_implicit_euler(eq12_rates, x, *args)[2] == pytest.approx(a * h * h, rel=1e-4)
    assert rk4(eq12_rates, x, *args)[2] == pytest.approx(0.5 * a * h * h, rel=1e-4)
    for step in (euler, semi_implicit_euler, rk4):
        assert step(eq12_rates, x, *args)[5] == pytest.approx(a * h, rel=1e-4)


def test_a_sweep_grid_over_the_integrator_batches_each_scheme(tmp_path: Path) -> None:
    """`grid: {integrator: [...]}`: the batch engine's rows equal the per-case runs', and the
    integrator is a column of the table."""
    doc = {
        "version": 1,
        "name": "integrators",
        "base": str(BASE),
        "overrides": {"duration": 0.2, "timestep": 0.002, "controller.type": "pid"},
        "grid": {"integrator": list(ANALYTIC), "vehicle.mass_scale": [0.9, 1.1]},
    }
    path = tmp_path / "sweep.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    sweep = load_sweep(path)
    assert all(unsupported(task) is None for task in sweep.tasks)
    rows: list[dict] = []
    run_tasks(sweep.tasks, rows.append, None)
    rows.sort(key=lambda r: r["case"])
    assert sorted({r["integrator"] for r in rows}) == sorted(ANALYTIC)
    for task, row in zip(sweep.tasks, rows, strict=True):
        assert _comparable(row) == _comparable(run_case(task))
    assert len({r["rmse.phi"] for r in rows}) == len(rows)


def test_the_compiled_mujoco_run_equals_the_loop_under_semi_implicit_euler() -> None:
    scenario = _case("mujoco", "semi_implicit_euler", actuation="rotors")
    loop = simulate(scenario, engine="loop")
    compiled = simulate(scenario, engine="compiled")
    assert compiled.extra["engine"] == "compiled"
    assert (compiled.status, compiled.steps, compiled.metrics) == (
        loop.status,
        loop.steps,
        loop.metrics,
    )


def test_the_names_set_mujocos_own_integrator() -> None:
    expected = {
        None: mujoco.mjtIntegrator.mjINT_RK4,  # models/quadrotor.xml's own
        "rk4": mujoco.mjtIntegrator.mjINT_RK4,
        "semi_implicit_euler": mujoco.mjtIntegrator.mjINT_EULER,
        "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
        "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
    }
    for name, value in expected.items():
        plant = make_plant(_case("mujoco", name))
        assert plant.model.opt.integrator == value, name  # type: ignore[attr-defined]


def test_the_mujoco_batch_equals_the_loop_under_semi_implicit_euler() -> None:
    scenarios = [_case("mujoco", n, seed=1) for n in ("semi_implicit_euler", "rk4")]
    got = run_batch(scenarios, threads=1)
    assert got.per_case == [] and got.rerun == []
    loops = [simulate(s, engine="loop") for s in scenarios]
    for b, loop in zip(got.results, loops, strict=True):
        _assert_same(b, loop)  # the batch's own tolerance on MuJoCo (tests/unit/test_batch.py)
    assert loops[0].metrics["rmse"]["phi"] != loops[1].metrics["rmse"]["phi"]


@pytest.mark.parametrize(
    ("plant", "name", "says"),
    [
        ("mujoco", "euler", "MuJoCo's Euler is semi-implicit"),
        ("analytic", "implicitfast", "not an integrator of the analytic plant"),
        ("analytic", "rk5", "is not one of"),
    ],
)
def test_a_scheme_the_plant_lacks_is_bad_input(plant: str, name: str, says: str) -> None:
    with pytest.raises(ScenarioError) as info:
        _case(plant, name)
    text = str(info.value)
    assert "integrator" in text and says in text and "\n" not in text


def test_compare_with_a_scheme_the_other_plant_lacks_is_bad_input() -> None:
    scenario = _case("analytic", "euler")
    with pytest.raises(InputError, match="integrator: 'euler' is not an integrator of the mujoco"):
        make_plant(scenario, name="mujoco")


def _track(timestep: float, integrator: str) -> np.ndarray:
    """(phi, theta, psi, z) at every control step of the paper's step, 1 s, control at 500 Hz
    (the same control instants, whatever the physics step)."""
    scenario = load_scenario(BASE).derive(
        duration=1.0,
        timestep=timestep,
        control_period=0.002,
        integrator=integrator,
        **{"log.rate": None},
    )
    rec = MemoryRecorder()
    simulate(scenario, recorders=[rec], engine="loop")
    assert len(rec.t) == 500
    return rec.x


def test_euler_costs_accuracy_against_rk4() -> None:
    """The paper's step at 500 Hz physics (control every step): RK4 is far closer to RK4 at
    10 kHz (the reference) than either Euler is (docs/model.md#integrators has the table)."""
    ref = _track(1e-4, "rk4")
    errors = {name: float(np.sqrt(np.mean((_track(0.002, name) - ref) ** 2))) for name in ANALYTIC}
    assert errors["rk4"] * 10 < errors["euler"], errors
    assert errors["rk4"] * 10 < errors["semi_implicit_euler"], errors
