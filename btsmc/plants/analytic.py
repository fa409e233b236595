"""The paper's analytic model as a plant: Eq. 12 (docs/model.md#full-model-eq-12) with RK4.

State: x, y, z [m], their rates [m/s], phi, theta, psi [rad] and their rates [rad/s]. The Euler
rates stand in for the body rates (the paper drops Eq. 3 in Eq. 12), rotational friction is the
paper's -K_fa x'^2 (Eq. 8, element-wise square, no sign), and the gyroscopic term keeps the paper's
sign with Xi-bar = w1 - w2 + w3 - w4 (Eq. 9, erratum E2 in docs/model.md). The rotors have no
dynamics in the paper (the commanded w_i^2 act at once); with `motor_lag=True` (the `rotors`
actuation) each w_i^2 follows its command with the vehicle's first-order time constant, the same
discrete lag as the MuJoCo plant's. A disturbance in physical units (docs/scenarios.md#disturbances)
becomes the paper's d(t) by dividing the body torque by J and the z force by m.

The torque acting is physical whatever the controller's yaw convention: tau_z = C_d sum(+-w^2).
"""

from __future__ import annotations

import math

from btsmc.health import overflow_fault
from btsmc.plants.base import InitialState
from btsmc.rotations import body_from_euler_rates, euler_rates_from_body, quat_from_euler
from btsmc.state import Disturbance, State, Vec4
from btsmc.vehicle import Vehicle, motor_lag_factor

_State12 = tuple[float, float, float, float, float, float, float, float, float, float, float, float]
_GYRO_SIGNS = {"paper": 1.0, "physical": -1.0, "none": 0.0}


