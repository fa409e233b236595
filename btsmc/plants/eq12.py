"""Eq. 12 (docs/model.md#full-model-eq-12) and its time steps (classic RK4, the default;
explicit and semi-implicit Euler: docs/model.md#integrators), as plain functions over
floats and tuples: the one source of the analytic plant's physics.

btsmc/plants/analytic.py's AnalyticPlant calls them as they are; the batch's compiled kernel
(btsmc/batch/analytic.py) compiles this very source: each function is registered with numba
(`register_jitable`, which returns the function unchanged), so a kernel that calls it compiles it.

The 12-state x is (x, y, z [m], x', y', z' [m/s], phi, theta, psi [rad], and in slots 9-11
phi', theta', psi' [rad/s]: the Euler rates stand in for the body rates, as the paper drops Eq. 3
in Eq. 12). The vehicle's constants come as two tuples, made once by `body_constants` and
`rotor_constants`:

  body   (m [kg], J_x, J_y, J_z, J_r [kg m^2], K_fd x, y, z [N s/m],
          K_fa phi, theta, psi [N m/(rad/s)^2], g [m/s^2])
  rotor  (d [m], K_P [N/(rad/s)^2], C_d [N m/(rad/s)^2], the yaw signs s1..s4)
"""

from __future__ import annotations

import math
from collections.abc import Callable

from numba.extending import register_jitable

from btsmc.plants.rotors import speeds_of
from btsmc.vehicle import Vehicle

State12 = tuple[float, float, float, float, float, float, float, float, float, float, float, float]
Vec3 = tuple[float, float, float]
Vec4 = tuple[float, float, float, float]
Rates = Callable[[State12, float, Vec3, float, Vec3, float, Vec3, tuple[float, ...], bool], State12]

BODY_CONSTANTS = 12
"""the length of `body_constants`' tuple"""
ROTOR_CONSTANTS = 7
"""the length of `rotor_constants`' tuple"""

INTEGRATOR_RK4, INTEGRATOR_EULER, INTEGRATOR_SEMI_IMPLICIT_EULER = 0, 1, 2
"""the analytic plant's time-stepping schemes (`integrate`; btsmc/plants/integrators.py names
them for the scenario's `integrator:`, docs/model.md#integrators)"""


def body_constants(v: Vehicle) -> tuple[float, ...]:
    """The vehicle's constants that Eq. 12's rates read, in the order of the module docstring."""
    return (
        v.mass_kg,
        *v.inertia_kgm2,
        v.rotor_inertia_kgm2,
        *v.translational_drag,
        *v.rotational_drag,
        v.gravity_m_s2,
    )


def rotor_constants(v: Vehicle) -> tuple[float, ...]:
    """The vehicle's constants that turn w_i^2 into thrust and torques (Eq. 10)."""
    return (v.arm_length_m, v.thrust_coeff, v.yaw_drag_coeff, *v.yaw_signs)


@register_jitable
def translational_rates(
    dx: float,
    dy: float,
    dz: float,
    phi: float,
    theta: float,
    psi: float,
    u1: float,
    force_z: float,
    wind: Vec3,
    body: tuple[float, ...],
    horizontal: bool,
) -> Vec3:
    """Eq. 12's translational rows: (x'', y'', z'') [m/s^2] at the velocity (dx, dy, dz) [m/s],
    the attitude (phi, theta, psi) [rad], thrust u1 [N] and a world z force force_z [N], the
    translational drag -K_fd (p' - wind) on the airspeed (docs/model.md#wind). horizontal False:
    x'' = y'' = 0 (eq12_rates says why). The one source of these rows for eq12_rates and the
    analytic plant's variants (btsmc/plants/analytic.py)."""
    m, kfd0, kfd1, kfd2, g = body[0], body[5], body[6], body[7], body[11]
    cphi = math.cos(phi)
    cth = math.cos(theta)
    ddx = ddy = 0.0
    if horizontal:
        sphi, sth = math.sin(phi), math.sin(theta)
        cpsi, spsi = math.cos(psi), math.sin(psi)
        ddx = (-kfd0 * (dx - wind[0]) + (cphi * sth * cpsi + sphi * spsi) * u1) / m
        ddy = (-kfd1 * (dy - wind[1]) + (cphi * sth * spsi - sphi * cpsi) * u1) / m
    ddz = (-kfd2 * (dz - wind[2]) + cphi * cth * u1 + force_z) / m - g
    return ddx, ddy, ddz


