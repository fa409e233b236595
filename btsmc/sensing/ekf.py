"""The `ekf` estimator: an extended Kalman filter on the attitude quaternion and a linear Kalman
filter on [z, z-rate, vertical accelerometer bias] (docs/sensing.md#the-ekf).

Attitude, the state the unit quaternion q = (w, x, y, z) (body to world, Hamilton), no gyro-bias
states. The discrete EKF of the textbook form (Simon, "Optimal State Estimation", Wiley 2006,
ch. 13.2) on the quaternion kinematics q' = 1/2 q (x) (0, w) (Sola, "Quaternion kinematics for
the error-state Kalman filter", arXiv:1711.02508, 2017), integrated over one IMU period to first
order; the same equations as the `ahrs` package's `ahrs.filters.EKF` (accelerometer only), with
a heading update added:

    predict (gyro w):    F = I + dt/2 Omega(w),   q- = F q,
                         W = dt/2 [-q_v^T; w I + [q_v]x],   P- = F P F^T + s_g^2 W W^T
    accelerometer:       h(q) = R(q-/|q-|)^T e_z,   H = dh/dq at q- (docs/sensing.md),
                         z = a/|a|,   r_a = (s_a^2 + s_m^2) / g^2 per axis
                         (s_m: the vehicle's own acceleration, taken as noise)
    heading:             h(q) = atan2(2 (w z + x y), 1 - 2 (y^2 + z^2)),   r_psi = s_psi^2,
                         the innovation wrapped into [-pi, pi)

each update K = P H^T / (H P H^T + r), q <- q + K (z - h), P <- P - K H P, taken one scalar
measurement at a time (the three accelerometer axes have independent noise, so this equals the
joint update: Simon, ch. 6.1), the quaternion normalised after each update.

z, the state [z_hat, v_hat, b] with b the vertical accelerometer bias and
a = (R a_meas)_z - g - b the vertical acceleration (the discrete Kalman filter of Simon,
ch. 5, on the kinematics driven by the measured acceleration):

    predict:   z <- z + dt v + dt^2/2 a,   v <- v + dt a,   b <- b,
               P <- F P F^T + s_v^2 G G^T + diag(0, 0, s_b^2),   s_b = K_b sqrt(dt)
               F = [[1, dt, -dt^2/2], [0, 1, -dt], [0, 0, 1]],   G = [dt^2/2, dt, 0]
    altimeter (when a new reading arrived):   K = P e_1 / (P_11 + s_z^2), x <- x + K (y - z)

The filter's state is one row (the complementary filter's F_* columns, then E_* below), so the
same Euler-angle output (`filter_output`) serves both. Plain functions registered with numba
(`register_jitable`) so that the batch compiles this very source.
"""

from __future__ import annotations

import math

import numpy as np
from numba.extending import register_jitable

from btsmc.sensing.filters import F_QW, F_VZ, F_Z, FILTER_COLS
from btsmc.sensing.measure import M_ACCEL, M_ALT, M_GYRO, M_HEADING, wrap_angle

# after the complementary filter's columns: the attitude covariance P (4 x 4, row-major), a
# 4 x 4 scratch (F P), the z filter's covariance (upper triangle of [z, v, b]: P_zz, P_zv,
# P_zb, P_vv, P_vb, P_bb), its vertical accelerometer bias b [m/s^2]
E_P, E_FP, E_PZ, E_BZ = FILTER_COLS, FILTER_COLS + 16, FILTER_COLS + 32, FILTER_COLS + 38
ESTIMATOR_COLS = FILTER_COLS + 39
"""the estimator row's columns: room for either filter"""

# the ekf's noise variances, one row (a slice of the sensing plan): gyro [(rad/s)^2], the
# accelerometer's direction (per axis of a/|a|, dimensionless), heading [rad^2], altimeter
# [m^2], vertical specific force [(m/s^2)^2], the vertical accelerometer bias's step per IMU
# sample [(m/s^2)^2]
V_GYRO, V_ACCEL, V_HEADING, V_ALT, V_VERTICAL, V_BIAS = range(6)
EKF_PLAN_COLS = 6

