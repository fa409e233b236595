"""The complementary estimator: Mahony's explicit complementary filter on the attitude, with a
heading correction, and a second-order complementary filter on z (docs/sensing.md#estimators).

Attitude (Mahony, Hamel & Pflimlin, "Nonlinear Complementary Filters on the Special Orthogonal
Group", IEEE TAC 2008, Eq. 48, in quaternion form): with v = R^T e_z the expected direction of
the specific force in the body frame and a the accelerometer reading,

    e = a/|a| x v + k_h wrap(psi_meas - psi_hat) v
    b <- b - k_I e dt                       (the gyro bias, in the sign ahrs uses)
    Omega = gyro - b + k_P e
    q <- normalise(q + dt/2 q (x) (0, Omega))

z (a fixed-gain observer with both poles at -w_c): with a_z = (R a)_z - g and y the altimeter,

    z_hat <- z_hat + dt (v_hat + 2 w_c (y - z_hat))
    v_hat <- v_hat + dt (a_z + w_c^2 (y - z_hat))

The filter's state is one row (F_* columns); plain functions registered with numba
(`register_jitable`) so that the batch compiles this very source.
"""

from __future__ import annotations

import math

import numpy as np
from numba.extending import register_jitable

from btsmc.rotations import euler_from_quat, euler_rates_from_body, quat_from_euler, unwrap
from btsmc.sensing.measure import M_ACCEL, M_ALT, M_GYRO, M_HEADING, wrap_angle

# the filter's state: quaternion (w, x, y, z), the gyro bias term b (3) [rad/s], z_hat [m],
# v_hat [m/s], the last psi reported [rad] (the unwrap's reference)
F_QW, F_QX, F_QY, F_QZ, F_BIAS, F_Z, F_VZ, F_PSI = 0, 1, 2, 3, 4, 7, 8, 9
FILTER_COLS = 10


@register_jitable
def mahony_update(
    f: np.ndarray,
    gx: float,
    gy: float,
    gz: float,
    ax: float,
    ay: float,
    az: float,
    heading_weight: float,
    psi_meas: float,
    k_p: float,
    k_i: float,
    dt_s: float,
) -> None:
    """One step of the attitude filter (the module's equations) on f's quaternion and bias."""
    w, x, y, z = f[F_QW], f[F_QX], f[F_QY], f[F_QZ]
    ox, oy, oz = gx, gy, gz
    a_norm = math.sqrt(ax * ax + ay * ay + az * az)
    if a_norm > 0.0:
        # v = R^T e_z, the third row of R
        vx = 2.0 * (x * z - w * y)
        vy = 2.0 * (y * z + w * x)
        vz = 1.0 - 2.0 * (x * x + y * y)
        nx, ny, nz = ax / a_norm, ay / a_norm, az / a_norm
        ex = ny * vz - nz * vy
        ey = nz * vx - nx * vz
        ez = nx * vy - ny * vx
        if heading_weight > 0.0:
            psi_hat = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
            e_psi = heading_weight * wrap_angle(psi_meas - psi_hat)
            ex += e_psi * vx
            ey += e_psi * vy
            ez += e_psi * vz
        f[F_BIAS] += -k_i * ex * dt_s
        f[F_BIAS + 1] += -k_i * ey * dt_s
        f[F_BIAS + 2] += -k_i * ez * dt_s
        ox = gx - f[F_BIAS] + k_p * ex
        oy = gy - f[F_BIAS + 1] + k_p * ey
        oz = gz - f[F_BIAS + 2] + k_p * ez
    h = 0.5 * dt_s
    qw = w + h * (-x * ox - y * oy - z * oz)
    qx = x + h * (w * ox + y * oz - z * oy)
    qy = y + h * (w * oy - x * oz + z * ox)
    qz = z + h * (w * oz + x * oy - y * ox)
    n = math.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
    f[F_QW], f[F_QX], f[F_QY], f[F_QZ] = qw / n, qx / n, qy / n, qz / n


