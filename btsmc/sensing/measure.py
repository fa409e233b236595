"""What each sensor reads from the true state (docs/sensing.md#sensor-models).

A sensor samples every k-th physics step and its reading is held until the next sample. The
draws of one physics step are one row of SENSOR_DRAWS standard normals (columns D_*), from the
run's own sensor generator (btsmc/sensing/pipeline.py), drawn whether a sensor samples or not, so
that two controllers flown on one scenario see the same noise.

Plain functions over floats and numpy rows, registered with numba (`register_jitable`) so that
the batch compiles this very source.
"""

from __future__ import annotations

import math

import numpy as np
from numba.extending import register_jitable

# one physics step's draws: gyro white (3), gyro bias walk (3), accel white (3), accel bias walk
# (3), altimeter, heading, position (3)
D_GYRO, D_GYRO_WALK, D_ACCEL, D_ACCEL_WALK, D_ALT, D_HEADING, D_POSITION = 0, 3, 6, 9, 12, 13, 14
SENSOR_DRAWS = 17

# the held readings as one row: gyro (p, q, r) [rad/s], accelerometer (specific force, body)
# [m/s^2], altimeter z [m], heading psi [rad], position (x, y, z) [m]
M_GYRO, M_ACCEL, M_ALT, M_HEADING, M_POSITION = 0, 3, 6, 7, 8
MEASUREMENT_COLS = 11

# the IMU's true biases: gyro (3) [rad/s], accelerometer (3) [m/s^2]
B_GYRO, B_ACCEL = 0, 3
BIAS_COLS = 6


@register_jitable
def to_body(
    x: float, y: float, z: float, w: float, vx: float, vy: float, vz: float
) -> tuple[float, float, float]:
    """R^T v: the world vector v in the body frame of the unit quaternion (x, y, z, w), body to
    world (docs/model.md#frames-and-conventions)."""
    # v - 2 w (u x v) + 2 u x (u x v), u = (x, y, z)
    cx = y * vz - z * vy
    cy = z * vx - x * vz
    cz = x * vy - y * vx
    return (
        vx - 2.0 * w * cx + 2.0 * (y * cz - z * cy),
        vy - 2.0 * w * cy + 2.0 * (z * cx - x * cz),
        vz - 2.0 * w * cz + 2.0 * (x * cy - y * cx),
    )


@register_jitable
def sample_imu(
    quat_xyzw: tuple[float, float, float, float],
    body_rates: tuple[float, float, float],
    accel_world: tuple[float, float, float],
    gravity_m_s2: float,
    sigmas: tuple[float, float, float, float],
    bias: np.ndarray,
    draws: np.ndarray,
    out: np.ndarray,
) -> None:
    """One IMU sample into out[M_GYRO:M_GYRO+3] and out[M_ACCEL:M_ACCEL+3].

    The biases in `bias` (BIAS_COLS) first take their random-walk step, then
    gyro = omega_body + b_g + sigma_g n, accel = R^T (p_ddot - g_vec) + b_a + sigma_a n with
    g_vec = (0, 0, -g) (specific force). `sigmas`: the discrete (gyro white, gyro walk, accel
    white, accel walk) standard deviations (btsmc/sensing/noise.py)."""
    s_g, s_gw, s_a, s_aw = sigmas
    x, y, z, w = quat_xyzw
    fx, fy, fz = to_body(x, y, z, w, accel_world[0], accel_world[1], accel_world[2] + gravity_m_s2)
    for i in range(3):
        bias[B_GYRO + i] += s_gw * draws[D_GYRO_WALK + i]
        bias[B_ACCEL + i] += s_aw * draws[D_ACCEL_WALK + i]
        out[M_GYRO + i] = body_rates[i] + bias[B_GYRO + i] + s_g * draws[D_GYRO + i]
    out[M_ACCEL] = fx + bias[B_ACCEL] + s_a * draws[D_ACCEL]
    out[M_ACCEL + 1] = fy + bias[B_ACCEL + 1] + s_a * draws[D_ACCEL + 1]
    out[M_ACCEL + 2] = fz + bias[B_ACCEL + 2] + s_a * draws[D_ACCEL + 2]


@register_jitable
def sample_scalars(
    which: int,
    z_m: float,
    psi_rad: float,
    position_m: tuple[float, float, float],
    noise_std: float,
    draws: np.ndarray,
    out: np.ndarray,
) -> None:
    """One sample of the altimeter (which 0: z + sigma n), the heading (1: psi + sigma n) or the
    position (2: each axis + sigma n) into its columns of `out`."""
    if which == 0:
        out[M_ALT] = z_m + noise_std * draws[D_ALT]
    elif which == 1:
        out[M_HEADING] = psi_rad + noise_std * draws[D_HEADING]
    else:
        for i in range(3):
            out[M_POSITION + i] = position_m[i] + noise_std * draws[D_POSITION + i]


@register_jitable
def finite_difference(
    v_now: tuple[float, float, float], v_before: tuple[float, float, float], dt_s: float
) -> tuple[float, float, float]:
    """The mean acceleration over the last physics step, (v_n - v_(n-1)) / dt [m/s^2]: the
    p_ddot the accelerometer senses on either plant (docs/sensing.md#accelerometer)."""
    inv = 1.0 / dt_s
    return (
        (v_now[0] - v_before[0]) * inv,
        (v_now[1] - v_before[1]) * inv,
        (v_now[2] - v_before[2]) * inv,
    )


TWO_PI = 2.0 * math.pi


@register_jitable
def wrap_angle(angle: float) -> float:
    """`angle` [rad] wrapped into [-pi, pi): (angle + pi) % 2 pi - pi, Python's float
    remainder. Within one turn of the range it needs no fmod: the remainder of a in (0, 2 pi)
    is a itself and of a in (-2 pi, 0) is a + 2 pi (fmod is exact there; Python adds the
    divisor to a remainder of the other sign), the same floats."""
    a = angle + math.pi
    if 0.0 < a < TWO_PI:
        return a - math.pi
    if -TWO_PI < a < 0.0:
        return (a + TWO_PI) - math.pi
    return a % TWO_PI - math.pi
