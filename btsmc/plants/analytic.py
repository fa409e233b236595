"""The paper's analytic model as a plant: Eq. 12 (docs/model.md#full-model-eq-12) with RK4
(or the scenario's `integrator:`, docs/model.md#integrators).

State: x, y, z [m], their rates [m/s], phi, theta, psi [rad] and their rates [rad/s]. The Euler
rates stand in for the body rates (the paper drops Eq. 3 in Eq. 12), rotational friction is the
paper's -K_fa x'^2 (Eq. 8, element-wise square, no sign), and the gyroscopic term keeps the paper's
sign with Xi-bar = w1 - w2 + w3 - w4 (Eq. 9, erratum E2 in docs/model.md). The rotors have no
dynamics in the paper (the commanded w_i^2 act at once); with `motor_lag=True` (the `rotors`
actuation) each w_i^2 follows its command with the vehicle's first-order time constant, the same
discrete lag as the MuJoCo plant's. A disturbance in physical units (docs/scenarios.md#disturbances)
becomes the paper's d(t) by dividing the body torque by J and the z force by m.

The torque acting is physical whatever the controller's yaw convention: tau_z = C_d sum(+-w^2).
Eq. 12, its RK4 step and the rotors' lag are btsmc/plants/eq12.py's and rotors.py's plain
functions, the same source the batch's kernel compiles.
"""

from __future__ import annotations

from btsmc.health import overflow_fault
from btsmc.plants.base import InitialState
from btsmc.plants.eq12 import (
    INTEGRATOR_SEMI_IMPLICIT_EULER,
    State12,
    Vec3,
    body_constants,
    eq12_rates,
    eq12_step,
    rotor_constants,
    rotor_drive,
    translational_rates,
)
from btsmc.plants.integrators import analytic_code
from btsmc.plants.rotors import lagged
from btsmc.rotations import body_from_euler_rates, euler_rates_from_body, quat_from_euler
from btsmc.state import Disturbance, State, Vec4
from btsmc.vehicle import Vehicle, motor_lag_factor

_GYRO_SIGNS = {"paper": 1.0, "physical": -1.0, "none": 0.0}


