"""A run's wind, as plain functions over a row of numbers (docs/wind.md): the mean wind, Dryden
turbulence (btsmc/wind/dryden.py) and 1-cos gusts, in the world frame [m/s].

The per-case loop (btsmc/loop.py) calls them through `WindField`, once per physics step; the
batch's kernels (btsmc/batch/analytic.py, mujoco_laws.py) compile this very source: the
functions are registered with numba (`register_jitable`, which returns them unchanged).

A wind is one row of WIND_COLS numbers (`wind_row`), its gusts GUST_COLS rows, and the
turbulence filters' state five numbers (z_u; z1, z2 of v; z1, z2 of w), advanced each step by
five standard normal draws from the run's own generator (`wind_generator`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numba.extending import register_jitable

from btsmc.signals import DisturbanceSet
from btsmc.wind.dryden import (
    AIRSPEED_FLOOR_M_S,
    SQRT3,
    STATIONARY_SECOND_ORDER,
    first_order,
    intensities_m_s,
    scale_lengths_m,
    second_order,
)
from btsmc.wind.spec import WindSpec

Vec3 = tuple[float, float, float]
Filters = tuple[float, float, float, float, float]

# the wind row: mean (3) [m/s, world]; cos, sin of the turbulence's u axis from world x; 1.0
# when turbulent; u: a, b, sigma [m/s]; v, then w: a, a delta, L11, L21, L22, sigma [m/s]
W_MEAN, W_COS, W_SIN, W_TURB, W_U, W_V, W_W = 0, 3, 4, 5, 6, 9, 15
WIND_COLS = 21
# a gust row: start [s], duration [s], amplitude (3) [m/s, world]
G_START, G_DURATION, G_AMP = 0, 1, 2
GUST_COLS = 5
WIND_DRAWS = 5
"""standard normal draws per physics step of a turbulent wind"""
WIND_STREAM = 0x77696E64
"""the second entropy word of the wind's generator (after the scenario's seed): its draws are
independent of the disturbances' (btsmc/signals.py, seeded with the seed alone)"""
NO_FILTERS: Filters = (0.0, 0.0, 0.0, 0.0, 0.0)


@register_jitable
def wind_at(row: Sequence[float], gusts: Sequence[Sequence[float]], z: Filters, t: float) -> Vec3:
    """The wind [m/s, world frame] at t [s]: the mean, plus the turbulence of the filters' state
    z rotated from (u along the mean wind, v to its left, w up) to the world, plus every gust
    active at t, amplitude (1 - cos(2 pi (t - start) / duration)) / 2 (docs/wind.md)."""
    wx, wy, wz = row[W_MEAN], row[W_MEAN + 1], row[W_MEAN + 2]
    if row[W_TURB] != 0.0:
        u = row[W_U + 2] * z[0]
        v = row[W_V + 5] * (SQRT3 * z[1] + (1.0 - SQRT3) * z[2])
        w = row[W_W + 5] * (SQRT3 * z[3] + (1.0 - SQRT3) * z[4])
        c, s = row[W_COS], row[W_SIN]
        wx += c * u - s * v
        wy += s * u + c * v
        wz += w
    for g in gusts:
        start, duration = g[G_START], g[G_DURATION]
        if start <= t < start + duration:
            k = 0.5 * (1.0 - math.cos(2.0 * math.pi * (t - start) / duration))
            wx += k * g[G_AMP]
            wy += k * g[G_AMP + 1]
            wz += k * g[G_AMP + 2]
    return (wx, wy, wz)


@register_jitable
def wind_advance(row: Sequence[float], z: Filters, n: Sequence[float]) -> Filters:
    """The turbulence filters' state one physics step on (btsmc/wind/dryden.py's exact steps),
    driven by the standard normal draws n (WIND_DRAWS); z itself when not turbulent."""
    if row[W_TURB] == 0.0:
        return z
    zu = row[W_U] * z[0] + row[W_U + 1] * n[0]
    a, ad, l11, l21, l22 = row[W_V], row[W_V + 1], row[W_V + 2], row[W_V + 3], row[W_V + 4]
    v1 = a * z[1] + l11 * n[1]
    v2 = a * z[2] + ad * z[1] + l21 * n[1] + l22 * n[2]
    a, ad, l11, l21, l22 = row[W_W], row[W_W + 1], row[W_W + 2], row[W_W + 3], row[W_W + 4]
    w1 = a * z[3] + l11 * n[3]
    w2 = a * z[4] + ad * z[3] + l21 * n[3] + l22 * n[4]
    return (zu, v1, v2, w1, w2)


