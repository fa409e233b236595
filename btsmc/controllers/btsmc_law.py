"""The per-step BTSMC law of all four channels, compiled with numba (Eq. 18-27; docs/btsmc.md).

This module is what BTSMC computes at each control step; `btsmc.py` holds its parameters and
hands them here packed in arrays. Per channel i in (phi, theta, psi, z), with e = x - x_d and
e' = x' - x_d' (Eq. 17):

  s     = a e + b exp(-lambda t) sig^(1-2 beta)(e) + e'                                (Eq. 18)
  zeta  = b exp(-lambda t) [ sig'(e) e' - lambda sig(e) ]                              (Eq. 20)
  f_hat = W_hat^T S(e, e'),   dW_hat/dt = Gamma (s S - sigma W_hat)   (Eq. 27, corrected sign)
  u_eq  = ( -a e' - zeta + x_d'' - f_hat - k sw(s) ) / g_i                             (Eq. 22)
  varpi = kappa t + varrho  (t < t_a),   mu eta / sqrt(mu - |s|)  (t >= t_a)       (Eq. 24-25)
  u_sw  = -varpi |s|^(1/2) sign(s) + v,   v' = -varpi^2 sign(s),  v(0) = 0             (Eq. 23)
  u_i   = u_eq + u_sw       (u_sw is not divided by g_i, reading R3)                    (Eq. 26)

The readings Rn are those of docs/btsmc.md#readings-we-chose, the errata En those of
docs/model.md#errata. The RBF network (docs/btsmc.md#rbf-network-eq-27) has N Gaussian nodes on
Xi = (e, e'), centres (c_j, c_j) with c_j evenly spaced in [-span, span], a common width b_w:
S_j = exp(-||Xi - c_j||^2 / (2 b_w^2)). The paper prints "+ sigma W_hat" in Eq. 27 (positive
feedback on the weights); erratum E15 (docs/model.md#e15-adaptation-sign-eq-27) gives the
sigma-modification sign used here. f_hat uses the weights before this step; then one
forward-Euler step of Eq. 27 over the control period.

Why compiled: the law runs once per control step, 200,000 times in a 20 s run at 1e-4 s, and in
the interpreter it cost about 17 us a call, the largest share of a logged step (the speed
work, benchmarks/bench_step.py). The functions here are plain Python on floats and float64 arrays;
`numba.njit` compiles them on first use and caches the machine code in __pycache__. Setting
NUMBA_DISABLE_JIT=1 runs this very source in the interpreter instead, with the same numbers
(tests/integration/test_btsmc_law_cli.py holds the two to each other bit for bit). Every function numba compiles
for the law lives in this one file on purpose: numba's cache notices edits to the file of the
function it compiled, not to files it calls into.

Array layouts (built by btsmc.controllers.btsmc.BTSMCController):

  params[i, :]  per channel i, the constants A .. DT below, then the RBF centres c_j
  memory        INTEGRAL (v_i), SWITCH_TIME (t_a per channel, < 0 until set), EXITS (steps with
                |s| >= mu after t_a, as floats), the weights W_hat (4 x N, row by row), the
                diagnostics (4 x N_DIAGNOSTICS, in DIAGNOSTICS_PER_CHANNEL order), and last the
                anti-windup block (`unwind_offsets`): v_i before this step, the time the
                pre-switch gain's clock stood still per channel, the change of f_hat this step
                made, and W_hat before this step

Anti-windup (`btsmc_unwind`): when the rotors could not realise channel i's command, called
after the law with what each channel gave up (requested minus realised u_i), it takes back this
step's integration of v_i and of W_hat_i where that integration pushed u_i further past what the
rotors gave, and stops the pre-switch gain's clock (varpi = kappa t + varrho grows with t, so
before t_a the clock of channel i counts only the steps the rotors followed). A run in which the
rotors never saturate never calls it: its clocks stand at 0 and the law is Eq. 18-27 exactly.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from btsmc.state import Vec4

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

SWITCHING_FUNCTIONS = ("sign", "sat", "tanh")
"""What replaces sign(s) in u_eq (Eq. 22): the paper's `sign`, or a boundary layer (ours)."""

