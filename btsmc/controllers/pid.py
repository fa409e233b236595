"""The PID baseline (SPEC.md B§5.3, Part A.7).

Per channel i, with the error e = x - x_d (Eq. 17):

    u_i = (1/g_i) (x_d'' - K_p e - K_i int(e) dt - K_d e' + g [z only])

g_i is the nominal input gain of Eq. 14 (b1, b2, b3, cos(phi)cos(theta)/m). The z channel adds
the known gravity as a feed-forward, so that the integrator does not have to build up the hover
thrust (a departure from SPEC.md's bare form, named in the README).

Gains (ours; the paper gives none): each channel is placed as a triple real pole at -8 rad/s of
the closed loop e''' + K_d e'' + K_p e' + K_i e = 0, i.e. K_d = 24 /s, K_p = 192 /s^2,
K_i = 512 /s^3: critically damped, no overshoot on the step scenario, a 2 % settling time of
about 1 s. Tuned once on paper-step and held fixed for every scenario (SPEC.md Part A.7).
"""

from __future__ import annotations

from typing import Annotated

from pydantic import Field

from btsmc.controllers.base import Controller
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
        self.reset()

    def _diagnostic_names(self) -> tuple[str, ...]:
        return ("phi.integral", "theta.integral", "psi.integral", "z.integral")

    def reset(self) -> None:
        self._integral = [0.0, 0.0, 0.0, 0.0]

    def __call__(self, t: float, state: State, ref: Reference) -> Vec4:
        gains = self.input_gains(state)
        x = state.channel_values()
        dx = state.channel_rates()
        out = [0.0, 0.0, 0.0, 0.0]
        integral = self._integral
        for i in range(4):
            e = x[i] - ref.value[i]
            de = dx[i] - ref.rate[i]
            integral[i] += e * self.dt
            v = ref.accel[i] - self._kp[i] * e - self._ki[i] * integral[i] - self._kd[i] * de
            if i == 3:
                v += self.model.gravity
            out[i] = v / gains[i]
        self.diagnostics[:] = integral
        return (out[3], out[0], out[1], out[2])
