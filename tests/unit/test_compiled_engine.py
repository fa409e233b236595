"""The compiled engine of a single run (btsmc/single/) against the per-case loop: the same
status, step and metrics bit for bit on both plants, both actuations, both allocations, with the
rotors' lag, noise and disturbances; the same MCAP messages (topics, log times, bytes); the
loop's lost and failed outcomes; and the dispatch of `--engine`."""

from __future__ import annotations

from pathlib import Path

import pytest
from mcap.reader import make_reader

from btsmc.errors import InputError
from btsmc.recorders.mcap.metadata import RUN_METADATA
from btsmc.simulation import simulate
from btsmc.single import choose_engine, compiled_supports
from btsmc.sweep import scenario_with
from btsmc.variants import make_variant
from btsmc.vehicle import DEFAULT_MODEL, PROJECT_ROOT
from tests.unit.test_batch import BASE, DISTURBANCES, HARD


def _both(scenario, **kwargs):  # type: ignore[no-untyped-def]
    loop = simulate(scenario, engine="loop", **kwargs)
    compiled = simulate(scenario, engine="compiled", **kwargs)
    assert loop.extra["engine"] == "loop" and compiled.extra["engine"] == "compiled"
    return loop, compiled


def _assert_equal(loop, compiled) -> None:  # type: ignore[no-untyped-def]
    assert (compiled.status, compiled.steps) == (loop.status, loop.steps), loop.message
    assert (compiled.message, compiled.exit_code) == (loop.message, loop.exit_code)
    assert compiled.metrics == loop.metrics  # bit for bit (NaN-free here)


@pytest.mark.parametrize("plant", ["analytic", "mujoco"])
def test_compiled_equals_the_loop_with_disturbances(plant: str) -> None:
    for k, controller in enumerate(("btsmc", "smc", "pid")):
        for actuation in ("ideal", "rotors"):
            sc = scenario_with(
                BASE,
                {
                    "duration": 0.15,
                    "plant": plant,
                    "actuation": actuation,
                    "controller.type": controller,
                    "disturbances": DISTURBANCES,
                    "seed": k,
                },
            )
            _assert_equal(*_both(sc))


@pytest.mark.parametrize("plant", ["analytic", "mujoco"])
def test_compiled_equals_the_loop_under_rotor_limits(plant: str) -> None:
    """Both allocations, the rotors' lag off and on, anti-windup at work, a varied vehicle."""
    saturated = []
    for controller in ("btsmc", "smc", "pid"):
        for allocation in ("priority", "clip"):
            for tau in (0.0, 0.03):
                sc = scenario_with(
                    BASE,
                    {
                        "duration": 0.12,
                        "plant": plant,
                        "actuation": "rotors",
                        "controller.type": controller,
                        "mixer.allocation": allocation,
                        "disturbances": DISTURBANCES[:2],
                        **HARD,
                    },
                )
                change = {"mass_scale": 1.1, "motor_time_constant_s": tau}
                loop = simulate(sc, engine="loop", model=make_variant(DEFAULT_MODEL, change).model)
                compiled = simulate(
                    sc, engine="compiled", model=make_variant(DEFAULT_MODEL, change).model
                )
                _assert_equal(loop, compiled)
                saturated.append(loop.metrics["saturation_share"]["any_rotor"])
    assert min(saturated) > 0.0  # the limits acted in every case


@pytest.mark.parametrize("plant", ["analytic", "mujoco"])
def test_a_lost_run_ends_as_on_the_loop(plant: str) -> None:
    sc = scenario_with(
        BASE,
        {"duration": 0.3, "plant": plant, "actuation": "rotors", "limits": {"speed": 0.1}, **HARD},
    )
    loop, compiled = _both(sc)
    assert loop.status == "lost" and "limits.speed" in loop.message
    _assert_equal(loop, compiled)


def test_a_failed_run_ends_as_on_the_loop() -> None:
    sc = scenario_with(
        BASE,
        {
            "duration": 0.05,
            "disturbances": [{"channel": "z", "type": "step", "start": 0.01, "magnitude": 1e6}],
            "limits": dict.fromkeys(("tilt_deg", "attitude_error", "z_error", "speed", "rate")),
        },
    )
    loop, compiled = _both(sc)
    assert loop.status == "failed" and "z_rate" in loop.message
    _assert_equal(loop, compiled)


def _messages(path: Path) -> list[tuple[str, int, int, bytes]]:
    with path.open("rb") as f:
        reader = make_reader(f)
        return [
            (channel.topic, m.log_time, m.publish_time, bytes(m.data))
            for _, channel, m in reader.iter_messages(log_time_order=False)
        ]


def _engine_of(path: Path) -> str:
    with path.open("rb") as f:
        for record in make_reader(f).iter_metadata():
            if record.name == RUN_METADATA:
                return record.metadata["engine"]
    raise AssertionError("no run metadata")