@register_jitable
def altitude_update(
    f: np.ndarray,
    ax: float,
    ay: float,
    az: float,
    z_meas: float,
    gravity_m_s2: float,
    bandwidth_rad_s: float,
    dt_s: float,
) -> None:
    """One step of the z filter (the module's equations) with f's current attitude."""
    w, x, y, z = f[F_QW], f[F_QX], f[F_QY], f[F_QZ]
    a_up = 2.0 * (x * z - w * y) * ax + 2.0 * (y * z + w * x) * ay
    a_up += (1.0 - 2.0 * (x * x + y * y)) * az
    e = z_meas - f[F_Z]
    z_hat = f[F_Z] + dt_s * (f[F_VZ] + 2.0 * bandwidth_rad_s * e)
    f[F_VZ] += dt_s * (a_up - gravity_m_s2 + bandwidth_rad_s * bandwidth_rad_s * e)
    f[F_Z] = z_hat


@register_jitable
def filter_start(f: np.ndarray, m: np.ndarray, heading: bool) -> None:
    """The filter's state from the first readings `m` (MEASUREMENT_COLS): roll and pitch from
    the accelerometer's tilt, yaw from the heading (0 without one), z from the altimeter, no
    z rate, no bias."""
    ax, ay, az = m[M_ACCEL], m[M_ACCEL + 1], m[M_ACCEL + 2]
    phi = math.atan2(ay, az)
    theta = math.atan2(-ax, math.sqrt(ay * ay + az * az))
    psi = m[M_HEADING] if heading else 0.0
    x, y, z, w = quat_from_euler(phi, theta, psi)
    f[F_QW], f[F_QX], f[F_QY], f[F_QZ] = w, x, y, z
    for i in range(3):
        f[F_BIAS + i] = 0.0
    f[F_Z] = m[M_ALT]
    f[F_VZ] = 0.0
    f[F_PSI] = psi


@register_jitable
def complementary_update(
    f: np.ndarray,
    m: np.ndarray,
    heading_weight: float,
    k_p: float,
    k_i: float,
    gravity_m_s2: float,
    bandwidth_rad_s: float,
    dt_s: float,
) -> None:
    """One IMU period of the complementary estimator on the readings `m`."""
    g0, g1, g2 = m[M_GYRO], m[M_GYRO + 1], m[M_GYRO + 2]
    a0, a1, a2 = m[M_ACCEL], m[M_ACCEL + 1], m[M_ACCEL + 2]
    mahony_update(f, g0, g1, g2, a0, a1, a2, heading_weight, m[M_HEADING], k_p, k_i, dt_s)
    altitude_update(f, a0, a1, a2, m[M_ALT], gravity_m_s2, bandwidth_rad_s, dt_s)


@register_jitable
def filter_output(
    f: np.ndarray, m: np.ndarray
) -> tuple[float, float, float, float, float, float, float, float]:
    """The estimate (phi, theta, psi, phi', theta', psi', z, z') the controller gets: the
    filter's attitude (psi unwrapped against the last one, which f keeps), the Euler rates of
    the bias-corrected gyro (inverse of Eq. 3) and the z filter's z and rate."""
    w, x, y, z = f[F_QW], f[F_QX], f[F_QY], f[F_QZ]
    phi, theta, psi = euler_from_quat(x, y, z, w)
    psi = unwrap(psi, f[F_PSI])
    f[F_PSI] = psi
    p = m[M_GYRO] - f[F_BIAS]
    q = m[M_GYRO + 1] - f[F_BIAS + 1]
    r = m[M_GYRO + 2] - f[F_BIAS + 2]
    dphi, dtheta, dpsi = euler_rates_from_body(phi, theta, p, q, r)
    return (phi, theta, psi, dphi, dtheta, dpsi, f[F_Z], f[F_VZ])
