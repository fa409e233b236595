"""BTSMC: adaptive fast terminal sliding mode control with an RBF network and a barrier-function
super-twisting switching law (Zhu, Long, Yuan 2025, Eq. 17-27; docs/btsmc.md, its steps in
docs/btsmc.md#per-step-algorithm).

The law itself, Eq. 17-27 per channel, is btsmc_law.py (compiled with numba); this module holds
its parameters, their validation, and the controller that packs them for it.

sig^p is the exact |e|^p sign(e) for beta = 1/2 (then sig = sign(e), zeta = -lambda b E sign e),
with a linear core of half-width `core` for beta < 1/2 (docs/btsmc.md#linear-core). sw is `sign`
(the paper's) or a boundary layer `sat`/`tanh` (ours, docs/btsmc.md#switching-function-in-eq-22).
t_a is set per channel the first time |s| <= mu/2 and, for beta = 1/2, 2 b exp(-lambda t) <=
mu/2 (docs/btsmc.md#switching-time-rule), and stays set.
The barrier gain caps |s| at (1 - guard) mu (the discrete-time guard) and counts the steps with
|s| >= mu after t_a.

The (u_phi, u_theta, u_psi, u_z) of the four channels are (u2, u3, u4, u1).
"""

from __future__ import annotations

import math
from typing import Annotated, Any, ClassVar, Literal

import numpy as np
from pydantic import Field, model_validator

from btsmc import CHANNELS
from btsmc.controllers import btsmc_law as law
from btsmc.controllers.base import Controller, input_gains
from btsmc.controllers.btsmc_law import (
    DIAGNOSTICS_PER_CHANNEL,
    N_DIAGNOSTICS,
    SWITCH_TIME,
    SWITCHING_FUNCTIONS,
    WEIGHTS,
    btsmc_law,
    btsmc_unwind,
    memory_size,
    rbf_centres,
)
from btsmc.controllers.params import Channels, ControllerParams
from btsmc.dynamics import ModelCoefficients
from btsmc.mixer import channel_given_up
from btsmc.state import Reference, State, Vec4

Positive = Annotated[float, Field(gt=0.0)]
NonNegative = Annotated[float, Field(ge=0.0)]
Beta = Annotated[float, Field(gt=0.0, le=0.5)]

DEFAULT_CORE_BETA_BELOW_HALF = 1e-3
"""epsilon_e, the linear-core half-width used when beta < 1/2 and `core` is not set [rad or m]"""