class AnalyticPlant:
    """Eq. 12 with RK4 at a fixed step, inputs held over the step (ZOH,
    docs/model.md#time-stepping)."""

    name = "analytic"

    def __init__(
        self,
        vehicle: Vehicle,
        timestep_s: float,
        *,
        gyro_sign: str = "paper",
        friction: str = "paper",
        euler_as_body_rates: bool = True,
        motor_lag: bool = False,
    ) -> None:
        """Keyword options isolate the model's departures from rigid-body physics one at a time
        (docs/analytic-vs-mujoco.md); every default is the paper's Eq. 12.

        gyro_sign: 'paper' (Xi-bar = w1 - w2 + w3 - w4, Eq. 9), 'physical' (its negative,
            erratum E2 in docs/model.md, what the spinning rotors give) or 'none' (no
            gyroscopic term).
        friction: 'paper' (-K_fa x'^2, Eq. 8) or 'signed' (-K_fa x'|x'|, always opposing).
        euler_as_body_rates: True (Eq. 12: the Euler rates stand in for the body rates, Eq. 3
            dropped); False: the rigid body, Euler's equations in the body rates (p, q, r) with
            the inverse of Eq. 3 for the angles (docs/model.md).
        motor_lag: False (the paper, and `ideal` actuation): w_i^2 act at once; True: each
            follows its command with the vehicle's motor_time_constant_s (0: at once).
        """
        if gyro_sign not in _GYRO_SIGNS:
            raise ValueError(f"gyro_sign must be one of {sorted(_GYRO_SIGNS)}, not {gyro_sign!r}")
        if friction not in ("paper", "signed"):
            raise ValueError(f"friction must be 'paper' or 'signed', not {friction!r}")
        self._gyro_sign = _GYRO_SIGNS[gyro_sign]
        self._signed_friction = friction == "signed"
        self.euler_as_body_rates = euler_as_body_rates
        if self._signed_friction or not euler_as_body_rates:
            self.derivative = self._derivative_variant  # type: ignore[method-assign]
        self.vehicle = vehicle
        self.timestep_s = timestep_s
        self._lag = (
            motor_lag_factor(vehicle.motor_time_constant_s, timestep_s) if motor_lag else 1.0
        )
        self._lagged = self._lag < 1.0
        self._acting = [0.0, 0.0, 0.0, 0.0]  # w_i^2 acting [rad^2/s^2], behind the command
        v = vehicle
        self._m = v.mass_kg
        self._jx, self._jy, self._jz = v.inertia_kgm2
        self._jr = v.rotor_inertia_kgm2
        self._d = v.arm_length_m
        self._kp = v.thrust_coeff
        self._cd = v.yaw_drag_coeff
        self._sg = v.yaw_signs
        self._kfd = v.translational_drag
        self._kfa = v.rotational_drag
        self._g = v.gravity_m_s2
        self._x: _State12 = (0.0,) * 12  # type: ignore[assignment]
        self._t = 0.0
        self._speeds: Vec4 = (0.0, 0.0, 0.0, 0.0)
        self._state: State | None = None

    def reset(self, initial: InitialState, rotor_speeds: Vec4) -> State:
        i = initial
        self._x = (0.0, 0.0, i.z, 0.0, 0.0, i.z_rate, i.phi, i.theta, i.psi)  # type: ignore[assignment]
        self._x = (*self._x[:9], i.phi_rate, i.theta_rate, i.psi_rate)  # type: ignore[assignment]
        if not self.euler_as_body_rates:
            pqr = body_from_euler_rates(i.phi, i.theta, i.phi_rate, i.theta_rate, i.psi_rate)
            self._x = (*self._x[:9], *pqr)  # type: ignore[assignment]
        self._t = 0.0
        self._speeds = rotor_speeds
        self._acting[:] = [w * w for w in rotor_speeds]
        self._state = self._read()
        return self._state

    def derivative(
        self, x: _State12, u1: float, tau: tuple[float, float, float], xi: float, dist: Disturbance
    ) -> _State12:
        """Eq. 12: the time derivative of the 12-state at thrust u1 [N], rotor torques tau [N m]
        (d u2, d u3, yaw), residual Xi-bar [rad/s] and a physical disturbance."""
        _, _, _, dx, dy, dz, phi, theta, psi, dphi, dtheta, dpsi = x
        m, jx, jy, jz, jr = self._m, self._jx, self._jy, self._jz, self._jr
        kfd, kfa = self._kfd, self._kfa
        cphi, sphi = math.cos(phi), math.sin(phi)
        cth, sth = math.cos(theta), math.sin(theta)
        cpsi, spsi = math.cos(psi), math.sin(psi)
        tdx, tdy, tdz = dist.torque_body
        ddx = (-kfd[0] * dx + (cphi * sth * cpsi + sphi * spsi) * u1) / m
        ddy = (-kfd[1] * dy + (cphi * sth * spsi - sphi * cpsi) * u1) / m
        ddz = (-kfd[2] * dz + cphi * cth * u1 + dist.force_z) / m - self._g
        ddphi = (
            (jy - jz) * dpsi * dtheta - kfa[0] * dphi * dphi - jr * xi * dtheta + tau[0] + tdx
        ) / jx
        ddtheta = (
            (jz - jx) * dpsi * dphi - kfa[1] * dtheta * dtheta + jr * xi * dphi + tau[1] + tdy
        ) / jy
        ddpsi = ((jx - jy) * dphi * dtheta - kfa[2] * dpsi * dpsi + tau[2] + tdz) / jz
        return (dx, dy, dz, ddx, ddy, ddz, dphi, dtheta, dpsi, ddphi, ddtheta, ddpsi)

    def _derivative_variant(
        self, x: _State12, u1: float, tau: tuple[float, float, float], xi: float, dist: Disturbance
    ) -> _State12:
        """`derivative` under the keyword options: signed friction, and/or slots 9-11 holding the
        body rates (p, q, r) of Euler's equations J W' = -W x J W + torques
        (docs/model.md#newton-euler-equations-eq-1-9), the angles moving by the inverse of Eq. 3."""
        _, _, _, dx, dy, dz, phi, theta, psi, w1, w2, w3 = x
        m, jx, jy, jz, jr = self._m, self._jx, self._jy, self._jz, self._jr
        kfd, kfa = self._kfd, self._kfa
        if self.euler_as_body_rates:
            dphi, dtheta, dpsi = w1, w2, w3
        else:
            dphi, dtheta, dpsi = euler_rates_from_body(phi, theta, w1, w2, w3)
        if self._signed_friction:
            fr = (kfa[0] * w1 * abs(w1), kfa[1] * w2 * abs(w2), kfa[2] * w3 * abs(w3))
        else:
            fr = (kfa[0] * w1 * w1, kfa[1] * w2 * w2, kfa[2] * w3 * w3)
        cphi, sphi = math.cos(phi), math.sin(phi)
        cth, sth = math.cos(theta), math.sin(theta)
        cpsi, spsi = math.cos(psi), math.sin(psi)
        tdx, tdy, tdz = dist.torque_body
        ddx = (-kfd[0] * dx + (cphi * sth * cpsi + sphi * spsi) * u1) / m
        ddy = (-kfd[1] * dy + (cphi * sth * spsi - sphi * cpsi) * u1) / m
        ddz = (-kfd[2] * dz + cphi * cth * u1 + dist.force_z) / m - self._g
        dw1 = ((jy - jz) * w3 * w2 - fr[0] - jr * xi * w2 + tau[0] + tdx) / jx
        dw2 = ((jz - jx) * w3 * w1 - fr[1] + jr * xi * w1 + tau[1] + tdy) / jy
        dw3 = ((jx - jy) * w1 * w2 - fr[2] + tau[2] + tdz) / jz
        return (dx, dy, dz, ddx, ddy, ddz, dphi, dtheta, dpsi, dw1, dw2, dw3)

    def step(self, omega_sq: Vec4, disturbance: Disturbance) -> State:
        w1, w2, w3, w4 = omega_sq
        if self._lagged:  # the rotors' speed lag, as in the MuJoCo plant
            k, a = self._lag, self._acting
            w1 = a[0] = a[0] + k * (w1 - a[0])
            w2 = a[1] = a[1] + k * (w2 - a[1])
            w3 = a[2] = a[2] + k * (w3 - a[2])
            w4 = a[3] = a[3] + k * (w4 - a[3])
        kp, cd, d, sg = self._kp, self._cd, self._d, self._sg
        u1 = kp * (w1 + w2 + w3 + w4)  # Eq. 10 row 1
        tau = (
            d * kp * (w3 - w1),
            d * kp * (w4 - w2),
            cd * (sg[0] * w1 + sg[1] * w2 + sg[2] * w3 + sg[3] * w4),
        )
        sqrt = math.sqrt
        speeds = (
            sqrt(w1) if w1 > 0.0 else 0.0,
            sqrt(w2) if w2 > 0.0 else 0.0,
            sqrt(w3) if w3 > 0.0 else 0.0,
            sqrt(w4) if w4 > 0.0 else 0.0,
        )
        xi = self._gyro_sign * (speeds[0] - speeds[1] + speeds[2] - speeds[3])  # Xi-bar, Eq. 9
        h = self.timestep_s
        hh = 0.5 * h
        x = self._x
        f = self.derivative
        # classic RK4, unrolled over the 12 states (the same arithmetic as a + 0.5 h k, and
        # x + h/6 (k1 + 2 k2 + 2 k3 + k4), term by term): no per-stage generators
        x0, x1, x2, x3, x4, x5, x6, x7, x8, x9, x10, x11 = x
        try:  # a stage that overflows (cos(inf) raises) ends the run: btsmc/health.py
            a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, a11 = f(x, u1, tau, xi, disturbance)
            b0, b1, b2, b3, b4, b5, b6, b7, b8, b9, b10, b11 = f(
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
                disturbance,
            )
            c0, c1, c2, c3, c4, c5, c6, c7, c8, c9, c10, c11 = f(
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
                disturbance,
            )
            d0, d1, d2, d3, d4, d5, d6, d7, d8, d9, d10, d11 = f(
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
                disturbance,
            )
        except (ValueError, OverflowError) as exc:
            rate = lambda y: f(y, u1, tau, xi, disturbance)  # noqa: E731
            raise overflow_fault(self._t + h, x, rate, exc) from None
        h6 = h / 6.0
        self._x = (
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
        self._t += h
        self._speeds = speeds  # type: ignore[assignment]
        self._state = self._read()
        return self._state

    @property
    def state(self) -> State:
        assert self._state is not None, "reset() first"
        return self._state

    def _read(self) -> State:
        px, py, pz, vx, vy, vz, phi, theta, psi, dphi, dtheta, dpsi = self._x
        if not self.euler_as_body_rates:
            pqr = (dphi, dtheta, dpsi)
            dphi, dtheta, dpsi = euler_rates_from_body(phi, theta, *pqr)
        # positional, in State's field order: faster than keywords (it runs every step)
        return State(
            self._t,
            phi,
            theta,
            psi,
            dphi,
            dtheta,
            dpsi,
            pz,
            vz,
            (px, py, pz),
            (vx, vy, vz),
            quat_from_euler(phi, theta, psi),
            body_from_euler_rates(phi, theta, dphi, dtheta, dpsi),
            self._speeds,
        )