# columns of params[i, :], per channel i (numba reads these module ints as constants)
A = 0  # a, linear surface gain, Eq. 18 [1/s]
B = 1  # b, terminal-term gain, Eq. 18
LAM = 2  # lambda, decay rate of the terminal term, Eq. 18 [1/s]
P = 3  # the exponent 1 - 2 beta of sig^p, Eq. 18
CORE = 4  # half-width of sig's linear core [rad or m]; 0: none (docs/btsmc.md#linear-core)
EXACT_SIGN = 5  # 1.0 when p = 0 and core = 0: sig is the exact sign(e), slope 0
K = 6  # the switching gain inside u_eq, Eq. 22
INV_LAYER = 7  # 1 / the boundary layer of sat and tanh [1 / units of s]
SWITCH_KIND = 8  # index in SWITCHING_FUNCTIONS, as a float
KAPPA = 9  # slope of the pre-switch gain, Eq. 24 [1/s]
RHO = 10  # varrho, the offset of the pre-switch gain, Eq. 24
MU = 11  # half-width of the barrier's domain |s| < mu, Eq. 25
ETA = 12  # eta of Eq. 25
GUARD = 13  # |s| is capped at (1 - guard) mu: docs/btsmc.md#discrete-time-guard
F_KNOWN = 14  # a known drift added to f_hat (-g on z with gravity_feedforward), Eq. 22
GAMMA = 15  # Gamma, the RBF adaptation gain, Eq. 27
SIGMA = 16  # sigma, the sigma-modification leakage, Eq. 27
INV_TWO_WIDTH_SQ = 17  # 1 / (2 b_w^2), the RBF width term [1 / units of Xi^2]
DT = 18  # the control period [s]
N_PARAMS = 19
"""params[i, N_PARAMS:] are the channel's RBF centres c_j"""

INTEGRAL, SWITCH_TIME, EXITS, WEIGHTS = 0, 4, 8, 12
"""offsets in `memory` (see the module docstring); the diagnostics follow the 4 N weights"""


def rbf_centres(nodes: int, span: float) -> list[float]:
    """c_j, evenly spaced in [-span, span] (0 for a single node), reading R8."""
    if nodes == 1:
        return [0.0]
    return [-span + 2.0 * span * j / (nodes - 1) for j in range(nodes)]


def memory_size(nodes: int) -> int:
    """The length of `memory` for N = `nodes` RBF nodes."""
    return WEIGHTS + 4 * nodes + 4 * N_DIAGNOSTICS + 12 + 4 * nodes


@njit(cache=True)
def unwind_offsets(nodes: int) -> tuple[int, int, int, int]:
    """Offsets in `memory` of the anti-windup block: v before this step (4), the stopped time of
    the pre-switch gain's clock (4), the change of f_hat this step (4), W_hat before (4 N)."""
    prev_v = WEIGHTS + 4 * nodes + 4 * N_DIAGNOSTICS
    return prev_v, prev_v + 4, prev_v + 8, prev_v + 12


@njit(cache=True)
def sig_power(e: float, p: float, core: float) -> tuple[float, float]:
    """sig^p(e) = |e|^p sign(e) and its slope d/de (docs/btsmc.md#linear-core), for 0 <= p < 1.

    With a linear core of half-width `core` > 0 (units of e), |e| < core gives
    core^(p-1) e (slope core^(p-1)): continuous and non-singular at e = 0. p = 0 with core = 0
    is the exact sign of the beta = 1/2 surface (slope 0; its jump at e = 0 carries no zeta).
    """
    a = abs(e)
    if a < core:
        slope = core ** (p - 1.0)
        return slope * e, slope
    if a == 0.0:
        return 0.0, 0.0
    if p == 0.0:
        return (1.0 if e > 0.0 else -1.0), 0.0
    mag = a**p
    return (mag if e > 0.0 else -mag), p * mag / a