class BTSMCParams(ControllerParams):
    """The BTSMC parameters: Section 4's values by default, each per channel
    (docs/btsmc.md#section-4-parameters).

    Validated: every range below, and 2 beta a - lambda > 0 per channel (Eq. 19's condition).
    """

    ROTORS_TUNING: ClassVar[dict[str, Any]] = {
        "switching": "tanh",
        "boundary_layer": 1.0,
        "k": 10.0,
        "beta": 0.3,
        "b": 5.0,
        "rho": 0.2,
        "kappa": 0.2,
        "gamma": 0.2,
        "mu": 10.0,
        "barrier_guard": 0.01,
        "gravity_feedforward": True,
    }
    """the `rotors` tuning: the same surface, network and barrier super-twisting law, with the
    switching term of u_eq smoothed (tanh, boundary layer 1), a reaching gain the rotors can
    deliver (k = 10), the fast-terminal surface with its linear core (beta = 0.3) and a terminal
    gain b = 5 (with 85 the core's slope makes zeta ask hundreds of N when e crosses 0 at speed),
    a softer super-twisting gain (varrho = 0.2, kappa = 0.2) in a wider barrier (mu = 10) whose
    guarded gain stops at varrho / sqrt(0.01) = 2, a slower network (Gamma = 0.2), and -g known
    to the nominal model. With Section 4's varrho, kappa, Gamma and guard, the sqrt(|s|) term
    (not divided by g_i) and the adapting weights set up an oscillation through the 10 ms rotor
    lag at 55 deg of tilt (README, real rotors)."""

    lam: Channels[Positive] = Field(Channels.all(4.0), alias="lambda")
    """lambda, decay rate of the terminal term, Eq. 18 [1/s]"""
    a: Channels[Positive] = Channels.all(50.0)
    """a, linear surface gain, Eq. 18 [1/s]"""
    b: Channels[NonNegative] = Channels.all(85.0)
    """b, terminal-term gain, Eq. 18 [units of e' / e^(1-2 beta)]"""
    beta: Channels[Beta] = Channels.all(0.5)
    """beta, 0 < beta <= 1/2 (beta > 1/2 makes s singular at e = 0: erratum E8 in
    docs/model.md), Eq. 18"""
    k: Channels[NonNegative] = Channels.all(100.0)
    """k, the switching gain inside u_eq, Eq. 22 [units of s per second]"""
    kappa: Channels[NonNegative] = Channels.all(2.0)
    """kappa, slope of the pre-switch gain kappa t + varrho, Eq. 24 [1/s]"""
    mu: Channels[Positive] = Channels.all(2.5)
    """mu, half-width of the barrier's domain |s| < mu, Eq. 25 [units of s]"""
    rho: Channels[Positive] = Channels.all(2.0)
    """varrho (printed "rho_i = 2"), the gain offset of Eq. 24 (erratum E21 in docs/model.md)"""
    eta: Channels[Positive | None] = Channels.all(None)
    """eta of Eq. 25; unset: varrho / sqrt(mu), which makes varpi_b(0) = varrho
    (docs/btsmc.md#r7-default-eta)"""
    gamma: Channels[NonNegative] = Channels.all(2.0)
    """Gamma, the RBF adaptation gain, Eq. 27"""
    sigma: Channels[NonNegative] = Channels.all(0.001)
    """sigma, the sigma-modification leakage, Eq. 27"""
    core: Channels[NonNegative | None] = Channels.all(None)
    """epsilon_e, half-width of the linear core of sig^(1-2 beta) [rad or m]; unset: 1e-3 for
    beta < 1/2 and 0 (the exact sign) for beta = 1/2. At beta = 1/2 a core is a saturation and
    needs core >= b * timestep (docs/btsmc.md#linear-core)."""
    t_a: Channels[NonNegative | None] = Channels.all(None)
    """a fixed switching time t_a [s]; unset: the event rule of docs/btsmc.md#switching-time-rule"""
    switching: Literal["sign", "sat", "tanh"] = "sign"
    """the function replacing sign(s) in u_eq: `sign` (the paper), `sat` or `tanh` (ours)"""
    boundary_layer: Channels[Positive] = Channels.all(0.05)
    """phi_bl of sat(s/phi_bl), tanh(s/phi_bl) [units of s]; unused with `sign`"""
    barrier_guard: Annotated[float, Field(gt=0.0, lt=1.0)] = 1e-3
    """the discrete-time guard: |s| is capped at (1 - guard) mu inside Eq. 25"""
    rbf_nodes: Annotated[int, Field(ge=1, le=100)] = 5
    """N, the number of RBF nodes (docs/btsmc.md#r8-rbf-inputs-and-layout)"""
    rbf_span: Positive = 1.0
    """the centres are (c, c), c evenly spaced in [-span, span]
    (docs/btsmc.md#r8-rbf-inputs-and-layout)"""
    rbf_width: Positive = 2.0
    """b_j, the common Gaussian width (docs/btsmc.md#r8-rbf-inputs-and-layout)"""
    gravity_feedforward: bool = False
    """add the known -g to f_hat on z (a non-paper variant, docs/btsmc.md#rbf-network-eq-27)"""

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
        """eta, or its default varrho / sqrt(mu) (docs/btsmc.md#r7-default-eta)."""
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
    """The paper's controller, one independent loop per channel (docs/btsmc.md#per-step-algorithm).

    The per-step law is btsmc_law.btsmc_law (compiled); this class validates and packs its
    parameters, holds its state in one float64 array (`memory`), and exposes the diagnostics as
    a view into it.
    """

    name = "btsmc"
    Params = BTSMCParams

    def __init__(
        self, params: BTSMCParams, model: ModelCoefficients, control_period_s: float
    ) -> None:
        super().__init__(params, model, control_period_s)
        p = params
        nodes = p.rbf_nodes
        centres = rbf_centres(nodes, p.rbf_span)
        kind = float(SWITCHING_FUNCTIONS.index(p.switching))
        known_f = (0.0, 0.0, 0.0, -model.gravity if p.gravity_feedforward else 0.0)
        self.params_array = np.zeros((4, law.N_PARAMS + nodes))
        """the constants of btsmc_law, per channel (btsmc_law's A .. DT, then the centres)"""
        for i, c in enumerate(CHANNELS):
            row = self.params_array[i]
            power, core = 1.0 - 2.0 * getattr(p.beta, c), p.core_value(c)
            row[law.A] = getattr(p.a, c)
            row[law.B] = getattr(p.b, c)
            row[law.LAM] = getattr(p.lam, c)
            row[law.P] = power
            row[law.CORE] = core
            row[law.EXACT_SIGN] = 1.0 if power == 0.0 and core == 0.0 else 0.0
            row[law.K] = getattr(p.k, c)
            row[law.INV_LAYER] = 1.0 / getattr(p.boundary_layer, c)
            row[law.SWITCH_KIND] = kind
            row[law.KAPPA] = getattr(p.kappa, c)
            row[law.RHO] = getattr(p.rho, c)
            row[law.MU] = getattr(p.mu, c)
            row[law.ETA] = p.eta_value(c)
            row[law.GUARD] = p.barrier_guard
            row[law.F_KNOWN] = known_f[i]
            row[law.GAMMA] = getattr(p.gamma, c)
            row[law.SIGMA] = getattr(p.sigma, c)
            row[law.INV_TWO_WIDTH_SQ] = 1.0 / (2.0 * p.rbf_width * p.rbf_width)
            row[law.DT] = control_period_s
            row[law.N_PARAMS :] = centres
        self._nodes = nodes
        self.memory = np.zeros(memory_size(nodes))
        """the law's state: v_i, t_a, exit counts, W_hat, then the diagnostics (btsmc_law)"""
        diag0 = WEIGHTS + 4 * nodes
        self.diagnostics = self.memory[diag0 : diag0 + 4 * N_DIAGNOSTICS]  # type: ignore[assignment]
        self._fixed_ta = tuple(-1.0 if ta is None else float(ta) for ta in p.t_a.as_tuple())
        self._law = btsmc_law
        self._unwind = btsmc_unwind
        self._params_view = self.params_array
        self._last_u: Vec4 = (0.0, 0.0, 0.0, 0.0)
        self._last_t = 0.0
        self._last_gains: Vec4 = (1.0, 1.0, 1.0, 1.0)

    def _diagnostic_names(self) -> tuple[str, ...]:
        return tuple(f"{c}.{d}" for c in CHANNELS for d in DIAGNOSTICS_PER_CHANNEL)

    def reset(self) -> None:
        """v_i = 0, W_hat = 0, t_a unset (or the fixed t_a), no exits, diagnostics 0."""
        self.memory[:] = 0.0
        self.memory[SWITCH_TIME : SWITCH_TIME + 4] = self._fixed_ta

    @property
    def weights(self) -> np.ndarray:
        """W_hat, one row of N weights per channel (a view: it changes as the run goes)."""
        return self.memory[WEIGHTS : WEIGHTS + 4 * self._nodes].reshape(4, self._nodes)

    def __call__(self, t: float, state: State, ref: Reference) -> Vec4:
        gains = input_gains(self.model_row, state.phi, state.theta)
        u = self._law(
            t,
            (state.phi, state.theta, state.psi, state.z),
            (state.phi_rate, state.theta_rate, state.psi_rate, state.z_rate),
            ref.value,
            ref.rate,
            ref.accel,
            gains,
            self._params_view,
            self.memory,
        )
        self._last_t, self._last_u, self._last_gains = t, u, gains
        return u

    def realised(self, u: Vec4) -> None:
        """Anti-windup (btsmc_law.btsmc_unwind): what each channel gave up this step."""
        req = self._last_u
        self._unwind(
            self._last_t,
            channel_given_up(req, u),  # channels (phi, theta, psi, z) are (u2, u3, u4, u1)
            self._last_gains,
            self._params_view,
            self.memory,
        )