INITIAL_QUAT_VAR = 2.5e-5
"""the attitude covariance at the start, per quaternion component (about 0.01 rad per axis)"""
INITIAL_Z_RATE_VAR = 0.01
"""the z-rate variance at the start [(m/s)^2]: the start is taken at rest"""
INITIAL_BIAS_VAR = 0.0025
"""the vertical accelerometer bias's variance at the start [(m/s^2)^2]"""


@register_jitable
def ekf_start(
    f: np.ndarray, quat_var: float, z_var: float, z_rate_var: float, bias_var: float
) -> None:
    """The covariances at the start (the quaternion, z and z-rate set by `filter_start`), the
    bias estimate 0."""
    for i in range(16):
        f[E_P + i] = 0.0
    for i in range(4):
        f[E_P + 5 * i] = quat_var
    for i in range(6):
        f[E_PZ + i] = 0.0
    f[E_PZ], f[E_PZ + 3], f[E_PZ + 5] = z_var, z_rate_var, bias_var
    f[E_BZ] = 0.0


@register_jitable
def quat_normalise(f: np.ndarray) -> None:
    """f's quaternion divided by its norm."""
    w, x, y, z = f[F_QW], f[F_QW + 1], f[F_QW + 2], f[F_QW + 3]
    n = math.sqrt(w * w + x * x + y * y + z * z)
    f[F_QW], f[F_QW + 1], f[F_QW + 2], f[F_QW + 3] = w / n, x / n, y / n, z / n


@register_jitable
def ekf_predict(
    f: np.ndarray, gx: float, gy: float, gz: float, gyro_var: float, dt_s: float
) -> None:
    """The prediction by the gyro (gx, gy, gz) [rad/s] over dt_s: q- = F q (not normalised),
    P- = F P F^T + gyro_var W W^T (the module's equations)."""
    w, x, y, z = f[F_QW], f[F_QW + 1], f[F_QW + 2], f[F_QW + 3]
    h = 0.5 * dt_s
    ax, ay, az = h * gx, h * gy, h * gz
    # F = I + Omega(dt/2 w), row by row
    fm = (
        (1.0, -ax, -ay, -az),
        (ax, 1.0, az, -ay),
        (ay, -az, 1.0, ax),
        (az, ay, -ax, 1.0),
    )
    # W = dt/2 [-q_v^T; w I + [q_v]x]
    wm = (
        (-h * x, -h * y, -h * z),
        (h * w, -h * z, h * y),
        (h * z, h * w, -h * x),
        (-h * y, h * x, h * w),
    )
    q = (w, x, y, z)
    for i in range(4):
        row = fm[i]
        f[F_QW + i] = row[0] * q[0] + row[1] * q[1] + row[2] * q[2] + row[3] * q[3]
    for i in range(4):  # F P into the scratch
        row = fm[i]
        for j in range(4):
            s = 0.0
            for k in range(4):
                s += row[k] * f[E_P + 4 * k + j]
            f[E_FP + 4 * i + j] = s
    for i in range(4):  # (F P) F^T + gyro_var W W^T into P
        wi = wm[i]
        for j in range(4):
            row = fm[j]
            s = 0.0
            for k in range(4):
                s += f[E_FP + 4 * i + k] * row[k]
            wj = wm[j]
            s += gyro_var * (wi[0] * wj[0] + wi[1] * wj[1] + wi[2] * wj[2])
            f[E_P + 4 * i + j] = s