@register_jitable
def eq12_rates(
    x: State12,
    u1: float,
    tau: Vec3,
    xi: float,
    torque: Vec3,
    force_z: float,
    wind: Vec3,
    body: tuple[float, ...],
    horizontal: bool,
) -> State12:
    """Eq. 12: the time derivative of the 12-state x at thrust u1 [N], rotor torques tau
    (d u2, d u3, yaw) [N m], Xi-bar xi [rad/s] (Eq. 9) and a physical disturbance (body torque
    [N m], z force [N]). Rotational friction is the paper's -K_fa x'^2 (Eq. 8, element-wise
    square, no sign); the disturbance enters as d(t) = torque / J and force_z / m
    (docs/scenarios.md#disturbances). The translational drag -K_fd (p' - wind) acts on the
    airspeed, `wind` [m/s, world] the air's velocity (docs/model.md#wind; (0, 0, 0): Eq. 12's
    -K_fd p' to the bit). horizontal False: x'' = y'' = 0, so that x, y and their
    rates stay as they are (they feed no other row; the batch, which reports none of them,
    spares their arithmetic)."""
    _, _, _, dx, dy, dz, phi, theta, psi, dphi, dtheta, dpsi = x
    _, jx, jy, jz, jr, _, _, _, kfa0, kfa1, kfa2, _ = body
    ddx, ddy, ddz = translational_rates(
        dx, dy, dz, phi, theta, psi, u1, force_z, wind, body, horizontal
    )
    tdx, tdy, tdz = torque
    ddphi = ((jy - jz) * dpsi * dtheta - kfa0 * dphi * dphi - jr * xi * dtheta + tau[0] + tdx) / jx
    ddtheta = (
        (jz - jx) * dpsi * dphi - kfa1 * dtheta * dtheta + jr * xi * dphi + tau[1] + tdy
    ) / jy
    ddpsi = ((jx - jy) * dphi * dtheta - kfa2 * dpsi * dpsi + tau[2] + tdz) / jz
    return (dx, dy, dz, ddx, ddy, ddz, dphi, dtheta, dpsi, ddphi, ddtheta, ddpsi)


@register_jitable
def rotor_drive(
    w1: float, w2: float, w3: float, w4: float, rotor: tuple[float, ...], gyro: float
) -> tuple[float, Vec3, float, Vec4]:
    """What the acting w_i^2 [rad^2/s^2] give the body: (u1 [N] (Eq. 10 row 1), the torques
    (d K_P (w3^2 - w1^2), d K_P (w4^2 - w2^2), C_d sum(s_i w_i^2)) [N m], Xi-bar [rad/s] =
    gyro (w1 - w2 + w3 - w4) (Eq. 9; gyro 1: the paper's sign, -1: erratum E2, 0: none), and the
    rotor speeds w_i [rad/s]). The yaw torque is physical whatever the controller's convention."""
    d, kp, cd, s0, s1, s2, s3 = rotor
    u1 = kp * (w1 + w2 + w3 + w4)
    tau = (d * kp * (w3 - w1), d * kp * (w4 - w2), cd * (s0 * w1 + s1 * w2 + s2 * w3 + s3 * w4))
    speeds = speeds_of(w1, w2, w3, w4)
    xi = gyro * (speeds[0] - speeds[1] + speeds[2] - speeds[3])
    return u1, tau, xi, speeds


