"""Dryden turbulence at low altitude (MIL-F-8785C / MIL-HDBK-1797, h < 1000 ft), as the
discrete filter coefficients a run's wind steps with (docs/wind.md#dryden-turbulence).

Low-altitude scale lengths and intensities, h the altitude in ft:

  L_w = h,  L_u = L_v = h / (0.177 + 0.000823 h)^1.2                     [ft]
  sigma_w = 0.1 W20,  sigma_u / sigma_w = sigma_v / sigma_w = 1 / (0.177 + 0.000823 h)^0.4

with W20 the wind speed at 20 ft: 15, 30 and 45 kt for light, moderate and severe turbulence.
The formulas are stated for h >= 10 ft; a vehicle lower than that (every bundled scenario flies
within a metre of the ground) takes ALTITUDE_FLOOR_FT.

The spectra, one-sided in the temporal frequency omega [rad/s] (each integrates to sigma^2 over
0 < omega < inf), for a vehicle flying at airspeed V [m/s] through a frozen field (Taylor's
hypothesis: the turbulence is a spatial pattern carried past the vehicle at V):

  Phi_u(omega) = sigma_u^2 (2 L_u / (pi V)) / (1 + (L_u omega / V)^2)
  Phi_v(omega) = sigma_v^2 (L_v / (pi V)) (1 + 3 (L_v omega / V)^2) / (1 + (L_v omega / V)^2)^2
  Phi_w: as Phi_v with L_w and sigma_w

Their shaping filters, driven by unit white noise: H_u(s) = 1 / (1 + T_u s) and
H_v(s) = (1 + sqrt(3) T_v s) / (1 + T_v s)^2 (T = L / V), scaled to the intensities. They are
discretised exactly (`filter_coefficients`): the u filter is an Ornstein-Uhlenbeck process, the
v and w filters the two-state chain z1' = (n - z1) / T, z2' = (z1 - z2) / T with the output
sqrt(3) z1 + (1 - sqrt(3)) z2, each stepped with its transition matrix e^(A dt) and the
Cholesky factor of its exact noise covariance, so that the discrete series has the continuous
process's statistics at the sample instants whatever the step.
"""

from __future__ import annotations

import math

FT_M = 0.3048
"""one foot [m]"""
KT_M_S = 1852.0 / 3600.0
"""one knot [m/s]"""
W20_KT = {"light": 15.0, "moderate": 30.0, "severe": 45.0}
"""the wind speed at 20 ft of each turbulence intensity [kt] (MIL-F-8785C low altitude)"""
ALTITUDE_FLOOR_FT = 10.0
"""the lowest altitude the low-altitude formulas are evaluated at [ft] (3.048 m)"""
AIRSPEED_FLOOR_M_S = 1.0
"""the lowest airspeed the frozen field is carried past the vehicle at [m/s] (hover in calm
air would stop the field: T = L / V would be infinite)"""

SQRT3 = math.sqrt(3.0)


def _altitude_ft(altitude_m: float) -> float:
    return max(altitude_m / FT_M, ALTITUDE_FLOOR_FT)


def scale_lengths_m(altitude_m: float) -> tuple[float, float, float]:
    """(L_u, L_v, L_w) [m] at `altitude_m` [m] (floored at ALTITUDE_FLOOR_FT)."""
    h = _altitude_ft(altitude_m)
    luv = h / (0.177 + 0.000823 * h) ** 1.2
    return (luv * FT_M, luv * FT_M, h * FT_M)


def intensities_m_s(intensity: str, altitude_m: float) -> tuple[float, float, float]:
    """(sigma_u, sigma_v, sigma_w) [m/s] of 'light', 'moderate' or 'severe' turbulence at
    `altitude_m` [m] (floored at ALTITUDE_FLOOR_FT)."""
    h = _altitude_ft(altitude_m)
    sigma_w = 0.1 * W20_KT[intensity] * KT_M_S
    sigma_uv = sigma_w / (0.177 + 0.000823 * h) ** 0.4
    return (sigma_uv, sigma_uv, sigma_w)


def spectrum(axis: int, omega: float, sigma: float, length_m: float, airspeed_m_s: float) -> float:
    """Phi of the module docstring for axis 0 (u) or 1, 2 (v, w) at omega [rad/s]: the one-sided
    power spectral density [(m/s)^2 / (rad/s)]."""
    x = length_m * omega / airspeed_m_s
    scale = sigma * sigma * length_m / (math.pi * airspeed_m_s)
    if axis == 0:
        return 2.0 * scale / (1.0 + x * x)
    return scale * (1.0 + 3.0 * x * x) / (1.0 + x * x) ** 2


def first_order(delta: float) -> tuple[float, float]:
    """The exact step of the unit-variance Ornstein-Uhlenbeck process over delta = dt / T:
    z <- a z + b n, a = e^-delta, b = sqrt(1 - a^2)."""
    a = math.exp(-delta)
    return a, math.sqrt(-math.expm1(-2.0 * delta))


def second_order(delta: float) -> tuple[float, float, float, float, float]:
    """The exact step over delta = dt / T of the chain z1' = (n - z1) / T, z2' = (z1 - z2) / T
    (n white, of intensity T: its output sqrt(3) z1 + (1 - sqrt(3)) z2 has unit variance):

      (z1, z2) <- a (z1, z2 + delta z1) + L (n1, n2),   a = e^-delta,

    L the Cholesky factor of the step's noise covariance Q = int_0^delta e^-2s [[1, s], [s, s^2]]
    ds. Returns (a, a delta, L11, L21, L22). Q's entries are evaluated by their series for a
    small delta, where the closed forms cancel."""
    a = math.exp(-delta)
    if delta < 1e-2:  # Taylor series of the integrals, to delta^7: no cancellation
        d = delta
        q11 = d - d**2 + 2 * d**3 / 3 - d**4 / 3 + 2 * d**5 / 15 - 2 * d**6 / 45
        q21 = d**2 / 2 - 2 * d**3 / 3 + d**4 / 2 - 4 * d**5 / 15 + d**6 / 9
        q22 = d**3 / 3 - d**4 / 2 + 2 * d**5 / 5 - 2 * d**6 / 9 + 2 * d**7 / 21
    else:
        e2 = math.exp(-2.0 * delta)
        q11 = -0.5 * math.expm1(-2.0 * delta)
        q21 = 0.25 - e2 * (0.5 * delta + 0.25)
        q22 = 0.25 - e2 * (0.5 * delta * delta + 0.5 * delta + 0.25)
    l11 = math.sqrt(q11)
    l21 = q21 / l11
    l22 = math.sqrt(max(q22 - l21 * l21, 0.0))
    return a, a * delta, l11, l21, l22


STATIONARY_SECOND_ORDER = (math.sqrt(0.5), math.sqrt(0.5) / 2.0, math.sqrt(0.125))
"""the Cholesky factor (L11, L21, L22) of the chain's stationary covariance [[1/2, 1/4],
[1/4, 1/4]]: a run's filters start from a draw of it, so that the turbulence has its
statistics from t = 0"""
