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
Inputs = tuple[float, Vec3, float, Vec3, float, Vec3, tuple[float, ...], bool]
"""what `rates` takes after the state, held over a step: (u1 [N], tau [N m], Xi-bar [rad/s],
the disturbance torque [N m], its z force [N], the wind [m/s], body, horizontal): eq12_rates'"""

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
    ddx = ddy = 0.0
    if horizontal:  # (each angle's sine beside its cosine: compiled, one sincos call each)
        sphi, cphi = math.sin(phi), math.cos(phi)
        sth, cth = math.sin(theta), math.cos(theta)
        cpsi, spsi = math.cos(psi), math.sin(psi)
        ddx = (-kfd0 * (dx - wind[0]) + (cphi * sth * cpsi + sphi * spsi) * u1) / m
        ddy = (-kfd1 * (dy - wind[1]) + (cphi * sth * spsi - sphi * cpsi) * u1) / m
    else:
        cphi = math.cos(phi)
        cth = math.cos(theta)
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
def advanced(x: State12, h: float, k: State12) -> State12:
    """x + h k, state by state: an Euler update, and RK4's stage states."""
    return (
        x[0] + h * k[0],
        x[1] + h * k[1],
        x[2] + h * k[2],
        x[3] + h * k[3],
        x[4] + h * k[4],
        x[5] + h * k[5],
        x[6] + h * k[6],
        x[7] + h * k[7],
        x[8] + h * k[8],
        x[9] + h * k[9],
        x[10] + h * k[10],
        x[11] + h * k[11],
    )


@register_jitable
def rk4(rates: Rates, x: State12, h: float, inputs: Inputs) -> State12:
    """One classic RK4 step of h [s] of `rates` (eq12_rates, or the plant's variants) from x,
    `inputs` held over the step (ZOH, docs/model.md#time-stepping): the stages at x, x + h/2 k1,
    x + h/2 k2, x + h k3, then x + h/6 (k1 + 2 k2 + 2 k3 + k4), term by term. Four
    evaluations, fourth order (docs/model.md#integrators)."""
    hh = 0.5 * h
    x0, x1, x2, x3, x4, x5, x6, x7, x8, x9, x10, x11 = x
    a = rates(x, *inputs)
    b = rates(advanced(x, hh, a), *inputs)
    c = rates(advanced(x, hh, b), *inputs)
    d = rates(advanced(x, h, c), *inputs)
    h6 = h / 6.0
    return (
        x0 + h6 * (a[0] + 2.0 * b[0] + 2.0 * c[0] + d[0]),
        x1 + h6 * (a[1] + 2.0 * b[1] + 2.0 * c[1] + d[1]),
        x2 + h6 * (a[2] + 2.0 * b[2] + 2.0 * c[2] + d[2]),
        x3 + h6 * (a[3] + 2.0 * b[3] + 2.0 * c[3] + d[3]),
        x4 + h6 * (a[4] + 2.0 * b[4] + 2.0 * c[4] + d[4]),
        x5 + h6 * (a[5] + 2.0 * b[5] + 2.0 * c[5] + d[5]),
        x6 + h6 * (a[6] + 2.0 * b[6] + 2.0 * c[6] + d[6]),
        x7 + h6 * (a[7] + 2.0 * b[7] + 2.0 * c[7] + d[7]),
        x8 + h6 * (a[8] + 2.0 * b[8] + 2.0 * c[8] + d[8]),
        x9 + h6 * (a[9] + 2.0 * b[9] + 2.0 * c[9] + d[9]),
        x10 + h6 * (a[10] + 2.0 * b[10] + 2.0 * c[10] + d[10]),
        x11 + h6 * (a[11] + 2.0 * b[11] + 2.0 * c[11] + d[11]),
    )


@register_jitable
def euler(rates: Rates, x: State12, h: float, inputs: Inputs) -> State12:
    """One explicit (forward) Euler step of h [s] of `rates` from x: x + h f(x) for all 12
    states, one evaluation, first order (crazyflow's `euler`; docs/model.md#integrators). The
    arguments as `rk4`'s."""
    return advanced(x, h, rates(x, *inputs))


@register_jitable
def semi_implicit_euler(rates: Rates, x: State12, h: float, inputs: Inputs) -> State12:
    """One semi-implicit (symplectic) Euler step of h [s] of Eq. 12's `rates` from x: the rates
    (slots 3-5, 9-11) first, v + h f_v(x), then the positions and angles (slots 0-2, 6-8) with
    the new rates, p + h v_new. One evaluation, first order (crazyflow's `symplectic_euler`,
    MuJoCo's `Euler`; docs/model.md#integrators). Eq. 12's kinematic rows are p' = v and
    (phi, theta, psi)' = slots 9-11, which this uses: it is not for rates whose angle rows
    differ (AnalyticPlant's body-rate variant refuses it)."""
    x0, x1, x2, x3, x4, x5, x6, x7, x8, x9, x10, x11 = x
    k = rates(x, *inputs)
    v3, v4, v5 = x3 + h * k[3], x4 + h * k[4], x5 + h * k[5]
    v9, v10, v11 = x9 + h * k[9], x10 + h * k[10], x11 + h * k[11]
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
def integrate(integrator: int, rates: Rates, x: State12, h: float, inputs: Inputs) -> State12:
    """One step of h [s] of `rates` from x, `inputs` held, by the scheme `integrator`
    (INTEGRATOR_RK4, INTEGRATOR_EULER or INTEGRATOR_SEMI_IMPLICIT_EULER;
    docs/model.md#integrators)."""
    if integrator == INTEGRATOR_EULER:
        return euler(rates, x, h, inputs)
    if integrator == INTEGRATOR_SEMI_IMPLICIT_EULER:
        return semi_implicit_euler(rates, x, h, inputs)
    return rk4(rates, x, h, inputs)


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
    inputs = (u1, tau, xi, torque, force_z, wind, body, horizontal)
    return integrate(integrator, rates, x, h, inputs), speeds
