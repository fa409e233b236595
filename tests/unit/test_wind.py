"""Wind (btsmc/wind/, docs/wind.md): the Dryden series against the MIL-spec spectra, the drag on
the airspeed in both plants, the seeded draws, the batch against the per-case loop, /quad/wind
in the log, and still air leaving every run as it was."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader
from scipy.signal import welch

from btsmc.batch import run_batch
from btsmc.loop import build, run
from btsmc.plants.analytic import AnalyticPlant
from btsmc.plants.base import InitialState
from btsmc.plants.mujoco_plant import MujocoPlant
from btsmc.recorders.mcap.writer import McapRecorder
from btsmc.simulation import simulate
from btsmc.state import Disturbance
from btsmc.sweep import load_sweep, run_case, scenario_with
from btsmc.sweep.batch_engine import run_tasks
from btsmc.vehicle import DEFAULT_MODEL, PROJECT_ROOT, load_model, vehicle_from_model
from btsmc.wind.dryden import (
    ALTITUDE_FLOOR_FT,
    FT_M,
    KT_M_S,
    intensities_m_s,
    scale_lengths_m,
    spectrum,
)
from btsmc.wind.field import WindField, gust_rows, wind_row
from btsmc.wind.spec import WindSpec

BASE = PROJECT_ROOT / "scenarios" / "paper_step.yaml"
VEHICLE = vehicle_from_model(load_model(DEFAULT_MODEL), DEFAULT_MODEL)
WINDY = {
    "mean": [3.0, 1.0, 0.2],
    "turbulence": {"model": "dryden", "intensity": "moderate"},
    "gusts": [{"start": 0.05, "duration": 0.1, "amplitude": [4.0, -1.0, 1.5]}],
}


def _field(wind: dict, timestep_s: float, seed: int = 0, altitude_m: float = 0.0) -> WindField:
    spec = WindSpec.model_validate(wind)
    return WindField(wind_row(spec, timestep_s, altitude_m), gust_rows(spec), seed)


def test_the_low_altitude_formulas_at_the_floor() -> None:
    h = ALTITUDE_FLOOR_FT
    lu, lv, lw = scale_lengths_m(0.5)  # below the floor: evaluated at 10 ft
    assert lw == pytest.approx(h * FT_M)
    assert lu == lv == pytest.approx(h / (0.177 + 0.000823 * h) ** 1.2 * FT_M)
    su, sv, sw = intensities_m_s("moderate", 0.5)
    assert sw == pytest.approx(0.1 * 30.0 * KT_M_S)
    assert su == sv == pytest.approx(sw / (0.177 + 0.000823 * h) ** 0.4)
    assert intensities_m_s("severe", 0.0)[2] == pytest.approx(3 * intensities_m_s("light", 0.0)[2])


def test_the_dryden_series_has_the_mil_spec_spectrum_per_axis() -> None:
    """Welch's PSD of a long series, averaged over eight log-spaced bands that span 0.1 to 10
    times each axis' corner frequency V / L, is within 30 % of Phi_u, Phi_v, Phi_w."""
    dt, airspeed, sigma = 0.05, 10.0, (1.0, 0.8, 0.5)
    wind = _field({"mean": [airspeed, 0.0, 0.0], "turbulence": {"sigma": list(sigma)}}, dt, 7)
    series = np.array([wind(n * dt) for n in range(2**19)])
    series[:, 0] -= airspeed
    lengths = scale_lengths_m(0.0)
    for axis in range(3):  # u along the mean wind (x), v across it (y), w up (z)
        f, psd = welch(series[:, axis], fs=1.0 / dt, nperseg=2**13)
        omega = 2.0 * np.pi * f
        corner = airspeed / lengths[axis]
        edges = corner * np.logspace(-1.0, 1.0, 9)
        for lo, hi in itertools.pairwise(edges):
            band = (omega >= lo) & (omega < hi)
            assert band.sum() >= 3
            # Welch's density is one-sided per Hz: Phi(omega) per rad/s times 2 pi
            want = np.mean(
                [
                    2 * np.pi * spectrum(axis, w, sigma[axis], lengths[axis], airspeed)
                    for w in omega[band]
                ]
            )
            ratio = psd[band].mean() / want
            assert 0.7 < ratio < 1.3, (axis, lo, hi, ratio)
        assert series[:, axis].std() == pytest.approx(sigma[axis], rel=0.1)


def test_a_gust_is_one_minus_cosine_and_the_mean_is_still_air_plus_it() -> None:
    wind = _field({"mean": [2.0, 0.0, 0.0], "gusts": WINDY["gusts"]}, 1e-3)
    assert wind(0.0) == (2.0, 0.0, 0.0)
    peak = wind(0.1)  # half way through the gust
    assert peak == pytest.approx((6.0, -1.0, 1.5))
    assert wind(0.075) == pytest.approx((2.0 + 2.0, -0.5, 0.75))
    assert wind(0.15) == (2.0, 0.0, 0.0)  # over at start + duration