class AnalyticPlant:
    """Eq. 12 with RK4 (or `integrator`) at a fixed step, inputs held over the step (ZOH,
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
        integrator: str = "rk4",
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
        integrator: the time step's scheme: 'rk4' (the paper's model as always), 'euler'
            (explicit) or 'semi_implicit_euler' (btsmc/plants/integrators.py,
            docs/model.md#integrators); semi-implicit Euler needs Eq. 12's angle rows
            (euler_as_body_rates True).
        """
        if gyro_sign not in _GYRO_SIGNS:
            raise ValueError(f"gyro_sign must be one of {sorted(_GYRO_SIGNS)}, not {gyro_sign!r}")
        if friction not in ("paper", "signed"):
            raise ValueError(f"friction must be 'paper' or 'signed', not {friction!r}")
        self._gyro_sign = _GYRO_SIGNS[gyro_sign]
        self._signed_friction = friction == "signed"
        self.euler_as_body_rates = euler_as_body_rates
        self._integrator = analytic_code(integrator)
        if self._integrator == INTEGRATOR_SEMI_IMPLICIT_EULER and not euler_as_body_rates:
            raise ValueError("semi_implicit_euler needs euler_as_body_rates=True (Eq. 12's rows)")
        self._rates = eq12_rates  # Eq. 12 (btsmc/plants/eq12.py), or the options' variant
        if self._signed_friction or not euler_as_body_rates:
            self._rates = self._variant_rates  # type: ignore[assignment]
        self.vehicle = vehicle
        self.timestep_s = timestep_s
        self._lag = (
            motor_lag_factor(vehicle.motor_time_constant_s, timestep_s) if motor_lag else 1.0
        )
        self._lagged = self._lag < 1.0
        self._acting: Vec4 = (0.0, 0.0, 0.0, 0.0)  # w_i^2 acting [rad^2/s^2], behind the command
        self._body = body_constants(vehicle)
        self._rotor = rotor_constants(vehicle)
        self._x: State12 = (0.0,) * 12  # type: ignore[assignment]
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
        w1, w2, w3, w4 = rotor_speeds
        self._acting = (w1 * w1, w2 * w2, w3 * w3, w4 * w4)
        self._state = self._read()
        return self._state

    def derivative(self, x: State12, u1: float, tau: Vec3, xi: float, dist: Disturbance) -> State12:
        """The time derivative of the 12-state at thrust u1 [N], rotor torques tau [N m]
        (d u2, d u3, yaw), residual Xi-bar [rad/s] and a physical disturbance: Eq. 12
        (btsmc/plants/eq12.py eq12_rates), or its variant under the keyword options."""
        return self._rates(
            x, u1, tau, xi, dist.torque_body, dist.force_z, dist.wind, self._body, True
        )

    def _variant_rates(
        self,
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
        """eq12_rates under the keyword options: signed friction, and/or slots 9-11 holding the
        body rates (p, q, r) of Euler's equations J W' = -W x J W + torques
        (docs/model.md#newton-euler-equations-eq-1-9), the angles moving by the inverse of Eq. 3.
        The per-case plant only: `horizontal` is always True here."""
        _, _, _, dx, dy, dz, phi, theta, psi, w1, w2, w3 = x
        _, jx, jy, jz, jr, _, _, _, kfa0, kfa1, kfa2, _ = body
        if self.euler_as_body_rates:
            dphi, dtheta, dpsi = w1, w2, w3
        else:
            dphi, dtheta, dpsi = euler_rates_from_body(phi, theta, w1, w2, w3)
        if self._signed_friction:
            fr = (kfa0 * w1 * abs(w1), kfa1 * w2 * abs(w2), kfa2 * w3 * abs(w3))
        else:
            fr = (kfa0 * w1 * w1, kfa1 * w2 * w2, kfa2 * w3 * w3)
        ddx, ddy, ddz = translational_rates(
            dx, dy, dz, phi, theta, psi, u1, force_z, wind, body, True
        )
        tdx, tdy, tdz = torque
        dw1 = ((jy - jz) * w3 * w2 - fr[0] - jr * xi * w2 + tau[0] + tdx) / jx
        dw2 = ((jz - jx) * w3 * w1 - fr[1] + jr * xi * w1 + tau[1] + tdy) / jy
        dw3 = ((jx - jy) * w1 * w2 - fr[2] + tau[2] + tdz) / jz
        return (dx, dy, dz, ddx, ddy, ddz, dphi, dtheta, dpsi, dw1, dw2, dw3)

    def step(self, omega_sq: Vec4, disturbance: Disturbance) -> State:
        acting = omega_sq
        if self._lagged:  # the rotors' speed lag, as in the MuJoCo plant
            acting = self._acting = lagged(self._lag, self._acting, omega_sq)
        h = self.timestep_s
        torque, force_z = disturbance.torque_body, disturbance.force_z
        try:  # a stage that overflows (cos(inf) raises) ends the run: btsmc/health.py
            self._x, self._speeds = eq12_step(
                self._rates, self._x, h, acting, torque, force_z, disturbance.wind, self._body,
                self._rotor, self._gyro_sign, True, self._integrator,
            )  # fmt: skip
        except (ValueError, OverflowError) as exc:
            raise self._overflow(acting, disturbance, exc) from None
        self._t += h
        self._state = self._read()
        return self._state

    def _overflow(self, acting: Vec4, disturbance: Disturbance, exc: Exception) -> Exception:
        """The HealthError of a step from self._x that overflowed (btsmc/health.py)."""
        w1, w2, w3, w4 = acting
        u1, tau, xi, _ = rotor_drive(w1, w2, w3, w4, self._rotor, self._gyro_sign)
        rate = lambda y: self.derivative(y, u1, tau, xi, disturbance)  # noqa: E731
        return overflow_fault(self._t + self.timestep_s, self._x, rate, exc)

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