@njit(cache=True)
def switching(kind: int, s: float, inv_layer: float) -> float:
    """The switching function of Eq. 22 at s: kind 0 = sign(s) (sign(0) = 0, reading R10),
    1 = sat(s/phi), 2 = tanh(s/phi), with inv_layer = 1/phi, phi the boundary layer [units of s].
    """
    if kind == 0:
        return 1.0 if s > 0.0 else (-1.0 if s < 0.0 else 0.0)
    x = s * inv_layer
    if kind == 1:
        return 1.0 if x > 1.0 else (-1.0 if x < -1.0 else x)
    return math.tanh(x)


@njit(cache=True)
def barrier_gain(s: float, mu: float, eta: float, guard: float) -> float:
    """varpi_b(s) = mu eta / sqrt(mu - |s|) (Eq. 25, docs/btsmc.md#barrier-gain-eq-25), finite for
    every s.

    Continuous time keeps |s| < mu after t_a; in discrete time |s| can step past mu, so |s| is
    capped at (1 - guard) mu before the square root (the guard is a fraction, e.g. 1e-3). The
    largest value is then mu eta / sqrt(guard mu).
    """
    a = abs(s)
    cap = (1.0 - guard) * mu
    if a > cap:
        a = cap
    return mu * eta / math.sqrt(mu - a)


@njit(cache=True)
def rbf_estimate_and_adapt(
    memory: np.ndarray,
    start: int,
    prev: int,
    centres: np.ndarray,
    inv_two_width_sq: float,
    gain_dt: float,
    leak: float,
    x1: float,
    x2: float,
    s: float,
) -> tuple[float, float]:
    """f_hat = W_hat^T S(x1, x2) with the weights memory[start : start + N] before this step,
    then one forward-Euler step of Eq. 27 (gain_dt = Gamma dt) in place, the weights before it
    kept at memory[prev : prev + N]; returns (f_hat, ||W_hat|| after the step, the change of
    f_hat at this Xi that the step made)."""
    f = 0.0
    norm_sq = 0.0
    df = 0.0
    for j in range(centres.shape[0]):
        c = centres[j]
        d1 = x1 - c
        d2 = x2 - c
        sj = math.exp(-(d1 * d1 + d2 * d2) * inv_two_width_sq)
        wj = memory[start + j]
        memory[prev + j] = wj
        f += wj * sj
        step = gain_dt * (s * sj - leak * wj)
        wj += step
        df += step * sj
        memory[start + j] = wj
        norm_sq += wj * wj
    return f, math.sqrt(norm_sq), df


