"""The sensor models and the estimator against the field's own tools: the Allan deviation of a
long simulated IMU stream (allantools) gives back the configured noise density and bias random
walk, and the attitude filter agrees with the `ahrs` package's Mahony filter on one recorded
stream; the timing (hold, latency) and the seeding (common random numbers, a stream of its own)."""

from __future__ import annotations

import math

import allantools
import numba
import numpy as np
import pytest
from ahrs.filters import Mahony

from btsmc.rotations import euler_from_quat
from btsmc.sensing.filters import F_QW, FILTER_COLS, filter_output, mahony_update
from btsmc.sensing.measure import (
    BIAS_COLS,
    M_ACCEL,
    M_GYRO,
    M_HEADING,
    MEASUREMENT_COLS,
    SENSOR_DRAWS,
    sample_imu,
    to_body,
)
from btsmc.sensing.noise import walk_sigma, white_sigma
from btsmc.sensing.pipeline import Sensing, sensor_generator
from btsmc.sensing.spec import EstimatorSpec, ImuSpec, ScalarSensorSpec, SensorsSpec
from btsmc.state import State

G = 9.81


@numba.njit(cache=False)
def _still_stream(n: int, sigmas: tuple, seed: int) -> np.ndarray:  # pragma: no cover (numba)
    """n IMU samples of a vehicle at rest, level, through the compiled `sample_imu`."""
    np.random.seed(seed)
    bias = np.zeros(BIAS_COLS)
    out = np.zeros(MEASUREMENT_COLS)
    rows = np.zeros((n, 6))
    for k in range(n):
        draws = np.random.standard_normal(SENSOR_DRAWS)
        sample_imu(
            (0.0, 0.0, 0.0, 1.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), G, sigmas, bias, draws, out
        )
        rows[k, :] = out[M_GYRO : M_ACCEL + 3]
    return rows


def _allan(rate_hz: float, signal: np.ndarray, taus: np.ndarray) -> np.ndarray:
    _, adev, _, _ = allantools.oadev(signal, rate=rate_hz, data_type="freq", taus=taus)[:4]
    return np.asarray(adev)


@pytest.mark.parametrize("seed", [1, 2])
def test_allan_deviation_gives_back_the_noise_density_and_bias_random_walk(seed: int) -> None:
    rate = 100.0  # Hz
    dt = 1.0 / rate
    gyro_n, gyro_k = 2.0e-3, 1.0e-3  # rad/s/sqrt(Hz), rad/s^2/sqrt(Hz)
    accel_n, accel_k = 4.0e-3, 2.0e-3  # m/s^2/sqrt(Hz), m/s^3/sqrt(Hz)
    sigmas = (
        white_sigma(gyro_n, dt), walk_sigma(gyro_k, dt),
        white_sigma(accel_n, dt), walk_sigma(accel_k, dt),
    )  # fmt: skip
    rows = _still_stream(int(20_000 * rate), sigmas, seed)  # 20 000 s
    short = np.array([0.05, 0.1, 0.2])  # s: white noise dominates, adev = N / sqrt(tau)
    long = np.array([20.0, 30.0, 50.0, 80.0])  # s: the walk dominates, adev = K sqrt(tau/3)
    for axis, (n_true, k_true) in enumerate([(gyro_n, gyro_k)] * 3 + [(accel_n, accel_k)] * 3):
        signal = rows[:, axis] - (G if axis == 5 else 0.0)
        n_est = float(np.median(_allan(rate, signal, short) * np.sqrt(short)))
        k_est = float(np.median(_allan(rate, signal, long) / np.sqrt(long / 3.0)))
        assert n_est == pytest.approx(n_true, rel=0.2), (axis, n_est, n_true)
        assert k_est == pytest.approx(k_true, rel=0.2), (axis, k_est, k_true)


