"""The `sensors:` and `estimator:` scenario blocks (docs/sensing.md, docs/scenarios.md#sensors).

Both are absent by default: the controller then reads the true state, as in the paper.
Noise parameters follow the field's conventions (Kalibr, PX4/Gazebo): a white-noise density
[unit/sqrt(Hz)] discretised as sigma_d = density / sqrt(dt_sample), a bias random walk
[unit/s/sqrt(Hz)] as sigma_b = rw * sqrt(dt_sample) (btsmc/sensing/noise.py).
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, Field

from btsmc.errors import STRICT

Rate = Annotated[float, Field(gt=0.0)]
NonNegative = Annotated[float, Field(ge=0.0)]
Positive = Annotated[float, Field(gt=0.0)]


class ImuSpec(BaseModel):
    """Body-frame gyro [rad/s] and accelerometer (specific force) [m/s^2] at `rate` [Hz]; the
    defaults are a consumer MEMS grade (docs/sensing.md#typical-values)."""

    model_config = STRICT
    rate: Rate = 1000.0
    """sample rate [Hz], at most the control rate"""
    gyro_noise_density: NonNegative = 1.7e-4
    """rad/s/sqrt(Hz)"""
    gyro_bias_random_walk: NonNegative = 2.0e-5
    """rad/s^2/sqrt(Hz)"""
    accel_noise_density: NonNegative = 2.0e-3
    """m/s^2/sqrt(Hz)"""
    accel_bias_random_walk: NonNegative = 3.0e-3
    """m/s^3/sqrt(Hz)"""


class ScalarSensorSpec(BaseModel):
    """A sensor of one (or three) values with white noise of `noise_std` per sample."""

    model_config = STRICT
    rate: Rate = 50.0
    """sample rate [Hz], at most the control rate"""
    noise_std: NonNegative = 0.0
    """standard deviation of one sample's white noise (m or rad)"""


class SensorsSpec(BaseModel):
    """What the vehicle senses (docs/sensing.md). Left out: the sensor is absent."""

    model_config = STRICT
    imu: ImuSpec | None = None
    """body-frame gyro [rad/s] and accelerometer [m/s^2]"""
    altimeter: ScalarSensorSpec | None = None
    """height z [m] (barometer or range finder)"""
    heading: ScalarSensorSpec | None = None
    """yaw psi [rad] (magnetometer or motion capture yaw)"""
    position: ScalarSensorSpec | None = None
    """world position [m] (motion capture)"""
    latency: NonNegative = 0.0
    """from measurement to controller [s], a whole number of physics steps"""


class EstimatorSpec(BaseModel):
    """The filter between the sensors and the controller (docs/sensing.md#estimators)."""

    model_config = STRICT
    type: Literal["truth", "complementary", "ekf"] = "truth"
    """`complementary` (Mahony's attitude filter and a z observer), `ekf` (an extended Kalman
    filter on the quaternion and a Kalman filter on z) or `truth` (the controller reads the
    true state, the sensors are only logged)"""
    attitude_gain: NonNegative = 0.02
    """Mahony's proportional gain k_P [rad/s per unit of error]"""
    bias_gain: NonNegative = 0.002
    """Mahony's integral gain k_I (gyro bias) [rad/s^2 per unit of error]"""
    heading_gain: NonNegative = 1.0
    """weight of the heading error against the tilt error in the correction"""
    altitude_bandwidth: Rate = 2.0
    """crossover of the z filter between altimeter and accelerometer [rad/s]"""
    gyro_noise: Positive | None = None
    """ekf: std of one gyro sample's noise, the attitude's process noise [rad/s]; default:
    sensors.imu.gyro_noise_density / sqrt(IMU period)"""
    accel_noise: Positive | None = None
    """ekf: std of one accelerometer sample's error about gravity [m/s^2]; default:
    sensors.imu.accel_noise_density / sqrt(IMU period)"""
    accel_motion_noise: NonNegative = 25.0
    """ekf: the vehicle's own acceleration, which the accelerometer reads beside gravity, taken
    as more white noise on each sample [m/s^2] (added in quadrature to accel_noise); 0: the
    accelerometer's noise figure alone"""
    heading_noise: Positive | None = None
    """ekf: std of one heading reading [rad]; default: sensors.heading.noise_std"""
    altitude_noise: Positive | None = None
    """ekf: std of one altimeter reading [m]; default: sensors.altimeter.noise_std (without
    an altimeter: sensors.position.noise_std)"""
    vertical_accel_noise: Positive | None = None
    """ekf: std of the vertical specific force per IMU sample, the z filter's process noise
    [m/s^2]; default: sensors.imu.accel_noise_density / sqrt(IMU period)"""
    vertical_bias_walk: NonNegative | None = None
    """ekf: the random walk of the vertical accelerometer bias the z filter estimates
    [m/s^3/sqrt(Hz)]; default: sensors.imu.accel_bias_random_walk"""
