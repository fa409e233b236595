"""The PID baseline (docs/btsmc.md#pid).

Per channel i, with the error e = x - x_d (Eq. 17):

    u_i = (1/g_i) (x_d'' - K_p e - K_i int(e) dt - K_d e' + g [z only])

g_i is the nominal input gain of Eq. 14 (b1, b2, b3, cos(phi)cos(theta)/m). The z channel adds
the known gravity as a feed-forward, so that the integrator does not have to build up the hover
thrust (a departure from the bare PID law, named in the README and docs/btsmc.md#pid).

Gains (ours; the paper gives none): each channel is placed as a triple real pole at -8 rad/s of
the closed loop e''' + K_d e'' + K_p e' + K_i e = 0, i.e. K_d = 24 /s, K_p = 192 /s^2,
K_i = 512 /s^3: real poles, so no oscillation, and the step RMSEs land within 15 % of the
paper's PID column (Table 2). The closed loop's zeros (from the integral and derivative
actions on the error) still give about 25 % overshoot on a step (`btsmc paper` measures it).
Tuned once on paper-step and held fixed for every scenario (docs/btsmc.md#baselines).
"""

from __future__ import annotations

from typing import Annotated

from pydantic import Field

from btsmc.controllers.base import Controller, given_up
from btsmc.controllers.params import Channels, ControllerParams
from btsmc.state import Reference, State, Vec4

NonNegative = Annotated[float, Field(ge=0.0)]


class PIDParams(ControllerParams):
    kp: Channels[NonNegative] = Channels.all(192.0)
    """proportional gain K_p [1/s^2]"""
    ki: Channels[NonNegative] = Channels.all(512.0)
    """integral gain K_i [1/s^3]"""
    kd: Channels[NonNegative] = Channels.all(24.0)
    """derivative gain K_d [1/s]"""


class PIDController(Controller):
    name = "pid"
    Params = PIDParams

    def __init__(self, params: PIDParams, model, control_period_s: float) -> None:  # type: ignore[no-untyped-def]
        super().__init__(params, model, control_period_s)
        self._kp = params.kp.as_tuple()
        self._ki = params.ki.as_tuple()
        self._kd = params.kd.as_tuple()

    def _diagnostic_names(self) -> tuple[str, ...]:
        return ("phi.integral", "theta.integral", "psi.integral", "z.integral")

    def reset(self) -> None:
        self._integral = [0.0, 0.0, 0.0, 0.0]
        self._last_step: Vec4 = (0.0, 0.0, 0.0, 0.0)  # e dt of the last call, per channel
        self._last_u: Vec4 = (0.0, 0.0, 0.0, 0.0)

    def realised(self, u: Vec4) -> None:
        """Anti-windup by conditional integration: a channel whose command the rotors could not
        realise takes back the last step of its integral when that step pushed u_i further
        past what the rotors gave (the integral acts as -K_i / g_i, g_i > 0)."""
        req, step, integral = self._last_u, self._last_step, self._integral
        for i, j in ((0, 1), (1, 2), (2, 3), (3, 0)):  # channel i's input is u_(j+1)
            d = given_up(req[j], u[j])
            if d != 0.0 and -self._ki[i] * step[i] * d > 0.0:
                integral[i] -= step[i]
        self.diagnostics[:] = integral

    def __call__(self, t: float, state: State, ref: Reference) -> Vec4:
        # unrolled over the channels (it runs every control step); per channel i:
        # e, e' (Eq. 17); integral += e dt; u_i = (x_d'' - K_p e - K_i integral - K_d e') / g_i
        g0, g1, g2, g3 = self.input_gains(state)
        xd, dxd, ddxd = ref
        kp, ki, kd = self._kp, self._ki, self._kd
        dt = self.dt
        integral = self._integral
        e0, e1 = state.phi - xd[0], state.theta - xd[1]
        e2, e3 = state.psi - xd[2], state.z - xd[3]
        de0, de1 = state.phi_rate - dxd[0], state.theta_rate - dxd[1]
        de2, de3 = state.psi_rate - dxd[2], state.z_rate - dxd[3]
        i0 = integral[0] + e0 * dt
        i1 = integral[1] + e1 * dt
        i2 = integral[2] + e2 * dt
        i3 = integral[3] + e3 * dt
        integral[:] = (i0, i1, i2, i3)
        self._last_step = (e0 * dt, e1 * dt, e2 * dt, e3 * dt)
        u_phi = (ddxd[0] - kp[0] * e0 - ki[0] * i0 - kd[0] * de0) / g0
        u_theta = (ddxd[1] - kp[1] * e1 - ki[1] * i1 - kd[1] * de1) / g1
        u_psi = (ddxd[2] - kp[2] * e2 - ki[2] * i2 - kd[2] * de2) / g2
        # z: the known gravity as feed-forward
        u_z = (ddxd[3] - kp[3] * e3 - ki[3] * i3 - kd[3] * de3 + self.model.gravity) / g3
        self.diagnostics[:] = integral
        self._last_u = (u_z, u_phi, u_theta, u_psi)
        return self._last_u