@register_jitable
def rk4(
    rates: Rates,
    x: State12,
    h: float,
    u1: float,
    tau: Vec3,
    xi: float,
    torque: Vec3,
    force_z: float,
    wind: Vec3,
    body: tuple[float, ...],
    horizontal: bool,
) -> State12:
    """One classic RK4 step of h [s] of `rates` (eq12_rates, or the plant's variants) from x,
    the inputs held over the step (ZOH, docs/model.md#time-stepping). Unrolled over the 12 states:
    the arithmetic of x + 0.5 h k per stage and x + h/6 (k1 + 2 k2 + 2 k3 + k4), term by term."""
    hh = 0.5 * h
    x0, x1, x2, x3, x4, x5, x6, x7, x8, x9, x10, x11 = x
    a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, a11 = rates(
        x, u1, tau, xi, torque, force_z, wind, body, horizontal
    )
    b0, b1, b2, b3, b4, b5, b6, b7, b8, b9, b10, b11 = rates(
        (
            x0 + hh * a0,
            x1 + hh * a1,
            x2 + hh * a2,
            x3 + hh * a3,
            x4 + hh * a4,
            x5 + hh * a5,
            x6 + hh * a6,
            x7 + hh * a7,
            x8 + hh * a8,
            x9 + hh * a9,
            x10 + hh * a10,
            x11 + hh * a11,
        ),
        u1,
        tau,
        xi,
        torque,
        force_z,
        wind,
        body,
        horizontal,
    )
    c0, c1, c2, c3, c4, c5, c6, c7, c8, c9, c10, c11 = rates(
        (
            x0 + hh * b0,
            x1 + hh * b1,
            x2 + hh * b2,
            x3 + hh * b3,
            x4 + hh * b4,
            x5 + hh * b5,
            x6 + hh * b6,
            x7 + hh * b7,
            x8 + hh * b8,
            x9 + hh * b9,
            x10 + hh * b10,
            x11 + hh * b11,
        ),
        u1,
        tau,
        xi,
        torque,
        force_z,
        wind,
        body,
        horizontal,
    )
    d0, d1, d2, d3, d4, d5, d6, d7, d8, d9, d10, d11 = rates(
        (
            x0 + h * c0,
            x1 + h * c1,
            x2 + h * c2,
            x3 + h * c3,
            x4 + h * c4,
            x5 + h * c5,
            x6 + h * c6,
            x7 + h * c7,
            x8 + h * c8,
            x9 + h * c9,
            x10 + h * c10,
            x11 + h * c11,
        ),
        u1,
        tau,
        xi,
        torque,
        force_z,
        wind,
        body,
        horizontal,
    )
    h6 = h / 6.0
    return (
        x0 + h6 * (a0 + 2.0 * b0 + 2.0 * c0 + d0),
        x1 + h6 * (a1 + 2.0 * b1 + 2.0 * c1 + d1),
        x2 + h6 * (a2 + 2.0 * b2 + 2.0 * c2 + d2),
        x3 + h6 * (a3 + 2.0 * b3 + 2.0 * c3 + d3),
        x4 + h6 * (a4 + 2.0 * b4 + 2.0 * c4 + d4),
        x5 + h6 * (a5 + 2.0 * b5 + 2.0 * c5 + d5),
        x6 + h6 * (a6 + 2.0 * b6 + 2.0 * c6 + d6),
        x7 + h6 * (a7 + 2.0 * b7 + 2.0 * c7 + d7),
        x8 + h6 * (a8 + 2.0 * b8 + 2.0 * c8 + d8),
        x9 + h6 * (a9 + 2.0 * b9 + 2.0 * c9 + d9),
        x10 + h6 * (a10 + 2.0 * b10 + 2.0 * c10 + d10),
        x11 + h6 * (a11 + 2.0 * b11 + 2.0 * c11 + d11),
    )


@register_jitable
def euler(
    rates: Rates,
    x: State12,
    h: float,
    u1: float,
    tau: Vec3,
    xi: float,
    torque: Vec3,
    force_z: float,
    wind: Vec3,
    body: tuple[float, ...],
    horizontal: bool,
) -> State12:
    """One explicit (forward) Euler step of h [s] of `rates` from x, the inputs held over the
    step: x + h f(x) for all 12 states, one evaluation, first order (crazyflow's `euler`;
    docs/model.md#integrators). The arguments as `rk4`'s."""
    x0, x1, x2, x3, x4, x5, x6, x7, x8, x9, x10, x11 = x
    a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, a11 = rates(
        x, u1, tau, xi, torque, force_z, wind, body, horizontal
    )
    return (
        x0 + h * a0,
        x1 + h * a1,
        x2 + h * a2,
        x3 + h * a3,
        x4 + h * a4,
        x5 + h * a5,
        x6 + h * a6,
        x7 + h * a7,
        x8 + h * a8,
        x9 + h * a9,
        x10 + h * a10,
        x11 + h * a11,
    )


