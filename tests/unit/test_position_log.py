"""A run that flies a position path, end to end on the per-case loop: its metrics, its
/quad/position topic and its 3-D scene lines in a real MCAP log; a run without a path keeps its
metrics' keys and its topics as before."""

from __future__ import annotations

from pathlib import Path

from mcap.reader import make_reader

from btsmc.metrics import METRIC_NAMES
from btsmc.report import report_log
from btsmc.scenario import load_scenario
from btsmc.simulation import simulate
from tests.helpers import ROOT, first_messages

FIGURE8 = ROOT / "scenarios" / "rotors_figure8.yaml"
OLD_METRICS = set(METRIC_NAMES)


def _run(tmp_path: Path):  # type: ignore[no-untyped-def]
    sc = load_scenario(FIGURE8).derive(
        duration=2.5,
        timestep=0.001,
        control_period=None,
        plant="analytic",
        **{"references.position.start": 0.2, "references.position.period": 4.0},
    )
    return simulate(sc, log=tmp_path)


def test_a_path_run_logs_its_position_and_draws_both_paths(tmp_path: Path) -> None:
    result = _run(tmp_path)
    assert result.status == "ok"
    assert set(result.metrics) == OLD_METRICS | {
        "position_rmse",
        "position_max_error",
        "position_final_error",
    }
    for name in ("position_rmse", "position_max_error", "position_final_error"):
        assert set(result.metrics[name]) == {"x", "y", "z", "path"}
    assert 1e-6 < result.metrics["position_max_error"]["path"] < 0.05  # it moved, and followed
    first = first_messages(result.log)
    assert first["/quad/position"].reference.z == 1.0  # the path's centre height
    with open(result.log, "rb") as f:
        reader = make_reader(f)
        counts: dict[str, int] = {}
        last: dict[str, object] = {}
        for _, channel, message in reader.iter_messages(
            topics=["/quad/position", "/quad/tracking", "/quad/scene"]
        ):
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            last[channel.topic] = message
    assert counts["/quad/position"] == counts["/quad/tracking"]  # one per logged step
    scene = last["/quad/scene"].data  # type: ignore[attr-defined]
    assert b"flown" in scene and b"path" in scene  # the two lines of the 3-D view
    report = report_log(result.log, figures=False)  # the metrics again, from the log alone
    assert report.metrics["position_rmse"] == result.metrics["position_rmse"]
    assert report.matches_run is True


def test_a_run_without_a_path_is_as_before(tmp_path: Path) -> None:
    sc = load_scenario(ROOT / "scenarios" / "pid_step.yaml").derive(
        duration=0.05, timestep=0.001, plant="analytic"
    )
    result = simulate(sc, log=tmp_path)
    assert set(result.metrics) == OLD_METRICS
    assert "/quad/position" not in first_messages(result.log)


def test_the_environment_observes_the_position_error_of_a_path() -> None:
    import numpy as np

    import btsmc.env

    env = btsmc.env.load(FIGURE8, duration=0.05, timestep=0.001, control_period=None)
    assert "position_error" in env.observation_spec()
    step = env.reset()
    np.testing.assert_allclose(step.observation["position_error"], (0.0, 0.0, 0.0))
    hover = env.physics.plant.vehicle.mass_kg * env.physics.plant.vehicle.gravity_m_s2
    for _ in range(20):
        step = env.step(np.array([hover * 0.5, 0.0, 0.0, 0.0]))  # too little thrust: it sinks
    assert step.observation["position_error"].shape == (3,)
    assert step.observation["position_error"][2] < -1e-4  # below the path's z
    plain = btsmc.env.load(ROOT / "scenarios" / "pid_step.yaml", duration=0.01, timestep=0.001)
    assert "position_error" not in plain.observation_spec()
