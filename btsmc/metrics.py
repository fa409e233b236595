"""Per-channel tracking metrics, accumulated as the run goes (no per-step lists).

RMSE is over every control sample of the whole run (SPEC.md Part A.9, B§5.3):
sqrt(mean(e^2)) with e = x - x_d (Eq. 17); max |e| over the run; final |e| at the last sample.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from btsmc import CHANNELS
from btsmc.state import Reference, State

METRIC_NAMES = ("rmse", "max_abs_error", "final_abs_error")


@dataclass
class ChannelMetrics:
    """Running sums for one channel."""

    sum_sq: float = 0.0
    max_abs: float = 0.0
    last_abs: float = 0.0


class TrackingMetrics:
    """Accumulates e = x - x_d for phi, theta, psi (rad) and z (m) at each control sample."""

    def __init__(self) -> None:
        self.count = 0
        self._sum_sq = [0.0, 0.0, 0.0, 0.0]
        self._max = [0.0, 0.0, 0.0, 0.0]
        self._last = [0.0, 0.0, 0.0, 0.0]

    def add(self, state: State, ref: Reference) -> None:
        x = (state.phi, state.theta, state.psi, state.z)
        r = ref.value
        sum_sq, mx, last = self._sum_sq, self._max, self._last
        for i in range(4):
            e = abs(x[i] - r[i])
            sum_sq[i] += e * e
            if e > mx[i]:
                mx[i] = e
            last[i] = e
        self.count += 1

    def result(self) -> dict[str, dict[str, float]]:
        """{'rmse': {...}, 'max_abs_error': {...}, 'final_abs_error': {...}} per channel."""
        n = max(self.count, 1)
        return {
            "rmse": {c: math.sqrt(self._sum_sq[i] / n) for i, c in enumerate(CHANNELS)},
            "max_abs_error": {c: self._max[i] for i, c in enumerate(CHANNELS)},
            "final_abs_error": {c: self._last[i] for i, c in enumerate(CHANNELS)},
        }
