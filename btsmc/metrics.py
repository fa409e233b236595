"""Per-channel tracking metrics, accumulated as the run goes (no per-step lists).

RMSE is over every control sample of the whole run (SPEC.md Part A.9, B§5.3):
sqrt(mean(e^2)) with e = x - x_d (Eq. 17); max |e| over the run; final |e| at the last sample.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from btsmc import CHANNELS
from btsmc.state import Vec4

METRIC_NAMES = ("rmse", "max_abs_error", "final_abs_error")


@dataclass
class ChannelMetrics:
    """Running sums for one channel."""

    sum_sq: float = 0.0
    max_abs: float = 0.0
    last_abs: float = 0.0


class RunMetrics:
    """Accumulates the run's metrics at each control sample, from values a log also holds.

    `add` takes only what the MCAP log records, so `btsmc report` can replay a log through the
    same accumulator and get the same numbers as the run (issue 4).

    Args of `add`: t [s]; x = (phi, theta, psi [rad], z [m]); ref = the references, same order;
    u_cmd = the controller's (u1..u4); saturated = whether any rotor saturated at this sample.
    """

    def __init__(self, scenario: object | None = None) -> None:
        self.count = 0
        self._sum_sq = [0.0, 0.0, 0.0, 0.0]
        self._max = [0.0, 0.0, 0.0, 0.0]
        self._last = [0.0, 0.0, 0.0, 0.0]

    def add(self, t: float, x: Vec4, r: Vec4, u_cmd: Vec4, saturated: bool) -> None:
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
