"""A PD law with gravity feed-forward: the smallest useful btsmc controller.

Per channel i in (phi, theta, psi, z), with the error e = x - x_d and its rate e' = x' - x_d':

    u_i = (x_d'' - K_p e - K_d e' + g [z only]) / g_i

g_i is the input gain of Eq. 14 of the paper: b1, b2, b3 for the angles and cos(phi)cos(theta)/m
for z (`Controller.input_gains`). With K_p = w^2 and K_d = 2 w the nominal closed loop of each
channel is e'' + 2 w e' + w^2 e = 0: critically damped at w rad/s.
"""

from __future__ import annotations

from typing import Annotated

from pydantic import Field

from btsmc import Channels, Controller, ControllerParams, Reference, State

NonNegative = Annotated[float, Field(ge=0.0)]


class PDParams(ControllerParams):
    """The gains, each a number (all four channels) or a mapping naming some channels."""

    kp: Channels[NonNegative] = Channels.all(64.0)
    """proportional gain K_p [1/s^2]"""
    kd: Channels[NonNegative] = Channels.all(16.0)
    """derivative gain K_d [1/s]"""


class PDController(Controller):
    """u = (x_d'' - K_p e - K_d e' [+ g on z]) / g_i, per channel; no internal state."""

    name = "pd"
    Params = PDParams

    def __init__(self, params: PDParams, model, control_period_s: float) -> None:  # type: ignore[no-untyped-def]
        super().__init__(params, model, control_period_s)
        self._kp = params.kp.as_tuple()
        self._kd = params.kd.as_tuple()

    def _diagnostic_names(self) -> tuple[str, ...]:
        # logged to MCAP every sample, like a built-in's: /quad/diagnostics.phi.error, ...
        return ("phi.error", "theta.error", "psi.error", "z.error")

    def reset(self) -> None:
        self.diagnostics[:] = [0.0, 0.0, 0.0, 0.0]

    def __call__(self, t: float, state: State, ref: Reference) -> tuple[float, float, float, float]:
        gains = self.input_gains(state)
        x = (state.phi, state.theta, state.psi, state.z)
        dx = (state.phi_rate, state.theta_rate, state.psi_rate, state.z_rate)
        value, rate, accel = ref
        u = [0.0, 0.0, 0.0, 0.0]
        for i in range(4):
            e, de = x[i] - value[i], dx[i] - rate[i]
            self.diagnostics[i] = e
            u[i] = (accel[i] - self._kp[i] * e - self._kd[i] * de) / gains[i]
        u[3] += self.model.gravity / gains[3]  # hover thrust: z's feed-forward
        u_phi, u_theta, u_psi, u_z = u
        return (u_z, u_phi, u_theta, u_psi)  # (u1, u2, u3, u4)
