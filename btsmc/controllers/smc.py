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

from typing import Annotated, Any, ClassVar, Literal

from pydantic import Field

from btsmc import CHANNELS
from btsmc.controllers.base import Controller
from btsmc.controllers.btsmc_law import SWITCHING_FUNCTIONS, switching
from btsmc.controllers.params import Channels, ControllerParams
from btsmc.dynamics import ModelCoefficients
from btsmc.state import Reference, State, Vec4

Positive = Annotated[float, Field(gt=0.0)]
NonNegative = Annotated[float, Field(ge=0.0)]

_switching = getattr(switching, "py_func", switching)
"""BTSMC's switching function, the interpreted original: SMC's loop is Python, and a call into
the compiled one from Python costs more than the function (btsmc_law.py)"""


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


class SMCController(Controller):
    name = "smc"
    Params = SMCParams

    def __init__(
        self, params: SMCParams, model: ModelCoefficients, control_period_s: float
    ) -> None:
        super().__init__(params, model, control_period_s)
        self._c = params.c.as_tuple()
        self._k = params.k.as_tuple()
        self._kind = SWITCHING_FUNCTIONS.index(params.switching)
        self._inv_layer = tuple(1.0 / x for x in params.boundary_layer.as_tuple())
        self._nominal = params.nominal_model

    def _diagnostic_names(self) -> tuple[str, ...]:
        return tuple(f"{c}.{d}" for c in CHANNELS for d in ("surface", "f_nominal"))

    def reset(self) -> None:
        for j in range(len(self.diagnostics)):
            self.diagnostics[j] = 0.0

    def nominal_drift(self, state: State) -> Vec4:
        """f_phi, f_theta, f_psi, f_z of Eq. 14 at `state`
        (docs/model.md#control-affine-form-eq-13-14)."""
        m = self.model
        x2, x4, x6, x8 = state.phi_rate, state.theta_rate, state.psi_rate, state.z_rate
        w = state.rotor_speeds
        xi = w[0] - w[1] + w[2] - w[3]  # Xi-bar, Eq. 9
        return (
            m.f1 * x4 * x6 + m.f2 * x2 * x2 + m.f3 * xi * x4,
            m.f4 * x2 * x6 + m.f5 * x4 * x4 + m.f6 * xi * x2,
            m.f7 * x2 * x4 + m.f8 * x6 * x6,
            m.f9 * x8 - m.gravity,
        )

    def __call__(self, t: float, state: State, ref: Reference) -> Vec4:
        gains = self.input_gains(state)
        f = self.nominal_drift(state) if self._nominal else (0.0, 0.0, 0.0, 0.0)
        x = (state.phi, state.theta, state.psi, state.z)
        dx = (state.phi_rate, state.theta_rate, state.psi_rate, state.z_rate)
        xd, dxd, ddxd = ref.value, ref.rate, ref.accel
        diag = self.diagnostics
        kind = self._kind
        u = [0.0, 0.0, 0.0, 0.0]
        for i in range(4):
            e = x[i] - xd[i]
            de = dx[i] - dxd[i]
            c = self._c[i]
            s = c * e + de
            sw = _switching(kind, s, self._inv_layer[i])
            u[i] = (-c * de - f[i] + ddxd[i] - self._k[i] * sw) / gains[i]
            diag[2 * i] = s
            diag[2 * i + 1] = f[i]
        return (u[3], u[0], u[1], u[2])
