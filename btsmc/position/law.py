"""The position loop's law as plain numeric functions: the one source the per-case loop calls and
the batch compiles (`register_jitable`; docs/trajectories.md#the-position-loop).

From the translational rows of Eq. 12 (docs/model.md#full-model-eq-12),

    m x'' = (cphi sth cpsi + sphi spsi) u1 - K_fd,x x'
    m y'' = (cphi sth spsi - sphi cpsi) u1 - K_fd,y y'
    m z'' =  cphi cth u1 - m g          - K_fd,z z'

the thrust vector F = u1 R e3 that gives the acceleration a is F = m (a + g e3) + K_fd v.
The loop asks for

    a = a_r + K_p (p_r - p) + K_d (v_r - v) + K_i int(p_r - p) dt        (x and y)

(a PD/PID on the position error with the reference acceleration fed forward; the integral is
held within +-integral_limit / K_i) and z's own a_r (the inner loop tracks z itself), and reads
the attitude off F and psi_d: with A = cpsi F_x + spsi F_y (= u1 cphi sth), B = spsi F_x -
cpsi F_y (= u1 sphi), C = F_z (= u1 cphi cth),

    theta_d = atan2(A, C),   phi_d = atan2(B, sqrt(A^2 + C^2)).

Their rates and accelerations come from F' = m j_r + K_fd a_r and F'' = m s_r + K_fd j_r (the
reference's jerk and snap: differential flatness) through the same two functions, exactly; the
feedback's own derivative is left out of them (it is not known without the next state). Each
angle is held within +-max_tilt; a held angle's rate and acceleration are 0.
"""

from __future__ import annotations

import math
from collections.abc import MutableSequence, Sequence

from numba.extending import register_jitable

# the gains row: K_p [1/s^2], K_i [1/s^3], K_d [1/s], max_tilt [rad], integral_limit [m/s^2]
G_KP, G_KI, G_KD, G_TILT, G_INTEGRAL = range(5)
GAIN_COLS = 5
# the vehicle row: m [kg], K_fd x, y, z [N s/m], g [m/s^2]
V_MASS, V_KFD_X, V_KFD_Y, V_KFD_Z, V_G = range(5)
VEHICLE_COLS = 5
MEMORY_COLS = 2
"""the integrals of the x and y position errors [m s]"""

AttitudeReference = tuple[float, float, float, float, float, float]
"""(phi_d, theta_d [rad], their rates [rad/s], their accelerations [rad/s^2])"""


@register_jitable
def _atan2_derivatives(
    a: float, b: float, da: float, db: float, dda: float, ddb: float
) -> tuple[float, float, float]:
    """atan2(a, b) and its first two time derivatives from those of a and b."""
    r2 = a * a + b * b
    num = b * da - a * db
    dnum = b * dda - a * ddb
    dr2 = 2.0 * (a * da + b * db)
    rate = num / r2
    return math.atan2(a, b), rate, (dnum * r2 - num * dr2) / (r2 * r2)


@register_jitable
def attitude_of_thrust(
    f: Sequence[float],
    df: Sequence[float],
    ddf: Sequence[float],
    psi: float,
    dpsi: float,
    ddpsi: float,
) -> AttitudeReference:
    """(phi, theta, their rates, their accelerations) of the thrust vector F [N] (x, y, z) with
    its first two derivatives, at yaw psi [rad] with its rate and acceleration (module
    docstring: A, B, C and the two atan2)."""
    c, s = math.cos(psi), math.sin(psi)
    fx, fy, fz = f[0], f[1], f[2]
    dfx, dfy = df[0], df[1]
    ddfx, ddfy = ddf[0], ddf[1]
    a = c * fx + s * fy
    b = s * fx - c * fy
    da = c * dfx + s * dfy - dpsi * b
    db = s * dfx - c * dfy + dpsi * a
    dda = c * ddfx + s * ddfy - dpsi * (s * dfx - c * dfy) - ddpsi * b - dpsi * db
    ddb = s * ddfx - c * ddfy + dpsi * (c * dfx + s * dfy) + ddpsi * a + dpsi * da
    theta, dtheta, ddtheta = _atan2_derivatives(a, fz, da, df[2], dda, ddf[2])
    p = math.sqrt(a * a + fz * fz)
    dp = (a * da + fz * df[2]) / p
    ddp = (da * da + a * dda + df[2] * df[2] + fz * ddf[2] - dp * dp) / p
    phi, dphi, ddphi = _atan2_derivatives(b, p, db, dp, ddb, ddp)
    return (phi, theta, dphi, dtheta, ddphi, ddtheta)


