"""The batch flies sensors and estimators bit for bit as the per-case loop does (the same
`sense_step` compiled, the same per-case sensor draws), across a block of draws, with a slower
control rate, a latency, a position sensor standing in for the altimeter, the truth
estimator and the ekf; and a sweep over `sensors.*` keys gives the pool's table."""

from __future__ import annotations

from pathlib import Path

import pytest

from btsmc.batch.api import run_batch, supported
from btsmc.scenario import load_scenario
from btsmc.simulation import simulate
from tests.helpers import ROOT

SENSED = ROOT / "scenarios" / "rotors_sensors.yaml"

VARIANTS = [
    {},
    {
        "control_period": 0.002,
        "sensors.latency": 0.003,
        "sensors.altimeter": None,
        "sensors.position": {"rate": 100, "noise_std": 0.005},
        "sensors.imu.rate": 500,
    },
    {"estimator.type": "truth"},
    {"estimator.type": "ekf"},
    {
        "estimator.type": "ekf",
        "control_period": 0.002,
        "sensors.latency": 0.003,
        "sensors.altimeter": None,
        "sensors.position": {"rate": 100, "noise_std": 0.005},
        "sensors.imu.rate": 500,
    },
]


def _cases(plant: str, duration: float) -> list:
    base = load_scenario(SENSED).derive(duration=duration, plant=plant)
    out = []
    for controller in ("pid", "smc", "btsmc"):
        for changes in VARIANTS:
            out.append(base.with_overrides(controller=controller).derive(**changes))
    return out


@pytest.mark.parametrize(
    ("plant", "duration"),
    [("analytic", 4.5), pytest.param("mujoco", 0.5, marks=pytest.mark.slow)],
)
def test_batch_equals_the_per_case_loop_with_sensors(plant: str, duration: float) -> None:
    cases = _cases(plant, duration)
    assert all(supported(sc) is None for sc in cases)
    result = run_batch(cases, keep=())
    assert result.per_case == [] and result.rerun == []
    for sc, got in zip(cases, result.results, strict=True):
        ref = simulate(sc)
        assert got.status == ref.status == "ok"
        assert got.metrics == ref.metrics, (sc.controller, sc.spec.estimator)
    estimated = [r for r in result.results if "estimation_rmse" in r.metrics]
    assert len(estimated) == 12  # the truth estimator adds none


def test_a_sweep_over_noise_gives_the_pools_table_on_the_batch(tmp_path: Path) -> None:
    from btsmc.cli.main import main

    sweep = tmp_path / "noise.yaml"
    sweep.write_text(
        f"""\
version: 1
name: noise
base: {SENSED}
overrides: {{duration: 0.3, plant: analytic}}
grid:
  controller.type: [pid, btsmc]
  sensors.imu.gyro_noise_density: [1.7e-4, 1.7e-3]
  sensors.altimeter.noise_std: [0.02, 0.1]
""",
        encoding="utf-8",
    )
    for engine in ("pool", "batch"):
        args = ["sweep", str(sweep), "--engine", engine, "--jobs", "1", "--no-plot"]
        assert main([*args, "--out", str(tmp_path / engine)]) == 0
    pool = (tmp_path / "pool" / "noise.csv").read_text(encoding="utf-8")
    batch = (tmp_path / "batch" / "noise.csv").read_text(encoding="utf-8")
    assert pool == batch
    assert "estimation_rmse.phi" in pool.splitlines()[0]