def test_the_same_seed_gives_the_same_wind_and_another_seed_another() -> None:
    a, b, c = (_field(WINDY, 1e-3, seed) for seed in (3, 3, 4))
    wa = [a(n * 1e-3) for n in range(5000)]  # past one block of draws
    assert wa == [b(n * 1e-3) for n in range(5000)]
    assert wa != [c(n * 1e-3) for n in range(5000)]
    a.reset()
    assert [a(n * 1e-3) for n in range(5000)] == wa


def test_the_analytic_drag_acts_on_the_airspeed() -> None:
    """Eq. 12's drag -K_fd (p' - w): at rest, level, no thrust, a wind w gives m p'' = K_fd w
    (and gravity on z)."""
    plant = AnalyticPlant(VEHICLE, 1e-3)
    v = plant.vehicle
    plant.reset(InitialState(z=1.0), (0.0,) * 4)
    w = (3.0, -2.0, 0.5)
    rates = plant.derivative(plant._x, 0.0, (0.0, 0.0, 0.0), 0.0, Disturbance((0.0,) * 3, 0.0, w))
    kfd, m = v.translational_drag, v.mass_kg
    assert rates[3] * m == pytest.approx(-kfd[0] * (0.0 - w[0]), rel=1e-12)
    assert rates[4] * m == pytest.approx(-kfd[1] * (0.0 - w[1]), rel=1e-12)
    assert (rates[5] + v.gravity_m_s2) * m == pytest.approx(-kfd[2] * (0.0 - w[2]), rel=1e-9)
    still = plant.derivative(plant._x, 0.0, (0.0, 0.0, 0.0), 0.0, Disturbance((0.0,) * 3, 0.0))
    assert still[3] == still[4] == 0.0


def test_the_mujoco_drag_equals_the_analytic_drag() -> None:
    """The MuJoCo plant's qfrc_applied on the free joint's translational DOFs is the analytic
    plant's drag force m p'' for the same airspeed (the vehicle moving, in a wind)."""
    model = load_model(DEFAULT_MODEL)
    mj = MujocoPlant(model, 1e-4)
    an = AnalyticPlant(mj.vehicle, 1e-4)
    hover = mj.vehicle.hover_speed_rad_s
    mj.reset(InitialState(z=1.0, z_rate=0.3), (hover,) * 4)
    an.reset(InitialState(z=1.0, z_rate=0.3), (hover,) * 4)
    w = (3.0, -2.0, 0.5)
    dist = Disturbance((0.0,) * 3, 0.0, w)
    mj.step((0.0,) * 4, dist)  # the forces written before this step are still in qfrc_applied
    dof0 = mj._dof0
    drag = mj.data.qfrc_applied[dof0 : dof0 + 3].tolist()
    rates = an.derivative(an._x, 0.0, (0.0, 0.0, 0.0), 0.0, dist)
    m, g = an.vehicle.mass_kg, an.vehicle.gravity_m_s2
    analytic = (rates[3] * m, rates[4] * m, (rates[5] + g) * m)
    assert drag == pytest.approx(analytic, rel=1e-9)
    assert drag[0] == pytest.approx(mj.vehicle.translational_drag[0] * 3.0)


@pytest.mark.parametrize("plant", ["analytic", "mujoco"])
def test_the_batch_flies_wind_as_the_per_case_loop(plant: str) -> None:
    """Bit for bit: wind with turbulence and a gust, a mean wind alone, still air, in one block;
    the noise disturbance's draws stay those of a run without wind."""
    noise = [{"channel": "z", "type": "noise", "std": 0.5}]
    winds = [WINDY, {"mean": [0.0, 0.0, 1.0]}, None]
    scenarios = []
    for controller in ("btsmc", "pid"):
        for wind in winds:
            data = {
                "duration": 0.2,
                "plant": plant,
                "actuation": "rotors",
                "controller.type": controller,
                "disturbances": noise,
                "seed": len(scenarios),
            }
            if wind is not None:
                data["wind"] = wind
            scenarios.append(scenario_with(BASE, data))
    result = run_batch(scenarios, threads=2, keep=())
    assert result.per_case == [] and result.rerun == []
    for sc, got in zip(scenarios, result.results, strict=True):
        ref = simulate(sc)
        assert got.status == ref.status == "ok"
        assert got.steps == ref.steps
        assert got.metrics == ref.metrics, sc.spec.wind
    z_rmse = {r.metrics["rmse"]["z"] for r in result.results[:3]}
    assert len(z_rmse) == 3  # the winds changed the flight


