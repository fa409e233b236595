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
from btsmc.vehicle import DEFAULT_MODEL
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
