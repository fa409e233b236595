"""The `ekf` estimator (btsmc/sensing/ekf.py, docs/sensing.md#the-ekf) against the field's own
tool, the `ahrs` package's EKF, on one recorded IMU stream; its heading and altimeter updates on
a still vehicle; its noise defaults from the sensors' figures; its numba cache key; and the
bundled sensed scenario flown through it by the three controllers."""

from __future__ import annotations

import math

import numpy as np
import pytest
from ahrs.filters import EKF

from btsmc.rotations import euler_from_quat
from btsmc.sensing import ekf as E
from btsmc.sensing.ekf_plan import ekf_noises
from btsmc.sensing.filters import F_QW, F_Z, filter_output
from btsmc.sensing.pipeline import Sensing, sensing_plan
from btsmc.sensing.spec import EstimatorSpec, ImuSpec, ScalarSensorSpec, SensorsSpec
from btsmc.sensing.step import P_EKF
from tests.helpers import ROOT
from tests.unit.test_sensing import _recorded_stream, _still_state

G = 9.81


def test_attitude_ekf_agrees_with_ahrs_ekf_on_one_recorded_stream() -> None:
    """Without a heading, the attitude EKF is ahrs.filters.EKF without a magnetometer (frame
    'NED': its gravity reference a_ref = e_z is our specific force at rest, a/|a| = R^T e_z):
    on the same stream, from the same start and covariance, the quaternions and covariances
    agree to 1e-9. The equations are the same; the two differ in the order of floating-point
    operations (ahrs inverts the 3 x 3 innovation covariance, ours takes the accelerometer's
    three axes one at a time, which is the same update in exact arithmetic), and the filter
    contracts, so the rounding differences (3e-12 measured) do not grow."""
    dt, n = 1e-3, 20_000
    truth, gyr, acc = _recorded_stream(n, dt)
    gyro_var, accel_var = 0.005**2, (0.05 / G) ** 2
    theirs = EKF(frequency=1.0 / dt, var_gyr=gyro_var, var_acc=accel_var, frame="NED")
    q_theirs = truth[0].copy()
    f = np.zeros(E.ESTIMATOR_COLS)
    f[F_QW : F_QW + 4] = truth[0]
    E.ekf_start(f, 1.0, 0.0, 0.0, 0.0)  # ahrs's default P = I
    assert np.array_equal(theirs.P, np.identity(4))
    worst_q = worst_p = 0.0
    for k in range(1, n):
        q_theirs = theirs.update(q_theirs, gyr[k], acc[k], dt=dt)
        E.ekf_predict(f, *gyr[k], gyro_var, dt)
        E.ekf_accel_update(f, *acc[k], accel_var)
        worst_q = max(worst_q, float(np.max(np.abs(f[F_QW : F_QW + 4] - q_theirs))))
        worst_p = max(worst_p, float(np.max(np.abs(f[E.E_P : E.E_P + 16] - theirs.P.ravel()))))
    assert worst_q < 1e-9 and worst_p < 1e-9
    # and the filter tracks the truth's tilt (a filter that agrees with ahrs by doing nothing
    # fails); yaw is unobserved without a heading, in both
    w, x, y, z = f[F_QW : F_QW + 4]
    tw, tx, ty, tz = truth[-1]
    ours, true = euler_from_quat(x, y, z, w), euler_from_quat(tx, ty, tz, tw)
    assert np.max(np.abs(np.array(ours[:2]) - np.array(true[:2]))) < 0.02


SENSORS = SensorsSpec(
    imu=ImuSpec(),
    altimeter=ScalarSensorSpec(noise_std=0.02),
    heading=ScalarSensorSpec(noise_std=0.01),
    latency=0.002,
)


