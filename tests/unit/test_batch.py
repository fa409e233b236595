"""The batched engine (btsmc/batch/) against the per-case loop (btsmc.simulate): the same
metrics, status and steps for every controller, both actuations and both plants, with
disturbances (noise included) and perturbed vehicles; the sweep engine's rows equal the pool's."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
import yaml

from btsmc.batch import run_batch
from btsmc.recorders.memory import MemoryRecorder
from btsmc.simulation import simulate
from btsmc.sweep import CaseTask, load_sweep, run_case, scenario_with
from btsmc.sweep.batch_engine import run_tasks, unsupported
from btsmc.variants import make_variant
from btsmc.vehicle import DEFAULT_MODEL, PROJECT_ROOT

BASE = PROJECT_ROOT / "scenarios" / "paper_step.yaml"
DISTURBANCES = [
    {"channel": "phi", "type": "noise", "std": 0.02},
    {"channel": "z", "type": "step", "start": 0.05, "magnitude": 2.8},
    {"channel": "theta", "type": "sine", "amplitude": 0.05, "omega": 20.0, "start": 0.02},
    {"channel": "psi", "type": "pulse", "start": 0.05, "end": 0.1, "magnitude": 0.05},
    {"channel": "z", "type": "noise", "std": 0.5, "start": 0.1},
]
VEHICLES = [{}, {"mass_scale": 1.1, "inertia_scale": 0.9}, {"drag_scale": 2.0, "mass_scale": 0.85}]
HARD = {
    "references.z": {"type": "step", "value": 2.0},
    "references.phi": {"type": "step", "value": 0.6},
}
"""a 2 m climb and a 0.6 rad roll step: every controller saturates the rotors"""


def _close(a: float | None, b: float | None) -> bool:
    if a is None or b is None:
        return a is b
    return a == b or abs(a - b) <= 1e-9 * max(abs(a), abs(b))


def _assert_same(batch_result, reference) -> None:
    assert batch_result.status == reference.status, reference.message
    assert batch_result.steps == reference.steps
    assert batch_result.metrics.keys() == reference.metrics.keys()
    for name, values in reference.metrics.items():
        assert batch_result.metrics[name].keys() == values.keys(), name
        for key, value in values.items():
            got = batch_result.metrics[name][key]
            assert _close(got, value), f"{name}.{key}: batch {got!r}, per case {value!r}"


def _scenarios(plant: str, duration: float) -> list:
    out = []
    for controller in ("btsmc", "smc", "pid"):
        for actuation in ("ideal", "rotors"):
            out.append(
                scenario_with(
                    BASE,
                    {
                        "duration": duration,
                        "plant": plant,
                        "actuation": actuation,
                        "controller.type": controller,
                        "disturbances": DISTURBANCES,
                        "seed": len(out),
                    },
                )
            )
    return out


@pytest.mark.parametrize("plant", ["analytic", "mujoco"])
def test_batch_equals_per_case_runs(plant: str) -> None:
    scenarios = _scenarios(plant, 0.2)
    variants = [make_variant(DEFAULT_MODEL, VEHICLES[i % len(VEHICLES)]) for i in range(6)]
    nominal = variants[0].vehicle
    result = run_batch(
        scenarios, models=[v.model for v in variants], controller_vehicle=nominal, threads=2
    )
    assert result.rerun == []
    for i, (sc, got) in enumerate(zip(scenarios, result.results, strict=True)):
        # the per-case loop takes over (edits) the model it flies: give it its own
        fresh = make_variant(DEFAULT_MODEL, VEHICLES[i % len(VEHICLES)])
        ref = simulate(sc, model=fresh.model, controller_vehicle=nominal)
        assert ref.status == "ok"
        _assert_same(got, ref)
    assert variants[-1].vehicle.mass_kg != nominal.mass_kg  # the vehicles did differ


@pytest.mark.parametrize("plant", ["analytic", "mujoco"])
def test_batch_equals_per_case_runs_under_rotor_limits(plant: str) -> None:
    """rotors: both allocations, the motor lag off and on, both tunings, anti-windup at work."""
    scenarios, changes = [], []
    for controller in ("btsmc", "smc", "pid"):
        for allocation in ("priority", "clip"):
            for tau in (0.0, 0.03):
                k = len(scenarios)
                data = {
                    "duration": 0.25,
                    "plant": plant,
                    "actuation": "rotors",
                    "controller.type": controller,
                    "controller.params.tuning": "paper" if k % 3 else "rotors",
                    "mixer.allocation": allocation,
                    "disturbances": DISTURBANCES,
                    "seed": k,
                    **HARD,
                }
                scenarios.append(scenario_with(BASE, data))
                changes.append({**VEHICLES[k % len(VEHICLES)], "motor_time_constant_s": tau})
    nominal = make_variant(DEFAULT_MODEL, {}).vehicle
    models = [make_variant(DEFAULT_MODEL, c).model for c in changes]
    result = run_batch(scenarios, models=models, controller_vehicle=nominal, threads=2, keep=())
    assert result.per_case == []
    saturated: dict[str, float] = {}
    statuses = []
    for sc, c, got in zip(scenarios, changes, result.results, strict=True):
        ref = simulate(sc, model=make_variant(DEFAULT_MODEL, c).model, controller_vehicle=nominal)
        statuses.append(ref.status)
        _assert_same(got, ref)
        assert got.message == ref.message
        share = ref.metrics["saturation_share"]["any_rotor"]
        saturated[sc.controller] = max(saturated.get(sc.controller, 0.0), share)
    assert all(share > 0.0 for share in saturated.values()), saturated  # the limits acted
    # only the cases the per-case loop ends early (lost here) are re-run per case
    assert result.rerun == [i for i, s in enumerate(statuses) if s != "ok"]
    assert statuses.count("ok") >= 10, statuses
    # the allocation and the lag change the flight: the cases are not all alike
    rmse = {r.metrics["rmse"]["z"] for r in result.results[:4]}
    assert len(rmse) == 4


@pytest.mark.parametrize("plant", ["analytic", "mujoco"])
def test_a_lost_case_gets_the_per_case_status_message_and_metrics(plant: str) -> None:
    common = {"duration": 0.3, "plant": plant, "actuation": "rotors", **HARD}
    lost = scenario_with(BASE, {**common, "limits": {"speed": 0.1}})
    good = scenario_with(BASE, {**common, "limits": {"speed": None}})
    result = run_batch([good, lost, good], keep=())
    assert result.rerun == [1]
    ref = simulate(lost)
    assert ref.status == "lost" and "limits.speed" in ref.message and ref.exit_code == 3
    got = result.results[1]
    assert (got.message, got.exit_code) == (ref.message, ref.exit_code)
    _assert_same(got, ref)
    _assert_same(result.results[2], simulate(good))


def test_the_tuning_is_resolved_at_load_as_data() -> None:
    """The `rotors` tuning changes constants only: the packed arrays of a case hold the
    parameters as flown (the tuning resolved for the actuation), the laws stay the same."""
    from btsmc.batch.api import make_cases
    from btsmc.batch.pack import pack
    from btsmc.controllers import btsmc_law

    def k_of(data: dict) -> float:
        packed = pack(make_cases([scenario_with(BASE, {"duration": 0.01, **data})]))
        return float(packed.bt_params[0, 3, btsmc_law.K])  # the z channel's reaching gain

    assert k_of({"actuation": "ideal"}) == 100.0  # Section 4's
    assert k_of({"actuation": "rotors"}) == 10.0  # BTSMCParams.ROTORS_TUNING
    assert k_of({"actuation": "rotors", "controller.params.tuning": "paper"}) == 100.0
    assert k_of({"actuation": "rotors", "controller.params.k": 30.0}) == 30.0  # as written
    smc = pack(make_cases([scenario_with(BASE, {"actuation": "rotors", "controller.type": "smc"})]))
    assert smc.gains[0, 12] == 1.0  # switching `sat` (SMCParams.ROTORS_TUNING)


def test_kept_samples_are_the_metrics_samples() -> None:
    sc = scenario_with(BASE, {"duration": 0.0502, "control_period": 0.0002, "log": {"rate": 1000}})
    result = run_batch([sc], keep=("t", "x", "ref", "u"))
    s = result.samples[0]
    n_control = math.ceil(sc.n_steps / sc.control_substeps)
    assert s["t"].shape == (math.ceil(n_control / sc.log_substeps),)
    assert s["x"].shape == s["ref"].shape == s["u"].shape == (len(s["t"]), 4)
    assert s["t"][1] == pytest.approx(sc.control_period_s * sc.log_substeps)
    final = result.results[0].metrics["final_abs_error"]
    # the last control sample is logged here (n_control - 1 is a multiple of log_substeps)
    assert (n_control - 1) % sc.log_substeps == 0
    assert abs(s["x"][-1, 3] - s["ref"][-1, 3]) == final["z"]
    rec = MemoryRecorder()  # the per-case loop's log holds the same samples
    simulate(sc, recorders=[rec])
    assert (s["t"] == rec.t).all() and (s["x"] == rec.x).all()
    assert (s["ref"] == rec.ref).all() and (s["u"] == rec.u_cmd).all()


def test_a_failing_case_gets_the_per_case_message() -> None:
    bad = scenario_with(
        BASE,
        {
            "duration": 0.05,
            "disturbances": [{"channel": "z", "type": "step", "start": 0.01, "magnitude": 1e6}],
            "limits": dict.fromkeys(("tilt_deg", "attitude_error", "z_error", "speed", "rate")),
        },
    )
    good = scenario_with(BASE, {"duration": 0.05})
    result = run_batch([good, bad, good], keep=())
    assert result.rerun == [1]
    ref = simulate(bad)
    assert ref.status == "failed" and "z_rate" in ref.message
    assert result.results[1].message == ref.message
    _assert_same(result.results[1], ref)
    _assert_same(result.results[2], simulate(good))


def test_a_stop_leaves_cases_interrupted() -> None:
    sc = scenario_with(BASE, {"duration": 1.0})
    result = run_batch([sc, sc], keep=(), should_stop=lambda: True)
    assert [r.status for r in result.results] == ["interrupted", "interrupted"]
    assert all(r.steps < sc.n_steps for r in result.results)


def _sweep(tmp_path: Path, plant: str) -> Path:
    doc = {
        "version": 1,
        "name": f"batch-{plant}",
        "base": str(BASE),
        "overrides": {"duration": 0.15, "plant": plant, "disturbances": DISTURBANCES, **HARD},
        "grid": {
            "controller.type": ["btsmc", "smc", "pid"],
            "actuation": ["ideal", "rotors"],
            "mixer.allocation": ["priority", "clip"],
        },
        "random": {
            "vehicle.motor_time_constant_s": {"distribution": "uniform", "low": 0.0, "high": 0.03},
            "vehicle.mass_scale": {"distribution": "uniform", "low": 0.8, "high": 1.2},
            "vehicle.drag_scale": {"distribution": "loguniform", "low": 0.5, "high": 2.0},
        },
        "samples": 2,
        "seed": 11,
        "controller_model": "plant" if plant == "mujoco" else "nominal",
    }
    path = tmp_path / "sweep.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


def _comparable(row: dict) -> dict:
    out = {k: v for k, v in row.items() if k != "_wall_s"}
    out["_json"] = {k: v for k, v in row["_json"].items() if k != "wall_s"}
    return out


@pytest.mark.parametrize("plant", ["analytic", "mujoco"])
def test_engine_rows_equal_the_pool_rows(tmp_path: Path, plant: str) -> None:
    sweep = load_sweep(_sweep(tmp_path, plant))
    rows: list[dict] = []
    run_tasks(sweep.tasks, rows.append, None)
    rows.sort(key=lambda r: r["case"])
    assert [r["case"] for r in rows] == [t.case for t in sweep.tasks]
    for task, row in zip(sweep.tasks, rows, strict=True):
        assert _comparable(row) == _comparable(run_case(task))
    assert {r["status"] for r in rows} == {"ok", "lost"}  # PID's 2 m climb is lost on `ideal`
    assert max(r["saturation_share.any_rotor"] for r in rows) > 0.5


def test_engine_names_what_it_leaves_to_the_pool(tmp_path: Path) -> None:
    task = load_sweep(_sweep(tmp_path, "analytic")).tasks[0]
    assert unsupported(task) is None
    with_log = CaseTask(**{**task.__dict__, "mcap_dir": str(tmp_path)})
    assert "MCAP" in (unsupported(with_log) or "")
    rows: list[dict] = []
    run_tasks([with_log], rows.append, None)  # flown per case, its log written
    assert rows[0]["status"] == "ok" and Path(rows[0]["_json"]["log"]).is_file()


def test_the_batch_implements_every_feature_of_the_loop() -> None:
    from btsmc.batch.features import unknown_features

    # a feature added to the loop (scenario field, vehicle or controller parameter, mixer
    # option, controller hook) must be ported to btsmc/batch/ and named in features.py
    assert unknown_features() == ()


def test_an_unknown_feature_sends_every_case_to_the_per_case_loop(monkeypatch) -> None:
    import btsmc.batch.api as api

    monkeypatch.setattr(api, "unknown_features", lambda: ("mixer option 'allocation'",))
    sc = scenario_with(BASE, {"duration": 0.02, "actuation": "rotors"})
    assert "allocation" in (api.supported(sc) or "")
    result = run_batch([sc, sc], keep=())
    assert result.per_case == [0, 1] and result.rerun == []
    _assert_same(result.results[0], simulate(sc))


@pytest.mark.parametrize(
    "changes",
    [
        {},
        {"mass_scale": 1.1, "inertia_x_scale": 0.9},
        VEHICLES[2],
        {"motor_time_constant_s": 0.02},
        {"mass_scale": 1.2, "motor_time_constant_s": 0.0},
    ],
)
def test_cached_variants_are_make_variant(changes: dict) -> None:
    import numpy as np

    from btsmc.variants import cached_variant as variant

    for _ in range(2):  # the second from the cache
        got, want = variant(DEFAULT_MODEL, changes), make_variant(DEFAULT_MODEL, changes)
        assert got.vehicle == want.vehicle
        for field in ("body_mass", "body_inertia", "numeric_data", "numeric_adr", "actuator_gear"):
            assert np.array_equal(getattr(got.model, field), getattr(want.model, field))
