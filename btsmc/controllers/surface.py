"""Scalar pieces of the BTSMC law: the fractional power of the surface, the switching function
of u_eq, and the barrier gain. Plain `math`, no allocation: they run inside the control loop.

  sig_eps^p(e), its slope            SPEC.md B§2.2-2.3 (Eq. 18, 20; linear core for beta < 1/2)
  sign / sat / tanh switching        Eq. 22 (sign is the paper's; sat and tanh are ours, Part A.6)
  barrier gain varpi_b               Eq. 25 with the discrete-time guard of SPEC.md B§3.4
"""

from __future__ import annotations

import math


def sign(x: float) -> float:
    """sign(x) with sign(0) = 0 (SPEC.md B§5.3)."""
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)


def sig_power(e: float, p: float, core: float) -> tuple[float, float]:
    """sig^p(e) = |e|^p sign(e) and its slope d/de (SPEC.md B§2.3), for 0 <= p < 1.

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


SWITCHING_FUNCTIONS = ("sign", "sat", "tanh")
"""What replaces sign(s) in u_eq (Eq. 22): the paper's `sign`, or a boundary layer (ours)."""


def switching(kind: int, s: float, inv_layer: float) -> float:
    """The switching function of Eq. 22 at s: kind 0 = sign(s), 1 = sat(s/phi), 2 = tanh(s/phi),
    with inv_layer = 1/phi, phi the boundary layer [units of s]."""
    if kind == 0:
        return 1.0 if s > 0.0 else (-1.0 if s < 0.0 else 0.0)
    x = s * inv_layer
    if kind == 1:
        return 1.0 if x > 1.0 else (-1.0 if x < -1.0 else x)
    return math.tanh(x)


def barrier_gain(s: float, mu: float, eta: float, guard: float) -> float:
    """varpi_b(s) = mu eta / sqrt(mu - |s|) (Eq. 25, SPEC.md B§3.4), finite for every s.

    Continuous time keeps |s| < mu after t_a; in discrete time |s| can step past mu, so |s| is
    capped at (1 - guard) mu before the square root (the guard is a fraction, e.g. 1e-3). The
    largest value is then mu eta / sqrt(guard mu).
    """
    a = abs(s)
    cap = (1.0 - guard) * mu
    if a > cap:
        a = cap
    return mu * eta / math.sqrt(mu - a)