@register_jitable
def wind_start(row: Sequence[float], n: Sequence[float]) -> Filters:
    """The filters' state at t = 0, a draw of their stationary distribution (standard normal
    draws n, WIND_DRAWS); zeros when not turbulent."""
    if row[W_TURB] == 0.0:
        return (0.0, 0.0, 0.0, 0.0, 0.0)
    s11, s21, s22 = STATIONARY_SECOND_ORDER
    return (n[0], s11 * n[1], s21 * n[1] + s22 * n[2], s11 * n[3], s21 * n[3] + s22 * n[4])


def wind_row(spec: WindSpec, timestep_s: float, altitude_m: float) -> tuple[float, ...]:
    """The WIND_COLS row of `spec` for a run of physics step `timestep_s` [s] at `altitude_m`
    [m] (Dryden's scale lengths and, for a named intensity, its sigmas: btsmc/wind/dryden.py).
    The airspeed the frozen turbulence passes the vehicle at is the mean wind's speed (the
    vehicle holds station: it flies at the mean wind's speed relative to the air), at least
    AIRSPEED_FLOOR_M_S."""
    mean = tuple(float(m) for m in spec.mean)
    heading = math.atan2(mean[1], mean[0]) if (mean[0] or mean[1]) else 0.0
    row = [*mean, math.cos(heading), math.sin(heading)] + [0.0] * (WIND_COLS - 5)
    turb = spec.turbulence
    if turb is not None:
        airspeed = max(math.sqrt(sum(m * m for m in mean)), AIRSPEED_FLOOR_M_S)
        lu, lv, lw = scale_lengths_m(altitude_m)
        sigma = (
            tuple(float(s) for s in turb.sigma)
            if turb.sigma is not None
            else intensities_m_s(turb.intensity or "moderate", altitude_m)
        )
        row[W_TURB] = 1.0
        row[W_U : W_U + 3] = [*first_order(timestep_s * airspeed / lu), sigma[0]]
        row[W_V : W_V + 6] = [*second_order(timestep_s * airspeed / lv), sigma[1]]
        row[W_W : W_W + 6] = [*second_order(timestep_s * airspeed / lw), sigma[2]]
    return tuple(row)


def gust_rows(spec: WindSpec) -> tuple[tuple[float, ...], ...]:
    """The GUST_COLS rows of `spec`'s gusts, in file order."""
    return tuple((g.start, g.duration, *(float(a) for a in g.amplitude)) for g in spec.gusts)


def wind_generator(seed: int) -> np.random.Generator:
    """The wind's own generator for a run of `seed` (WIND_STREAM)."""
    return np.random.default_rng([seed, WIND_STREAM])


class WindField:
    """A run's wind, one value per physics step (`__call__`), the turbulence drawn from its own
    generator in blocks of the disturbances' size (btsmc/signals.py DisturbanceSet); the batch
    (btsmc/batch/blocks.py) takes the same blocks from the same object's `next_block`."""

    BLOCK = DisturbanceSet._BLOCK

    def __init__(self, row: tuple[float, ...], gusts: tuple[tuple[float, ...], ...], seed: int):
        self.row = row
        self.gusts = gusts
        self.seed = seed
        self.turbulent = row[W_TURB] != 0.0
        self.reset()

    def reset(self) -> None:
        """Back to t = 0: a new generator, the filters drawn from their stationary
        distribution (its first WIND_DRAWS draws)."""
        self._rng = wind_generator(self.seed)
        self.filters = NO_FILTERS
        if self.turbulent:
            self.filters = wind_start(self.row, self._rng.standard_normal(WIND_DRAWS).tolist())
        self._draws: list[list[float]] = []
        self._next = 0

    def next_block(self) -> np.ndarray:
        """The next BLOCK physics steps' draws, (BLOCK, WIND_DRAWS), row n for step n."""
        return self._rng.standard_normal((self.BLOCK, WIND_DRAWS))

    def fill(self, out: np.ndarray) -> None:
        """The next len(out) (at most BLOCK) physics steps' draws into `out` (rows, WIND_DRAWS),
        C-contiguous: the first rows of `next_block`'s (numpy fills an array in order), so that
        the batch draws only the rows a block the run's end cuts short reads, in the thread that
        flies the case (numpy lets go of the GIL while it fills)."""
        self._rng.standard_normal(out=out)

    def __call__(self, t: float) -> Vec3:
        """The wind [m/s, world] at t [s]; the turbulence then steps on (one call per step)."""
        w = wind_at(self.row, self.gusts, self.filters, t)
        if self.turbulent:
            if self._next >= len(self._draws):
                self._draws = self.next_block().tolist()
                self._next = 0
            self.filters = wind_advance(self.row, self.filters, self._draws[self._next])
            self._next += 1
        return w
