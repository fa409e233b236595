"""The position loop on the batch engine: every metric, position metrics included, equal to the
per-case loop's bit for bit, on both plants, for the three controllers, a figure-8 and a
waypoint path, a perturbed vehicle and a position loop slower than the control rate; and a
sweep table over the path's period and the mass equal to the pool's."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from btsmc.batch import run_batch
from btsmc.simulation import simulate
from btsmc.sweep import load_sweep, run_case, scenario_with
from btsmc.sweep.batch_engine import run_tasks
from btsmc.variants import make_variant
from btsmc.vehicle import DEFAULT_MODEL, PROJECT_ROOT

FIGURE8 = PROJECT_ROOT / "scenarios" / "rotors_figure8.yaml"
WAYPOINTS = PROJECT_ROOT / "scenarios" / "rotors_waypoints.yaml"
FAST = {"duration": 1.6, "timestep": 0.001, "references.position.start": 0.1}
"""short and coarse: the loop starts moving at 0.1 s"""


def _scenarios(plant: str) -> list:
    out = []
    for controller in ("btsmc", "smc", "pid"):
        out.append(
            scenario_with(
                FIGURE8,
                {
                    **FAST,
                    "plant": plant,
                    "controller.type": controller,
                    "references.position.period": 2.0,
                    "references.position.ramp": 0.5,
                    "references.position.size": [0.2, 0.1],
                },
            )
        )
        out.append(
            scenario_with(
                WAYPOINTS,
                {
                    "duration": 1.6,
                    "timestep": 0.001,
                    "plant": plant,
                    "controller.type": controller,
                    "references.position.times": [0.0, 0.4, 0.8, 1.2, 1.5],
                    "references.position.points": [
                        [0, 0, 1],
                        [0.1, 0, 1.05],
                        [0.1, 0.1, 1],
                        [0, 0.1, 0.95],
                        [0, 0, 1],
                    ],
                    "position_controller.rate": 250.0,
                    "position_controller.params.ki": 2.0,
                },
            )
        )
    return out


@pytest.mark.parametrize("plant", ["analytic", "mujoco"])
def test_the_position_loop_on_the_batch_equals_the_per_case_loop(plant: str) -> None:
    scenarios = _scenarios(plant)
    changes = {"mass_scale": 1.1, "drag_scale": 2.0}
    nominal = make_variant(DEFAULT_MODEL, {}).vehicle
    models = [make_variant(DEFAULT_MODEL, changes).model for _ in scenarios]
    result = run_batch(scenarios, models=models, controller_vehicle=nominal, threads=2, keep=())
    assert result.rerun == [] and result.per_case == []
    for sc, got in zip(scenarios, result.results, strict=True):
        ref = simulate(
            sc, model=make_variant(DEFAULT_MODEL, changes).model, controller_vehicle=nominal
        )
        assert ref.status == "ok", ref.message
        assert got.status == ref.status and got.steps == ref.steps
        assert got.metrics == ref.metrics  # bit for bit, position metrics included
        assert ref.metrics["position_max_error"]["path"] > 1e-4  # the paths did move the vehicle
        assert ref.metrics["position_rmse"]["path"] < 0.1


def test_a_sweep_over_the_period_and_the_mass_gives_the_pool_table(tmp_path: Path) -> None:
    doc = {
        "version": 1,
        "name": "figure8-period-mass",
        "base": str(FIGURE8),
        "overrides": {**FAST, "plant": "analytic", "references.position.size": [0.2, 0.1]},
        "grid": {
            "references.position.period": [2.0, 3.0],
            "vehicle.mass_scale": [0.9, 1.2],
        },
    }
    path = tmp_path / "sweep.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    sweep = load_sweep(path)
    rows: list[dict] = []
    run_tasks(sweep.tasks, rows.append, None)
    rows.sort(key=lambda r: r["case"])
    assert len(rows) == 4
    for task, row in zip(sweep.tasks, rows, strict=True):
        pool = run_case(task)
        assert {k: v for k, v in row.items() if k != "_wall_s" and k != "_json"} == {
            k: v for k, v in pool.items() if k != "_wall_s" and k != "_json"
        }
        assert row["position_rmse.path"] == pool["position_rmse.path"]
    assert len({r["position_rmse.path"] for r in rows}) == 4  # the cases differ