@register_jitable
def semi_implicit_euler(
    rates: Rates,
    x: State12,
    h: float,
    u1: float,
    tau: Vec3,
    xi: float,
    torque: Vec3,
    force_z: float,
    wind: Vec3,
    body: tuple[float, ...],
    horizontal: bool,
) -> State12:
    """One semi-implicit (symplectic) Euler step of h [s] of Eq. 12's `rates` from x: the rates
    (slots 3-5, 9-11) first, v + h f_v(x), then the positions and angles (slots 0-2, 6-8) with
    the new rates, p + h v_new. One evaluation, first order (crazyflow's `symplectic_euler`,
    MuJoCo's `Euler`; docs/model.md#integrators). Eq. 12's kinematic rows are p' = v and
    (phi, theta, psi)' = slots 9-11, which this uses: it is not for rates whose angle rows
    differ (AnalyticPlant's body-rate variant refuses it)."""
    x0, x1, x2, x3, x4, x5, x6, x7, x8, x9, x10, x11 = x
    _, _, _, a3, a4, a5, _, _, _, a9, a10, a11 = rates(
        x, u1, tau, xi, torque, force_z, wind, body, horizontal
    )
    v3, v4, v5 = x3 + h * a3, x4 + h * a4, x5 + h * a5
    v9, v10, v11 = x9 + h * a9, x10 + h * a10, x11 + h * a11
    return (
        x0 + h * v3,
        x1 + h * v4,
        x2 + h * v5,
        v3,
        v4,
        v5,
        x6 + h * v9,
        x7 + h * v10,
        x8 + h * v11,
        v9,
        v10,
        v11,
    )


@register_jitable
def integrate(
    integrator: int,
    rates: Rates,
    x: State12,
    h: float,
    u1: float,
    tau: Vec3,
    xi: float,
    torque: Vec3,
    force_z: float,
    wind: Vec3,
    body: tuple[float, ...],
    horizontal: bool,
) -> State12:
    """One step of h [s] of `rates` from x by the scheme `integrator` (INTEGRATOR_RK4,
    INTEGRATOR_EULER or INTEGRATOR_SEMI_IMPLICIT_EULER; docs/model.md#integrators); the other
    arguments as `rk4`'s."""
    if integrator == INTEGRATOR_EULER:
        return euler(rates, x, h, u1, tau, xi, torque, force_z, wind, body, horizontal)
    if integrator == INTEGRATOR_SEMI_IMPLICIT_EULER:
        return semi_implicit_euler(
            rates, x, h, u1, tau, xi, torque, force_z, wind, body, horizontal
        )
    return rk4(rates, x, h, u1, tau, xi, torque, force_z, wind, body, horizontal)


@register_jitable
def eq12_step(
    rates: Rates,
    x: State12,
    h: float,
    acting: Vec4,
    torque: Vec3,
    force_z: float,
    wind: Vec3,
    body: tuple[float, ...],
    rotor: tuple[float, ...],
    gyro: float,
    horizontal: bool,
    integrator: int,
) -> tuple[State12, Vec4]:
    """One physics step of h [s] of the analytic plant: the acting w_i^2 [rad^2/s^2] through
    `rotor_drive`, then one step of `rates` by the scheme `integrator` (`integrate`;
    INTEGRATOR_RK4 is the default plant's; wind, horizontal: see eq12_rates). Returns (the new
    12-state, the rotor speeds [rad/s])."""
    u1, tau, xi, speeds = rotor_drive(acting[0], acting[1], acting[2], acting[3], rotor, gyro)
    x_next = integrate(
        integrator, rates, x, h, u1, tau, xi, torque, force_z, wind, body, horizontal
    )
    return x_next, speeds