@pytest.mark.parametrize(
    ("plant", "controller", "actuation"),
    [
        ("mujoco", "btsmc", "rotors"),
        ("analytic", "pid", "ideal"),
        ("mujoco", "smc", "ideal"),
        ("analytic", "btsmc", "rotors"),
        ("analytic", "smc", "rotors"),
        ("mujoco", "pid", "rotors"),
    ],
)
def test_the_log_holds_the_loops_messages(
    tmp_path: Path, plant: str, controller: str, actuation: str
) -> None:
    sc = scenario_with(
        BASE,
        {
            "duration": 0.6,
            "plant": plant,
            "actuation": actuation,
            "controller.type": controller,
            "disturbances": DISTURBANCES,
        },
    )
    loop, compiled = _both(sc, log=tmp_path)
    assert loop.log != compiled.log
    expected = _messages(Path(loop.log))
    got = _messages(Path(compiled.log))
    assert len(got) == len(expected) > 600  # tracking, diagnostics, body, tf, scene
    for i, (a, b) in enumerate(zip(got, expected, strict=True)):
        assert a == b, f"message {i}: {a[:3]} against the loop's {b[:3]}"
    assert (_engine_of(Path(loop.log)), _engine_of(Path(compiled.log))) == ("loop", "compiled")


def test_a_stop_leaves_the_run_interrupted() -> None:
    sc = scenario_with(BASE, {"duration": 1.0})
    result = simulate(sc, engine="compiled", should_stop=lambda: True)
    assert (result.status, result.exit_code, result.steps) == ("interrupted", 130, 0)


def test_the_engine_is_chosen_from_what_the_scenario_uses(monkeypatch) -> None:  # type: ignore[no-untyped-def]
    sc = scenario_with(BASE, {"duration": 0.01})
    assert compiled_supports(sc) is None
    assert choose_engine(sc) == "compiled"
    assert choose_engine(sc, "loop") == "loop"
    assert choose_engine(sc, live=True) == "loop"
    assert choose_engine(sc, custom=True) == "loop"
    with pytest.raises(InputError, match="--engine"):
        choose_engine(sc, "fast")
    # a feature the compiled kernels do not know sends the run to the loop
    from btsmc.batch import features

    known = features.SCENARIO_FIELDS
    monkeypatch.setattr(features, "SCENARIO_FIELDS", known - {"seed"})
    features.unknown_features.cache_clear()
    try:
        assert "seed" in (compiled_supports(sc) or "")
        assert choose_engine(sc) == "loop"
        with pytest.raises(InputError, match="--engine compiled"):
            choose_engine(sc, "compiled")
        assert simulate(sc).extra["engine"] == "loop"
    finally:  # the batch's own list back before the cache fills again (later tests read it)
        monkeypatch.setattr(features, "SCENARIO_FIELDS", known)
        features.unknown_features.cache_clear()
    # so does a scenario field the batch has learnt but the single-run kernels have not
    from btsmc.single import support

    monkeypatch.setattr(support, "SCENARIO_FIELDS", support.SCENARIO_FIELDS - {"seed"})
    assert "seed" in (compiled_supports(sc) or "")
    assert choose_engine(sc) == "loop"


# --- sensors, the estimator, wind and a position path (docs/engines.md#adding-a-feature) ---

SCENARIOS = PROJECT_ROOT / "scenarios"
GUST = [{"start": 0.1, "duration": 0.1, "amplitude": [4.0, 0.0, 0.0]}]
"""a gust inside the short runs (the bundled files' starts at 5 s)"""
SHORT_PATH = {
    "duration": 0.4,
    "timestep": 0.001,
    "references.position.start": 0.1,
    "references.position.period": 1.0,
    "references.position.ramp": 0.2,
}
"""a short, coarse figure-8 or circle that starts moving at 0.1 s"""


