"""ZYX Euler angles, quaternions and the Euler-rate map of Eq. 3, in scalar math
(docs/model.md#frames-and-conventions).

Quaternions here are (x, y, z, w), Foxglove's order. MuJoCo stores (w, x, y, z); the MuJoCo plant
is the one place that converts.

Every function is plain Python over floats, called as it is by the per-case plants; each is also
registered with numba (`register_jitable`, which returns the function unchanged), so that the
batch's compiled kernels (btsmc/batch/) compile this very source when they call it.
"""

from __future__ import annotations

import math

from numba.extending import register_jitable


@register_jitable
def euler_from_quat(x: float, y: float, z: float, w: float) -> tuple[float, float, float]:
    """ZYX Euler angles (phi, theta, psi) [rad] of a unit quaternion, body to world."""
    phi = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    sin_theta = 2.0 * (w * y - z * x)
    theta = math.asin(1.0 if sin_theta > 1.0 else -1.0 if sin_theta < -1.0 else sin_theta)
    psi = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return phi, theta, psi


@register_jitable
def quat_from_euler(phi: float, theta: float, psi: float) -> tuple[float, float, float, float]:
    """Unit quaternion (x, y, z, w) of ZYX Euler angles: R = Rz(psi) Ry(theta) Rx(phi)."""
    cr, sr = math.cos(0.5 * phi), math.sin(0.5 * phi)
    cp, sp = math.cos(0.5 * theta), math.sin(0.5 * theta)
    cy, sy = math.cos(0.5 * psi), math.sin(0.5 * psi)
    return (
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        cr * cp * cy + sr * sp * sy,
    )


@register_jitable
def euler_rates_from_body(
    phi: float, theta: float, p: float, q: float, r: float
) -> tuple[float, float, float]:
    """Inverse of Eq. 3: Euler rates (phi', theta', psi') [rad/s] from body rates (p, q, r)."""
    sphi, cphi = math.sin(phi), math.cos(phi)
    ctheta = math.cos(theta)
    ctheta = ctheta if abs(ctheta) > 1e-9 else math.copysign(1e-9, ctheta)
    a = q * sphi + r * cphi
    return (p + a * math.sin(theta) / ctheta, q * cphi - r * sphi, a / ctheta)


@register_jitable
def body_from_euler_rates(
    phi: float, theta: float, dphi: float, dtheta: float, dpsi: float
) -> tuple[float, float, float]:
    """Eq. 3: body rates (p, q, r) [rad/s] = R_v (phi', theta', psi')."""
    sphi, cphi = math.sin(phi), math.cos(phi)
    stheta, ctheta = math.sin(theta), math.cos(theta)
    return (
        dphi - stheta * dpsi,
        cphi * dtheta + sphi * ctheta * dpsi,
        -sphi * dtheta + cphi * ctheta * dpsi,
    )


@register_jitable
def unwrap(angle: float, previous: float) -> float:
    """`angle` shifted by a whole number of turns to lie within pi of `previous`."""
    turns = round((previous - angle) / (2.0 * math.pi))
    return angle + 2.0 * math.pi * turns


@register_jitable
def euler_state(
    x: float, y: float, z: float, w: float, p: float, q: float, r: float, psi_before: float
) -> tuple[float, float, float, float, float, float]:
    """The attitude a plant reports from a unit quaternion (x, y, z, w) and the body rates
    (p, q, r) [rad/s]: (phi, theta, psi) [rad] with psi unwrapped to lie within pi of
    `psi_before` [rad], then the Euler rates (phi', theta', psi') [rad/s] (inverse of Eq. 3)."""
    phi, theta, psi = euler_from_quat(x, y, z, w)
    psi = unwrap(psi, psi_before)
    dphi, dtheta, dpsi = euler_rates_from_body(phi, theta, p, q, r)
    return phi, theta, psi, dphi, dtheta, dpsi
