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

from collections.abc import MutableSequence, Sequence
from typing import Annotated

from pydantic import Field

from btsmc.controllers.base import GRAVITY, Controller, given_up, input_gains
from btsmc.controllers.params import Channels, ControllerParams
from btsmc.state import Reference, State, Vec4

NonNegative = Annotated[float, Field(ge=0.0)]

MEMORY_COLS = 8
"""PID's memory: the four integrals [units of e times s], then e dt of the last step per
channel (what the anti-windup may take back)"""


def pid_law(
    gains: Sequence[float],
    model: Sequence[float],
    memory: MutableSequence[float],
    dt: float,
    s: Sequence[float],
    xd: Vec4,
    dxd: Vec4,
    ddxd: Vec4,
) -> Vec4:
    """The PID law (Eq. 17 errors, docs/btsmc.md#pid): (u1, u2, u3, u4).

    gains: K_p (4) [1/s^2], K_i (4) [1/s^3], K_d (4) [1/s] in CHANNELS order; model: the
    nominal model row (controllers/base.py `model_row`); memory: MEMORY_COLS floats, updated
    in place; dt: the control period [s]; s: the state in State's field order (t, phi, theta,
    psi, their rates, z, z_rate); xd, dxd, ddxd: the references and their derivatives.
    Unrolled over the channels (it runs every control step); per channel i:
    integral += e dt; u_i = (x_d'' - K_p e - K_i integral - K_d e') / g_i.
    """
    g0, g1, g2, g3 = input_gains(model, s[1], s[2])
    e0, e1 = s[1] - xd[0], s[2] - xd[1]
    e2, e3 = s[3] - xd[2], s[7] - xd[3]
    de0, de1 = s[4] - dxd[0], s[5] - dxd[1]
    de2, de3 = s[6] - dxd[2], s[8] - dxd[3]
    i0 = memory[0] + e0 * dt
    i1 = memory[1] + e1 * dt
    i2 = memory[2] + e2 * dt
    i3 = memory[3] + e3 * dt
    memory[0], memory[1], memory[2], memory[3] = i0, i1, i2, i3
    memory[4], memory[5], memory[6], memory[7] = e0 * dt, e1 * dt, e2 * dt, e3 * dt
    u_phi = (ddxd[0] - gains[0] * e0 - gains[4] * i0 - gains[8] * de0) / g0
    u_theta = (ddxd[1] - gains[1] * e1 - gains[5] * i1 - gains[9] * de1) / g1
    u_psi = (ddxd[2] - gains[2] * e2 - gains[6] * i2 - gains[10] * de2) / g2
    # z: the known gravity as feed-forward
    u_z = (ddxd[3] - gains[3] * e3 - gains[7] * i3 - gains[11] * de3 + model[GRAVITY]) / g3
    return (u_z, u_phi, u_theta, u_psi)


def pid_unwind(
    gains: Sequence[float], memory: MutableSequence[float], requested: Vec4, got: Vec4
) -> None:
    """Anti-windup by conditional integration (docs/allocation.md): channel i (input u_(j+1))
    takes back its last integral step when that step pushed u_i further past what the rotors
    gave (`got`, the realised u1..u4; the integral acts as -K_i / g_i, g_i > 0)."""
    for i in range(4):
        j = (i + 1) % 4
        d = given_up(requested[j], got[j])
        step = memory[4 + i]
        if d != 0.0 and -gains[4 + i] * step * d > 0.0:
            memory[i] -= step


class PIDParams(ControllerParams):
    kp: Channels[NonNegative] = Channels.all(192.0)
    """proportional gain K_p [1/s^2]"""
    ki: Channels[NonNegative] = Channels.all(512.0)
    """integral gain K_i [1/s^3]"""
    kd: Channels[NonNegative] = Channels.all(24.0)
    """derivative gain K_d [1/s]"""


def pid_gains(params: PIDParams) -> tuple[float, ...]:
    """`params` as the row `pid_law` reads: K_p (4), K_i (4), K_d (4)."""
    return (*params.kp.as_tuple(), *params.ki.as_tuple(), *params.kd.as_tuple())


class PIDController(Controller):
    name = "pid"
    Params = PIDParams

    def __init__(self, params: PIDParams, model, control_period_s: float) -> None:  # type: ignore[no-untyped-def]
        super().__init__(params, model, control_period_s)
        self._gains = pid_gains(params)

    def _diagnostic_names(self) -> tuple[str, ...]:
        return ("phi.integral", "theta.integral", "psi.integral", "z.integral")

    def reset(self) -> None:
        self._memory = [0.0] * MEMORY_COLS
        self._last_u: Vec4 = (0.0, 0.0, 0.0, 0.0)

    def realised(self, u: Vec4) -> None:
        """Anti-windup by conditional integration (`pid_unwind`)."""
        memory = self._memory
        pid_unwind(self._gains, memory, self._last_u, u)
        self.diagnostics[:] = memory[:4]

    def __call__(self, t: float, state: State, ref: Reference) -> Vec4:
        memory = self._memory
        u = pid_law(self._gains, self.model_row, memory, self.dt, state, *ref)
        self.diagnostics[:] = memory[:4]
        self._last_u = u
        return u