def _featured(plant: str) -> list:  # type: ignore[type-arg]
    """Short runs of every feature on `plant`: sensors with the complementary and the truth
    estimator, wind (mean, Dryden, a gust), sensors and wind, and the four position paths."""
    short = {"duration": 0.3, "plant": plant}
    points = [[0, 0, 1], [0.1, 0, 1.05], [0.1, 0.1, 1], [0, 0, 1]]
    return [
        scenario_with(SCENARIOS / "rotors_sensors.yaml", {**short, "controller.type": "pid"}),
        scenario_with(
            SCENARIOS / "rotors_sensors.yaml", {**short, "estimator.type": "truth", "seed": 2}
        ),
        scenario_with(
            SCENARIOS / "rotors_wind.yaml",
            {**short, "timestep": 0.001, "wind.gusts": GUST, "controller.type": "smc"},
        ),
        scenario_with(SCENARIOS / "rotors_sensors_wind.yaml", {**short, "wind.gusts": GUST}),
        scenario_with(SCENARIOS / "rotors_figure8.yaml", {**SHORT_PATH, "plant": plant}),
        scenario_with(
            SCENARIOS / "rotors_figure8.yaml",
            {
                **SHORT_PATH,
                "plant": plant,
                "controller.type": "pid",
                "references.position.type": "circle",
                "references.position.size": [0.2],
            },
        ),
        scenario_with(
            SCENARIOS / "rotors_figure8.yaml",
            {
                "duration": 0.3,
                "timestep": 0.001,
                "plant": plant,
                "controller.type": "smc",
                "references.position": {"type": "hover", "center": [0.1, -0.1, 1.05]},
            },
        ),
        scenario_with(
            SCENARIOS / "rotors_waypoints.yaml",
            {
                "duration": 0.5,
                "timestep": 0.001,
                "plant": plant,
                "references.position.times": [0.0, 0.15, 0.3, 0.45],
                "references.position.points": points,
                "position_controller.rate": 250.0,
            },
        ),
    ]


@pytest.mark.parametrize("plant", ["analytic", "mujoco"])
def test_compiled_equals_the_loop_with_sensors_wind_and_paths(plant: str) -> None:
    for sc in _featured(plant):
        assert compiled_supports(sc) is None, sc.name
        loop, compiled = _both(sc)
        assert loop.status == "ok", loop.message
        _assert_equal(loop, compiled)
        spec = sc.spec
        if spec.sensors is not None and spec.estimator.type != "truth":
            assert "estimation_rmse" in loop.metrics
        if sc.position_path is not None:
            assert loop.metrics["position_max_error"]["path"] > 0.0


@pytest.mark.parametrize("plant", ["analytic", "mujoco"])
def test_a_lost_run_with_sensors_wind_and_a_path_ends_as_on_the_loop(plant: str) -> None:
    """With a path the envelope judges the position loop's reference, as on the loop."""
    tilted = {"duration": 0.4, "timestep": 0.001, "plant": plant, "limits": {"tilt_deg": 5.0}}
    path = scenario_with(
        SCENARIOS / "rotors_figure8.yaml",
        {
            **tilted,
            "references.position": {"type": "hover", "center": [0.5, 0.0, 1.0]},
            "wind": {"mean": [2.0, 0.0, 0.0]},
        },
    )
    sensed = scenario_with(SCENARIOS / "rotors_sensors_wind.yaml", {**tilted, "wind.gusts": GUST})
    for sc in (path, sensed):
        loop, compiled = _both(sc)
        assert loop.status == "lost" and "limits.tilt_deg" in loop.message
        _assert_equal(loop, compiled)


@pytest.mark.parametrize(
    ("path", "change", "topics"),
    [
        (
            "rotors_sensors_wind.yaml",
            {"duration": 0.4, "wind.gusts": GUST},
            {"estimate", "imu", "wind"},
        ),
        (
            "rotors_sensors_wind.yaml",
            {"duration": 0.4, "wind.gusts": GUST, "plant": "analytic", "controller.type": "pid"},
            {"estimate", "imu", "wind"},
        ),
        ("rotors_waypoints.yaml", {"duration": 0.4, "timestep": 0.001}, {"position"}),
        (
            "rotors_figure8.yaml",
            {**SHORT_PATH, "plant": "analytic", "wind": {"mean": [1.0, 0.5, 0.0]}},
            {"position", "wind"},
        ),
    ],
)
def test_the_log_holds_the_loops_messages_with_sensors_wind_and_paths(
    tmp_path: Path,
    path: str,
    change: dict,
    topics: set,  # type: ignore[type-arg]
) -> None:
    sc = scenario_with(SCENARIOS / path, change)
    loop, compiled = _both(sc, log=tmp_path)
    expected = _messages(Path(loop.log))
    got = _messages(Path(compiled.log))
    names = {topic.rsplit("/", 1)[-1] for topic, *_ in expected}
    assert topics <= names  # the feature's topics are there (scene's flown path with a path)
    assert len(got) == len(expected)
    for i, (a, b) in enumerate(zip(got, expected, strict=True)):
        assert a == b, f"message {i}: {a[:3]} against the loop's {b[:3]}"
    assert _engine_of(Path(compiled.log)) == "compiled"


def test_the_bundled_sensor_and_wind_scenarios_fly_compiled() -> None:
    for name in ("rotors_sensors", "rotors_wind", "rotors_sensors_wind", "rotors_figure8"):
        sc = scenario_with(SCENARIOS / f"{name}.yaml", {})
        assert compiled_supports(sc) is None
        assert choose_engine(sc) == choose_engine(sc, "compiled") == "compiled"