def test_the_log_has_the_wind_only_when_the_run_has_wind(tmp_path) -> None:  # type: ignore[no-untyped-def]
    wind = {**WINDY, "gusts": [{"start": 0.002, "duration": 0.005, "amplitude": [1.0, 2.0, 3.0]}]}
    windy = scenario_with(BASE, {"duration": 0.01, "timestep": 1e-3, "wind": wind})
    still = scenario_with(BASE, {"duration": 0.01, "timestep": 1e-3})
    for sc, name in ((windy, "windy.mcap"), (still, "still.mcap")):
        rec = McapRecorder(tmp_path / name)
        assert run(build(sc), [rec]).status == "ok"
    expected = _field(wind, 1e-3, windy.seed)
    with open(tmp_path / "windy.mcap", "rb") as f:
        reader = make_reader(f)
        got = [m for _, ch, m in reader.iter_messages() if ch.topic == "/quad/wind"]
    assert len(got) == 10
    for n, msg in enumerate(got):
        x, y, z = np.frombuffer(msg.data[16:], dtype="<f8")
        assert (x, y, z) == expected(n * 1e-3)
        assert msg.log_time == round(n * 1e-3 * 1e9)
    with open(tmp_path / "still.mcap", "rb") as f:
        topics = {c.topic for c in make_reader(f).get_summary().channels.values()}
    assert "/quad/wind" not in topics and "/quad/tracking" in topics


def test_without_wind_the_rig_has_none_and_the_turbulence_needs_no_draws() -> None:
    still = scenario_with(BASE, {"duration": 0.01})
    assert still.wind() is None and build(still).wind is None
    mean_only = _field({"mean": [1.0, 0.0, 0.0]}, 1e-3)
    assert not mean_only.turbulent and mean_only(0.0) == (1.0, 0.0, 0.0)
    assert math.isclose(_field(WINDY, 1e-3).row[3], 3.0 / math.hypot(3.0, 1.0))


def test_a_sweep_over_wind_gives_the_batch_the_pool_rows(tmp_path) -> None:  # type: ignore[no-untyped-def]
    """`wind.*` keys by the sweep's dotted paths: the batch engine's rows equal the per-case
    pool's (btsmc/sweep/batch_engine.py against run_case)."""
    doc = {
        "version": 1,
        "name": "wind-sweep",
        "base": str(BASE),
        "overrides": {"duration": 0.1, "plant": "analytic", "actuation": "rotors", "wind": WINDY},
        "grid": {"wind.mean[0]": [0.0, 6.0], "controller.type": ["btsmc", "pid"]},
        "random": {"wind.turbulence.sigma[2]": {"distribution": "uniform", "low": 0.5, "high": 2}},
        "samples": 2,
        "seed": 5,
    }
    doc["overrides"]["wind"] = {**WINDY, "turbulence": {"sigma": [1.0, 1.0, 1.0]}}
    path = tmp_path / "sweep.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    sweep = load_sweep(path)
    assert len(sweep.tasks) == 8
    rows: list[dict] = []
    run_tasks(sweep.tasks, rows.append, None)
    rows.sort(key=lambda r: r["case"])
    for task, row in zip(sweep.tasks, rows, strict=True):
        want = run_case(task)
        assert row["status"] == want["status"] == "ok"
        for key in ("_wall_s", "_json"):
            row.pop(key), want.pop(key)
        assert row == want
    assert len({r["rmse.z"] for r in rows}) == 8  # every case flew its own wind


def test_horizontal_wind_leaves_the_analytic_channels_and_the_noise_draws_as_they_were() -> None:
    """Eq. 12's x, y rows feed no other row, and the wind draws from its own stream: a
    turbulent horizontal-only wind (sigma_w = 0) changes nothing the analytic run reports, its
    noise disturbance included, bit for bit; a vertical mean wind does change z."""
    noise = [
        {"channel": "z", "type": "noise", "std": 0.5},
        {"channel": "phi", "type": "noise", "std": 0.01},
    ]
    base = {"duration": 0.05, "plant": "analytic", "disturbances": noise, "seed": 9}
    flat = {"mean": [4.0, -2.0, 0.0], "turbulence": {"sigma": [2.0, 2.0, 0.0]}}
    still = simulate(scenario_with(BASE, base))
    windy = simulate(scenario_with(BASE, {**base, "wind": flat}))
    assert windy.metrics == still.metrics
    up = simulate(scenario_with(BASE, {**base, "wind": {"mean": [0.0, 0.0, 2.0]}}))
    assert up.metrics["rmse"]["z"] != still.metrics["rmse"]["z"]
