"""A recorder that keeps a run's series for figures as min/max envelopes of every sample.

`EnvelopeRecorder` takes every sample the loop logs and folds it into a `MinMaxEnvelope`
(btsmc/recorders/minmax.py) of at most `max_points` points per series, for the whole run and for
its first `zoom_s` seconds. Unlike keeping one sample in k, a figure drawn from it shows every
excursion of the signal: an input that alternates between two values on every control step
(SMC's chattering) is drawn as the band between them, not as whichever value the k-th sample hit.

After `close`, the recorder has the attributes btsmc/figures.py reads (t [s]; x, ref (p, 4) in
CHANNELS order; u_cmd, u_real (p, 4) as (u1..u4); omega (p, 4) [rad/s]), and `zoom`, the same
for the first `zoom_s` seconds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from btsmc.recorders.base import RunInfo, RunSummary, Sample
from btsmc.recorders.minmax import MAX_POINTS, MinMaxEnvelope

BATCH = 4096
"""samples gathered before they go into the envelopes together"""
SERIES = ("x", "ref", "u_cmd", "u_real", "omega")
"""the four-column series kept, in their column order"""


@dataclass
class EnvelopeSeries:
    """The figure series of an envelope: t (p,) [s]; x, ref, u_cmd, u_real, omega (p, 4)."""

    t: np.ndarray
    x: np.ndarray
    ref: np.ndarray
    u_cmd: np.ndarray
    u_real: np.ndarray
    omega: np.ndarray

    @classmethod
    def of(cls, envelope: MinMaxEnvelope) -> EnvelopeSeries:
        t, v = envelope.points()
        parts = (v[:, 4 * k : 4 * k + 4] for k in range(len(SERIES)))
        return cls(t, *parts)


class EnvelopeRecorder:
    """Min/max envelopes of every logged sample, for the whole run and its first `zoom_s` [s]."""

    def __init__(self, max_points: int = MAX_POINTS, zoom_s: float | None = None) -> None:
        self.max_points = max_points
        self.zoom_s = zoom_s
        self.info: RunInfo | None = None
        self.summary: RunSummary | None = None

    def start(self, info: RunInfo) -> None:
        self.info = info
        n, width = info.n_samples, 4 * len(SERIES)
        self._whole = MinMaxEnvelope(width, self.max_points, expected=n)
        in_zoom = n
        if self.zoom_s is not None:
            in_zoom = min(n, math.floor(self.zoom_s / info.sample_period_s) + 1)
        self._zoom = MinMaxEnvelope(width, self.max_points, expected=in_zoom)
        self._t: list[float] = []
        self._rows: list[tuple[float, ...]] = []

    def record(self, sample: Sample) -> None:
        s, mix = sample.state, sample.mix
        self._t.append(sample.t)
        self._rows.append(
            (
                s.phi,
                s.theta,
                s.psi,
                s.z,
                *sample.ref.value,
                *sample.u_cmd,
                *mix.realised_u,
                *mix.rotor_speeds,
            )
        )
        if len(self._t) >= BATCH:
            self._flush()

    def _flush(self) -> None:
        if not self._t:
            return
        t = np.asarray(self._t)
        rows = np.asarray(self._rows, dtype=float)
        self._whole.add(t, rows)
        if self.zoom_s is not None:
            k = int(np.searchsorted(t, self.zoom_s, side="right"))
            if k:
                self._zoom.add(t[:k], rows[:k])
        self._t, self._rows = [], []

    def close(self, summary: RunSummary) -> None:
        self._flush()
        self.summary = summary
        whole = EnvelopeSeries.of(self._whole)
        self.t, self.x, self.ref = whole.t, whole.x, whole.ref
        self.u_cmd, self.u_real, self.omega = whole.u_cmd, whole.u_real, whole.omega
        self.zoom = EnvelopeSeries.of(self._zoom) if self.zoom_s is not None else whole

    @property
    def n(self) -> int:
        return len(self.t)
