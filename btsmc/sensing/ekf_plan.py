"""The `ekf` estimator's noise figures from the scenario (docs/sensing.md#the-ekf): each one the
`estimator:` key when the file gives it, else the sensor's own figure (the IMU's noise densities
discretised at its sample period, btsmc/sensing/noise.py; the heading's and the altimeter's
noise_std), and the plan columns btsmc/sensing/step.py hands to the filter.
"""

from __future__ import annotations

import numpy as np

from btsmc.sensing.ekf import V_ACCEL, V_ALT, V_BIAS, V_GYRO, V_HEADING, V_VERTICAL
from btsmc.sensing.noise import walk_sigma, white_sigma
from btsmc.sensing.spec import EstimatorSpec, SensorsSpec
from btsmc.sensing.step import P_EKF

EKF_NOISES = (
    "gyro_noise",
    "accel_noise",
    "heading_noise",
    "altitude_noise",
    "vertical_accel_noise",
)
"""the `estimator:` keys of the ekf's noise standard deviations"""


def ekf_noises(
    sensors: SensorsSpec, estimator: EstimatorSpec, imu_period_s: float
) -> dict[str, tuple[float, str]]:
    """{key: (standard deviation, where it comes from)} for each EKF_NOISES key present: the
    file's `estimator.<key>`, else the sensor figure it defaults to (the dotted field named)."""
    imu, heading = sensors.imu, sensors.heading
    z_source = sensors.altimeter if sensors.altimeter is not None else sensors.position
    z_name = "altimeter" if sensors.altimeter is not None else "position"
    derived: dict[str, tuple[float, str]] = {}
    if imu is not None:
        gyro = white_sigma(imu.gyro_noise_density, imu_period_s)
        accel = white_sigma(imu.accel_noise_density, imu_period_s)
        derived["gyro_noise"] = (gyro, "sensors.imu.gyro_noise_density")
        derived["accel_noise"] = (accel, "sensors.imu.accel_noise_density")
        derived["vertical_accel_noise"] = (accel, "sensors.imu.accel_noise_density")
    if heading is not None:
        derived["heading_noise"] = (heading.noise_std, "sensors.heading.noise_std")
    if z_source is not None:
        derived["altitude_noise"] = (z_source.noise_std, f"sensors.{z_name}.noise_std")
    out = {}
    for key in EKF_NOISES:
        given = getattr(estimator, key)
        if given is not None:
            out[key] = (float(given), f"estimator.{key}")
        elif key in derived:
            out[key] = derived[key]
    return out


def fill_ekf_plan(
    plan: np.ndarray,
    sensors: SensorsSpec,
    estimator: EstimatorSpec,
    imu_period_s: float,
    gravity_m_s2: float,
) -> None:
    """The ekf's variances into `plan` (the accelerometer's as the variance of one axis of the
    unit vector a/|a|: (accel_noise^2 + accel_motion_noise^2) / g^2)."""
    noises = ekf_noises(sensors, estimator, imu_period_s)
    var = plan[P_EKF:]  # a view: the ekf's V_* columns
    for key, col, scale in (
        ("gyro_noise", V_GYRO, 1.0),
        ("accel_noise", V_ACCEL, 1.0 / gravity_m_s2),
        ("heading_noise", V_HEADING, 1.0),
        ("altitude_noise", V_ALT, 1.0),
        ("vertical_accel_noise", V_VERTICAL, 1.0),
    ):
        if key in noises:
            std = noises[key][0] * scale
            var[col] = std * std
    motion = estimator.accel_motion_noise / gravity_m_s2
    var[V_ACCEL] += motion * motion
    walk = estimator.vertical_bias_walk
    if walk is None:
        walk = sensors.imu.accel_bias_random_walk if sensors.imu is not None else 0.0
    step = walk_sigma(walk, imu_period_s)
    var[V_BIAS] = step * step


def ekf_noise_problem(
    sensors: SensorsSpec, estimator: EstimatorSpec, imu_period_s: float
) -> tuple[tuple[str, ...], str] | None:
    """The first ekf noise that is zero (a sensor figure it defaults to is 0: a Kalman filter
    needs every noise > 0), as (the field's path, what is wrong), or None. A negative or zero
    `estimator.<key>` is refused by the format itself (btsmc/sensing/spec.py)."""
    for key, (std, source) in ekf_noises(sensors, estimator, imu_period_s).items():
        if std <= 0.0:
            return (
                ("estimator", key),
                f"the ekf needs a noise > 0, and its default {source} is {std:g}; "
                f"give `estimator.{key}` > 0",
            )
    return None


EKF_ONLY = (*EKF_NOISES, "accel_motion_noise", "vertical_bias_walk")
"""the `estimator:` keys only the ekf reads"""
COMPLEMENTARY_ONLY = ("attitude_gain", "bias_gain", "heading_gain", "altitude_bandwidth")
"""the `estimator:` keys only the complementary filter reads"""


def foreign_key_problem(estimator: EstimatorSpec) -> tuple[tuple[str, ...], str] | None:
    """A key the file gives that the named estimator does not read (it would change nothing),
    as (the field's path, what is wrong), or None."""
    for key in sorted(estimator.model_fields_set):
        reader = (
            "ekf" if key in EKF_ONLY else "complementary" if key in COMPLEMENTARY_ONLY else None
        )
        if reader is not None and reader != estimator.type:
            return (
                ("estimator", key),
                f"is read only by the {reader} estimator, and this one is {estimator.type!r}",
            )
    return None
