"""BTSMC: adaptive fast terminal sliding mode control with an RBF network and a barrier-function
super-twisting switching law (Zhu, Long, Yuan 2025, Eq. 17-27; SPEC.md B§2-4, checklist B§9).

Per channel i in (phi, theta, psi, z), with e = x - x_d and e' = x' - x_d' (Eq. 17):

  s     = a e + b exp(-lambda t) sig^(1-2 beta)(e) + e'                                (Eq. 18)
  zeta  = b exp(-lambda t) [ sig'(e) e' - lambda sig(e) ]                              (Eq. 20)
  f_hat = W_hat^T S(e, e'),   dW_hat/dt = Gamma (s S - sigma W_hat)   (Eq. 27, corrected sign)
  u_eq  = ( -a e' - zeta + x_d'' - f_hat - k sw(s) ) / g_i                             (Eq. 22)
  varpi = kappa t + varrho  (t < t_a),   mu eta / sqrt(mu - |s|)  (t >= t_a)       (Eq. 24-25)
  u_sw  = -varpi |s|^(1/2) sign(s) + v,   v' = -varpi^2 sign(s),  v(0) = 0             (Eq. 23)
  u_i   = u_eq + u_sw       (u_sw is not divided by g_i, SPEC.md B§3.3)                 (Eq. 26)

sig^p is the exact |e|^p sign(e) for beta = 1/2 (then sig = sign(e), zeta = -lambda b E sign e),
with a linear core of half-width `core` for beta < 1/2 (SPEC.md B§2.3). sw is `sign` (the
paper's) or a boundary layer `sat`/`tanh` (ours, Part A.6). t_a is set per channel the first
time |s| <= mu/2 and, for beta = 1/2, 2 b exp(-lambda t) <= mu/2 (SPEC.md B§3.4), and stays set.
The barrier gain caps |s| at (1 - guard) mu (the discrete-time guard) and counts the steps with
|s| >= mu after t_a.

The (u_phi, u_theta, u_psi, u_z) of the four channels are (u2, u3, u4, u1). Scalar `math` only:
this runs once per control step, 200,000 times in a 20 s run at 1e-4 s.
"""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal

from pydantic import Field, model_validator

from btsmc import CHANNELS
from btsmc.controllers.base import Controller
from btsmc.controllers.params import Channels, ControllerParams
from btsmc.controllers.rbf import RBFNetwork
from btsmc.controllers.surface import SWITCHING_FUNCTIONS, sig_power, switching
from btsmc.dynamics import ModelCoefficients
from btsmc.state import Reference, State, Vec4

Positive = Annotated[float, Field(gt=0.0)]
NonNegative = Annotated[float, Field(ge=0.0)]
Beta = Annotated[float, Field(gt=0.0, le=0.5)]

DEFAULT_CORE_BETA_BELOW_HALF = 1e-3
"""epsilon_e, the linear-core half-width used when beta < 1/2 and `core` is not set [rad or m]"""

DIAGNOSTICS_PER_CHANNEL = (
    "surface",  # s, Eq. 18
    "zeta",  # zeta, Eq. 20
    "switching_gain",  # varpi, Eq. 24-25
    "integral",  # v, the super-twisting integral state, Eq. 23
    "t_a",  # the switching time t_a [s], -1 until set
    "weights_norm",  # ||W_hat||, Eq. 27
    "f_hat",  # f_hat = W_hat^T S (plus the gravity feed-forward on z when on)
    "barrier_margin",  # mu - |s|: negative means s left the barrier's domain
    "barrier_exits",  # steps with |s| >= mu after t_a, cumulative
    "u_eq",  # Eq. 22
    "u_sw",  # Eq. 23
)
N_DIAGNOSTICS = len(DIAGNOSTICS_PER_CHANNEL)