def test_the_ekf_tracks_a_still_vehicle_and_learns_its_accelerometer_bias() -> None:
    """Level at z = 1 m, yaw 0.3 rad, with the accelerometer trusted for what it is on a still
    vehicle (accel_motion_noise 0: no acceleration of its own): the tilt converges, the heading
    update holds yaw and the altimeter z; the learnt vertical accelerometer bias stays small."""
    dt = 1e-3
    still = EstimatorSpec(type="ekf", accel_motion_noise=0.0)
    sensing = Sensing(SENSORS, still, dt, 1, G, 11)
    seen = [sensing(n, _still_state(n, dt, 0.3)) for n in range(4000)]
    assert all(s is not None for s in seen)  # a control step every physics step
    est = filter_output(sensing.filt, sensing.seen)
    assert abs(est[0]) < 5e-3 and abs(est[1]) < 5e-3
    assert est[2] == pytest.approx(0.3, abs=0.005)
    assert sensing.filt[F_Z] == pytest.approx(1.0, abs=0.02)
    quat = sensing.filt[F_QW : F_QW + 4]
    assert np.linalg.norm(quat) == pytest.approx(1.0, abs=1e-12)  # normalised after updates
    p = sensing.filt[E.E_P : E.E_P + 16].reshape(4, 4)
    assert np.all(np.linalg.eigvalsh(0.5 * (p + p.T)) > -1e-15)  # a covariance still
    rmse = sensing.metrics()["estimation_rmse"]
    assert 0.0 < rmse["z"] < 0.02 and rmse["psi"] < 0.01
    assert abs(sensing.filt[E.E_BZ]) < 0.05


def test_the_ekf_noises_default_to_the_sensors_figures() -> None:
    dt_imu = 1e-3
    var = sensing_plan(SENSORS, EstimatorSpec(type="ekf"), dt_imu, G)[P_EKF:]
    imu = SENSORS.imu
    gyro = imu.gyro_noise_density / math.sqrt(dt_imu)
    accel = imu.accel_noise_density / math.sqrt(dt_imu)
    motion = EstimatorSpec().accel_motion_noise
    assert var[E.V_GYRO] == pytest.approx(gyro**2, rel=1e-12)
    assert var[E.V_ACCEL] == pytest.approx((accel**2 + motion**2) / G**2, rel=1e-12)
    assert var[E.V_HEADING] == pytest.approx(0.01**2, rel=1e-12)
    assert var[E.V_ALT] == pytest.approx(0.02**2, rel=1e-12)
    assert var[E.V_VERTICAL] == pytest.approx(accel**2, rel=1e-12)
    assert var[E.V_BIAS] == pytest.approx(imu.accel_bias_random_walk**2 * dt_imu)
    given = EstimatorSpec(type="ekf", heading_noise=0.05, altitude_noise=0.1)
    var = sensing_plan(SENSORS, given, dt_imu, G)[P_EKF:]
    assert var[E.V_HEADING] == pytest.approx(0.05**2)
    assert var[E.V_ALT] == pytest.approx(0.1**2)
    # without an altimeter the position sensor is the z source, and named as such
    no_alt = SENSORS.model_copy(update={"altimeter": None, "position": ScalarSensorSpec()})
    assert ekf_noises(no_alt, EstimatorSpec(type="ekf"), dt_imu)["altitude_noise"] == (
        0.0,
        "sensors.position.noise_std",
    )
    # the complementary filter's plan is as it was: no ekf column is set
    comp = sensing_plan(SENSORS, EstimatorSpec(type="complementary"), dt_imu, G)
    assert not np.any(comp[P_EKF:])


def test_the_ekf_is_in_the_batch_kernels_cache_key() -> None:
    from btsmc.batch.cache import kernel_sources

    assert ROOT / "btsmc" / "sensing" / "ekf.py" in kernel_sources()


@pytest.mark.slow
def test_the_bundled_sensed_scenario_flies_through_the_ekf_as_well_as_the_complementary() -> None:
    """scenarios/rotors_sensors.yaml (MuJoCo, 10 s) with `estimator: {type: ekf}`: PID, SMC and
    BTSMC end ok, and the EKF's estimation RMSE of phi, theta, psi and z is at most twice the
    complementary filter's on the same run (measured: 0.42x to 1.01x)."""
    from btsmc.batch.api import run_batch
    from btsmc.scenario import load_scenario

    base = load_scenario(ROOT / "scenarios" / "rotors_sensors.yaml")
    cases = [
        base.with_overrides(controller=c).derive(**{"estimator.type": e})
        for c in ("pid", "smc", "btsmc")
        for e in ("complementary", "ekf")
    ]
    result = run_batch(cases, keep=())
    assert result.per_case == [] and result.rerun == []
    for i in range(0, len(cases), 2):
        comp, ekf = result.results[i], result.results[i + 1]
        assert comp.status == ekf.status == "ok", cases[i].controller
        for channel in ("phi", "theta", "psi", "z"):
            ours = ekf.metrics["estimation_rmse"][channel]
            theirs = comp.metrics["estimation_rmse"][channel]
            assert 0.0 < ours <= 2.0 * theirs, (cases[i].controller, channel, ours, theirs)
