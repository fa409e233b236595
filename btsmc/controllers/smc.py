"""The SMC baseline (docs/btsmc.md#smc): the paper's "SMC [10]", which our sources could not
identify (erratum E30 in docs/model.md), defined as BTSMC with b = 0, no network and no u_sw:

    s   = c e + e'                                           (linear surface, e = x - x_d)
    u_i = ( -c e' - f_i,nominal + x_d'' - k sign(s) ) / g_i  (Eq. 22 with f_hat := f_nominal)

f_i,nominal is the drift of Eq. 14 from the nominal model (f1..f9 and the rotor speeds' Xi-bar),
f_z including -g. sign may be replaced by sat/tanh with a boundary layer, as in BTSMC.

Gains (ours, docs/btsmc.md#baselines): c = 50 /s and k = 100 are BTSMC's own Section 4 values
a = 50 and k = 100. We keep them rather than tuning: with the same linear surface slope and the
same reaching gain the baseline differs from BTSMC only in what the paper adds (the terminal
term, the RBF network and the barrier super-twisting law), which is the comparison the paper
claims to make. On paper-step (analytic, ideal) they give RMSEs of 0.83, 0.67, 0.73 and 0.47
times the paper's SMC column (Table 2): this SMC, with the exact nominal model and a constant-
rate reaching phase, is faster than the paper's unidentified one. Held fixed for every scenario.
"""

from __future__ import annotations

from collections.abc import MutableSequence, Sequence
from typing import Annotated, Any, ClassVar, Literal

from pydantic import Field

from btsmc import CHANNELS
from btsmc.controllers.base import GRAVITY, Controller, input_gains
from btsmc.controllers.btsmc_law import SWITCHING_FUNCTIONS, switching
from btsmc.controllers.params import Channels, ControllerParams
from btsmc.dynamics import ModelCoefficients
from btsmc.state import Reference, State, Vec4

Positive = Annotated[float, Field(gt=0.0)]
NonNegative = Annotated[float, Field(ge=0.0)]

switching_function = getattr(switching, "py_func", switching)
"""BTSMC's switching function, the interpreted original: SMC's law runs as Python in the
per-case loop, and a call into the compiled one from Python costs more than the function
(btsmc_law.py); the batch engine compiles this same function into its kernels"""

GAIN_COLS = 14
"""SMC's constants as one row (`smc_law`): c (4), k (4), 1 / boundary layer (4), the switching
function's index in SWITCHING_FUNCTIONS, nominal model (1.0 on)"""


def nominal_drift(model: Sequence[float], s: Sequence[float], speeds: Sequence[float]) -> Vec4:
    """f_phi, f_theta, f_psi, f_z of Eq. 14 (docs/model.md#control-affine-form-eq-13-14) for the
    model row `model` (controllers/base.py `model_row`), the state `s` in State's field order
    and the rotor speeds w_i [rad/s]."""
    x2, x4, x6, x8 = s[4], s[5], s[6], s[8]
    xi = speeds[0] - speeds[1] + speeds[2] - speeds[3]  # Xi-bar, Eq. 9
    return (
        model[0] * x4 * x6 + model[1] * x2 * x2 + model[2] * xi * x4,  # f1, f2, f3
        model[3] * x2 * x6 + model[4] * x4 * x4 + model[5] * xi * x2,  # f4, f5, f6
        model[6] * x2 * x4 + model[7] * x6 * x6,  # f7, f8
        model[8] * x8 - model[GRAVITY],  # f9
    )


def smc_law(
    gains: Sequence[float],
    model: Sequence[float],
    s: Sequence[float],
    speeds: Sequence[float],
    xd: Vec4,
    dxd: Vec4,
    ddxd: Vec4,
    diagnostics: MutableSequence[float],
) -> Vec4:
    """The SMC law (Eq. 22 with f_hat := f_nominal, docs/btsmc.md#smc): (u1, u2, u3, u4).

    gains: a GAIN_COLS row; model: the nominal model row; s: the state in State's field order;
    speeds: the rotor speeds w_i [rad/s]; xd, dxd, ddxd: the references and their derivatives;
    diagnostics: 8 floats written in place, (surface s, f_nominal) per channel."""
    g = input_gains(model, s[1], s[2])
    f = nominal_drift(model, s, speeds) if gains[13] != 0.0 else (0.0, 0.0, 0.0, 0.0)
    x = (s[1], s[2], s[3], s[7])
    dx = (s[4], s[5], s[6], s[8])
    kind = int(gains[12])
    u0 = u1 = u2 = u3 = 0.0
    for i in range(4):
        e = x[i] - xd[i]
        de = dx[i] - dxd[i]
        c = gains[i]
        surface = c * e + de
        sw = switching_function(kind, surface, gains[8 + i])
        u = (-c * de - f[i] + ddxd[i] - gains[4 + i] * sw) / g[i]
        diagnostics[2 * i] = surface
        diagnostics[2 * i + 1] = f[i]
        if i == 0:
            u0 = u
        elif i == 1:
            u1 = u
        elif i == 2:
            u2 = u
        else:
            u3 = u
    return (u3, u0, u1, u2)


class SMCParams(ControllerParams):
    ROTORS_TUNING: ClassVar[dict[str, Any]] = {"switching": "sat", "boundary_layer": 10.0}
    """the `rotors` tuning: the same surface and reaching gain k = 100, its sign smoothed by a
    boundary layer of 10 (a linear gain k / phi_bl = 10 /s near s = 0), so that the command
    stays within what the rotors make (README, real rotors)"""

    c: Channels[Positive] = Channels.all(50.0)
    """c, slope of the linear surface s = c e + e' [1/s]"""
    k: Channels[NonNegative] = Channels.all(100.0)
    """k, the reaching gain [units of s per second]"""
    switching: Literal["sign", "sat", "tanh"] = "sign"
    """sign(s) as in the paper, or a boundary layer `sat`/`tanh` (ours)"""
    boundary_layer: Channels[Positive] = Channels.all(0.05)
    """phi_bl of sat(s/phi_bl), tanh(s/phi_bl) [units of s]; unused with `sign`"""
    nominal_model: bool = True
    """cancel the nominal drift f_i (Eq. 14); false: f_nominal = 0"""


def smc_gains(params: SMCParams) -> tuple[float, ...]:
    """`params` as the GAIN_COLS row `smc_law` reads."""
    return (
        *params.c.as_tuple(),
        *params.k.as_tuple(),
        *(1.0 / x for x in params.boundary_layer.as_tuple()),
        float(SWITCHING_FUNCTIONS.index(params.switching)),
        1.0 if params.nominal_model else 0.0,
    )


class SMCController(Controller):
    name = "smc"
    Params = SMCParams

    def __init__(
        self, params: SMCParams, model: ModelCoefficients, control_period_s: float
    ) -> None:
        super().__init__(params, model, control_period_s)
        self._gains = smc_gains(params)

    def _diagnostic_names(self) -> tuple[str, ...]:
        return tuple(f"{c}.{d}" for c in CHANNELS for d in ("surface", "f_nominal"))

    def reset(self) -> None:
        for j in range(len(self.diagnostics)):
            self.diagnostics[j] = 0.0

    def nominal_drift(self, state: State) -> Vec4:
        """f_phi, f_theta, f_psi, f_z of Eq. 14 at `state` (`nominal_drift`)."""
        return nominal_drift(self.model_row, state, state.rotor_speeds)

    def __call__(self, t: float, state: State, ref: Reference) -> Vec4:
        return smc_law(
            self._gains, self.model_row, state, state.rotor_speeds, *ref, self.diagnostics
        )