class BTSMCParams(ControllerParams):
    """The BTSMC parameters: Section 4's values (SPEC.md B§5.1) by default, each per channel.

    Validated: every range below, and 2 beta a - lambda > 0 per channel (Eq. 19's condition).
    """

    lam: Channels[Positive] = Field(Channels.all(4.0), alias="lambda")
    """lambda, decay rate of the terminal term, Eq. 18 [1/s]"""
    a: Channels[Positive] = Channels.all(50.0)
    """a, linear surface gain, Eq. 18 [1/s]"""
    b: Channels[NonNegative] = Channels.all(85.0)
    """b, terminal-term gain, Eq. 18 [units of e' / e^(1-2 beta)]"""
    beta: Channels[Beta] = Channels.all(0.5)
    """beta, 0 < beta <= 1/2 (erratum 8: beta > 1/2 makes s singular at e = 0), Eq. 18"""
    k: Channels[NonNegative] = Channels.all(100.0)
    """k, the switching gain inside u_eq, Eq. 22 [units of s per second]"""
    kappa: Channels[NonNegative] = Channels.all(2.0)
    """kappa, slope of the pre-switch gain kappa t + varrho, Eq. 24 [1/s]"""
    mu: Channels[Positive] = Channels.all(2.5)
    """mu, half-width of the barrier's domain |s| < mu, Eq. 25 [units of s]"""
    rho: Channels[Positive] = Channels.all(2.0)
    """varrho (printed "rho_i = 2"), the gain offset of Eq. 24 (erratum 21)"""
    eta: Channels[Positive | None] = Channels.all(None)
    """eta of Eq. 25; unset: varrho / sqrt(mu), which makes varpi_b(0) = varrho (SPEC.md B§3.4)"""
    gamma: Channels[NonNegative] = Channels.all(2.0)
    """Gamma, the RBF adaptation gain, Eq. 27"""
    sigma: Channels[NonNegative] = Channels.all(0.001)
    """sigma, the sigma-modification leakage, Eq. 27"""
    core: Channels[NonNegative | None] = Channels.all(None)
    """epsilon_e, half-width of the linear core of sig^(1-2 beta) [rad or m]; unset: 1e-3 for
    beta < 1/2 and 0 (the exact sign) for beta = 1/2. At beta = 1/2 a core is a saturation and
    needs core >= b * timestep (SPEC.md B§2.3)."""
    t_a: Channels[NonNegative | None] = Channels.all(None)
    """a fixed switching time t_a [s]; unset: the event rule of SPEC.md B§3.4"""
    switching: Literal["sign", "sat", "tanh"] = "sign"
    """the function replacing sign(s) in u_eq: `sign` (the paper), `sat` or `tanh` (ours)"""
    boundary_layer: Channels[Positive] = Channels.all(0.05)
    """phi_bl of sat(s/phi_bl), tanh(s/phi_bl) [units of s]; unused with `sign`"""
    barrier_guard: Annotated[float, Field(gt=0.0, lt=1.0)] = 1e-3
    """the discrete-time guard: |s| is capped at (1 - guard) mu inside Eq. 25"""
    rbf_nodes: Annotated[int, Field(ge=1, le=100)] = 5
    """N, the number of RBF nodes (SPEC.md B§4)"""
    rbf_span: Positive = 1.0
    """the centres are (c, c), c evenly spaced in [-span, span] (SPEC.md B§4)"""
    rbf_width: Positive = 2.0
    """b_j, the common Gaussian width (SPEC.md B§4)"""
    gravity_feedforward: bool = False
    """add the known -g to f_hat on z (a non-paper variant, SPEC.md B§4)"""

    @model_validator(mode="after")
    def _finite_time_condition(self) -> BTSMCParams:
        for c in CHANNELS:
            beta, a, lam = getattr(self.beta, c), getattr(self.a, c), getattr(self.lam, c)
            margin = 2.0 * beta * a - lam
            if margin <= 0.0:
                raise ValueError(
                    f"2*beta*a - lambda must be > 0 (Eq. 19), but on channel {c} it is "
                    f"2*{beta:g}*{a:g} - {lam:g} = {margin:g}"
                )
        return self

    def resolved(self) -> dict[str, Any]:
        """Every parameter with its value, named as a scenario names it (`lambda`)."""
        return self.model_dump(mode="json", by_alias=True)

    def eta_value(self, channel: str) -> float:
        """eta, or its default varrho / sqrt(mu) (SPEC.md B§3.4)."""
        eta = getattr(self.eta, channel)
        if eta is not None:
            return float(eta)
        return getattr(self.rho, channel) / math.sqrt(getattr(self.mu, channel))

    def core_value(self, channel: str) -> float:
        """epsilon_e, or its default (1e-3 for beta < 1/2, 0 = exact sign for beta = 1/2)."""
        core = getattr(self.core, channel)
        if core is not None:
            return float(core)
        return DEFAULT_CORE_BETA_BELOW_HALF if getattr(self.beta, channel) < 0.5 else 0.0