@register_jitable
def scalar_update(
    f: np.ndarray, h0: float, h1: float, h2: float, h3: float, innovation: float, var: float
) -> None:
    """One scalar measurement on the attitude: H = (h0..h3), the innovation (z - h - H (q -
    q_lin)) and its noise variance; q <- q + K innovation, P <- P - K (H P)."""
    hm = (h0, h1, h2, h3)
    ph = (0.0, 0.0, 0.0, 0.0)
    for i in range(4):  # P H^T (P symmetric: also H P)
        ph = (
            ph[0] + f[E_P + i] * hm[i],
            ph[1] + f[E_P + 4 + i] * hm[i],
            ph[2] + f[E_P + 8 + i] * hm[i],
            ph[3] + f[E_P + 12 + i] * hm[i],
        )
    s = var + h0 * ph[0] + h1 * ph[1] + h2 * ph[2] + h3 * ph[3]
    for i in range(4):
        k = ph[i] / s
        f[F_QW + i] += k * innovation
        for j in range(4):
            f[E_P + 4 * i + j] -= k * ph[j]


@register_jitable
def ekf_accel_update(f: np.ndarray, ax: float, ay: float, az: float, accel_var: float) -> None:
    """The accelerometer update of gravity's direction (the module's equations) on the
    prediction q-; `accel_var` is the variance of one axis of a/|a| (dimensionless). The three
    axes are taken in turn, each with its innovation against the one linearisation at q-."""
    a_norm = math.sqrt(ax * ax + ay * ay + az * az)
    w, x, y, z = f[F_QW], f[F_QW + 1], f[F_QW + 2], f[F_QW + 3]
    if a_norm > 0.0:
        n = math.sqrt(w * w + x * x + y * y + z * z)
        uw, ux, uy, uz = w / n, x / n, y / n, z / n
        # h = R(q-/|q-|)^T e_z, the third row of R; H = dh/dq at q-
        hx = 2.0 * (ux * uz - uw * uy)
        hy = 2.0 * (uw * ux + uy * uz)
        hz = 1.0 - 2.0 * (ux * ux + uy * uy)
        v = (ax / a_norm - hx, ay / a_norm - hy, az / a_norm - hz)
        hm = (
            (-2.0 * y, 2.0 * z, -2.0 * w, 2.0 * x),
            (2.0 * x, 2.0 * w, 2.0 * z, 2.0 * y),
            (2.0 * w, -2.0 * x, -2.0 * y, 2.0 * z),
        )
        for i in range(3):
            r = hm[i]
            moved = (
                r[0] * (f[F_QW] - w)
                + r[1] * (f[F_QW + 1] - x)
                + r[2] * (f[F_QW + 2] - y)
                + r[3] * (f[F_QW + 3] - z)
            )
            scalar_update(f, r[0], r[1], r[2], r[3], v[i] - moved, accel_var)
    quat_normalise(f)


@register_jitable
def ekf_heading_update(f: np.ndarray, psi_meas: float, heading_var: float) -> None:
    """The heading update of yaw (the module's equations), then the quaternion normalised."""
    w, x, y, z = f[F_QW], f[F_QW + 1], f[F_QW + 2], f[F_QW + 3]
    num = 2.0 * (w * z + x * y)
    den = 1.0 - 2.0 * (y * y + z * z)
    inv = 1.0 / (num * num + den * den)
    # d atan2(num, den) = (den d num - num d den) / (num^2 + den^2)
    h0 = den * 2.0 * z * inv
    h1 = den * 2.0 * y * inv
    h2 = (den * 2.0 * x + num * 4.0 * y) * inv
    h3 = (den * 2.0 * w + num * 4.0 * z) * inv
    innovation = wrap_angle(psi_meas - math.atan2(num, den))
    scalar_update(f, h0, h1, h2, h3, innovation, heading_var)
    quat_normalise(f)