@register_jitable
def position_law(
    gains: Sequence[float],
    vehicle: Sequence[float],
    memory: MutableSequence[float],
    dt: float,
    position: Sequence[float],
    velocity: Sequence[float],
    path: Sequence[float],
    psi: float,
    dpsi: float,
    ddpsi: float,
) -> AttitudeReference:
    """The attitude reference that flies the path (module docstring).

    gains: GAIN_COLS; vehicle: VEHICLE_COLS; memory: MEMORY_COLS, updated in place; dt: the
    position loop's period [s]; position [m], velocity [m/s]: the vehicle's (world x, y, z);
    path: `path_at`'s 15 floats; psi, dpsi, ddpsi: the yaw reference and its derivatives."""
    kp, ki, kd = gains[G_KP], gains[G_KI], gains[G_KD]
    m, g = vehicle[V_MASS], vehicle[V_G]
    kfx, kfy, kfz = vehicle[V_KFD_X], vehicle[V_KFD_Y], vehicle[V_KFD_Z]
    ex, ey = path[0] - position[0], path[1] - position[1]
    ix, iy = memory[0] + ex * dt, memory[1] + ey * dt
    if ki > 0.0:  # the integral held within +-integral_limit / K_i
        held = gains[G_INTEGRAL] / ki
        ix = min(max(ix, -held), held)
        iy = min(max(iy, -held), held)
    memory[0], memory[1] = ix, iy
    ax = path[6] + kp * ex + kd * (path[3] - velocity[0]) + ki * ix
    ay = path[7] + kp * ey + kd * (path[4] - velocity[1]) + ki * iy
    f = (m * ax + kfx * path[3], m * ay + kfy * path[4], m * (path[8] + g) + kfz * path[5])
    df = (m * path[9] + kfx * path[6], m * path[10] + kfy * path[7], m * path[11] + kfz * path[8])
    ddf = (
        m * path[12] + kfx * path[9],
        m * path[13] + kfy * path[10],
        m * path[14] + kfz * path[11],
    )
    phi, theta, dphi, dtheta, ddphi, ddtheta = attitude_of_thrust(f, df, ddf, psi, dpsi, ddpsi)
    tilt = gains[G_TILT]
    if abs(phi) > tilt:
        phi, dphi, ddphi = math.copysign(tilt, phi), 0.0, 0.0
    if abs(theta) > tilt:
        theta, dtheta, ddtheta = math.copysign(tilt, theta), 0.0, 0.0
    return (phi, theta, dphi, dtheta, ddphi, ddtheta)


@register_jitable
def inner_reference(
    held: Sequence[float], path: Sequence[float], psi: Sequence[float]
) -> tuple[tuple[float, float, float, float], ...]:
    """The inner controller's (x_d, x_d', x_d'') in CHANNELS order: phi_d, theta_d from the
    position loop's last output `held` (`position_law`'s six floats), psi_d from its reference
    `psi` (value, rate, acceleration), z_d from the path's z (`path_at`'s 15 floats)."""
    return (
        (held[0], held[1], psi[0], path[2]),
        (held[2], held[3], psi[1], path[5]),
        (held[4], held[5], psi[2], path[8]),
    )