def _recorded_stream(n: int, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A tumbling vehicle's true quaternions (w, x, y, z) and its noisy gyro and accelerometer
    (gravity only), sampled every dt [s]."""
    rng = np.random.default_rng(3)
    q = np.array([1.0, 0.0, 0.0, 0.0])
    quats, gyr, acc = np.zeros((n, 4)), np.zeros((n, 3)), np.zeros((n, 3))
    for k in range(n):
        t = k * dt
        w = np.array([0.6 * math.sin(0.7 * t), 0.4 * math.cos(0.5 * t), 0.3])
        quats[k] = q
        x, y, z = to_body(q[1], q[2], q[3], q[0], 0.0, 0.0, G)
        gyr[k] = w + 0.005 * rng.standard_normal(3) + 0.01
        acc[k] = np.array([x, y, z]) + 0.05 * rng.standard_normal(3)
        qw, qx, qy, qz = q
        dq = 0.5 * np.array([
            -qx * w[0] - qy * w[1] - qz * w[2],
            qw * w[0] + qy * w[2] - qz * w[1],
            qw * w[1] - qx * w[2] + qz * w[0],
            qw * w[2] + qx * w[1] - qy * w[0],
        ])  # fmt: skip
        q = q + dt * dq
        q /= np.linalg.norm(q)
    return quats, gyr, acc


def test_attitude_filter_agrees_with_ahrs_mahony_on_one_recorded_stream() -> None:
    """Without a heading, the filter is Mahony's explicit complementary filter: on the same
    stream, from the same start, its quaternions equal ahrs.filters.Mahony's to 1e-9 (the two
    differ only in the order of floating-point operations, over 20 000 contracting steps)."""
    dt, n, k_p, k_i = 1e-3, 20_000, 1.0, 0.3
    truth, gyr, acc = _recorded_stream(n, dt)
    theirs = Mahony(frequency=1.0 / dt, k_P=k_p, k_I=k_i)
    q_theirs = truth[0].copy()
    f = np.zeros(FILTER_COLS)
    f[F_QW : F_QW + 4] = truth[0]
    worst = 0.0
    for k in range(1, n):
        q_theirs = theirs.updateIMU(q_theirs, gyr[k], acc[k], dt)
        mahony_update(f, *gyr[k], *acc[k], 0.0, 0.0, k_p, k_i, dt)
        worst = max(worst, float(np.max(np.abs(f[F_QW : F_QW + 4] - q_theirs))))
    assert worst < 1e-9
    # and the filter tracks the truth (a filter that agrees with ahrs by doing nothing fails)
    w, x, y, z = f[F_QW : F_QW + 4]
    tw, tx, ty, tz = truth[-1]
    ours, true = euler_from_quat(x, y, z, w), euler_from_quat(tx, ty, tz, tw)
    assert np.max(np.abs(np.array(ours[:2]) - np.array(true[:2]))) < 0.02


def _still_state(n: int, dt: float, psi: float) -> State:
    return State(
        n * dt, 0.0, 0.0, psi, 0.0, 0.0, 0.0, 1.0, 0.0, (0.0, 0.0, 1.0), (0.0, 0.0, 0.0),
        (0.0, 0.0, math.sin(psi / 2), math.cos(psi / 2)), (0.0, 0.0, 0.0), (0.0,) * 4,
    )  # fmt: skip


def test_a_sample_is_held_and_reaches_the_controller_latency_steps_later() -> None:
    dt, latency_steps, every = 1e-3, 3, 5
    sensors = SensorsSpec(
        imu=ImuSpec(gyro_noise_density=0.0, gyro_bias_random_walk=0.0,
                    accel_noise_density=0.0, accel_bias_random_walk=0.0),
        altimeter=ScalarSensorSpec(rate=1000.0),
        heading=ScalarSensorSpec(rate=1000.0 / every),
        latency=latency_steps * dt,
    )  # fmt: skip
    sensing = Sensing(sensors, EstimatorSpec(type="complementary"), dt, 1, G, 0)
    psi = [0.001 * n for n in range(40)]
    for n in range(40):
        sensing(n, _still_state(n, dt, psi[n]))
        taken = max(0, n - latency_steps)  # the reading the controller gets ...
        taken -= taken % every  # ... held since the heading's last sample
        assert sensing.seen[M_HEADING] == pytest.approx(psi[taken], abs=1e-15), n


def test_sensor_draws_are_their_own_stream_and_the_same_for_every_controller() -> None:
    a = sensor_generator(5).standard_normal(10)
    assert np.array_equal(a, sensor_generator(5).standard_normal(10))
    assert not np.array_equal(a, np.random.default_rng(5).standard_normal(10))  # disturbances'


def test_the_estimate_tracks_a_still_vehicle() -> None:
    dt = 1e-3
    sensors = SensorsSpec(
        imu=ImuSpec(), altimeter=ScalarSensorSpec(noise_std=0.02),
        heading=ScalarSensorSpec(noise_std=0.01), latency=0.002,
    )  # fmt: skip
    fast = EstimatorSpec(type="complementary", attitude_gain=1.0, bias_gain=0.1)
    sensing = Sensing(sensors, fast, dt, 1, G, 11)
    for n in range(3000):
        seen = sensing(n, _still_state(n, dt, 0.3))
    assert seen is not None
    est = filter_output(sensing.filt, sensing.seen)
    assert abs(est[0]) < 5e-3 and abs(est[1]) < 5e-3
    assert est[2] == pytest.approx(0.3, abs=0.01)
    assert est[6] == pytest.approx(1.0, abs=0.02)
    rmse = sensing.metrics()["estimation_rmse"]
    assert set(rmse) == {"phi", "theta", "psi", "phi_rate", "theta_rate", "psi_rate", "z", "z_rate"}
    assert 0.0 < rmse["z"] < 0.05


def _short(controller: str = "pid", **changes):
    from btsmc.scenario import load_scenario
    from tests.helpers import ROOT

    sc = load_scenario(ROOT / "scenarios" / "rotors_sensors.yaml")
    return sc.with_overrides(plant="analytic", controller=controller).derive(
        **{"duration": 0.5, **changes}
    )


def test_the_same_seed_gives_the_same_run_and_every_controller_the_same_noise() -> None:
    from btsmc.loop import build, run

    rigs = {c: build(_short(c)) for c in ("pid", "btsmc")}
    first = {c: run(rig).metrics for c, rig in rigs.items()}
    assert run(build(_short("pid"))).metrics == first["pid"]  # bit for bit
    # the IMU's bias walk depends on the draws alone: the same for both controllers
    assert np.array_equal(rigs["pid"].sensing.bias, rigs["btsmc"].sensing.bias)
    assert np.any(rigs["pid"].sensing.bias != 0.0)
    other = build(_short("pid", seed=8))
    run(other)
    assert not np.array_equal(other.sensing.bias, rigs["pid"].sensing.bias)


def test_sensors_leave_the_disturbance_draws_as_they_were() -> None:
    from btsmc.recorders.memory import MemoryRecorder
    from btsmc.simulation import simulate

    noise = [{"channel": "z", "type": "noise", "std": 0.5}]
    with_sensors = _short(disturbances=noise)
    without = with_sensors.derive(sensors=None, estimator=None)
    logged = []
    for sc in (with_sensors, without):
        rec = MemoryRecorder()
        simulate(sc, recorders=[rec])
        logged.append(rec.disturbance)
    assert np.array_equal(logged[0], logged[1]) and np.any(logged[0] != 0.0)


def test_a_sensed_log_holds_the_estimate_and_its_report_matches_the_run(tmp_path) -> None:
    from btsmc.report import report_log
    from btsmc.simulation import simulate
    from tests.helpers import first_messages

    result = simulate(_short(duration=0.2), log=tmp_path)
    report = report_log(result.log, figures=False)
    assert report.matches_run is True  # the tracking metrics; estimation_rmse is not replayed
    assert "estimation_rmse" in result.metrics and "estimation_rmse" not in report.metrics
    first = first_messages(result.log)
    estimate = first["/quad/estimate"]
    for c in ("phi", "theta", "psi", "z"):
        assert isinstance(getattr(estimate, c).error_rate, float)
    assert first["/quad/imu"].accel.z > 9.0  # specific force: about +g up, in hover