@register_jitable
def altitude_kf(
    f: np.ndarray,
    ax: float,
    ay: float,
    az: float,
    fresh: bool,
    z_meas: float,
    noise: np.ndarray,
    gravity_m_s2: float,
    dt_s: float,
) -> None:
    """One IMU period of the z filter (the module's equations) with f's current attitude; the
    altimeter update only when `fresh` (a reading arrived since the last period). `noise`:
    the variances (V_* columns)."""
    vertical_var, bias_var = noise[V_VERTICAL], noise[V_BIAS]
    w, x, y, z = f[F_QW], f[F_QW + 1], f[F_QW + 2], f[F_QW + 3]
    a_up = 2.0 * (x * z - w * y) * ax + 2.0 * (y * z + w * x) * ay
    a_up += (1.0 - 2.0 * (x * x + y * y)) * az
    a = a_up - gravity_m_s2 - f[E_BZ]
    dt = dt_s
    h = 0.5 * dt * dt
    f[F_Z] += dt * f[F_VZ] + h * a
    f[F_VZ] += dt * a
    p00, p01, p02 = f[E_PZ], f[E_PZ + 1], f[E_PZ + 2]
    p11, p12, p22 = f[E_PZ + 3], f[E_PZ + 4], f[E_PZ + 5]
    # F P F^T + Q: the rows of F P, then their products with F's rows
    r00, r01, r02 = p00 + dt * p01 - h * p02, p01 + dt * p11 - h * p12, p02 + dt * p12 - h * p22
    r11, r12 = p11 - dt * p12, p12 - dt * p22
    p00 = r00 + dt * r01 - h * r02 + vertical_var * h * h
    p01 = r01 - dt * r02 + vertical_var * h * dt
    p02 = r02
    p11 = r11 - dt * r12 + vertical_var * dt * dt
    p12 = r12
    p22 = p22 + bias_var
    if fresh:
        s = p00 + noise[V_ALT]
        k0, k1, k2 = p00 / s, p01 / s, p02 / s
        e = z_meas - f[F_Z]
        f[F_Z] += k0 * e
        f[F_VZ] += k1 * e
        f[E_BZ] += k2 * e
        p11, p12, p22 = p11 - k1 * p01, p12 - k1 * p02, p22 - k2 * p02
        p01, p02 = p01 - k0 * p01, p02 - k0 * p02
        p00 = p00 - k0 * p00
    f[E_PZ], f[E_PZ + 1], f[E_PZ + 2] = p00, p01, p02
    f[E_PZ + 3], f[E_PZ + 4], f[E_PZ + 5] = p11, p12, p22


@register_jitable
def _arrived(d: int, k_sensor: float, k_imu: int) -> bool:
    """Whether the sensor of period k_sensor (0: absent) sampled within the IMU period ending at
    delayed step d."""
    return k_sensor > 0.0 and d % int(k_sensor) < k_imu


@register_jitable
def ekf_update(
    f: np.ndarray,
    m: np.ndarray,
    d: int,
    k_imu: int,
    k_alt: float,
    k_heading: float,
    noise: np.ndarray,
    gravity_m_s2: float,
    dt_s: float,
) -> None:
    """One IMU period of the EKF on the readings `m` that sensing step d (delayed) holds: the
    gyro prediction, the accelerometer update, the heading update and the z filter, the heading
    and altimeter only when a reading of theirs arrived in this period (k_*: their periods in
    physics steps, 0 absent; k_alt: the z source's). `noise`: the variances (V_* columns)."""
    ax, ay, az = m[M_ACCEL], m[M_ACCEL + 1], m[M_ACCEL + 2]
    ekf_predict(f, m[M_GYRO], m[M_GYRO + 1], m[M_GYRO + 2], noise[V_GYRO], dt_s)
    ekf_accel_update(f, ax, ay, az, noise[V_ACCEL])
    if _arrived(d, k_heading, k_imu):
        ekf_heading_update(f, m[M_HEADING], noise[V_HEADING])
    fresh = _arrived(d, k_alt, k_imu)
    altitude_kf(f, ax, ay, az, fresh, m[M_ALT], noise, gravity_m_s2, dt_s)
