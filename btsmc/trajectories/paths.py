"""Position paths as plain numeric functions of time: the one source of `references.position`
(docs/trajectories.md).

Every path is one PATH_COLS row of floats plus a coefficient array (segments x 3 axes x
POLY_COEFFS), so that the per-case loop calls `path_at` as it is and the batch engine compiles the
same source (`register_jitable`). `path_at` gives the position [m] and its first four time
derivatives, velocity [m/s], acceleration [m/s^2], jerk [m/s^3] and snap [m/s^4], as one flat
tuple of 15 floats (x, y, z of each in turn).

Kinds:

  hover      the centre, all derivatives 0
  circle     centre + R (cos th, sin th, 0), R = size[0]; the start point is centre + (R, 0, 0)
  figure8    centre + (A sin th, B sin 2th, 0), A, B = size (a lemniscate of Gerono, half-extents
             A along x and B along y); the start point is the centre
  waypoints  a piecewise polynomial (the minimum-snap path of btsmc/trajectories/minsnap.py);
             before the first time the first point, from the last on the last, derivatives 0
             (velocity, acceleration and jerk are 0 at both ends of the polynomial too: only the
             snap jumps there)

The phase th(t) of the closed forms is 0 until `start` [s]; then its rate rises from 0 to
w = 2 pi / period over `ramp` [s] along the septic smoothstep s(tau) = 35 tau^4 - 84 tau^5 +
70 tau^6 - 20 tau^7 (tau = (t - start) / ramp), whose first three derivatives vanish at both
ends, so that th', th'', th''' and th'''' and hence velocity, acceleration, jerk and snap are
continuous; after the ramp th' = w. `ramp` 0: th' jumps to w at `start` (velocity and the
higher derivatives jump there, and only there).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numba.extending import register_jitable

PATH_HOVER, PATH_CIRCLE, PATH_FIGURE8, PATH_WAYPOINTS = 0, 1, 2, 3
PATH_KINDS = {
    "hover": PATH_HOVER,
    "circle": PATH_CIRCLE,
    "figure8": PATH_FIGURE8,
    "waypoints": PATH_WAYPOINTS,
}

# a path as one row: kind, centre x, y, z [m], size x, y [m], period [s], start [s], ramp [s],
# the number of polynomial segments, then the segment boundary times [s] (up to MAX_SEGMENTS + 1)
K_KIND, K_CX, K_CY, K_CZ, K_SX, K_SY, K_PERIOD, K_START, K_RAMP, K_SEGMENTS, K_TIMES = range(11)
MAX_SEGMENTS = 32
"""the most waypoint segments a path may have (points at most MAX_SEGMENTS + 1)"""
PATH_COLS = K_TIMES + MAX_SEGMENTS + 1
POLY_COEFFS = 8
"""coefficients per axis and segment: a polynomial of degree 7 in the time since the segment's
start, lowest power first (minimum snap joins with degree 7)"""

PathSample = tuple[
    float, float, float, float, float, float, float, float, float, float, float, float, float,
    float, float,
]  # fmt: skip


@register_jitable
def _smooth_phase(w: float, start: float, ramp: float, t: float) -> tuple[float, ...]:
    """(th, th', th'', th''', th'''') [rad, rad/s, ...] of the phase at t [s] (module docstring)."""
    if t < start:
        return (0.0, 0.0, 0.0, 0.0, 0.0)
    if ramp <= 0.0 or t >= start + ramp:
        held = 0.5 * w * ramp if ramp > 0.0 else 0.0  # the ramp's phase: w ramp * S(1)
        return (held + w * (t - start - max(ramp, 0.0)), w, 0.0, 0.0, 0.0)
    tau = (t - start) / ramp
    t2 = tau * tau
    t3 = t2 * tau
    t4 = t3 * tau
    # S(tau) = int s = 7 tau^5 - 14 tau^6 + 10 tau^7 - 2.5 tau^8; th = w ramp S(tau)
    big_s = t4 * tau * (7.0 + tau * (-14.0 + tau * (10.0 - 2.5 * tau)))
    s0 = t4 * (35.0 + tau * (-84.0 + tau * (70.0 - 20.0 * tau)))
    s1 = t3 * (140.0 + tau * (-420.0 + tau * (420.0 - 140.0 * tau)))
    s2 = t2 * (420.0 + tau * (-1680.0 + tau * (2100.0 - 840.0 * tau)))
    s3 = tau * (840.0 + tau * (-5040.0 + tau * (8400.0 - 4200.0 * tau)))
    return (
        w * ramp * big_s,
        w * s0,
        w * s1 / ramp,
        w * s2 / (ramp * ramp),
        w * s3 / (ramp * ramp * ramp),
    )


@register_jitable
def _chain(f: Sequence[float], ph: Sequence[float]) -> tuple[float, float, float, float, float]:
    """The value and first four time derivatives of f(th(t)), from f's derivatives
    (f, f', f'', f''', f'''') in th and th's (th, th', ..., th'''') in t (Faa di Bruno)."""
    d1, d2, d3, d4 = ph[1], ph[2], ph[3], ph[4]
    return (
        f[0],
        f[1] * d1,
        f[2] * d1 * d1 + f[1] * d2,
        f[3] * d1 * d1 * d1 + 3.0 * f[2] * d1 * d2 + f[1] * d3,
        f[4] * d1 * d1 * d1 * d1
        + 6.0 * f[3] * d1 * d1 * d2
        + 3.0 * f[2] * d2 * d2
        + 4.0 * f[2] * d1 * d3
        + f[1] * d4,
    )


@register_jitable
def _poly_at(coeffs: np.ndarray, seg: int, axis: int, h: float) -> tuple[float, ...]:
    """(p, p', p'', p''', p'''') of segment `seg`, axis `axis` at h [s] past its start."""
    p0 = p1 = p2 = p3 = p4 = 0.0
    for k in range(POLY_COEFFS - 1, -1, -1):  # Horner's rule, each derivative alongside
        c = coeffs[seg][axis][k]
        p4 = p4 * h + p3 * 4.0
        p3 = p3 * h + p2 * 3.0
        p2 = p2 * h + p1 * 2.0
        p1 = p1 * h + p0
        p0 = p0 * h + c
    return (p0, p1, p2, p3, p4)


@register_jitable
def path_at(row: Sequence[float], coeffs: np.ndarray, t: float) -> PathSample:
    """The path `row` (PATH_COLS floats; `coeffs`: its waypoint polynomials) at t [s]: position
    [m], velocity, acceleration, jerk, snap, each (x, y, z) (module docstring)."""
    kind = int(row[K_KIND])
    cx, cy, cz = row[K_CX], row[K_CY], row[K_CZ]
    if kind == PATH_WAYPOINTS:
        n = int(row[K_SEGMENTS])
        t0, t_end = row[K_TIMES], row[K_TIMES + n]
        if t < t0 or t >= t_end:
            seg = 0 if t < t0 else n - 1
            h = 0.0 if t < t0 else t_end - row[K_TIMES + n - 1]
            x = _poly_at(coeffs, seg, 0, h)
            y = _poly_at(coeffs, seg, 1, h)
            z = _poly_at(coeffs, seg, 2, h)
            return (x[0], y[0], z[0], 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        seg = 0
        while seg < n - 1 and t >= row[K_TIMES + seg + 1]:
            seg += 1
        h = t - row[K_TIMES + seg]
        x = _poly_at(coeffs, seg, 0, h)
        y = _poly_at(coeffs, seg, 1, h)
        z = _poly_at(coeffs, seg, 2, h)
        return (
            x[0], y[0], z[0], x[1], y[1], z[1], x[2], y[2], z[2], x[3], y[3], z[3],
            x[4], y[4], z[4],
        )  # fmt: skip
    if kind == PATH_HOVER:
        return (cx, cy, cz, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    ph = _smooth_phase(2.0 * math.pi / row[K_PERIOD], row[K_START], row[K_RAMP], t)
    th = ph[0]
    a, b = row[K_SX], row[K_SY]
    s1, c1 = math.sin(th), math.cos(th)
    if kind == PATH_CIRCLE:  # R (cos th, sin th)
        fx = (a * c1, -a * s1, -a * c1, a * s1, a * c1)
        fy = (a * s1, a * c1, -a * s1, -a * c1, a * s1)
    else:  # figure8: (A sin th, B sin 2 th)
        s2, c2 = math.sin(2.0 * th), math.cos(2.0 * th)
        fx = (a * s1, a * c1, -a * s1, -a * c1, a * s1)
        fy = (b * s2, 2.0 * b * c2, -4.0 * b * s2, -8.0 * b * c2, 16.0 * b * s2)
    x = _chain(fx, ph)
    y = _chain(fy, ph)
    return (
        cx + x[0], cy + y[0], cz, x[1], y[1], 0.0, x[2], y[2], 0.0, x[3], y[3], 0.0,
        x[4], y[4], 0.0,
    )  # fmt: skip


def path_row(
    kind: str,
    center: Sequence[float] = (0.0, 0.0, 0.0),
    size: Sequence[float] = (0.0, 0.0),
    period: float = 1.0,
    start: float = 0.0,
    ramp: float = 0.0,
    times: Sequence[float] = (),
) -> np.ndarray:
    """A path as its PATH_COLS row (`path_at`); `times`: the waypoint times [s]."""
    row = np.zeros(PATH_COLS)
    row[K_KIND] = PATH_KINDS[kind]
    row[K_CX : K_CZ + 1] = center
    row[K_SX : K_SY + 1] = size
    row[K_PERIOD] = period
    row[K_START] = start
    row[K_RAMP] = ramp
    if len(times) > MAX_SEGMENTS + 1:
        raise ValueError(f"at most {MAX_SEGMENTS + 1} waypoints, not {len(times)}")
    row[K_SEGMENTS] = max(len(times) - 1, 0)
    row[K_TIMES : K_TIMES + len(times)] = times
    return row


NO_COEFFS = np.zeros((1, 3, POLY_COEFFS))
"""the coefficient array of a path with no waypoints"""
