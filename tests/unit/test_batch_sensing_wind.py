"""Sensors, the estimator and wind together on the batch engine: the same numbers as the per-case
loop, bit for bit, on both plants (docs/sensing.md#the-batch-engine, docs/wind.md)."""

from __future__ import annotations

import pytest

from btsmc.batch import run_batch
from btsmc.simulation import simulate
from btsmc.sweep import scenario_with
from btsmc.vehicle import PROJECT_ROOT

BASE = PROJECT_ROOT / "scenarios" / "rotors_sensors_wind.yaml"
GUST = [{"start": 0.1, "duration": 0.1, "amplitude": [4.0, 0.0, 0.0]}]


@pytest.mark.parametrize("plant", ["analytic", "mujoco"])
def test_sensors_and_wind_on_the_batch_equal_the_per_case_loop(plant: str) -> None:
    scenarios = [
        scenario_with(
            BASE,
            {
                "duration": 0.3,
                "plant": plant,
                "controller.type": controller,
                "wind.gusts": GUST,
                "wind.mean[0]": speed,
                "seed": 3 + i,
            },
        )
        for i, (controller, speed) in enumerate(
            [("pid", 0.0), ("smc", 3.0), ("btsmc", 6.0), ("btsmc", 3.0)]
        )
    ]
    result = run_batch(scenarios, threads=2, keep=())
    assert result.per_case == [] and result.rerun == []
    for sc, got in zip(scenarios, result.results, strict=True):
        ref = simulate(sc)
        assert got.status == ref.status == "ok", ref.message
        assert got.steps == ref.steps
        assert got.metrics == ref.metrics  # estimation metrics included
        assert "estimation_rmse" in got.metrics