class BTSMCController(Controller):
    """The paper's controller, one independent loop per channel (SPEC.md B§9)."""

    name = "btsmc"
    Params = BTSMCParams

    def __init__(
        self, params: BTSMCParams, model: ModelCoefficients, control_period_s: float
    ) -> None:
        super().__init__(params, model, control_period_s)
        p = params
        self._lam = p.lam.as_tuple()
        self._one_lam = len(set(self._lam)) == 1  # then exp(-lambda t) is computed once per call
        self._a = p.a.as_tuple()
        self._b = p.b.as_tuple()
        self._p = tuple(1.0 - 2.0 * beta for beta in p.beta.as_tuple())  # exponent 1 - 2 beta
        self._core = tuple(p.core_value(c) for c in CHANNELS)
        self._k = p.k.as_tuple()
        self._kappa = p.kappa.as_tuple()
        self._mu = p.mu.as_tuple()
        self._half_mu = tuple(m / 2.0 for m in self._mu)
        self._rho = p.rho.as_tuple()
        self._eta = tuple(p.eta_value(c) for c in CHANNELS)
        self._fixed_ta = p.t_a.as_tuple()
        self._switch_kind = SWITCHING_FUNCTIONS.index(p.switching)
        self._inv_layer = tuple(1.0 / x for x in p.boundary_layer.as_tuple())
        self._guard = p.barrier_guard
        self._known_f = (0.0, 0.0, 0.0, -model.gravity if p.gravity_feedforward else 0.0)
        self.networks = tuple(
            RBFNetwork(
                p.rbf_nodes,
                p.rbf_span,
                p.rbf_width,
                getattr(p.gamma, c),
                getattr(p.sigma, c),
            )
            for c in CHANNELS
        )
        # everything a channel's law needs, unpacked once per call (the loop's fast path)
        self._constants = tuple(
            (
                self._a[i],
                self._b[i],
                self._lam[i],
                self._p[i],
                self._core[i],
                self._p[i] == 0.0 and self._core[i] == 0.0,
                self._k[i],
                self._inv_layer[i],
                self._kappa[i],
                self._rho[i],
                self._mu[i],
                self._half_mu[i],
                self._eta[i],
                self._known_f[i],
                self.networks[i],
            )
            for i in range(4)
        )
        self.reset()

    def _diagnostic_names(self) -> tuple[str, ...]:
        return tuple(f"{c}.{d}" for c in CHANNELS for d in DIAGNOSTICS_PER_CHANNEL)

    def reset(self) -> None:
        self.integral = [0.0, 0.0, 0.0, 0.0]
        """v_i, the super-twisting integral states (Eq. 23)"""
        self.switch_time: list[float | None] = list(self._fixed_ta)
        """t_a per channel [s]; None until the event rule fires (SPEC.md B§3.4)"""
        self.barrier_exits = [0, 0, 0, 0]
        for net in self.networks:
            net.reset()
        for j in range(len(self.diagnostics)):
            self.diagnostics[j] = 0.0

    def __call__(self, t: float, state: State, ref: Reference) -> Vec4:
        gains = self.input_gains(state)
        x = (state.phi, state.theta, state.psi, state.z)
        dx = (state.phi_rate, state.theta_rate, state.psi_rate, state.z_rate)
        xd, dxd, ddxd = ref.value, ref.rate, ref.accel
        dt = self.dt
        diag = self.diagnostics
        integral = self.integral
        switch_time = self.switch_time
        kind = self._switch_kind
        guard = self._guard
        u = [0.0, 0.0, 0.0, 0.0]
        exp, sqrt = math.exp, math.sqrt
        shared = exp(-self._lam[0] * t) if self._one_lam else 0.0
        one_lam = self._one_lam
        exits = self.barrier_exits
        j = 0
        for i, consts in enumerate(self._constants):
            a, b, lam, p, core, exact, k, inv_layer, kappa, rho, mu, half_mu, eta, f_known, net = (
                consts
            )
            e = x[i] - xd[i]
            de = dx[i] - dxd[i]
            # Eq. 18 and Eq. 20
            decay = (b * (shared if one_lam else exp(-lam * t))) if b != 0.0 else 0.0
            if exact:  # beta = 1/2, no core: sig^0 = sign(e), slope 0
                sg = 1.0 if e > 0.0 else (-1.0 if e < 0.0 else 0.0)
                slope = 0.0
            else:
                sg, slope = sig_power(e, p, core)
            s = a * e + decay * sg + de
            zeta = decay * (slope * de - lam * sg)
            # the RBF estimate with the weights before this step, then Eq. 27 (corrected sign)
            f_net, w_norm = net.estimate_and_adapt(e, de, s, dt)
            f_hat = f_net + f_known
            # Eq. 22
            if kind == 0:
                sw = 1.0 if s > 0.0 else (-1.0 if s < 0.0 else 0.0)
            else:
                sw = switching(kind, s, inv_layer)
            u_eq = (-a * de - zeta + ddxd[i] - f_hat - k * sw) / gains[i]
            # Eq. 24-25 with the t_a rule of SPEC.md B§3.4
            abs_s = abs(s)
            ta = switch_time[i]
            if (
                ta is None
                and abs_s <= half_mu
                and (p != 0.0 or 2.0 * decay <= half_mu)  # the beta = 1/2 jump condition
            ):
                ta = switch_time[i] = t
            if ta is not None and t >= ta:
                cap = (1.0 - guard) * mu  # barrier_gain(s, mu, eta, guard), inlined
                varpi = mu * eta / sqrt(mu - (cap if abs_s > cap else abs_s))
                if abs_s >= mu:
                    exits[i] += 1
            else:
                varpi = kappa * t + rho
            # Eq. 23: super-twisting with the integral state v
            sgn_s = 1.0 if s > 0.0 else (-1.0 if s < 0.0 else 0.0)
            v = integral[i]
            u_sw = -varpi * sqrt(abs_s) * sgn_s + v
            integral[i] = v - dt * varpi * varpi * sgn_s
            # Eq. 26
            u[i] = u_eq + u_sw
            diag[j : j + N_DIAGNOSTICS] = (  # in DIAGNOSTICS_PER_CHANNEL order, in place
                s,
                zeta,
                varpi,
                v,
                ta if ta is not None else -1.0,
                w_norm,
                f_hat,
                mu - abs_s,
                float(exits[i]),
                u_eq,
                u_sw,
            )
            j += N_DIAGNOSTICS
        return (u[3], u[0], u[1], u[2])