@njit(cache=True)
def btsmc_law(
    t: float,
    x: Vec4,
    dx: Vec4,
    xd: Vec4,
    dxd: Vec4,
    ddxd: Vec4,
    gains: Vec4,
    params: np.ndarray,
    memory: np.ndarray,
) -> Vec4:
    """(u1, u2, u3, u4) at time t [s], updating `memory` (states and diagnostics) in place.

    x, dx: (phi, theta, psi, z) and their rates; xd, dxd, ddxd: the references and their first
    and second derivatives; gains: g_i of Eq. 14 in the same order. The channels' u are
    (u_phi, u_theta, u_psi, u_z) = (u2, u3, u4, u1).
    """
    nodes = params.shape[1] - N_PARAMS
    diag0 = WEIGHTS + 4 * nodes
    prev_v, clock, delta_f, prev_w = unwind_offsets(nodes)
    u_phi = u_theta = u_psi = u_z = 0.0
    for i in range(4):
        row = params[i]
        a = row[A]
        lam = row[LAM]
        p = row[P]
        mu = row[MU]
        dt = row[DT]
        e = x[i] - xd[i]
        de = dx[i] - dxd[i]
        # Eq. 18 and Eq. 20
        decay = row[B] * math.exp(-lam * t) if row[B] != 0.0 else 0.0
        if row[EXACT_SIGN] != 0.0:  # beta = 1/2, no core: sig^0 = sign(e), slope 0
            sg = 1.0 if e > 0.0 else (-1.0 if e < 0.0 else 0.0)
            slope = 0.0
        else:
            sg, slope = sig_power(e, p, row[CORE])
        s = a * e + decay * sg + de
        zeta = decay * (slope * de - lam * sg)
        # the RBF estimate with the weights before this step, then Eq. 27 (corrected sign)
        f_net, w_norm, df = rbf_estimate_and_adapt(
            memory,
            WEIGHTS + i * nodes,
            prev_w + i * nodes,
            row[N_PARAMS:],
            row[INV_TWO_WIDTH_SQ],
            row[GAMMA] * dt,
            row[SIGMA],
            e,
            de,
            s,
        )
        memory[delta_f + i] = df
        f_hat = f_net + row[F_KNOWN]
        # Eq. 22
        sw = switching(int(row[SWITCH_KIND]), s, row[INV_LAYER])
        u_eq = (-a * de - zeta + ddxd[i] - f_hat - row[K] * sw) / gains[i]
        # Eq. 24-25 with the t_a rule (docs/btsmc.md#switching-time-rule); t_a < 0: not set yet
        abs_s = abs(s)
        ta = memory[SWITCH_TIME + i]
        if (
            ta < 0.0
            and abs_s <= mu / 2.0
            and (p != 0.0 or 2.0 * decay <= mu / 2.0)  # the beta = 1/2 jump condition
        ):
            ta = t
            memory[SWITCH_TIME + i] = t
        if ta >= 0.0 and t >= ta:
            varpi = barrier_gain(s, mu, row[ETA], row[GUARD])
            if abs_s >= mu:
                memory[EXITS + i] += 1.0
        else:  # the clock stands still while the rotors cannot follow (btsmc_unwind)
            varpi = row[KAPPA] * (t - memory[clock + i]) + row[RHO]
        # Eq. 23: super-twisting with the integral state v
        sgn_s = 1.0 if s > 0.0 else (-1.0 if s < 0.0 else 0.0)
        v = memory[INTEGRAL + i]
        memory[prev_v + i] = v
        u_sw = -varpi * math.sqrt(abs_s) * sgn_s + v
        memory[INTEGRAL + i] = v - dt * varpi * varpi * sgn_s
        # Eq. 26, and the diagnostics in DIAGNOSTICS_PER_CHANNEL order
        j = diag0 + i * N_DIAGNOSTICS
        memory[j] = s
        memory[j + 1] = zeta
        memory[j + 2] = varpi
        memory[j + 3] = v
        memory[j + 4] = ta
        memory[j + 5] = w_norm
        memory[j + 6] = f_hat
        memory[j + 7] = mu - abs_s
        memory[j + 8] = memory[EXITS + i]
        memory[j + 9] = u_eq
        memory[j + 10] = u_sw
        if i == 0:
            u_phi = u_eq + u_sw
        elif i == 1:
            u_theta = u_eq + u_sw
        elif i == 2:
            u_psi = u_eq + u_sw
        else:
            u_z = u_eq + u_sw
    return (u_z, u_phi, u_theta, u_psi)


@njit(cache=True)
def btsmc_unwind(
    t: float,
    given_up: Vec4,
    gains: Vec4,
    params: np.ndarray,
    memory: np.ndarray,
) -> None:
    """Anti-windup after a control step whose command the rotors could not realise.

    given_up: requested minus realised u per channel, in (phi, theta, psi, z) order (0 where
    the channel got what it asked); gains: g_i of that step. Per channel that gave something up:
    v_i returns to its value before the step when the step moved it (and u_i, which holds v_i
    as it is) in the direction of what was given up; W_hat_i likewise when its step moved
    -f_hat_i / g_i that way; and before t_a the pre-switch gain's clock loses the step.
    """
    nodes = params.shape[1] - N_PARAMS
    prev_v, clock, delta_f, prev_w = unwind_offsets(nodes)
    for i in range(4):
        d = given_up[i]
        if d == 0.0:
            continue
        v_step = memory[INTEGRAL + i] - memory[prev_v + i]
        if v_step * d > 0.0:
            memory[INTEGRAL + i] = memory[prev_v + i]
        if -memory[delta_f + i] / gains[i] * d > 0.0:
            for j in range(nodes):
                memory[WEIGHTS + i * nodes + j] = memory[prev_w + i * nodes + j]
        ta = memory[SWITCH_TIME + i]
        if ta < 0.0 or t < ta:
            memory[clock + i] += params[i, DT]
