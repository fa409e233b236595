"""A bounded copy of a run's series for figures: the min/max envelope of buckets of samples.

`MinMaxEnvelope(columns, max_points)` takes samples batch by batch (`add(t, values)`) and keeps, for
each bucket of `width` consecutive samples, every column's minimum and maximum and which came
first. When the buckets fill their budget, neighbours merge pairwise and `width` doubles, so the
copy never holds more than `max_points` points per column however long the run, and a plot of it
shows every excursion a plot of all the samples would (the envelope of a chattering input, a
spike of one sample). `points()` gives (t, values): one point per sample while every sample
fits, then two per bucket, the extreme that came first at the bucket's first time and the other
at its last time (all columns share the times, as figures.py expects).
"""

from __future__ import annotations

import math

import numpy as np

MAX_POINTS = 4000
"""points per series kept for a figure (an 800-pixel-wide axis: five per pixel)"""


class MinMaxEnvelope:
    """The min/max envelope of `columns` series sampled together, in at most `max_points` points.

    `expected`, the number of samples to come when known, sizes the buckets so that a long run
    fills about `max_points` points whatever its length (without it, 1/2 to all of them).
    """

    def __init__(self, columns: int, max_points: int = MAX_POINTS, expected: int = 0) -> None:
        if max_points < 8:
            raise ValueError(f"max_points must be at least 8, not {max_points}")
        self.columns = columns
        self.max_points = max_points
        cap = (max_points // 2 - 1) // 2 * 2  # even, so buckets merge in pairs; +1 partial
        self.width = max(1, math.ceil(expected / cap)) if expected > cap else 1
        """samples per bucket: sized for `expected` samples when given, doubled on overflow"""
        self.count = 0
        """samples added"""
        self._cap = cap
        self._n = 0
        self._t_lo = np.zeros(cap)
        self._t_hi = np.zeros(cap)
        self._min = np.zeros((cap, columns))
        self._max = np.zeros((cap, columns))
        self._min_first = np.zeros((cap, columns), dtype=bool)
        self._pending_t = np.zeros(0)
        self._pending = np.zeros((0, columns))

    def add(self, t: np.ndarray, values: np.ndarray) -> None:
        """Samples at times t (m,) [s] with values (m, columns), after those added before."""
        values = np.asarray(values, dtype=float).reshape(len(t), self.columns)
        self.count += len(t)
        if len(self._pending_t):
            t = np.concatenate((self._pending_t, t))
            values = np.concatenate((self._pending, values))
        i = 0
        while True:
            w = self.width
            take = min((len(t) - i) // w, self._cap - self._n)
            if take > 0:
                self._store(t[i : i + take * w], values[i : i + take * w], take)
                i += take * w
            if self._n < self._cap:
                break
            self._merge()
        self._pending_t = t[i:].copy()
        self._pending = values[i:].copy()

    def _store(self, t: np.ndarray, values: np.ndarray, take: int) -> None:
        w, n = self.width, self._n
        seg = values.reshape(take, w, self.columns)
        self._t_lo[n : n + take] = t[::w]
        self._t_hi[n : n + take] = t[w - 1 :: w]
        self._min[n : n + take] = seg.min(axis=1)
        self._max[n : n + take] = seg.max(axis=1)
        self._min_first[n : n + take] = seg.argmin(axis=1) <= seg.argmax(axis=1)
        self._n = n + take

    def _merge(self) -> None:
        """Neighbouring buckets pairwise into one: half as many buckets, twice as wide."""
        n = self._n
        half = n // 2
        lo_a, lo_b = self._min[0:n:2], self._min[1:n:2]
        hi_a, hi_b = self._max[0:n:2], self._max[1:n:2]
        min_in_a = lo_a <= lo_b  # ties: the earlier one
        max_in_a = hi_a >= hi_b
        first_a, first_b = self._min_first[0:n:2], self._min_first[1:n:2]
        first = np.where(min_in_a == max_in_a, np.where(min_in_a, first_a, first_b), min_in_a)
        self._min[:half] = np.where(min_in_a, lo_a, lo_b)
        self._max[:half] = np.where(max_in_a, hi_a, hi_b)
        self._min_first[:half] = first
        self._t_lo[:half] = self._t_lo[0:n:2]
        self._t_hi[:half] = self._t_hi[1:n:2]
        self._n = half
        self.width *= 2

    def points(self) -> tuple[np.ndarray, np.ndarray]:
        """(t (p,), values (p, columns)), p <= max_points, in time order."""
        n = self._n
        if self.width == 1:  # every sample is a bucket of its own (nothing is pending)
            return self._t_lo[:n].copy(), self._min[:n].copy()
        t_lo, t_hi = self._t_lo[:n], self._t_hi[:n]
        lo, hi, first = self._min[:n], self._max[:n], self._min_first[:n]
        pt = self._pending_t
        if len(pt):  # the last, partial bucket
            pv = self._pending
            t_lo = np.append(t_lo, pt[0])
            t_hi = np.append(t_hi, pt[-1])
            lo = np.vstack((lo, pv.min(axis=0)))
            hi = np.vstack((hi, pv.max(axis=0)))
            first = np.vstack((first, pv.argmin(axis=0) <= pv.argmax(axis=0)))
        t = np.column_stack((t_lo, t_hi)).ravel()
        values = np.stack((np.where(first, lo, hi), np.where(first, hi, lo)), axis=1)
        return t, values.reshape(len(t), self.columns)
